//! The AE analysis of a run folder: reads `RUN_DIR/sensors.csv` and `RUN_DIR/events.csv`
//! (either may be missing) and writes `RUN_DIR/ae/`:
//!
//! | file | columns |
//! |---|---|
//! | `hits.csv` | `sensor,hit,time_s,amplitude,amplitude_db,rise_time_s,duration_s,counts,energy,signal_strength,rms,ra,af_hz,class,threshold` |
//! | `bvalue_time.csv` | `source,window_end_time_s,b,sigma,n` |
//! | `cumulative.csv` | `time_s,source,cumulative_hits,cumulative_energy` |
//! | `catalogue_events.csv` | `event,time_s,x_m,y_m,z_m,bars,energy_j,magnitude` |
//! | `located_events.csv` | `event,origin_time_s,x_m,y_m,z_m,sensors,residual_s,catalogue_event,error_m` |
//! | `ae_summary.json` | units, thresholds, per-sensor and catalogue statistics, missing inputs |
//!
//! All six files are always written (a file whose source is missing has only its header). With
//! sensors, the hits and their transient records are also exported as Vallen files,
//! `hits.pridb` and `hits.tradb` ([`VALLEN_FILES`], module `export`).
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
//!
//! | part | what it owns |
//! |---|---|
//! | [`options`] | the options, their defaults for a simulated run, and their check |
//! | `sensors` | each sensor's chain, threshold, hits, features and counting bound |
//! | `magnitudes` | the magnitude statistics and windowed b-values of a source |
//! | [`summary`] | what `ae_summary.json` reports (its structure is [`ldem_format::AeSummary`]), and the units of the columns |
//! | `write` | the files of `RUN_DIR/ae/` |
//! | `lab` | the same files for a laboratory test's Vallen files ([`analyze_lab`]) |

use std::fs;
use std::path::Path;

use crate::catalogue::{self, AeEvent, BarEvent, ClusterParams, EventKind};
use crate::hitevents::{self, Located, LocationSummary};
use crate::io::{self, WaveformSet};
use crate::AeError;

mod export;
mod lab;
mod magnitudes;
pub mod options;
mod sensors;
pub mod summary;
mod write;

pub use export::VALLEN_FILES;
pub use lab::{analyze_lab, LabTest};
pub use options::{
    AnalyzeOptions, DEFAULT_BAND_HZ, DEFAULT_FLOATING, DEFAULT_HDT_S, DEFAULT_HLT_S,
    MAX_CORNER_FRACTION, SETTLE_PERIODS,
};
pub use sensors::{counting_bound_share, SATURATED_SHARE};
pub use summary::{AnalyzeSummary, BEntry, BStats, CatalogueSummary, SensorSummary};
pub use write::fmt_f64;

use sensors::SensorHit;
use write::Out;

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
    let names = (OUTPUT_FILES.iter().chain(&VALLEN_FILES))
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
    options::check_options(opts)?;
    let inputs = Inputs::read(run_dir)?;
    analyze_inputs(run_dir, inputs, opts, None)
}

/// A record synthesised at laboratory time ([`crate::synth`]), which the analysis reads in place
/// of `sensors.csv`, with the run's bar events at laboratory time.
pub struct Synthesised {
    /// The sensors' synthesised records.
    pub waves: WaveformSet,
    /// The bar events, each at its laboratory time.
    pub events: Vec<BarEvent>,
    /// How they were made (`ae_summary.json` `synthesis`).
    pub synthesis: ldem_format::Synthesis,
}

/// Analyses the synthesised record `s` of the run folder `run_dir` with `opts`, as
/// [`analyze_run`] does its direct record, and writes `run_dir/ae/`.
pub fn analyze_synthesised(
    run_dir: &Path,
    opts: &AnalyzeOptions,
    s: Synthesised,
) -> Result<AnalyzeSummary, AeError> {
    options::check_options(opts)?;
    let inputs = Inputs {
        waves: Some(s.waves),
        events: Some(s.events),
        missing: Vec::new(),
        warnings: Vec::new(),
    };
    analyze_inputs(run_dir, inputs, opts, Some(s.synthesis))
}

