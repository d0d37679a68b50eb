//! What the ranks of a run over several processes exchange (docs/performance.md, "Several
//! processes"); nothing on one process. No equation of the paper: it keeps every sum of the
//! step in the order of one process, so that any number of ranks gives bitwise its results.
//!
//! Rank `r` sweeps its own chunks ([`crate::parallel::ranks::owned_chunks`]) and integrates their nodes,
//! the deferred ones too. A halo bar reaches into the next chunk only, so a rank's sweep reads
//! positions of its own nodes and of the first nodes of the next rank, and writes halo slots
//! for them. Every step:
//! 1. after the sweep, rank `r` sends rank `r + 1` the halo slots of its last chunk
//!    ([`Solver::send_halo_up`]), which the deferred pass of `r + 1` adds to its nodes;
//! 2. after the deferred pass, rank `r + 1` sends rank `r` the positions and velocities of
//!    those nodes, which `r`'s next sweep reads; and every rank sends every other its chunks'
//!    partial sums, the bar events of its tiles and what the passes after the sweep read of its
//!    *shared* nodes (prescribed, loaded, sensor, gauge and platen nodes: position, velocity,
//!    bar force and contact forces), so that those passes run alike on every rank
//!    ([`Solver::exchange`]).
//!
//! The bytes a rank sends per step are thus those of the bars across one plane of the cut
//! plus its shared surface nodes, not of its volume. No rank reads a free node of another
//! beyond the next rank's nodes its sweep reads: the contact's scan of the due blocks
//! (`solver::refresh`) is made by each rank on its own nodes, and what the scans found goes to
//! every rank ([`Solver::gather_block_scans`]); a snapshot's arrays of the state are computed by
//! each rank for its own nodes and bars and handed to rank 0's writer in rank order
//! ([`Solver::gather_snapshot_array`]). At a history row, the
//! health checks' look at every node is a scan of each rank's own nodes that rank 0 merges
//! ([`Solver::scan_nodes`]).

use super::contact::NO_PLATEN;
use super::events::{BarEvent, EventKind};
use super::refresh::{merged, BlockScan};
use super::state::State;
use super::Solver;
use crate::error::ModelError;
use crate::geometry::lattice::BarType;
use crate::solver::node_scan::NodeScan;
use crate::solver::snapshot_arrays::SnapshotArray;
use std::ops::Range;

/// Numbers a bar event takes in the all-gather: time, bar, kind, type, midpoint, `ε_p`, energy.
const EVENT_WORDS: usize = 9;

