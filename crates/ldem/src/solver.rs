//! Explicit central differences with mass-proportional damping (Eq. 3, physics.md §3) over the
//! bilinear bars (§4), and what each step measures (§6): reactions of prescribed components,
//! energy terms, bar events and sensor accelerations.
//!
//! The step is two parallel passes with a fixed summation order, so that 1 and N threads give
//! bitwise identical results: a bar pass writes each bar's force into a per-bar buffer, a node
//! pass gathers it through the node→bar list in increasing bar order and integrates. Sums of
//! energies are taken per fixed-size chunk and then added in chunk order. Nothing is allocated
//! in the step.

use crate::material::{bilinear_force, damage_energy, elastic_energy};
use crate::model::Model;
use rayon::prelude::*;

/// Bars per parallel work item (and per partial sum).
pub const BAR_CHUNK: usize = 4096;
/// Nodes per parallel work item (and per partial sum).
pub const NODE_CHUNK: usize = 1024;

/// Bar states of snapshots and events.
pub mod bar_state {
    /// Below `ε_p` so far.
    pub const INTACT: u8 = 0;
    /// Reached `ε_p`, softening.
    pub const DAMAGED: u8 = 1;
    /// Reached `ε_r`: carries no tension.
    pub const BROKEN: u8 = 2;
}

/// What happened to a bar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// First reached its critical strain `ε_p`.
    Damage,
    /// Reached its limit strain `ε_r`.
    Rupture,
}

impl EventKind {
    /// `damage` or `rupture`.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Damage => "damage",
            EventKind::Rupture => "rupture",
        }
    }
}

/// A bar event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarEvent {
    /// Time at which it was detected, s.
    pub time: f64,
    /// The bar.
    pub bar: u32,
    /// Damage onset or rupture.
    pub kind: EventKind,
}

/// The changing state of a run.
#[derive(Clone, Debug)]
pub struct State {
    /// Steps done.
    pub step: u64,
    /// Time `t_n` of the positions, s.
    pub time: f64,
    /// Node positions at `t_n`, m.
    pub x: Vec<[f64; 3]>,
    /// Node velocities at `t_{n−½}`, m/s.
    pub v: Vec<[f64; 3]>,
    /// Largest tensile strain each bar has reached.
    pub max_strain: Vec<f64>,
    /// State of each bar ([`bar_state`]).
    pub bar_state: Vec<u8>,
    /// Force of each bar on its first node at the last step, N (the second node gets minus it).
    pub bar_force: Vec<[f64; 3]>,
    /// Work of reactions and applied loads so far, J.
    pub external_work: f64,
    /// Energy dissipated by damping so far, J.
    pub damping_energy: f64,
}

impl State {
    /// The model at rest in its initial configuration.
    pub fn new(model: &Model) -> State {
        State {
            step: 0,
            time: 0.0,
            x: model.x0.clone(),
            v: vec![[0.0; 3]; model.nodes()],
            max_strain: vec![0.0; model.bars()],
            bar_state: vec![bar_state::INTACT; model.bars()],
            bar_force: vec![[0.0; 3]; model.bars()],
            external_work: 0.0,
            damping_energy: 0.0,
        }
    }

    /// Displacement of node `n` from its initial position, m.
    pub fn displacement(&self, model: &Model, n: usize) -> [f64; 3] {
        let (x, x0) = (self.x[n], model.x0[n]);
        [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]]
    }

    /// Strain and axial force (N) of bar `b` in the current positions.
    pub fn bar_strain_force(&self, model: &Model, b: usize) -> (f64, f64) {
        let [a, c] = model.bar_nodes[b];
        let (pa, pc) = (self.x[a as usize], self.x[c as usize]);
        let l = ((pc[0] - pa[0]).powi(2) + (pc[1] - pa[1]).powi(2) + (pc[2] - pa[2]).powi(2)).sqrt();
        let eps = (l - model.l0[b]) / model.l0[b];
        let f = bilinear_force(
            eps,
            self.max_strain[b].max(eps),
            model.ea[b],
            model.critical_strain[b],
            model.limit_strain[b],
        );
        (eps, f)
    }

    /// Number of damaged (not broken) and of broken bars.
    pub fn bar_counts(&self) -> (usize, usize) {
        let broken = self
            .bar_state
            .iter()
            .filter(|&&s| s == bar_state::BROKEN)
            .count();
        let damaged = self
            .bar_state
            .iter()
            .filter(|&&s| s == bar_state::DAMAGED)
            .count();
        (damaged, broken)
    }
}

