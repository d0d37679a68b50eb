//! A force-controlled platen moved by the contact force of the step itself (theory.md §6,
//! "Loading through contact"). Before the sweep the platen moves to `u_{n+1}` under its force
//! `F` less the contact force of the last step, `R_{n−1}`; the nodes that cross its surface are
//! put back on it. That contact force lags the platen's motion by a step, and the lag pumps
//! energy into the platen's oscillation on the specimen at about `Ω²` per step (`Ω = ωΔt`,
//! `ω² = k/M` for a specimen of stiffness `k` under a platen of mass `M`), more than mass
//! damping takes out at the paper's `D_f` (docs/validation.md §8). So after the contact, on
//! every rank alike, the platen and the nodes it holds are moved on together by the `Δu` that
//! makes Newton's law of the platen hold with the contact force they then have:
//!
//! ```text
//! M·(1 + c)·(v' − v)/Δt = F − R' with R' = R_n + K·Δu, v' = v + Δu/Δt, c = D_f·Δt/2,
//! Δu = (R_{n−1} − R_n) / (M·(1 + c)/Δt² + K),
//! ```
//!
//! where `R_n` is the push of the nodes put back on the predicted surface and `K` the sum of
//! their contact stiffnesses `m·(1 + c)/Δt²` along their shift. A node whose push would turn
//! into a pull lets go of the platen (its correction is undone) and `Δu` is taken again
//! without it. The nodes' work, damping and kinetic energy are corrected by what the shift
//! changed, and the platen's own are those of its final motion.

use super::contact::{contact_stiffness, NO_PLATEN};
use super::{Solver, State};
use crate::platen::{dot, Drive};

/// A node a force platen holds: its deferred slot, the platen's index among the slot's, its
/// shift per unit `Δu` and its contact stiffness along it.
struct Held {
    d: usize,
    kk: usize,
    shift: [f64; 3],
    stiffness: f64,
}

