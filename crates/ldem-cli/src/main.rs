//! The `ldem` binary: parses the command line, dispatches to the commands, and turns library
//! errors into one clear message and a non-zero exit (no panic or stack trace reaches a user).

#![deny(unsafe_code)]

mod cmd_ae;
mod cmd_ae_lab;
mod cmd_ae_read;
mod cmd_bench;
mod cmd_check;
mod cmd_report;
mod cmd_run;
mod cmd_study;
mod cores;
mod interrupt;
mod processes;
#[allow(unsafe_code)]
mod sys;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use ldem::{Deck, Model};
use std::path::Path;

/// Lattice Discrete Element simulations of fracture with virtual acoustic emission.
#[derive(Parser)]
#[command(name = "ldem", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a simulation and write its run folder.
    Run(cmd_run::RunArgs),
    /// Validate a deck and print the derived model without running.
    Check(cmd_check::CheckArgs),
    /// Print a ready deck (`ldem preset list` names them).
    Preset {
        /// Preset name, or `list`.
        name: String,
    },
    /// Draw the figures and report.html of a run folder, or compare several.
    Report(cmd_report::ReportArgs),
    /// Acoustic-emission analysis of waveforms, hits and catalogues.
    #[command(subcommand)]
    Ae(cmd_ae::AeCommand),
    /// Time the solver's step.
    Bench(cmd_bench::BenchArgs),
    /// Run a deck for several seeds and varied keys, and tabulate the results.
    Study(cmd_study::StudyArgs),
}

/// The model of the deck file `path` with the overrides `sets`, checked against this
/// machine's memory for the `sharing` processes of the run on it (1 but under `mpirun`); on a
/// process of a run over several (`ranks`), built as such a process keeps it
/// ([`ldem::build_for_rank`]). When `announce`, a line on standard error first for a
/// lattice that takes more than half a minute to build.
pub fn load_model(
    path: &Path,
    sets: &[String],
    sharing: usize,
    announce: bool,
    ranks: Option<&dyn ldem::Transport>,
) -> Result<Model> {
    let text = ldem::deck::read_input(path)
        .with_context(|| format!("cannot read the deck file {}", path.display()))?;
    let deck = Deck::parse(&text, sets).with_context(|| format!("in {}", path.display()))?;
    // a lattice too large for 32-bit numbers or for this machine's memory is refused before
    // its build is announced
    let processes = ranks.map_or(1, |r| r.size());
    ldem::check_size_shared(&deck, [sharing, processes])
        .with_context(|| format!("in {}", path.display()))?;
    let bars = ldem::size_bound(&deck)[1] as f64;
    let seconds = bars * ldem::BUILD_SECONDS_PER_BAR;
    if announce && seconds > 30.0 {
        eprintln!(
            "building the model: up to {bars:.2e} bars, about {:.0} s on one core (mostly \
             the estimate of the stable time step)",
            seconds
        );
    }
    match ranks {
        Some(r) => ldem::build_for_rank(&deck, r),
        None => Model::build(&deck),
    }
    .with_context(|| format!("in {}", path.display()))
}

impl Command {
    /// The command's name on the command line.
    fn name(&self) -> &'static str {
        match self {
            Command::Run(_) => "run",
            Command::Check(_) => "check",
            Command::Preset { .. } => "preset",
            Command::Report(_) => "report",
            Command::Ae(_) => "ae",
            Command::Bench(_) => "bench",
            Command::Study(_) => "study",
        }
    }
}

fn preset(name: &str) -> Result<()> {
    if name == "list" {
        for p in ldem::presets::all() {
            println!("{:<18} {}", p.name, p.about);
        }
        return Ok(());
    }
    match ldem::presets::find(name) {
        Some(p) => {
            print!("{}", p.text);
            Ok(())
        }
        None => {
            let names: Vec<&str> = ldem::presets::all().iter().map(|p| p.name).collect();
            anyhow::bail!("no preset named \"{name}\"; presets: {}", names.join(", "))
        }
    }
}

fn main() {
    std::panic::set_hook(Box::new(|info| {
        // Output piped into a reader that stopped early (`ldem check deck | head`) is not an
        // error of ldem: end quietly, as a program killed by SIGPIPE would.
        let text = info.to_string();
        if text.contains("Broken pipe") || text.contains("failed printing to stdout") {
            std::process::exit(141);
        }
        eprintln!(
            "ldem: internal error ({info}). This is a bug: please report it with the deck and command."
        );
        // one process of several: the others would wait for it forever (unwinding would
        // finalize MPI, which waits for them); dying makes mpirun stop them all
        if processes::several() {
            std::process::abort();
        }
    }));
    let cli = Cli::parse();
    let several = processes::launched_processes().filter(|&n| n > 1);
    let result: Result<i32> = match (cli.command, several) {
        (Command::Run(a), _) => cmd_run::execute(a),
        (Command::Bench(a), _) => cmd_bench::run(a).map(|_| 0),
        // the others run in one process: each of several would do the whole work alone, into
        // the same files
        (c, Some(n)) => Err(processes::one_process_only(c.name(), n)),
        (Command::Check(a), None) => cmd_check::run(a).map(|_| 0),
        (Command::Preset { name }, None) => preset(&name).map(|_| 0),
        (Command::Report(a), None) => cmd_report::run(a).map(|_| 0),
        (Command::Ae(c), None) => cmd_ae::run(c).map(|_| 0),
        (Command::Study(a), None) => cmd_study::execute(a),
    };
    match result {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(1);
        }
    }
}
