//! `ae/ae_summary.json` (docs/files.md): what the AE analysis of a run folder found — the units
//! of its columns, the options it used, per sensor its threshold, hits, magnitude statistics and
//! RA–AF classes, the catalogue of clustered bar events, the location of the hit events, and the
//! files it wrote — as `ldem ae analyze` writes it and every reader reads it. The order of the
//! fields is the order of the file's keys. A number that is not finite is written as `null` and
//! read back as NaN.
//!
//! The options are the analysis's own (`ldem_ae::analyze::AnalyzeOptions`), which this crate
//! does not know: [`AeSummary`] takes their type as a parameter. The analysis writes its options
//! there; a reader takes them, by default, as a JSON value, whose keys docs/files.md lists.

use crate::FormatError;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One b-value estimate (`bvalue.aki`, `utsu`, `tinti_mulargia`, `least_squares`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct BEntry {
    /// b.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub b: f64,
    /// Its standard deviation (null when undefined).
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub sigma: f64,
    /// Magnitudes used.
    pub n: usize,
    /// The cut m_c used by this method.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub mc: f64,
}

/// The magnitude statistics of one source (a sensor or the catalogue): `bvalue`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct BStats {
    /// How magnitudes are defined.
    pub magnitude_definition: String,
    /// Number of magnitudes.
    pub magnitudes: usize,
    /// Bin Δm.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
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
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub ib_alpha1: f64,
    /// Ib's α2.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub ib_alpha2: f64,
    /// Why an estimate is missing, if one is.
    pub notes: Vec<String>,
}

/// The hits of each RA–AF class (`ra_af`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct RaAfCounts {
    /// Tensile hits.
    pub tensile: usize,
    /// Shear hits.
    pub shear: usize,
}

/// The summary of one sensor (an object of `sensors`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct SensorSummary {
    /// Column name in `sensors.csv`.
    pub name: String,
    /// Sample rate, Hz.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub sample_rate_hz: f64,
    /// The acquisition chain the signal went through before the hit detector.
    pub filter: String,
    /// Number of samples.
    pub samples: usize,
    /// Threshold used, in the feature unit (`threshold_unit`).
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub threshold: f64,
    /// The same threshold in m/s².
    #[serde(deserialize_with = "crate::num::nan_if_null")]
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
    /// one per HDT + HLT: the share of the time the detector was dead (0 with fewer than two
    /// hits; `ldem_ae::analyze::counting_bound_share`).
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub counting_bound_share: f64,
    /// Sum of the hits' energies (energy unit).
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub total_energy: f64,
    /// Magnitude statistics.
    pub bvalue: BStats,
    /// RA–AF classes.
    pub ra_af: RaAfCounts,
    /// b-value windows written to `bvalue_time.csv`.
    pub bvalue_windows: usize,
}

/// The summary of the bar-event catalogue (`catalogue`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct CatalogueSummary {
    /// Rows of `events.csv`.
    pub bar_events: usize,
    /// Damage events among them.
    pub damage_events: usize,
    /// Rupture events among them.
    pub rupture_events: usize,
    /// Kinds that entered the clustering: `"all"`, `"damage"` or `"rupture"`.
    pub kinds_used: String,
    /// Bar events that entered the clustering.
    pub bar_events_used: usize,
    /// Number of AE events (clusters).
    pub clustered_events: usize,
    /// Clustering radius, m.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub cluster_radius_m: f64,
    /// Clustering time window, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub cluster_time_s: f64,
    /// Sum of the clustered events' energies, J.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub total_energy_j: f64,
    /// Magnitude statistics of the AE events.
    pub bvalue: BStats,
    /// b-value windows written to `bvalue_time.csv`.
    pub bvalue_windows: usize,
}

