//! The views the parallel work items of the step share — raw pointers into the state and
//! the scratch of the sweep, the cursor of a chunk, its partial sums and the integration
//! constants (Eq. 3, theory.md §3) — and, stated once here, what makes their use sound. No
//! other equation. The chunk of [`super::chunk::Chunk`] (nodes `n0..n1` and the bars whose
//! first node is among them, with their halo slots, tiles, deferred nodes and ring) is the unit
//! that a thread works on, and a run of chunks the unit that a process of a run over several
//! processes owns (`solver::exchange`).
//!
//! This file and `simd/` are the solver's only unsafe code: [`Shared`]'s accessors are safe
//! functions, sound for the indices the step takes from its layout, which
//! [`Solver::check_layout`] checks against every array when the layout is built and
//! [`Solver::shared`] against the state (and each accessor again with `debug_assert!` in a
//! debug build); the SIMD kernels of `simd/` read the same arrays through the same pointers.
//!
//! # The contract of the views
//! The callers ([`super::sweep::sweep_chunk`], `bar`, `simd`, `integrate` and the deferred
//! pass of `passes`) rely on what `Solver::on_ranks` checks and builds (`check_layout`), and
//! `Solver::shared` checks of the state:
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
use crate::model::cut::TILE;

/// Partial sums of one chunk: damping dissipation, kinetic, elastic and damage energy.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ChunkSums {
    pub(super) damping: f64,
    pub(super) kinetic: f64,
    pub(super) elastic: f64,
    pub(super) damage: f64,
}

/// Raw views of the arrays the chunks of the sweep share: the state's, the step's scratch and
/// the model's arrays of the bars and nodes. Which chunk touches which element is the module's
/// contract; the pointers are read directly only by the SIMD kernels of `simd/`.
#[derive(Clone, Copy)]
pub(super) struct Shared {
    pub(super) x: *mut [f64; 3],
    pub(super) v: *mut [f64; 3],
    pub(super) max_strain: *mut f64,
    pub(super) rings: *mut [f64; 3],
    pub(super) halo: *mut [f64; 3],
    pub(super) tile_flags: *mut u8,
    node_coef: *const [f64; 2],
    node_flags: *const u8,
    deferred_force: *mut [f64; 3],
    contact_force: *mut [[f64; 3]; PLATENS_PER_NODE],
    pub(super) bar_nodes: *const [u32; 2],
    pub(super) inv_l0: *const f64,
    l0: *const f64,
    pub(super) ea: *const f64,
    pub(super) critical_strain: *const f64,
    pub(super) limit_strain: *const f64,
    mass: *const f64,
    pub(super) ring_mask: usize,
    /// Lengths of the arrays, for the accessors' `debug_assert!`, by [`Array`].
    len: [usize; 6],
}

/// The arrays of a [`Shared`] by length: the node arrays, the bar arrays, the ring slots, the
/// halo slots, the tiles and the deferred nodes.
#[derive(Clone, Copy)]
enum Array {
    Nodes,
    Bars,
    Rings,
    Halo,
    Tiles,
    Deferred,
}

// SAFETY: the chunks that run in parallel touch disjoint elements through these pointers, or
// only read elements that nobody writes during the sweep (the module's contract).
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

