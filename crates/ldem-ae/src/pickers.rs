//! Arrival-time pickers: Hinkley criterion, Akaike information criterion (AIC), energy ratio and
//! modified energy ratio, with the definitions of vallenae's `timepicker` module.
//!
//! Each picker returns the detection function and the index of the arrival (a sample index into
//! the array given; divide by the sample rate for seconds). Sums run in `f64`.
//!
//! * Hinkley (parameter α): `H[i] = Σ_{k<=i} x[k]² − i·(Σ x²)/(α·n)`; arrival = first argmin.
//! * AIC: for `i` in `0..n−1`, with the variances `var_l` of `x[0..=i]` and `var_r` of
//!   `x[i+1..]` (floored at the smallest positive `f32`),
//!   `AIC[i] = (i+1)·log10 var_l + (n−i−2)·log10 var_r`; arrival = first argmin.
//! * Energy ratio (window `L`): for `i` in `L..n−L`, `ER[i] = Σ_{k=i+1}^{i+L} x[k]² /
//!   (ε + Σ_{k=i−L+1}^{i} x[k]²)` (ε = smallest positive `f32`, 0 elsewhere); arrival = first argmax.
//! * Modified energy ratio: `MER[i] = (ER[i]·|x[i]|)³`; arrival = first argmax.

use serde::Serialize;

use crate::AeError;

/// Smallest positive normal `f32`, the floor vallenae uses for variances and energies.
const SAFETY_EPS: f64 = f32::MIN_POSITIVE as f64;

/// A picker's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pick {
    /// Index of the arrival (sample index into the array given).
    pub index: usize,
    /// The detection function, one value per sample (dimensionless for AIC, ER, MER; unit² for
    /// Hinkley).
    pub function: Vec<f64>,
}

fn check(x: &[f64], need: usize, what: &str) -> Result<(), AeError> {
    if x.len() < need {
        return Err(AeError::TooFewData {
            what: what.to_string(),
            got: x.len(),
            need,
        });
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(AeError::NonFinite {
            what: what.to_string(),
            index,
        });
    }
    Ok(())
}

/// Hinkley criterion with divisor `alpha` (> 0) of the negative trend. The arrival is the minimum
/// of the partial energy minus the trend. Needs at least one sample.
pub fn hinkley(x: &[f64], alpha: f64) -> Result<Pick, AeError> {
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(AeError::param(
            "alpha",
            alpha,
            "must be a finite number > 0",
        ));
    }
    check(x, 1, "Hinkley picker")?;
    let n = x.len();
    let total: f64 = x.iter().map(|v| v * v).sum();
    let trend = total / (alpha * n as f64);
    let mut function = vec![0.0; n];
    let (mut best, mut index) = (f64::INFINITY, 0);
    let mut partial = 0.0;
    for (i, v) in x.iter().enumerate() {
        partial += v * v;
        let h = partial - i as f64 * trend;
        function[i] = h;
        if h < best {
            best = h;
            index = i;
        }
    }
    Ok(Pick { index, function })
}

/// Akaike information criterion picker. The last value of the function (undefined) is NaN.
/// Needs at least two samples.
pub fn aic(x: &[f64]) -> Result<Pick, AeError> {
    check(x, 2, "AIC picker")?;
    let n = x.len();
    let mut function = vec![f64::NAN; n];
    let (mut l_sum, mut l_sq) = (0.0, 0.0);
    let mut r_sum: f64 = x.iter().sum();
    let mut r_sq: f64 = x.iter().map(|v| v * v).sum();
    let (mut best, mut index) = (f64::INFINITY, 0);
    for i in 0..n - 1 {
        let v = x[i];
        l_sum += v;
        l_sq += v * v;
        r_sum -= v;
        r_sq -= v * v;
        let l_len = (i + 1) as f64;
        let r_len = (n - i - 1) as f64;
        let l_var = (l_sq / l_len - (l_sum / l_len).powi(2)).max(SAFETY_EPS);
        let r_var = (r_sq / r_len - (r_sum / r_len).powi(2)).max(SAFETY_EPS);
        let a = (i + 1) as f64 * l_var.log10() + (n - i - 2) as f64 * r_var.log10();
        function[i] = a;
        if a < best {
            best = a;
            index = i;
        }
    }
    Ok(Pick { index, function })
}