/// The location of the hit events (`location`, of `located_events.csv`) and how it compares
/// with the bar events.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct LocationSummary {
    /// Wave speed used, m/s (`p_wave_speed_m_per_s` of model.json unless given).
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub speed_m_per_s: f64,
    /// Sensors with a position (from model.json).
    pub sensors: usize,
    /// 2 when the sensors lie in a plane, else 3.
    pub dimension: usize,
    /// The grouping window, s: the longest travel between two sensors.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub window_s: f64,
    /// Events grouped from the hits.
    pub hit_events: usize,
    /// Events seen by enough sensors and located.
    pub located: usize,
    /// Located events with a catalogue event within the window.
    pub matched: usize,
    /// `matched / located` (null when none is located).
    pub matched_fraction: Option<f64>,
    /// Median distance to the nearest catalogue event, m.
    pub error_median_m: Option<f64>,
    /// Its 90th percentile, m.
    pub error_p90_m: Option<f64>,
    /// Why nothing could be located, when so.
    pub note: Option<String>,
    /// Catalogue events with a located event within the window (`matched` counts located
    /// events, several of which may match one catalogue event).
    #[serde(default)]
    pub clusters_located: usize,
}

/// `ae/ae_summary.json`, with the analysis's options of type `O` (a JSON value for a reader
/// that does not know the analysis's type).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct AeSummary<O = Value> {
    /// The version of the run folder's format ([`crate::FORMAT_VERSION`]; absent, and so
    /// "1.0", in the files of analyses before it was written).
    #[serde(default = "crate::version::unversioned")]
    pub format_version: String,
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
    pub options: O,
    /// Per sensor.
    pub sensors: Vec<SensorSummary>,
    /// The catalogue, when `events.csv` exists.
    pub catalogue: Option<CatalogueSummary>,
    /// The location of the hit events, when the run has sensors.
    pub location: Option<LocationSummary>,
    /// Inputs that were not found (`sensors.csv`, `events.csv`).
    pub missing_inputs: Vec<String>,
    /// What the analysis left out, in words (the partial last row of a run cut short).
    pub warnings: Vec<String>,
    /// Files written, relative to the run folder.
    pub files: Vec<String>,
    /// The laboratory test analysed, when the hits came from its files (`ldem ae analyze
    /// --pridb`), not from a run's sensors; absent for a run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub laboratory: Option<LaboratoryTest>,
    /// How the record analysed was synthesised at laboratory time (`time_scale`), when it was:
    /// then `sensors`, `location` and `catalogue` describe that record; absent for the direct
    /// record.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub synthesis: Option<Synthesis>,
}

/// The synthesised record of virtual AE at laboratory time (`ae_summary.json` `synthesis`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Synthesis {
    /// Laboratory seconds per simulated second.
    pub time_scale: f64,
    /// The ruptures synthesised (bars that reached `ε_r`).
    pub sources: usize,
    /// Their clusters, each placed at `time_scale` × its time.
    pub clusters: usize,
    /// The length of the Green's functions, s: until the waves fell `green_decay_db` below
    /// their peak, or the longest allowed.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub green_function_s: f64,
    /// dB below the peak at which a Green's function ends.
    pub green_decay_db: f64,
    /// The steps of the run repeated to read each rupturing bar's force, step by step, from its
    /// damage event to its rupture (the sources' shape).
    pub source_steps: usize,
    /// The steps of the reciprocal runs, all sensors together.
    pub green_steps: usize,
    /// Bytes the Green's functions of one sensor hold.
    pub green_bytes: usize,
    /// The synthesised record's length, s, and samples per sensor.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub record_s: f64,
    pub record_samples: usize,
    /// The noise floor added, per sensor, in the sensor's unit (m/s²).
    pub noise_rms: Vec<f64>,
    /// `"given"` or `"the direct record before the first event"`.
    pub noise_from: String,
    /// Wall-clock seconds of the reciprocal runs and of the synthesis.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub seconds: f64,
}

/// What a laboratory test's analysis read (`ae_summary.json` `laboratory`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct LaboratoryTest {
    /// The `.pridb` of its hits.
    pub pridb: PathBuf,
    /// The `.tradb` of its transient records, when given.
    pub tradb: Option<PathBuf>,
    /// The CSV of its sensors' positions, when given.
    pub sensors: Option<PathBuf>,
    /// `"pridb"`: the features the acquisition stored; `"tradb"`: computed by ldem from each
    /// hit's transient record (the definitions of a simulated test's hits).
    pub features_from: String,
    /// Hits whose features are the `.pridb`'s although features came from the `.tradb` (no
    /// record of theirs in it).
    pub hits_without_record: usize,
    /// The time a normalised time divides by, s: `t / end_time_s`.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub end_time_s: f64,
    /// `"last hit"` or `"given"` (`--end-time`).
    pub end_time_from: String,
}

