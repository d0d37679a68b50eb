//! `ldem ae …`: acoustic-emission analysis of waveforms, hits, magnitudes, arrivals and run
//! folders, on top of the `ldem-ae` library. Human-readable text by default, one JSON value with
//! `--json` (an object; a list of hits for `ldem ae hits --json`).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use serde_json::{json, Value};

use ldem_ae::analyze::{analyze_run, fmt_f64, AnalyzeOptions, AnalyzeSummary, BStats};
use ldem_ae::bvalue::{self, BMethod};
use ldem_ae::catalogue::KindFilter;
use ldem_ae::features::{hit_features, HitFeatures};
use ldem_ae::hits::{detect_hits, HitParams};
use ldem_ae::io::{read_arrivals_csv, read_numeric_column, read_waveform_csv, WaveformSet};
use ldem_ae::locate::locate;
use ldem_ae::pickers::{self, PickerMethod};

/// The `ldem ae` subcommands.
#[derive(Debug, Subcommand)]
pub enum AeCommand {
    /// Features of a whole waveform taken as one hit, or of each record of a Vallen .tradb
    /// (vallenae definitions; units assume volts)
    Features(FeaturesArgs),
    /// Arrival time of a waveform by a picker
    Pick(PickArgs),
    /// Hits of a continuous signal, with their features (CSV on stdout, or a JSON list)
    Hits(HitsArgs),
    /// b-value of a column of magnitudes
    Bvalue(BvalueArgs),
    /// Source location from arrival times (columns x_m, y_m, optional z_m, time_s)
    Locate(LocateArgs),
    /// Analyse a run folder (writes RUN_DIR/ae/), or a laboratory test's Vallen files
    /// (--pridb, --out DIR: writes DIR/ae/ and its figures)
    Analyze(Box<AnalyzeArgs>),
    /// The hits of a Vallen .pridb or the transient records of a .tradb (CSV, or JSON)
    Read(crate::cmd_ae_read::ReadArgs),
}

/// The arguments of `ldem ae features`.
#[derive(Debug, Args)]
pub struct FeaturesArgs {
    /// Waveform CSV (`time_s`, then one column per channel), or a Vallen .tradb
    wave: PathBuf,
    /// Threshold, in the signal's unit (V, or m/s² for a simulated sensor); required for a CSV,
    /// for a .tradb each record's own by default
    #[arg(long)]
    threshold: Option<f64>,
    /// Channel (column) to use; default: the first after `time_s`
    #[arg(long)]
    channel: Option<String>,
    /// Only the record of this TRAI (.tradb)
    #[arg(long)]
    trai: Option<i64>,
    /// Print one JSON object
    #[arg(long)]
    json: bool,
}

/// The arguments of `ldem ae pick`.
#[derive(Debug, Args)]
pub struct PickArgs {
    /// Waveform CSV
    wave: PathBuf,
    /// Picker
    #[arg(long, value_enum)]
    method: PickMethodArg,
    /// Hinkley's divisor of the negative trend
    #[arg(long, default_value_t = 5.0)]
    alpha: f64,
    /// Window of the energy-ratio pickers, samples
    #[arg(long, default_value_t = 100)]
    window: usize,
    /// Use only the first N samples
    #[arg(long)]
    samples: Option<usize>,
    /// Channel (column) to use; default: the first
    #[arg(long)]
    channel: Option<String>,
    /// Print one JSON object
    #[arg(long)]
    json: bool,
}

/// The arguments of `ldem ae hits`.
#[derive(Debug, Args)]
pub struct HitsArgs {
    /// Waveform CSV
    wave: PathBuf,
    /// Threshold, in the signal's unit
    #[arg(long)]
    threshold: f64,
    #[command(flatten)]
    timing: HitTiming,
    /// Channel (column) to use; default: the first
    #[arg(long)]
    channel: Option<String>,
    /// Print a JSON list of hits
    #[arg(long)]
    json: bool,
}

