//! The errors of reading a run folder's files: each names the file and what is wrong.

/// A file of the run folder that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file could not be read from disk.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        error: std::io::Error,
    },
    /// The file is not what the format says.
    #[error("{file}: {why}")]
    Invalid {
        /// The file's name in the run folder.
        file: String,
        /// What is wrong with it.
        why: String,
    },
    /// The file was written by a newer ldem, in a format this one cannot read.
    #[error(
        "{file} is of format version {found}, newer than the version {ours} this ldem reads: \
         read it with the ldem that wrote it, or a newer one"
    )]
    Newer {
        /// The file's name in the run folder.
        file: String,
        /// Its `format_version`.
        found: String,
        /// This build's [`crate::FORMAT_VERSION`].
        ours: String,
    },
}
