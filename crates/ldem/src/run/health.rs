//! Run health: what the run loop checks so that a run that goes numerically wrong stops at
//! once and says what, when and where, instead of writing NaN or a flying cloud of fragments
//! (docs/files.md, `summary.json` `instability`).
//!
//! Three signs of a run gone wrong, each impossible in a sound quasi-static test:
//! - **non-finite** numbers: a position, velocity, reaction, sensor reading or energy that is
//!   NaN or infinite;
//! - **runaway**: a free node faster than [`HealthMonitor::speed_limit`]. The particle velocity
//!   of an elastic wave is `v = ε·c_p`, so a node at 5 % of the P-wave speed `c_p = sqrt(E/ρ)`
//!   would need a strain of 5 % in the wave, some 300 times the critical strain of concrete,
//!   while fragments of a quasi-static fracture fly at metres per second. The limit is raised
//!   to 10 times the fastest prescribed motion for decks that drive the body fast;
//! - **energy from nowhere**: a kinetic energy above 1.5 times the largest external work done
//!   so far, and above the energy `μ(G_f)·L²` of a crack across one module face. The balance
//!   `W = K + U + D_damping + D_damage` with every term on the right non-negative bounds `K` by
//!   `W`; the 50 % allows for the balance error of a coarse step, and the floor for the rounding
//!   noise of a lattice at rest (some 1e-23 J), far below any energy that matters.
//!
//! The row checks' look at every node is a [`NodeScan`] (`crate::solver::node_scan`): over several processes each scans its
//! own nodes and process 0 merges the scans in node order, so no history row gathers the state.

use crate::model::{Model, KINETIC_FACTOR_OF_WORK};
use crate::solver::node_scan::NodeScan;
use crate::solver::{State, StepMeasures};
use ldem_format::Instability;

/// The run's health checks and their limits.
#[derive(Clone, Debug)]
pub struct HealthMonitor {
    /// Largest speed of a free node, m/s.
    pub speed_limit: f64,
    largest_work: f64,
    energy_floor: f64,
    has_loads: bool,
    /// The diagonal of the specimen's bounding box, m: the lever of a platen's tilt.
    size: f64,
}

impl HealthMonitor {
    /// The largest external work it has seen, J (a checkpoint).
    pub fn largest_work(&self) -> f64 {
        self.largest_work
    }

    /// Sets the largest work seen (a resumed run).
    pub fn set_largest_work(&mut self, w: f64) {
        self.largest_work = w;
    }

    /// The limits of `model` (see the module doc).
    pub fn new(model: &Model) -> Self {
        let m = &model.deck.material;
        HealthMonitor {
            speed_limit: model.speed_limit(),
            largest_work: 0.0,
            energy_floor: m.fracture_energy * model.lattice.module_length.powi(2),
            has_loads: !model.loads.is_empty(),
            size: model.size,
        }
    }

    /// The checks that cost nothing, for every step: the reactions, load forces and sensor
    /// readings of the step are finite.
    pub fn check_step(
        &self,
        model: &Model,
        state: &State,
        m: &StepMeasures,
    ) -> Option<Instability> {
        if let Some((j, n, depth)) = m.contact_entered {
            return Some(self.entered(model, state, j, n as usize, depth));
        }
        for (j, (p, u)) in model.platens.iter().zip(&m.platen_u).enumerate() {
            if u.abs() > p.reach - model.lattice.module_length {
                return Some(self.platen_travel(state, p, *u));
            }
            let [s1, s2] = state.platen_spin[j];
            let speed = state.platen_v[j].abs() + s1.hypot(s2) * self.size;
            if speed > self.speed_limit {
                return Some(self.platen_runaway(state, p, speed));
            }
        }
        let forces = m
            .boundary_force
            .iter()
            .chain(&m.load_force)
            .chain(&m.platen_force)
            .flatten();
        let bad = forces
            .chain(&m.sensor_acceleration)
            .find(|v| !v.is_finite())?;
        Some(self.non_finite(
            model,
            state,
            None,
            *bad,
            "a reaction, load or sensor reading",
        ))
    }

    /// The full checks, for a step that measured its energies: every node's position and
    /// velocity finite, no free node faster than the limit, no node inside a platen that its
    /// contact has not taken on (all three read from `scan`, [`NodeScan`] of every node), the
    /// energies finite and the kinetic energy within the work done.
    pub fn check_row(
        &mut self,
        model: &Model,
        state: &State,
        m: &StepMeasures,
        scan: &NodeScan,
    ) -> Option<Instability> {
        if let Some((n, bad)) = scan.non_finite {
            return Some(self.non_finite(model, state, Some(n), bad, "the position or velocity"));
        }
        if let Some((speed2, n, dist)) = scan.fastest {
            if speed2.sqrt() > self.speed_limit {
                return Some(self.runaway(model, state, n, speed2.sqrt(), dist));
            }
        }
        let inside = scan.inside.iter().enumerate();
        if let Some((j, &(n, depth))) = inside.filter_map(|(j, i)| Some(j).zip(i.as_ref())).next() {
            return Some(self.entered(model, state, j, n, depth));
        }
        let e = &m.energies;
        let terms = [e.external_work, e.kinetic, e.elastic, e.damping, e.damage];
        if let Some(bad) = terms.iter().find(|t| !t.is_finite()) {
            return Some(self.non_finite(model, state, None, *bad, "an energy term"));
        }
        self.largest_work = self.largest_work.max(e.external_work.abs());
        let limit = (KINETIC_FACTOR_OF_WORK * self.largest_work).max(self.energy_floor);
        (e.kinetic > limit).then(|| Instability {
            kind: "energy".into(),
            time_s: m.time,
            step: state.step - 1,
            node: None,
            position_m: None,
            value: e.kinetic,
            limit,
            message: format!(
                "the kinetic energy {:.4e} J is more than {KINETIC_FACTOR_OF_WORK} times the \
                 largest work done on the body so far ({:.4e} J): energy is being created, so \
                 the integration is unstable; lower solver.time_step or use \"auto\"",
                e.kinetic, self.largest_work
            ),
        })
    }