impl AeSummary {
    /// Reads `ae_dir/ae_summary.json` (`ae_dir`: the `ae/` folder of a run), refusing a newer
    /// major format version.
    pub fn read(ae_dir: &Path) -> Result<AeSummary, FormatError> {
        crate::json::read(&ae_dir.join("ae_summary.json"), "ae/ae_summary.json")
    }

    /// The laboratory test whose AE analysis `dir` holds (`dir/ae/ae_summary.json` with its
    /// `laboratory`); `None` for a run's folder or any other.
    pub fn laboratory_of(dir: &Path) -> Option<LaboratoryTest> {
        AeSummary::read(&dir.join("ae")).ok()?.laboratory
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary with a NaN b-value and a NaN location speed: the file holds `null` for them,
    /// its keys in the documented order (format_version first, files last), and reads back
    /// with NaN where the numbers were not finite and everything else equal.
    #[test]
    fn non_finite_numbers_are_null_and_read_back_as_nan() {
        let entry = BEntry {
            b: f64::NAN,
            sigma: 0.1,
            n: 12,
            mc: 2.5,
        };
        let written = AeSummary {
            format_version: crate::FORMAT_VERSION.to_string(),
            run_dir: PathBuf::from("runs/demo"),
            options: serde_json::json!({"ra_af_slope": 1e6}),
            catalogue: Some(CatalogueSummary {
                kinds_used: "rupture".into(),
                bvalue: BStats {
                    tinti_mulargia: Some(entry),
                    ..BStats::default()
                },
                ..CatalogueSummary::default()
            }),
            location: Some(LocationSummary {
                speed_m_per_s: f64::NAN,
                dimension: 3,
                note: Some("no sensor positions".into()),
                ..LocationSummary::default()
            }),
            files: vec!["ae/hits.csv".into()],
            ..AeSummary::default()
        };
        let text = serde_json::to_string_pretty(&written).unwrap();
        let head = format!(
            "{{\n  \"format_version\": \"{}\",\n  \"run_dir\": \"runs/demo\",\n",
            crate::FORMAT_VERSION
        );
        assert!(text.starts_with(&head), "{text}");
        assert!(
            text.ends_with("\"files\": [\n    \"ae/hits.csv\"\n  ]\n}"),
            "{text}"
        );
        assert!(text.contains("\"b\": null,"), "{text}");
        assert!(text.contains("\"speed_m_per_s\": null,"), "{text}");

        let d = ldem_scratch::Scratch::new("format-ae-summary");
        std::fs::write(d.join("ae_summary.json"), &text).unwrap();
        let back = AeSummary::read(&d).unwrap();
        let b = back
            .catalogue
            .as_ref()
            .unwrap()
            .bvalue
            .tinti_mulargia
            .unwrap();
        assert!(b.b.is_nan());
        assert_eq!((b.sigma, b.n, b.mc), (0.1, 12, 2.5));
        assert!(back.location.as_ref().unwrap().speed_m_per_s.is_nan());
        assert_eq!(back.options["ra_af_slope"], 1e6);
        // nothing else changed on the way: written again, the same bytes
        assert_eq!(serde_json::to_string_pretty(&back).unwrap(), text);
    }

    /// A file of an analysis before `format_version` (and with keys missing) reads as version
    /// 1.0 with the missing keys empty; one of a newer major version is refused, naming both.
    #[test]
    fn an_older_file_reads_and_a_newer_major_is_refused() {
        let d = ldem_scratch::Scratch::new("format-ae-summary-version");
        std::fs::write(
            d.join("ae_summary.json"),
            r#"{"signal_unit": "V", "sensors": [{"name": "S1", "hits": 4}]}"#,
        )
        .unwrap();
        let old = AeSummary::read(&d).unwrap();
        assert_eq!(old.format_version, "1.0");
        assert_eq!(old.signal_unit, "V");
        assert_eq!(
            (old.sensors[0].name.as_str(), old.sensors[0].hits),
            ("S1", 4)
        );
        assert!(old.catalogue.is_none() && old.options.is_null());

        std::fs::write(d.join("ae_summary.json"), r#"{"format_version": "2.0"}"#).unwrap();
        let e = AeSummary::read(&d).unwrap_err().to_string();
        assert!(
            e.contains("ae/ae_summary.json")
                && e.contains("2.0")
                && e.contains(crate::FORMAT_VERSION),
            "{e}"
        );
    }
}
