//! b-value of the Gutenberg–Richter law and related statistics of magnitudes.
//!
//! AE convention: the magnitude of a hit is `A_dB / 20` ([`magnitude_from_db`]), i.e.
//! `log10(A / 1 µV)`; its b-value is then comparable to seismology's (amplitude, not energy).
//!
//! Estimators (as in the SeismoStats library), with `m̄` the mean of the magnitudes used, `m_c`
//! the completeness magnitude and `Δm` the binning:
//!
//! | method | b |
//! |---|---|
//! | Aki (continuous) | `log10(e) / (m̄ − m_c)` |
//! | Utsu (binned) | `log10(e) / (m̄ − (m_c − Δm/2))` |
//! | Tinti–Mulargia (binned) | `log10(p) / Δm` with `p = 1 + Δm / (m̄ − m_c)` (Aki's when `Δm = 0`) |
//! | least squares | `−slope` of `log10 N(≥m)` against `m` over the bins from `m_c` (N > 0) |
//!
//! The magnitudes used are those `>= m_c − Δm/2` (`>= m_c` when `Δm = 0`); smaller ones are
//! dropped. Uncertainty: Shi & Bolt (1982), `σ = ln(10)·b²·std(m)/sqrt(n − 1)` with the population
//! standard deviation, for the maximum-likelihood methods; the slope's standard error for least
//! squares.
//!
//! Magnitude of completeness: maximum curvature, the centre of the most populated bin of width
//! `Δm` (the lowest such bin on ties), plus an optional correction.
//!
//! Improved b-value (Shiotani): with `μ`, `σ` the mean and population standard deviation of the
//! magnitudes and `N(w)` the number `>= w`, `Ib = (log10 N(μ − α1σ) − log10 N(μ + α2σ)) /
//! ((α1 + α2)·σ)`. On magnitudes `A_dB/20` it is on the scale of b.

use serde::{Deserialize, Serialize};

use crate::AeError;

const LOG10_E: f64 = std::f64::consts::LOG10_E;

/// A b-value method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BMethod {
    /// Aki's maximum likelihood for continuous magnitudes.
    Aki,
    /// Utsu's maximum likelihood for binned magnitudes.
    Utsu,
    /// Tinti–Mulargia maximum likelihood for binned magnitudes.
    TintiMulargia,
    /// Least squares on the cumulative distribution.
    LeastSquares,
}

impl BMethod {
    /// All methods, in the order they are reported.
    pub const ALL: [BMethod; 4] = [
        BMethod::Aki,
        BMethod::Utsu,
        BMethod::TintiMulargia,
        BMethod::LeastSquares,
    ];
    /// The snake_case name used in files.
    pub fn name(self) -> &'static str {
        match self {
            BMethod::Aki => "aki",
            BMethod::Utsu => "utsu",
            BMethod::TintiMulargia => "tinti_mulargia",
            BMethod::LeastSquares => "least_squares",
        }
    }
}

/// A b-value estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BValue {
    /// The method.
    pub method: BMethod,
    /// b (dimensionless).
    pub b: f64,
    /// Its standard deviation (Shi–Bolt, or the slope's standard error for least squares; NaN
    /// when a least-squares fit has only two points).
    pub sigma: f64,
    /// Number of magnitudes used.
    pub n: usize,
    /// Completeness magnitude used.
    pub mc: f64,
    /// Binning Δm used (0 = continuous).
    pub delta_m: f64,
}

/// The b-value of the magnitudes `m` by `method`, as `ldem ae bvalue` estimates it: binned by
/// `delta_m` (none for 0), with the completeness magnitude `mc` or, when none is given, that of
/// the maximum curvature of the binned magnitudes (which needs `delta_m > 0`); Aki's continuous
/// estimator then cuts at the lower edge of that bin. Returns the estimate and how `m_c` was
/// found (`"given"` or `"maximum curvature"`).
pub fn b_of(
    m: &[f64],
    method: BMethod,
    mc: Option<f64>,
    delta_m: f64,
) -> Result<(BValue, &'static str), AeError> {
    if !(delta_m.is_finite() && delta_m >= 0.0) {
        return Err(AeError::param("delta_m", delta_m, "must be a number >= 0"));
    }
    let binned = if delta_m > 0.0 {
        bin_magnitudes(m, delta_m)?
    } else {
        m.to_vec()
    };
    let (mc_used, how) = match mc {
        Some(v) => (v, "given"),
        None if delta_m <= 0.0 => {
            let why = "none is given with delta_m = 0: the maximum curvature bins the magnitudes";
            return Err(AeError::param("mc", "none", why));
        }
        None => (
            mc_max_curvature(&binned, delta_m, 0.0)?,
            "maximum curvature",
        ),
    };
    let v = match method {
        BMethod::Aki => b_aki(
            m,
            if mc.is_some() {
                mc_used
            } else {
                mc_used - delta_m / 2.0
            },
        )?,
        other => estimate_b(&binned, mc_used, delta_m, other)?,
    };
    Ok((v, how))
}

