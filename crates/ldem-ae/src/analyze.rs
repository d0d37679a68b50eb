//! The AE analysis of a run folder: reads `RUN_DIR/sensors.csv` and `RUN_DIR/events.csv`
//! (either may be missing) and writes `RUN_DIR/ae/`:
//!
//! | file | columns |
//! |---|---|
//! | `hits.csv` | `sensor,hit,time_s,amplitude,amplitude_db,rise_time_s,duration_s,counts,energy,signal_strength,rms,ra,af_hz,class,threshold` |
//! | `bvalue_time.csv` | `source,window_end_time_s,b,sigma,n` |
//! | `cumulative.csv` | `time_s,source,cumulative_hits,cumulative_energy` |
//! | `catalogue_events.csv` | `event,time_s,x_m,y_m,z_m,bars,energy_j,magnitude` |
//! | `ae_summary.json` | units, thresholds, per-sensor and catalogue statistics, missing inputs |
//!
//! All five files are always written (a file whose source is missing has only its header).
//!
//! Units of the hit features: without a sensor sensitivity they are in the signal's own unit,
//! m/s² (amplitude m/s², `amplitude_db` dB re 1 µm/s², energy (m/s²)²·s, signal strength m/s,
//! RA s/(m/s²)); with a sensitivity `S` (V per m/s²) the signal is first turned into volts
//! (`V = S·a`) and the features are in the AE units (V, dB_AE re 1 µV, eu, nVs, s/V).
//! `ae_summary.json` states them under `"units"`.
//!
//! Hit magnitudes are `amplitude_db / 20` (both unit systems), binned at `delta_m` for the
//! completeness magnitude (maximum curvature) and the binned estimators (Utsu, Tinti–Mulargia,
//! least squares); Aki's continuous estimator uses the unbinned magnitudes above the lower edge
//! of the completeness bin, `m_c − Δm/2`. The catalogue's magnitudes are
//! [`crate::catalogue::event_magnitude`]. `bvalue_time.csv` uses `bvalue_method` over windows of
//! `bvalue_window` hits moved by `bvalue_step`, with the source's overall `m_c`.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::bvalue::{self, BMethod, BValue};
use crate::catalogue::{self, ClusterParams, EventKind, KindFilter};
use crate::features::EU_V2S;
use crate::filter::Filter;
use crate::hitevents;
use crate::hits::{self, HitEnd, HitParams, NoiseRule};
use crate::io;
use crate::rafa::{self, RaAfCounts};
use crate::AeError;

/// The default acquisition band, Hz.
pub const DEFAULT_BAND_HZ: [f64; 2] = [20e3, 1e6];

/// Periods of the band's low corner left out of the noise window at the start of the record, in
/// which the band-pass settles from rest (its impulse response has decayed by then to 1e-4).
pub const SETTLE_PERIODS: f64 = 10.0;

/// Highest low-pass corner, as a fraction of the sample rate (the Nyquist frequency is 0.5).
pub const MAX_CORNER_FRACTION: f64 = 0.4;

/// The acquisition chain of `opts` at the sample rate `fs`, and its description.
fn acquisition(opts: &AnalyzeOptions, fs: f64) -> Result<(Filter, String), AeError> {
    let (mut filter, mut how) = match opts.band_hz {
        Some([lo, hi]) => {
            let hi = hi.min(MAX_CORNER_FRACTION * fs);
            (
                Filter::bandpass(opts.filter_order, lo, hi, fs)?,
                format!(
                    "Butterworth band-pass {lo} Hz - {hi} Hz, order {}",
                    opts.filter_order
                ),
            )
        }
        None => (Filter::identity(), "none (raw signal)".to_string()),
    };
    if let Some([fr, q]) = opts.resonance {
        filter = filter.with_resonance(fr, q, fs)?;
        how.push_str(&format!(", resonant sensor {fr} Hz, Q {q}"));
    }
    Ok((filter, how))
}

/// The default hit definition time, s: one period of the default band's low corner (20 kHz),
/// the shortest that does not cut one burst at the lowest frequency it passes into several hits.
/// A laboratory's 200 µs for concrete suits a test that takes minutes; a simulation runs the
/// same cracking 10³–10⁴ times faster, and at 200 µs its bursts merge (docs/validation.md §6).
pub const DEFAULT_HDT_S: f64 = 50e-6;

/// The default hit lockout time, s: twice the hit definition time.
pub const DEFAULT_HLT_S: f64 = 100e-6;

