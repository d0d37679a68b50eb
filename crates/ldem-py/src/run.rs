//! `ldem.run`: a deck run into its folder as `ldem run` runs it — the folder locked from
//! before the model is built, the stale results of an earlier run removed, the run, its AE
//! analysis and its report — on a thread of its own (`crate::watch`), the GIL released while it
//! steps. The progress callback is called about twice a second: a KeyboardInterrupt (Ctrl-C, or
//! raised by the callback) stops the run as Ctrl-C stops `ldem run`, and is raised once the
//! folder is closed.

use crate::deck::PyDeck;
use crate::errors::{deck_error, run_error};
use crate::watch::Raised;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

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
    let raised = Raised::new(&interrupt);
    let mut tick = |p: &ldem::Progress| {
        if let Some(f) = &progress {
            raised.call(|py| f.call1(py, (p.step, p.steps, p.time)).map(|_| ()));
        }
    };
    let summary = raised.run(py, || {
        let summary = ldem::run(&model, &out, &opts, &mut tick)?;
        if report {
            analyse_and_report(&out);
        }
        Ok::<_, ldem::RunError>(summary)
    })?;
    let summary = summary.map_err(run_error)?;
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
    if ldem::format::files::holds_other_files(out) {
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
    let _ = ldem::analyze_as_the_deck_says(out, &ldem_ae::analyze::AnalyzeOptions::default());
    let _ = ldem_report::report(out, &ldem_report::ReportOptions::default());
}