/// Energy terms at time `t_n` of one step, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Kinetic energy at `t_n` over free components, `Σ ½ m v_{n−½}·v_{n+½}`: the form that
    /// central differences conserve exactly with the elastic energy of a linear system (the
    /// square of the mean velocity differs from it by `O((ωΔt)²)`, 0.6 % for a mode at
    /// ωΔt = 0.16, which would show as a spurious oscillation of the balance).
    pub kinetic: f64,
    /// `Σ ½ F ε ℓ0`.
    pub elastic: f64,
    /// Dissipated by damping, `Σ D_f m v² Δt`.
    pub damping: f64,
    /// Dissipated by damage (area between loading path and secant, per bar).
    pub damage: f64,
    /// Work of the reactions and of the applied loads.
    pub external_work: f64,
}

impl Energies {
    /// `W_ext − (K + U + D_damping + D_damage)`, J.
    pub fn balance_residual(&self) -> f64 {
        self.external_work - (self.kinetic + self.elastic + self.damping + self.damage)
    }
}

/// What one step measured, at time `t_n` (the positions it started from).
#[derive(Clone, Debug, Default)]
pub struct StepMeasures {
    /// The time `t_n`, s.
    pub time: f64,
    /// Force each boundary applies to the body, N (sum over its prescribed components).
    pub boundary_force: Vec<[f64; 3]>,
    /// Total force of each applied load, N.
    pub load_force: Vec<[f64; 3]>,
    /// Acceleration of each sensor along its direction, m/s².
    pub sensor_acceleration: Vec<f64>,
    /// Energy terms (kinetic, elastic and damage only on measuring steps, else 0).
    pub energies: Energies,
}

/// Scratch of the step: partial sums, chunk flags, applied forces. Allocated once.
pub struct Solver<'m> {
    /// The model.
    pub model: &'m Model,
    bar_flags: Vec<bool>,
    bar_partials: Vec<[f64; 2]>,
    node_partials: Vec<[f64; 3]>,
    ext: Vec<[f64; 3]>,
    function_values: Vec<f64>,
    /// Measures of the last step.
    pub measures: StepMeasures,
}

impl<'m> Solver<'m> {
    /// Allocates the scratch for `model`.
    pub fn new(model: &'m Model) -> Self {
        let nbc = model.bars().div_ceil(BAR_CHUNK);
        let nnc = model.nodes().div_ceil(NODE_CHUNK);
        Solver {
            model,
            bar_flags: vec![false; nbc],
            bar_partials: vec![[0.0; 2]; nbc],
            node_partials: vec![[0.0; 3]; nnc],
            ext: vec![[0.0; 3]; model.nodes()],
            function_values: vec![0.0; model.time_functions.len()],
            measures: StepMeasures {
                boundary_force: vec![[0.0; 3]; model.boundaries.len()],
                load_force: vec![[0.0; 3]; model.loads.len()],
                sensor_acceleration: vec![0.0; model.sensors.len()],
                ..Default::default()
            },
        }
    }

    /// Bytes of memory traffic per bar of one step, each array counted once: the bar pass reads
    /// the end nodes (8), `ℓ0`, `E·A`, `ε_p`, `ε_r` (32), the two end positions (48, from
    /// cache when neighbours share nodes: counted once per node instead), reads and writes the
    /// largest strain (16), reads the state (1) and writes the force (24); the node pass reads
    /// the node→bar list (8) and the forces (24) and, per node, position and velocity (read and
    /// write, 96), mass, applied force, constraint and offsets (37).
    pub fn bytes_per_bar_update(&self) -> f64 {
        let nb = self.model.bars() as f64;
        let nn = self.model.nodes() as f64;
        let per_bar = 8.0 + 32.0 + 16.0 + 1.0 + 24.0 + 8.0 + 24.0;
        let per_node = 96.0 + 8.0 + 24.0 + 1.0 + 4.0 + 24.0;
        per_bar + per_node * nn / nb
    }

