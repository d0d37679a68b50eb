//! A run's AE synthesised at laboratory time ([`ldem_ae::synth`], docs/theory.md §7b) and
//! analysed in place of its direct record: what `ldem ae analyze RUN_DIR --time-scale F`, the
//! deck's `[acquisition] time_scale` and `ldem.run` do. The model is rebuilt from the run's
//! `deck.toml` (the same seed gives the same lattice); each sensor's Green's functions come from
//! one reciprocal run ([`super::sensor_green`]) for the bars that broke (`events.csv`); each
//! rupture is its bar's force at `ε_p` (E·A·ε_p) lost over its time from `ε_p` to `ε_r`; the
//! clusters of ruptures (the analysis's clustering) are placed at `F` times their time; the
//! record carries the noise of the direct record before the first event, or the one given.

use std::path::Path;
use std::time::Instant;

use super::{sensor_green, GreenLength};
use crate::deck::Deck;
use crate::error::ModelError;
use crate::model::Model;
use crate::solver::{Solver, State};
use ldem_ae::analyze::{analyze_synthesised, AnalyzeOptions, AnalyzeSummary, Synthesised};
use ldem_ae::catalogue::{cluster_events, BarEvent, ClusterParams, EventKind, KindFilter};
use ldem_ae::io::{Channel, WaveformSet};
use ldem_ae::synth::{self, Rupture};

/// The longest Green's function, s: twice the longest hit of the defaults (10 ms), so that a
/// lightly damped specimen, whose waves take longer to fall 40 dB, still gives each rupture its
/// whole hit, and a sensor's functions stay bounded (bars × this / the sample interval × 4 B).
const GREEN_MAX_S: f64 = 0.02;

/// The dB below their peak at which the Green's functions end.
const GREEN_DECAY_DB: f64 = 40.0;

/// The most samples of all the synthesised records together: 8 bytes each, held about three
/// times over by the analysis (the record, its filtered copy, the features), 6 GB in all.
const MAX_RECORD_SAMPLES: usize = 250_000_000;

/// What stops a synthesis: the run's deck or model, its files, its analysis, or a record too
/// long to hold.
#[derive(Debug, thiserror::Error)]
pub enum SynthesisError {
    /// The run's deck or its model.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The run's files or their analysis.
    #[error(transparent)]
    Ae(#[from] ldem_ae::AeError),
    /// A file of the run that could not be read.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        error: std::io::Error,
    },
    /// The synthesised records would not fit in memory at this time scale.
    #[error(
        "time scale {time_scale} (--time-scale, or the deck's acquisition.time_scale): the \
         synthesised records would hold up to {samples} samples ({seconds} s on {sensors} \
         sensors), more than the {MAX_RECORD_SAMPLES} the analysis holds in memory; give a \
         smaller time scale"
    )]
    TooLong {
        time_scale: f64,
        samples: usize,
        seconds: f64,
        sensors: usize,
    },
}

type Result<T> = std::result::Result<T, SynthesisError>;

/// The run's ruptures as sources, the distinct bars that broke (the Green's functions' order),
/// and for each rupture its index among `events`.
struct Sources {
    ruptures: Vec<Rupture>,
    bars: Vec<u32>,
    event_of: Vec<usize>,
}

/// The ruptures of `events` on `model`: each from its bar's damage event (or its rupture, when
/// the bar broke within a step) to its rupture, losing E·A·ε_p.
fn sources(model: &Model, events: &[BarEvent]) -> Result<Sources> {
    let mut damaged_at = std::collections::HashMap::new();
    for e in events.iter().filter(|e| e.kind == EventKind::Damage) {
        damaged_at.entry(e.bar).or_insert(e.time_s);
    }
    let mut bars: Vec<u32> = Vec::new();
    let (mut ruptures, mut event_of) = (Vec::new(), Vec::new());
    for (i, e) in events
        .iter()
        .enumerate()
        .filter(|(_, e)| e.kind == EventKind::Rupture)
    {
        let b = e.bar as usize;
        if b >= model.ea.len() {
            let why = format!(
                "bar {b} is not a bar of the model its deck.toml builds ({} bars)",
                model.ea.len()
            );
            return Err(ModelError::invalid("events.csv", why).into());
        }
        let start = damaged_at.get(&e.bar).copied().unwrap_or(e.time_s);
        let green = match bars.iter().position(|&x| x as usize == b) {
            Some(k) => k,
            None => {
                bars.push(b as u32);
                bars.len() - 1
            }
        };
        ruptures.push(Rupture {
            green,
            start_s: start,
            duration_s: (e.time_s - start).max(model.time_step),
            force_n: model.ea[b] * model.critical_strain[b],
            losses: Vec::new(),
        });
        event_of.push(i);
    }
    Ok(Sources {
        ruptures,
        bars,
        event_of,
    })
}

