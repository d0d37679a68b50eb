//! The hits of each virtual sensor of a run folder: its acquisition chain (band-pass, resonant
//! sensor, [`crate::chain`] for its deck keys), its threshold (given, or automatic from the noise
//! before the first bar event, with the floating part), hit detection ([`crate::hits`]) and
//! features ([`crate::features`]), RA–AF classes, magnitude statistics, and the share of the
//! counting bound its hits fill.

use std::path::Path;

use super::magnitudes::{bstats, windows};
use super::{AnalyzeOptions, SensorSummary, MAX_CORNER_FRACTION, SETTLE_PERIODS};
use crate::bvalue::{self, WindowB};
use crate::features::{HitFeatures, EU_V2S};
use crate::filter::Filter;
use crate::hits::{self, HitEnd, HitParams};
use crate::io::{Channel, WaveformSet};
use crate::rafa::{self, RaAfCounts};
use crate::AeError;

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

/// One hit of one sensor, with its features in the feature unit.
pub(super) struct SensorHit {
    pub(super) sensor: String,
    pub(super) time_s: f64,
    /// The threshold it was found with, feature unit.
    pub(super) threshold: f64,
    pub(super) f: HitFeatures,
    pub(super) class: rafa::CrackClass,
    /// Its transient record, when its signal is at hand (a run's sensor, not a laboratory's
    /// hit).
    pub(super) record: Option<Record>,
}

/// A hit's transient record: the filtered signal (feature unit) from `pretrigger` samples
/// before its first crossing, for the record length, at `sample_rate_hz`.
pub(super) struct Record {
    pub(super) sample_rate_hz: f64,
    pub(super) pretrigger: usize,
    pub(super) samples: Vec<f64>,
}

impl Record {
    /// The record of the hit that crosses first at `start` in the signal `x` sampled at `fs`,
    /// `opts.pretrigger_s` before it and `opts.record_length_s` long, cut at the signal's ends.
    fn cut(x: &[f64], start: usize, fs: f64, opts: &AnalyzeOptions) -> Record {
        let len = ((opts.record_length_s * fs).round() as usize).max(1);
        let pre = ((opts.pretrigger_s * fs).round() as usize)
            .min(len - 1)
            .min(start);
        let from = start - pre;
        Record {
            sample_rate_hz: fs,
            pretrigger: pre,
            samples: x[from..(from + len).min(x.len())].to_vec(),
        }
    }
}

/// The unit of the features: the signal's own (m/s²), or volts through a sensitivity, with
/// energy in eu and signal strength in nVs.
#[derive(Clone, Copy)]
pub(super) struct FeatureUnit {
    /// Volts per m/s² (1 for the signal's own unit).
    pub(super) scale: f64,
    pub(super) volts: bool,
    energy_factor: f64,
    signal_strength_factor: f64,
}

impl FeatureUnit {
    pub(super) fn of(opts: &AnalyzeOptions) -> FeatureUnit {
        let volts = opts.sensitivity_v_per_ms2.is_some();
        FeatureUnit {
            scale: opts.sensitivity_v_per_ms2.unwrap_or(1.0),
            volts,
            energy_factor: if volts { 1.0 / EU_V2S } else { 1.0 },
            signal_strength_factor: if volts { 1e9 } else { 1.0 },
        }
    }

    /// `"V"` or `"m/s^2"`.
    pub(super) fn signal_unit(&self) -> &'static str {
        if self.volts {
            "V"
        } else {
            "m/s^2"
        }
    }
}

/// What the sensors gave: a summary each, their hits (sensor by sensor, each in time order),
/// their windowed b-values, and the warning of those whose hits fill the counting bound.
#[derive(Default)]
pub(super) struct Sensors {
    pub(super) summaries: Vec<SensorSummary>,
    pub(super) hits: Vec<SensorHit>,
    pub(super) windows: Vec<(String, WindowB)>,
    pub(super) warning: Option<String>,
    /// The sensitivity of every sensor, V per m/s², when they share one.
    pub(super) sensitivity: Option<f64>,
    /// Whether the features are in volts (every sensor has a sensitivity).
    pub(super) volts: bool,
}