/// Energy ratio picker with windows of `win_len` (>= 1) samples. Needs at least `2·win_len + 1`
/// samples.
pub fn energy_ratio(x: &[f64], win_len: usize) -> Result<Pick, AeError> {
    if win_len == 0 {
        return Err(AeError::param("window", win_len, "must be >= 1 sample"));
    }
    check(x, 2 * win_len + 1, "energy-ratio picker")?;
    let n = x.len();
    let mut function = vec![0.0; n];
    let mut l_sq: f64 = x[..win_len].iter().map(|v| v * v).sum();
    let mut r_sq: f64 = x[win_len..2 * win_len].iter().map(|v| v * v).sum();
    let (mut best, mut index) = (f64::NEG_INFINITY, 0);
    for i in win_len..n - win_len {
        l_sq += x[i] * x[i];
        r_sq += x[i + win_len] * x[i + win_len];
        l_sq -= x[i - win_len] * x[i - win_len];
        r_sq -= x[i] * x[i];
        let e = r_sq / (SAFETY_EPS + l_sq);
        function[i] = e;
        if e > best {
            best = e;
            index = i;
        }
    }
    Ok(Pick { index, function })
}

/// Modified energy ratio picker, `(ER[i]·|x[i]|)³`, with windows of `win_len` samples. Needs at
/// least `2·win_len + 1` samples.
pub fn modified_energy_ratio(x: &[f64], win_len: usize) -> Result<Pick, AeError> {
    let er = energy_ratio(x, win_len)?;
    let mut function = er.function;
    let (mut best, mut index) = (f64::NEG_INFINITY, 0);
    for (i, f) in function.iter_mut().enumerate() {
        *f = (*f * x[i].abs()).powi(3);
        if *f > best {
            best = *f;
            index = i;
        }
    }
    Ok(Pick { index, function })
}

/// The pickers by name, as the command line spells them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PickerMethod {
    /// [`hinkley`]
    Hinkley,
    /// [`aic`]
    Aic,
    /// [`energy_ratio`]
    EnergyRatio,
    /// [`modified_energy_ratio`]
    ModifiedEnergyRatio,
}

/// Runs the picker `method` with `alpha` (Hinkley only) and `win_len` (energy ratios only).
pub fn pick(x: &[f64], method: PickerMethod, alpha: f64, win_len: usize) -> Result<Pick, AeError> {
    match method {
        PickerMethod::Hinkley => hinkley(x, alpha),
        PickerMethod::Aic => aic(x),
        PickerMethod::EnergyRatio => energy_ratio(x, win_len),
        PickerMethod::ModifiedEnergyRatio => modified_energy_ratio(x, win_len),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step from zero-mean alternating noise of amplitude 0.01 to amplitude 1 at sample 300.
    fn step_signal() -> Vec<f64> {
        (0..600)
            .map(|i| {
                let s = if i % 2 == 0 { 1.0 } else { -1.0 };
                if i < 300 {
                    0.01 * s
                } else {
                    s
                }
            })
            .collect()
    }

    #[test]
    fn pickers_find_a_clean_step() {
        let x = step_signal();
        // AIC's minimum is where the two variances separate: the last noise sample, 299.
        assert_eq!(aic(&x).unwrap().index, 299);
        // ER with L = 50 peaks when the left window x[i-49..=i] holds only noise and the right
        // one x[i+1..=i+50] only signal, i.e. i = 299.
        assert_eq!(energy_ratio(&x, 50).unwrap().index, 299);
        // Hinkley's partial energy minus trend is lowest just before the energy starts: 299.
        assert_eq!(hinkley(&x, 5.0).unwrap().index, 299);
        // MER = (ER·|x|)³: at 299, ER = 50/(50·1e-4) = 1e4 and |x| = 0.01, product 100; at 300
        // the left window already holds one signal sample, ER ≈ 50/1.005 ≈ 49.8 and |x| = 1,
        // product ≈ 50. So the maximum stays at 299.
        assert_eq!(modified_energy_ratio(&x, 50).unwrap().index, 299);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(hinkley(&[], 5.0).is_err());
        assert!(hinkley(&[1.0], 0.0).is_err());
        assert!(aic(&[1.0]).is_err());
        assert!(energy_ratio(&[1.0; 10], 5).is_err());
        assert!(energy_ratio(&[1.0; 10], 0).is_err());
        assert!(modified_energy_ratio(&[1.0, f64::NAN, 1.0], 1).is_err());
    }
}