/// The force of bar `b` of `model` in `state`, N (the bilinear law at its current strain).
fn bar_force(model: &Model, state: &State, b: usize) -> f64 {
    let [i, j] = model.bar_nodes[b];
    let (p, q) = (state.x[i as usize], state.x[j as usize]);
    let l = (0..3).map(|c| (q[c] - p[c]).powi(2)).sum::<f64>().sqrt();
    let strain = (l - model.l0[b]) / model.l0[b];
    let (ea, ep, er) = (model.ea[b], model.critical_strain[b], model.limit_strain[b]);
    crate::material::bilinear_force(strain, state.max_strain[b], ea, ep, er)
}

/// Fills each rupture's `losses`: the force its bar lost in each sample of `dt` from its
/// start, as the run had it. The run is repeated (on one process: the same steps, bitwise, as
/// on any number) up to its last rupture, and each rupturing bar's force read every step from
/// one step before its damage event to one after its rupture. Returns the steps repeated.
fn record_losses(model: &Model, src: &mut Sources, dt: f64) -> usize {
    let h = model.time_step;
    let window = |r: &Rupture| (r.start_s - h, r.start_s + r.duration_s + h);
    let mut order: Vec<usize> = (0..src.ruptures.len()).collect();
    order.sort_by(|&a, &b| src.ruptures[a].start_s.total_cmp(&src.ruptures[b].start_s));
    let end = src.ruptures.iter().map(|r| window(r).1).fold(0.0, f64::max);
    let (mut solver, mut state, mut events) = (Solver::new(model), State::new(model), Vec::new());
    let (mut next, mut active, mut last) = (
        0usize,
        Vec::<usize>::new(),
        vec![f64::NAN; src.ruptures.len()],
    );
    let mut steps = 0;
    while state.time <= end && steps < model.steps as usize {
        solver.step(&mut state, false, &mut events);
        events.clear();
        steps += 1;
        let t = state.time;
        while next < order.len() && window(&src.ruptures[order[next]]).0 <= t {
            active.push(order[next]);
            next += 1;
        }
        active.retain(|&i| window(&src.ruptures[i]).1 >= t);
        for &i in &active {
            let r = &mut src.ruptures[i];
            let f = bar_force(model, &state, src.bars[r.green] as usize);
            let loss = (last[i] - f).max(0.0);
            last[i] = f;
            if loss > 0.0 {
                let q = ((t - r.start_s) / dt).round().max(0.0) as usize;
                if r.losses.len() <= q {
                    r.losses.resize(q + 1, 0.0);
                }
                r.losses[q] += loss;
            }
        }
    }
    steps
}

/// Each event at its laboratory time, and the clusters' count: a rupture of a cluster at `F`
/// times the cluster's time plus its offset from it, any other event at `F` times its own.
fn laboratory_events(
    events: &[BarEvent],
    src: &Sources,
    opts: &AnalyzeOptions,
    time_scale: f64,
) -> Result<(Vec<BarEvent>, Vec<f64>, usize)> {
    let params = ClusterParams {
        radius_m: opts.cluster_radius_m,
        time_s: opts.cluster_time_s,
    };
    let clusters = cluster_events(events, &params, KindFilter::Rupture)?;
    let mut cluster_of = vec![None; events.len()];
    for (c, cl) in clusters.iter().enumerate() {
        for &m in &cl.members {
            cluster_of[m] = Some(c);
        }
    }
    let times: Vec<f64> = clusters.iter().map(|c| c.time_s).collect();
    let place = |i: usize, t: f64| match cluster_of[i] {
        Some(c) => time_scale * times[c] + (t - times[c]),
        None => time_scale * t,
    };
    let lab: Vec<BarEvent> = (events.iter().enumerate())
        .map(|(i, e)| BarEvent {
            time_s: place(i, e.time_s),
            ..e.clone()
        })
        .collect();
    let of: Vec<Option<usize>> = src.event_of.iter().map(|&i| cluster_of[i]).collect();
    let starts = synth::laboratory_starts(&src.ruptures, &of, &times, time_scale);
    Ok((lab, starts, clusters.len()))
}

/// The deck's `[acquisition]` `time_scale` and `noise_rms` of the run `run_dir` (none when its
/// `deck.toml` has none, or cannot be read: the direct record is analysed then).
pub fn deck_time_scale(run_dir: &Path) -> (Option<f64>, Option<f64>) {
    let deck = std::fs::read_to_string(run_dir.join("deck.toml"))
        .ok()
        .and_then(|t| Deck::parse(&t, &[]).ok());
    let a = deck.and_then(|d| d.acquisition);
    (
        a.as_ref().and_then(|a| a.time_scale),
        a.and_then(|a| a.noise_rms),
    )
}

