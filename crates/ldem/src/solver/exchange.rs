//! What the ranks of a run over several processes exchange (docs/performance.md, "Several
//! processes"); nothing on one process. No equation of the paper: it keeps every sum of the
//! step in the order of one process, so that any number of ranks gives bitwise its results.
//!
//! Rank `r` sweeps its own chunks ([`crate::ranks::owned_chunks`]) and integrates their nodes
//! but the deferred ones. Every step, each rank sends every other its chunks' partial sums, the
//! bar events of its tiles, the in-chunk forces of its deferred nodes and its halo slots; then
//! every rank runs the same deferred pass over all the deferred nodes (the prescribed, loaded,
//! sensor, gauge and platen nodes and the upper nodes of halo bars), whose positions are thus
//! the same on every rank. The sweep of a chunk reads only its own nodes and the upper nodes
//! of its halo bars (deferred), so a rank never needs another's free nodes, but for the
//! contact's scan of a block (`solver::refresh`: the positions of the due blocks go to every
//! rank first) and for rank 0's output (`Solver::gather_state`: at history rows, snapshots,
//! checkpoints and the end of the run).

use super::{BarEvent, EventKind, Solver, State};
use std::ops::Range;

impl Solver<'_> {
    /// The chunks of rank `r`.
    fn chunks_of(&self, r: usize) -> Range<usize> {
        match &self.ranks {
            Some(t) => crate::ranks::owned_chunks(r, t.size(), self.chunks.len()),
            None => 0..self.chunks.len(),
        }
    }

    /// The nodes, bars, deferred slots and halo slots of the chunks `c`.
    fn extent(&self, c: Range<usize>) -> [Range<usize>; 4] {
        if c.is_empty() {
            return [0..0, 0..0, 0..0, 0..0];
        }
        let (first, last) = (&self.chunks[c.start], &self.chunks[c.end - 1]);
        let next = self.chunks.get(c.end);
        [
            first.n0..last.n1,
            first.b0..last.b1,
            first.deferred0..next.map_or(self.deferred.len(), |n| n.deferred0),
            first.halo0..next.map_or(self.halo.len(), |n| n.halo0),
        ]
    }

    /// Sends this rank's part of the step (see the module) and takes every rank's: after it,
    /// `events[first..]` holds the step's events of every rank in tile order, and the chunk
    /// sums, deferred forces and halo slots are those of one process.
    pub(super) fn exchange(&mut self, events: &mut Vec<BarEvent>, first: usize) {
        let Some(ranks) = self.ranks.clone() else {
            return;
        };
        let mut mine = std::mem::take(&mut self.pack);
        let mut all = std::mem::take(&mut self.unpack);
        mine.clear();
        mine.push((events.len() - first) as f64);
        for e in &events[first..] {
            let kind = (e.kind == EventKind::Rupture) as u8 as f64;
            mine.extend([e.time, e.bar as f64, kind]);
        }
        let [_, _, d, h] = self.extent(self.own.clone());
        for s in &self.chunk_sums[self.own.clone()] {
            mine.extend([s.damping, s.kinetic, s.elastic, s.damage]);
        }
        mine.extend(self.deferred_force[d].iter().flatten());
        mine.extend(self.halo[h].iter().flatten());
        ranks.all_gather(&mine, &mut all);
        events.truncate(first);
        let mut k = 0;
        for r in 0..ranks.size() {
            let n = all[k] as usize;
            k += 1;
            for e in all[k..k + 3 * n].chunks_exact(3) {
                events.push(BarEvent {
                    time: e[0],
                    bar: e[1] as u32,
                    kind: if e[2] == 0.0 {
                        EventKind::Damage
                    } else {
                        EventKind::Rupture
                    },
                });
            }
            k += 3 * n;
            let c = self.chunks_of(r);
            let [_, _, d, h] = self.extent(c.clone());
            for (s, v) in self.chunk_sums[c].iter_mut().zip(all[k..].chunks_exact(4)) {
                [s.damping, s.kinetic, s.elastic, s.damage] = [v[0], v[1], v[2], v[3]];
                k += 4;
            }
            for (f, v) in self.deferred_force[d]
                .iter_mut()
                .zip(all[k..].chunks_exact(3))
            {
                *f = [v[0], v[1], v[2]];
                k += 3;
            }
            for (f, v) in self.halo[h].iter_mut().zip(all[k..].chunks_exact(3)) {
                *f = [v[0], v[1], v[2]];
                k += 3;
            }
        }
        self.pack = mine;
        self.unpack = all;
    }

    /// Gives every rank the positions of the nodes of the blocks `due` (each rank sends those
    /// of its own nodes), before the contact scans them.
    pub(super) fn share_blocks(&mut self, state: &mut State, due: &[Range<usize>]) {
        let Some(ranks) = self.ranks.clone() else {
            return;
        };
        let clip = |a: &Range<usize>, b: &Range<usize>| {
            let start = a.start.max(b.start);
            start..a.end.min(b.end).max(start)
        };
        let mut mine = std::mem::take(&mut self.pack);
        let mut all = std::mem::take(&mut self.unpack);
        mine.clear();
        let [nodes, ..] = self.extent(self.own.clone());
        for b in due {
            mine.extend(state.x[clip(b, &nodes)].iter().flatten());
        }
        ranks.all_gather(&mine, &mut all);
        let mut k = 0;
        for r in 0..ranks.size() {
            let [nodes, ..] = self.extent(self.chunks_of(r));
            for b in due {
                for x in &mut state.x[clip(b, &nodes)] {
                    *x = [all[k], all[k + 1], all[k + 2]];
                    k += 3;
                }
            }
        }
        self.pack = mine;
        self.unpack = all;
    }

    /// Gathers the whole state on rank 0 (each rank sends the positions and velocities of its
    /// nodes and the history and state of its bars), for rank 0's output; nothing on one
    /// process. Every rank calls it at the same step.
    pub fn gather_state(&mut self, state: &mut State) {
        let Some(ranks) = self.ranks.clone() else {
            return;
        };
        let mut mine = std::mem::take(&mut self.pack);
        let mut all = std::mem::take(&mut self.unpack);
        mine.clear();
        let [n, b, ..] = self.extent(self.own.clone());
        mine.extend(state.x[n.clone()].iter().flatten());
        mine.extend(state.v[n].iter().flatten());
        mine.extend(&state.max_strain[b.clone()]);
        mine.extend(state.bar_state[b].iter().map(|&s| s as f64));
        ranks.gather(&mine, &mut all);
        if ranks.rank() == 0 {
            let mut k = 0;
            for r in 0..ranks.size() {
                let [n, b, ..] = self.extent(self.chunks_of(r));
                for x in state.x[n.clone()].iter_mut().chain(&mut state.v[n]) {
                    *x = [all[k], all[k + 1], all[k + 2]];
                    k += 3;
                }
                let nb = b.len();
                state.max_strain[b.clone()].copy_from_slice(&all[k..k + nb]);
                k += nb;
                for (s, v) in state.bar_state[b].iter_mut().zip(&all[k..k + nb]) {
                    *s = *v as u8;
                }
                k += nb;
            }
        }
        self.pack = mine;
        self.unpack = all;
    }

    /// The nodes this rank integrates in its sweep (all of them on one process), increasing.
    pub fn owned_nodes(&self) -> Range<usize> {
        let [n, ..] = self.extent(self.own.clone());
        n
    }

    /// Bytes this rank sent in its last exchange (the step's, unless a gather came after it).
    pub fn bytes_sent_per_step(&self) -> usize {
        if self.ranks.is_some() {
            8 * self.pack.len()
        } else {
            0
        }
    }

    /// Whether this is rank 0 (or the only process): the rank that writes the run folder.
    pub fn is_root(&self) -> bool {
        self.ranks.as_ref().is_none_or(|r| r.rank() == 0)
    }
}
