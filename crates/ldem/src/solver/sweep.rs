//! The cache-blocked sweep over the bars of one chunk (forces of §4 summed into the nodes in a
//! fixed order) with the integration of the nodes it has passed (Eq. 3): the loop over a
//! chunk's bars in batches. The views it works through are `solver::view`'s.

use super::bar::bar_one;
use super::chunk::Chunk;
use super::integrate::integrate_to;
use super::simd;
use super::view::{ChunkSums, Cursor, Integrator, Shared};
use crate::model::cut::BATCH;
use crate::model::Model;

/// Sweeps one chunk: computes the force of its bars, sums them into their nodes and integrates
/// the nodes the sweep has passed every [`BATCH`] bars; returns its partial sums.
///
/// A node's force is summed in bar order: the bars whose second node it is go straight into
/// its ring slot; those whose first node it is (consecutive bars) into a running sum that is
/// added to the slot when the sweep moves on to the next node or at the end of a batch. Bars
/// go two at a time through SSE2 on x86-64 on the steps that do not measure energies, one at
/// a time otherwise ([`bar_one`]); both do the same IEEE operations in the same order, so
/// every force is bitwise the same on either path.
///
/// The contract of [`super::view`].
#[inline(always)]
pub(super) fn sweep_chunk<const MEASURE: bool>(
    m: &Model,
    k: Integrator,
    ch: &Chunk,
    sh: Shared,
) -> ChunkSums {
    let mut cur = Cursor {
        n1: ch.n1,
        node: ch.n0,
        fa: [0.0; 3],
        next: ch.n0,
        slot: ch.halo0,
        deferred: ch.deferred0,
        ring0: ch.ring0,
        mask: sh.ring_mask,
        sums: ChunkSums::default(),
    };
    let mut j = ch.b0;
    while j < ch.b1 {
        let end = (j + BATCH).min(ch.b1);
        if !MEASURE && m.stiffness_damping == 0.0 {
            j = simd::bar_pairs(ch, sh, &mut cur, j, end);
        }
        while j < end {
            bar_one::<MEASURE>(m, ch, sh, &mut cur, j);
            j += 1;
        }
        cur.flush(&sh);
        let a_next = if end < ch.b1 { sh.bar(end).0 } else { ch.n1 };
        integrate_to::<MEASURE>(k, sh, &mut cur, a_next);
    }
    integrate_to::<MEASURE>(k, sh, &mut cur, ch.n1);
    cur.sums
}
