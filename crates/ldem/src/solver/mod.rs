//! Explicit central differences with mass-proportional damping (Eq. 3, theory.md §3) over the
//! bilinear bars (§4), and what each step measures (§6): reactions of prescribed components,
//! energy terms, bar events and sensor accelerations.
//!
//! The step is one sweep over the bars in the model's order (sorted by their lower node, nodes
//! numbered plane by plane: [`Model::build`]) that computes each bar's force, adds it to its two
//! nodes in a small ring of accumulators, and integrates the nodes every `BATCH` bars (`crate::model::cut`) once
//! their last bar is done, while their positions, forces and velocities are still in cache.
//! The sweep is cut into fixed chunks of consecutive nodes and their bars (the cut depends on the
//! model only, never on the number of threads), which run in parallel. A bar whose upper node
//! lies in a later chunk is a *halo* bar: it writes its force to a slot of its own, and its
//! upper node is *deferred*: integrated after the sweep, with its in-chunk force plus its halo
//! slots in bar order. Nodes with prescribed components, applied loads or sensors are deferred
//! too. So every node sums its forces in one fixed order, and 1 and N threads give bitwise
//! identical results; sums of energies are taken per chunk and added in chunk order. A step
//! allocates nothing, except that the contact's scan (`refresh`: the nodes beside a platen
//! every few tens of steps) allocates its findings, a new layout is built when it finds a
//! node within a platen's skin, and a force platen or seat lists the nodes it holds (`settle`).
//!
//! The bars go two at a time (SSE2 on x86-64) through the strain, the elastic force and the
//! division by the length, one code path for every bar type; a pair with a bar past its
//! critical strain (damaged, broken, or damaged in this step) also takes the full bilinear law
//! of [`crate::material::bilinear_force`] (the same operations) and the event check. Steps
//! that measure energies take the bars one at a time with the same arithmetic, so measuring
//! never changes the motion. docs/performance.md has the measurements.

mod bar;
mod chunk;
mod contact;
pub(crate) mod events;
mod exchange;
mod integrate;
mod layout;
mod neighbours;
pub mod node_scan;
mod passes;
mod refresh;
mod settle;
#[allow(unsafe_code)]
mod simd;
pub(crate) mod snapshot_arrays;
pub(crate) mod state;
mod sweep;
#[cfg(test)]
mod tests;
#[allow(unsafe_code)]
mod view;

pub use events::{BarEvent, EventKind};
pub use state::{bar_state, Energies, State, StepMeasures};

use crate::model::Model;
use crate::parallel::ranks::Transport;
use chunk::Chunk;
use layout::PrescribedSlot;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::Arc;
use sweep::sweep_chunk;
use view::ChunkSums;

pub use crate::model::cut::BAR_CHUNK;
/// Flag of [`Solver`]'s node flags: integrated after the sweep.
const DEFERRED: u8 = 0x80;
/// Flag of [`Solver`]'s node flags (with [`DEFERRED`]): read by every rank of a run over
/// several processes (a prescribed, loaded, sensor, gauge or platen node).
const SHARED: u8 = 0x40;

