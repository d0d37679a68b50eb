//! Hit detection in a continuous signal, and the automatic threshold from pre-damage noise.
//!
//! ## Hit definition
//!
//! Times are turned into whole samples: `hdt = round(HDT·fs)`, `hlt = round(HLT·fs)`,
//! `max = round(max_duration·fs)`. A sample is *above threshold* when `|x| >= threshold`.
//!
//! * A hit **starts** at an above-threshold sample while the detector is armed.
//! * **HDT** (hit definition time): an above-threshold sample at most `hdt` samples after the
//!   previous one belongs to the same hit. When `hdt` samples pass without one, the hit is
//!   **closed** at `last + hdt`, where `last` is its last above-threshold sample.
//! * **Maximum duration**: a hit still open `max` samples after its start is closed there
//!   (`start + max`), whatever follows; `last` is then its last above-threshold sample up to that
//!   point.
//! * **HLT** (hit lockout time): after a hit is closed at sample `c`, the detector re-arms after
//!   `hlt` more samples: the next hit can start at the first above-threshold sample with index
//!   `> c + hlt`. Above-threshold samples in the lockout are ignored (they belong to no hit).
//!   So, without the maximum duration, two bursts are separate hits when the gap between the last
//!   crossing of one and the first crossing of the next exceeds `hdt + hlt` samples.
//! * A hit still open at the end of the signal is closed at the last sample.
//!
//! The hit's features ([`crate::features`]) are those of the samples `start..=last`; its counts
//! also include an upward crossing at `start` itself (using the sample before it).
//!
//! ## Floating threshold
//!
//! With [`Floating`] the threshold follows the signal's recent level, as the floating threshold
//! of AE systems does in a continuous emission: the threshold at sample `i` is
//! `max(threshold, factor × mean |x|` over the `w = round(window·fs)` samples before `i`), for
//! the start of a hit and for its crossings alike (so that an emission that grows under a hit
//! does not hold it open); over the first `w` samples the mean is that of the samples so far.
//! A burst is then a hit when it stands out of the emission around it by `factor`, not only out
//! of the quiet start. A hit's features are taken at the threshold of its start, which it
//! reports.
//!
//! ## Automatic threshold
//!
//! [`auto_threshold`] takes the samples before a given index as noise (for a simulation: before
//! the first damage event) and sets the threshold to `k × peak |noise|` ([`NoiseRule::PeakTimes`])
//! or `k × RMS(noise)` ([`NoiseRule::RmsTimes`]). When that is zero or the noise window is empty
//! (a noiseless simulation), it falls back to `floor_fraction × peak |x|` of the whole signal, and
//! says so.

use serde::{Deserialize, Serialize};

use crate::features::{self, HitFeatures};
use crate::AeError;

/// Parameters of the hit detector. Times in seconds, threshold in the signal's unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HitParams {
    /// Threshold, signal unit (> 0).
    pub threshold: f64,
    /// Hit definition time, s (>= 0).
    pub hdt_s: f64,
    /// Hit lockout time, s (>= 0).
    pub hlt_s: f64,
    /// Maximum duration of a hit, s (> 0).
    pub max_duration_s: f64,
    /// Peak definition time, s (>= 0): the peak of a hit is latched once this time passes with
    /// no higher sample ([`features::defined_peak`]). `None`: the largest peak of the hit.
    #[serde(default)]
    pub pdt_s: Option<f64>,
    /// A floating threshold over the fixed one (see the module doc); `None`: fixed.
    pub floating: Option<Floating>,
}

/// A floating threshold: `factor` × the mean |x| over the `window_s` before each sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Floating {
    /// > 0
    pub factor: f64,
    /// s, > 0
    pub window_s: f64,
}

/// How a hit was closed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HitEnd {
    /// No crossing for HDT.
    Hdt,
    /// The maximum duration was reached.
    MaxDuration,
    /// The signal ended.
    EndOfSignal,
}

/// One hit found in a continuous signal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hit {
    /// Index of the first above-threshold sample (the hit's start) in the signal.
    pub start_index: usize,
    /// Index of the last above-threshold sample of the hit.
    pub end_index: usize,
    /// Index at which the hit was closed (see the module doc).
    pub close_index: usize,
    /// Why it was closed.
    pub ended_by: HitEnd,
    /// The threshold it was found with (the fixed one, or the floating one at its start).
    pub threshold: f64,
    /// Features of `x[start_index..=end_index]`; its crossing and peak indices are relative to
    /// `start_index`.
    pub features: HitFeatures,
}

