//! Contact of the nodes with the platens (theory.md §6, "Loading through contact"), inside the
//! step: before the sweep each platen moves to its position at `t_{n+1}` (prescribed, by
//! Newton's law under its force, or by its servo); after a candidate node's central-difference
//! update, a node that would cross the platen's surface is put back on it (and, with
//! `friction = "stick"`, back to its tangential position), and the force that does so follows
//! from the update itself: `R = m·(1 + D_f·Δt/2)·δ/Δt²` for a correction `δ`. The node then
//! leaves the platen freely when the bars pull it away. Force and servo platens' own energy
//! (the work of the prescribed force, their kinetic energy and damping) enters the balance here,
//! and so does the tilt of a platen on a spherical seat (`crate::loading::seat`).

use super::state::State;
use super::view::Integrator;
use super::Solver;
use crate::loading::platen::Drive;
use crate::loading::surface::{dot, Surface};

/// What the contact of one step needs of a platen: its surface moved to `t_{n+1}`.
#[derive(Clone, Copy, Debug)]
pub(super) struct ContactView {
    pub(super) surface: Surface,
    pub(super) offset: [f64; 3],
    pub(super) stick: bool,
}

/// No platen for a deferred slot.
pub(super) const NO_PLATEN: u16 = u16::MAX;

/// Puts a node that crossed the platen's surface (or came nearer than the gap `cap` its cap
/// fills) back on it — out through the nearer side of a strip or jaw when it is nearer than
/// the face — and returns the force the platen applied over the step (N), or `None` when the
/// node is free of it.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn contact(
    view: &ContactView,
    cap: f64,
    k: Integrator,
    constrained: u8,
    mass: f64,
    x: &mut [f64; 3],
    v: &mut [f64; 3],
    x_old: [f64; 3],
) -> Option<[f64; 3]> {
    let g = view.surface.gap(*x, view.offset) - cap;
    if g >= 0.0 || g.is_nan() {
        return None;
    }
    let (n, depth) = match view.surface.side(*x, view.offset) {
        // in through the side of a strip or jaw (a fragment that slid under it): out sideways
        Some((inside, out)) if inside < -g => (out, inside),
        _ => (view.surface.normal_at(*x, view.offset), -g),
    };
    let mut delta = n.map(|c| depth * c);
    if view.stick {
        let dx: [f64; 3] = std::array::from_fn(|c| x[c] - x_old[c]);
        let dn = dot(dx, n);
        for c in 0..3 {
            delta[c] -= dx[c] - dn * n[c];
        }
    }
    let scale = contact_stiffness(k, mass);
    let mut r = [0.0; 3];
    for c in 0..3 {
        if constrained & (1 << c) == 0 {
            x[c] += delta[c];
            v[c] += delta[c] / k.dt;
            r[c] = scale * delta[c];
        }
    }
    Some(r)
}

/// The force per metre of correction that puts a node of mass `mass` back on a platen,
/// `m·(1 + c)/Δt²` with `c = D_f·Δt/2` (the inverse of the central-difference update): its
/// contact stiffness within a step, N/m.
#[inline]
pub(super) fn contact_stiffness(k: Integrator, mass: f64) -> f64 {
    mass * (1.0 + 0.5 * k.damping * k.dt) / (k.dt * k.dt)
}