/// The arguments of `ldem ae bvalue`.
#[derive(Debug, Args)]
pub struct BvalueArgs {
    /// Any CSV with a header
    file: PathBuf,
    /// Column holding the magnitudes (or amplitudes in dB with --db)
    #[arg(long)]
    column: String,
    /// Estimator
    #[arg(long, value_enum)]
    method: BMethodArg,
    /// Completeness magnitude; default: maximum curvature
    #[arg(long)]
    mc: Option<f64>,
    /// Magnitude binning; default 0.1, or 0.05 (1 dB) with --db
    #[arg(long = "delta-m")]
    delta_m: Option<f64>,
    /// The column holds amplitudes in dB: magnitude = value / 20
    #[arg(long)]
    db: bool,
    /// Print one JSON object
    #[arg(long)]
    json: bool,
}

/// The arguments of `ldem ae locate`.
#[derive(Debug, Args)]
pub struct LocateArgs {
    /// Arrival table CSV, one row per sensor
    arrivals: PathBuf,
    /// Wave speed, m/s
    #[arg(long)]
    speed: f64,
    /// Print one JSON object
    #[arg(long)]
    json: bool,
}

/// The arguments of `ldem ae analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// The run folder (with sensors.csv and/or events.csv)
    #[arg(required_unless_present = "pridb", conflicts_with = "pridb")]
    run_dir: Option<PathBuf>,
    /// A laboratory test's hits: a Vallen .pridb (with --out)
    #[arg(long, requires = "out")]
    pub pridb: Option<PathBuf>,
    /// Its transient records, a Vallen .tradb: the hits' features computed from them
    #[arg(long, requires = "pridb")]
    pub tradb: Option<PathBuf>,
    /// Its sensors' positions: a CSV of channel,x_m,y_m[,z_m] (locates the hit events; give
    /// --speed)
    #[arg(long, requires = "pridb")]
    pub sensors: Option<PathBuf>,
    /// The folder a laboratory test's analysis writes (DIR/ae/, DIR/plots/, DIR/report.html)
    #[arg(long, requires = "pridb")]
    pub out: Option<PathBuf>,
    /// The time a laboratory test's normalised time divides by, s [default: its last hit's]
    #[arg(long = "end-time", requires = "pridb")]
    pub end_time: Option<f64>,
    /// Synthesise the run's AE at laboratory time: laboratory seconds per simulated second
    /// (each cluster of ruptures at F times its time, through the sensors' Green's functions),
    /// and analyse that record in place of sensors.csv [default: the deck's
    /// acquisition.time_scale, else the direct record]
    #[arg(long = "time-scale", conflicts_with = "pridb")]
    pub time_scale: Option<f64>,
    /// The noise floor of the synthesised record, m/s² (RMS) [default: the direct record's
    /// before the first bar event]
    #[arg(long = "noise-rms", requires = "time_scale")]
    pub noise_rms: Option<f64>,
    /// Threshold, m/s², for every sensor; default: a sensor's deck `acquisition.threshold`,
    /// else 2 × its peak noise before the first bar event
    #[arg(long)]
    threshold: Option<f64>,
    /// Sensor sensitivity, V per m/s²: features in V, dB_AE, eu, nVs
    #[arg(long)]
    sensitivity: Option<f64>,
    /// Acquisition band-pass LOW,HIGH in Hz for every sensor (Butterworth; the high corner
    /// at most 0.4 × the sample rate) [default: a sensor's deck `acquisition.band`, else
    /// 20000,1000000]
    #[arg(long, value_delimiter = ',')]
    band: Option<Vec<f64>>,
    /// Analyse the raw signal of every sensor, with no band-pass
    #[arg(long = "no-band", conflicts_with = "band")]
    no_band: bool,
    /// Order of each Butterworth filter of the band [default: the deck's, else 4]
    #[arg(long = "filter-order")]
    filter_order: Option<usize>,
    /// A resonant sensor FREQUENCY,Q (Hz, quality factor) after the band, for every sensor
    /// [default: the deck's, else none]
    #[arg(long, value_delimiter = ',')]
    resonance: Option<Vec<f64>>,
    #[command(flatten)]
    timing: HitTiming,
    /// Slope of the RA–AF dividing line, Hz per (s per feature unit)
    #[arg(long = "ra-af-slope", default_value_t = 1e6)]
    ra_af_slope: f64,
    /// Hits per b-value window
    #[arg(long, default_value_t = 100)]
    window: usize,
    /// Hits between b-value windows
    #[arg(long, default_value_t = 10)]
    step: usize,
    /// Magnitude binning Δm
    #[arg(long = "delta-m", default_value_t = 0.05)]
    delta_m: f64,
    /// Clustering radius of bar events, m
    #[arg(long = "cluster-radius", default_value_t = 0.01)]
    cluster_radius: f64,
    /// Clustering time window of bar events, s
    #[arg(long = "cluster-time", default_value_t = 1e-5)]
    cluster_time: f64,
    /// Bar events that enter the catalogue
    #[arg(long, value_enum, default_value_t = KindsArg::Rupture)]
    kinds: KindsArg,
    /// Wave speed of the source location, m/s (default: model.json's P-wave speed)
    #[arg(long)]
    speed: Option<f64>,
    /// Print the summary as one JSON object
    #[arg(long)]
    pub json: bool,
}