impl Solver<'_> {
    /// The chunks of rank `r`.
    fn chunks_of(&self, r: usize) -> Range<usize> {
        match &self.ranks {
            Some(t) => crate::parallel::ranks::owned_chunks(r, t.size(), self.chunks.len()),
            None => 0..self.chunks.len(),
        }
    }

    /// The nodes, bars, deferred slots and halo slots of the chunks `c`.
    fn extent(&self, c: Range<usize>) -> [Range<usize>; 4] {
        if c.is_empty() {
            return [0..0, 0..0, 0..0, 0..0];
        }
        let (first, last) = (&self.chunks[c.start], &self.chunks[c.end - 1]);
        [
            first.n0..last.n1,
            first.b0..last.b1,
            first.deferred0..last.deferred1,
            first.halo0..last.halo1,
        ]
    }

    /// Step 1 of the module: sends the next rank the halo slots of this rank's last chunk and
    /// takes the previous rank's.
    pub(super) fn send_halo_up(&mut self) {
        let Some(ranks) = self.ranks.clone() else {
            return;
        };
        let mut mine = std::mem::take(&mut self.pack);
        let mut got = std::mem::take(&mut self.unpack);
        mine.clear();
        mine.extend(self.halo[self.neighbours.up_slots.clone()].iter().flatten());
        self.sent = [8 * mine.len(), 0];
        ranks.shift_up(&mine, &mut got);
        let below = self.neighbours.below_slots.clone();
        for (f, v) in self.halo[below].iter_mut().zip(got.chunks_exact(3)) {
            *f = [v[0], v[1], v[2]];
        }
        self.pack = mine;
        self.unpack = got;
    }

    /// Step 2 of the module: sends the previous rank the nodes its sweep reads, takes the next
    /// rank's, then gives every rank every rank's part of the step. After it, `events[first..]`
    /// holds the step's events of every rank in tile order, and the chunk sums, deferred sums
    /// and the shared nodes are those of one process.
    pub(super) fn exchange(&mut self, state: &mut State, events: &mut Vec<BarEvent>, first: usize) {
        let Some(ranks) = self.ranks.clone() else {
            return;
        };
        let mut mine = std::mem::take(&mut self.pack);
        let mut all = std::mem::take(&mut self.unpack);
        mine.clear();
        for &n in &self.neighbours.down_nodes {
            mine.extend(state.x[n as usize].iter().chain(&state.v[n as usize]));
        }
        self.sent[0] += 8 * mine.len();
        ranks.shift_down(&mine, &mut all);
        for (&n, v) in self.neighbours.above_nodes.iter().zip(all.chunks_exact(6)) {
            state.x[n as usize] = [v[0], v[1], v[2]];
            state.v[n as usize] = [v[3], v[4], v[5]];
        }
        mine.clear();
        self.pack_step(state, &events[first..], &mut mine);
        self.sent[1] = 8 * mine.len();
        ranks.all_gather(&mine, &mut all);
        events.truncate(first);
        let mut k = 0;
        for r in 0..ranks.size() {
            k = self.unpack_step(state, r, &all, k, events);
        }
        self.pack = mine;
        self.unpack = all;
    }

    /// This rank's part of step 2's all-gather: its events, chunk and deferred sums, and its
    /// shared nodes' data.
    fn pack_step(&self, state: &State, events: &[BarEvent], mine: &mut Vec<f64>) {
        mine.push(events.len() as f64);
        for e in events {
            let kind = (e.kind == EventKind::Rupture) as u8 as f64;
            let diagonal = (e.bar_type == BarType::Diagonal) as u8 as f64;
            mine.extend([e.time, e.bar as f64, kind, diagonal]);
            mine.extend(e.midpoint);
            mine.extend([e.critical_strain, e.energy]);
        }
        let own = self.own.clone();
        for (s, d) in self.chunk_sums[own.clone()]
            .iter()
            .zip(&self.deferred_sums[own.clone()])
        {
            mine.extend([s.damping, s.kinetic, s.elastic, s.damage, d[0], d[1], d[2]]);
        }
        for &d in &self.neighbours.shared[self.shared_of(own)] {
            let (d, n) = (d as usize, self.deferred[d as usize] as usize);
            mine.extend(state.x[n].iter().chain(&state.v[n]));
            mine.extend(&self.deferred_force[d]);
            for (f, &p) in self.contact_force[d].iter().zip(&self.slot_platen[d]) {
                if p != NO_PLATEN {
                    mine.extend(f);
                }
            }
        }
    }

    /// Takes rank `r`'s part of step 2's all-gather from `all[k..]`; returns where the next
    /// rank's begins.
    fn unpack_step(
        &mut self,
        state: &mut State,
        r: usize,
        all: &[f64],
        mut k: usize,
        events: &mut Vec<BarEvent>,
    ) -> usize {
        let n = all[k] as usize;
        k += 1;
        for e in all[k..k + EVENT_WORDS * n].chunks_exact(EVENT_WORDS) {
            let kind = if e[2] == 0.0 {
                EventKind::Damage
            } else {
                EventKind::Rupture
            };
            events.push(BarEvent {
                time: e[0],
                bar: e[1] as u32,
                kind,
                bar_type: if e[3] == 0.0 {
                    BarType::Normal
                } else {
                    BarType::Diagonal
                },
                midpoint: [e[4], e[5], e[6]],
                critical_strain: e[7],
                energy: e[8],
            });
        }
        k += EVENT_WORDS * n;
        let c = self.chunks_of(r);
        let sums = self.chunk_sums[c.clone()].iter_mut();
        for ((s, d), v) in sums
            .zip(&mut self.deferred_sums[c.clone()])
            .zip(all[k..].chunks_exact(7))
        {
            [s.damping, s.kinetic, s.elastic, s.damage] = [v[0], v[1], v[2], v[3]];
            *d = [v[4], v[5], v[6]];
            k += 7;
        }
        let shared = self.shared_of(c);
        for i in shared {
            let d = self.neighbours.shared[i] as usize;
            let n = self.deferred[d] as usize;
            let v = &all[k..k + 9];
            state.x[n] = [v[0], v[1], v[2]];
            state.v[n] = [v[3], v[4], v[5]];
            self.deferred_force[d] = [v[6], v[7], v[8]];
            k += 9;
            for (f, &p) in self.contact_force[d].iter_mut().zip(&self.slot_platen[d]) {
                if p != NO_PLATEN {
                    *f = [all[k], all[k + 1], all[k + 2]];
                    k += 3;
                }
            }
        }
        k
    }

    /// The indices into the shared nodes of those of the chunks `c`.
    fn shared_of(&self, c: Range<usize>) -> Range<usize> {
        let [_, _, d, _] = self.extent(c);
        let s = &self.neighbours.shared;
        s.partition_point(|&x| (x as usize) < d.start)..s.partition_point(|&x| (x as usize) < d.end)
    }

    /// Every rank's scans of the due blocks' nodes it integrates (`mine`, in block order) to
    /// every rank, merged into one scan a block as one process makes it: the ranks' nodes
    /// follow each other in rank order, so a block split between ranks comes in node order.
    /// Only what the scans found moves (4 numbers a block's part, 2 more a node taken on and 3
    /// for one found inside), never a position. On one process, `mine`.
    pub(super) fn gather_block_scans(&mut self, mine: Vec<BlockScan>) -> Vec<BlockScan> {
        let Some(ranks) = self.ranks.clone() else {
            return mine;
        };
        let mut words = std::mem::take(&mut self.pack);
        let mut all = std::mem::take(&mut self.unpack);
        words.clear();
        for scan in &mine {
            scan.to_words(&mut words);
        }
        ranks.all_gather(&words, &mut all);
        let scans = merged(BlockScan::all_from_words(&all));
        self.pack = words;
        self.unpack = all;
        scans
    }

    /// Whether the run is spread over several ranks (this is one of them).
    pub fn spread_over_ranks(&self) -> bool {
        self.ranks.is_some()
    }

    /// The snapshot array `array` of every rank to rank 0, for its writer: each rank computes
    /// the values of its own nodes or bars, and rank 0's `take` gets them in rank order, a
    /// block at a time (its own first; on the other ranks `take` is not called; on one process
    /// it gets the whole array). Every rank calls it for the same arrays in the same order.
    pub fn gather_snapshot_array(
        &mut self,
        state: &State,
        array: SnapshotArray,
        take: &mut dyn FnMut(&[f64]),
    ) {
        let mut mine = std::mem::take(&mut self.pack);
        mine.clear();
        let own = [self.owned_nodes(), self.model.local_bars(self.owned_bars())];
        array.fill(self.model, state, own, &mut mine);
        match self.ranks.clone() {
            Some(ranks) => ranks.gather_blocks(&mine, &mut |_, block| take(block)),
            None => take(&mine),
        }
        self.pack = mine;
    }

    /// The damaged (not broken) and the broken bars of the whole model, on every rank: each
    /// rank counts its own bars, and the counts are summed over the ranks (`ldem bench`).
    pub fn bar_counts(&mut self, state: &State) -> (usize, usize) {
        let mine = state.bar_counts_in(self.model.local_bars(self.owned_bars()));
        let Some(ranks) = self.ranks.clone() else {
            return mine;
        };
        let mut all = Vec::new();
        ranks.all_gather(&[mine.0 as f64, mine.1 as f64], &mut all);
        let sum = |k: usize| all.iter().skip(k).step_by(2).sum::<f64>() as usize;
        (sum(0), sum(1))
    }

    /// The row checks' scan of every node ([`NodeScan`]) on rank 0, for its health checks: each
    /// rank scans the nodes it integrates, and rank 0 merges the scans in rank order, which is
    /// node order: `7 + 3·platens` numbers a rank instead of its part of the state. `None` on
    /// the other ranks. Every rank calls it at the same step.
    pub fn scan_nodes(&mut self, state: &State) -> Option<NodeScan> {
        let mine = NodeScan::of(self.model, state, self.owned_nodes());
        let Some(ranks) = self.ranks.clone() else {
            return Some(mine);
        };
        let mut words = std::mem::take(&mut self.pack);
        let mut all = std::mem::take(&mut self.unpack);
        words.clear();
        mine.to_words(&mut words);
        ranks.gather(&words, &mut all);
        let platens = self.model.platens.len();
        let scan = (ranks.rank() == 0).then(|| {
            all.chunks(NodeScan::words(platens))
                .map(|w| NodeScan::from_words(w, platens))
                .reduce(NodeScan::then)
                .expect("one scan a rank")
        });
        self.pack = words;
        self.unpack = all;
        scan
    }

    /// The nodes this rank integrates in its sweep (all of them on one process), increasing.
    pub fn owned_nodes(&self) -> Range<usize> {
        let [n, ..] = self.extent(self.own.clone());
        n
    }

    /// The bars of this rank's chunks (all of them on one process), increasing, numbered among
    /// all bars (their indices into the arrays of the bars held: [`crate::model::Model::local_bars`]).
    pub fn owned_bars(&self) -> Range<usize> {
        let [_, b, ..] = self.extent(self.own.clone());
        b
    }

    /// This rank and the number of ranks (0 and 1 on one process).
    pub fn rank_of(&self) -> [usize; 2] {
        self.ranks.as_ref().map_or([0, 1], |r| [r.rank(), r.size()])
    }

    /// Every rank says how its part went (`None`: done; `Some(code)`: failed, with the
    /// operating system's error code, or 0); returns the first rank that failed with its code
    /// (`None`: every rank is done). Every rank calls it at the same step.
    pub fn first_failure(&mut self, failure: Option<i32>) -> Option<(usize, i32)> {
        let Some(ranks) = self.ranks.clone() else {
            return failure.map(|code| (0, code));
        };
        let mut all = std::mem::take(&mut self.unpack);
        ranks.all_gather(&[failure.map_or(-1.0, |code| code.max(0) as f64)], &mut all);
        let first = all
            .iter()
            .position(|&w| w >= 0.0)
            .map(|k| (k, all[k] as i32));
        self.unpack = all;
        first
    }

    /// Bytes this rank sent in the last step: to the ranks beside it (the halo slots up, the
    /// nodes they read down), and its piece of the all-gather that every rank receives.
    pub fn bytes_sent(&self) -> [usize; 2] {
        self.sent
    }

    /// Whether this layout's sweep can be spread over `size` ranks: a chunk for each at
    /// least, and halo bars that reach into the next chunk only (the exchange of the module).
    pub fn check_ranks(&self, size: usize) -> Result<(), ModelError> {
        self.model.cut.check_ranks(size)
    }
}
