//! `ldem.ae` on NumPy arrays: the features of a waveform taken as one hit, by the keys of
//! `ldem ae features --json` (`ldem-ae`'s definitions, vallenae's). A contiguous float64 array
//! is read in place; any other is copied once.

use numpy::PyReadonlyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The features of `signal` (its unit, sampled at `samplerate` Hz) taken as one hit above
/// `threshold` (its unit), as JSON text.
#[pyfunction]
fn features_json(
    py: Python<'_>,
    signal: PyReadonlyArray1<'_, f64>,
    samplerate: f64,
    threshold: f64,
) -> PyResult<String> {
    let view = signal.as_array();
    let owned;
    let x: &[f64] = match view.as_slice() {
        Some(s) => s,
        None => {
            owned = view.to_vec();
            &owned
        }
    };
    let f = py
        .detach(|| ldem_ae::features::hit_features(x, samplerate, threshold))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(f.to_json().to_string())
}

/// Adds the functions of this file to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(features_json, m)?)?;
    Ok(())
}