/// When a hit starts and ends (the options of `hits` and `analyze`).
#[derive(Debug, Clone, Copy, Args)]
pub struct HitTiming {
    /// Hit definition time, s
    #[arg(long, default_value_t = ldem_ae::analyze::DEFAULT_HDT_S)]
    hdt: f64,
    /// Hit lockout time, s
    #[arg(long, default_value_t = ldem_ae::analyze::DEFAULT_HLT_S)]
    hlt: f64,
    /// Maximum hit duration, s
    #[arg(long = "max-duration", default_value_t = 10e-3)]
    max_duration: f64,
    /// Peak definition time, s: a hit's peak is latched once this time passes with no higher
    /// sample, and its amplitude and rise time are that peak's [default: none, the hit's largest
    /// peak]
    #[arg(long)]
    pdt: Option<f64>,
    /// The floating threshold K: the threshold at each sample is K × the mean |signal| over the
    /// --float-window before it, where that is above the fixed threshold
    #[arg(long = "float", default_value_t = ldem_ae::analyze::DEFAULT_FLOATING.factor)]
    float: f64,
    /// The window of the floating threshold, s
    #[arg(long = "float-window", default_value_t = ldem_ae::analyze::DEFAULT_FLOATING.window_s)]
    float_window: f64,
    /// A fixed threshold only, with no floating part
    #[arg(long = "no-float")]
    no_float: bool,
}

impl HitTiming {
    /// The floating threshold asked for, if any.
    pub fn floating(&self) -> Option<ldem_ae::hits::Floating> {
        (!self.no_float).then_some(ldem_ae::hits::Floating {
            factor: self.float,
            window_s: self.float_window,
        })
    }
}

/// Pickers on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PickMethodArg {
    /// Hinkley criterion (--alpha)
    Hinkley,
    /// Akaike information criterion
    Aic,
    /// Energy ratio (--window)
    EnergyRatio,
    /// Modified energy ratio (--window)
    ModifiedEnergyRatio,
}

/// b-value methods on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BMethodArg {
    /// Aki, continuous magnitudes
    Aki,
    /// Utsu, binned magnitudes
    Utsu,
    /// Tinti–Mulargia, binned magnitudes
    Tinti,
    /// Least squares on the cumulative distribution
    Lsq,
}

/// Bar-event kinds on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum KindsArg {
    /// Damage and rupture events
    All,
    /// Damage events only
    Damage,
    /// Rupture events only
    Rupture,
}

fn load(wave: &Path) -> Result<WaveformSet> {
    if ldem_ae::io::ends_mid_line(wave) {
        eprintln!(
            "warning: {} ends in the middle of a row (a recording cut short): its partial last \
             row was left out",
            wave.display()
        );
    }
    Ok(read_waveform_csv(wave)?)
}

/// The two values of an option given as `A,B`.
fn pair(option: &str, what: &str, v: &[f64]) -> Result<[f64; 2]> {
    match v {
        [a, b] => Ok([*a, *b]),
        _ => bail!(
            "{option} takes two values, {what}, separated by a comma; got {} value(s)",
            v.len()
        ),
    }
}

pub fn print_json(v: &Value) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(v)?);
    Ok(())
}

