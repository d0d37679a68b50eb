//! `ldem.run`: a deck run into its folder as `ldem run` runs it — the folder locked from
//! before the model is built, the stale results of an earlier run removed, the run, its AE
//! analysis and its report — on a thread of its own, the GIL released while it steps. The
//! progress callback is called about twice a second, Ctrl-C taken every 20 ms: a
//! KeyboardInterrupt (from Python's SIGINT handler or raised by the callback) stops the run as
//! Ctrl-C stops `ldem run`, and is raised once the folder is closed.

use crate::deck::PyDeck;
use crate::errors::{deck_error, run_error};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// Runs `deck` (or, with `resume`, the folder's own `deck.toml`) into `out` on `threads`
/// worker threads (0: all cores); `progress(step, steps, time_s)` is called about twice a
/// second. Returns the `summary.json` text.
#[pyfunction]
#[pyo3(signature = (deck, out, threads = 0, resume = false, progress = None, report = true))]
pub fn run(
    py: Python<'_>,
    deck: Option<PyDeck>,
    out: PathBuf,
    threads: usize,
    resume: bool,
    progress: Option<Py<PyAny>>,
    report: bool,
) -> PyResult<String> {
    let _lock = ldem::FolderLock::take(&out, "ldem in Python").map_err(run_error)?;
    let deck = match (resume, deck) {
        (true, _) => folder_deck(&out)?,
        (false, Some(d)) => d.deck()?,
        (false, None) => return Err(crate::errors::DeckError::new_err("give a deck to run")),
    };
    ldem::check_size_shared(&deck, [1, 1]).map_err(deck_error)?;
    let model = py
        .detach(|| ldem::Model::build(&deck))
        .map_err(deck_error)?;
    if !resume {
        clear_results(&out)?;
    }
    let interrupt = Arc::new(AtomicBool::new(false));
    let opts = ldem::RunOptions {
        threads,
        interrupt: Some(interrupt.clone()),
        resume,
        ranks: None,
        folder_locked: true,
    };
    let raised: Mutex<Option<PyErr>> = Mutex::new(None);
    let keep = |e: PyErr| {
        interrupt.store(true, Ordering::Relaxed);
        raised
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get_or_insert(e);
    };
    let mut tick = |p: &ldem::Progress| {
        if let Some(f) = &progress {
            Python::attach(|py| f.call1(py, (p.step, p.steps, p.time)).map(|_| ()))
                .unwrap_or_else(keep);
        }
    };
    // the run steps on a thread of its own; this one, Python's, waits for it with the GIL let
    // go, and takes Ctrl-C between waits (Python sees its signals on its main thread only)
    let summary = std::thread::scope(|s| {
        let stepping = s.spawn(|| {
            let summary = ldem::run(&model, &out, &opts, &mut tick)?;
            if report {
                analyse_and_report(&out);
            }
            Ok::<_, ldem::RunError>(summary)
        });
        while !stepping.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(20)));
            py.check_signals().unwrap_or_else(keep);
        }
        stepping.join()
    });
    let summary = match summary {
        Ok(s) => s.map_err(run_error)?,
        Err(_) => {
            return Err(crate::errors::RunError::new_err(
                "the run's thread panicked",
            ))
        }
    };
    if let Some(e) = raised.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    Ok(serde_json::to_string_pretty(&summary).unwrap_or_default())
}

/// The deck of a run folder (`deck.toml`: the deck as it ran, overrides included).
fn folder_deck(out: &Path) -> PyResult<ldem::Deck> {
    let path = out.join("deck.toml");
    let text = ldem::deck::read_input(&path).map_err(|e| crate::errors::io_error(&path, e))?;
    ldem::Deck::parse(&text, &[]).map_err(deck_error)
}

/// Refuses a folder of other files, as `ldem run` does without `--overwrite`, and removes the
/// figures and AE files of an earlier run by their names.
fn clear_results(out: &Path) -> PyResult<()> {
    let entries = std::fs::read_dir(out).map_err(|e| crate::errors::io_error(out, e))?;
    let others = entries.flatten().any(|e| e.file_name() != ldem::LOCK_FILE);
    if others && !ldem::format::files::is_run_folder(out) {
        return Err(crate::errors::RunError::new_err(format!(
            "{}: the folder is not empty and holds no ldem run (no summary.json or \
             model.json); give another folder",
            out.display()
        )));
    }
    let plots = out.join("plots");
    ldem_report::remove_figures(&plots);
    let _ = std::fs::remove_dir(&plots); // only if nothing else is left in it
    ldem_ae::analyze::remove_outputs(out).map_err(|e| crate::errors::io_error(out, e))
}

/// The run's AE analysis and report, as `ldem run` makes them; a failure of either is left to
/// the folder's files to tell (`ldem ae analyze`, `ldem report` redo them).
fn analyse_and_report(out: &Path) {
    let _ = ldem_ae::analyze::analyze_run(out, &ldem_ae::analyze::AnalyzeOptions::default());
    let _ = ldem_report::report(out, &ldem_report::ReportOptions::default());
}