/// The default floating threshold: 3 × the mean |x| over the last millisecond. A simulated
/// test's sensor records a continuous emission (hundreds of bar events per millisecond), in
/// which a fixed threshold sees one hit per sensor or a train of maximum-duration hits; three
/// times its mean level is twice a sinusoid's peak (π/2 of its mean), so the emission's own
/// oscillation is not a hit and a burst that doubles it is.
pub const DEFAULT_FLOATING: hits::Floating = hits::Floating {
    factor: 3.0,
    window_s: 1e-3,
};

/// Options of [`analyze_run`]. The defaults suit a simulated run sampled at about 2 MHz.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AnalyzeOptions {
    /// Threshold, m/s² (of the acceleration, also when a sensitivity is given). `None`: chosen
    /// per sensor from the noise before the first bar event (before 5 % of the record when there
    /// are no events) with `noise_rule`. Default `None`.
    pub threshold: Option<f64>,
    /// Rule of the automatic threshold. Default `2 × peak |noise|`.
    pub noise_rule: NoiseRule,
    /// Fallback of the automatic threshold when the noise is zero: this fraction of the
    /// sensor's peak |a|. Default 1e-3 (60 dB below the peak).
    pub noise_floor_fraction: f64,
    /// Hit definition time, s. Default [`DEFAULT_HDT_S`].
    pub hdt_s: f64,
    /// Hit lockout time, s. Default [`DEFAULT_HLT_S`].
    pub hlt_s: f64,
    /// Maximum hit duration, s. Default 10 ms.
    pub max_duration_s: f64,
    /// A floating threshold over the fixed or automatic one ([`crate::hits`]). Default
    /// [`DEFAULT_FLOATING`].
    pub floating: Option<hits::Floating>,
    /// Which keys of each sensor's deck `acquisition` (band, filter order, resonance,
    /// threshold; `model.json`) replace the values above for that sensor ([`crate::chain`]).
    /// Default all.
    pub from_deck: crate::chain::FromDeck,
    /// Sensor sensitivity, V per m/s². `None` (default): features in m/s².
    pub sensitivity_v_per_ms2: Option<f64>,
    /// The acquisition band-pass, Hz (a Butterworth high-pass and low-pass of `filter_order`,
    /// [`crate::filter`]); a high corner above 0.4 × the sample rate is lowered to it. `None`:
    /// the raw signal. Default 20 kHz – 1 MHz, the band of AE systems for concrete.
    pub band_hz: Option<[f64; 2]>,
    /// Order of each of the two Butterworth filters of the band. Default 4.
    pub filter_order: usize,
    /// A resonant sensor's frequency, Hz, and quality factor, after the band. Default none.
    pub resonance: Option<[f64; 2]>,
    /// Slope of the RA–AF dividing line, Hz per (s per feature unit). Default 1e6
    /// (1 kHz per ms/V).
    pub ra_af_slope: f64,
    /// Hits (or catalogue events) per b-value window. Default 100.
    pub bvalue_window: usize,
    /// Hits between the starts of consecutive windows. Default 10.
    pub bvalue_step: usize,
    /// Method of the windowed b-value. Default Tinti–Mulargia.
    pub bvalue_method: BMethod,
    /// Magnitude bin Δm. Default 0.05 (1 dB of amplitude).
    pub delta_m: f64,
    /// Added to the maximum-curvature m_c. Default 0.
    pub mc_correction: f64,
    /// Ib factors α1, α2. Default 1, 1.
    pub ib_alpha1: f64,
    /// See `ib_alpha1`.
    pub ib_alpha2: f64,
    /// Clustering radius R, m. Default 0.01 m.
    pub cluster_radius_m: f64,
    /// Clustering time window T, s. Default 1e-5 s.
    pub cluster_time_s: f64,
    /// Bar events that enter the catalogue. Default the ruptures: the energy a broken bar
    /// releases, the AE source of the LDEM literature (docs/theory.md §7; with the damage
    /// events too the catalogue b-value measures the spread of single bars' energies).
    pub catalogue_kinds: KindFilter,
    /// Wave speed of the location, m/s. `None` (default): model.json's `p_wave_speed_m_per_s`.
    pub location_speed_m_per_s: Option<f64>,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            threshold: None,
            noise_rule: NoiseRule::PeakTimes(2.0),
            noise_floor_fraction: 1e-3,
            hdt_s: DEFAULT_HDT_S,
            hlt_s: DEFAULT_HLT_S,
            max_duration_s: 10e-3,
            floating: Some(DEFAULT_FLOATING),
            from_deck: crate::chain::FromDeck::default(),
            sensitivity_v_per_ms2: None,
            band_hz: Some(DEFAULT_BAND_HZ),
            filter_order: 4,
            resonance: None,
            ra_af_slope: rafa::DEFAULT_SLOPE,
            bvalue_window: 100,
            bvalue_step: 10,
            bvalue_method: BMethod::TintiMulargia,
            delta_m: 0.05,
            mc_correction: 0.0,
            ib_alpha1: 1.0,
            ib_alpha2: 1.0,
            cluster_radius_m: 0.01,
            cluster_time_s: 1e-5,
            catalogue_kinds: KindFilter::Rupture,
            location_speed_m_per_s: None,
        }
    }
}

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
    /// ([`counting_bound_share`]; 0 with fewer than two hits).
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