/// Runs one `ldem ae` subcommand.
pub fn run(cmd: AeCommand) -> Result<()> {
    match cmd {
        AeCommand::Features(a) => features(a),
        AeCommand::Pick(a) => pick(a),
        AeCommand::Hits(a) => hits(a),
        AeCommand::Bvalue(a) => bvalue(a),
        AeCommand::Locate(a) => locate_source(a),
        AeCommand::Analyze(a) => analyze(*a),
        AeCommand::Read(a) => crate::cmd_ae_read::run(a),
    }
}

/// `ldem ae features`: the features of a whole waveform taken as one hit.
fn features(a: FeaturesArgs) -> Result<()> {
    let FeaturesArgs {
        wave,
        threshold,
        channel,
        trai,
        json,
    } = a;
    if wave.extension().is_some_and(|e| e == "tradb") {
        if channel.is_some() {
            bail!("--channel picks a column of a waveform CSV; a .tradb's records are picked by --trai");
        }
        return crate::cmd_ae_read::record_features(&wave, trai, threshold, json);
    }
    if trai.is_some() {
        bail!(
            "--trai picks a record of a Vallen .tradb; {} is a waveform CSV",
            wave.display()
        );
    }
    let Some(threshold) = threshold else {
        bail!("give --threshold, in the signal's unit (V, or m/s^2 for a simulated sensor)");
    };
    let w = load(&wave)?;
    let ch = w.channel(channel.as_deref())?;
    let f = hit_features(&ch.samples, w.sample_rate_hz, threshold)
        .with_context(|| format!("{}: channel `{}`", wave.display(), ch.name))?;
    if json {
        let mut v = HitFeatures::to_json(&f);
        v["channel"] = json!(ch.name);
        v["sample_rate_hz"] = json!(w.sample_rate_hz);
        v["threshold"] = json!(threshold);
        print_json(&v)?;
    } else {
        println!(
            "{} channel {} ({} samples at {} Hz), threshold {}",
            wave.display(),
            ch.name,
            ch.samples.len(),
            w.sample_rate_hz,
            threshold
        );
        println!("amplitude            {} V", f.amplitude);
        println!("amplitude_db         {:.3} dB_AE (re 1 uV)", f.amplitude_db);
        println!("first_crossing_index {}", f.first_crossing_index);
        println!("rise_time_s          {} s", f.rise_time_s);
        println!("duration_s           {} s", f.duration_s);
        println!("counts               {}", f.counts);
        println!("energy_eu            {} eu (1e-14 V^2 s)", f.energy_eu());
        println!("signal_strength_nvs  {} nVs", f.signal_strength_nvs());
        println!("rms                  {} V", f.rms);
        println!("ra_s_per_v           {} s/V", f.ra);
        println!("af_hz                {} Hz", f.af_hz);
        println!("(units assume the samples are volts; for m/s^2 read V as m/s^2)");
    }
    Ok(())
}

/// `ldem ae pick`: the arrival time of a waveform by a picker.
fn pick(a: PickArgs) -> Result<()> {
    let PickArgs {
        wave,
        method,
        alpha,
        window,
        samples,
        channel,
        json,
    } = a;
    let w = load(&wave)?;
    let ch = w.channel(channel.as_deref())?;
    let n = samples.map_or(ch.samples.len(), |s| s.min(ch.samples.len()));
    if n == 0 {
        bail!("--samples must be >= 1");
    }
    let m = match method {
        PickMethodArg::Hinkley => PickerMethod::Hinkley,
        PickMethodArg::Aic => PickerMethod::Aic,
        PickMethodArg::EnergyRatio => PickerMethod::EnergyRatio,
        PickMethodArg::ModifiedEnergyRatio => PickerMethod::ModifiedEnergyRatio,
    };
    let p = pickers::pick(&ch.samples[..n], m, alpha, window)?;
    let time_s = w.time_s[p.index];
    if json {
        print_json(&json!({
            "index": p.index,
            "time_s": time_s,
            "method": m,
            "channel": ch.name,
            "samples": n,
        }))?;
    } else {
        println!(
            "{method:?} on {} channel {} (first {n} samples): index {}, time {} s",
            wave.display(),
            ch.name,
            p.index,
            time_s
        );
    }
    Ok(())
}

