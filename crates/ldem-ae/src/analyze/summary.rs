//! What the AE analysis of a run folder reports (`ae_summary.json`): the file's structure is
//! ldem-format's ([`ldem_format::AeSummary`] and the structures in it), which the analysis fills
//! with its own options ([`AnalyzeSummary`]) and its b-values; here, that conversion and the
//! units of every column it writes.

use std::collections::BTreeMap;

pub use ldem_format::{BEntry, BStats, CatalogueSummary, SensorSummary};

use super::AnalyzeOptions;
use crate::bvalue::BValue;

/// What [`analyze_run`](super::analyze_run) found and wrote, `ae_summary.json`: its structure
/// with the analysis's options.
pub type AnalyzeSummary = ldem_format::AeSummary<AnalyzeOptions>;

impl From<BValue> for BEntry {
    fn from(v: BValue) -> Self {
        BEntry {
            b: v.b,
            sigma: v.sigma,
            n: v.n,
            mc: v.mc,
        }
    }
}

/// The unit of every column of `hits.csv`, in volts or in the signal's own unit.
pub(super) fn units_for(volts: bool) -> BTreeMap<String, String> {
    let pairs: [(&str, &str); 13] = if volts {
        [
            ("time_s", "s"),
            ("amplitude", "V"),
            ("amplitude_db", "dB_AE re 1 uV"),
            ("rise_time_s", "s"),
            ("duration_s", "s"),
            ("counts", "1"),
            ("energy", "eu (1e-14 V^2 s)"),
            ("signal_strength", "nVs"),
            ("rms", "V"),
            ("ra", "s/V"),
            ("af_hz", "Hz"),
            ("cumulative_energy", "eu (1e-14 V^2 s)"),
            ("threshold", "V"),
        ]
    } else {
        [
            ("time_s", "s"),
            ("amplitude", "m/s^2"),
            ("amplitude_db", "dB re 1 um/s^2"),
            ("rise_time_s", "s"),
            ("duration_s", "s"),
            ("counts", "1"),
            ("energy", "(m/s^2)^2 s"),
            ("signal_strength", "m/s"),
            ("rms", "m/s^2"),
            ("ra", "s/(m/s^2)"),
            ("af_hz", "Hz"),
            ("cumulative_energy", "(m/s^2)^2 s"),
            ("threshold", "m/s^2"),
        ]
    };
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// The unit of every column of `catalogue_events.csv` (and of its `cumulative_energy`).
pub(super) fn catalogue_units() -> BTreeMap<String, String> {
    [
        ("time_s", "s"),
        ("x_m", "m"),
        ("y_m", "m"),
        ("z_m", "m"),
        ("bars", "1"),
        ("energy_j", "J"),
        ("magnitude", "0.5 log10(energy_j / 1 J)"),
        ("cumulative_energy", "J"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect()
}