/// Where an automatic threshold takes its noise: up to `end_time` (index `end_index`), and why.
struct NoiseWindow {
    end_time: f64,
    end_index: usize,
    why: String,
}

impl NoiseWindow {
    /// Before the first bar event, or before 5 % of the record when there are none.
    fn of(t: &[f64], first_event_time: Option<f64>) -> NoiseWindow {
        let (t0, t1) = (t[0], t[t.len() - 1]);
        let (end_time, why) = match first_event_time {
            Some(te) => (te, format!("before the first bar event (t = {te} s)")),
            None => (
                t0 + 0.05 * (t1 - t0),
                "before 5 % of the record (no bar events)".to_string(),
            ),
        };
        NoiseWindow {
            end_time,
            end_index: t.partition_point(|v| *v < end_time),
            why,
        }
    }
}

/// Analyses every sensor of `w` with `opts`, each through its own chain of the run's deck.
pub(super) fn analyze_sensors(
    run_dir: &Path,
    w: &WaveformSet,
    first_event_time: Option<f64>,
    opts: &AnalyzeOptions,
) -> Result<Sensors, AeError> {
    let noise = NoiseWindow::of(&w.time_s, first_event_time);
    let chains = crate::chain::sensor_chains(run_dir);
    let dead = opts.hdt_s + opts.hlt_s;
    let mut sensors = Sensors::default();
    let mut saturated: Vec<(String, f64)> = Vec::new();
    let mut sensitivities = Vec::new();
    for ch in &w.channels {
        // this sensor's chain: its deck keys over the options
        let own = chains.get(&ch.name).map(|c| c.applied(opts));
        let own = own.as_ref().unwrap_or(opts);
        sensitivities.push(own.sensitivity_v_per_ms2);
        let (summary, hits, win) = analyze_channel(ch, w, &noise, own, dead)?;
        let share = summary.counting_bound_share;
        if summary.hits >= SATURATED_MIN_HITS && share > SATURATED_SHARE {
            saturated.push((ch.name.clone(), share));
        }
        sensors
            .windows
            .extend(win.into_iter().map(|v| (ch.name.clone(), v)));
        sensors.hits.extend(hits);
        sensors.summaries.push(summary);
    }
    sensors.warning = saturation_warning(&saturated, dead);
    sensors.volts = sensitivities.iter().all(|s| s.is_some());
    sensors.sensitivity = match sensitivities.as_slice() {
        [first, rest @ ..] if rest.iter().all(|s| s == first) => *first,
        _ => None,
    };
    Ok(sensors)
}

/// The threshold of one sensor, in the feature unit, and how it was chosen.
struct Threshold {
    value: f64,
    source: &'static str,
    how: String,
    noise_end_time_s: Option<f64>,
}

