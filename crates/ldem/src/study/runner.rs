//! Running a study's runs: those not yet finished, several at a time sharing the cores (each
//! run resumed from its checkpoint when it has one, and analysed for its AE b-values when it
//! reached its end), a line per run for the caller to show.

use crate::deck::Deck;
use crate::model::Model;
use crate::run::lock::FolderLock;
use crate::run::options::RunOptions;
use crate::run::time_loop::run;
use crate::study::plan::{run_dir, run_sets, Case, Study, StudyFile};
use crate::study::StudyError;
use std::collections::VecDeque;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Whether the run folder holds a run that reached its end and everything the study reads of
/// it: `summary.json` and the AE analysis's `ae/ae_summary.json`, which it writes last.
pub fn finished(dir: &Path) -> bool {
    ran_to_its_end(dir) && dir.join("ae/ae_summary.json").is_file()
}

/// Whether the run folder's run reached its end (its AE analysis may be missing).
fn ran_to_its_end(dir: &Path) -> bool {
    ldem_format::Summary::read(dir)
        .is_ok_and(|s| s.completed && !dir.join(ldem_format::files::CHECKPOINT_FILE).exists())
}

/// Runs the jobs not yet finished, `jobs_at_once` at a time sharing `cores`, telling `say` a
/// line per run.
pub fn run_all(
    plan: &Study,
    out: &Path,
    [jobs_at_once, cores]: [usize; 2],
    interrupt: &Arc<AtomicBool>,
    say: &(dyn Fn(&str) + Sync),
) -> Result<(), StudyError> {
    let (study, decks, cases, jobs) = (&plan.study, &plan.decks, &plan.cases, &plan.jobs);
    let todo: VecDeque<(usize, u64)> = jobs
        .iter()
        .copied()
        .filter(|&(k, s)| !finished(&run_dir(out, &cases[k], s)))
        .collect();
    let skipped = jobs.len() - todo.len();
    if skipped > 0 {
        say(&format!("{skipped} runs already finished: skipped"));
    }
    let total = todo.len();
    let threads = (cores / jobs_at_once.min(total.max(1))).max(1);
    let queue = Mutex::new(todo);
    let done = Mutex::new((0usize, Vec::<String>::new()));
    let start = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..jobs_at_once.min(total) {
            scope.spawn(|| loop {
                if interrupt.load(Ordering::Relaxed) {
                    return;
                }
                let Some((k, seed)) = queue.lock().unwrap().pop_front() else {
                    return;
                };
                let dir = run_dir(out, &cases[k], seed);
                let line =
                    match one_run(study, &decks[k], &cases[k], seed, &dir, threads, interrupt) {
                        Ok(s) => s,
                        Err(e) => format!("error: {e}"),
                    };
                let mut d = done.lock().unwrap();
                d.0 += 1;
                let left = start.elapsed().as_secs_f64() / d.0 as f64 * (total - d.0) as f64;
                say(&format!(
                    "[{}/{total}] {} seed {seed}: {line}; about {:.1} min left",
                    d.0,
                    cases[k].name,
                    left / 60.0
                ));
                if line.starts_with("error") {
                    d.1.push(format!("{} seed {seed}: {line}", cases[k].name));
                }
            });
        }
    });
    let errors = done.into_inner().unwrap().1;
    if !errors.is_empty() {
        return Err(StudyError::Failed(errors));
    }
    Ok(())
}

/// One run of the study (resumed when it has a checkpoint, skipped when it reached its end
/// before), with its AE analysis for the b-values, the folder locked throughout; returns a line
/// saying how it ended.
fn one_run(
    study: &StudyFile,
    deck: &str,
    case: &Case,
    seed: u64,
    dir: &Path,
    threads: usize,
    interrupt: &Arc<AtomicBool>,
) -> Result<String, Box<dyn std::error::Error>> {
    let _lock = FolderLock::take(dir, "a run of ldem study")?;
    let analyse = |dir: &Path| {
        ldem_ae::analyze::analyze_run(dir, &ldem_ae::analyze::AnalyzeOptions::default())
    };
    if ran_to_its_end(dir) {
        // a study stopped between the run and its analysis: the analysis alone is left
        let s = ldem_format::Summary::read(dir)?;
        return Ok(match analyse(dir) {
            Ok(_) => format!("{} before; its AE analysis made now", s.stopped_by),
            Err(e) => format!("{} before; its AE analysis failed: {e}", s.stopped_by),
        });
    }
    let model = Model::build(&Deck::parse(deck, &run_sets(study, case, seed))?)?;
    let opts = RunOptions {
        threads,
        interrupt: Some(interrupt.clone()),
        resume: dir.join(ldem_format::files::CHECKPOINT_FILE).exists(),
        ranks: None,
        folder_locked: true,
    };
    let s = run(&model, dir, &opts, &mut |_| {})?;
    if s.completed {
        let _ = analyse(dir);
    }
    let peak = s
        .channels
        .values()
        .map(|c| c.peak_force_n)
        .fold(0.0f64, f64::max);
    Ok(format!(
        "{} after {:.4e} s, peak {:.4e} N, {:.0} s",
        s.stopped_by, s.simulated_time_s, peak, s.wall_seconds
    ))
}