/// Scratch of the step: the chunks, halo slots and deferred nodes of the sweep, force
/// accumulators, partial sums, event flags, applied forces. Allocated once.
pub struct Solver<'m> {
    /// The model.
    pub model: &'m Model,
    /// The ranks of a run over several processes (none: one process).
    ranks: Option<Arc<dyn Transport>>,
    /// The chunks this rank sweeps (all of them on one process).
    own: Range<usize>,
    /// What this rank sends in an exchange, and what it receives (`solver::exchange`).
    pack: Vec<f64>,
    unpack: Vec<f64>,
    /// What this rank exchanges with the ranks beside it.
    neighbours: neighbours::Neighbours,
    /// Bytes this rank sent in the last step: across the cut, and in the all-gather.
    sent: [usize; 2],
    chunks: Vec<Chunk>,
    /// Per node: bits 0–2 the constrained components ([`Model::constrained`]), [`DEFERRED`].
    node_flags: Vec<u8>,
    /// Per node: `1/m` and `D_f·m`.
    node_coef: Vec<[f64; 2]>,
    /// Per chunk a ring of `ring_mask + 1` node forces, N (zero between steps): the force of
    /// the bars on the nodes the sweep is working on.
    rings: Vec<[f64; 3]>,
    ring_mask: usize,
    /// Force of each halo bar on its first node, N.
    halo: Vec<[f64; 3]>,
    tile_flags: Vec<u8>,
    chunk_sums: Vec<ChunkSums>,
    /// Deferred nodes, increasing.
    deferred: Vec<u32>,
    /// Halo slots of each deferred node (CSR, slots increasing = bar order).
    deferred_halo_offsets: Vec<u32>,
    deferred_halo: Vec<u32>,
    /// Internal (bar) force on each deferred node, N (its chunk's part after the sweep).
    deferred_force: Vec<[f64; 3]>,
    /// Applied force on each deferred node, N.
    deferred_ext: Vec<[f64; 3]>,
    /// Work of applied loads, damping dissipation, kinetic energy of the deferred nodes, per
    /// chunk of the sweep.
    deferred_sums: Vec<[f64; 3]>,
    /// Deferred index of each prescribed node, sensor, and load node.
    /// The prescribed components, flat, in the order of [`Model::prescribed`].
    prescribed_dofs: Vec<PrescribedSlot>,
    sensor_slot: Vec<u32>,
    load_slots: Vec<Vec<u32>>,
    function_values: Vec<f64>,
    /// Each platen's surface at `t_{n+1}`, for the contact of the step.
    contact_views: Vec<contact::ContactView>,
    /// Each platen's candidate nodes, increasing (those of the model and those it took on).
    platen_nodes: Vec<Vec<u32>>,
    /// Deferred slots of each platen's candidate nodes, increasing.
    /// (with the index of that platen among the slot's platens).
    platen_slots: Vec<Vec<(u32, u8)>>,
    /// Per deferred slot: the platens its node may touch, [`crate::loading::platen::PLATENS_PER_NODE`] at
    /// most (a corner between platens; [`contact::NO_PLATEN`] for none), applied in this order.
    slot_platen: Vec<[u16; crate::loading::platen::PLATENS_PER_NODE]>,
    /// Per deferred slot: the gap the cap of each of its platens fills, m (zero: bare).
    slot_cap: Vec<[f64; crate::loading::platen::PLATENS_PER_NODE]>,
    /// Per deferred slot: the force of each of its platens on the node in the last step, N.
    contact_force: Vec<[[f64; 3]; crate::loading::platen::PLATENS_PER_NODE]>,
    /// Per platen: its velocity before the step, m/s, for `settle`.
    platen_v_before: Vec<f64>,
    /// Per platen: its seat's spin before the step, rad/s, for `settle`.
    platen_spin_before: Vec<[f64; 2]>,
    /// Measures of the last step.
    pub measures: StepMeasures,
}

impl<'m> Solver<'m> {
    /// Chunks of the sweep (parallel work items; the same for any number of threads).
    pub fn chunks(&self) -> usize {
        self.chunks.len()
    }

    /// Bars whose upper node lies in a later chunk (they go through a halo slot).
    pub fn halo_bars(&self) -> usize {
        self.halo.len()
    }

    /// Nodes integrated after the sweep (upper nodes of halo bars, prescribed, loaded and
    /// sensor nodes).
    pub fn deferred_nodes(&self) -> usize {
        self.deferred.len()
    }

