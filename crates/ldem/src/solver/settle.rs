//! Force platens and spherical seats moved by the contact of the step itself (theory.md §6,
//! "Loading through contact"). Before the sweep a force platen moves to `u_{n+1}` under its
//! force `F` less the contact force of the last step, `R_{n−1}`, and a seat tilts under the
//! moment of the last step, `M_{n−1}`; the nodes that cross the surface are put back on it.
//! That force and moment lag the platen's motion by a step, and the lag pumps energy into the
//! platen's oscillation on the specimen at about `Ω²` per step (`Ω = ωΔt`, `ω² = k/M`), more
//! than mass damping takes out at the paper's `D_f` (docs/notes/force-platen-lag.md). So after the
//! contact, on every rank alike from the exchanged shared nodes, the platen and the nodes it
//! holds move on together by the `Δq` that makes Newton's law of each of its degrees of freedom
//! `a` (its travel along its normal, its tilt about each axis of its seat) hold with the contact
//! of the step itself:
//!
//! ```text
//! I_a·(1 + c)·(q̇'_a − q̇_a)/Δt = Q'_a − Q_a,n−1,   Q_a = −Σ_i R_i·g_ia,   c = D_f·Δt/2,
//! R'_i = R_i + k_i·Σ_b s_ib·Δq_b,   K_ab = Σ_i k_i·s_ib·g_ia,   k_i = m_i·(1 + c)/Δt²,
//! (diag(I_a·(1 + c)/Δt²) + K)·Δq = Q_n − Q_n−1,
//! ```
//!
//! with `I_a` the platen's mass or its seat's inertia, `g_ia` how far the platen's face at node
//! `i` moves per unit of `q_a` (the normal `n` for the travel, `e_k × (x_i − c)` for the tilt
//! about the axis `e_k` through the seat `c`), `s_ib` how far node `i` moves with it (`g_ib`
//! for a sticking contact, else its part along the node's own contact normal `n_i`), `R_i` the
//! node's push on the predicted surface and `Q_a,n` the platen's reaction to them (a force
//! platen's `F` cancels). A node whose push would turn into a pull lets go of the platen (its
//! correction is undone) and `Δq` is taken again without it. The nodes' work, damping and
//! kinetic energy are corrected by what the shift changed, and the platen's own are those of
//! its final motion.

use super::contact::{contact_stiffness, NO_PLATEN};
use super::state::State;
use super::Solver;
use crate::loading::platen::{Drive, Platen};
use crate::loading::seat::Seat;
use crate::loading::surface::dot;

/// At most three degrees of freedom: a travel and two tilts.
const DOFS: usize = 3;

/// What Newton's law moves of a platen: its travel along its normal (a force platen) or its
/// tilt about one of its seat's axes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Dof {
    Travel,
    Tilt(usize),
}

/// A node a platen holds: its deferred slot, the platen's index among the slot's, its contact
/// stiffness, and per degree of freedom the motion of the platen's face at the node (`lever`)
/// and its own shift with it (`shift`), per unit of that degree of freedom.
struct Held {
    d: usize,
    kk: usize,
    stiffness: f64,
    mask: u8,
    lever: [[f64; 3]; DOFS],
    shift: [[f64; 3]; DOFS],
}

impl Held {
    /// `Σ_c k·s_b[c]·v[c]` over the node's free components.
    fn stiffness_along(&self, b: usize, v: [f64; 3]) -> f64 {
        let s: f64 = (0..3)
            .filter(|c| self.mask & (1 << c) == 0)
            .map(|c| self.shift[b][c] * v[c])
            .sum();
        self.stiffness * s
    }

    /// Its shift for the motion `dq` of the platen's degrees of freedom.
    fn shift_by(&self, dq: &[f64]) -> [f64; 3] {
        let mut dx = [0.0; 3];
        for (b, q) in dq.iter().enumerate() {
            (0..3).for_each(|c| dx[c] += self.shift[b][c] * q);
        }
        dx
    }
}

