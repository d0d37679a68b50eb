//! The error type of the crate: every failure names the file, column or parameter at fault.

use std::path::PathBuf;

/// Errors of the AE analysis. None of the crate's functions panics on bad input; they return one
/// of these instead.
#[derive(Debug, thiserror::Error)]
pub enum AeError {
    /// A file could not be opened, read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        error: std::io::Error,
    },
    /// A CSV file is malformed (the CSV parser's message).
    #[error("{path}: malformed CSV: {message}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// A required column is missing from a CSV file.
    #[error("{path}: missing column `{column}` (columns found: {found})")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column that was expected.
        column: String,
        /// The header that was found, comma separated.
        found: String,
    },
    /// A cell could not be parsed or is not finite.
    #[error("{path}: line {line}, column `{column}`: invalid value `{value}` ({reason})")]
    BadValue {
        /// The file.
        path: PathBuf,
        /// 1-based line number in the file (the header is line 1).
        line: usize,
        /// The column's name.
        column: String,
        /// The text of the cell.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The time column is not uniformly sampled or not increasing.
    #[error("{path}: column `time_s` is not uniformly sampled near line {line} (step {step_s} s, mean step {mean_step_s} s)")]
    NonUniformSampling {
        /// The file.
        path: PathBuf,
        /// 1-based line number where the step deviates.
        line: usize,
        /// The offending step, s.
        step_s: f64,
        /// The mean step of the file, s.
        mean_step_s: f64,
    },
    /// A named channel is not in the file.
    #[error("{path}: no channel `{channel}` (channels: {available})")]
    ChannelNotFound {
        /// The file.
        path: PathBuf,
        /// The channel asked for.
        channel: String,
        /// The channels present, comma separated.
        available: String,
    },
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name (as the command line or the options struct spells it).
        name: String,
        /// Its value, as text.
        value: String,
        /// What would be valid.
        reason: String,
    },
    /// Not enough data for the computation asked for.
    #[error("not enough data for {what}: {got} given, at least {need} needed")]
    TooFewData {
        /// What was being computed.
        what: String,
        /// How many items were given.
        got: usize,
        /// How many are needed.
        need: usize,
    },
    /// A sample of a signal is NaN or infinite.
    #[error("{what}: sample {index} is not finite")]
    NonFinite {
        /// Which signal.
        what: String,
        /// 0-based index of the sample.
        index: usize,
    },
    /// The signal never reaches the threshold (no hit).
    #[error("the signal never reaches the threshold {threshold} (peak |x| = {peak})")]
    ThresholdNotCrossed {
        /// The threshold, in the signal's units.
        threshold: f64,
        /// The signal's peak absolute value, in the signal's units.
        peak: f64,
    },
    /// A statistic is undefined for these data (e.g. all magnitudes equal to m_c).
    #[error("{what} is undefined: {reason}")]
    Undefined {
        /// The statistic.
        what: String,
        /// Why.
        reason: String,
    },
    /// The sensor geometry does not determine a source.
    #[error("source location failed: {reason}")]
    Location {
        /// Why.
        reason: String,
    },
    /// Neither input of a run-folder analysis exists.
    #[error("{dir}: nothing to analyse: neither sensors.csv nor events.csv is there")]
    NothingToAnalyse {
        /// The run folder.
        dir: PathBuf,
    },
}

impl AeError {
    /// Shorthand for [`AeError::InvalidParameter`].
    pub fn param(name: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        AeError::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}