    /// Bytes of memory traffic of one step per bar, each array counted once (the sweep keeps
    /// the band of nodes it works on, about two planes, and its ring of forces in cache): per
    /// bar the end nodes (8), `1/ℓ0`, `E·A`, `ε_p` (24) and the largest strain, read and
    /// written (16); per node the position and velocity, read and written (96), `1/m` and
    /// `D_f·m` (16) and the flags (1); per deferred node its force written, read and written
    /// again (72), its applied force, mass, constraints and lists (41); per halo bar its slot
    /// written and read and its index (52).
    pub fn bytes_per_bar_update(&self) -> f64 {
        let nb = self.model.bars().max(1) as f64;
        let nn = self.model.nodes() as f64;
        let per_bar = 8.0 + 24.0 + 16.0;
        let per_node = 96.0 + 16.0 + 1.0;
        per_bar
            + (per_node * nn + 113.0 * self.deferred.len() as f64 + 52.0 * self.halo.len() as f64)
                / nb
    }

    /// Number of chunks the sweep is cut into (parallel work items).
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// Advances `state` by one step `t_n → t_{n+1}`, appends the bar events it detected to
    /// `events`, and leaves what it measured at `t_n` in [`Solver::measures`]. With `measure`,
    /// also the kinetic, elastic and damage energies (one more sum per bar and node).
    pub fn step(&mut self, state: &mut State, measure: bool, events: &mut Vec<BarEvent>) {
        let m = self.model;
        assert!(
            state.x.len() == m.nodes()
                && state.v.len() == m.nodes()
                && state.max_strain.len() == m.bar_nodes.len()
                && state.bar_state.len() == m.bar_nodes.len(),
            "state of another model"
        );
        self.refresh_contact(state);
        self.apply_loads(state.time);
        let work_before = state.external_work;
        let damping_before = state.damping_energy;
        self.platen_motion(state);
        if measure {
            self.sweep::<true>(state);
        } else {
            self.sweep::<false>(state);
        }
        let first_event = events.len();
        self.collect_events(state, events);
        self.send_halo_up();
        self.deferred_pass(state, measure);
        self.exchange(state, events, first_event);
        let [w_settle, d_settle, k_settle] = self.settle_platens(state, measure);
        self.platen_forces(state);
        let mut sums = ChunkSums::default();
        for c in &self.chunk_sums {
            sums.damping += c.damping;
            sums.kinetic += c.kinetic;
            sums.elastic += c.elastic;
            sums.damage += c.damage;
        }
        let mut w_free = 0.0;
        for d in &self.deferred_sums {
            w_free += d[0];
            sums.damping += d[1];
            sums.kinetic += d[2];
        }
        let w_presc = self.prescribed_pass(state);
        self.sensor_pass(state);
        state.external_work += w_free + w_presc + w_settle;
        state.damping_energy += sums.damping + d_settle;
        let e = &mut self.measures.energies;
        // The increments of this step are centred on t_n: half of each belongs before it.
        e.external_work = 0.5 * (work_before + state.external_work);
        e.damping = 0.5 * (damping_before + state.damping_energy);
        if measure {
            e.kinetic = sums.kinetic + k_settle;
            e.elastic = sums.elastic;
            e.damage = sums.damage;
        } else {
            e.kinetic = 0.0;
            e.elastic = 0.0;
            e.damage = 0.0;
        }
        self.measures.time = state.time;
        state.step += 1;
        state.time = state.step as f64 * m.time_step;
    }

    fn sweep<const MEASURE: bool>(&mut self, state: &mut State) {
        let m = self.model;
        let k = self.integrator();
        let shared = self.shared(state);
        let own = self.own.clone();
        let first = m.held_bars().start;
        self.chunk_sums[own.clone()]
            .par_iter_mut()
            .zip(self.chunks[own].par_iter())
            .for_each(|(sums, ch)| {
                // the chunks partition the nodes and the bars, and this process holds the bars
                // of its own (the contract of `view`, which `check_layout` checked)
                let ch = ch.local(first);
                *sums = sweep_chunk::<MEASURE>(m, k, &ch, shared);
            });
    }
}
