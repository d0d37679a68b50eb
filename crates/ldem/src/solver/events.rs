//! Bar events (theory.md §6): the states of a bar under the bilinear law (§4, Fig. 1c),
//! damage onset at `ε_p` and rupture at `ε_r`, and their collection after each step from the
//! tiles the sweep flagged.

use super::{Solver, State, TILE};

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

impl Solver<'_> {
    pub(super) fn collect_events(&mut self, state: &mut State, events: &mut Vec<BarEvent>) {
        let m = self.model;
        for ch in &self.chunks[self.own.clone()] {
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
    }
}
