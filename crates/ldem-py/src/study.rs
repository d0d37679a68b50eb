//! `ldem.study`: a study file run as `ldem study` runs it — the runs not yet finished, several
//! at a time sharing the cores, then `study.csv`, `summary.csv` and the study's report — on a
//! thread of its own (`crate::watch`); Ctrl-C stops the runs at their checkpoints, as in
//! `ldem study`, and is raised once they have stopped.

use crate::errors::{DeckError, RunError};
use crate::watch::Raised;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Runs the study of the file `file` into `out`, `jobs` runs at a time on `cores` cores (0: all
/// of them), telling `say(line)` a line per run; then writes its tables and, with `report`,
/// its report. Returns the rows of `study.csv`.
#[pyfunction]
#[pyo3(signature = (file, out, jobs = 1, cores = 0, report = true, say = None))]
pub fn study(
    py: Python<'_>,
    file: PathBuf,
    out: PathBuf,
    jobs: usize,
    cores: usize,
    report: bool,
    say: Option<Py<PyAny>>,
) -> PyResult<usize> {
    let plan = ldem::Study::load(&file).map_err(|e| match e {
        ldem::StudyError::Io { .. } => RunError::new_err(e.to_string()),
        other => DeckError::new_err(other.to_string()),
    })?;
    if jobs == 0 {
        return Err(DeckError::new_err(
            "jobs = 0: give the number of runs at a time, 1 or more",
        ));
    }
    let cores = match cores {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    std::fs::create_dir_all(&out).map_err(|e| crate::errors::io_error(&out, e))?;
    let interrupt = Arc::new(AtomicBool::new(false));
    let raised = Raised::new(&interrupt);
    let tell = |line: &str| {
        if let Some(f) = &say {
            raised.call(|py| f.call1(py, (line,)).map(|_| ()));
        }
    };
    let rows = raised.run(py, || {
        let rows = ldem::run_study(&plan, &out, [jobs, cores], &interrupt, &tell)?;
        if report && !interrupt.load(std::sync::atomic::Ordering::Relaxed) {
            let opts = ldem_report::ReportOptions::default();
            ldem_report::study_report(&out, &plan.title(), &opts)
                .map_err(|e| ldem::StudyError::Invalid(format!("the study's report: {e}")))?;
        }
        Ok::<_, ldem::StudyError>(rows)
    })?;
    rows.map_err(|e| RunError::new_err(e.to_string()))
}
