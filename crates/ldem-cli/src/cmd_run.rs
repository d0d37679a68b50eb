//! `ldem run`: builds the model, runs it with a progress bar (or plain lines when the output is
//! not a terminal), stops cleanly on Ctrl-C, and draws the report of the run folder.

use crate::load_model;
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use ldem::{run, Progress, RunOptions, Summary};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `ldem run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// The deck (TOML); none with --resume, which takes the run folder's deck.toml.
    #[arg(required_unless_present = "resume")]
    pub deck: Option<PathBuf>,
    /// The run folder (default runs/<deck name>).
    #[arg(long, conflicts_with = "resume")]
    pub out: Option<PathBuf>,
    /// Worker threads (0 = all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Override a deck value, e.g. --set material.young_modulus=30e9 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Do not draw the figures and report.html after the run.
    #[arg(long)]
    pub no_report: bool,
    /// Write into a folder that is not empty and holds no earlier ldem run (ldem still removes
    /// none of its files, only what an earlier run would have written there under ldem's own
    /// names: snapshots, report.html, checkpoint.bin and its pieces).
    #[arg(long)]
    pub overwrite: bool,
    /// Go on from the checkpoint of the run folder RUN_DIR (an interrupted or killed run), with
    /// its deck.toml: the results are those of a run that never stopped.
    #[arg(long, value_name = "RUN_DIR", conflicts_with = "deck")]
    pub resume: Option<PathBuf>,
}

/// Refuses a run folder that is not empty and is not an ldem run folder (it has neither the
/// `summary.json` nor the `model.json` of a run), unless `overwrite`; then removes the stale
/// results of an earlier run that the new one might not overwrite — its figures and AE files,
/// by their names — leaving every other file where it is.
fn prepare_out(out: &Path, overwrite: bool) -> Result<()> {
    // (an absent or unreadable folder holds none: the run says so when it writes)
    if ldem::format::files::holds_other_files(out) && !overwrite {
        bail!(
            "--out {}: the folder is not empty and holds no ldem run (no summary.json or \
             model.json); give another --out, or --overwrite to write beside its files (ldem \
             removes none of them)",
            out.display()
        );
    }
    let plots = out.join("plots");
    ldem_report::remove_figures(&plots);
    let _ = std::fs::remove_dir(&plots); // only if nothing else is left in it
    ldem_ae::analyze::remove_outputs(out).with_context(|| {
        format!(
            "removing the AE files of an earlier run in {}",
            out.display()
        )
    })
}

/// The default run folder of a deck: `runs/<file stem>`.
pub fn default_out(deck: &Path) -> PathBuf {
    let stem = deck
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "run".into());
    PathBuf::from("runs").join(stem)
}

/// Exit status of a run stopped by an instability.
pub const EXIT_INSTABILITY: i32 = 3;

/// Exit status of a run that reached its end but whose report could not be written (a full
/// disk, say): the run's own files are whole; `ldem report RUN_DIR` draws it again.
pub const EXIT_REPORT: i32 = 4;

/// Runs `ldem run`; returns the exit status: 0 when the run reached its end, 130 when it was
/// interrupted, [`EXIT_INSTABILITY`] when it went numerically wrong, [`EXIT_REPORT`] when it
/// reached its end but its report failed.
pub fn execute(args: RunArgs) -> Result<i32> {
    crate::cores::check_threads(args.threads)?;
    // under `mpirun` (the `mpi` feature): every process keeps its own bars of the model that
    // process 0 builds whole, rank 0 writes (the others only their pieces of each checkpoint)
    let processes = crate::processes::Processes::start()?;
    let result = execute_on(args, &processes);
    if let (Err(e), Some(r)) = (&result, &processes.ranks) {
        // the other processes would wait for this one forever: say why, then stop them all
        // (rank 0 first; another rank's message, a second later, only if rank 0 had none)
        if r.rank() != 0 {
            std::thread::sleep(std::time::Duration::from_secs(1));
        }
        eprintln!("error (process {} of {}): {e:#}", r.rank(), r.size());
        processes.abort_others(1);
    }
    result
}

fn execute_on(args: RunArgs, processes: &crate::processes::Processes) -> Result<i32> {
    let root = processes.is_root();
    let interrupt = crate::interrupt::Interrupt::install();
    let (deck, out) = deck_and_out(&args)?;
    // one process owns the folder, from before the model is built (and anything in the folder
    // is removed) to the report: process 0 for all of a run over several
    let lock = root
        .then(|| ldem::FolderLock::take(&out, "ldem run"))
        .transpose()?;
    if let Some(m) = lock.as_ref().and_then(ldem::FolderLock::taken_over_message) {
        eprintln!("warning: {m}");
    }
    if root {
        crate::cores::warn_of_binding(args.threads, processes);
    }
    // over several processes, process 0 builds the whole model and sends each process the
    // constants of its bars, and each keeps the bars of its own chunks only (rank 0 writes the
    // others' parts of the events and snapshots as they send them)
    let model = load_model(
        &deck,
        &args.set,
        processes.on_this_machine,
        root && !args.quiet,
        processes.ranks.as_deref(),
    )?;
    // (over several processes the signal may reach them on either side of this test: the run
    // loop of process 0 then stops at its first step, for all of them)
    if processes.ranks.is_none() && interrupt.came() {
        eprintln!("interrupted while the model was being built: nothing was written");
        return Ok(130);
    }
    let opts = RunOptions {
        threads: args.threads,
        interrupt: Some(interrupt.flag.clone()),
        resume: args.resume.is_some(),
        ranks: processes.ranks.clone(),
        folder_locked: true,
    };
    if !root {
        // steps its part of the model and writes nothing but its pieces of the checkpoints;
        // exits as rank 0 does (but for the report, which rank 0 draws)
        let summary = run(&model, &out, &opts, &mut |_| {})?;
        return Ok(exit_status(&summary, false));
    }
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    if args.resume.is_none() {
        prepare_out(&out, args.overwrite)?;
    }
    if !args.quiet {
        eprintln!(
            "{}: {} nodes, {} bars, {} steps of {:.3e} s -> {}",
            model.deck.title,
            model.nodes(),
            model.bars(),
            model.steps,
            model.time_step,
            out.display()
        );
    }
    let mut progress = ProgressLine::new(model.steps, args.quiet);
    let summary = run(&model, &out, &opts, &mut |p| progress.show(p))
        .with_context(|| format!("run of {}", deck.display()))?;
    progress.finish();
    if !args.quiet {
        print_outcome(&summary);
    }
    if let Some(i) = &summary.instability {
        eprintln!("error: the run stopped ({}): {}", i.kind, i.message);
    }
    let report_failed = !args.no_report && !analyse_and_report(&out, &interrupt, args.quiet);
    if !args.quiet {
        eprintln!("run folder: {}", out.display());
    }
    Ok(exit_status(&summary, report_failed))
}

/// The deck and the run folder: those of the folder resumed, or the deck given and its folder.
fn deck_and_out(args: &RunArgs) -> Result<(PathBuf, PathBuf)> {
    Ok(match (&args.resume, &args.deck) {
        (Some(dir), _) => (dir.join("deck.toml"), dir.clone()),
        (None, Some(d)) => (
            d.clone(),
            args.out.clone().unwrap_or_else(|| default_out(d)),
        ),
        (None, None) => bail!("give a deck, or --resume RUN_DIR"),
    })
}

/// The run's progress: a bar on a terminal, else a line every 10 s; nothing when quiet.
struct ProgressLine {
    bar: Option<ProgressBar>,
    quiet: bool,
    last_line: Instant,
}

impl ProgressLine {
    fn new(steps: u64, quiet: bool) -> ProgressLine {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet && terminal).then(|| {
            let b = ProgressBar::new(steps);
            b.set_style(
                ProgressStyle::with_template(
                    "{bar:30} {pos}/{len} steps  {msg}  [{elapsed_precise} < {eta_precise}]",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        ProgressLine {
            bar,
            quiet,
            last_line: Instant::now(),
        }
    }

    fn show(&mut self, p: &Progress) {
        let msg = format!(
            "{:.0} steps/s  peak {:.4e} N  broken {}  damaged {}",
            p.steps_per_second, p.peak_force, p.bars_broken, p.bars_damaged
        );
        if let Some(b) = &self.bar {
            b.set_position(p.step);
            b.set_message(msg);
        } else if !self.quiet && self.last_line.elapsed().as_secs_f64() >= 10.0 {
            self.last_line = Instant::now();
            let left = (p.steps - p.step) as f64 / p.steps_per_second.max(1e-9);
            eprintln!(
                "step {}/{} ({:.1} %), t = {:.4e} s, {msg}, {:.0} s left",
                p.step,
                p.steps,
                100.0 * p.step as f64 / p.steps as f64,
                p.time,
                left
            );
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// How the run ended, its peaks, bars and energy balance, in words.
fn print_outcome(summary: &Summary) {
    eprintln!(
        "{} after {} steps ({:.4e} s simulated) in {:.1} s: {:.3e} bar updates/s on {}",
        match summary.stopped_by.as_str() {
            "failure" => "failure",
            "interrupt" => "interrupted",
            "instability" => "STOPPED by an instability",
            _ => "done",
        },
        summary.steps,
        summary.simulated_time_s,
        summary.wall_seconds,
        summary.bar_updates_per_second,
        match summary.processes {
            1 => format!("{} threads", summary.threads),
            p => format!("{p} processes of {} threads", summary.threads),
        }
    );
    for (name, c) in &summary.channels {
        eprintln!(
            "  {name}: peak force {:.4e} N at {:.4e} s, displacement {:.4e} m",
            c.peak_force_n, c.peak_time_s, c.displacement_at_peak_m
        );
    }
    eprintln!(
        "  bars damaged {}, broken {}; energy balance error {:.2} %",
        summary.bars_damaged,
        summary.bars_broken,
        100.0 * summary.energy.balance_error
    );
}

/// The AE analysis of the run's sensors and bar events (RUN_DIR/ae/), whose figures the
/// report shows, and the report; false when the report could not be drawn. `summary.json`
/// lists each in `unfinished` until it is made, and a signal meanwhile ends the process
/// (`crate::interrupt`).
fn analyse_and_report(out: &Path, interrupt: &crate::interrupt::Interrupt, quiet: bool) -> bool {
    if let Err(e) = ldem::format::Summary::mark_unfinished(out, &["ae", "report"]) {
        eprintln!("warning: {e}");
    }
    interrupt.finishing(out);
    // `ldem ae analyze RUN_DIR` redoes the analysis with other options
    let opts = ldem_ae::analyze::AnalyzeOptions::default();
    match ldem::analyze_as_the_deck_says(out, &opts) {
        Ok(ae) => {
            mark_made(out, "ae");
            if !quiet {
                eprintln!("AE analysis written to {}", out.join("ae").display());
                for w in &ae.warnings {
                    eprintln!("warning (AE analysis): {w}");
                }
            }
        }
        Err(e) => eprintln!("warning: the AE analysis could not be done: {e}"),
    }
    let drawn = if quiet {
        ldem_report::report(out, &ldem_report::ReportOptions::default())
            .map(|_| ())
            .map_err(anyhow::Error::from)
    } else {
        crate::cmd_report::report(out).map(|_| ())
    };
    if let Err(e) = drawn {
        eprintln!(
            "error: the report could not be drawn: {e:#}\n(the run's files are whole; \
             `ldem report {}` draws it again)",
            out.display()
        );
        return false;
    }
    mark_made(out, "report");
    true
}

/// Drops `part` from `unfinished` of the run folder's `summary.json`, warning when it cannot.
pub fn mark_made(out: &Path, part: &str) {
    if let Err(e) = ldem::format::Summary::mark_made(out, part) {
        eprintln!("warning: {e}");
    }
}

/// The exit status of a run that ended as `summary` says.
fn exit_status(summary: &ldem::Summary, report_failed: bool) -> i32 {
    match summary.stopped_by.as_str() {
        "instability" => EXIT_INSTABILITY,
        _ if !summary.completed => 130,
        _ if report_failed => EXIT_REPORT,
        _ => 0,
    }
}