/// What [`analyze_run`] found and wrote; also written as `ae_summary.json`.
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

/// Above this share of the counting bound a sensor's hit count is said to be the
/// acquisition's. The detector is dead for at least `τ` = HDT + HLT after each hit, so it
/// records at most one hit per `τ`; a dead-time counter that records `m` hits a second of `λ`
/// bursts (`m = λ/(1 + λτ)`, non-paralysable) misses the share `m·τ` of them. Past a quarter the
/// count follows the acquisition's timing more than the sources.
pub const SATURATED_SHARE: f64 = 0.25;

/// Fewest hits for a share of the counting bound to be a rate, not two hits close together.
const SATURATED_MIN_HITS: usize = 10;

/// `hits × dead / (t_end − first hit)`: the share of the record after the first hit during
/// which the detector, dead for `dead` seconds after each hit, could not have opened another;
/// 0 with fewer than two hits.
pub fn counting_bound_share(hit_times: &[f64], t_end: f64, dead: f64) -> f64 {
    match hit_times.first() {
        Some(&t0) if hit_times.len() > 1 && t_end > t0 => {
            (hit_times.len() as f64 * dead / (t_end - t0)).min(1.0)
        }
        _ => 0.0,
    }
}

/// The one warning of the sensors whose hits fill more than [`SATURATED_SHARE`] of the
/// counting bound (name and share), none if there are none.
fn saturation_warning(saturated: &[(String, f64)], dead: f64) -> Option<String> {
    let (lo, hi) = saturated.iter().fold((1.0f64, 0.0f64), |(lo, hi), (_, s)| {
        (lo.min(*s), hi.max(*s))
    });
    let names: Vec<&str> = saturated.iter().map(|(n, _)| n.as_str()).collect();
    (!saturated.is_empty()).then(|| {
        format!(
            "{}: the hits are {:.0}-{:.0} % of the most that one hit per HDT + HLT = {:.0} us \
             allows after the first: the emission is continuous, and the hit count (and rate, \
             and hits per cluster) follows the acquisition's timing more than the sources; read \
             the cumulative hit energy (ae/cumulative.csv, figure ae_cumulative_energy) or the \
             bar-event catalogue",
            names.join(", "),
            100.0 * lo,
            100.0 * hi,
            dead * 1e6
        )
    })
}

/// Formats a float for CSV: plain decimals in a readable range, exponent form outside it.
pub fn fmt_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn units_for(volts: bool) -> BTreeMap<String, String> {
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

fn check_options(o: &AnalyzeOptions) -> Result<(), AeError> {
    if let Some(t) = o.threshold {
        if !(t.is_finite() && t > 0.0) {
            return Err(AeError::param(
                "threshold",
                t,
                "must be a finite acceleration > 0 m/s^2",
            ));
        }
    }
    if let Some(s) = o.sensitivity_v_per_ms2 {
        if !(s.is_finite() && s > 0.0) {
            return Err(AeError::param(
                "sensitivity",
                s,
                "must be a finite number > 0 V per m/s^2",
            ));
        }
    }
    if !(o.ra_af_slope.is_finite() && o.ra_af_slope >= 0.0) {
        return Err(AeError::param(
            "ra_af_slope",
            o.ra_af_slope,
            "must be a finite number >= 0",
        ));
    }
    if !(o.delta_m.is_finite() && o.delta_m > 0.0) {
        return Err(AeError::param("delta_m", o.delta_m, "must be > 0"));
    }
    if !o.mc_correction.is_finite() {
        return Err(AeError::param(
            "mc_correction",
            o.mc_correction,
            "must be finite",
        ));
    }
    if o.bvalue_window < 2 {
        return Err(AeError::param(
            "bvalue_window",
            o.bvalue_window,
            "must be >= 2",
        ));
    }
    if o.bvalue_step < 1 {
        return Err(AeError::param("bvalue_step", o.bvalue_step, "must be >= 1"));
    }
    for (n, v) in [("ib_alpha1", o.ib_alpha1), ("ib_alpha2", o.ib_alpha2)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(AeError::param(n, v, "must be > 0"));
        }
    }
    Ok(())
}

