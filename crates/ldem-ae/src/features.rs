//! Features of one AE hit, with the definitions of the vallenae library.
//!
//! A "signal unit" below is whatever the samples are in: volts for a measured waveform, m/s² for a
//! simulated sensor. For volts, [`HitFeatures::energy_eu`] and
//! [`HitFeatures::signal_strength_nvs`] give the customary AE units.
//!
//! | feature | definition |
//! |---|---|
//! | amplitude | `max |x|` |
//! | dB_AE | `20·log10(A / 1 µ-unit)` (re 1 µV for volts) |
//! | first threshold crossing | first index with `|x| >= thr` |
//! | rise time | `(index of max |x| − first crossing) / fs` |
//! | duration | `(last index with |x| >= thr − first crossing) / fs` |
//! | energy | `Σ x² / fs` over the whole array (unit²·s; eu = 1e-14 V²s) |
//! | signal strength | `Σ |x| / fs` over the whole array (unit·s; nVs = 1e-9 Vs) |
//! | counts | number of `i >= 1` with `x[i-1] < thr <= x[i]` over the whole array |
//! | RMS | `sqrt(mean x²)` |
//! | RA | rise time / amplitude (s per unit) |
//! | AF | counts / duration (Hz); 0 when the duration is 0 |

use serde::Serialize;

use crate::AeError;

/// One energy unit (eu) in V²s.
pub const EU_V2S: f64 = 1e-14;

/// The features of one hit. "unit" is the unit of the samples (V or m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct HitFeatures {
    /// Peak amplitude `max |x|`, unit.
    pub amplitude: f64,
    /// `20·log10(amplitude / 1e-6 unit)`, dB (dB_AE re 1 µV for volts).
    pub amplitude_db: f64,
    /// Index of the peak `|x|` (first one on ties).
    pub peak_index: usize,
    /// First index with `|x| >= threshold`.
    pub first_crossing_index: usize,
    /// Last index with `|x| >= threshold`.
    pub last_crossing_index: usize,
    /// Rise time, s.
    pub rise_time_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Upward crossings of `+threshold`.
    pub counts: u64,
    /// `Σ x²/fs`, unit²·s (V²s for volts; multiply by 1e14 for eu).
    pub energy: f64,
    /// `Σ |x|/fs`, unit·s (Vs for volts; multiply by 1e9 for nVs).
    pub signal_strength: f64,
    /// Root mean square, unit.
    pub rms: f64,
    /// RA = rise time / amplitude, s per unit (s/V for volts).
    pub ra: f64,
    /// AF = counts / duration, Hz (0 when the duration is 0).
    pub af_hz: f64,
}

impl HitFeatures {
    /// The features by the keys of `ldem ae features --json` (and of the Python package's
    /// `ldem.ae.features`): amplitude, dB, first crossing, rise time, duration, counts, energy,
    /// signal strength, RMS, RA and AF.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "amplitude": self.amplitude,
            "amplitude_db": self.amplitude_db,
            "first_crossing_index": self.first_crossing_index,
            "rise_time_s": self.rise_time_s,
            "duration_s": self.duration_s,
            "counts": self.counts,
            "energy_eu": self.energy_eu(),
            "signal_strength_nvs": self.signal_strength_nvs(),
            "rms": self.rms,
            "ra_s_per_v": self.ra,
            "af_hz": self.af_hz,
        })
    }

    /// Energy in eu (1 eu = 1e-14 V²s), meaningful when the samples are volts.
    pub fn energy_eu(&self) -> f64 {
        self.energy / EU_V2S
    }
    /// Signal strength in nVs, meaningful when the samples are volts.
    pub fn signal_strength_nvs(&self) -> f64 {
        self.signal_strength * 1e9
    }
}

fn check_signal(x: &[f64], what: &str) -> Result<(), AeError> {
    if x.is_empty() {
        return Err(AeError::TooFewData {
            what: what.to_string(),
            got: 0,
            need: 1,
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

fn check_positive(name: &str, v: f64) -> Result<(), AeError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(AeError::param(name, v, "must be a finite number > 0"))
    }
}

/// Peak amplitude `max |x|` (unit) and its index (the first on ties); `None` for an empty array.
pub fn peak_amplitude(x: &[f64]) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for (i, v) in x.iter().enumerate() {
        let a = v.abs();
        match best {
            Some((b, _)) if a <= b => {}
            _ => best = Some((a, i)),
        }
    }
    best
}

/// The peak of a hit whose first threshold crossing is at `first`, with a peak definition time
/// of `pdt` samples (the PDT of AE systems): the largest `|x|` from the crossing on, latched as
/// soon as `pdt` samples pass with none larger, so that a later, higher peak (a reflection, a
/// second source) does not become the hit's. Without a PDT the peak is [`peak_amplitude`]'s.
pub fn defined_peak(x: &[f64], first: usize, pdt: usize) -> (f64, usize) {
    let mut best = (x[first].abs(), first);
    for (i, v) in x.iter().enumerate().skip(first + 1) {
        if i - best.1 > pdt {
            break;
        }
        if v.abs() > best.0 {
            best = (v.abs(), i);
        }
    }
    best
}

/// `20·log10(amplitude / 1e-6)`, dB: dB_AE re 1 µV when the amplitude is in volts, re 1 µm/s²
/// when it is in m/s². `-inf` for a zero amplitude.
pub fn amplitude_db(amplitude: f64) -> f64 {
    20.0 * (amplitude / 1e-6).log10()
}

/// First index with `|x| >= threshold`; `None` when the threshold is never reached.
pub fn first_threshold_crossing(x: &[f64], threshold: f64) -> Option<usize> {
    x.iter().position(|v| v.abs() >= threshold)
}

/// Last index with `|x| >= threshold`; `None` when the threshold is never reached.
pub fn last_threshold_crossing(x: &[f64], threshold: f64) -> Option<usize> {
    x.iter().rposition(|v| v.abs() >= threshold)
}

/// `Σ x² / fs`, unit²·s (V²s for volts).
pub fn energy(x: &[f64], sample_rate_hz: f64) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>() / sample_rate_hz
}

