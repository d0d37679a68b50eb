//! The views the parallel work items of the step share — raw pointers into the state and
//! the scratch of the sweep, the cursor of a chunk, its partial sums and the integration
//! constants (Eq. 3, theory.md §3) — and, stated once here, what makes their use sound. No
//! other equation. The chunk of [`super::chunk::Chunk`] (nodes `n0..n1` and the bars whose
//! first node is among them, with their halo slots, tiles, deferred nodes and ring) is the unit
//! that a thread works on, and a run of chunks the unit that a process of a run over several
//! processes owns (`solver::exchange`).
//!
//! # The contract of the views
//! The callers ([`super::sweep::sweep_chunk`], `bar`, `sse2`, `integrate` and the deferred
//! pass of `passes`) rely on what `Solver::on_ranks` checks and builds, and `Solver::step`
//! checks of the state:
//! - `model.bar_nodes` is sorted by first node with `a < c < nodes` for every bar, the model's
//!   per-bar and per-node arrays have the lengths of the bars it holds and of its nodes, and
//!   so do the arrays behind a [`Shared`] (`x`, `v`, `node_coef`: nodes; `max_strain`: bars
//!   held; `halo`, `tile_flags`, `rings`, `deferred_force`, `contact_force`: as the layout laid
//!   them out). The chunks a process sweeps are chunks of the bars it holds (all of them, or
//!   its own of a run over several: `crate::parallel::held`), and the sweep takes each with its bars
//!   numbered among those held (`Chunk::local`).
//! - Chunks run in parallel; chunk `ch` touches `max_strain[b0..b1]`, its halo slots, tiles,
//!   ring and deferred nodes' forces (its own); `v` and `x` of its nodes `n0..n1`, read and
//!   written (its own); and `x` (and `v`, with stiffness damping) of the upper nodes of its
//!   halo bars, read only: those nodes are deferred, so their own chunk does not write them
//!   during the sweep.
//! - Within a chunk, a node is integrated (its `x` and `v` written) only once the sweep is
//!   past it as a first node: every bar that reads its position has been computed then (bars
//!   are oriented lower node first and sorted by it). Its ring slot is free again then; the
//!   ring is longer than any stretch of live nodes.
//! - The deferred pass runs the chunks' deferred ranges in parallel: they are disjoint and
//!   their nodes distinct, so each work item writes its own nodes' `x`, `v` and its own slots.

use super::state::State;
use super::Solver;
use crate::loading::platen::PLATENS_PER_NODE;

/// Partial sums of one chunk: damping dissipation, kinetic, elastic and damage energy.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ChunkSums {
    pub(super) damping: f64,
    pub(super) kinetic: f64,
    pub(super) elastic: f64,
    pub(super) damage: f64,
}

/// Raw views of the arrays the chunks of the sweep share. Which chunk touches which element is
/// the module's contract.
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
// only read elements that nobody writes during the sweep (the module's contract).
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

/// Constants of the integration.
#[derive(Clone, Copy)]
pub(super) struct Integrator {
    pub(super) dt: f64,
    pub(super) a1: f64,
    pub(super) a2: f64,
    pub(super) damping: f64,
}

impl Solver<'_> {
    pub(super) fn integrator(&self) -> Integrator {
        let m = self.model;
        let dt = m.time_step;
        let c = 0.5 * m.damping * dt;
        Integrator {
            dt,
            a1: (1.0 - c) / (1.0 + c),
            a2: dt / (1.0 + c),
            damping: m.damping,
        }
    }
}