/// Magnitude statistics of `raw` magnitudes with the options' Δm, m_c correction and Ib factors.
fn bstats(raw: &[f64], o: &AnalyzeOptions, definition: &str) -> BStats {
    let mut notes = Vec::new();
    let dm = o.delta_m;
    let binned = bvalue::bin_magnitudes(raw, dm).unwrap_or_default();
    let mc = match bvalue::mc_max_curvature(&binned, dm, o.mc_correction) {
        Ok(v) => Some(v),
        Err(e) => {
            notes.push(format!("mc: {e}"));
            None
        }
    };
    let mut run = |name: &str, r: Result<BValue, AeError>| match r {
        Ok(v) => Some(BEntry::from(v)),
        Err(e) => {
            notes.push(format!("{name}: {e}"));
            None
        }
    };
    let (aki, utsu, tinti, lsq) = match mc {
        Some(mc) => (
            run("aki", bvalue::b_aki(raw, mc - dm / 2.0)),
            run("utsu", bvalue::b_utsu(&binned, mc, dm)),
            run("tinti_mulargia", bvalue::b_tinti_mulargia(&binned, mc, dm)),
            run("least_squares", bvalue::b_least_squares(&binned, mc, dm)),
        ),
        None => (None, None, None, None),
    };
    let ib = match bvalue::ib_value(raw, o.ib_alpha1, o.ib_alpha2) {
        Ok(v) => Some(v),
        Err(e) => {
            notes.push(format!("ib: {e}"));
            None
        }
    };
    BStats {
        magnitude_definition: definition.to_string(),
        magnitudes: raw.len(),
        delta_m: dm,
        mc,
        aki,
        utsu,
        tinti_mulargia: tinti,
        least_squares: lsq,
        ib,
        ib_alpha1: o.ib_alpha1,
        ib_alpha2: o.ib_alpha2,
        notes,
    }
}

/// Windowed b-values of one source, as rows of `bvalue_time.csv`.
fn windows(
    times: &[f64],
    raw: &[f64],
    mc: Option<f64>,
    o: &AnalyzeOptions,
) -> Vec<bvalue::WindowB> {
    let Some(mc) = mc else { return Vec::new() };
    let dm = o.delta_m;
    let result = if o.bvalue_method == BMethod::Aki {
        bvalue::b_value_windows(
            times,
            raw,
            o.bvalue_window,
            o.bvalue_step,
            Some(mc - dm / 2.0),
            0.0,
            BMethod::Aki,
        )
    } else {
        let binned = bvalue::bin_magnitudes(raw, dm).unwrap_or_default();
        bvalue::b_value_windows(
            times,
            &binned,
            o.bvalue_window,
            o.bvalue_step,
            Some(mc),
            dm,
            o.bvalue_method,
        )
    };
    result.unwrap_or_default()
}

struct Out {
    dir: PathBuf,
}

impl Out {
    /// `name` while it is written: [`OutDir::finish`] renames it over `name`, so that an
    /// analysis cut short leaves the previous file whole, not a truncated one.
    fn partial(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.tmp"))
    }
    fn writer(&self, name: &str, header: &[&str]) -> Result<csv::Writer<fs::File>, AeError> {
        let path = self.partial(name);
        let f = fs::File::create(&path).map_err(|error| AeError::Io {
            path: path.clone(),
            error,
        })?;
        let mut w = csv::Writer::from_writer(f);
        w.write_record(header).map_err(|e| self.err(name, e))?;
        Ok(w)
    }
    fn err(&self, name: &str, e: csv::Error) -> AeError {
        AeError::Io {
            path: self.dir.join(name),
            error: std::io::Error::other(e.to_string()),
        }
    }
    fn io(&self, name: &str, error: std::io::Error) -> AeError {
        AeError::Io {
            path: self.dir.join(name),
            error,
        }
    }
    /// Renames the finished `name.tmp` over `name`.
    fn commit(&self, name: &str) -> Result<(), AeError> {
        fs::rename(self.partial(name), self.dir.join(name)).map_err(|e| self.io(name, e))
    }
    fn finish(&self, name: &str, mut w: csv::Writer<fs::File>) -> Result<(), AeError> {
        w.flush().map_err(|e| self.io(name, e))?;
        self.commit(name)
    }
    fn write_whole(&self, name: &str, text: &str) -> Result<(), AeError> {
        fs::write(self.partial(name), text).map_err(|e| self.io(name, e))?;
        self.commit(name)
    }
}