/// The run `run_dir` analysed at its deck's time scale, when it gives one, else its direct
/// record: the analysis `ldem run` makes.
pub fn analyze_as_the_deck_says(run_dir: &Path, opts: &AnalyzeOptions) -> Result<AnalyzeSummary> {
    match deck_time_scale(run_dir) {
        (Some(f), noise) => analyze_at_laboratory_time(run_dir, opts, f, noise),
        (None, _) => Ok(ldem_ae::analyze::analyze_run(run_dir, opts)?),
    }
}

/// Synthesises the run `run_dir`'s AE at the time scale `time_scale` (noise `noise` m/s² RMS,
/// or the direct record's) and analyses it into `run_dir/ae/`.
pub fn analyze_at_laboratory_time(
    run_dir: &Path,
    opts: &AnalyzeOptions,
    time_scale: f64,
    noise: Option<f64>,
) -> Result<AnalyzeSummary> {
    let t0 = Instant::now();
    let path = run_dir.join("deck.toml");
    let text = std::fs::read_to_string(&path).map_err(|error| SynthesisError::Io {
        path: path.display().to_string(),
        error,
    })?;
    let deck = Deck::parse(&text, &[])?;
    let model = Model::build(&deck)?;
    let events = ldem_ae::io::read_events_csv(&run_dir.join("events.csv"))?;
    let direct = ldem_ae::io::read_waveform_csv(&run_dir.join("sensors.csv"))?;
    let mut src = sources(&model, &events)?;
    let (lab_events, starts, clusters) = laboratory_events(&events, &src, opts, time_scale)?;
    let dt = 1.0 / direct.sample_rate_hz;
    let stride = ((dt / model.time_step).round() as usize).max(1);
    let source_steps = record_losses(&model, &mut src, dt);
    let length = GreenLength {
        decay_db: GREEN_DECAY_DB,
        max_steps: (GREEN_MAX_S / model.time_step).ceil() as usize,
        stride,
    };
    let end = direct.time_s.last().copied().unwrap_or(0.0);
    let first = events
        .iter()
        .map(|e| e.time_s)
        .fold(f64::INFINITY, f64::min);
    // refused before any reciprocal run when the longest records would not fit
    let longest = ((time_scale * end + GREEN_MAX_S) / dt).ceil() as usize + 1;
    let sensors = direct.channels.len();
    if longest.saturating_mul(sensors) > MAX_RECORD_SAMPLES {
        return Err(SynthesisError::TooLong {
            time_scale,
            samples: longest.saturating_mul(sensors),
            seconds: longest as f64 * dt,
            sensors,
        });
    }
    let (mut channels, mut noise_rms, mut steps, mut green_len, mut green_bytes) =
        (Vec::new(), Vec::new(), 0usize, 0usize, 0usize);
    for (i, ch) in direct.channels.iter().enumerate() {
        let s = model
            .sensors
            .iter()
            .position(|s| s.name == ch.name)
            .ok_or_else(|| {
                let why = format!("sensor {} is not in the run's deck", ch.name);
                ModelError::invalid("sensors.csv", why)
            })?;
        let g = sensor_green(&model, s, &src.bars, length)?;
        let n = ((time_scale * end) / dt).ceil() as usize + g.len + 1;
        let mut record = vec![0.0; n];
        synth::add_ruptures(&mut record, dt, |k| g.of(k), &src.ruptures, &starts);
        let before: Vec<f64> = (direct.time_s.iter().zip(&ch.samples))
            .filter(|(t, _)| **t < first)
            .map(|(_, v)| *v)
            .collect();
        let rms = noise.unwrap_or_else(|| synth::noise_rms(&before));
        synth::add_noise(&mut record, rms, deck.solver.seed.wrapping_add(i as u64));
        noise_rms.push(rms);
        (steps, green_len, green_bytes) = (
            steps + g.steps,
            green_len.max(g.len),
            green_bytes.max(g.bytes()),
        );
        channels.push(Channel {
            name: ch.name.clone(),
            samples: record,
        });
    }
    let samples = channels.first().map_or(0, |c| c.samples.len());
    let waves = WaveformSet {
        path: run_dir.join("sensors.csv"),
        time_s: (0..samples).map(|k| k as f64 * dt).collect(),
        channels,
        sample_rate_hz: direct.sample_rate_hz,
    };
    let synthesis = ldem_format::Synthesis {
        time_scale,
        sources: src.ruptures.len(),
        clusters,
        green_function_s: green_len as f64 * dt,
        green_decay_db: GREEN_DECAY_DB,
        source_steps,
        green_steps: steps,
        green_bytes,
        record_s: samples as f64 * dt,
        record_samples: samples,
        noise_rms,
        noise_from: if noise.is_some() {
            "given"
        } else {
            "the direct record before the first event"
        }
        .to_string(),
        seconds: t0.elapsed().as_secs_f64(),
    };
    let s = Synthesised {
        waves,
        events: lab_events,
        synthesis,
    };
    Ok(analyze_synthesised(run_dir, opts, s)?)
}