/// `ldem ae hits`: the hits of a continuous signal, with their features.
fn hits(a: HitsArgs) -> Result<()> {
    let HitsArgs {
        wave,
        threshold,
        timing,
        channel,
        json,
    } = a;
    let w = load(&wave)?;
    let ch = w.channel(channel.as_deref())?;
    let params = HitParams {
        threshold,
        hdt_s: timing.hdt,
        hlt_s: timing.hlt,
        max_duration_s: timing.max_duration,
        pdt_s: timing.pdt,
        floating: timing.floating(),
    };
    let hits = detect_hits(&ch.samples, w.sample_rate_hz, &params)?;
    if json {
        let list: Vec<Value> = hits
            .iter()
            .enumerate()
            .map(|(i, h)| {
                let mut v = HitFeatures::to_json(&h.features);
                v["hit"] = json!(i + 1);
                v["start_index"] = json!(h.start_index);
                v["end_index"] = json!(h.end_index);
                v["time_s"] = json!(w.time_s[h.start_index]);
                v["ended_by"] = json!(h.ended_by);
                v
            })
            .collect();
        print_json(&Value::Array(list))?;
    } else {
        println!("hit,start_index,time_s,amplitude,amplitude_db,rise_time_s,duration_s,counts,energy_eu,signal_strength_nvs,rms,ra_s_per_v,af_hz");
        for (i, h) in hits.iter().enumerate() {
            let f = &h.features;
            println!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                i + 1,
                h.start_index,
                fmt_f64(w.time_s[h.start_index]),
                fmt_f64(f.amplitude),
                fmt_f64(f.amplitude_db),
                fmt_f64(f.rise_time_s),
                fmt_f64(f.duration_s),
                f.counts,
                fmt_f64(f.energy_eu()),
                fmt_f64(f.signal_strength_nvs()),
                fmt_f64(f.rms),
                fmt_f64(f.ra),
                fmt_f64(f.af_hz)
            );
        }
    }
    Ok(())
}

/// `ldem ae bvalue`: the b-value of a column of magnitudes.
fn bvalue(a: BvalueArgs) -> Result<()> {
    let BvalueArgs {
        file,
        column,
        method,
        mc,
        delta_m,
        db,
        json,
    } = a;
    let raw = read_numeric_column(&file, &column)?;
    let m: Vec<f64> = if db {
        raw.iter().map(|v| bvalue::magnitude_from_db(*v)).collect()
    } else {
        raw
    };
    let dm = delta_m.unwrap_or(if db { 0.05 } else { 0.1 });
    let method = match method {
        BMethodArg::Aki => BMethod::Aki,
        BMethodArg::Utsu => BMethod::Utsu,
        BMethodArg::Tinti => BMethod::TintiMulargia,
        BMethodArg::Lsq => BMethod::LeastSquares,
    };
    let (v, mc_how) = bvalue::b_of(&m, method, mc, dm)?;
    if json {
        print_json(&json!({
            "b": v.b,
            "sigma": v.sigma,
            "n": v.n,
            "mc": v.mc,
            "mc_method": mc_how,
            "delta_m": v.delta_m,
            "method": method.name(),
        }))?;
    } else {
        println!("{} b-value of {} column {}: b = {:.4} ± {:.4} (n = {}, m_c = {} by {mc_how}, delta_m = {})",
            method.name(), file.display(), column, v.b, v.sigma, v.n, v.mc, v.delta_m);
    }
    Ok(())
}