impl Solver<'_> {
    /// Moves every force platen and seat and the nodes they hold by the `Δq` of the module doc;
    /// returns the platens' and the shifted nodes' work, damping dissipation and kinetic energy
    /// (the last with `measure` only), J, beside what the deferred pass counted.
    pub(super) fn settle_platens(&mut self, state: &mut State, measure: bool) -> [f64; 3] {
        let m = self.model;
        let mut sums = [0.0; 3];
        for (j, p) in m.platens.iter().enumerate() {
            let (all, n) = dofs(p);
            if n == 0 {
                continue;
            }
            let dofs = &all[..n];
            let inertia = all.map(|a| dof_inertia(p, a));
            // what it was moved under (platen_forces has not yet taken this step's)
            let q_before = all.map(|a| self.reaction_before(j, a));
            let mut held = self.held_by(j, state, dofs);
            let (dq, released) = self.take_dq(j, &mut held, inertia, q_before, n);
            for h in &released {
                sums = add(sums, self.move_held(state, h, None, measure));
            }
            for h in &held {
                let dx = h.shift_by(&dq[..n]);
                sums = add(sums, self.move_held(state, h, Some(dx), measure));
            }
            for (i, &a) in dofs.iter().enumerate() {
                let q_final = self.reaction(&held, i);
                let e = self.move_dof(state, j, a, dq[i], q_final, inertia[i], measure);
                sums = add(sums, e);
            }
            let (surface, offset) = p.placed(state.platen_u[j], state.platen_tilt[j]);
            self.contact_views[j].surface = surface;
            self.contact_views[j].offset = offset;
        }
        sums
    }

    /// Solves the module doc's system for the `Δq` of platen `j`'s first `n` degrees of freedom
    /// (masses or inertias `inertia`, reactions before the sweep `q_before`) with the nodes
    /// `held`; a node whose push would turn into a pull leaves `held`, and `Δq` is taken again
    /// without it. Returns `Δq` and the nodes that let go, in the order they did.
    fn take_dq(
        &self,
        j: usize,
        held: &mut Vec<Held>,
        inertia: [f64; DOFS],
        q_before: [f64; DOFS],
        n: usize,
    ) -> ([f64; DOFS], Vec<Held>) {
        let normal = self.model.platens[j].normal;
        let mut released = Vec::new();
        loop {
            let mut a = [[0.0; DOFS]; DOFS];
            for h in held.iter() {
                for (i, row) in a.iter_mut().enumerate().take(n) {
                    for (b, entry) in row.iter_mut().enumerate().take(n) {
                        *entry += h.stiffness_along(b, h.lever[i]);
                    }
                }
            }
            let mut rhs = [0.0; DOFS];
            for i in 0..n {
                // the platen's own inertia within the step, I·(1 + c)/Δt², as a node's
                a[i][i] += contact_stiffness(self.integrator(), inertia[i]);
                rhs[i] = self.reaction(held, i) - q_before[i];
            }
            let dq = solve(n, a, rhs);
            let before = held.len();
            let (keep, release): (Vec<Held>, Vec<Held>) =
                std::mem::take(held).into_iter().partition(|h| {
                    let push = dot(self.contact_force[h.d][h.kk], normal);
                    let more: f64 = (0..n).map(|b| h.stiffness_along(b, normal) * dq[b]).sum();
                    push + more > 0.0
                });
            *held = keep;
            released.extend(release);
            if held.len() == before {
                return (dq, released);
            }
        }
    }

    /// The reaction `Q_a` of the platen's degree of freedom `a` that moved it before the sweep:
    /// minus the last step's push along its normal, or the last step's moment about its axis.
    fn reaction_before(&self, j: usize, a: Dof) -> f64 {
        match a {
            Dof::Travel => -dot(self.measures.platen_force[j], self.model.platens[j].normal),
            Dof::Tilt(k) => self.measures.platen_moment[j][k],
        }
    }

    /// The reaction `Q_i = −Σ R·g_i` of the held nodes on the platen's `i`-th degree of freedom.
    fn reaction(&self, held: &[Held], i: usize) -> f64 {
        -held
            .iter()
            .map(|h| dot(self.contact_force[h.d][h.kk], h.lever[i]))
            .sum::<f64>()
    }

    /// Moves the platen's degree of freedom `a` on by `dq` under the final reaction `q_final`
    /// (and its force, for the travel); returns its work, damping and kinetic energy, J.
    #[allow(clippy::too_many_arguments)]
    fn move_dof(
        &mut self,
        state: &mut State,
        j: usize,
        a: Dof,
        dq: f64,
        q_final: f64,
        inertia: f64,
        measure: bool,
    ) -> [f64; 3] {
        let m = self.model;
        let dt = m.time_step;
        let (q, v, v_old, force) = match a {
            Dof::Travel => (
                &mut state.platen_u[j],
                &mut state.platen_v[j],
                self.platen_v_before[j],
                m.platens[j].force_at(state.time).unwrap_or(0.0),
            ),
            Dof::Tilt(k) => (
                &mut state.platen_tilt[j][k],
                &mut state.platen_spin[j][k],
                self.platen_spin_before[j][k],
                0.0,
            ),
        };
        let v_new = *v + dq / dt;
        *v = v_new;
        *q += dq;
        let v_mid = 0.5 * (v_old + v_new);
        let kinetic = if measure {
            0.5 * inertia * v_old * v_new
        } else {
            0.0
        };
        [
            (force + q_final) * v_mid * dt,
            m.damping * inertia * v_mid * v_mid * dt,
            kinetic,
        ]
    }

    /// The nodes platen `j` pushed in this step, in the order of its candidates, with the
    /// motion of the platen's face at each per unit of each degree of freedom in `dofs`: each
    /// node moves with the face when it sticks, else along its own contact normal by the part
    /// of the face's motion along it (exact for a plane).
    fn held_by(&self, j: usize, state: &State, dofs: &[Dof]) -> Vec<Held> {
        let m = self.model;
        let k = self.integrator();
        let p = &m.platens[j];
        // the seat's centre and tilted axes, the same for every node
        let seat = p.seat.map(|seat| {
            let centre: [f64; 3] =
                std::array::from_fn(|c| seat.point[c] + p.normal[c] * state.platen_u[j]);
            (centre, seat.tilted_axes(state.platen_tilt[j]))
        });
        let mut held = Vec::new();
        for &(d, kk) in &self.platen_slots[j] {
            let (d, kk) = (d as usize, kk as usize);
            let r = self.contact_force[d][kk];
            if r == [0.0; 3] || dot(r, p.normal) <= 0.0 {
                continue; // free, or put out through the side of a strip
            }
            let node = self.deferred[d] as usize;
            let tilts = seat.map(|(centre, axes)| Seat::levers(axes, centre, state.x[node]));
            let mut lever = [[0.0; 3]; DOFS];
            for (i, &a) in dofs.iter().enumerate() {
                lever[i] = match (a, tilts) {
                    (Dof::Tilt(t), Some(g)) => g[t],
                    _ => p.normal,
                };
            }
            let shift = if p.stick {
                lever
            } else {
                let len = dot(r, r).sqrt();
                let n_i = r.map(|c| c / len);
                lever.map(|g| {
                    let along = dot(n_i, g);
                    n_i.map(|c| c * along)
                })
            };
            held.push(Held {
                d,
                kk,
                stiffness: contact_stiffness(k, m.mass[node]),
                mask: m.constrained[node],
                lever,
                shift,
            });
        }
        held
    }

    /// Moves a held node on by `dx` (`None`: lets it go, undoing its correction), with its
    /// contact force; returns the change of its work, damping dissipation and (with `measure`)
    /// kinetic energy over the step, J.
    fn move_held(
        &mut self,
        state: &mut State,
        h: &Held,
        dx: Option<[f64; 3]>,
        measure: bool,
    ) -> [f64; 3] {
        let m = self.model;
        let k = self.integrator();
        let node = self.deferred[h.d] as usize;
        let (mass, mask) = (m.mass[node], h.mask);
        let stiffness = h.stiffness;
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
        let lets_go = dx.is_none();
        let dx = dx.unwrap_or(r.map(|c| -c / stiffness));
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
        if lets_go {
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

/// The degrees of freedom of platen `p` that Newton's law moves, the first `n` of the array:
/// its travel when force-controlled, its tilt about each seat axis with a finite inertia.
fn dofs(p: &Platen) -> ([Dof; DOFS], usize) {
    let mut dofs = [Dof::Travel; DOFS];
    let mut n = 0;
    if matches!(p.drive, Drive::Force { .. }) {
        n += 1;
    }
    if let Some(seat) = &p.seat {
        for k in (0..2).filter(|&k| seat.inertia[k].is_finite()) {
            dofs[n] = Dof::Tilt(k);
            n += 1;
        }
    }
    (dofs, n)
}

/// The mass or inertia of a degree of freedom, kg or kg·m² (zero for one the platen does not
/// have: the unused entries of [`dofs`]).
fn dof_inertia(p: &Platen, a: Dof) -> f64 {
    match (a, &p.drive, &p.seat) {
        (Dof::Travel, Drive::Force { mass, .. }, _) => *mass,
        (Dof::Tilt(k), _, Some(seat)) => seat.inertia[k],
        _ => 0.0,
    }
}

/// Solves `a·x = b` for the leading `n × n` block of a symmetric positive definite `a`
/// (Gaussian elimination; `n ≤ 3`).
fn solve(n: usize, mut a: [[f64; DOFS]; DOFS], mut b: [f64; DOFS]) -> [f64; DOFS] {
    for i in 0..n {
        let pivot = a[i];
        for r in i + 1..n {
            let f = a[r][i] / pivot[i];
            for (entry, p) in a[r].iter_mut().zip(pivot).take(n).skip(i) {
                *entry -= f * p;
            }
            b[r] -= f * b[i];
        }
    }
    let mut x = [0.0; DOFS];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|c| a[i][c] * x[c]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    x
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 3 system with a known solution, and the 1 × 1 block alone.
    #[test]
    fn solves_small_symmetric_systems() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.25], [0.5, 0.25, 2.0]];
        let x = [1.0, -2.0, 0.5];
        let b: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| a[r][c] * x[c]).sum());
        let got = solve(3, a, b);
        assert!((0..3).all(|i| (got[i] - x[i]).abs() < 1e-14), "{got:?}");
        assert_eq!(solve(1, a, [2.0, 0.0, 0.0])[0], 0.5);
    }
}