/// The given threshold, or the automatic one from the filtered signal `x` between
/// `noise_start` and the end of the noise window; with the floating part in its description.
fn choose_threshold(
    opts: &AnalyzeOptions,
    x: &[f64],
    t: &[f64],
    noise_start: usize,
    noise: &NoiseWindow,
    scale: f64,
) -> Result<Threshold, AeError> {
    let why = if noise_start > 0 {
        format!(
            "{}, from t = {} s (the band-pass settled)",
            noise.why, t[noise_start]
        )
    } else {
        noise.why.clone()
    };
    let (value, source, how, noise_end_time_s) = match opts.threshold {
        Some(thr) => (thr * scale, "given", format!("given: {thr} m/s^2"), None),
        None => {
            let a = hits::auto_threshold(
                &x[noise_start..],
                noise.end_index - noise_start,
                opts.noise_rule,
                opts.noise_floor_fraction,
            )?;
            (
                a.threshold,
                "automatic",
                format!("{} {why}", a.how),
                Some(noise.end_time),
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
    Ok(Threshold {
        value,
        source,
        how,
        noise_end_time_s,
    })
}

/// One sensor through its chain `opts`: its summary, its hits and its windowed b-values; `dead`
/// is the detector's dead time after a hit, HDT + HLT.
fn analyze_channel(
    ch: &Channel,
    w: &WaveformSet,
    noise: &NoiseWindow,
    opts: &AnalyzeOptions,
    dead: f64,
) -> Result<(SensorSummary, Vec<SensorHit>, Vec<WindowB>), AeError> {
    let t = &w.time_s;
    let unit = FeatureUnit::of(opts);
    // the band-pass rings for a few periods of its low corner after the record starts
    let settle = opts.band_hz.map_or(0.0, |b| SETTLE_PERIODS / b[0]);
    let settled = t.partition_point(|v| *v < t[0] + settle);
    let noise_start = if settled < noise.end_index {
        settled
    } else {
        0
    };
    let (filter, filter_how) = acquisition(opts, w.sample_rate_hz)?;
    let raw: Vec<f64> = ch.samples.iter().map(|v| v * unit.scale).collect();
    let mut x = filter.apply(&raw);
    // the detector arms once the band-pass has settled (or at the first bar event)
    x[..noise_start].iter_mut().for_each(|v| *v = 0.0);
    let threshold = choose_threshold(opts, &x, t, noise_start, noise, unit.scale)?;
    let params = HitParams {
        threshold: threshold.value,
        hdt_s: opts.hdt_s,
        hlt_s: opts.hlt_s,
        max_duration_s: opts.max_duration_s,
        pdt_s: opts.pdt_s,
        floating: opts.floating,
    };
    let found = hits::detect_hits(&x, w.sample_rate_hz, &params)?;
    let mut hits = Vec::with_capacity(found.len());
    let mut times = Vec::with_capacity(found.len());
    let mut mags = Vec::with_capacity(found.len());
    let mut classes = RaAfCounts::default();
    let mut total_energy = 0.0;
    for h in &found {
        let mut f = h.features;
        f.energy *= unit.energy_factor;
        f.signal_strength *= unit.signal_strength_factor;
        let class = rafa::classify(f.ra, f.af_hz, opts.ra_af_slope);
        match class {
            rafa::CrackClass::Tensile => classes.tensile += 1,
            rafa::CrackClass::Shear => classes.shear += 1,
        }
        total_energy += f.energy;
        times.push(t[h.start_index]);
        mags.push(bvalue::magnitude_from_db(f.amplitude_db));
        hits.push(SensorHit {
            sensor: ch.name.clone(),
            time_s: t[h.start_index],
            threshold: h.threshold,
            f,
            class,
            record: Some(Record::cut(&x, h.start_index, w.sample_rate_hz, opts)),
        });
    }
    let definition = if unit.volts {
        "amplitude_db / 20 (dB_AE re 1 uV)"
    } else {
        "amplitude_db / 20 (dB re 1 um/s^2)"
    };
    let stats = bstats(&mags, opts, definition);
    let win = windows(&times, &mags, stats.mc, opts);
    let summary = SensorSummary {
        name: ch.name.clone(),
        sample_rate_hz: w.sample_rate_hz,
        filter: filter_how,
        samples: x.len(),
        threshold: threshold.value,
        threshold_ms2: threshold.value / unit.scale,
        threshold_unit: unit.signal_unit().to_string(),
        threshold_source: threshold.source.to_string(),
        threshold_how: threshold.how,
        noise_end_time_s: threshold.noise_end_time_s,
        hits: found.len(),
        hits_at_max_duration: found
            .iter()
            .filter(|h| h.ended_by == HitEnd::MaxDuration)
            .count(),
        counting_bound_share: counting_bound_share(&times, t.last().copied().unwrap_or(0.0), dead),
        total_energy,
        bvalue: stats,
        ra_af: classes,
        bvalue_windows: win.len(),
    };
    Ok((summary, hits, win))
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