struct SensorHit {
    sensor: String,
    time_s: f64,
    /// the threshold it was found with, feature unit
    threshold: f64,
    f: crate::features::HitFeatures,
    class: rafa::CrackClass,
}

/// The files [`analyze_run`] writes into `RUN_DIR/ae/`.
pub const OUTPUT_FILES: [&str; 6] = [
    "hits.csv",
    "bvalue_time.csv",
    "cumulative.csv",
    "catalogue_events.csv",
    "located_events.csv",
    "ae_summary.json",
];

/// Removes from `run_dir/ae/` the files [`analyze_run`] writes (stale results of an earlier
/// run), and the folder if nothing else is left in it; any other file stays.
pub fn remove_outputs(run_dir: &Path) -> std::io::Result<()> {
    let dir = run_dir.join("ae");
    // its files, and those it was writing when an analysis was cut short
    let names = OUTPUT_FILES
        .iter()
        .flat_map(|f| [f.to_string(), format!("{f}.tmp")]);
    for f in names {
        match std::fs::remove_file(dir.join(f)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
    }
    // fails harmlessly when the user keeps files there
    let _ = std::fs::remove_dir(&dir);
    Ok(())
}

/// Analyses the run folder `run_dir` with `opts` and writes `run_dir/ae/` (see the module doc).
///
/// Errors: bad options, unreadable or malformed inputs (naming file, line and column), a folder
/// with neither `sensors.csv` nor `events.csv`, or an unwritable output folder.
pub fn analyze_run(run_dir: &Path, opts: &AnalyzeOptions) -> Result<AnalyzeSummary, AeError> {
    check_options(opts)?;
    if !run_dir.is_dir() {
        return Err(AeError::Io {
            path: run_dir.to_path_buf(),
            error: std::io::Error::new(std::io::ErrorKind::NotFound, "run folder not found"),
        });
    }
    let sensors_path = run_dir.join("sensors.csv");
    let events_path = run_dir.join("events.csv");
    let mut missing = Vec::new();
    let mut warnings: Vec<String> = [&sensors_path, &events_path]
        .iter()
        .filter(|p| p.is_file() && io::ends_mid_line(p))
        .map(|p| {
            format!(
                "{} ends in the middle of a row (the run was cut short): its partial last row \
                 was left out",
                p.display()
            )
        })
        .collect();
    let waves = if sensors_path.is_file() {
        Some(io::read_waveform_csv(&sensors_path)?)
    } else {
        missing.push("sensors.csv".to_string());
        None
    };
    let events = if events_path.is_file() {
        Some(io::read_events_csv(&events_path)?)
    } else {
        missing.push("events.csv".to_string());
        None
    };
    if waves.is_none() && events.is_none() {
        return Err(AeError::NothingToAnalyse {
            dir: run_dir.to_path_buf(),
        });
    }
    let out = Out {
        dir: run_dir.join("ae"),
    };
    fs::create_dir_all(&out.dir).map_err(|error| AeError::Io {
        path: out.dir.clone(),
        error,
    })?;

    let volts = opts.sensitivity_v_per_ms2.is_some();
    let scale = opts.sensitivity_v_per_ms2.unwrap_or(1.0);
    let units = units_for(volts);
    let signal_unit = if volts { "V" } else { "m/s^2" };
    // Feature values written: energy in eu and signal strength in nVs for volts.
    let (energy_factor, ss_factor) = if volts {
        (1.0 / EU_V2S, 1e9)
    } else {
        (1.0, 1.0)
    };
    let first_event_time = events.as_ref().and_then(|ev| {
        ev.iter()
            .map(|e| e.time_s)
            .filter(|t| t.is_finite())
            .min_by(|a, b| a.total_cmp(b))
    });

    let mut sensor_summaries = Vec::new();
    // the counting bound's dead time after each hit, and the sensors that fill it
    let dead = opts.hdt_s + opts.hlt_s;
    let mut saturated: Vec<(String, f64)> = Vec::new();
    let mut all_hits: Vec<SensorHit> = Vec::new();
    let mut bt_rows: Vec<(String, bvalue::WindowB)> = Vec::new();
    if let Some(w) = &waves {
        let t = &w.time_s;
        let (t0, t1) = (t[0], t[t.len() - 1]);
        let (noise_end_time, why) = match first_event_time {
            Some(te) => (te, format!("before the first bar event (t = {te} s)")),
            None => (
                t0 + 0.05 * (t1 - t0),
                "before 5 % of the record (no bar events)".to_string(),
            ),
        };
        let noise_end = t.partition_point(|v| *v < noise_end_time);
        let chains = crate::chain::sensor_chains(run_dir);
        for ch in &w.channels {
            // this sensor's chain: its deck keys over the options
            let own = chains.get(&ch.name).map(|c| c.applied(opts));
            let opts = own.as_ref().unwrap_or(opts);
            // the band-pass rings for a few periods of its low corner after the record starts
            let settle = opts.band_hz.map_or(0.0, |b| SETTLE_PERIODS / b[0]);
            let settled = t.partition_point(|v| *v < t0 + settle);
            let noise_start = if settled < noise_end { settled } else { 0 };
            let why = if noise_start > 0 {
                format!(
                    "{why}, from t = {} s (the band-pass settled)",
                    t[noise_start]
                )
            } else {
                why.clone()
            };
            let (filter, filter_how) = acquisition(opts, w.sample_rate_hz)?;
            let raw: Vec<f64> = ch.samples.iter().map(|v| v * scale).collect();
            let mut x = filter.apply(&raw);
            // the detector arms once the band-pass has settled (or at the first bar event)
            x[..noise_start].iter_mut().for_each(|v| *v = 0.0);
            let (threshold, source, how, noise_t) = match opts.threshold {
                Some(thr) => (thr * scale, "given", format!("given: {thr} m/s^2"), None),
                None => {
                    let a = hits::auto_threshold(
                        &x[noise_start..],
                        noise_end - noise_start,
                        opts.noise_rule,
                        opts.noise_floor_fraction,
                    )?;
                    (
                        a.threshold,
                        "automatic",
                        format!("{} {why}", a.how),
                        Some(noise_end_time),
                    )
                }
            };
            let how = match opts.floating {
                Some(f) => format!(
                    "{how}; floating: at least {} x the mean |x| over the {} s before each \
                     sample while armed",
                    f.factor, f.window_s
                ),
                None => how,
            };
            let params = HitParams {
                threshold,
                hdt_s: opts.hdt_s,
                hlt_s: opts.hlt_s,
                max_duration_s: opts.max_duration_s,
                floating: opts.floating,
            };
            let found = hits::detect_hits(&x, w.sample_rate_hz, &params)?;
            let mut times = Vec::with_capacity(found.len());
            let mut mags = Vec::with_capacity(found.len());
            let mut classes = RaAfCounts::default();
            let mut total_energy = 0.0;
            for h in &found {
                let mut f = h.features;
                f.energy *= energy_factor;
                f.signal_strength *= ss_factor;
                let class = rafa::classify(f.ra, f.af_hz, opts.ra_af_slope);
                match class {
                    rafa::CrackClass::Tensile => classes.tensile += 1,
                    rafa::CrackClass::Shear => classes.shear += 1,
                }
                total_energy += f.energy;
                times.push(t[h.start_index]);
                mags.push(bvalue::magnitude_from_db(f.amplitude_db));
                all_hits.push(SensorHit {
                    sensor: ch.name.clone(),
                    time_s: t[h.start_index],
                    threshold: h.threshold,
                    f,
                    class,
                });
            }
            let definition = if volts {
                "amplitude_db / 20 (dB_AE re 1 uV)"
            } else {
                "amplitude_db / 20 (dB re 1 um/s^2)"
            };
            let stats = bstats(&mags, opts, definition);
            let win = windows(&times, &mags, stats.mc, opts);
            let nwin = win.len();
            bt_rows.extend(win.into_iter().map(|v| (ch.name.clone(), v)));
            let share = counting_bound_share(&times, t.last().copied().unwrap_or(0.0), dead);
            if times.len() >= SATURATED_MIN_HITS && share > SATURATED_SHARE {
                saturated.push((ch.name.clone(), share));
            }
            sensor_summaries.push(SensorSummary {
                name: ch.name.clone(),
                sample_rate_hz: w.sample_rate_hz,
                filter: filter_how.clone(),
                samples: x.len(),
                threshold,
                threshold_ms2: threshold / scale,
                threshold_unit: signal_unit.to_string(),
                threshold_source: source.to_string(),
                threshold_how: how,
                noise_end_time_s: noise_t,
                hits: found.len(),
                hits_at_max_duration: found
                    .iter()
                    .filter(|h| h.ended_by == HitEnd::MaxDuration)
                    .count(),
                counting_bound_share: share,
                total_energy,
                bvalue: stats,
                ra_af: classes,
                bvalue_windows: nwin,
            });
        }
    }

    warnings.extend(saturation_warning(&saturated, dead));

    // Catalogue.
    let mut clusters = Vec::new();
    let mut catalogue_summary = None;
    if let Some(ev) = &events {
        let params = ClusterParams {
            radius_m: opts.cluster_radius_m,
            time_s: opts.cluster_time_s,
        };
        clusters = catalogue::cluster_events(ev, &params, opts.catalogue_kinds)?;
        let times: Vec<f64> = clusters
            .iter()
            .filter(|c| c.magnitude.is_finite())
            .map(|c| c.time_s)
            .collect();
        let mags: Vec<f64> = clusters
            .iter()
            .filter(|c| c.magnitude.is_finite())
            .map(|c| c.magnitude)
            .collect();
        let stats = bstats(
            &mags,
            opts,
            "0.5 * log10(energy_j / 1 J) of the clustered event",
        );
        let win = windows(&times, &mags, stats.mc, opts);
        let nwin = win.len();
        bt_rows.extend(win.into_iter().map(|v| ("catalogue".to_string(), v)));
        catalogue_summary = Some(CatalogueSummary {
            bar_events: ev.len(),
            damage_events: ev.iter().filter(|e| e.kind == EventKind::Damage).count(),
            rupture_events: ev.iter().filter(|e| e.kind == EventKind::Rupture).count(),
            kinds_used: opts.catalogue_kinds,
            bar_events_used: ev
                .iter()
                .filter(|e| opts.catalogue_kinds.accepts(e.kind))
                .count(),
            clustered_events: clusters.len(),
            cluster_radius_m: opts.cluster_radius_m,
            cluster_time_s: opts.cluster_time_s,
            total_energy_j: clusters.iter().map(|c| c.energy_j).sum(),
            bvalue: stats,
            bvalue_windows: nwin,
        });
    }

    // hits.csv
    let name = "hits.csv";
    let mut w = out.writer(
        name,
        &[
            "sensor",
            "hit",
            "time_s",
            "amplitude",
            "amplitude_db",
            "rise_time_s",
            "duration_s",
            "counts",
            "energy",
            "signal_strength",
            "rms",
            "ra",
            "af_hz",
            "class",
            "threshold",
        ],
    )?;
    let mut per_sensor: BTreeMap<&str, usize> = BTreeMap::new();
    for h in &all_hits {
        let k = per_sensor.entry(h.sensor.as_str()).or_insert(0);
        *k += 1;
        let f = &h.f;
        w.write_record([
            h.sensor.clone(),
            k.to_string(),
            fmt_f64(h.time_s),
            fmt_f64(f.amplitude),
            fmt_f64(f.amplitude_db),
            fmt_f64(f.rise_time_s),
            fmt_f64(f.duration_s),
            f.counts.to_string(),
            fmt_f64(f.energy),
            fmt_f64(f.signal_strength),
            fmt_f64(f.rms),
            fmt_f64(f.ra),
            fmt_f64(f.af_hz),
            h.class.name().to_string(),
            fmt_f64(h.threshold),
        ])
        .map_err(|e| out.err(name, e))?;
    }
    out.finish(name, w)?;

    // bvalue_time.csv
    let name = "bvalue_time.csv";
    let mut w = out.writer(name, &["source", "window_end_time_s", "b", "sigma", "n"])?;
    for (src, v) in &bt_rows {
        w.write_record([
            src.clone(),
            fmt_f64(v.window_end_time_s),
            fmt_f64(v.value.b),
            fmt_f64(v.value.sigma),
            v.value.n.to_string(),
        ])
        .map_err(|e| out.err(name, e))?;
    }
    out.finish(name, w)?;

    // cumulative.csv: per sensor (hits are in time order within a sensor), then the catalogue.
    let name = "cumulative.csv";
    let mut w = out.writer(
        name,
        &["time_s", "source", "cumulative_hits", "cumulative_energy"],
    )?;
    let mut acc: BTreeMap<&str, (usize, f64)> = BTreeMap::new();
    for h in &all_hits {
        let a = acc.entry(h.sensor.as_str()).or_insert((0, 0.0));
        a.0 += 1;
        a.1 += h.f.energy;
        w.write_record([
            fmt_f64(h.time_s),
            h.sensor.clone(),
            a.0.to_string(),
            fmt_f64(a.1),
        ])
        .map_err(|e| out.err(name, e))?;
    }
    let mut e_acc = 0.0;
    for (i, c) in clusters.iter().enumerate() {
        e_acc += c.energy_j;
        w.write_record([
            fmt_f64(c.time_s),
            "catalogue".to_string(),
            (i + 1).to_string(),
            fmt_f64(e_acc),
        ])
        .map_err(|e| out.err(name, e))?;
    }
    out.finish(name, w)?;

    // catalogue_events.csv
    let name = "catalogue_events.csv";
    let mut w = out.writer(
        name,
        &[
            "event",
            "time_s",
            "x_m",
            "y_m",
            "z_m",
            "bars",
            "energy_j",
            "magnitude",
        ],
    )?;
    for (i, c) in clusters.iter().enumerate() {
        w.write_record([
            (i + 1).to_string(),
            fmt_f64(c.time_s),
            fmt_f64(c.position[0]),
            fmt_f64(c.position[1]),
            fmt_f64(c.position[2]),
            c.bars.to_string(),
            fmt_f64(c.energy_j),
            fmt_f64(c.magnitude),
        ])
        .map_err(|e| out.err(name, e))?;
    }
    out.finish(name, w)?;

    // located_events.csv
    let (location, located) = match &waves {
        Some(w) => {
            let names: Vec<String> = w.channels.iter().map(|c| c.name.clone()).collect();
            let times: Vec<hitevents::HitTime> = all_hits
                .iter()
                .filter_map(|h| {
                    let sensor = names.iter().position(|n| *n == h.sensor)?;
                    Some(hitevents::HitTime {
                        sensor,
                        time_s: h.time_s,
                    })
                })
                .collect();
            let (s, l) = hitevents::locate_run(
                run_dir,
                &names,
                &times,
                &clusters,
                opts.location_speed_m_per_s,
            );
            (Some(s), l)
        }
        None => (None, Vec::new()),
    };
    let name = "located_events.csv";
    let mut w = out.writer(
        name,
        &[
            "event",
            "origin_time_s",
            "x_m",
            "y_m",
            "z_m",
            "sensors",
            "residual_s",
            "catalogue_event",
            "error_m",
        ],
    )?;
    for (i, l) in located.iter().enumerate() {
        w.write_record([
            (i + 1).to_string(),
            fmt_f64(l.origin_time_s),
            fmt_f64(l.position[0]),
            fmt_f64(l.position[1]),
            fmt_f64(l.position[2]),
            l.sensors.to_string(),
            fmt_f64(l.residual_s),
            l.matched.map_or(String::new(), |m| (m.0 + 1).to_string()),
            l.matched.map_or(String::new(), |m| fmt_f64(m.1)),
        ])
        .map_err(|e| out.err(name, e))?;
    }
    out.finish(name, w)?;

    let catalogue_units: BTreeMap<String, String> = [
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
    .collect();
    let summary = AnalyzeSummary {
        run_dir: run_dir.to_path_buf(),
        output_dir: out.dir.clone(),
        signal_unit: signal_unit.to_string(),
        sensitivity_v_per_ms2: opts.sensitivity_v_per_ms2,
        units,
        catalogue_units,
        options: opts.clone(),
        sensors: sensor_summaries,
        catalogue: catalogue_summary,
        location,
        missing_inputs: missing,
        warnings,
        files: OUTPUT_FILES.iter().map(|f| format!("ae/{f}")).collect(),
    };
    let path = out.dir.join("ae_summary.json");
    let text = serde_json::to_string_pretty(&summary).map_err(|e| AeError::Io {
        path: path.clone(),
        error: std::io::Error::other(e.to_string()),
    })?;
    out.write_whole("ae_summary.json", &(text + "\n"))?;
    Ok(summary)
}
