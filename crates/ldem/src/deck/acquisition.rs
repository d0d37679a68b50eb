//! The deck's `[[sensor]] acquisition` table (docs/deck.md, "Sensors"): the acquisition chain of
//! one virtual sensor as an AE system would set it, which `ldem ae analyze` uses for that sensor
//! unless its own options say otherwise. Input only, range-checked here; ldem writes it to
//! `model.json` `sensors[].acquisition` and `ldem-ae` reads it back from there.

use crate::error::ModelError;
use serde::{Deserialize, Serialize};

/// `acquisition = { band, filter_order, resonance, threshold, sensitivity, pretrigger,
/// record_length }`, every key optional.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcquisitionDeck {
    /// The band-pass, `[low, high]` Hz, or `"none"` for the raw signal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<BandDeck>,
    /// Order of each Butterworth filter of the band.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter_order: Option<usize>,
    /// A resonant sensor's `[frequency (Hz), quality factor]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resonance: Option<[f64; 2]>,
    /// A fixed threshold, m/s² (instead of the automatic one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
    /// The sensor's sensitivity, V per m/s²: its features in V, dB_AE, eu and nV·s, and the
    /// volts of its exported records (1 V per m/s² there when not given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<f64>,
    /// The time a transient record starts before its hit's first threshold crossing, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pretrigger: Option<f64>,
    /// The length of a transient record, s (pretrigger included).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub record_length: Option<f64>,
}

/// `[acquisition] time_scale, noise_rms`: the run-wide keys of the virtual acquisition, which
/// `ldem ae analyze` (and the analysis `ldem run` makes) uses unless its command line says
/// otherwise.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunAcquisitionDeck {
    /// Laboratory seconds per simulated second: the AE is synthesised at laboratory time
    /// (docs/theory.md §7b); 1 synthesises it at the run's own times. Absent: the direct record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_scale: Option<f64>,
    /// The noise floor of the synthesised record, m/s² (RMS); default the direct record's
    /// before the first bar event.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_rms: Option<f64>,
}

impl RunAcquisitionDeck {
    /// Checks its ranges.
    pub fn validate(&self) -> Result<(), ModelError> {
        if let Some(f) = self.time_scale.filter(|f| !(f.is_finite() && *f >= 1.0)) {
            return Err(ModelError::invalid(
                "acquisition.time_scale",
                format!("must be laboratory seconds per simulated second, at least 1, got {f}"),
            ));
        }
        if let Some(n) = self.noise_rms.filter(|n| !(n.is_finite() && *n >= 0.0)) {
            return Err(ModelError::invalid(
                "acquisition.noise_rms",
                format!("must be an acceleration >= 0 m/s², got {n}"),
            ));
        }
        if self.noise_rms.is_some() && self.time_scale.is_none() {
            return Err(ModelError::invalid(
                "acquisition.noise_rms",
                "is the noise of the synthesised record: give acquisition.time_scale too",
            ));
        }
        Ok(())
    }
}

/// `band = [low, high]` or `band = "none"`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum BandDeck {
    /// Hz.
    Hz([f64; 2]),
    /// `"none"`.
    Keyword(String),
}

impl AcquisitionDeck {
    /// Checks the ranges of sensor `i`'s acquisition keys.
    pub fn validate(&self, i: usize) -> Result<(), ModelError> {
        let key = |k: &str| format!("sensor[{i}].acquisition.{k}");
        match &self.band {
            Some(BandDeck::Hz([lo, hi]))
                if !(lo.is_finite() && *lo > 0.0 && hi > lo && hi.is_finite()) =>
            {
                return Err(ModelError::invalid(
                    key("band"),
                    format!("must be [low, high] in Hz with 0 < low < high, got [{lo}, {hi}]"),
                ));
            }
            Some(BandDeck::Keyword(k)) if k != "none" => {
                return Err(ModelError::invalid(
                    key("band"),
                    format!("must be [low, high] in Hz or \"none\", got \"{k}\""),
                ));
            }
            _ => {}
        }
        if let Some(n) = self.filter_order {
            if !(1..=8).contains(&n) {
                return Err(ModelError::invalid(
                    key("filter_order"),
                    format!("must be 1 to 8, got {n}"),
                ));
            }
        }
        if let Some([f, q]) = self.resonance {
            if !(f.is_finite() && f > 0.0 && q.is_finite() && q > 0.0) {
                return Err(ModelError::invalid(
                    key("resonance"),
                    format!("must be [frequency (Hz), quality factor], both > 0, got [{f}, {q}]"),
                ));
            }
        }
        if let Some(t) = self.threshold {
            if !(t.is_finite() && t > 0.0) {
                return Err(ModelError::invalid(
                    key("threshold"),
                    format!("must be an acceleration > 0 m/s², got {t}"),
                ));
            }
        }
        let positive = [
            (
                "sensitivity",
                self.sensitivity,
                "a sensitivity > 0 V per m/s²",
            ),
            ("pretrigger", self.pretrigger, "a time >= 0 s"),
            ("record_length", self.record_length, "a time > 0 s"),
        ];
        for (k, v, what) in positive {
            let ok = |v: f64| v.is_finite() && (v > 0.0 || (k == "pretrigger" && v == 0.0));
            if let Some(v) = v.filter(|v| !ok(*v)) {
                return Err(ModelError::invalid(
                    key(k),
                    format!("must be {what}, got {v}"),
                ));
            }
        }
        if let (Some(p), Some(r)) = (self.pretrigger, self.record_length) {
            if p >= r {
                return Err(ModelError::invalid(
                    key("pretrigger"),
                    format!("must be shorter than record_length ({r} s), got {p} s"),
                ));
            }
        }
        Ok(())
    }
}

/// A sensitivity on every sensor or on none: the features of one analysis are in one unit (V
/// through the sensitivities, or the acceleration's m/s²), and a sensor without one would be in
/// the other.
pub fn check_sensitivities(sensors: &[super::SensorDeck]) -> Result<(), ModelError> {
    let given = |s: &super::SensorDeck| {
        s.acquisition
            .as_ref()
            .is_some_and(|a| a.sensitivity.is_some())
    };
    let with = sensors.iter().filter(|s| given(s)).count();
    match sensors.iter().position(|s| !given(s)) {
        Some(i) if with > 0 => Err(ModelError::invalid(
            format!("sensor[{i}].acquisition.sensitivity"),
            format!(
                "{with} other sensor(s) give a sensitivity and this one does not: give one to \
                 every sensor or to none (the features of one analysis are all in V or all in m/s²)"
            ),
        )),
        _ => Ok(()),
    }
}
