//! `ldem.ae` on NumPy arrays: the features of a waveform taken as one hit, by the keys of
//! `ldem ae features --json`, the hits of `ldem ae hits`, the arrival pickers of `ldem ae pick`,
//! the b-values of `ldem ae bvalue` and the source location of `ldem ae locate` (`ldem-ae`'s
//! definitions, vallenae's for features and pickers). A contiguous float64 array is read in place; any other is copied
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

/// The method named `method` among `methods`, or a `ValueError` listing them.
fn named<T: Copy>(method: &str, methods: &[(&str, T)]) -> PyResult<T> {
    match methods.iter().find(|(n, _)| *n == method) {
        Some((_, m)) => Ok(*m),
        None => {
            let names: Vec<String> = methods.iter().map(|(n, _)| format!("{n:?}")).collect();
            Err(PyValueError::new_err(format!(
                "method {method:?}: one of {}",
                names.join(", ")
            )))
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
    let m = named(
        method,
        &[
            ("hinkley", M::Hinkley),
            ("aic", M::Aic),
            ("energy-ratio", M::EnergyRatio),
            ("modified-energy-ratio", M::ModifiedEnergyRatio),
        ],
    )?;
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
    let m = named(
        method,
        &[
            ("aki", B::Aki),
            ("utsu", B::Utsu),
            ("tinti-mulargia", B::TintiMulargia),
            ("least-squares", B::LeastSquares),
        ],
    )?;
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

/// The hits of the continuous `signal` (sampled at `samplerate` Hz, starting at `t0` s) above
/// `threshold` with the hit definition, lockout and maximum times `hdt`, `hlt`, `max_duration`
/// (s), the peak definition time `pdt` (none: the hit's largest peak) and the floating
/// threshold `floating = (factor, window_s)` (none: fixed), as `ldem ae hits` finds them: a
/// dict of columns (the keys of `ldem ae hits --json`).
#[pyfunction]
#[pyo3(signature = (signal, samplerate, threshold, hdt, hlt, max_duration, pdt, floating, t0))]
#[allow(clippy::too_many_arguments)]
fn hits<'py>(
    py: Python<'py>,
    signal: PyReadonlyArray1<'_, f64>,
    samplerate: f64,
    threshold: f64,
    hdt: f64,
    hlt: f64,
    max_duration: f64,
    pdt: Option<f64>,
    floating: Option<(f64, f64)>,
    t0: f64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let params = ldem_ae::hits::HitParams {
        threshold,
        hdt_s: hdt,
        hlt_s: hlt,
        max_duration_s: max_duration,
        pdt_s: pdt,
        floating: floating.map(|(factor, window_s)| ldem_ae::hits::Floating { factor, window_s }),
    };
    let mut owned = Vec::new();
    let x = samples(&signal, &mut owned);
    let found = py
        .detach(|| ldem_ae::hits::detect_hits(x, samplerate, &params))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let rows: Vec<serde_json::Value> = (found.iter().enumerate())
        .map(|(i, h)| {
            let mut v = h.features.to_json();
            v["hit"] = (i + 1).into();
            v["start_index"] = h.start_index.into();
            v["end_index"] = h.end_index.into();
            v["time_s"] = (t0 + h.start_index as f64 / samplerate).into();
            v["threshold"] = h.threshold.into();
            v["ended_by"] = serde_json::to_value(h.ended_by).unwrap_or_default();
            v
        })
        .collect();
    let columns = pyo3::types::PyDict::new(py);
    let keys = ["hit", "start_index", "end_index", "time_s", "threshold"];
    let features = ldem_ae::features::HitFeatures::default().to_json();
    let numeric = keys.iter().copied().chain(
        features
            .as_object()
            .into_iter()
            .flatten()
            .map(|(k, _)| k.as_str()),
    );
    for key in numeric {
        let col: Vec<f64> = rows
            .iter()
            .map(|r| r[key].as_f64().unwrap_or(f64::NAN))
            .collect();
        columns.set_item(key, col.into_pyarray(py))?;
    }
    let ended: Vec<String> = rows
        .iter()
        .map(|r| r["ended_by"].as_str().unwrap_or("").into())
        .collect();
    columns.set_item("ended_by", ended)?;
    Ok(columns)
}

/// The source of the arrivals `arrivals` (s) at the sensors `sensors` (n × 2 or n × 3, m) for
/// a wave speed `speed` (m/s), as `ldem ae locate` finds it, as JSON text (its keys: `x_m`,
/// `y_m`, `z_m` in 3-D, `origin_time_s`, `residual_s`).
#[pyfunction]
fn locate_json(
    sensors: numpy::PyReadonlyArray2<'_, f64>,
    arrivals: PyReadonlyArray1<'_, f64>,
    speed: f64,
) -> PyResult<String> {
    let s = sensors.as_array();
    let mut owned = Vec::new();
    let times = samples(&arrivals, &mut owned);
    let bad = |e: ldem_ae::AeError| PyValueError::new_err(e.to_string());
    let json = match s.ncols() {
        2 => {
            let p: Vec<[f64; 2]> = s.rows().into_iter().map(|r| [r[0], r[1]]).collect();
            let l = ldem_ae::locate::locate(&p, times, speed).map_err(bad)?;
            serde_json::json!({"x_m": l.position[0], "y_m": l.position[1],
                "origin_time_s": l.origin_time_s, "residual_s": l.residual_s})
        }
        3 => {
            let p: Vec<[f64; 3]> = s.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
            let l = ldem_ae::locate::locate(&p, times, speed).map_err(bad)?;
            serde_json::json!({"x_m": l.position[0], "y_m": l.position[1], "z_m": l.position[2],
                "origin_time_s": l.origin_time_s, "residual_s": l.residual_s})
        }
        n => {
            return Err(PyValueError::new_err(format!(
                "sensors: one row per sensor of 2 or 3 coordinates (m), not {n}"
            )))
        }
    };
    Ok(json.to_string())
}

/// The records of a Vallen `.pridb` as JSON text (that of `ldem ae read --json`).
#[pyfunction]
fn read_pridb_json(py: Python<'_>, path: std::path::PathBuf) -> PyResult<String> {
    let file = py
        .detach(|| ldem_ae::vallen::pridb::read(&path))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(file.to_json().to_string())
}

/// The features of a Vallen `.trfdb` as JSON text (that of `ldem ae read --json`).
#[pyfunction]
fn read_trfdb_json(py: Python<'_>, path: std::path::PathBuf) -> PyResult<String> {
    let records = py
        .detach(|| ldem_ae::vallen::trfdb::read(&path))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(ldem_ae::vallen::trfdb::to_json(&records).to_string())
}

/// The records of a Vallen `.tradb` (only that of `trai` when given): each record's fields as
/// JSON text and, with `samples`, its samples in volts as an array.
#[pyfunction]
#[pyo3(signature = (path, trai = None, samples = true))]
fn read_tradb<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    trai: Option<i64>,
    samples: bool,
) -> PyResult<Vec<(String, Bound<'py, PyArray1<f64>>)>> {
    let mut out = Vec::new();
    let read = py.detach(|| {
        let mut kept = Vec::new();
        ldem_ae::vallen::tradb::for_each_record(&path, samples, |r, x| {
            if trai.is_none_or(|t| t == r.trai) {
                kept.push((serde_json::json!(r).to_string(), x));
            }
            Ok(())
        })
        .map(|_| kept)
    });
    for (text, x) in read.map_err(|e| PyValueError::new_err(e.to_string()))? {
        out.push((text, x.into_pyarray(py)));
    }
    Ok(out)
}

/// Adds the functions of this file to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(features_json, m)?)?;
    m.add_function(wrap_pyfunction!(pick, m)?)?;
    m.add_function(wrap_pyfunction!(bvalue_json, m)?)?;
    m.add_function(wrap_pyfunction!(hits, m)?)?;
    m.add_function(wrap_pyfunction!(locate_json, m)?)?;
    m.add_function(wrap_pyfunction!(read_pridb_json, m)?)?;
    m.add_function(wrap_pyfunction!(read_tradb, m)?)?;
    m.add_function(wrap_pyfunction!(read_trfdb_json, m)?)?;
    let floating = ldem_ae::analyze::DEFAULT_FLOATING;
    m.add("DEFAULT_HDT_S", ldem_ae::analyze::DEFAULT_HDT_S)?;
    m.add("DEFAULT_HLT_S", ldem_ae::analyze::DEFAULT_HLT_S)?;
    let max = ldem_ae::analyze::AnalyzeOptions::default().max_duration_s;
    m.add("DEFAULT_MAX_DURATION_S", max)?;
    m.add("DEFAULT_FLOATING", (floating.factor, floating.window_s))?;
    Ok(())
}