impl Solver<'_> {
    /// Checks, once the layout is built (`Solver::on_ranks`), that every index the sweep and the
    /// deferred pass take from it lies within the step's arrays: each chunk this process sweeps
    /// has its bars, nodes, halo slots, tiles, deferred nodes and ring within them (the bars'
    /// nodes and the deferred list are checked as the layout is made). Panics otherwise: a
    /// layout that breaks the contract is a bug, never a user's input.
    pub(super) fn check_layout(&self) {
        let m = self.model;
        let (nodes, bars) = (m.nodes(), m.bar_nodes.len());
        assert!(
            self.node_coef.len() == nodes
                && self.node_flags.len() == nodes
                && self.contact_force.len() == self.deferred_force.len(),
            "scratch of another model"
        );
        let first = m.held_bars().start;
        let ring = self.ring_mask + 1;
        for ch in &self.chunks[self.own.clone()] {
            let ch = ch.local(first);
            assert!(
                ch.b0 <= ch.b1
                    && ch.b1 <= bars
                    && ch.n1 <= nodes
                    && ch.halo1 <= self.halo.len()
                    && ch.tile0 + (ch.b1 - ch.b0).div_ceil(TILE) <= self.tile_flags.len()
                    && ch.deferred1 <= self.deferred_force.len()
                    && ch.ring0 + ring <= self.rings.len(),
                "a chunk of the layout outside the step's arrays"
            );
        }
    }

    /// The view of the step's arrays, after checking that the state is of this model (the
    /// layout's indices were checked when it was built, [`Solver::check_layout`]).
    pub(super) fn shared(&mut self, state: &mut State) -> Shared {
        let m = self.model;
        let (nodes, bars) = (m.nodes(), m.bar_nodes.len());
        assert!(
            state.x.len() == nodes && state.v.len() == nodes && state.max_strain.len() == bars,
            "state of another model"
        );
        Shared {
            x: state.x.as_mut_ptr(),
            v: state.v.as_mut_ptr(),
            max_strain: state.max_strain.as_mut_ptr(),
            rings: self.rings.as_mut_ptr(),
            halo: self.halo.as_mut_ptr(),
            tile_flags: self.tile_flags.as_mut_ptr(),
            node_coef: self.node_coef.as_ptr(),
            node_flags: self.node_flags.as_ptr(),
            deferred_force: self.deferred_force.as_mut_ptr(),
            contact_force: self.contact_force.as_mut_ptr(),
            bar_nodes: m.bar_nodes.as_ptr(),
            inv_l0: m.inv_l0.as_ptr(),
            l0: m.l0.as_ptr(),
            ea: m.ea.as_ptr(),
            critical_strain: m.critical_strain.as_ptr(),
            limit_strain: m.limit_strain.as_ptr(),
            mass: m.mass.as_ptr(),
            ring_mask: self.ring_mask,
            len: [
                nodes,
                bars,
                self.rings.len(),
                self.halo.len(),
                self.tile_flags.len(),
                self.deferred_force.len(),
            ],
        }
    }
}

/// The accessors of [`Shared`], one per array, all through [`Shared::get`] and
/// [`Shared::put`], which `debug_assert!` the index against the array's length
/// ([`Solver::check_layout`] checked the layout's indices once); which chunk may read or write
/// which element is the module's contract.
impl Shared {
    /// Element `i` of the array of `array` at `p`.
    #[inline(always)]
    fn get<T: Copy>(&self, p: *const T, array: Array, i: usize) -> T {
        debug_assert!(
            i < self.len[array as usize],
            "index {i} out of bounds of an array"
        );
        // SAFETY: `i` lies within the array (the layout's indices were checked, the state's
        // lengths too); the element is read by its own chunk, or by another while nobody
        // writes it (the module's contract).
        unsafe { *p.add(i) }
    }

    /// Sets element `i` of the array of `array` at `p` to `v`.
    #[inline(always)]
    fn put<T: Copy>(&self, p: *mut T, array: Array, i: usize, v: T) {
        debug_assert!(
            i < self.len[array as usize],
            "index {i} out of bounds of an array"
        );
        // SAFETY: as `get`; the element is written only by the chunk or deferred work item that
        // owns it, which no other reads meanwhile (the module's contract).
        unsafe { *p.add(i) = v }
    }

    /// The nodes of bar `j` (lower first).
    #[inline(always)]
    pub(super) fn bar(&self, j: usize) -> (usize, usize) {
        let [a, c] = self.get(self.bar_nodes, Array::Bars, j);
        (a as usize, c as usize)
    }

    /// `ℓ0` of bar `j`, m.
    #[inline(always)]
    pub(super) fn l0(&self, j: usize) -> f64 {
        self.get(self.l0, Array::Bars, j)
    }

    /// `ε_r` of bar `j`.
    #[inline(always)]
    pub(super) fn limit_strain(&self, j: usize) -> f64 {
        self.get(self.limit_strain, Array::Bars, j)
    }

    /// `E·A` of bar `j`, N.
    #[inline(always)]
    pub(super) fn ea(&self, j: usize) -> f64 {
        self.get(self.ea, Array::Bars, j)
    }

    /// `1/ℓ0` of bar `j`, 1/m.
    #[inline(always)]
    pub(super) fn inv_l0(&self, j: usize) -> f64 {
        self.get(self.inv_l0, Array::Bars, j)
    }

    /// `ε_p` of bar `j`.
    #[inline(always)]
    pub(super) fn critical_strain(&self, j: usize) -> f64 {
        self.get(self.critical_strain, Array::Bars, j)
    }

    /// The position of node `n`, m.
    #[inline(always)]
    pub(super) fn x(&self, n: usize) -> [f64; 3] {
        self.get(self.x, Array::Nodes, n)
    }

    /// Sets the position of node `n`, m.
    #[inline(always)]
    pub(super) fn set_x(&self, n: usize, x: [f64; 3]) {
        self.put(self.x, Array::Nodes, n, x)
    }