/// AE magnitude of an amplitude in dB: `A_dB / 20`.
pub fn magnitude_from_db(amplitude_db: f64) -> f64 {
    amplitude_db / 20.0
}

/// Rounds each magnitude to the nearest multiple of `delta_m` (> 0).
pub fn bin_magnitudes(m: &[f64], delta_m: f64) -> Result<Vec<f64>, AeError> {
    if !(delta_m.is_finite() && delta_m > 0.0) {
        return Err(AeError::param("delta_m", delta_m, "must be > 0 to bin"));
    }
    Ok(m.iter().map(|v| (v / delta_m).round() * delta_m).collect())
}

fn check_mags(m: &[f64]) -> Result<(), AeError> {
    if let Some(index) = m.iter().position(|v| !v.is_finite()) {
        return Err(AeError::NonFinite {
            what: "magnitudes".into(),
            index,
        });
    }
    Ok(())
}

fn check_dm(delta_m: f64) -> Result<(), AeError> {
    if delta_m.is_finite() && delta_m >= 0.0 {
        Ok(())
    } else {
        Err(AeError::param(
            "delta_m",
            delta_m,
            "must be a finite number >= 0",
        ))
    }
}

/// The magnitudes kept for `mc` and `delta_m`: those `>= mc − Δm/2` (a 1e-9 slack absorbs the
/// rounding of binned values).
pub fn above_mc(m: &[f64], mc: f64, delta_m: f64) -> Vec<f64> {
    let cut = mc - delta_m / 2.0 - 1e-9 * (1.0 + mc.abs());
    m.iter().copied().filter(|v| *v >= cut).collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn pop_std(v: &[f64]) -> f64 {
    let mu = mean(v);
    (v.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

/// Shi & Bolt (1982) standard deviation of `b` for the magnitudes `m`:
/// `ln(10)·b²·std(m)/sqrt(n − 1)` (population std). NaN for fewer than two magnitudes.
pub fn shi_bolt_sigma(m: &[f64], b: f64) -> f64 {
    if m.len() < 2 {
        return f64::NAN;
    }
    std::f64::consts::LN_10 * b * b * pop_std(m) / ((m.len() - 1) as f64).sqrt()
}

fn selected(m: &[f64], mc: f64, delta_m: f64, what: &str) -> Result<(Vec<f64>, f64), AeError> {
    check_mags(m)?;
    check_dm(delta_m)?;
    if !mc.is_finite() {
        return Err(AeError::param("mc", mc, "must be finite"));
    }
    let used = above_mc(m, mc, delta_m);
    if used.len() < 2 {
        return Err(AeError::TooFewData {
            what: format!("{what} b-value (magnitudes >= m_c)"),
            got: used.len(),
            need: 2,
        });
    }
    if used.iter().all(|&x| x == used[0]) {
        return Err(AeError::Undefined {
            what: format!("{what} b-value"),
            reason: format!(
                "all {} magnitudes >= m_c are equal ({}): they have no distribution to fit",
                used.len(),
                used[0]
            ),
        });
    }
    let mu = mean(&used);
    Ok((used, mu))
}

fn undefined(what: &str) -> AeError {
    AeError::Undefined {
        what: format!("{what} b-value"),
        reason: "the mean magnitude does not exceed m_c".into(),
    }
}

/// Aki's estimator for continuous magnitudes, `log10(e)/(m̄ − m_c)`, on the magnitudes `>= mc`.
pub fn b_aki(m: &[f64], mc: f64) -> Result<BValue, AeError> {
    let (used, mu) = selected(m, mc, 0.0, "Aki")?;
    if mu - mc <= 0.0 {
        return Err(undefined("Aki"));
    }
    let b = LOG10_E / (mu - mc);
    Ok(BValue {
        method: BMethod::Aki,
        b,
        sigma: shi_bolt_sigma(&used, b),
        n: used.len(),
        mc,
        delta_m: 0.0,
    })
}

/// Utsu's estimator for magnitudes binned at `delta_m`: `log10(e)/(m̄ − m_c + Δm/2)`.
pub fn b_utsu(m: &[f64], mc: f64, delta_m: f64) -> Result<BValue, AeError> {
    let (used, mu) = selected(m, mc, delta_m, "Utsu")?;
    let d = mu - mc + delta_m / 2.0;
    if d <= 0.0 {
        return Err(undefined("Utsu"));
    }
    let b = LOG10_E / d;
    Ok(BValue {
        method: BMethod::Utsu,
        b,
        sigma: shi_bolt_sigma(&used, b),
        n: used.len(),
        mc,
        delta_m,
    })
}

/// Tinti–Mulargia's estimator for magnitudes binned at `delta_m` (Aki's when `delta_m = 0`).
pub fn b_tinti_mulargia(m: &[f64], mc: f64, delta_m: f64) -> Result<BValue, AeError> {
    let (used, mu) = selected(m, mc, delta_m, "Tinti-Mulargia")?;
    if mu - mc <= 0.0 {
        return Err(undefined("Tinti-Mulargia"));
    }
    let beta = if delta_m > 0.0 {
        (1.0 + delta_m / (mu - mc)).ln() / delta_m
    } else {
        1.0 / (mu - mc)
    };
    let b = beta * LOG10_E;
    Ok(BValue {
        method: BMethod::TintiMulargia,
        b,
        sigma: shi_bolt_sigma(&used, b),
        n: used.len(),
        mc,
        delta_m,
    })
}

/// Least squares on the cumulative distribution: fits `log10 N(≥m) = a − b·m`. With `Δm > 0` the
/// points are the bins `m_c + kΔm` (N counted from the bin's lower edge); with `Δm = 0` every
/// distinct magnitude is a point. Needs two points; σ (slope standard error) needs three.
pub fn b_least_squares(m: &[f64], mc: f64, delta_m: f64) -> Result<BValue, AeError> {
    let (used, _) = selected(m, mc, delta_m, "least-squares")?;
    let mut pts: Vec<(f64, f64)> = Vec::new();
    if delta_m > 0.0 {
        let top = used.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let nbins = ((top - mc) / delta_m).round().max(0.0) as usize;
        for k in 0..=nbins {
            let mk = mc + k as f64 * delta_m;
            let edge = mk - delta_m / 2.0 - 1e-9 * (1.0 + mk.abs());
            let count = used.iter().filter(|v| **v >= edge).count();
            if count > 0 {
                pts.push((mk, (count as f64).log10()));
            }
        }
    } else {
        let mut sorted = used.clone();
        sorted.sort_by(|a, b| a.total_cmp(b));
        let n = sorted.len();
        let mut i = 0;
        while i < n {
            // N(>= sorted[i]) = n − i for the first occurrence of each value.
            pts.push((sorted[i], ((n - i) as f64).log10()));
            let v = sorted[i];
            while i < n && sorted[i] == v {
                i += 1;
            }
        }
    }
    if pts.len() < 2 {
        return Err(AeError::TooFewData {
            what: "least-squares b-value (distinct magnitude bins)".into(),
            got: pts.len(),
            need: 2,
        });
    }
    let k = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / k;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / k;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sigma = if pts.len() > 2 {
        let sse: f64 = pts
            .iter()
            .map(|p| (p.1 - intercept - slope * p.0).powi(2))
            .sum();
        (sse / (k - 2.0) / sxx).sqrt()
    } else {
        f64::NAN
    };
    Ok(BValue {
        method: BMethod::LeastSquares,
        b: -slope,
        sigma,
        n: used.len(),
        mc,
        delta_m,
    })
}

/// The b-value by `method` (Aki ignores `delta_m`).
pub fn estimate_b(m: &[f64], mc: f64, delta_m: f64, method: BMethod) -> Result<BValue, AeError> {
    match method {
        BMethod::Aki => b_aki(m, mc),
        BMethod::Utsu => b_utsu(m, mc, delta_m),
        BMethod::TintiMulargia => b_tinti_mulargia(m, mc, delta_m),
        BMethod::LeastSquares => b_least_squares(m, mc, delta_m),
    }
}

/// Magnitude of completeness by maximum curvature: the centre of the most populated bin of width
/// `delta_m` (> 0), the lowest one on ties, plus `correction`.
pub fn mc_max_curvature(m: &[f64], delta_m: f64, correction: f64) -> Result<f64, AeError> {
    check_mags(m)?;
    if m.is_empty() {
        return Err(AeError::TooFewData {
            what: "magnitude of completeness".into(),
            got: 0,
            need: 1,
        });
    }
    if !(delta_m.is_finite() && delta_m > 0.0) {
        return Err(AeError::param(
            "delta_m",
            delta_m,
            "must be > 0 for the maximum curvature",
        ));
    }
    let mut bins: Vec<i64> = m.iter().map(|v| (v / delta_m).round() as i64).collect();
    bins.sort_unstable();
    let (mut best_bin, mut best_count) = (bins[0], 0usize);
    let mut i = 0;
    while i < bins.len() {
        let b = bins[i];
        let mut j = i;
        while j < bins.len() && bins[j] == b {
            j += 1;
        }
        if j - i > best_count {
            best_count = j - i;
            best_bin = b;
        }
        i = j;
    }
    Ok(best_bin as f64 * delta_m + correction)
}

/// Shiotani's improved b-value Ib with the factors `alpha1`, `alpha2` (> 0). Needs two
/// magnitudes that are not all equal and at least one magnitude `>= μ + α2σ`.
pub fn ib_value(m: &[f64], alpha1: f64, alpha2: f64) -> Result<f64, AeError> {
    check_mags(m)?;
    for (name, a) in [("alpha1", alpha1), ("alpha2", alpha2)] {
        if !(a.is_finite() && a > 0.0) {
            return Err(AeError::param(name, a, "must be a finite number > 0"));
        }
    }
    if m.len() < 2 {
        return Err(AeError::TooFewData {
            what: "Ib-value".into(),
            got: m.len(),
            need: 2,
        });
    }
    let mu = mean(m);
    let sd = pop_std(m);
    if sd <= 0.0 {
        return Err(AeError::Undefined {
            what: "Ib-value".into(),
            reason: "all magnitudes are equal".into(),
        });
    }
    let count = |w: f64| m.iter().filter(|v| **v >= w).count();
    let lo = count(mu - alpha1 * sd);
    let hi = count(mu + alpha2 * sd);
    if hi == 0 {
        return Err(AeError::Undefined {
            what: "Ib-value".into(),
            reason: "no magnitude reaches mu + alpha2 sigma".into(),
        });
    }
    Ok(((lo as f64).log10() - (hi as f64).log10()) / ((alpha1 + alpha2) * sd))
}

/// The b-value of one window of hits in time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowB {
    /// Time of the last hit of the window, s.
    pub window_end_time_s: f64,
    /// Time of the first hit of the window, s.
    pub window_start_time_s: f64,
    /// The estimate (its `n` counts the magnitudes `>= m_c` in the window).
    pub value: BValue,
}

/// b-value over sliding windows of `window` hits moved by `step` hits, in time order.
///
/// `times` (s) and `m` are per hit. With `mc = Some(..)` every window uses that completeness
/// magnitude; with `None`, each window's own maximum curvature (needs `delta_m > 0`). Windows
/// where the estimate is undefined (too few magnitudes above m_c) are left out. Fewer hits than
/// one window give an empty list.
pub fn b_value_windows(
    times: &[f64],
    m: &[f64],
    window: usize,
    step: usize,
    mc: Option<f64>,
    delta_m: f64,
    method: BMethod,
) -> Result<Vec<WindowB>, AeError> {
    if times.len() != m.len() {
        return Err(AeError::param(
            "times",
            times.len(),
            "must have one time per magnitude",
        ));
    }
    if window < 2 {
        return Err(AeError::param("window", window, "must be >= 2 hits"));
    }
    if step < 1 {
        return Err(AeError::param("step", step, "must be >= 1 hit"));
    }
    check_mags(m)?;
    let mut order: Vec<usize> = (0..m.len()).collect();
    order.sort_by(|a, b| times[*a].total_cmp(&times[*b]));
    let mut out = Vec::new();
    let mut start = 0;
    while start + window <= order.len() {
        let idx = &order[start..start + window];
        let mags: Vec<f64> = idx.iter().map(|i| m[*i]).collect();
        let mc_w = match mc {
            Some(v) => Some(v),
            None => mc_max_curvature(&mags, delta_m, 0.0).ok(),
        };
        if let Some(mc_w) = mc_w {
            if let Ok(value) = estimate_b(&mags, mc_w, delta_m, method) {
                out.push(WindowB {
                    window_end_time_s: times[idx[window - 1]],
                    window_start_time_s: times[idx[0]],
                    value,
                });
            }
        }
        start += step;
    }
    Ok(out)
}
