//! The changing state of a run (positions `x_n`, half-step velocities `v_{n−½}` of Eq. 3,
//! the bar history of the bilinear law, theory.md §3–4) and what a step measures: reactions,
//! applied loads, sensor accelerations and the energy balance (§6).

use crate::material::bilinear_force;
use crate::model::Model;

/// Bar states of snapshots and events.
pub mod bar_state {
    /// Below `ε_p` so far.
    pub const INTACT: u8 = 0;
    /// Reached `ε_p`, softening.
    pub const DAMAGED: u8 = 1;
    /// Reached `ε_r`: carries no tension.
    pub const BROKEN: u8 = 2;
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
    /// Largest tensile strain each bar has reached (of the bars the model holds, indexed as its
    /// arrays of bars: [`Model::held_bars`]).
    pub max_strain: Vec<f64>,
    /// State of each bar ([`bar_state`]), as `max_strain`.
    pub bar_state: Vec<u8>,
    /// Work of reactions and applied loads so far, J.
    pub external_work: f64,
    /// Energy dissipated by damping so far, J.
    pub damping_energy: f64,
    /// Displacement of each platen along its normal at `t_n`, m.
    pub platen_u: Vec<f64>,
    /// Velocity of each platen along its normal at `t_{n−½}`, m/s.
    pub platen_v: Vec<f64>,
    /// Tilt of each platen about its seat's two axes at `t_n`, rad (zero without a seat).
    pub platen_tilt: Vec<[f64; 2]>,
    /// Its rate at `t_{n−½}`, rad/s.
    pub platen_spin: Vec<[f64; 2]>,
    /// The time integral of each servo's error `∫(rate·t − d) dt` at `t_n`, m·s (zero for
    /// other platens and for a proportional loop).
    pub servo_error_integral: Vec<f64>,
    /// The nodes each platen's contact took on during the run, increasing (they came within
    /// its skin: `solver::refresh`), beside the candidates it had at rest.
    pub platen_added: Vec<Vec<u32>>,
    /// For each block of `crate::model::scan::SCAN_BLOCK` nodes, the step at which the contact
    /// next scans it for nodes near a platen.
    pub contact_due: Vec<u64>,
}

impl State {
    /// The model at rest in its initial configuration.
    pub fn new(model: &Model) -> State {
        State {
            step: 0,
            time: 0.0,
            x: model.x0.clone(),
            v: vec![[0.0; 3]; model.nodes()],
            max_strain: vec![0.0; model.bar_nodes.len()],
            bar_state: vec![bar_state::INTACT; model.bar_nodes.len()],
            external_work: 0.0,
            damping_energy: 0.0,
            platen_u: vec![0.0; model.platens.len()],
            platen_v: vec![0.0; model.platens.len()],
            platen_tilt: vec![[0.0; 2]; model.platens.len()],
            platen_spin: vec![[0.0; 2]; model.platens.len()],
            servo_error_integral: vec![0.0; model.platens.len()],
            platen_added: vec![Vec::new(); model.platens.len()],
            contact_due: vec![0; model.nodes().div_ceil(crate::model::scan::SCAN_BLOCK)],
        }
    }

    /// Displacement of node `n` from its initial position, m.
    pub fn displacement(&self, model: &Model, n: usize) -> [f64; 3] {
        let (x, x0) = (self.x[n], model.x0[n]);
        [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]]
    }

    /// Strain and axial force (N) of bar `b` (an index into the arrays of the bars held) in the
    /// current positions, with the arithmetic of
    /// the step (bitwise the strain and force it computes from these positions).
    pub fn bar_strain_force(&self, model: &Model, b: usize) -> (f64, f64) {
        let [a, c] = model.bar_nodes[b];
        let (pa, pc) = (self.x[a as usize], self.x[c as usize]);
        let d = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let eps = l * model.inv_l0[b] - 1.0;
        let f = bilinear_force(
            eps,
            self.max_strain[b].max(eps),
            model.ea[b],
            model.critical_strain[b],
            model.limit_strain[b],
        );
        (eps, f)
    }

    /// Number of damaged (not broken) and of broken bars (of those held).
    pub fn bar_counts(&self) -> (usize, usize) {
        self.bar_counts_in(0..self.bar_state.len())
    }

    /// The same among the bars `bars` (indices into the arrays of the bars held).
    pub fn bar_counts_in(&self, bars: std::ops::Range<usize>) -> (usize, usize) {
        let states = &self.bar_state[bars];
        let count = |code: u8| states.iter().filter(|&&s| s == code).count();
        (count(bar_state::DAMAGED), count(bar_state::BROKEN))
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
    /// Each platen's displacement along its normal, m.
    pub platen_u: Vec<f64>,
    /// Total force each platen applies to the body, N.
    pub platen_force: Vec<[f64; 3]>,
    /// Nodes in contact with each platen.
    pub platen_contacts: Vec<usize>,
    /// Each platen's tilt about its seat's axes, rad (zero without a seat).
    pub platen_tilt: Vec<[f64; 2]>,
    /// The moment on each seated platen about its axes, N·m, of the last step's contact.
    pub platen_moment: Vec<[f64; 2]>,
    /// Each gauge's vector reading, m.
    pub gauge: Vec<[f64; 3]>,
    /// Energy terms (kinetic, elastic and damage only on measuring steps, else 0).
    pub energies: Energies,
    /// A node that the contact's scan found already inside a platen at this step, as
    /// `(platen, node, depth in m)`: it came faster than the scan allows for.
    pub contact_entered: Option<(usize, u32, f64)>,
}

impl StepMeasures {
    /// Nothing measured yet, with one entry for each boundary, load, sensor, platen and gauge of
    /// `model`.
    pub fn sized_for(model: &Model) -> StepMeasures {
        let platens = model.platens.len();
        StepMeasures {
            boundary_force: vec![[0.0; 3]; model.boundaries.len()],
            load_force: vec![[0.0; 3]; model.loads.len()],
            sensor_acceleration: vec![0.0; model.sensors.len()],
            platen_u: vec![0.0; platens],
            platen_force: vec![[0.0; 3]; platens],
            platen_contacts: vec![0; platens],
            platen_tilt: vec![[0.0; 2]; platens],
            platen_moment: vec![[0.0; 2]; platens],
            gauge: vec![[0.0; 3]; model.gauges.len()],
            ..Default::default()
        }
    }
}
