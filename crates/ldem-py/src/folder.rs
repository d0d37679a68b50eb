//! Reading a run folder for `ldem.RunFolder`, through `ldem-format`: its JSON files as text
//! (their format version checked) and its CSV files as columns, numbers as NumPy arrays (moved,
//! not copied), text columns as lists of str. No parser of its own.

use crate::errors::RunError;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The text of the JSON file `name` of the folder `dir`, its format version checked (a newer
/// major version is refused, naming both).
#[pyfunction]
fn read_json(dir: PathBuf, name: &str) -> PyResult<String> {
    let value = ldem::format::json::read_value(&dir.join(name), name)
        .map_err(|e| RunError::new_err(e.to_string()))?;
    Ok(value.to_string())
}

/// The CSV file `name` of the folder `dir`: a dict of its columns in order (the columns
/// `text` as lists of str, the others as float arrays, NaN where a field is not a number),
/// and the problems met reading it (rows cut short by a killed run are left out and said).
#[pyfunction]
#[pyo3(signature = (dir, name, text = Vec::new()))]
fn read_table<'py>(
    py: Python<'py>,
    dir: PathBuf,
    name: &str,
    text: Vec<String>,
) -> PyResult<(Bound<'py, PyDict>, Vec<String>)> {
    let text: Vec<&str> = text.iter().map(String::as_str).collect();
    let loaded = ldem::format::read_csv(&dir, name, &text, &[]);
    let Some(table) = loaded.table else {
        return Err(RunError::new_err(format!(
            "{}: {}",
            dir.display(),
            loaded.problems.join("; ")
        )));
    };
    let columns = PyDict::new(py);
    for ((name, col), words) in table.names.into_iter().zip(table.cols).zip(table.text) {
        match words {
            Some(w) => columns.set_item(name, w)?,
            None => columns.set_item(name, col.into_pyarray(py))?,
        }
    }
    Ok((columns, loaded.problems))
}

/// Draws the report of the run folder `dir` (`ldem report DIR`); returns the figures drawn
/// and the problems met.
#[pyfunction]
fn report(py: Python<'_>, dir: PathBuf) -> PyResult<(Vec<String>, Vec<String>)> {
    let _lock = ldem::FolderLock::take(&dir, "ldem report in Python")
        .map_err(|e| RunError::new_err(e.to_string()))?;
    let drawn = py
        .detach(|| ldem_report::report(&dir, &ldem_report::ReportOptions::default()))
        .map_err(|e| RunError::new_err(e.to_string()))?;
    let names = drawn.figures.iter().map(|f| f.name.clone()).collect();
    Ok((names, drawn.problems))
}

/// Adds the functions of this file to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_json, m)?)?;
    m.add_function(wrap_pyfunction!(read_table, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    Ok(())
}