impl Solver<'_> {
    /// Moves every platen to `t_{n+1}` (a force platen and a seat as predicted, made exact by
    /// `solver::settle`) and reads the gauges at `t_n`.
    pub(super) fn platen_motion(&mut self, state: &mut State) {
        let m = self.model;
        let dt = m.time_step;
        let x0 = &m.x0;
        for (g, out) in m.gauges.iter().zip(self.measures.gauge.iter_mut()) {
            *out = g.vector(|n| std::array::from_fn(|c| state.x[n][c] - x0[n][c]));
        }
        let c = 0.5 * m.damping * dt;
        for (j, p) in m.platens.iter().enumerate() {
            let (u, v_old) = (state.platen_u[j], state.platen_v[j]);
            self.measures.platen_u[j] = u;
            let v_new = match &p.drive {
                Drive::Prescribed(_) => {
                    let t_next = (state.step + 1) as f64 * dt;
                    (p.prescribed_u(t_next).unwrap_or(0.0) - u) / dt
                }
                Drive::Force { mass, .. } => {
                    // predicted with the last step's push; `settle` makes it that of this
                    // step, and counts the platen's energy
                    let f = p.force_at(state.time).unwrap_or(0.0);
                    let r = dot(self.measures.platen_force[j], p.normal);
                    self.platen_v_before[j] = v_old;
                    ((1.0 - c) * v_old + dt * (f - r) / mass) / (1.0 + c)
                }
                Drive::Servo {
                    gauge,
                    rate,
                    gain,
                    reset,
                } => {
                    let reading = m.gauges[*gauge].scalar(self.measures.gauge[*gauge]);
                    let error = rate * state.time - reading;
                    if *reset == 0.0 {
                        gain * error
                    } else {
                        let integral = &mut state.servo_error_integral[j];
                        *integral += dt * error;
                        gain * (error + reset * *integral)
                    }
                }
            };
            state.platen_v[j] = v_new;
            state.platen_u[j] = u + dt * v_new;
            self.measures.platen_tilt[j] = state.platen_tilt[j];
            if let Some(seat) = &p.seat {
                // predicted with the last step's moment; `settle` makes it this step's, and
                // counts the tilt's energy
                let moment = self.measures.platen_moment[j];
                self.platen_spin_before[j] = state.platen_spin[j];
                let (tilt, spin) = (&mut state.platen_tilt[j], &mut state.platen_spin[j]);
                seat.step(tilt, spin, moment, dt, m.damping);
            }
            let (surface, offset) = p.placed(state.platen_u[j], state.platen_tilt[j]);
            self.contact_views[j] = ContactView {
                surface,
                offset,
                stick: p.stick,
            };
        }
    }

    /// Sums the contact forces of each platen, in the order of its candidates, and the moment
    /// of their reactions about a seated platen's seat at `t_{n+1}`.
    pub(super) fn platen_forces(&mut self, state: &State) {
        for (j, p) in self.model.platens.iter().enumerate() {
            let Some(seat) = &p.seat else { continue };
            let centre = std::array::from_fn(|c| seat.point[c] + p.normal[c] * state.platen_u[j]);
            let pushes = self.platen_slots[j].iter().map(|&(d, kk)| {
                let node = self.deferred[d as usize] as usize;
                (state.x[node], self.contact_force[d as usize][kk as usize])
            });
            self.measures.platen_moment[j] = seat.moment(state.platen_tilt[j], centre, pushes);
        }
        for (j, slots) in self.platen_slots.iter().enumerate() {
            let (mut f, mut count) = ([0.0; 3], 0);
            for &(d, kk) in slots {
                let r = self.contact_force[d as usize][kk as usize];
                if r != [0.0; 3] {
                    count += 1;
                    for c in 0..3 {
                        f[c] += r[c];
                    }
                }
            }
            self.measures.platen_force[j] = f;
            self.measures.platen_contacts[j] = count;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A strip 2 m wide (face y = 0, pushing towards −y): a node 0.3 m into it half a metre
    /// from its side is put back on the face, one 0.3 m in but 0.01 m from its side — a
    /// fragment that slid in under the strip — is put out through the side, by 0.01 m and not
    /// 0.3 m; a capped node is held at its cap's gap; the force is `m·(1 + c)·δ/Δt²`.
    #[test]
    fn nodes_leave_a_strip_by_the_nearer_side() {
        let view = ContactView {
            surface: Surface::Plane {
                point: [0.0; 3],
                normal: [0.0, -1.0, 0.0],
                strip: Some(([1.0, 0.0, 0.0], 1.0)),
            },
            offset: [0.0; 3],
            stick: false,
        };
        let k = Integrator {
            dt: 1e-3,
            a1: 1.0,
            a2: 1e-3,
            damping: 0.0,
        };
        let push = |p: [f64; 3], cap: f64| {
            let (mut x, mut v) = (p, [0.0; 3]);
            let r = contact(&view, cap, k, 0, 2.0, &mut x, &mut v, p);
            (x, r)
        };
        let (x, r) = push([0.5, 0.3, 0.0], 0.0);
        assert_eq!(x, [0.5, 0.0, 0.0]);
        assert!((r.unwrap()[1] / (2.0 * -0.3 / 1e-6) - 1.0).abs() < 1e-12);
        let (x, r) = push([0.99, 0.3, 0.0], 0.0);
        assert!((x[0] - 1.0).abs() < 1e-12 && x[1] == 0.3, "{x:?}");
        assert!(r.unwrap()[0] > 0.0);
        let (x, _) = push([0.5, -0.1, 0.0], 0.2);
        assert!((x[1] + 0.2).abs() < 1e-12, "{x:?}");
        assert!(push([0.5, -0.1, 0.0], 0.0).1.is_none());
        assert!(push([1.5, 0.3, 0.0], 0.0).1.is_none());
    }
}
