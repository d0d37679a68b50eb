//! Reading a run folder for `ldem.RunFolder`, through `ldem-format` and `ldem-vtk`: its JSON
//! files as text (their format version checked), its CSV files as columns (numbers as NumPy
//! arrays, moved, not copied; text columns as lists of str) and its snapshots as arrays. No
//! parser of its own.

use crate::errors::RunError;
use numpy::{IntoPyArray, PyArrayMethods};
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
/// `text`, or all of them for `["*"]`, as lists of str, the others as float arrays, NaN where a
/// field is not a number),
/// and the problems met reading it (rows cut short by a killed run are left out and said).
#[pyfunction]
#[pyo3(signature = (dir, name, text = Vec::new()))]
fn read_table<'py>(
    py: Python<'py>,
    dir: PathBuf,
    name: &str,
    text: Vec<String>,
) -> PyResult<(Bound<'py, PyDict>, Vec<String>)> {
    // `["*"]` is `ldem::format::ALL_COLUMNS`: every column as text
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

/// The snapshots of the folder `dir` (`snapshots.pvd`): `(time_s, file)` of each, in order.
#[pyfunction]
fn read_pvd(dir: PathBuf) -> PyResult<Vec<(f64, String)>> {
    ldem_vtk::read_pvd(&dir.join("snapshots.pvd")).map_err(|e| RunError::new_err(e.to_string()))
}

/// The arrays of one snapshot (`.vtu`): the points (n × 3), the bars (m × 2 node indices) and
/// the point and cell data by name (one column a value, or n × components).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn read_vtu<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyDict>,
    Bound<'py, PyDict>,
)> {
    let mesh = py
        .detach(|| ldem_vtk::read_vtu(&path))
        .map_err(|e| RunError::new_err(e.to_string()))?;
    let rows = |values: Vec<f64>, width: usize| -> PyResult<Bound<'py, PyAny>> {
        let n = values.len() / width.max(1);
        let flat = values.into_pyarray(py);
        Ok(if width == 1 {
            flat.into_any()
        } else {
            flat.reshape([n, width])?.into_any()
        })
    };
    let points = rows(mesh.points.into_iter().flatten().collect(), 3)?;
    let flat: Vec<u32> = mesh.lines.into_iter().flatten().collect();
    let m = flat.len() / 2;
    let bars = flat.into_pyarray(py).reshape([m, 2])?.into_any();
    let fields = |list: Vec<ldem_vtk::OwnedField>| -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in list {
            d.set_item(f.name, rows(f.values, f.components)?)?;
        }
        Ok(d)
    };
    Ok((
        points,
        bars,
        fields(mesh.point_fields)?,
        fields(mesh.cell_fields)?,
    ))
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
    m.add_function(wrap_pyfunction!(read_pvd, m)?)?;
    m.add_function(wrap_pyfunction!(read_vtu, m)?)?;
    Ok(())
}
