//! A study (`ldem study STUDY.toml`, docs/user-guide.md, "Run a study"): one deck run for every
//! seed and every combination of the varied keys, each into `OUT/<case>/seed-<n>/`, several
//! runs at a time sharing the cores; finished runs are skipped and interrupted ones resumed from
//! their checkpoints; then `OUT/study.csv` (one row per run) and `OUT/summary.csv` (per case and
//! metric: n, mean, standard deviation, CV and the 95 % confidence interval of the mean,
//! Student's t). The plan of the runs is [`plan`], their running `runner`, the tables
//! `table`. No equation of the paper.

pub mod plan;
pub(crate) mod runner;
pub(crate) mod table;

use crate::error::ModelError;

/// Why a study could not be planned, run or tabulated; each names the file, case or run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A file could not be read or written.
    #[error("{context}: {error}")]
    Io {
        /// What was being done, with the file.
        context: String,
        /// Why it failed.
        error: std::io::Error,
    },
    /// The study file is not a valid study.
    #[error("{0}")]
    Invalid(String),
    /// A run's deck is not a valid deck.
    #[error("{context}: {error}")]
    Deck {
        /// The case, seed and study file.
        context: String,
        /// What is wrong with the deck.
        error: ModelError,
    },
    /// Runs that failed, each with why.
    #[error("{} runs failed:\n  {}", .0.len(), .0.join("\n  "))]
    Failed(Vec<String>),
}

/// Runs the study's runs not yet finished into `out`, `jobs_at_once` at a time sharing `cores`
/// (a line per run to `say`), then writes `out/study.csv` and `out/summary.csv` of every run
/// that has a summary; returns the rows of `study.csv`. A run that fails does not stop the
/// others; the failures are returned once they have all ended, and no table is written then.
pub fn run_study(
    plan: &plan::Study,
    out: &std::path::Path,
    [jobs_at_once, cores]: [usize; 2],
    interrupt: &std::sync::Arc<std::sync::atomic::AtomicBool>,
    say: &(dyn Fn(&str) + Sync),
) -> Result<usize, StudyError> {
    runner::run_all(plan, out, [jobs_at_once, cores], interrupt, say)?;
    table::write(
        out,
        &plan::study_keys(&plan.study),
        &plan::cases_values(&plan.cases),
        &plan.jobs,
        |k, s| plan::run_dir(out, &plan.cases[k], s),
    )
}
