//! Typed errors of the simulator library: every one names the deck key or parameter at fault.

/// An error in the deck or the model built from it.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A parameter out of its valid range: the key and what would be valid.
    #[error("{key}: {message}")]
    Invalid {
        /// The deck key, e.g. `material.poisson_ratio`.
        key: String,
        /// What is wrong and what is valid.
        message: String,
    },
    /// `K_r < 1` or a time step above the stability limit.
    #[error("unstable model: {0}")]
    Unstable(String),
    /// A node set that selects no node.
    #[error("{key}: the node set selects no node ({detail})")]
    EmptyNodeSet {
        /// The deck key of the set, e.g. `boundary[0] (top).nodes`.
        key: String,
        /// The set as given.
        detail: String,
    },
    /// The deck text could not be parsed.
    #[error("{0}")]
    Parse(String),
}

impl ModelError {
    /// Shorthand for [`ModelError::Invalid`].
    pub fn invalid(key: impl Into<String>, message: impl Into<String>) -> Self {
        ModelError::Invalid {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// An error while running or writing a run folder.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The model could not be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A file of the run folder could not be written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The cause (in the message, so not also given as the error's source: it would be
        /// printed twice).
        error: std::io::Error,
    },
}

impl RunError {
    /// The operating system's error code of an I/O error, or 0: what a process tells the
    /// others of a failure (`Solver::first_failure`).
    pub fn os_code(&self) -> i32 {
        match self {
            RunError::Io { error, .. } => error.raw_os_error().unwrap_or(0),
            RunError::Model(_) => 0,
        }
    }
}