impl Solver<'_> {
    /// Moves every force platen and the nodes it holds by the `Δu` of the module doc; returns
    /// the platens' and the shifted nodes' work, damping dissipation and kinetic energy (the
    /// last with `measure` only), J, beside what the deferred pass counted.
    pub(super) fn settle_force_platens(&mut self, state: &mut State, measure: bool) -> [f64; 3] {
        let m = self.model;
        let mut sums = [0.0; 3];
        for (j, p) in m.platens.iter().enumerate() {
            let Drive::Force { mass, .. } = p.drive else {
                continue;
            };
            let v_old = self.platen_v_before[j];
            // the push it was moved under (platen_forces has not yet taken this step's)
            let r_before = dot(self.measures.platen_force[j], p.normal);
            // the platen's own inertia within the step, M·(1 + c)/Δt², as a node's
            let inertia = contact_stiffness(self.integrator(), mass);
            let mut held = self.held_by(j);
            let push = |s: &Solver, h: &Held| dot(s.contact_force[h.d][h.kk], p.normal);
            let du = loop {
                let r_now: f64 = held.iter().map(|h| push(self, h)).sum();
                let k: f64 = held.iter().map(|h| h.stiffness).sum();
                let du = (r_before - r_now) / (inertia + k);
                let before = held.len();
                // a node that would be pulled lets go, and Δu is taken again without it
                let (keep, release): (Vec<Held>, Vec<Held>) = held
                    .into_iter()
                    .partition(|h| push(self, h) + h.stiffness * du > 0.0);
                for h in &release {
                    sums = add(sums, self.move_held(state, h, None, measure));
                }
                held = keep;
                if held.len() == before {
                    break du;
                }
            };
            for h in &held {
                sums = add(sums, self.move_held(state, h, Some(du), measure));
            }
            let v_new = state.platen_v[j] + du / m.time_step;
            let r_final: f64 = held.iter().map(|h| push(self, h)).sum();
            let f = p.force_at(state.time).unwrap_or(0.0);
            let v_mid = 0.5 * (v_old + v_new);
            sums[0] += (f - r_final) * v_mid * m.time_step;
            sums[1] += m.damping * mass * v_mid * v_mid * m.time_step;
            if measure {
                sums[2] += 0.5 * mass * v_old * v_new;
            }
            state.platen_v[j] = v_new;
            state.platen_u[j] += du;
            let (surface, offset) = p.placed(state.platen_u[j], state.platen_tilt[j]);
            self.contact_views[j].surface = surface;
            self.contact_views[j].offset = offset;
        }
        sums
    }

    /// The nodes platen `j` pushed in this step, in the order of its candidates: each moves
    /// along the platen's normal with it when it sticks, else along its own contact normal by
    /// the part of `Δu` that keeps it on the surface (`n·n_i`, exact for a plane).
    fn held_by(&self, j: usize) -> Vec<Held> {
        let m = self.model;
        let k = self.integrator();
        let normal = m.platens[j].normal;
        let stick = m.platens[j].stick;
        let mut held = Vec::new();
        for &(d, kk) in &self.platen_slots[j] {
            let (d, kk) = (d as usize, kk as usize);
            let r = self.contact_force[d][kk];
            let along = dot(r, normal);
            if r == [0.0; 3] || along <= 0.0 {
                continue; // free, or put out through the side of a strip
            }
            let shift = if stick {
                normal
            } else {
                let len = dot(r, r).sqrt();
                let n_i = r.map(|c| c / len);
                let cos = dot(n_i, normal);
                n_i.map(|c| c * cos)
            };
            let node = self.deferred[d] as usize;
            let (mass, mask) = (m.mass[node], m.constrained[node]);
            let free: f64 = (0..3)
                .filter(|c| mask & (1 << c) == 0)
                .map(|c| shift[c] * normal[c])
                .sum();
            held.push(Held {
                d,
                kk,
                shift,
                stiffness: contact_stiffness(k, mass) * free,
            });
        }
        held
    }

    /// Moves a held node on by `du` along its shift (`None`: lets it go, undoing its
    /// correction), with its contact force; returns the change of its work, damping
    /// dissipation and (with `measure`) kinetic energy over the step, J.
    fn move_held(
        &mut self,
        state: &mut State,
        h: &Held,
        du: Option<f64>,
        measure: bool,
    ) -> [f64; 3] {
        let m = self.model;
        let k = self.integrator();
        let node = self.deferred[h.d] as usize;
        let (mass, mask) = (m.mass[node], m.constrained[node]);
        let stiffness = contact_stiffness(k, mass);
        let r_all = (self.contact_force[h.d].iter().zip(&self.slot_platen[h.d]))
            .filter(|(_, &p)| p != NO_PLATEN)
            .fold([0.0; 3], |a, (r, _)| add(a, *r));
        // the node's velocity before the step: the inverse of its update and correction
        let (f, ext) = (self.deferred_force[h.d], self.deferred_ext[h.d]);
        let v = state.v[node];
        let v_old: [f64; 3] = std::array::from_fn(|c| {
            let v_free = v[c] - r_all[c] / (stiffness * k.dt);
            (v_free - k.a2 * (f[c] + ext[c]) / mass) / k.a1
        });
        let r = self.contact_force[h.d][h.kk];
        let dx: [f64; 3] = match du {
            Some(du) => h.shift.map(|c| c * du),
            None => r.map(|c| -c / stiffness),
        };
        let energy = |v: [f64; 3], r: [f64; 3]| {
            let mut e = [0.0; 3];
            for c in (0..3).filter(|c| mask & (1 << c) == 0) {
                let v_mid = 0.5 * (v_old[c] + v[c]);
                e[0] += (ext[c] + r[c]) * v_mid * k.dt;
                e[1] += k.damping * mass * v_mid * v_mid * k.dt;
                e[2] += 0.5 * mass * v_old[c] * v[c];
            }
            e
        };
        let before = energy(v, r_all);
        let mut r_new = r;
        let mut r_all_new = r_all;
        for c in (0..3).filter(|c| mask & (1 << c) == 0) {
            state.x[node][c] += dx[c];
            state.v[node][c] += dx[c] / k.dt;
            r_new[c] += stiffness * dx[c];
            r_all_new[c] += stiffness * dx[c];
        }
        if du.is_none() {
            r_new = [0.0; 3];
        }
        self.contact_force[h.d][h.kk] = r_new;
        let after = energy(state.v[node], r_all_new);
        let mut change: [f64; 3] = std::array::from_fn(|i| after[i] - before[i]);
        if !measure {
            change[2] = 0.0;
        }
        change
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
