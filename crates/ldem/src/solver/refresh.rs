//! The refresh of the platens' contact (theory.md §6, "Loading through contact"): which nodes
//! each platen looks at. A platen's candidates at rest are the nodes it faces within its reach
//! and those within a skin `s` = [`SKIN_MODULES`]`·L` of its edges (`crate::loading::platen`). A node
//! and a platen close at most `2·v_max·Δt` a step, `v_max` the run's speed limit
//! (`Model::speed_limit`: the health check stops a run whose platen or node outruns it, and
//! a node found inside a platen by a scan), so a node at a
//! clearance `c` ([`Surface::clearance`]) cannot come within `L` of the platen for
//! `(c − L)/(2·v_max·Δt)` steps. The nodes are scanned in blocks of [`SCAN_BLOCK`](crate::model::scan::SCAN_BLOCK): a block's
//! scan takes on every node within the skin of a platen (bare, without a cap) and sets when the
//! block is next due from its nearest other node, so blocks far from every platen are scanned
//! seldom and those beside one every [`crate::model::scan::scan_interval`] steps; when a scan takes on a node, the
//! step's layout is built anew (about the cost of one step). No node reaches a platen unseen:
//! the Verlet skin of particle codes. The blocks' due steps and the added nodes are part of the
//! state (and of a checkpoint), so a resumed run takes on the same nodes at the same steps.

use super::state::State;
use super::Solver;
use crate::loading::platen::SKIN_MODULES;
use crate::loading::surface::Surface;
use crate::model::scan::{closing_per_step, steps_to_close, SCAN_BLOCK};
use rayon::prelude::*;

/// What the scan of one block, or of the part of it a rank integrates, found: the block, the
/// clearance of its nearest node outside every platen's skin (m; the skin at the least,
/// infinite when it has none), its nodes within the skin of a platen that are not yet its
/// candidates as `(platen, node)`, and the first of them already inside a platen, with its
/// depth (m).
#[derive(Debug, PartialEq)]
pub(super) struct BlockScan {
    block: usize,
    nearest: f64,
    near: Vec<(usize, u32)>,
    inside: Option<(usize, u32, f64)>,
}

impl BlockScan {
    /// The scan of a block made of this part and the `later` one (its next nodes): what one
    /// scan of both in node order finds (the nearest clearance is a minimum, which no order
    /// changes).
    fn then(mut self, later: BlockScan) -> BlockScan {
        self.nearest = self.nearest.min(later.nearest);
        self.near.extend(later.near);
        self.inside = self.inside.or(later.inside);
        self
    }

    /// Appends the scan as numbers (exact: blocks, platens and nodes are below 2⁵³).
    pub(super) fn to_words(&self, words: &mut Vec<f64>) {
        words.extend([self.block as f64, self.nearest, self.near.len() as f64]);
        for &(j, n) in &self.near {
            words.extend([j as f64, n as f64]);
        }
        match self.inside {
            Some((j, n, depth)) => words.extend([1.0, j as f64, n as f64, depth]),
            None => words.push(0.0),
        }
    }

    /// The scans written by [`BlockScan::to_words`] one after the other in `words`.
    pub(super) fn all_from_words(words: &[f64]) -> Vec<BlockScan> {
        let (mut scans, mut k) = (Vec::new(), 0);
        while k < words.len() {
            let count = words[k + 2] as usize;
            let near = (0..count)
                .map(|i| (words[k + 3 + 2 * i] as usize, words[k + 4 + 2 * i] as u32))
                .collect();
            let (block, nearest) = (words[k] as usize, words[k + 1]);
            k += 3 + 2 * count;
            let inside = (words[k] != 0.0)
                .then(|| (words[k + 1] as usize, words[k + 2] as u32, words[k + 3]));
            k += if inside.is_some() { 4 } else { 1 };
            scans.push(BlockScan {
                block,
                nearest,
                near,
                inside,
            });
        }
        scans
    }
}

/// The scans of parts of blocks, in node order (the parts of a block next to each other), as
/// one scan a block.
pub(super) fn merged(parts: Vec<BlockScan>) -> Vec<BlockScan> {
    let mut scans: Vec<BlockScan> = Vec::with_capacity(parts.len());
    for part in parts {
        match scans.pop() {
            Some(last) if last.block == part.block => scans.push(last.then(part)),
            Some(last) => scans.extend([last, part]),
            None => scans.push(part),
        }
    }
    scans
}