/// The threshold at each sample while the detector is armed: the fixed `floor`, or with
/// `floating` the larger of it and the floating level (the module doc).
fn armed_threshold(
    x: &[f64],
    floor: f64,
    floating: Option<Floating>,
    fs: f64,
) -> Result<impl Fn(usize) -> f64 + '_, AeError> {
    let (factor, w, sums) = match floating {
        None => (0.0, 1, Vec::new()),
        Some(f) => {
            if !(f.factor.is_finite() && f.factor > 0.0) {
                return Err(AeError::param("float_factor", f.factor, "must be > 0"));
            }
            if !(f.window_s.is_finite() && f.window_s > 0.0) {
                return Err(AeError::param("float_window", f.window_s, "must be > 0 s"));
            }
            let mut sums = Vec::with_capacity(x.len() + 1);
            sums.push(0.0);
            let mut s = 0.0;
            for v in x {
                s += v.abs();
                sums.push(s);
            }
            (f.factor, samples("float_window", f.window_s, fs, 1)?, sums)
        }
    };
    Ok(move |i: usize| {
        if sums.is_empty() || i == 0 {
            return floor;
        }
        let from = i.saturating_sub(w);
        floor.max(factor * (sums[i] - sums[from]) / (i - from) as f64)
    })
}

fn samples(name: &str, t: f64, fs: f64, min: usize) -> Result<usize, AeError> {
    if !(t.is_finite() && t >= 0.0) {
        return Err(AeError::param(name, t, "must be a finite time >= 0 s"));
    }
    let n = (t * fs).round();
    if n > 1e15 {
        return Err(AeError::param(name, t, "is too long for this sample rate"));
    }
    Ok((n as usize).max(min))
}

/// Finds the hits of `x` (sampled at `sample_rate_hz`) with the rules of the module doc.
/// Returns an empty list when the threshold is never reached.
pub fn detect_hits(
    x: &[f64],
    sample_rate_hz: f64,
    params: &HitParams,
) -> Result<Vec<Hit>, AeError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(AeError::param(
            "sample_rate_hz",
            sample_rate_hz,
            "must be > 0",
        ));
    }
    if !(params.threshold.is_finite() && params.threshold > 0.0) {
        return Err(AeError::param(
            "threshold",
            params.threshold,
            "must be a finite number > 0",
        ));
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(AeError::NonFinite {
            what: "signal".into(),
            index,
        });
    }
    let hdt = samples("hdt", params.hdt_s, sample_rate_hz, 0)?;
    let hlt = samples("hlt", params.hlt_s, sample_rate_hz, 0)?;
    if params.max_duration_s.is_nan() || params.max_duration_s <= 0.0 {
        return Err(AeError::param(
            "max_duration",
            params.max_duration_s,
            "must be > 0 s",
        ));
    }
    let max_len = samples("max_duration", params.max_duration_s, sample_rate_hz, 1)?;
    let pdt = params
        .pdt_s
        .map(|p| samples("pdt", p, sample_rate_hz, 0))
        .transpose()?;
    let armed = armed_threshold(x, params.threshold, params.floating, sample_rate_hz)?;
    let n = x.len();
    let mut hits = Vec::new();
    let mut i = 0usize;
    while i < n {
        let thr = armed(i);
        if x[i].abs() < thr {
            i += 1;
            continue;
        }
        let above = |i: usize| x[i].abs() >= armed(i);
        let start = i;
        let mut last = i;
        let mut j = i + 1;
        let (close, ended_by) = loop {
            if j >= n {
                break (n - 1, HitEnd::EndOfSignal);
            }
            if j - last > hdt {
                break (last + hdt, HitEnd::Hdt);
            }
            if j - start > max_len {
                break (start + max_len, HitEnd::MaxDuration);
            }
            if above(j) {
                last = j;
            }
            j += 1;
        };
        let mut f = features::hit_features_with_pdt(&x[start..=last], sample_rate_hz, thr, pdt)?;
        if start > 0 && x[start - 1] < thr && x[start] >= thr {
            f.counts += 1;
            if f.duration_s > 0.0 {
                f.af_hz = f.counts as f64 / f.duration_s;
            }
        }
        hits.push(Hit {
            start_index: start,
            end_index: last,
            close_index: close,
            ended_by,
            threshold: thr,
            features: f,
        });
        i = close.saturating_add(hlt).saturating_add(1);
    }
    Ok(hits)
}

