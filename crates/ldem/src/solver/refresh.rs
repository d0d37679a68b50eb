//! The refresh of the platens' contact (theory.md §6, "Loading through contact"): which nodes
//! each platen looks at. A platen's candidates at rest are the nodes it faces within its reach
//! and those within a skin `s` = [`SKIN_MODULES`]`·L` of its edges (`crate::platen`). A node
//! and a platen close at most `2·v_max·Δt` a step, `v_max` the run's speed limit
//! (`Model::speed_limit`: the health check stops a run whose platen or node outruns it, and
//! a node found inside a platen by a scan), so a node at a
//! clearance `c` ([`Surface::clearance`]) cannot come within `L` of the platen for
//! `(c − L)/(2·v_max·Δt)` steps. The nodes are scanned in blocks of [`SCAN_BLOCK`]: a block's
//! scan takes on every node within the skin of a platen (bare, without a cap) and sets when the
//! block is next due from its nearest other node, so blocks far from every platen are scanned
//! seldom and those beside one every [`scan_interval`] steps; when a scan takes on a node, the
//! step's layout is built anew (about the cost of one step). No node reaches a platen unseen:
//! the Verlet skin of particle codes. The blocks' due steps and the added nodes are part of the
//! state (and of a checkpoint), so a resumed run takes on the same nodes at the same steps.

use super::{Solver, State};
use crate::model::Model;
use crate::platen::{Surface, SKIN_MODULES};
use rayon::prelude::*;

/// Nodes per block of a scan: each block keeps the step at which it must next be scanned.
pub const SCAN_BLOCK: usize = 1024;

/// How far a node and a platen, each at most at the run's speed limit, close in one step:
/// `2·v_max·Δt`, m.
fn closing_per_step(model: &Model) -> f64 {
    2.0 * model.speed_limit() * model.time_step
}

/// Steps a node at clearance `c` from every platen takes at the least to come within `l` (the
/// module length) of one, closing `closing` m a step. At least one.
fn steps_to_close(c: f64, l: f64, closing: f64) -> u64 {
    ((c - l) / closing).floor().clamp(1.0, 1e15) as u64
}

/// The steps between two scans of a block whose nearest node lies just outside the skin.
pub fn scan_interval(model: &Model) -> u64 {
    let l = model.lattice.module_length;
    steps_to_close(SKIN_MODULES * l, l, closing_per_step(model))
}

/// What the scan of one block found: the block, the step it is next due, its nodes within the
/// skin of a platen that are not yet its candidates as `(platen, node)`, and the first of them
/// already inside a platen, with its depth (m).
struct BlockScan {
    block: usize,
    due: u64,
    near: Vec<(usize, u32)>,
    inside: Option<(usize, u32, f64)>,
}

impl Solver<'_> {
    /// Scans the blocks of nodes that are due: adds to each platen's candidates the nodes
    /// within its skin, sets when each block is next due from its nearest other node, and,
    /// when any node was added, builds the step's layout anew (keeping what the last step
    /// measured). A node found already inside a platen (it outran the speed limit between
    /// two history rows, where the limit is checked) is left in `measures.contact_entered` for
    /// the run's health check.
    pub(super) fn refresh_contact(&mut self, state: &mut State) {
        self.measures.contact_entered = None;
        let step = state.step;
        if self.model.platens.is_empty() || !state.contact_due.iter().any(|&d| d <= step) {
            return;
        }
        if self.ranks.is_some() {
            let nn = state.x.len();
            let due: Vec<std::ops::Range<usize>> = (state.contact_due.iter().enumerate())
                .filter(|&(_, &d)| d <= step)
                .map(|(b, _)| b * SCAN_BLOCK..((b + 1) * SCAN_BLOCK).min(nn))
                .collect();
            self.share_blocks(state, &due);
        }
        let mut added = false;
        for scan in self.scan_due_blocks(state) {
            state.contact_due[scan.block] = scan.due;
            for (j, n) in scan.near {
                state.platen_added[j].push(n);
                added = true;
            }
            if self.measures.contact_entered.is_none() {
                self.measures.contact_entered = scan.inside;
            }
        }
        if added {
            state
                .platen_added
                .iter_mut()
                .for_each(|a| a.sort_unstable());
            let measures = std::mem::take(&mut self.measures);
            *self = Solver::on_ranks(self.model, &state.platen_added, self.ranks.clone());
            self.measures = measures;
        }
    }

    /// The scan of every due block (see [`BlockScan`]), the platens at their place at `t_n`.
    fn scan_due_blocks(&self, state: &State) -> Vec<BlockScan> {
        let m = self.model;
        let views: Vec<(Surface, [f64; 3])> = m
            .platens
            .iter()
            .enumerate()
            .map(|(j, p)| p.placed(state.platen_u[j], state.platen_tilt[j]))
            .collect();
        let l = m.lattice.module_length;
        let (skin, tol, closing) = (SKIN_MODULES * l, 1e-6 * l, closing_per_step(m));
        let step = state.step;
        state
            .x
            .par_chunks(SCAN_BLOCK)
            .enumerate()
            .filter(|&(b, _)| state.contact_due[b] <= step)
            .map(|(block, xs)| {
                let mut nearest = f64::INFINITY;
                let (mut near, mut inside) = (Vec::new(), None);
                for (i, &x) in xs.iter().enumerate() {
                    let n = (block * SCAN_BLOCK + i) as u32;
                    for (j, (s, o)) in views.iter().enumerate() {
                        if !s.within(x, *o, skin) {
                            nearest = nearest.min(s.clearance(x, *o).max(skin));
                        } else if self.platen_nodes[j].binary_search(&n).is_err() {
                            near.push((j, n));
                            let g = s.gap(x, *o);
                            if g < -tol && inside.is_none() {
                                inside = Some((j, n, -g));
                            }
                        }
                    }
                }
                let due = step + steps_to_close(nearest, l, closing);
                BlockScan {
                    block,
                    due,
                    near,
                    inside,
                }
            })
            .collect()
    }
}
