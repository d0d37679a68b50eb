//! `ldem.ae` on NumPy arrays: the features of a waveform taken as one hit, by the keys of
//! `ldem ae features --json`, the arrival pickers of `ldem ae pick` and the b-values of
//! `ldem ae bvalue` (`ldem-ae`'s definitions, vallenae's for the first two). A contiguous float64 array is read in place; any other is copied
//! once.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The samples of `signal`: the array itself when it is contiguous, else a copy in `owned`.
fn samples<'a>(signal: &'a PyReadonlyArray1<'_, f64>, owned: &'a mut Vec<f64>) -> &'a [f64] {
    let view = signal.as_array();
    match view.to_slice() {
        Some(s) => s,
        None => {
            *owned = view.to_vec();
            owned
        }
    }
}

/// The features of `signal` (its unit, sampled at `samplerate` Hz) taken as one hit above
/// `threshold` (its unit), as JSON text.
#[pyfunction]
fn features_json(
    py: Python<'_>,
    signal: PyReadonlyArray1<'_, f64>,
    samplerate: f64,
    threshold: f64,
) -> PyResult<String> {
    let mut owned = Vec::new();
    let x = samples(&signal, &mut owned);
    let f = py
        .detach(|| ldem_ae::features::hit_features(x, samplerate, threshold))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(f.to_json().to_string())
}

/// The arrival in `signal` by the picker `method` (`hinkley`, `aic`, `energy-ratio`,
/// `modified-energy-ratio`), with `alpha` (Hinkley) and `window` (energy ratios, samples):
/// its sample index and the picker's function, one value per sample.
#[pyfunction]
fn pick<'py>(
    py: Python<'py>,
    signal: PyReadonlyArray1<'_, f64>,
    method: &str,
    alpha: f64,
    window: usize,
) -> PyResult<(usize, Bound<'py, PyArray1<f64>>)> {
    use ldem_ae::pickers::PickerMethod as M;
    let m = match method {
        "hinkley" => M::Hinkley,
        "aic" => M::Aic,
        "energy-ratio" => M::EnergyRatio,
        "modified-energy-ratio" => M::ModifiedEnergyRatio,
        other => {
            return Err(PyValueError::new_err(format!(
                "method {other:?}: one of \"hinkley\", \"aic\", \"energy-ratio\", \
                 \"modified-energy-ratio\""
            )))
        }
    };
    let mut owned = Vec::new();
    let x = samples(&signal, &mut owned);
    let p = py
        .detach(|| ldem_ae::pickers::pick(x, m, alpha, window))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((p.index, p.function.into_pyarray(py)))
}

/// The b-value of `magnitudes` by `method` (`aki`, `utsu`, `tinti-mulargia`,
/// `least-squares`), binned by `delta_m`, above `mc` (none: the maximum curvature), as JSON
/// text with the keys of `ldem ae bvalue --json`.
#[pyfunction]
#[pyo3(signature = (magnitudes, method, mc, delta_m))]
fn bvalue_json(
    magnitudes: PyReadonlyArray1<'_, f64>,
    method: &str,
    mc: Option<f64>,
    delta_m: f64,
) -> PyResult<String> {
    use ldem_ae::bvalue::BMethod as B;
    let m = match method {
        "aki" => B::Aki,
        "utsu" => B::Utsu,
        "tinti-mulargia" => B::TintiMulargia,
        "least-squares" => B::LeastSquares,
        other => {
            return Err(PyValueError::new_err(format!(
                "method {other:?}: one of \"aki\", \"utsu\", \"tinti-mulargia\", \
                 \"least-squares\""
            )))
        }
    };
    let mut owned = Vec::new();
    let x = samples(&magnitudes, &mut owned);
    let (v, how) = ldem_ae::bvalue::b_of(x, m, mc, delta_m)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let json = serde_json::json!({
        "b": v.b, "sigma": v.sigma, "n": v.n, "mc": v.mc, "mc_method": how,
        "delta_m": v.delta_m, "method": m.name(),
    });
    Ok(json.to_string())
}

/// Adds the functions of this file to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(features_json, m)?)?;
    m.add_function(wrap_pyfunction!(pick, m)?)?;
    m.add_function(wrap_pyfunction!(bvalue_json, m)?)?;
    Ok(())
}
