//! The native module `ldem._ldem` of the Python package (python/): decks, runs and run folders
//! through the library's public API, and the AE toolkit on NumPy arrays. The Python package
//! (`python/ldem/`) wraps it in the documented API. No equation of its own.

#![forbid(unsafe_code)]

mod ae;
mod deck;
mod errors;
mod folder;
mod run;
mod study;
mod watch;

use pyo3::prelude::*;

/// The module `ldem._ldem`.
#[pymodule]
fn _ldem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DeckError", py.get_type::<errors::DeckError>())?;
    m.add("RunError", py.get_type::<errors::RunError>())?;
    m.add_class::<deck::PyDeck>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(study::study, m)?)?;
    m.add_function(wrap_pyfunction!(deck::toml_text, m)?)?;
    folder::register(m)?;
    ae::register(m)?;
    Ok(())
}