    /// The velocity of node `n`, m/s.
    #[inline(always)]
    pub(super) fn v(&self, n: usize) -> [f64; 3] {
        self.get(self.v, Array::Nodes, n)
    }

    /// Sets the velocity of node `n`, m/s.
    #[inline(always)]
    pub(super) fn set_v(&self, n: usize, v: [f64; 3]) {
        self.put(self.v, Array::Nodes, n, v)
    }

    /// `1/m` and the damping mass `D_f·m` of node `n`.
    #[inline(always)]
    pub(super) fn node_coef(&self, n: usize) -> [f64; 2] {
        self.get(self.node_coef, Array::Nodes, n)
    }

    /// The flags of node `n` (its constrained components, `DEFERRED`, `SHARED`).
    #[inline(always)]
    pub(super) fn node_flags(&self, n: usize) -> u8 {
        self.get(self.node_flags, Array::Nodes, n)
    }

    /// The lumped mass of node `n`, kg.
    #[inline(always)]
    pub(super) fn mass(&self, n: usize) -> f64 {
        self.get(self.mass, Array::Nodes, n)
    }

    /// The largest strain bar `j` has reached.
    #[inline(always)]
    pub(super) fn max_strain(&self, j: usize) -> f64 {
        self.get(self.max_strain, Array::Bars, j)
    }

    /// Sets the largest strain of bar `j`.
    #[inline(always)]
    pub(super) fn set_max_strain(&self, j: usize, e: f64) {
        self.put(self.max_strain, Array::Bars, j, e)
    }

    /// Flags tile `t` as holding a bar whose state changed.
    #[inline(always)]
    pub(super) fn flag_tile(&self, t: usize) {
        self.put(self.tile_flags, Array::Tiles, t, 1)
    }

    /// Writes the force of a halo bar into halo slot `s`, N.
    #[inline(always)]
    pub(super) fn set_halo(&self, s: usize, g: [f64; 3]) {
        self.put(self.halo, Array::Halo, s, g)
    }

    /// Adds `g` to ring slot `i` (a chunk's ring starts at its `ring0`), N.
    #[inline(always)]
    pub(super) fn ring_add(&self, i: usize, g: [f64; 3]) {
        let mut t = self.get(self.rings, Array::Rings, i);
        t[0] += g[0];
        t[1] += g[1];
        t[2] += g[2];
        self.put(self.rings, Array::Rings, i, t)
    }

    /// Subtracts `g` from ring slot `i`, N.
    #[inline(always)]
    pub(super) fn ring_sub(&self, i: usize, g: [f64; 3]) {
        let mut t = self.get(self.rings, Array::Rings, i);
        t[0] -= g[0];
        t[1] -= g[1];
        t[2] -= g[2];
        self.put(self.rings, Array::Rings, i, t)
    }

    /// The force summed in ring slot `i`, which is cleared, N.
    #[inline(always)]
    pub(super) fn ring_take(&self, i: usize) -> [f64; 3] {
        let t = self.get(self.rings, Array::Rings, i);
        self.put(self.rings, Array::Rings, i, [0.0; 3]);
        t
    }

    /// The force of deferred node `d` so far, N.
    #[inline(always)]
    pub(super) fn deferred_force(&self, d: usize) -> [f64; 3] {
        self.get(self.deferred_force, Array::Deferred, d)
    }

    /// Sets the force of deferred node `d`, N.
    #[inline(always)]
    pub(super) fn set_deferred_force(&self, d: usize, f: [f64; 3]) {
        self.put(self.deferred_force, Array::Deferred, d, f)
    }

    /// Sets the contact forces of deferred node `d` with its platens, N (one contact row per
    /// deferred node, checked).
    #[inline(always)]
    pub(super) fn set_contact_force(&self, d: usize, f: [[f64; 3]; PLATENS_PER_NODE]) {
        self.put(self.contact_force, Array::Deferred, d, f)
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
    /// The first slot of the chunk's ring of node forces.
    pub(super) ring0: usize,
    pub(super) mask: usize,
    pub(super) sums: ChunkSums,
}

impl Cursor {
    /// The ring slot of node `n`.
    #[inline(always)]
    pub(super) fn ring_slot(&self, n: usize) -> usize {
        self.ring0 + (n & self.mask)
    }

    /// Adds the running sum of the current first node's bars into its ring slot.
    #[inline(always)]
    pub(super) fn flush(&mut self, sh: &Shared) {
        sh.ring_add(self.ring_slot(self.node), self.fa);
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