impl Solver<'_> {
    /// Scans the blocks of nodes that are due: adds to each platen's candidates the nodes
    /// within its skin, sets when each block is next due from its nearest other node, and,
    /// when any node was added, builds the step's layout anew (keeping what the last step
    /// measured). A node found already inside a platen (it outran the speed limit between
    /// two history rows, where the limit is checked) is left in `measures.contact_entered` for
    /// the run's health check. On ranks, each scans the nodes it integrates and every rank
    /// merges every rank's scans ([`Solver::gather_block_scans`]), so that all take on the
    /// same nodes at the same step, as one process does.
    pub(super) fn refresh_contact(&mut self, state: &mut State) {
        self.measures.contact_entered = None;
        let step = state.step;
        if self.model.platens.is_empty() || !state.contact_due.iter().any(|&d| d <= step) {
            return;
        }
        let mine = self.scan_due_blocks(state, self.owned_nodes());
        let scans = self.gather_block_scans(mine);
        let (l, closing) = (
            self.model.lattice.module_length,
            closing_per_step(self.model),
        );
        let mut added = false;
        for scan in scans {
            state.contact_due[scan.block] = step + steps_to_close(scan.nearest, l, closing);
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

    /// The scan of the nodes `nodes` of every due block (see [`BlockScan`]), a scan a block
    /// in block order, the platens at their place at `t_n`.
    fn scan_due_blocks(&self, state: &State, nodes: std::ops::Range<usize>) -> Vec<BlockScan> {
        let m = self.model;
        let views: Vec<(Surface, [f64; 3])> = m
            .platens
            .iter()
            .enumerate()
            .map(|(j, p)| p.placed(state.platen_u[j], state.platen_tilt[j]))
            .collect();
        let l = m.lattice.module_length;
        let (skin, tol) = (SKIN_MODULES * l, 1e-6 * l);
        let step = state.step;
        let blocks = nodes.start / SCAN_BLOCK..nodes.end.div_ceil(SCAN_BLOCK);
        blocks
            .into_par_iter()
            .filter(|&b| state.contact_due[b] <= step)
            .map(|block| {
                let start = (block * SCAN_BLOCK).max(nodes.start);
                let end = ((block + 1) * SCAN_BLOCK).min(nodes.end);
                let mut nearest = f64::INFINITY;
                let (mut near, mut inside) = (Vec::new(), None);
                for (i, &x) in state.x[start..end].iter().enumerate() {
                    let n = (start + i) as u32;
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
                BlockScan {
                    block,
                    nearest,
                    near,
                    inside,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::Deck;
    use crate::model::Model;

    /// A block split between ranks scans as one: the press of tests/platens.rs with every node
    /// lifted `SKIN_MODULES + 2` modules into its platen (so that the scan takes nodes on and
    /// finds some inside), its first block cut at node 500 (1 069 nodes: a block of 1 024 and
    /// one of 45). The parts, written to numbers and read back as a rank's all-gather delivers
    /// them, merge into the scan of the whole blocks exactly: same nodes in the same order,
    /// same first node inside with its depth, same nearest clearance.
    #[test]
    fn the_parts_of_a_block_scanned_apart_merge_into_the_scan_of_the_whole() {
        let text = include_str!("../../tests/decks/platen_press.toml");
        let model = Model::build(&Deck::parse(text, &[]).unwrap()).unwrap();
        let solver = Solver::new(&model);
        let mut state = State::new(&model);
        let lift = (SKIN_MODULES + 2.0) * model.lattice.module_length;
        state.x.iter_mut().for_each(|x| x[2] += lift);
        let nodes = model.nodes();
        assert_eq!(nodes, 1069, "the lattice of the deck");
        let whole = solver.scan_due_blocks(&state, 0..nodes);
        assert_eq!(whole.len(), 2, "both blocks are due at the first step");
        assert!(whole[0].near.len() > 10, "the scan takes nodes on");
        assert!(
            whole[0].inside.is_some(),
            "and finds nodes inside the platen"
        );
        let mut words = Vec::new();
        for scan in solver
            .scan_due_blocks(&state, 0..500)
            .iter()
            .chain(&solver.scan_due_blocks(&state, 500..nodes))
        {
            scan.to_words(&mut words);
        }
        assert_eq!(merged(BlockScan::all_from_words(&words)), whole);
    }
}
