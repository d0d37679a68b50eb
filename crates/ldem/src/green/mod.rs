//! The specimen's own Green's functions by reciprocity (docs/theory.md, "Virtual AE at
//! laboratory time"). For the lattice's linear equations `M ü + C u̇ + K u = f` with symmetric
//! `M`, `C = D_f·M` (+ `β·K`) and `K`, the displacement at node `s` along `n` due to a unit force
//! impulse at node `j` along `d` equals the displacement at `j` along `d` due to a unit impulse
//! at `s` along `n`; the explicit scheme keeps that symmetry step for step, since each step
//! applies the same symmetric operators. So one run per sensor — an impulse at the sensor's node
//! along its direction, on the lattice at rest — gives the sensor's response to a force at any
//! node, and the rate of elongation of a bar (the velocities of its two nodes along it, the
//! pair a force dipole along the bar couples to) gives its response to that bar losing its
//! force.
//!
//! The lattice of these runs is the model's at rest and intact: its supports held where they
//! are (every prescribed motion at zero), no applied load, no platen (a platen's contact makes
//! the equations nonlinear; its face is then free), no damage. The impulse is small (a velocity
//! of [`IMPULSE_VELOCITY`] at the sensor's node) so that no bar leaves its linear range, and the
//! responses are divided by it.

pub mod synthesis;

use crate::error::ModelError;
use crate::loading::time_function::TimeFunction;
use crate::model::Model;
use crate::solver::{Solver, State};

/// The velocity the impulse gives the sensor's node, m/s. Its waves strain the bars some
/// `v / c_p` ≈ 3·10⁻⁷, inside every bar's linear range (ε_p ≈ 10⁻⁴, 300 times more). The
/// responses' round-off is that of the positions, each step adding a displacement of some
/// `v·Δt` ≈ 10⁻¹⁰ m to coordinates of some 0.05 m (their last bit 7·10⁻¹⁸ m), accumulated over
/// the steps: 10⁻⁶ of the response at this speed (measured 9·10⁻⁷ over 1 500 steps,
/// `tests/green.rs`; 9·10⁻⁵ at 10⁻⁵ m/s, 8·10⁻³ at 10⁻⁷ m/s), while the bars' geometric
/// nonlinearity is of the order of the strain. A bar that reaches `ε_p` all the same fails the
/// run ([`sensor_green`]).
pub const IMPULSE_VELOCITY: f64 = 1e-3;

/// What a reciprocal run records each step: the velocity of node `plus` along `direction`, less
/// that of `minus` when given (a bar's rate of elongation: `plus` its upper node, `minus` its
/// lower, `direction` from lower to upper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    pub plus: u32,
    pub minus: Option<u32>,
    pub direction: [f64; 3],
}

impl Probe {
    /// The rate of elongation of bar `b` of `model`.
    pub fn bar(model: &Model, b: usize) -> Probe {
        let [i, j] = model.bar_nodes[b];
        let (a, c) = (model.x0[i as usize], model.x0[j as usize]);
        let d: [f64; 3] = std::array::from_fn(|k| c[k] - a[k]);
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        Probe {
            plus: j,
            minus: Some(i),
            direction: d.map(|x| x / len),
        }
    }

    fn read(&self, v: &[[f64; 3]]) -> f64 {
        let dot = |n: u32| -> f64 {
            let w = v[n as usize];
            w[0] * self.direction[0] + w[1] * self.direction[1] + w[2] * self.direction[2]
        };
        dot(self.plus) - self.minus.map_or(0.0, dot)
    }
}

/// `model` at rest, for a reciprocal run: every prescribed motion held at zero, no load, no
/// platen or gauge.
pub fn at_rest(model: &Model) -> Model {
    let mut m = model.clone();
    for f in &mut m.time_functions {
        *f = TimeFunction::Linear(0.0);
    }
    m.loads.clear();
    m.platens.clear();
    m.gauges.clear();
    m
}

/// The response of `probes` to an impulse at `node` along the unit vector `direction`: for
/// each step `k` of `steps` and each probe, its value at `t_{k+½}` per unit impulse (m/s per
/// N·s), time-major (`out[k * probes.len() + p]`). `model` should be [`at_rest`]; the impulse is
/// the velocity [`IMPULSE_VELOCITY`] given to the node at `t_{−½}`.
pub fn impulse_response(
    model: &Model,
    node: u32,
    direction: [f64; 3],
    probes: &[Probe],
    steps: usize,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(steps * probes.len());
    if steps > 0 {
        respond(model, node, direction, probes, |_, row| {
            out.extend_from_slice(row);
            out.len() < steps * probes.len()
        });
    }
    out
}