    /// Advances `state` by one step `t_n → t_{n+1}`, appends the bar events it detected to
    /// `events`, and leaves what it measured at `t_n` in [`Solver::measures`]. With `measure`,
    /// also the kinetic, elastic and damage energies (one more sum per bar and node).
    pub fn step(&mut self, state: &mut State, measure: bool, events: &mut Vec<BarEvent>) {
        if measure {
            self.bar_pass::<true>(state);
        } else {
            self.bar_pass::<false>(state);
        }
        self.collect_events(state, events);
        self.apply_loads(state.time);
        let work_before = state.external_work;
        let damping_before = state.damping_energy;
        self.node_pass(state, measure);
        let (w_free, d_inc, kinetic) = self
            .node_partials
            .iter()
            .fold((0.0, 0.0, 0.0), |a, p| (a.0 + p[0], a.1 + p[1], a.2 + p[2]));
        let w_presc = self.prescribed_pass(state);
        self.sensor_pass(state);
        state.external_work += w_free + w_presc;
        state.damping_energy += d_inc;
        let e = &mut self.measures.energies;
        // The increments of this step are centred on t_n: half of each belongs before it.
        e.external_work = 0.5 * (work_before + state.external_work);
        e.damping = 0.5 * (damping_before + state.damping_energy);
        if measure {
            let (u, d) = self
                .bar_partials
                .iter()
                .fold((0.0, 0.0), |a, p| (a.0 + p[0], a.1 + p[1]));
            e.kinetic = kinetic;
            e.elastic = u;
            e.damage = d;
        } else {
            e.kinetic = 0.0;
            e.elastic = 0.0;
            e.damage = 0.0;
        }
        self.measures.time = state.time;
        state.step += 1;
        state.time = state.step as f64 * self.model.time_step;
    }