    fn non_finite(
        &self,
        model: &Model,
        state: &State,
        node: Option<usize>,
        value: f64,
        what: &str,
    ) -> Instability {
        let at = node.map_or(String::new(), |n| {
            format!(" of node {n} (initially at {:?} m)", model.x0[n])
        });
        Instability {
            kind: "non_finite".into(),
            time_s: state.time,
            step: state.step,
            node,
            position_m: node.map(|n| model.x0[n]),
            value,
            limit: 0.0,
            message: format!(
                "{what}{at} became {value} at t = {:.4e} s (step {}): the run has lost its \
                 numbers; check the deck's magnitudes (moduli, loads, velocities) with ldem check",
                state.time, state.step
            ),
        }
    }

    /// A node `n` found `depth` m inside platen `j`, which its contact had not taken on.
    fn entered(&self, model: &Model, state: &State, j: usize, n: usize, depth: f64) -> Instability {
        Instability {
            kind: "platen_reach".into(),
            time_s: state.time,
            step: state.step,
            node: Some(n),
            position_m: Some(model.x0[n]),
            value: depth,
            limit: 1e-6 * model.lattice.module_length,
            message: format!(
                "node {n} (initially at {:?} m) lies {depth:.4e} m inside platen {} at t = \
                 {:.4e} s (step {}): it came in faster than the run's speed limit, so the \
                 contact could not see it coming and cannot hold it (a fragment thrown against \
                 it); stop the run sooner after failure (solver.failure_load_fraction)",
                model.x0[n], model.platens[j].name, state.time, state.step
            ),
        }
    }

    fn platen_travel(
        &self,
        state: &State,
        p: &crate::loading::platen::Platen,
        u: f64,
    ) -> Instability {
        Instability {
            kind: "platen_travel".into(),
            time_s: state.time,
            step: state.step,
            node: None,
            position_m: None,
            value: u,
            limit: p.reach,
            message: format!(
                "platen {} has moved {u:.4e} m along its normal at t = {:.4e} s (step {}), \
                 beyond the {:.4e} m its contact nodes were chosen for: the specimen has given \
                 way under it (or its force or servo drives it too far); lower the load, or \
                 prescribe its motion",
                p.name, state.time, state.step, p.reach
            ),
        }
    }

    /// A platen faster than the speed limit: beyond the contact's skin (`solver::refresh`)
    /// and no quasi-static test.
    fn platen_runaway(
        &self,
        state: &State,
        p: &crate::loading::platen::Platen,
        speed: f64,
    ) -> Instability {
        Instability {
            kind: "runaway".into(),
            time_s: state.time,
            step: state.step,
            node: None,
            position_m: None,
            value: speed,
            limit: self.speed_limit,
            message: format!(
                "platen {} ({}) moves at {speed:.4e} m/s at t = {:.4e} s (step {}), counting \
                 its tilt at the specimen's size, faster than the {:.4e} m/s a quasi-static \
                 test allows: {}",
                p.name,
                p.drive_name(),
                state.time,
                state.step,
                self.speed_limit,
                match p.drive {
                    crate::loading::platen::Drive::Force { .. }
                    | crate::loading::platen::Drive::Servo { .. } => {
                        "its drive pushes it into a specimen that has given way; lower the \
                         load, or prescribe its motion"
                    }
                    _ => "its seat spins as the specimen under it gives way; fix its rotation",
                }
            ),
        }
    }

    fn runaway(
        &self,
        model: &Model,
        state: &State,
        node: usize,
        speed: f64,
        dist: f64,
    ) -> Instability {
        let cause = if self.has_loads {
            " Nodal [[load]] forces keep pushing nodes that have lost their bars, which then fly \
             off: apply such a load (a pre-compression) through a platen, a rigid plate under a \
             prescribed force, or as a prescribed displacement of the edge ([[boundary]])."
        } else {
            " Check the prescribed motions and the time step."
        };
        Instability {
            kind: "runaway".into(),
            time_s: state.time,
            step: state.step,
            node: Some(node),
            position_m: Some(model.x0[node]),
            value: speed,
            limit: self.speed_limit,
            message: format!(
                "node {node} (initially at {:?} m) moves at {speed:.4e} m/s at t = {:.4e} s \
                 (step {}), faster than the {:.4e} m/s a quasi-static test allows, and lies \
                 {dist:.4e} m from where it started.{cause}",
                model.x0[node], state.time, state.step, self.speed_limit
            ),
        }
    }
}
