//! Bar events (theory.md §6): the states of a bar under the bilinear law (§4, Fig. 1c),
//! damage onset at `ε_p` and rupture at `ε_r`, and their collection after each step from the
//! tiles the sweep flagged.

use super::state::{bar_state, State};
use super::Solver;
use crate::geometry::lattice::BarType;
use crate::model::cut::TILE;
use crate::model::Model;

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

/// A bar event, with what `events.csv` says of its bar (so that the process that writes it
/// need not hold the bar: `crate::parallel::held`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarEvent {
    /// Time at which it was detected, s.
    pub time: f64,
    /// The bar, numbered among all bars.
    pub bar: u32,
    /// Damage onset or rupture.
    pub kind: EventKind,
    /// The bar's midpoint at rest (between its perturbed nodes), m.
    pub midpoint: [f64; 3],
    /// Its type.
    pub bar_type: BarType,
    /// Its critical strain `ε_p`.
    pub critical_strain: f64,
    /// The energy of the event, J: the elastic energy at `ε_p`, `½·E·A·ε_p²·ℓ0`, for damage
    /// onset; for rupture the energy under the bilinear law to `ε_r`, `½·E·A·ε_p·ε_r·ℓ0`
    /// (theory.md §4, Eq. 12).
    pub energy: f64,
}

impl BarEvent {
    /// The event `kind` of bar `b` (an index into the arrays of the bars `model` holds) at
    /// `time`.
    pub fn of(model: &Model, b: usize, kind: EventKind, time: f64) -> BarEvent {
        let [na, nc] = model.bar_nodes[b];
        let (pa, pc) = (model.x0[na as usize], model.x0[nc as usize]);
        let (ea, ep, er, l0) = (
            model.ea[b],
            model.critical_strain[b],
            model.limit_strain[b],
            model.l0[b],
        );
        let energy = match kind {
            EventKind::Damage => 0.5 * ea * ep * ep * l0,
            EventKind::Rupture => 0.5 * ea * ep * er * l0,
        };
        BarEvent {
            time,
            bar: (model.first_held_bar + b) as u32,
            kind,
            midpoint: std::array::from_fn(|i| 0.5 * (pa[i] + pc[i])),
            bar_type: model.bar_type(b),
            critical_strain: ep,
            energy,
        }
    }
}

impl Solver<'_> {
    pub(super) fn collect_events(&mut self, state: &mut State, events: &mut Vec<BarEvent>) {
        let m = self.model;
        let first = m.held_bars().start;
        for ch in &self.chunks[self.own.clone()] {
            let ch = ch.local(first);
            let tiles = (ch.b1 - ch.b0).div_ceil(TILE);
            for t in 0..tiles {
                let flag = &mut self.tile_flags[ch.tile0 + t];
                if *flag == 0 {
                    continue;
                }
                *flag = 0;
                let start = ch.b0 + t * TILE;
                let end = (start + TILE).min(ch.b1);
                for b in start..end {
                    let emax = state.max_strain[b];
                    let st =
                        (emax > m.critical_strain[b]) as u8 + (emax >= m.limit_strain[b]) as u8;
                    let old = state.bar_state[b];
                    if st > old {
                        if old == bar_state::INTACT {
                            events.push(BarEvent::of(m, b, EventKind::Damage, state.time));
                        }
                        if st == bar_state::BROKEN {
                            events.push(BarEvent::of(m, b, EventKind::Rupture, state.time));
                        }
                        state.bar_state[b] = st;
                    }
                }
            }
        }
    }
}
