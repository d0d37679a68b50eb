//! What a run ends with: why it stopped ([`Stop`]) and `summary.json` (docs/files.md; its
//! structure is `ldem_format::Summary`), written atomically.

use crate::error::RunError;
use crate::run::output::io_error;
use ldem_format::Summary;
use std::path::Path;

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// It reached its duration.
    Duration,
    /// Its load fell below `failure_load_fraction` of the peak.
    Failure,
    /// Ctrl-C, SIGTERM or SIGHUP.
    Interrupt,
    /// The run-health check stopped it.
    Instability,
}

impl Stop {
    /// The word of `summary.json`'s `stopped_by`.
    pub fn as_str(self) -> &'static str {
        match self {
            Stop::Duration => "duration",
            Stop::Failure => "failure",
            Stop::Interrupt => "interrupt",
            Stop::Instability => "instability",
        }
    }
}

/// Writes `summary.json` atomically: to a temporary file, then renamed over it, so that a
/// crash or a full disk leaves the previous summary whole, never a half-written one.
pub(crate) fn write_summary(summary: &Summary, dir: &Path) -> Result<(), RunError> {
    (summary.write(dir)).map_err(|e| io_error(&dir.join("summary.json"), e))
}
