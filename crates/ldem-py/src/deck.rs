//! `ldem.Deck`: a deck's TOML text and its `--set` overrides, checked as `ldem run` checks
//! them; the conversion of a Python value to the TOML value an override gives.

use crate::errors::{deck_error, io_error};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;

/// A deck: its TOML text and the overrides set on it (`--set KEY=VALUE`), each checked when it
/// is set.
#[pyclass(module = "ldem._ldem", name = "Deck", from_py_object)]
#[derive(Clone)]
pub struct PyDeck {
    /// The deck's text as given.
    pub text: String,
    /// The overrides, in the order they were set.
    pub sets: Vec<String>,
}

impl PyDeck {
    /// The deck checked: parsed with its overrides and range-checked.
    pub fn deck(&self) -> PyResult<ldem::Deck> {
        ldem::Deck::parse(&self.text, &self.sets).map_err(deck_error)
    }
}

#[pymethods]
impl PyDeck {
    /// The deck of the TOML text `text`.
    #[staticmethod]
    fn from_toml(text: String) -> PyResult<PyDeck> {
        let d = PyDeck {
            text,
            sets: Vec::new(),
        };
        d.deck()?;
        Ok(d)
    }

    /// The deck of the file `path` (at most 16 MiB).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<PyDeck> {
        let text = ldem::deck::read_input(&path).map_err(|e| io_error(&path, e))?;
        PyDeck::from_toml(text).map_err(|e| Python::attach(|py| deck_error_in(py, &path, e)))
    }

    /// The deck of the preset `name` (`ldem preset list`).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<PyDeck> {
        let preset = ldem::presets::find(name).ok_or_else(|| {
            let names: Vec<&str> = ldem::presets::all().iter().map(|p| p.name).collect();
            deck_error(ldem::ModelError::Parse(format!(
                "no preset named \"{name}\"; the presets are {}",
                names.join(", ")
            )))
        })?;
        PyDeck::from_toml(preset.text)
    }

    /// Sets `key` to `value` as `--set KEY=VALUE` does (a number, a string, a bool, a list or
    /// a dict of them); the deck is checked again, and left as it was if it is refused.
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let literal = toml_value(value)?.to_string();
        self.set_override(&format!("{key}={literal}"))
    }

    /// Sets an override given as `--set` takes it, `KEY=VALUE` (the value read as TOML, else
    /// as a string); the deck is checked again, and left as it was if it is refused.
    fn set_override(&mut self, assignment: &str) -> PyResult<()> {
        let mut sets = self.sets.clone();
        sets.push(assignment.to_string());
        ldem::Deck::parse(&self.text, &sets).map_err(deck_error)?;
        self.sets = sets;
        Ok(())
    }

    /// The overrides set so far, as `KEY=VALUE`.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.sets.clone()
    }

    /// The deck as it runs, overrides included, as TOML (what `deck.toml` of a run holds).
    fn to_toml(&self) -> PyResult<String> {
        Ok(self.deck()?.to_toml())
    }

    /// The derived model (`model.json`) as JSON text: the model is built and checked.
    fn check_json(&self) -> PyResult<String> {
        let deck = self.deck()?;
        ldem::check_size_shared(&deck, [1, 1]).map_err(deck_error)?;
        let model = ldem::Model::build(&deck).map_err(deck_error)?;
        let json = ldem::derived_model(&model).to_json();
        Ok(serde_json::to_string_pretty(&json).unwrap_or_default())
    }

    fn __repr__(&self) -> String {
        let title = self.deck().map(|d| d.title).unwrap_or_default();
        format!("Deck({title:?}, {} overrides)", self.sets.len())
    }
}

/// The TOML text of a dict of TOML values (a study file given as a dict).
#[pyfunction]
pub fn toml_text(keys: &Bound<'_, PyDict>) -> PyResult<String> {
    match toml_value(keys.as_any())? {
        toml::Value::Table(t) => {
            Ok(toml::to_string(&t).map_err(|e| PyTypeError::new_err(e.to_string()))?)
        }
        _ => Err(PyTypeError::new_err("a dict of str keys")),
    }
}

/// A refusal of the deck of the file `path`, naming it.
fn deck_error_in(py: Python<'_>, path: &std::path::Path, e: PyErr) -> PyErr {
    let message = e.value(py).to_string();
    crate::errors::DeckError::new_err(format!("in {}: {message}", path.display()))
}

/// The TOML value of a Python value: a bool, an int, a float (NaN and infinities as TOML's
/// `nan` and `inf`), a str, a list or tuple, or a dict with str keys.
pub fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> = v.try_iter()?.map(|i| toml_value(&i?)).collect();
        return Ok(toml::Value::Array(items?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, toml_value(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    Err(PyTypeError::new_err(format!(
        "a deck value is a bool, int, float, str, list or dict, not {}",
        v.get_type().name()?
    )))
}