/// The rule that turns the noise into a threshold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseRule {
    /// `k × max |noise|`.
    PeakTimes(f64),
    /// `k × RMS(noise)`.
    RmsTimes(f64),
}

/// A threshold chosen from the noise, with how it was chosen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AutoThreshold {
    /// The threshold, signal unit.
    pub threshold: f64,
    /// Number of noise samples used.
    pub noise_samples: usize,
    /// Peak `|x|` of the noise, signal unit.
    pub noise_peak: f64,
    /// RMS of the noise, signal unit.
    pub noise_rms: f64,
    /// True when the fallback `floor_fraction × peak |x|` was used.
    pub fallback: bool,
    /// A sentence saying how the threshold was chosen.
    pub how: String,
}

/// Chooses a threshold from the noise `x[..noise_end]` with `rule`; see the module doc.
/// `floor_fraction` (in `(0, 1)`) sets the fallback. Errors on an empty or non-finite signal,
/// a bad rule factor, or a signal that is zero everywhere.
pub fn auto_threshold(
    x: &[f64],
    noise_end: usize,
    rule: NoiseRule,
    floor_fraction: f64,
) -> Result<AutoThreshold, AeError> {
    if x.is_empty() {
        return Err(AeError::TooFewData {
            what: "automatic threshold".into(),
            got: 0,
            need: 1,
        });
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(AeError::NonFinite {
            what: "signal".into(),
            index,
        });
    }
    let k = match rule {
        NoiseRule::PeakTimes(k) | NoiseRule::RmsTimes(k) => k,
    };
    if !(k.is_finite() && k > 0.0) {
        return Err(AeError::param(
            "noise factor k",
            k,
            "must be a finite number > 0",
        ));
    }
    if !(floor_fraction > 0.0 && floor_fraction < 1.0) {
        return Err(AeError::param(
            "floor_fraction",
            floor_fraction,
            "must be in (0, 1)",
        ));
    }
    let noise = &x[..noise_end.min(x.len())];
    let noise_peak = features::peak_amplitude(noise).map(|p| p.0).unwrap_or(0.0);
    let noise_rms = features::rms(noise).unwrap_or(0.0);
    let (base, name) = match rule {
        NoiseRule::PeakTimes(_) => (noise_peak, "peak |x|"),
        NoiseRule::RmsTimes(_) => (noise_rms, "RMS"),
    };
    let from_noise = k * base;
    let peak = features::peak_amplitude(x).map(|p| p.0).unwrap_or(0.0);
    if from_noise > 0.0 && from_noise.is_finite() {
        Ok(AutoThreshold {
            threshold: from_noise,
            noise_samples: noise.len(),
            noise_peak,
            noise_rms,
            fallback: false,
            how: format!("{k} x {name} of the {} noise samples", noise.len()),
        })
    } else if peak > 0.0 {
        Ok(AutoThreshold {
            threshold: floor_fraction * peak,
            noise_samples: noise.len(),
            noise_peak,
            noise_rms,
            fallback: true,
            how: format!(
                "the {} noise samples give a zero threshold; fallback {floor_fraction} x peak |x| of the whole signal",
                noise.len()
            ),
        })
    } else {
        Err(AeError::Undefined {
            what: "automatic threshold".into(),
            reason: "the signal is zero everywhere".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_from_noise_and_fallback() {
        let mut x = vec![0.0; 100];
        x[10] = 0.5;
        x[20] = -0.25;
        x[80] = 4.0;
        let t = auto_threshold(&x, 50, NoiseRule::PeakTimes(2.0), 1e-3).unwrap();
        assert_eq!(t.threshold, 1.0); // 2 × 0.5, exact in binary
        assert!(!t.fallback);
        // A noiseless record: the noise gives 0, so the fallback is 1e-3 × 4.
        let t = auto_threshold(&x, 5, NoiseRule::RmsTimes(3.0), 1e-3).unwrap();
        assert!(t.fallback);
        assert!((t.threshold - 4e-3).abs() < 1e-15);
        assert!(auto_threshold(&[0.0; 4], 2, NoiseRule::PeakTimes(2.0), 1e-3).is_err());
        assert!(auto_threshold(&[], 2, NoiseRule::PeakTimes(2.0), 1e-3).is_err());
    }
}