/// `Σ |x| / fs`, unit·s (Vs for volts).
pub fn signal_strength(x: &[f64], sample_rate_hz: f64) -> f64 {
    x.iter().map(|v| v.abs()).sum::<f64>() / sample_rate_hz
}

/// Counts: number of upward crossings of `+threshold`, i.e. of `i >= 1` with
/// `x[i-1] < threshold <= x[i]` (the first sample is never a count by itself).
pub fn counts(x: &[f64], threshold: f64) -> u64 {
    x.windows(2)
        .filter(|w| w[0] < threshold && w[1] >= threshold)
        .count() as u64
}

/// Root mean square `sqrt(mean x²)`, unit; `None` for an empty array.
pub fn rms(x: &[f64]) -> Option<f64> {
    if x.is_empty() {
        None
    } else {
        Some((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
    }
}

/// All features of `x` taken as one hit (vallenae's definitions, whole array for energy, signal
/// strength, counts and RMS). `threshold` (unit) and `sample_rate_hz` (Hz) must be > 0.
///
/// Errors: empty or non-finite signal, bad parameters, or [`AeError::ThresholdNotCrossed`].
pub fn hit_features(
    x: &[f64],
    sample_rate_hz: f64,
    threshold: f64,
) -> Result<HitFeatures, AeError> {
    hit_features_with_pdt(x, sample_rate_hz, threshold, None)
}

/// [`hit_features`] with a peak definition time of `pdt` samples: the amplitude and rise time
/// are those of the peak [`defined_peak`] latches, not of the largest peak of the hit.
pub fn hit_features_with_pdt(
    x: &[f64],
    sample_rate_hz: f64,
    threshold: f64,
    pdt: Option<usize>,
) -> Result<HitFeatures, AeError> {
    check_positive("sample_rate_hz", sample_rate_hz)?;
    check_positive("threshold", threshold)?;
    check_signal(x, "waveform")?;
    let largest = peak_amplitude(x).ok_or(AeError::TooFewData {
        what: "waveform".into(),
        got: 0,
        need: 1,
    })?;
    let first = first_threshold_crossing(x, threshold).ok_or(AeError::ThresholdNotCrossed {
        threshold,
        peak: largest.0,
    })?;
    let (amplitude, peak_index) = pdt.map_or(largest, |pdt| defined_peak(x, first, pdt));
    // Both exist once the first crossing does.
    let last = last_threshold_crossing(x, threshold).unwrap_or(first);
    let rise_time_s = (peak_index as f64 - first as f64) / sample_rate_hz;
    let duration_s = (last - first) as f64 / sample_rate_hz;
    let n_counts = counts(x, threshold);
    let af_hz = if duration_s > 0.0 {
        n_counts as f64 / duration_s
    } else {
        0.0
    };
    Ok(HitFeatures {
        amplitude,
        amplitude_db: amplitude_db(amplitude),
        peak_index,
        first_crossing_index: first,
        last_crossing_index: last,
        rise_time_s,
        duration_s,
        counts: n_counts,
        energy: energy(x, sample_rate_hz),
        signal_strength: signal_strength(x, sample_rate_hz),
        rms: rms(x).unwrap_or(0.0),
        ra: rise_time_s / amplitude,
        af_hz,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_hand_example() {
        // x = [0, 0.5, -2, 1, 0.2, 1.5, 0], fs = 10 Hz, thr = 1.
        let x = [0.0, 0.5, -2.0, 1.0, 0.2, 1.5, 0.0];
        let f = hit_features(&x, 10.0, 1.0).unwrap();
        // Exact arithmetic on small binary-friendly numbers: tolerance 1e-12 only absorbs rounding.
        assert_eq!(f.first_crossing_index, 2);
        assert_eq!(f.last_crossing_index, 5);
        assert_eq!(f.peak_index, 2);
        assert_eq!(f.amplitude, 2.0);
        assert!((f.rise_time_s - 0.0).abs() < 1e-12);
        assert!((f.duration_s - 0.3).abs() < 1e-12);
        // Upward crossings of +1: x[2] = −2 < 1 <= x[3] = 1 and x[4] = 0.2 < 1 <= x[5] = 1.5.
        assert_eq!(f.counts, 2);
        assert!((f.energy - (0.25 + 4.0 + 1.0 + 0.04 + 2.25) / 10.0).abs() < 1e-12);
        assert!((f.signal_strength - (0.5 + 2.0 + 1.0 + 0.2 + 1.5) / 10.0).abs() < 1e-12);
        assert!((f.af_hz - 2.0 / 0.3).abs() < 1e-9);
        assert!((f.amplitude_db - 20.0 * (2e6f64).log10()).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        assert!(matches!(
            hit_features(&[], 1.0, 1.0),
            Err(AeError::TooFewData { .. })
        ));
        assert!(matches!(
            hit_features(&[0.1, 0.2], 1.0, 1.0),
            Err(AeError::ThresholdNotCrossed { .. })
        ));
        assert!(matches!(
            hit_features(&[0.1, f64::NAN], 1.0, 0.05),
            Err(AeError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            hit_features(&[1.0], 0.0, 0.5),
            Err(AeError::InvalidParameter { .. })
        ));
        assert!(matches!(
            hit_features(&[1.0], 1.0, -0.5),
            Err(AeError::InvalidParameter { .. })
        ));
    }
}
