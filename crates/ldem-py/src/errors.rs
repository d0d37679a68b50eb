//! The exceptions of the package: `DeckError` (a `ValueError`: a deck refused, the message the
//! command line prints, naming the key) and `RunError` (a run that could not be carried out or
//! written), and the conversion of the library's errors to them.

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use std::path::Path;

create_exception!(
    _ldem,
    DeckError,
    PyValueError,
    "A deck (or study file) that ldem refuses; the message names the key and what is valid."
);
create_exception!(
    _ldem,
    RunError,
    PyRuntimeError,
    "A run that could not be carried out: a folder in use, a file that could not be written."
);

/// A refused deck or model.
pub fn deck_error(e: ldem::ModelError) -> PyErr {
    DeckError::new_err(e.to_string())
}

/// A run's error: a refused model as `DeckError`, the rest as `RunError`.
pub fn run_error(e: ldem::RunError) -> PyErr {
    match e {
        ldem::RunError::Model(m) => deck_error(m),
        other => RunError::new_err(other.to_string()),
    }
}

/// An error reading `path`, as `OSError` naming it.
pub fn io_error(path: &Path, e: std::io::Error) -> PyErr {
    PyOSError::new_err(format!("{}: {e}", path.display()))
}
