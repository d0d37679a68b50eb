//! The passes of the step around the sweep: the applied loads at `t_n`, the deferred nodes
//! (halo forces summed in bar order, then Eq. 3), the prescribed components with their
//! reactions and work, and the sensor accelerations from the forces (theory.md §3, §6).

use super::contact::{contact, NO_PLATEN};
use super::integrate::integrate_masked;
use super::state::State;
use super::Solver;
use crate::loading::platen::PLATENS_PER_NODE;
use rayon::prelude::*;

impl Solver<'_> {
    /// Sums the halo slots into the deferred nodes of this rank's chunks and integrates them,
    /// with their contact; their work, damping and kinetic energy per chunk.
    pub(super) fn deferred_pass(&mut self, state: &mut State, measure: bool) {
        let m = self.model;
        let k = self.integrator();
        let shared = self.shared(state);
        let (deferred, offsets, slots, ext) = (
            &self.deferred,
            &self.deferred_halo_offsets,
            &self.deferred_halo,
            &self.deferred_ext,
        );
        let halo = &self.halo;
        let (views, slot_platen, slot_cap) =
            (&self.contact_views, &self.slot_platen, &self.slot_cap);
        let own = self.own.clone();
        self.deferred_sums[own.clone()]
            .par_iter_mut()
            .zip(self.chunks[own].par_iter())
            .for_each(|(sums, ch)| {
                let sh = shared; // the whole view, not its fields (closures capture fields)
                let (mut work, mut diss, mut kin) = (0.0, 0.0, 0.0);
                for d in ch.deferred0..ch.deferred1 {
                    let n = deferred[d] as usize;
                    // the deferred nodes are distinct and the chunks' deferred ranges disjoint,
                    // so each work item reads and writes its own nodes' position and velocity,
                    // and its own slots' forces (the contract of `view`)
                    let (mut xn, mut vn) = (sh.x(n), sh.v(n));
                    let (x, v) = (&mut xn, &mut vn);
                    let mut contacts = [[0.0; 3]; PLATENS_PER_NODE];
                    let mut f = sh.deferred_force(d);
                    for &h in &slots[offsets[d] as usize..offsets[d + 1] as usize] {
                        let fh = halo[h as usize];
                        f[0] -= fh[0];
                        f[1] -= fh[1];
                        f[2] -= fh[2];
                    }
                    sh.set_deferred_force(d, f);
                    let p = ext[d];
                    let fe = [f[0] + p[0], f[1] + p[1], f[2] + p[2]];
                    let mass = m.mass[n];
                    let inv_m = 1.0 / mass;
                    let mask = m.constrained[n];
                    let (x_old, v_old) = (*x, *v);
                    let (mut vv, mut vk, mut v_mid) = integrate_masked(k, mask, x, v, fe, inv_m);
                    let mut r = [0.0; 3];
                    let mut touched = false;
                    for (kk, &platen) in slot_platen[d].iter().enumerate() {
                        if platen == NO_PLATEN {
                            continue;
                        }
                        let view = &views[platen as usize];
                        let cap = slot_cap[d][kk];
                        if let Some(rc) = contact(view, cap, k, mask, mass, x, v, x_old) {
                            contacts[kk] = rc;
                            (0..3).for_each(|c| r[c] += rc[c]);
                            touched = true;
                        }
                    }
                    if touched {
                        (vv, vk) = (0.0, 0.0);
                        for c in 0..3 {
                            if mask & (1 << c) == 0 {
                                v_mid[c] = 0.5 * (v_old[c] + v[c]);
                                vv += v_mid[c] * v_mid[c];
                                vk += v_old[c] * v[c];
                            }
                        }
                    }
                    sh.set_x(n, xn);
                    sh.set_v(n, vn);
                    sh.set_contact_force(d, contacts);
                    for c in 0..3 {
                        if mask & (1 << c) == 0 {
                            work += (p[c] + r[c]) * v_mid[c] * k.dt;
                        }
                    }
                    diss += (k.damping * mass) * vv * k.dt;
                    if measure {
                        kin += 0.5 * mass * vk;
                    }
                }
                *sums = [work, diss, kin];
            });
    }

    pub(super) fn apply_loads(&mut self, t: f64) {
        for slots in &self.load_slots {
            for &d in slots {
                self.deferred_ext[d as usize] = [0.0; 3];
            }
        }
        for (li, load) in self.model.loads.iter().enumerate() {
            let k = load.multiplier(t);
            let mut total = [0.0; 3];
            for (&d, f) in self.load_slots[li].iter().zip(&load.node_force) {
                for c in 0..3 {
                    self.deferred_ext[d as usize][c] += k * f[c];
                    total[c] += k * f[c];
                }
            }
            self.measures.load_force[li] = total;
        }
    }

    /// Moves prescribed components to `x0 + scale·h(t_{n+1})`; returns the work of the
    /// reactions (and of the loads on those components) over the step.
    pub(super) fn prescribed_pass(&mut self, state: &mut State) -> f64 {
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
        let (x, v) = (&mut state.x, &mut state.v);
        for pd in &self.prescribed_dofs {
            let (n, c, d) = (pd.node as usize, pd.component as usize, pd.slot as usize);
            let f = self.deferred_force[d][c];
            let p = self.deferred_ext[d][c];
            let h = if pd.function == u32::MAX {
                0.0
            } else {
                pd.scale * self.function_values[pd.function as usize]
            };
            let target = m.x0[n][c] + h;
            let v_old = v[n][c];
            let v_new = (target - x[n][c]) / dt;
            // the support holds the node against the bars and the applied load: R = −f − P
            let reaction = -f - p;
            work += -f * 0.5 * (v_old + v_new) * dt;
            self.measures.boundary_force[pd.boundary as usize][c] += reaction;
            v[n][c] = v_new;
            x[n][c] = target;
        }
        work
    }

    pub(super) fn sensor_pass(&mut self, state: &State) {
        let m = self.model;
        let c = 0.5 * m.damping * m.time_step;
        for ((s, out), &d) in m
            .sensors
            .iter()
            .zip(self.measures.sensor_acceleration.iter_mut())
            .zip(&self.sensor_slot)
        {
            let n = s.node as usize;
            let mut f = self.deferred_force[d as usize];
            let p = self.deferred_ext[d as usize];
            let rs = self.contact_force[d as usize];
            let r: [f64; 3] = std::array::from_fn(|c| rs.iter().map(|rk| rk[c]).sum());
            let mut a = 0.0;
            for k in 0..3 {
                if m.constrained[n] & (1 << k) != 0 {
                    continue;
                }
                f[k] += p[k] + r[k];
                // exact inverse of the update: a = (f/m − D_f v_{n+½}) / (1 − D_f Δt/2)
                let acc = (f[k] / m.mass[n] - m.damping * state.v[n][k]) / (1.0 - c);
                a += acc * s.direction[k];
            }
            *out = a;
        }
    }
}