/// Runs the impulse of [`impulse_response`] and hands each step's probe values (per unit
/// impulse) to `each(step, values)` until it returns false; the bar events of the run (none
/// while it stays linear).
pub fn respond(
    model: &Model,
    node: u32,
    direction: [f64; 3],
    probes: &[Probe],
    mut each: impl FnMut(usize, &[f64]) -> bool,
) -> Vec<crate::solver::BarEvent> {
    let mut solver = Solver::new(model);
    let mut state = State::new(model);
    let n = node as usize;
    // the impulse I gives the node v = I / m
    let impulse = IMPULSE_VELOCITY * model.mass[n];
    for (k, d) in direction.iter().enumerate() {
        if model.constrained[n] & (1 << k) == 0 {
            state.v[n][k] = IMPULSE_VELOCITY * d;
        }
    }
    let mut events = Vec::new();
    let mut row = vec![0.0; probes.len()];
    for k in 0.. {
        solver.step(&mut state, false, &mut events);
        for (r, p) in row.iter_mut().zip(probes) {
            *r = p.read(&state.v) / impulse;
        }
        if !each(k, &row) {
            break;
        }
    }
    events
}

/// How far a sensor's Green's functions run: until the waves fall `decay_db` below their peak
/// (over a window of two periods of 20 kHz, the lowest frequency an AE band passes), or
/// `max_steps`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GreenLength {
    pub decay_db: f64,
    pub max_steps: usize,
    /// Steps per stored sample (the sensors' `output.sensors_every`): each sample the mean of
    /// its steps.
    pub stride: usize,
}

/// The Green's functions of one sensor: for each bar of `bars`, the rate of its elongation per
/// unit force impulse at the sensor (m/s per N·s), which by reciprocity is the sensor's
/// acceleration per unit rate of change of a force dipole along the bar (m/s² per N/s),
/// sampled every `stride` steps from `t_½`.
#[derive(Debug, Clone, PartialEq)]
pub struct GreenFunctions {
    /// The sensor's name.
    pub sensor: String,
    /// s between samples: the time step × `stride`.
    pub sample_interval_s: f64,
    /// The bars, in the order of `data`.
    pub bars: Vec<u32>,
    /// Samples per bar.
    pub len: usize,
    /// Bar-major: `data[b * len + k]`.
    pub data: Vec<f32>,
    /// Steps run.
    pub steps: usize,
    /// The largest |value| over all bars and steps.
    pub peak: f64,
}

impl GreenFunctions {
    /// The samples of the `i`-th bar of `bars`.
    pub fn of(&self, i: usize) -> &[f32] {
        &self.data[i * self.len..(i + 1) * self.len]
    }

    /// Bytes the functions hold.
    pub fn bytes(&self) -> usize {
        self.data.len() * 4
    }
}

/// The Green's functions of sensor `sensor` of `model` (its node and direction) for the bars
/// `bars`, on the lattice [`at_rest`], as long as `length` says. An error, naming the sensor,
/// if a bar reached `ε_p` in the run (its response would not be linear).
pub fn sensor_green(
    model: &Model,
    sensor: usize,
    bars: &[u32],
    length: GreenLength,
) -> Result<GreenFunctions, ModelError> {
    let rest = at_rest(model);
    let s = &model.sensors[sensor];
    let probes: Vec<Probe> = bars
        .iter()
        .map(|&b| Probe::bar(&rest, b as usize))
        .collect();
    let stride = length.stride.max(1);
    let window = ((2.0 / 20e3) / model.time_step).ceil().max(1.0) as usize;
    let floor = 10f64.powf(-length.decay_db / 20.0);
    let mut series: Vec<Vec<f32>> = vec![Vec::new(); bars.len()];
    let mut sums = vec![0.0f64; bars.len()];
    let (mut peak, mut recent, mut recent_at, mut steps) = (0.0f64, 0.0f64, 0usize, 0usize);
    let events = respond(&rest, s.node, s.direction, &probes, |k, row| {
        let top = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        peak = peak.max(top);
        for (sum, v) in sums.iter_mut().zip(row) {
            *sum += v;
        }
        if (k + 1) % stride == 0 {
            for (out, sum) in series.iter_mut().zip(sums.iter_mut()) {
                out.push((*sum / stride as f64) as f32);
                *sum = 0.0;
            }
        }
        // the largest value of the current window, then of the last whole one
        recent = recent.max(top);
        steps = k + 1;
        if steps - recent_at >= window {
            let quiet = recent < floor * peak && peak > 0.0;
            (recent, recent_at) = (0.0, steps);
            if quiet {
                return false;
            }
        }
        steps < length.max_steps
    });
    if let Some(e) = events.first() {
        return Err(ModelError::invalid(
            format!("sensor {} (its reciprocal run)", s.name),
            format!(
                "bar {} reached its critical strain under the impulse of {IMPULSE_VELOCITY} m/s: \
                 the response is not linear",
                e.bar
            ),
        ));
    }
    let len = series.first().map_or(0, |s| s.len());
    Ok(GreenFunctions {
        sensor: s.name.clone(),
        sample_interval_s: model.time_step * stride as f64,
        bars: bars.to_vec(),
        len,
        data: series.concat(),
        steps,
        peak,
    })
}