    fn bar_pass<const MEASURE: bool>(&mut self, state: &mut State) {
        let m = self.model;
        let x = &state.x;
        let old_state = &state.bar_state;
        state
            .max_strain
            .par_chunks_mut(BAR_CHUNK)
            .zip(state.bar_force.par_chunks_mut(BAR_CHUNK))
            .zip(self.bar_flags.par_iter_mut())
            .zip(self.bar_partials.par_iter_mut())
            .enumerate()
            .for_each(|(ci, (((em, fb), flag), part))| {
                let base = ci * BAR_CHUNK;
                let mut changed = false;
                let (mut u, mut d) = (0.0, 0.0);
                for i in 0..em.len() {
                    let b = base + i;
                    let [na, nc] = m.bar_nodes[b];
                    let (pa, pc) = (x[na as usize], x[nc as usize]);
                    let dv = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
                    let l = (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]).sqrt();
                    let l0 = m.l0[b];
                    let eps = (l - l0) / l0;
                    let emax = em[i].max(eps);
                    em[i] = emax;
                    let (ea, ep, er) = (m.ea[b], m.critical_strain[b], m.limit_strain[b]);
                    let f = bilinear_force(eps, emax, ea, ep, er);
                    let s = f / l;
                    fb[i] = [s * dv[0], s * dv[1], s * dv[2]];
                    let st = (emax > ep) as u8 + (emax >= er) as u8;
                    changed |= st != old_state[b];
                    if MEASURE {
                        u += elastic_energy(f, eps, l0);
                        d += damage_energy(emax, ea, ep, er, l0);
                    }
                }
                *flag = changed;
                if MEASURE {
                    *part = [u, d];
                }
            });
    }

    fn collect_events(&mut self, state: &mut State, events: &mut Vec<BarEvent>) {
        let m = self.model;
        for (ci, flag) in self.bar_flags.iter_mut().enumerate() {
            if !*flag {
                continue;
            }
            *flag = false;
            let end = ((ci + 1) * BAR_CHUNK).min(m.bars());
            for b in ci * BAR_CHUNK..end {
                let emax = state.max_strain[b];
                let st = (emax > m.critical_strain[b]) as u8 + (emax >= m.limit_strain[b]) as u8;
                let old = state.bar_state[b];
                if st > old {
                    if old == bar_state::INTACT {
                        events.push(BarEvent {
                            time: state.time,
                            bar: b as u32,
                            kind: EventKind::Damage,
                        });
                    }
                    if st == bar_state::BROKEN {
                        events.push(BarEvent {
                            time: state.time,
                            bar: b as u32,
                            kind: EventKind::Rupture,
                        });
                    }
                    state.bar_state[b] = st;
                }
            }
        }
    }

    fn apply_loads(&mut self, t: f64) {
        for load in &self.model.loads {
            for &n in &load.nodes {
                self.ext[n as usize] = [0.0; 3];
            }
        }
        for (li, load) in self.model.loads.iter().enumerate() {
            let k = load.multiplier(t);
            let mut total = [0.0; 3];
            for (&n, f) in load.nodes.iter().zip(&load.node_force) {
                for c in 0..3 {
                    self.ext[n as usize][c] += k * f[c];
                    total[c] += k * f[c];
                }
            }
            self.measures.load_force[li] = total;
        }
    }

    /// Sum of the bar forces on node `n`, in the fixed order of the node→bar list.
    #[inline(always)]
    fn gather(model: &Model, bar_force: &[[f64; 3]], n: usize) -> [f64; 3] {
        let (s, e) = (
            model.node_bar_offsets[n] as usize,
            model.node_bar_offsets[n + 1] as usize,
        );
        let mut f = [0.0; 3];
        for &entry in &model.node_bars[s..e] {
            let fb = bar_force[(entry >> 1) as usize];
            if entry & 1 == 0 {
                f[0] += fb[0];
                f[1] += fb[1];
                f[2] += fb[2];
            } else {
                f[0] -= fb[0];
                f[1] -= fb[1];
                f[2] -= fb[2];
            }
        }
        f
    }

    fn node_pass(&mut self, state: &mut State, measure: bool) {
        let m = self.model;
        let dt = m.time_step;
        let c = 0.5 * m.damping * dt;
        let (a1, a2) = ((1.0 - c) / (1.0 + c), dt / (1.0 + c));
        let bar_force = &state.bar_force;
        let ext = &self.ext;
        let damping = m.damping;
        state
            .x
            .par_chunks_mut(NODE_CHUNK)
            .zip(state.v.par_chunks_mut(NODE_CHUNK))
            .zip(self.node_partials.par_iter_mut())
            .enumerate()
            .for_each(|(ci, ((xc, vc), part))| {
                let base = ci * NODE_CHUNK;
                let (mut work, mut diss, mut kin) = (0.0, 0.0, 0.0);
                for i in 0..xc.len() {
                    let n = base + i;
                    let mut f = Self::gather(m, bar_force, n);
                    let p = ext[n];
                    f[0] += p[0];
                    f[1] += p[1];
                    f[2] += p[2];
                    let mass = m.mass[n];
                    let inv_m = 1.0 / mass;
                    let mask = m.constrained[n];
                    for k in 0..3 {
                        if mask & (1 << k) != 0 {
                            continue;
                        }
                        let v_old = vc[i][k];
                        let v_new = a1 * v_old + a2 * f[k] * inv_m;
                        let v_mid = 0.5 * (v_old + v_new);
                        vc[i][k] = v_new;
                        xc[i][k] += dt * v_new;
                        diss += damping * mass * v_mid * v_mid * dt;
                        work += p[k] * v_mid * dt;
                        if measure {
                            kin += 0.5 * mass * v_old * v_new;
                        }
                    }
                }
                *part = [work, diss, kin];
            });
    }

    /// Moves prescribed components to `x0 + scale·h(t_{n+1})`; returns the work of the
    /// reactions (and of the loads on those components) over the step.
    fn prescribed_pass(&mut self, state: &mut State) -> f64 {
        let m = self.model;
        let dt = m.time_step;
        let t_next = (state.step + 1) as f64 * dt;
        for (v, f) in self.function_values.iter_mut().zip(&m.time_functions) {
            *v = f.at(t_next);
        }
        for f in self.measures.boundary_force.iter_mut() {
            *f = [0.0; 3];
        }
        let mut work = 0.0;
        for pn in &m.prescribed {
            let n = pn.node as usize;
            let f = Self::gather(m, &state.bar_force, n);
            for dof in &pn.dofs {
                let c = dof.component as usize;
                let target = m.x0[n][c] + dof.function.map_or(0.0, |fi| dof.scale * self.function_values[fi]);
                let v_old = state.v[n][c];
                let v_new = (target - state.x[n][c]) / dt;
                // the support holds the node against the bars and the applied load: R = −f − P
                let reaction = -f[c] - self.ext[n][c];
                work += -f[c] * 0.5 * (v_old + v_new) * dt;
                self.measures.boundary_force[pn.boundary][c] += reaction;
                state.v[n][c] = v_new;
                state.x[n][c] = target;
            }
        }
        work
    }

    fn sensor_pass(&mut self, state: &State) {
        let m = self.model;
        let c = 0.5 * m.damping * m.time_step;
        for (s, out) in m.sensors.iter().zip(self.measures.sensor_acceleration.iter_mut()) {
            let n = s.node as usize;
            let mut f = Self::gather(m, &state.bar_force, n);
            let mut a = 0.0;
            for k in 0..3 {
                if m.constrained[n] & (1 << k) != 0 {
                    continue;
                }
                f[k] += self.ext[n][k];
                // exact inverse of the update: a = (f/m − D_f v_{n+½}) / (1 − D_f Δt/2)
                let acc = (f[k] / m.mass[n] - m.damping * state.v[n][k]) / (1.0 - c);
                a += acc * s.direction[k];
            }
            *out = a;
        }
    }
}