/// `ldem ae locate`: a source located from arrival times.
fn locate_source(a: LocateArgs) -> Result<()> {
    let LocateArgs {
        arrivals,
        speed,
        json,
    } = a;
    let rows = read_arrivals_csv(&arrivals)?;
    let three_d = rows.first().is_some_and(|r| r.z_m.is_some());
    let times: Vec<f64> = rows.iter().map(|r| r.time_s).collect();
    let (pos, origin, residual): (Vec<f64>, f64, f64) = if three_d {
        let s: Vec<[f64; 3]> = rows
            .iter()
            .map(|r| [r.x_m, r.y_m, r.z_m.unwrap_or(0.0)])
            .collect();
        warn_if_flat(ldem_ae::locate::sensor_span(&s), 3);
        let l = locate(&s, &times, speed)?;
        (l.position.to_vec(), l.origin_time_s, l.residual_s)
    } else {
        let s: Vec<[f64; 2]> = rows.iter().map(|r| [r.x_m, r.y_m]).collect();
        warn_if_flat(ldem_ae::locate::sensor_span(&s), 2);
        let l = locate(&s, &times, speed)?;
        (l.position.to_vec(), l.origin_time_s, l.residual_s)
    };
    if json {
        let mut v = json!({
            "x_m": pos[0],
            "y_m": pos[1],
            "origin_time_s": origin,
            "residual_s": residual,
        });
        if three_d {
            v["z_m"] = json!(pos[2]);
        }
        print_json(&v)?;
    } else {
        let coords = pos
            .iter()
            .map(|v| format!("{v:.6}"))
            .collect::<Vec<_>>()
            .join(", ");
        println!("source at ({coords}) m, origin time {origin} s, RMS residual {residual:e} s ({} sensors, {})",
            rows.len(), if three_d { "3-D" } else { "2-D" });
    }
    Ok(())
}

/// `ldem ae analyze`: the analysis of a run folder.
fn analyze(a: AnalyzeArgs) -> Result<()> {
    let opts = analyze_options(&a)?;
    let Some(run_dir) = a.run_dir.clone() else {
        return crate::cmd_ae_lab::analyze(&a, &opts);
    };
    // the analysis owns the run folder while it writes ae/ (a folder of other files is
    // refused by analyze_run, which finds neither sensors.csv nor events.csv in it)
    let _lock = run_dir
        .is_dir()
        .then(|| ldem::FolderLock::take(&run_dir, "ldem ae analyze"))
        .transpose()?;
    // the command line's time scale, else the deck's
    let (deck_scale, deck_noise) = ldem::deck_time_scale(&run_dir);
    let s = match a.time_scale.or(deck_scale) {
        Some(f) => {
            if !(f.is_finite() && f >= 1.0) {
                bail!("--time-scale {f}: give laboratory seconds per simulated second, at least 1");
            }
            if let Some(n) = a.noise_rms.filter(|n| !(n.is_finite() && *n >= 0.0)) {
                bail!("--noise-rms {n}: give an acceleration >= 0 m/s^2");
            }
            let noise = a
                .noise_rms
                .or(deck_noise.filter(|_| a.time_scale.is_none()));
            ldem::analyze_at_laboratory_time(&run_dir, &opts, f, noise)?
        }
        None => analyze_run(&run_dir, &opts)?,
    };
    if ldem::format::files::is_run_folder(&run_dir) {
        crate::cmd_run::mark_made(&run_dir, "ae");
    }
    if a.json {
        print_json(&serde_json::to_value(&s)?)
    } else {
        print_analysis(&run_dir, &s);
        Ok(())
    }
}

/// The options of `ldem ae analyze` from its command line; what it gives overrides every
/// sensor's deck keys.
fn analyze_options(a: &AnalyzeArgs) -> Result<AnalyzeOptions> {
    let AnalyzeArgs {
        ref band,
        ref resonance,
        threshold,
        sensitivity,
        no_band,
        filter_order,
        timing,
        ra_af_slope,
        window,
        step,
        delta_m,
        cluster_radius,
        cluster_time,
        kinds,
        speed,
        ..
    } = *a;
    let defaults = AnalyzeOptions::default();
    let from_deck = ldem_ae::chain::FromDeck {
        band: band.is_none() && !no_band,
        filter_order: filter_order.is_none(),
        resonance: resonance.is_none(),
        threshold: threshold.is_none(),
        sensitivity: sensitivity.is_none(),
    };
    let band = match band {
        Some(b) => Some(pair("--band", "LOW,HIGH (Hz)", b)?),
        None if no_band => None,
        None => defaults.band_hz,
    };
    let resonance = match resonance {
        Some(r) => Some(pair("--resonance", "FREQUENCY,Q (Hz, quality factor)", r)?),
        None => None,
    };
    let opts = AnalyzeOptions {
        threshold,
        sensitivity_v_per_ms2: sensitivity,
        band_hz: band,
        filter_order: filter_order.unwrap_or(defaults.filter_order),
        resonance,
        from_deck,
        hdt_s: timing.hdt,
        hlt_s: timing.hlt,
        max_duration_s: timing.max_duration,
        pdt_s: timing.pdt,
        floating: timing.floating(),
        ra_af_slope,
        bvalue_window: window,
        bvalue_step: step,
        delta_m,
        cluster_radius_m: cluster_radius,
        cluster_time_s: cluster_time,
        catalogue_kinds: match kinds {
            KindsArg::All => KindFilter::All,
            KindsArg::Damage => KindFilter::Damage,
            KindsArg::Rupture => KindFilter::Rupture,
        },
        location_speed_m_per_s: speed,
        ..AnalyzeOptions::default()
    };
    Ok(opts)
}