/// The analysis of `inputs`, written into `run_dir/ae/`.
fn analyze_inputs(
    run_dir: &Path,
    inputs: Inputs,
    opts: &AnalyzeOptions,
    synthesis: Option<ldem_format::Synthesis>,
) -> Result<AnalyzeSummary, AeError> {
    let out = Out {
        dir: run_dir.join("ae"),
    };
    fs::create_dir_all(&out.dir).map_err(|error| AeError::Io {
        path: out.dir.clone(),
        error,
    })?;
    let first_event_time = inputs.events.as_ref().and_then(|ev| {
        ev.iter()
            .map(|e| e.time_s)
            .filter(|t| t.is_finite())
            .min_by(|a, b| a.total_cmp(b))
    });
    let mut sensors = match &inputs.waves {
        Some(w) => sensors::analyze_sensors(run_dir, w, first_event_time, opts)?,
        None => sensors::Sensors::default(),
    };
    let mut warnings = inputs.warnings;
    warnings.extend(sensors.warning.take());
    let (clusters, catalogue_summary) = match &inputs.events {
        Some(ev) => {
            let (clusters, summary) = analyze_catalogue(ev, opts, &mut sensors.windows)?;
            (clusters, Some(summary))
        }
        None => (Vec::new(), None),
    };
    out.hits(&sensors.hits)?;
    out.bvalue_time(&sensors.windows)?;
    out.cumulative(&sensors.hits, &clusters)?;
    out.catalogue(&clusters)?;
    let (location, located) = locate(
        run_dir,
        inputs.waves.as_ref(),
        &sensors.hits,
        &clusters,
        opts,
    );
    out.located(&located)?;
    let mut files: Vec<String> = OUTPUT_FILES.iter().map(|f| format!("ae/{f}")).collect();
    if let Some(w) = &inputs.waves {
        let names: Vec<String> = w.channels.iter().map(|c| c.name.clone()).collect();
        let run = run_dir
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into());
        export::export(&out, &run, &names, &sensors)?;
        files.extend(VALLEN_FILES.iter().map(|f| format!("ae/{f}")));
    }
    // in volts through the option's sensitivity, or the deck's of every sensor
    let volts = opts.sensitivity_v_per_ms2.is_some() || sensors.volts;
    let summary = AnalyzeSummary {
        format_version: ldem_format::FORMAT_VERSION.to_string(),
        run_dir: run_dir.to_path_buf(),
        output_dir: out.dir.clone(),
        signal_unit: if volts { "V" } else { "m/s^2" }.to_string(),
        sensitivity_v_per_ms2: opts.sensitivity_v_per_ms2.or(sensors.sensitivity),
        units: summary::units_for(volts),
        catalogue_units: summary::catalogue_units(),
        options: opts.clone(),
        sensors: sensors.summaries,
        catalogue: catalogue_summary,
        location,
        missing_inputs: inputs.missing,
        warnings,
        files,
        laboratory: None,
        synthesis,
    };
    out.summary(&summary)?;
    Ok(summary)
}

/// What the run folder holds to analyse: its sensors' records and its bar events, either of
/// which may be missing, and the warnings of a file cut short.
struct Inputs {
    waves: Option<WaveformSet>,
    events: Option<Vec<BarEvent>>,
    missing: Vec<String>,
    warnings: Vec<String>,
}

impl Inputs {
    fn read(run_dir: &Path) -> Result<Inputs, AeError> {
        if !run_dir.is_dir() {
            return Err(AeError::Io {
                path: run_dir.to_path_buf(),
                error: std::io::Error::new(std::io::ErrorKind::NotFound, "run folder not found"),
            });
        }
        let sensors_path = run_dir.join("sensors.csv");
        let events_path = run_dir.join("events.csv");
        let mut missing = Vec::new();
        let warnings: Vec<String> = [&sensors_path, &events_path]
            .iter()
            .filter(|p| p.is_file() && io::ends_mid_line(p))
            .map(|p| {
                format!(
                    "{} ends in the middle of a row (the run was cut short): its partial last \
                     row was left out",
                    p.display()
                )
            })
            .collect();
        let waves = if !sensors_path.is_file() {
            missing.push("sensors.csv".to_string());
            None
        } else if std::fs::metadata(&sensors_path).is_ok_and(|m| m.len() == 0) {
            missing.push(
                "the sensors of sensors.csv (the file is empty, not even its header row: the \
                 run stopped before writing it, or it was emptied)"
                    .to_string(),
            );
            None
        } else if io::waveform_channel_count(&sensors_path)? == 0 {
            // the deck has no [[sensor]]: the bar events are still clustered
            missing.push("the sensors of sensors.csv (the deck has none)".to_string());
            None
        } else {
            Some(io::read_waveform_csv(&sensors_path)?)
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
        Ok(Inputs {
            waves,
            events,
            missing,
            warnings,
        })
    }
}

/// The bar events clustered into AE events ([`crate::catalogue`]), their summary, and their
/// windowed b-values added to `windows` as the source `catalogue`.
fn analyze_catalogue(
    ev: &[BarEvent],
    opts: &AnalyzeOptions,
    windows: &mut Vec<(String, crate::bvalue::WindowB)>,
) -> Result<(Vec<AeEvent>, CatalogueSummary), AeError> {
    let params = ClusterParams {
        radius_m: opts.cluster_radius_m,
        time_s: opts.cluster_time_s,
    };
    let clusters = catalogue::cluster_events(ev, &params, opts.catalogue_kinds)?;
    let finite = || clusters.iter().filter(|c| c.magnitude.is_finite());
    let times: Vec<f64> = finite().map(|c| c.time_s).collect();
    let mags: Vec<f64> = finite().map(|c| c.magnitude).collect();
    let stats = magnitudes::bstats(
        &mags,
        opts,
        "0.5 * log10(energy_j / 1 J) of the clustered event",
    );
    let win = magnitudes::windows(&times, &mags, stats.mc, opts);
    let nwin = win.len();
    windows.extend(win.into_iter().map(|v| ("catalogue".to_string(), v)));
    let summary = CatalogueSummary {
        bar_events: ev.len(),
        damage_events: ev.iter().filter(|e| e.kind == EventKind::Damage).count(),
        rupture_events: ev.iter().filter(|e| e.kind == EventKind::Rupture).count(),
        kinds_used: opts.catalogue_kinds.name().to_string(),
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
    };
    Ok((clusters, summary))
}

/// The hit events of the sensors located and matched with `clusters` ([`crate::hitevents`]);
/// none without sensors.
fn locate(
    run_dir: &Path,
    waves: Option<&WaveformSet>,
    hits: &[SensorHit],
    clusters: &[AeEvent],
    opts: &AnalyzeOptions,
) -> (Option<LocationSummary>, Vec<Located>) {
    let Some(w) = waves else {
        return (None, Vec::new());
    };
    let names: Vec<String> = w.channels.iter().map(|c| c.name.clone()).collect();
    let times: Vec<hitevents::HitTime> = hits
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
        clusters,
        opts.location_speed_m_per_s,
    );
    (Some(s), l)
}
