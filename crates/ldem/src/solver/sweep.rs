//! The cache-blocked parallel sweep over the bars (forces of §4 summed into the nodes in a
//! fixed order) with the integration of the nodes it has passed (Eq. 3): the views of the
//! shared arrays, the cursor of a chunk, and the loop over a chunk's bars in batches.

use super::bar::bar_one;
use super::contact::PLATENS_PER_NODE;
use super::integrate::{integrate_to, Integrator};
use super::layout::Chunk;
#[cfg(target_arch = "x86_64")]
use super::sse2;
use super::{Solver, State, BATCH};
use crate::model::Model;

/// Partial sums of one chunk: damping dissipation, kinetic, elastic and damage energy.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ChunkSums {
    pub(super) damping: f64,
    pub(super) kinetic: f64,
    pub(super) elastic: f64,
    pub(super) damage: f64,
}

/// Raw views of the arrays the chunks of the sweep share. Which chunk touches which element is
/// stated at [`sweep_chunk`].
#[derive(Clone, Copy)]
pub(super) struct Shared {
    pub(super) x: *mut [f64; 3],
    pub(super) v: *mut [f64; 3],
    pub(super) rings: *mut [f64; 3],
    pub(super) halo: *mut [f64; 3],
    pub(super) max_strain: *mut f64,
    pub(super) tile_flags: *mut u8,
    pub(super) node_coef: *const [f64; 2],
    pub(super) deferred_force: *mut [f64; 3],
    pub(super) contact_force: *mut [[f64; 3]; PLATENS_PER_NODE],
    pub(super) ring_mask: usize,
}

// SAFETY: the chunks that run in parallel touch disjoint elements through these pointers, or
// only read elements that nobody writes during the sweep (see `sweep_chunk`).
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

impl Solver<'_> {
    pub(super) fn shared(&mut self, state: &mut State) -> Shared {
        Shared {
            x: state.x.as_mut_ptr(),
            v: state.v.as_mut_ptr(),
            rings: self.rings.as_mut_ptr(),
            halo: self.halo.as_mut_ptr(),
            max_strain: state.max_strain.as_mut_ptr(),
            tile_flags: self.tile_flags.as_mut_ptr(),
            node_coef: self.node_coef.as_ptr(),
            deferred_force: self.deferred_force.as_mut_ptr(),
            contact_force: self.contact_force.as_mut_ptr(),
            ring_mask: self.ring_mask,
        }
    }
}

/// Where a chunk of the sweep stands: the first node of the last bar and the running sum of
/// the forces of its bars since the last flush, the first node not yet integrated, the next
/// halo slot and deferred node, and the partial sums.
pub(super) struct Cursor {
    pub(super) n1: usize,
    pub(super) node: usize,
    pub(super) fa: [f64; 3],
    pub(super) next: usize,
    pub(super) slot: usize,
    pub(super) deferred: usize,
    /// The chunk's ring of node forces.
    pub(super) ring: *mut [f64; 3],
    pub(super) mask: usize,
    pub(super) sums: ChunkSums,
}

impl Cursor {
    /// Adds the running sum of the current first node's bars into its ring slot.
    #[inline(always)]
    pub(super) unsafe fn flush(&mut self) {
        let t = &mut *self.ring.add(self.node & self.mask);
        t[0] += self.fa[0];
        t[1] += self.fa[1];
        t[2] += self.fa[2];
        self.fa = [0.0; 3];
    }
}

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
/// # Safety
/// `model.bar_nodes` is sorted by first node with `a < c < nodes` for every bar, the model's
/// per-bar and per-node arrays have the lengths of its bars and nodes, and so do the arrays
/// behind `sh` (`x`, `v`, `node_coef`: nodes; `max_strain`: bars; `halo`, `tile_flags`,
/// `rings`, `deferred_force`: as laid out by `Solver::new`). Chunks run in parallel; chunk
/// `ch` touches
/// - `max_strain[b0..b1]`, its halo slots, tiles, ring and deferred nodes' forces: its own;
/// - `v` and `x` of its nodes `n0..n1` (read and written): its own;
/// - `x` of the upper nodes of its halo bars (read only): these nodes are deferred, so their
///   own chunk does not write them during the sweep.
///
/// Within the chunk, a node is integrated (its `x` and `v` written) only once the sweep is
/// past it as a first node: every bar that reads its position then has been computed (bars
/// are oriented lower node first and sorted by it). Its ring slot is free again then; the
/// ring is longer than any stretch of live nodes (`Solver::new`).
#[inline(always)]
pub(super) unsafe fn sweep_chunk<const MEASURE: bool>(
    m: &Model,
    flags: &[u8],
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
        ring: sh.rings.add(ch.ring0),
        mask: sh.ring_mask,
        sums: ChunkSums::default(),
    };
    let mut j = ch.b0;
    while j < ch.b1 {
        let end = (j + BATCH).min(ch.b1);
        #[cfg(target_arch = "x86_64")]
        if !MEASURE && m.stiffness_damping == 0.0 {
            j = sse2::bar_pairs(m, ch, sh, &mut cur, j, end);
        }
        while j < end {
            bar_one::<MEASURE>(m, ch, sh, &mut cur, j);
            j += 1;
        }
        cur.flush();
        let a_next = if end < ch.b1 {
            m.bar_nodes.get_unchecked(end)[0] as usize
        } else {
            ch.n1
        };
        integrate_to::<MEASURE>(m, flags, k, sh, &mut cur, a_next);
    }
    integrate_to::<MEASURE>(m, flags, k, sh, &mut cur, ch.n1);
    cur.sums
}