/// A source's Tinti–Mulargia b-value as `b ± σ (n = …)`, or `-`.
fn tinti_mulargia(stats: &BStats) -> String {
    stats.tinti_mulargia.map_or("-".to_string(), |v| {
        format!("{:.3} ± {:.3} (n = {})", v.b, v.sigma, v.n)
    })
}

/// What `ldem ae analyze` found, in words (its warnings on standard error).
pub fn print_analysis(run_dir: &Path, s: &AnalyzeSummary) {
    println!(
        "AE analysis of {} -> {}",
        run_dir.display(),
        s.output_dir.display()
    );
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    if !s.missing_inputs.is_empty() {
        println!("missing inputs: {}", s.missing_inputs.join(", "));
    }
    if let Some(y) = &s.synthesis {
        println!(
            "synthesised at time scale {}: {} ruptures in {} clusters through Green's functions of \
             {:.1} ms (computed anew from deck.toml: {} steps of reciprocal runs, {:.0} s in all), \
             a record of {:.3} s per sensor",
            y.time_scale,
            y.sources,
            y.clusters,
            1e3 * y.green_function_s,
            y.green_steps,
            y.seconds,
            y.record_s
        );
    }
    println!(
        "features in {} (see ae_summary.json \"units\")",
        s.signal_unit
    );
    for x in &s.sensors {
        let b = tinti_mulargia(&x.bvalue);
        println!(
            "  {}: {} hits, threshold {:e} {} ({}), b (Tinti-Mulargia) {b}, tensile/shear {}/{}",
            x.name,
            x.hits,
            x.threshold,
            x.threshold_unit,
            x.threshold_source,
            x.ra_af.tensile,
            x.ra_af.shear
        );
    }
    if let Some(c) = &s.catalogue {
        let b = tinti_mulargia(&c.bvalue);
        println!(
            "  catalogue: {} bar events -> {} AE events, b (Tinti-Mulargia) {b}",
            c.bar_events, c.clustered_events
        );
    }
    if let Some(l) = &s.location {
        match &l.note {
            Some(n) if l.located == 0 => println!("  location: none ({n})"),
            // a laboratory test has no catalogue to match the located events with
            _ if s.catalogue.is_none() => println!(
                "  location ({}-D, {:.0} m/s): {} hit events, {} located (ae/located_events.csv)",
                l.dimension, l.speed_m_per_s, l.hit_events, l.located,
            ),
            _ => println!(
                "  location ({}-D, {:.0} m/s): {} hit events, {} located, {} within \
                 {:.3e} s of a catalogue event; error median {} m, 90 % {} m",
                l.dimension,
                l.speed_m_per_s,
                l.hit_events,
                l.located,
                l.matched,
                l.window_s,
                l.error_median_m.map_or("-".into(), |v| format!("{v:.4}")),
                l.error_p90_m.map_or("-".into(), |v| format!("{v:.4}")),
            ),
        }
    }
    println!("wrote {}", s.files.join(", "));
}

/// Warns when the sensors span fewer dimensions than the location has: the source is then
/// found only up to its mirror image across their line (or plane).
fn warn_if_flat(span: usize, dimensions: usize) {
    if span < dimensions {
        let shape = if span <= 1 {
            "on one line"
        } else {
            "in one plane"
        };
        eprintln!(
            "warning: the sensors lie {shape}: a {dimensions}-D location is ambiguous (the source \
             and its mirror image across them give the same arrival times); place them so that \
             they span {dimensions} dimensions"
        );
    }
}
