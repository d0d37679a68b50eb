//! What the AE analysis of a run folder reports (`ae_summary.json`): per sensor, for the
//! catalogue and for the location, with the units of every column it writes.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;

use super::AnalyzeOptions;
use crate::bvalue::BValue;
use crate::catalogue::KindFilter;
use crate::hitevents;
use crate::rafa::RaAfCounts;

/// One b-value estimate in the summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BEntry {
    /// b.
    pub b: f64,
    /// Its standard deviation (null when undefined).
    pub sigma: f64,
    /// Magnitudes used.
    pub n: usize,
    /// The cut m_c used by this method.
    pub mc: f64,
}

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

/// The magnitude statistics of one source (a sensor or the catalogue).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BStats {
    /// How magnitudes are defined.
    pub magnitude_definition: String,
    /// Number of magnitudes.
    pub magnitudes: usize,
    /// Bin Δm.
    pub delta_m: f64,
    /// Magnitude of completeness (maximum curvature + correction), or null.
    pub mc: Option<f64>,
    /// Aki (continuous, on unbinned magnitudes >= m_c − Δm/2).
    pub aki: Option<BEntry>,
    /// Utsu (binned).
    pub utsu: Option<BEntry>,
    /// Tinti–Mulargia (binned).
    pub tinti_mulargia: Option<BEntry>,
    /// Least squares on the cumulative distribution (binned).
    pub least_squares: Option<BEntry>,
    /// Shiotani's Ib on the unbinned magnitudes.
    pub ib: Option<f64>,
    /// Ib's α1.
    pub ib_alpha1: f64,
    /// Ib's α2.
    pub ib_alpha2: f64,
    /// Why an estimate is missing, if one is.
    pub notes: Vec<String>,
}

/// The summary of one sensor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorSummary {
    /// Column name in `sensors.csv`.
    pub name: String,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The acquisition chain the signal went through before the hit detector.
    pub filter: String,
    /// Number of samples.
    pub samples: usize,
    /// Threshold used, in the feature unit (`threshold_unit`).
    pub threshold: f64,
    /// The same threshold in m/s².
    pub threshold_ms2: f64,
    /// `"m/s^2"` or `"V"`.
    pub threshold_unit: String,
    /// `"given"` or `"automatic"`.
    pub threshold_source: String,
    /// How the threshold was chosen, in words.
    pub threshold_how: String,
    /// End of the noise window of an automatic threshold, s.
    pub noise_end_time_s: Option<f64>,
    /// Number of hits.
    pub hits: usize,
    /// Hits closed by the maximum duration.
    pub hits_at_max_duration: usize,
    /// The hits over the most the hit definition and lockout times allow after the first hit,
    /// one per HDT + HLT: the share of the time the detector was dead
    /// ([`counting_bound_share`](super::counting_bound_share); 0 with fewer than two hits).
    pub counting_bound_share: f64,
    /// Sum of the hits' energies (energy unit).
    pub total_energy: f64,
    /// Magnitude statistics.
    pub bvalue: BStats,
    /// RA–AF classes.
    pub ra_af: RaAfCounts,
    /// b-value windows written to `bvalue_time.csv`.
    pub bvalue_windows: usize,
}

/// The summary of the bar-event catalogue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CatalogueSummary {
    /// Rows of `events.csv`.
    pub bar_events: usize,
    /// Damage events among them.
    pub damage_events: usize,
    /// Rupture events among them.
    pub rupture_events: usize,
    /// Kinds that entered the clustering.
    pub kinds_used: KindFilter,
    /// Bar events that entered the clustering.
    pub bar_events_used: usize,
    /// Number of AE events (clusters).
    pub clustered_events: usize,
    /// Clustering radius, m.
    pub cluster_radius_m: f64,
    /// Clustering time window, s.
    pub cluster_time_s: f64,
    /// Sum of the clustered events' energies, J.
    pub total_energy_j: f64,
    /// Magnitude statistics of the AE events.
    pub bvalue: BStats,
    /// b-value windows written to `bvalue_time.csv`.
    pub bvalue_windows: usize,
}

/// What [`analyze_run`](super::analyze_run) found and wrote; also written as `ae_summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalyzeSummary {
    /// The run folder.
    pub run_dir: PathBuf,
    /// The folder written (`RUN_DIR/ae`).
    pub output_dir: PathBuf,
    /// Unit of the signal the features were computed on: `"m/s^2"` or `"V"`.
    pub signal_unit: String,
    /// The sensitivity used, V per m/s².
    pub sensitivity_v_per_ms2: Option<f64>,
    /// Unit of every column of `hits.csv` (and of `cumulative_energy` for sensors).
    pub units: BTreeMap<String, String>,
    /// Units of the catalogue's columns.
    pub catalogue_units: BTreeMap<String, String>,
    /// The options used.
    pub options: AnalyzeOptions,
    /// Per sensor.
    pub sensors: Vec<SensorSummary>,
    /// The catalogue, when `events.csv` exists.
    pub catalogue: Option<CatalogueSummary>,
    /// The location of the hit events, when the run has sensors.
    pub location: Option<hitevents::LocationSummary>,
    /// Inputs that were not found (`sensors.csv`, `events.csv`).
    pub missing_inputs: Vec<String>,
    /// What the analysis left out, in words (the partial last row of a run cut short).
    pub warnings: Vec<String>,
    /// Files written, relative to the run folder.
    pub files: Vec<String>,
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
