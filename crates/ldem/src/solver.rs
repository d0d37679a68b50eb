//! Explicit central differences with mass-proportional damping (Eq. 3, physics.md §3) over the
//! bilinear bars (§4), and what each step measures (§6): reactions of prescribed components,
//! energy terms, bar events and sensor accelerations.
//!
//! The step is one sweep over the bars in the model's order (sorted by their lower node, nodes
//! numbered plane by plane: [`Model::build`]) that computes each bar's force, adds it to its two
//! nodes in a small ring of accumulators, and integrates the nodes every [`BATCH`] bars once
//! their last bar is done, while their positions, forces and velocities are still in cache.
//! The sweep is cut into fixed chunks of consecutive nodes and their bars (the cut depends on the
//! model only, never on the number of threads), which run in parallel. A bar whose upper node
//! lies in a later chunk is a *halo* bar: it writes its force to a slot of its own, and its
//! upper node is *deferred*: integrated after the sweep, with its in-chunk force plus its halo
//! slots in bar order. Nodes with prescribed components, applied loads or sensors are deferred
//! too. So every node sums its forces in one fixed order, and 1 and N threads give bitwise
//! identical results; sums of energies are taken per chunk and added in chunk order. Nothing is
//! allocated in the step.
//!
//! The bars go two at a time (SSE2 on x86-64) through the strain, the elastic force and the
//! division by the length, one code path for every bar type; a pair with a bar past its
//! critical strain (damaged, broken, or damaged in this step) also takes the full bilinear law
//! of [`crate::material::bilinear_force`] (the same operations) and the event check. Steps
//! that measure energies take the bars one at a time with the same arithmetic, so measuring
//! never changes the motion. docs/performance.md has the measurements.

use crate::material::{bilinear_force, damage_energy, elastic_energy};
use crate::model::Model;
use rayon::prelude::*;

/// Fewest bars of a chunk of the sweep (a parallel work item with its own partial sums); a
/// chunk spans at least [`BAND_FACTOR`] bands of the numbering too, so that few bars cross
/// into the next chunk.
pub const BAR_CHUNK: usize = 4096;
/// Chunks span at least this many times the bars of one band (the bars within the largest
/// node distance of a bar).
pub const BAND_FACTOR: usize = 16;
/// Deferred nodes per parallel work item (and per partial sum).
pub const NODE_CHUNK: usize = 1024;
/// Bars per event flag: a bar that changes state marks its tile, and only marked tiles are
/// scanned for events.
pub const TILE: usize = 256;
/// Bars between two integrations of the nodes the sweep has passed.
const BATCH: usize = 128;
/// Flag of [`Solver`]'s node flags: integrated after the sweep.
const DEFERRED: u8 = 0x80;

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

/// The changing state of a run.
#[derive(Clone, Debug)]
pub struct State {
    /// Steps done.
    pub step: u64,
    /// Time `t_n` of the positions, s.
    pub time: f64,
    /// Node positions at `t_n`, m.
    pub x: Vec<[f64; 3]>,
    /// Node velocities at `t_{n−½}`, m/s.
    pub v: Vec<[f64; 3]>,
    /// Largest tensile strain each bar has reached.
    pub max_strain: Vec<f64>,
    /// State of each bar ([`bar_state`]).
    pub bar_state: Vec<u8>,
    /// Work of reactions and applied loads so far, J.
    pub external_work: f64,
    /// Energy dissipated by damping so far, J.
    pub damping_energy: f64,
}

impl State {
    /// The model at rest in its initial configuration.
    pub fn new(model: &Model) -> State {
        State {
            step: 0,
            time: 0.0,
            x: model.x0.clone(),
            v: vec![[0.0; 3]; model.nodes()],
            max_strain: vec![0.0; model.bars()],
            bar_state: vec![bar_state::INTACT; model.bars()],
            external_work: 0.0,
            damping_energy: 0.0,
        }
    }

    /// Displacement of node `n` from its initial position, m.
    pub fn displacement(&self, model: &Model, n: usize) -> [f64; 3] {
        let (x, x0) = (self.x[n], model.x0[n]);
        [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]]
    }

    /// Strain and axial force (N) of bar `b` in the current positions, with the arithmetic of
    /// the step (bitwise the strain and force it computes from these positions).
    pub fn bar_strain_force(&self, model: &Model, b: usize) -> (f64, f64) {
        let [a, c] = model.bar_nodes[b];
        let (pa, pc) = (self.x[a as usize], self.x[c as usize]);
        let d = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let eps = l * model.inv_l0[b] - 1.0;
        let f = bilinear_force(
            eps,
            self.max_strain[b].max(eps),
            model.ea[b],
            model.critical_strain[b],
            model.limit_strain[b],
        );
        (eps, f)
    }

    /// Number of damaged (not broken) and of broken bars.
    pub fn bar_counts(&self) -> (usize, usize) {
        let broken = self
            .bar_state
            .iter()
            .filter(|&&s| s == bar_state::BROKEN)
            .count();
        let damaged = self
            .bar_state
            .iter()
            .filter(|&&s| s == bar_state::DAMAGED)
            .count();
        (damaged, broken)
    }
}

/// Energy terms at time `t_n` of one step, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Kinetic energy at `t_n` over free components, `Σ ½ m v_{n−½}·v_{n+½}`: the form that
    /// central differences conserve exactly with the elastic energy of a linear system (the
    /// square of the mean velocity differs from it by `O((ωΔt)²)`, 0.6 % for a mode at
    /// ωΔt = 0.16, which would show as a spurious oscillation of the balance).
    pub kinetic: f64,
    /// `Σ ½ F ε ℓ0`.
    pub elastic: f64,
    /// Dissipated by damping, `Σ D_f m v² Δt`.
    pub damping: f64,
    /// Dissipated by damage (area between loading path and secant, per bar).
    pub damage: f64,
    /// Work of the reactions and of the applied loads.
    pub external_work: f64,
}

impl Energies {
    /// `W_ext − (K + U + D_damping + D_damage)`, J.
    pub fn balance_residual(&self) -> f64 {
        self.external_work - (self.kinetic + self.elastic + self.damping + self.damage)
    }
}

/// What one step measured, at time `t_n` (the positions it started from).
#[derive(Clone, Debug, Default)]
pub struct StepMeasures {
    /// The time `t_n`, s.
    pub time: f64,
    /// Force each boundary applies to the body, N (sum over its prescribed components).
    pub boundary_force: Vec<[f64; 3]>,
    /// Total force of each applied load, N.
    pub load_force: Vec<[f64; 3]>,
    /// Acceleration of each sensor along its direction, m/s².
    pub sensor_acceleration: Vec<f64>,
    /// Energy terms (kinetic, elastic and damage only on measuring steps, else 0).
    pub energies: Energies,
}

/// One chunk of the sweep: nodes `n0..n1`, the bars whose first node is among them
/// (`b0..b1`), their halo slots from `halo0`, their event tiles from `tile0`, their deferred
/// nodes from `deferred0` in the deferred list, and their force rings from `ring0`.
#[derive(Clone, Copy, Debug)]
struct Chunk {
    n0: usize,
    n1: usize,
    b0: usize,
    b1: usize,
    halo0: usize,
    tile0: usize,
    deferred0: usize,
    ring0: usize,
}

/// One prescribed component: its node and the node's deferred index, its boundary, component,
/// time function (`u32::MAX` for none) and scale.
#[derive(Clone, Copy, Debug)]
struct PrescribedSlot {
    node: u32,
    slot: u32,
    boundary: u32,
    component: u8,
    function: u32,
    scale: f64,
}

/// Partial sums of one chunk: damping dissipation, kinetic, elastic and damage energy.
#[derive(Clone, Copy, Debug, Default)]
struct ChunkSums {
    damping: f64,
    kinetic: f64,
    elastic: f64,
    damage: f64,
}

/// Constants of the integration.
#[derive(Clone, Copy)]
struct Integrator {
    dt: f64,
    a1: f64,
    a2: f64,
    damping: f64,
}

/// Raw views of the arrays the chunks of the sweep share. Which chunk touches which element is
/// stated at [`sweep_chunk`].
#[derive(Clone, Copy)]
struct Shared {
    x: *mut [f64; 3],
    v: *mut [f64; 3],
    rings: *mut [f64; 3],
    halo: *mut [f64; 3],
    max_strain: *mut f64,
    tile_flags: *mut u8,
    node_coef: *const [f64; 2],
    deferred_force: *mut [f64; 3],
    ring_mask: usize,
}

// SAFETY: the chunks that run in parallel touch disjoint elements through these pointers, or
// only read elements that nobody writes during the sweep (see `sweep_chunk`).
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

/// Scratch of the step: the chunks, halo slots and deferred nodes of the sweep, force
/// accumulators, partial sums, event flags, applied forces. Allocated once.
pub struct Solver<'m> {
    /// The model.
    pub model: &'m Model,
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
    /// Work of applied loads, damping dissipation, kinetic energy, per deferred chunk.
    deferred_sums: Vec<[f64; 3]>,
    /// Deferred index of each prescribed node, sensor, and load node.
    /// The prescribed components, flat, in the order of [`Model::prescribed`].
    prescribed_dofs: Vec<PrescribedSlot>,
    sensor_slot: Vec<u32>,
    load_slots: Vec<Vec<u32>>,
    function_values: Vec<f64>,
    /// Measures of the last step.
    pub measures: StepMeasures,
}

impl<'m> Solver<'m> {
    /// Allocates the scratch for `model` and cuts its sweep into chunks.
    pub fn new(model: &'m Model) -> Self {
        let nn = model.nodes();
        let nb = model.bars();
        assert!(
            nn < u32::MAX as usize && nb < u32::MAX as usize,
            "too large a model"
        );
        assert!(
            model.l0.len() == nb
                && model.inv_l0.len() == nb
                && model.ea.len() == nb
                && model.critical_strain.len() == nb
                && model.limit_strain.len() == nb
                && model.mass.len() == nn
                && model.constrained.len() == nn,
            "model arrays of inconsistent lengths"
        );
        // The sweep relies on this order (it makes its unchecked indexing sound).
        let mut prev = 0u32;
        let mut band = 0usize;
        for &[a, c] in &model.bar_nodes {
            assert!(
                a < c && (c as usize) < nn && a >= prev,
                "bars not in sweep order"
            );
            prev = a;
            band = band.max((c - a) as usize);
        }
        // first bar of each node (CSR by first node)
        let mut first_bar = vec![0usize; nn + 1];
        for &[a, _] in &model.bar_nodes {
            first_bar[a as usize + 1] += 1;
        }
        for n in 0..nn {
            first_bar[n + 1] += first_bar[n];
        }
        // Chunk size: at least BAR_CHUNK bars and BAND_FACTOR bands; a multiple of 4 chunks
        // when there are several, for an even split on 1, 2 or 4 threads.
        let band_bars = band * nb / nn.max(1);
        let target = BAR_CHUNK.max(BAND_FACTOR * band_bars);
        let mut nchunks = nb.div_ceil(target).max(1);
        if nchunks > 1 {
            nchunks = nchunks.next_multiple_of(4).min(nb.div_ceil(BAR_CHUNK));
        }
        let per_chunk = nb.div_ceil(nchunks).max(1);
        let mut chunks = Vec::with_capacity(nchunks);
        let (mut n0, mut halo0, mut tile0) = (0usize, 0usize, 0usize);
        let mut halo_nodes = Vec::new();
        while n0 < nn {
            let b0 = first_bar[n0];
            let mut n1 = n0 + 1;
            while n1 < nn && first_bar[n1] < b0 + per_chunk {
                n1 += 1;
            }
            if chunks.len() + 1 == nchunks {
                n1 = nn;
            }
            let b1 = first_bar[n1];
            for &[_, c] in &model.bar_nodes[b0..b1] {
                if c as usize >= n1 {
                    halo_nodes.push(c);
                }
            }
            chunks.push(Chunk {
                n0,
                n1,
                b0,
                b1,
                halo0,
                tile0,
                deferred0: 0,
                ring0: 0,
            });
            halo0 = halo_nodes.len();
            tile0 += (b1 - b0).div_ceil(TILE);
            n0 = n1;
        }
        let mut node_flags = model.constrained.clone();
        for &c in &halo_nodes {
            node_flags[c as usize] |= DEFERRED;
        }
        for p in &model.prescribed {
            node_flags[p.node as usize] |= DEFERRED;
        }
        for s in &model.sensors {
            node_flags[s.node as usize] |= DEFERRED;
        }
        for l in &model.loads {
            for &n in &l.nodes {
                node_flags[n as usize] |= DEFERRED;
            }
        }
        let deferred: Vec<u32> = (0..nn as u32)
            .filter(|&n| node_flags[n as usize] & DEFERRED != 0)
            .collect();
        // Rings: a node's slot is live from its first bar in the sweep to its integration at
        // the end of a batch; the ring is longer than the longest such stretch of nodes.
        let mut span = 1usize;
        for ch in chunks.iter_mut() {
            ch.deferred0 = deferred.partition_point(|&d| (d as usize) < ch.n0);
            let mut next = ch.n0;
            let mut j = ch.b0;
            while j < ch.b1 {
                let end = (j + BATCH).min(ch.b1);
                let a_next = if end < ch.b1 {
                    model.bar_nodes[end][0] as usize
                } else {
                    ch.n1
                };
                let mut top = a_next.max(next + 1) - 1;
                for &[_, c] in &model.bar_nodes[j..end] {
                    if (c as usize) < ch.n1 {
                        top = top.max(c as usize);
                    }
                }
                span = span.max(top + 1 - next);
                next = a_next;
                j = end;
            }
        }
        let ring = (span + 1).next_power_of_two();
        for (i, ch) in chunks.iter_mut().enumerate() {
            ch.ring0 = ring * i;
        }
        let mut slot_of = vec![u32::MAX; nn];
        for (i, &n) in deferred.iter().enumerate() {
            slot_of[n as usize] = i as u32;
        }
        let mut deferred_halo_offsets = vec![0u32; deferred.len() + 1];
        for &c in &halo_nodes {
            deferred_halo_offsets[slot_of[c as usize] as usize + 1] += 1;
        }
        for i in 0..deferred.len() {
            deferred_halo_offsets[i + 1] += deferred_halo_offsets[i];
        }
        let mut fill = deferred_halo_offsets.clone();
        let mut deferred_halo = vec![0u32; halo_nodes.len()];
        for (h, &c) in halo_nodes.iter().enumerate() {
            let i = slot_of[c as usize] as usize;
            deferred_halo[fill[i] as usize] = h as u32;
            fill[i] += 1;
        }
        let nd = deferred.len();
        let nchunks_built = chunks.len();
        Solver {
            model,
            chunk_sums: vec![ChunkSums::default(); chunks.len()],
            chunks,
            node_flags,
            node_coef: model
                .mass
                .iter()
                .map(|&m_| [1.0 / m_, model.damping * m_])
                .collect(),
            rings: vec![[0.0; 3]; ring * nchunks_built],
            ring_mask: ring - 1,
            halo: vec![[0.0; 3]; halo_nodes.len()],
            tile_flags: vec![0; tile0],
            deferred_halo_offsets,
            deferred_halo,
            deferred_force: vec![[0.0; 3]; nd],
            deferred_ext: vec![[0.0; 3]; nd],
            deferred_sums: vec![[0.0; 3]; nd.div_ceil(NODE_CHUNK)],
            prescribed_dofs: model
                .prescribed
                .iter()
                .flat_map(|p| {
                    p.dofs.iter().map(|d| PrescribedSlot {
                        node: p.node,
                        slot: slot_of[p.node as usize],
                        boundary: p.boundary as u32,
                        component: d.component,
                        function: d.function.map_or(u32::MAX, |f| f as u32),
                        scale: d.scale,
                    })
                })
                .collect(),
            sensor_slot: model
                .sensors
                .iter()
                .map(|s| slot_of[s.node as usize])
                .collect(),
            load_slots: model
                .loads
                .iter()
                .map(|l| l.nodes.iter().map(|&n| slot_of[n as usize]).collect())
                .collect(),
            deferred,
            function_values: vec![0.0; model.time_functions.len()],
            measures: StepMeasures {
                boundary_force: vec![[0.0; 3]; model.boundaries.len()],
                load_force: vec![[0.0; 3]; model.loads.len()],
                sensor_acceleration: vec![0.0; model.sensors.len()],
                ..Default::default()
            },
        }
    }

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
                && state.max_strain.len() == m.bars()
                && state.bar_state.len() == m.bars(),
            "state of another model"
        );
        self.apply_loads(state.time);
        let work_before = state.external_work;
        let damping_before = state.damping_energy;
        if measure {
            self.sweep::<true>(state);
        } else {
            self.sweep::<false>(state);
        }
        self.deferred_pass(state, measure);
        self.collect_events(state, events);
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
        state.external_work += w_free + w_presc;
        state.damping_energy += sums.damping;
        let e = &mut self.measures.energies;
        // The increments of this step are centred on t_n: half of each belongs before it.
        e.external_work = 0.5 * (work_before + state.external_work);
        e.damping = 0.5 * (damping_before + state.damping_energy);
        if measure {
            e.kinetic = sums.kinetic;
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

    fn shared(&mut self, state: &mut State) -> Shared {
        Shared {
            x: state.x.as_mut_ptr(),
            v: state.v.as_mut_ptr(),
            rings: self.rings.as_mut_ptr(),
            halo: self.halo.as_mut_ptr(),
            max_strain: state.max_strain.as_mut_ptr(),
            tile_flags: self.tile_flags.as_mut_ptr(),
            node_coef: self.node_coef.as_ptr(),
            deferred_force: self.deferred_force.as_mut_ptr(),
            ring_mask: self.ring_mask,
        }
    }

    fn integrator(&self) -> Integrator {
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

    fn sweep<const MEASURE: bool>(&mut self, state: &mut State) {
        let m = self.model;
        let k = self.integrator();
        let shared = self.shared(state);
        let flags = &self.node_flags;
        self.chunk_sums
            .par_iter_mut()
            .zip(self.chunks.par_iter())
            .for_each(|(sums, ch)| {
                // SAFETY: `Solver::new` checked the order of the bars and the lengths of the
                // model's arrays, `step` those of the state; the chunks partition the nodes and
                // the bars (see `sweep_chunk`).
                *sums = unsafe { sweep_chunk::<MEASURE>(m, flags, k, ch, shared) };
            });
    }

    /// Sums the halo slots into the deferred nodes and integrates them.
    fn deferred_pass(&mut self, state: &mut State, measure: bool) {
        let m = self.model;
        let k = self.integrator();
        let shared = self.shared(state);
        let (deferred, offsets, slots, ext) = (
            &self.deferred,
            &self.deferred_halo_offsets,
            &self.deferred_halo,
            &self.deferred_ext,
        );
        let halo = &self.halo;
        let _ = shared.rings;
        self.deferred_force
            .par_chunks_mut(NODE_CHUNK)
            .zip(self.deferred_sums.par_iter_mut())
            .enumerate()
            .for_each(|(ci, (forces, sums))| {
                let sh = shared;
                let base = ci * NODE_CHUNK;
                let (mut work, mut diss, mut kin) = (0.0, 0.0, 0.0);
                for (i, fd) in forces.iter_mut().enumerate() {
                    let d = base + i;
                    let n = deferred[d] as usize;
                    // SAFETY: the deferred nodes are distinct, so each work item reads and
                    // writes the position and velocity of its own nodes only.
                    let (x, v) = unsafe { (&mut *sh.x.add(n), &mut *sh.v.add(n)) };
                    let mut f = *fd;
                    for &h in &slots[offsets[d] as usize..offsets[d + 1] as usize] {
                        let fh = halo[h as usize];
                        f[0] -= fh[0];
                        f[1] -= fh[1];
                        f[2] -= fh[2];
                    }
                    *fd = f;
                    let p = ext[d];
                    let fe = [f[0] + p[0], f[1] + p[1], f[2] + p[2]];
                    let mass = m.mass[n];
                    let inv_m = 1.0 / mass;
                    let mask = m.constrained[n];
                    let (mut vv, mut vk) = (0.0, 0.0);
                    for c in 0..3 {
                        if mask & (1 << c) != 0 {
                            continue;
                        }
                        let v_old = v[c];
                        let v_new = k.a1 * v_old + k.a2 * fe[c] * inv_m;
                        let v_mid = 0.5 * (v_old + v_new);
                        v[c] = v_new;
                        x[c] += k.dt * v_new;
                        vv += v_mid * v_mid;
                        work += p[c] * v_mid * k.dt;
                        vk += v_old * v_new;
                    }
                    diss += (k.damping * mass) * vv * k.dt;
                    if measure {
                        kin += 0.5 * mass * vk;
                    }
                }
                *sums = [work, diss, kin];
            });
    }

    fn collect_events(&mut self, state: &mut State, events: &mut Vec<BarEvent>) {
        let m = self.model;
        for ch in &self.chunks {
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

    fn apply_loads(&mut self, t: f64) {
        for slots in &self.load_slots {
            for &d in slots {
                self.deferred_ext[d as usize] = [0.0; 3];
            }
        }
        for (li, load) in self.model.loads.iter().enumerate() {
            let k = load.multiplier(t);
            let mut total = [0.0; 3];
            for (&d, f) in self.load_slots[li].iter().zip(&load.node_force) {
                for c in 0..3 {
                    self.deferred_ext[d as usize][c] += k * f[c];
                    total[c] += k * f[c];
                }
            }
            self.measures.load_force[li] = total;
        }
    }

    /// Moves prescribed components to `x0 + scale·h(t_{n+1})`; returns the work of the
    /// reactions (and of the loads on those components) over the step.
    fn prescribed_pass(&mut self, state: &mut State) -> f64 {
        let m = self.model;
        let dt = m.time_step;
        let t_next = (state.step + 1) as f64 * dt;
        for (v, f) in self.function_values.iter_mut().zip(&m.time_functions) {
            *v = f.at(t_next);
        }
        for f in self.measures.boundary_force.iter_mut() {
            *f = [0.0; 3];
        }
        let mut work = 0.0;
        let (x, v) = (&mut state.x, &mut state.v);
        for pd in &self.prescribed_dofs {
            let (n, c, d) = (pd.node as usize, pd.component as usize, pd.slot as usize);
            let f = self.deferred_force[d][c];
            let p = self.deferred_ext[d][c];
            let h = if pd.function == u32::MAX {
                0.0
            } else {
                pd.scale * self.function_values[pd.function as usize]
            };
            let target = m.x0[n][c] + h;
            let v_old = v[n][c];
            let v_new = (target - x[n][c]) / dt;
            // the support holds the node against the bars and the applied load: R = −f − P
            let reaction = -f - p;
            work += -f * 0.5 * (v_old + v_new) * dt;
            self.measures.boundary_force[pd.boundary as usize][c] += reaction;
            v[n][c] = v_new;
            x[n][c] = target;
        }
        work
    }

    fn sensor_pass(&mut self, state: &State) {
        let m = self.model;
        let c = 0.5 * m.damping * m.time_step;
        for ((s, out), &d) in m
            .sensors
            .iter()
            .zip(self.measures.sensor_acceleration.iter_mut())
            .zip(&self.sensor_slot)
        {
            let n = s.node as usize;
            let mut f = self.deferred_force[d as usize];
            let p = self.deferred_ext[d as usize];
            let mut a = 0.0;
            for k in 0..3 {
                if m.constrained[n] & (1 << k) != 0 {
                    continue;
                }
                f[k] += p[k];
                // exact inverse of the update: a = (f/m − D_f v_{n+½}) / (1 − D_f Δt/2)
                let acc = (f[k] / m.mass[n] - m.damping * state.v[n][k]) / (1.0 - c);
                a += acc * s.direction[k];
            }
            *out = a;
        }
    }
}

/// Where a chunk of the sweep stands: the first node of the last bar and the running sum of
/// the forces of its bars since the last flush, the first node not yet integrated, the next
/// halo slot and deferred node, and the partial sums.
struct Cursor {
    n1: usize,
    node: usize,
    fa: [f64; 3],
    next: usize,
    slot: usize,
    deferred: usize,
    /// The chunk's ring of node forces.
    ring: *mut [f64; 3],
    mask: usize,
    sums: ChunkSums,
}

impl Cursor {
    /// Adds the running sum of the current first node's bars into its ring slot.
    #[inline(always)]
    unsafe fn flush(&mut self) {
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
unsafe fn sweep_chunk<const MEASURE: bool>(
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
        if !MEASURE {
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

/// Bar `j` of a chunk: strain, force (elastic, or the bilinear law out of line past the
/// critical strain), largest strain, energies; its force into its nodes.
///
/// # Safety
/// As [`sweep_chunk`], with `ch.b0 <= j < ch.b1`, bars taken in order.
#[inline(always)]
unsafe fn bar_one<const MEASURE: bool>(
    m: &Model,
    ch: &Chunk,
    sh: Shared,
    cur: &mut Cursor,
    j: usize,
) {
    let [a, c] = *m.bar_nodes.get_unchecked(j);
    let (a, c) = (a as usize, c as usize);
    let pa = *sh.x.add(a);
    let pc = *sh.x.add(c);
    let d = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let inv_len = 1.0 / len;
    let eps = len * *m.inv_l0.get_unchecked(j) - 1.0;
    let ms = sh.max_strain.add(j);
    let emo = *ms;
    let em = if eps > emo { eps } else { emo };
    *ms = em;
    // the bilinear law below the critical strain (`bilinear_force`'s first branch)
    let mut f = *m.ea.get_unchecked(j) * eps;
    if em > *m.critical_strain.get_unchecked(j) {
        f = soft_bar::<MEASURE>(m, ch, sh, &mut cur.sums, j, eps, em, emo);
    }
    if MEASURE {
        cur.sums.elastic += elastic_energy(f, eps, *m.l0.get_unchecked(j));
    }
    let s = f * inv_len;
    let g = [s * d[0], s * d[1], s * d[2]];
    if a != cur.node {
        cur.flush();
        cur.node = a;
    }
    cur.fa[0] += g[0];
    cur.fa[1] += g[1];
    cur.fa[2] += g[2];
    if c < cur.n1 {
        let t = &mut *cur.ring.add(c & cur.mask);
        t[0] -= g[0];
        t[1] -= g[1];
        t[2] -= g[2];
    } else {
        *sh.halo.add(cur.slot) = g;
        cur.slot += 1;
    }
}

/// A bar past its critical strain: its force by the full bilinear law, its damage energy, and
/// the event flag of its tile when its state changes.
///
/// # Safety
/// As [`bar_one`].
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
unsafe fn soft_bar<const MEASURE: bool>(
    m: &Model,
    ch: &Chunk,
    sh: Shared,
    sums: &mut ChunkSums,
    b: usize,
    eps: f64,
    em: f64,
    emo: f64,
) -> f64 {
    let (ea, ep, er) = (
        *m.ea.get_unchecked(b),
        *m.critical_strain.get_unchecked(b),
        *m.limit_strain.get_unchecked(b),
    );
    if MEASURE {
        sums.damage += damage_energy(em, ea, ep, er, *m.l0.get_unchecked(b));
    }
    let before = (emo > ep) as u8 + (emo >= er) as u8;
    let after = 1 + (em >= er) as u8;
    if after != before {
        *sh.tile_flags.add(ch.tile0 + (b - ch.b0) / TILE) = 1;
    }
    bilinear_force(eps, em, ea, ep, er)
}

/// The bars two at a time with SSE2 (part of x86-64, so always there).
#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::*;
    use std::arch::x86_64::*;

    /// [`integrate_free`] with the x and y components in one register: the same operations.
    #[inline(always)]
    pub(super) fn integrate_free(
        k: Integrator,
        x: &mut [f64; 3],
        v: &mut [f64; 3],
        f: [f64; 3],
        inv_m: f64,
    ) -> (f64, f64) {
        // SAFETY: SSE2 is part of x86-64; the loads and stores stay within the arrays.
        unsafe {
            let (a1, a2, dt, im) = (
                _mm_set1_pd(k.a1),
                _mm_set1_pd(k.a2),
                _mm_set1_pd(k.dt),
                _mm_set1_pd(inv_m),
            );
            let half = _mm_set1_pd(0.5);
            let vo_xy = _mm_loadu_pd(v.as_ptr());
            let vo_z = _mm_load_sd(v.as_ptr().add(2));
            let f_xy = _mm_loadu_pd(f.as_ptr());
            let f_z = _mm_load_sd(f.as_ptr().add(2));
            let vn_xy = _mm_add_pd(_mm_mul_pd(a1, vo_xy), _mm_mul_pd(_mm_mul_pd(a2, f_xy), im));
            let vn_z = _mm_add_sd(_mm_mul_sd(a1, vo_z), _mm_mul_sd(_mm_mul_sd(a2, f_z), im));
            let vm_xy = _mm_mul_pd(half, _mm_add_pd(vo_xy, vn_xy));
            let vm_z = _mm_mul_sd(half, _mm_add_sd(vo_z, vn_z));
            _mm_storeu_pd(v.as_mut_ptr(), vn_xy);
            _mm_store_sd(v.as_mut_ptr().add(2), vn_z);
            let x_xy = _mm_add_pd(_mm_loadu_pd(x.as_ptr()), _mm_mul_pd(dt, vn_xy));
            let x_z = _mm_add_sd(_mm_load_sd(x.as_ptr().add(2)), _mm_mul_sd(dt, vn_z));
            _mm_storeu_pd(x.as_mut_ptr(), x_xy);
            _mm_store_sd(x.as_mut_ptr().add(2), x_z);
            let sum3 = |xy: __m128d, z: __m128d| {
                let hi = _mm_unpackhi_pd(xy, xy);
                _mm_cvtsd_f64(_mm_add_sd(_mm_add_sd(xy, hi), z))
            };
            (
                sum3(_mm_mul_pd(vm_xy, vm_xy), _mm_mul_sd(vm_z, vm_z)),
                sum3(_mm_mul_pd(vo_xy, vn_xy), _mm_mul_sd(vo_z, vn_z)),
            )
        }
    }

    /// The forces of bars `j, j + 1` by the full bilinear law ([`bilinear_force`], the same
    /// operations lane by lane), given their elastic forces `f`, strains, largest strains and
    /// largest strains before this step; flags their tile when a bar's state changes.
    ///
    /// # Safety
    /// As [`bar_pairs`], `j` and `j + 1` bars of chunk `ch`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn soft_pair(
        m: &Model,
        ch: &Chunk,
        sh: Shared,
        j: usize,
        f: __m128d,
        eps: __m128d,
        em: __m128d,
        emo: __m128d,
        ea: __m128d,
        ep: __m128d,
    ) -> __m128d {
        let er = _mm_loadu_pd(m.limit_strain.as_ptr().add(j));
        // envelope_force(em) · (eps / em)
        let env = _mm_div_pd(
            _mm_mul_pd(_mm_mul_pd(ea, ep), _mm_sub_pd(er, em)),
            _mm_sub_pd(er, ep),
        );
        let fs = _mm_mul_pd(env, _mm_div_pd(eps, em));
        let linear = _mm_or_pd(_mm_cmple_pd(eps, _mm_setzero_pd()), _mm_cmple_pd(em, ep));
        let broken = _mm_cmpge_pd(em, er);
        let f = _mm_or_pd(
            _mm_and_pd(linear, f),
            _mm_andnot_pd(linear, _mm_andnot_pd(broken, fs)),
        );
        let changed = _mm_movemask_pd(_mm_or_pd(
            _mm_xor_pd(_mm_cmpgt_pd(emo, ep), _mm_cmpgt_pd(em, ep)),
            _mm_xor_pd(_mm_cmpge_pd(emo, er), broken),
        ));
        if changed != 0 {
            for l in 0..2 {
                if changed & (1 << l) != 0 {
                    *sh.tile_flags.add(ch.tile0 + (j + l - ch.b0) / TILE) = 1;
                }
            }
        }
        f
    }

    /// Bars `j..end` of a chunk by pairs; returns the first bar left (the last one of an odd
    /// count). The same arithmetic as [`bar_one`] without energies, two bars per instruction.
    ///
    /// # Safety
    /// As [`sweep_chunk`], with `ch.b0 <= j <= end <= ch.b1`, bars taken in order.
    #[inline(always)]
    pub(super) unsafe fn bar_pairs(
        m: &Model,
        ch: &Chunk,
        sh: Shared,
        cur: &mut Cursor,
        mut j: usize,
        end: usize,
    ) -> usize {
        // base pointers in registers: the compiler cannot tell that the stores below leave
        // the model alone
        let x = sh.x as *const f64;
        let ring = cur.ring as *mut f64;
        let (bn, il0p, eap, epp) = (
            m.bar_nodes.as_ptr(),
            m.inv_l0.as_ptr(),
            m.ea.as_ptr(),
            m.critical_strain.as_ptr(),
        );
        let (msp, halo) = (sh.max_strain, sh.halo as *mut f64);
        let mask = cur.mask;
        let one = _mm_set1_pd(1.0);
        let n1 = ch.n1;
        let mut node = cur.node;
        let mut slot = cur.slot;
        let mut fa_xy = _mm_loadu_pd(cur.fa.as_ptr());
        let mut fa_z = _mm_load_sd(cur.fa.as_ptr().add(2));
        while j + 2 <= end {
            let e = bn.add(j);
            let [a0, c0] = *e;
            let [a1, c1] = *e.add(1);
            let (pa0, pc0) = (x.add(3 * a0 as usize), x.add(3 * c0 as usize));
            let (pa1, pc1) = (x.add(3 * a1 as usize), x.add(3 * c1 as usize));
            let d0xy = _mm_sub_pd(_mm_loadu_pd(pc0), _mm_loadu_pd(pa0));
            let d0z = _mm_sub_sd(_mm_load_sd(pc0.add(2)), _mm_load_sd(pa0.add(2)));
            let d1xy = _mm_sub_pd(_mm_loadu_pd(pc1), _mm_loadu_pd(pa1));
            let d1z = _mm_sub_sd(_mm_load_sd(pc1.add(2)), _mm_load_sd(pa1.add(2)));
            let dx = _mm_unpacklo_pd(d0xy, d1xy);
            let dy = _mm_unpackhi_pd(d0xy, d1xy);
            let dz = _mm_unpacklo_pd(d0z, d1z);
            let dd = _mm_add_pd(
                _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)),
                _mm_mul_pd(dz, dz),
            );
            let len = _mm_sqrt_pd(dd);
            let inv_len = _mm_div_pd(one, len);
            let eps = _mm_sub_pd(_mm_mul_pd(len, _mm_loadu_pd(il0p.add(j))), one);
            let ms = msp.add(j);
            let emo = _mm_loadu_pd(ms);
            // eps > emo ? eps : emo, lane by lane, as `bar_one`
            let em = _mm_max_pd(eps, emo);
            _mm_storeu_pd(ms, em);
            let ea = _mm_loadu_pd(eap.add(j));
            let mut f = _mm_mul_pd(ea, eps);
            let ep = _mm_loadu_pd(epp.add(j));
            let soft = _mm_movemask_pd(_mm_cmpgt_pd(em, ep));
            if soft != 0 {
                f = soft_pair(m, ch, sh, j, f, eps, em, emo, ea, ep);
            }
            let s = _mm_mul_pd(f, inv_len);
            let (fx, fy, fz) = (_mm_mul_pd(s, dx), _mm_mul_pd(s, dy), _mm_mul_pd(s, dz));
            let g0xy = _mm_unpacklo_pd(fx, fy);
            let g1xy = _mm_unpackhi_pd(fx, fy);
            let g1z = _mm_unpackhi_pd(fz, fz);
            for (a, c, gxy, gz) in [(a0, c0, g0xy, fz), (a1, c1, g1xy, g1z)] {
                let (a, c) = (a as usize, c as usize);
                if a != node {
                    // flush the running sum of the previous first node
                    let t = ring.add(3 * (node & mask));
                    _mm_storeu_pd(t, _mm_add_pd(_mm_loadu_pd(t), fa_xy));
                    _mm_store_sd(t.add(2), _mm_add_sd(_mm_load_sd(t.add(2)), fa_z));
                    node = a;
                    fa_xy = _mm_setzero_pd();
                    fa_z = _mm_setzero_pd();
                }
                fa_xy = _mm_add_pd(fa_xy, gxy);
                fa_z = _mm_add_sd(fa_z, gz);
                if c < n1 {
                    let t = ring.add(3 * (c & mask));
                    _mm_storeu_pd(t, _mm_sub_pd(_mm_loadu_pd(t), gxy));
                    _mm_store_sd(t.add(2), _mm_sub_sd(_mm_load_sd(t.add(2)), gz));
                } else {
                    let t = halo.add(3 * slot);
                    _mm_storeu_pd(t, gxy);
                    _mm_store_sd(t.add(2), gz);
                    slot += 1;
                }
            }
            j += 2;
        }
        cur.node = node;
        cur.slot = slot;
        _mm_storeu_pd(cur.fa.as_mut_ptr(), fa_xy);
        _mm_store_sd(cur.fa.as_mut_ptr().add(2), fa_z);
        j
    }
}

/// Central differences for a node with no constrained component: returns `Σ v_mid²` and
/// `Σ v_old·v_new` over its components.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
fn integrate_free(
    k: Integrator,
    x: &mut [f64; 3],
    v: &mut [f64; 3],
    f: [f64; 3],
    inv_m: f64,
) -> (f64, f64) {
    let vo = *v;
    let vn: [f64; 3] = std::array::from_fn(|c| k.a1 * vo[c] + k.a2 * f[c] * inv_m);
    let vm: [f64; 3] = std::array::from_fn(|c| 0.5 * (vo[c] + vn[c]));
    *v = vn;
    x[0] += k.dt * vn[0];
    x[1] += k.dt * vn[1];
    x[2] += k.dt * vn[2];
    (
        vm[0] * vm[0] + vm[1] * vm[1] + vm[2] * vm[2],
        vo[0] * vn[0] + vo[1] * vn[1] + vo[2] * vn[2],
    )
}

/// Integrates the nodes `cur.next..upto` of the chunk (the sweep is past them): central
/// differences, or for a deferred node its force so far into `deferred_force`; clears their
/// ring slots.
///
/// # Safety
/// As [`sweep_chunk`], every bar with first node below `upto` done.
#[inline(never)]
unsafe fn integrate_to<const MEASURE: bool>(
    m: &Model,
    flags: &[u8],
    k: Integrator,
    sh: Shared,
    cur: &mut Cursor,
    upto: usize,
) {
    let (mut damping, mut kinetic) = (0.0, 0.0);
    let (ring, mask, mut deferred) = (cur.ring, cur.mask, cur.deferred);
    let fp = flags.as_ptr();
    for n in cur.next..upto {
        let slot = &mut *ring.add(n & mask);
        let f = *slot;
        *slot = [0.0; 3];
        let fl = *fp.add(n);
        if fl & DEFERRED != 0 {
            *sh.deferred_force.add(deferred) = f;
            deferred += 1;
            continue;
        }
        let (x, v) = (&mut *sh.x.add(n), &mut *sh.v.add(n));
        let [inv_m, damping_mass] = *sh.node_coef.add(n);
        let (mut vv, mut vk) = (0.0, 0.0);
        if fl == 0 {
            // free node: the three components without branches
            #[cfg(target_arch = "x86_64")]
            {
                (vv, vk) = sse2::integrate_free(k, x, v, f, inv_m);
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                (vv, vk) = integrate_free(k, x, v, f, inv_m);
            }
            if !MEASURE {
                vk = 0.0;
            }
        } else {
            for c in 0..3 {
                if fl & (1 << c) != 0 {
                    continue;
                }
                let v_old = v[c];
                let v_new = k.a1 * v_old + k.a2 * f[c] * inv_m;
                let v_mid = 0.5 * (v_old + v_new);
                v[c] = v_new;
                x[c] += k.dt * v_new;
                vv += v_mid * v_mid;
                if MEASURE {
                    vk += v_old * v_new;
                }
            }
        }
        damping += damping_mass * vv * k.dt;
        if MEASURE {
            kinetic += 0.5 * *m.mass.get_unchecked(n) * vk;
        }
    }
    cur.next = upto;
    cur.deferred = deferred;
    cur.sums.damping += damping;
    if MEASURE {
        cur.sums.kinetic += kinetic;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::Deck;

    /// A prism with every kind of node the sweep treats apart: a pressure load (deferred), a
    /// sensor, fixed and moving boundaries, plane strain, random `G_f` and a perturbed mesh,
    /// stretched so that bars get damaged and break.
    fn model() -> Model {
        let text = r#"
[lattice]
module_length = 0.01
modules = [5, 7, 30]
[material]
young_modulus = 30e9
poisson_ratio = 0.25
density = 2400.0
fracture_energy = 90.0
fracture_energy_cv = 0.6
correlation_length = 0.02
critical_strain = 1e-4
mesh_perturbation_cv = 0.05
[solver]
damping = 2e4
duration = 4e-4
plane_strain = "x"
seed = 7
[[boundary]]
name = "bottom"
nodes = { face = "z-" }
uz = "fixed"
[[boundary]]
name = "top"
nodes = { face = "z+" }
uz = { velocity = 1.0 }
[[load]]
name = "side"
nodes = { face = "y+" }
pressure = 1e6
[[sensor]]
name = "S"
at = [0.0, 0.07, 0.15]
"#;
        Model::build(&Deck::parse(text, &[]).unwrap()).unwrap()
    }

    fn run(m: &Model, threads: usize, measure_every: u64) -> (State, Vec<BarEvent>, Vec<u64>) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut solver = Solver::new(m);
            let mut state = State::new(m);
            let mut events = Vec::new();
            let mut seen = Vec::new();
            for s in 0..m.steps {
                solver.step(&mut state, s % measure_every == 0, &mut events);
                seen.push(solver.measures.sensor_acceleration[0].to_bits());
                seen.push(solver.measures.boundary_force[1][2].to_bits());
                seen.push(state.external_work.to_bits());
            }
            (state, events, seen)
        })
    }

    fn bits(v: &[[f64; 3]]) -> Vec<u64> {
        v.iter().flatten().map(|x| x.to_bits()).collect()
    }

    /// The chunks partition the nodes and the bars, several chunks and halo bars exist here,
    /// and 1 and 2 threads give bitwise the same states, events, reactions and sensors.
    #[test]
    fn chunks_partition_and_threads_agree() {
        let m = model();
        let s = Solver::new(&m);
        assert!(
            s.chunks() >= 2 && s.halo_bars() > 0,
            "{} chunks",
            s.chunks()
        );
        let (mut n, mut b) = (0, 0);
        for ch in &s.chunks {
            assert_eq!((ch.n0, ch.b0), (n, b));
            n = ch.n1;
            b = ch.b1;
        }
        assert_eq!((n, b), (m.nodes(), m.bars()));
        let (s1, e1, w1) = run(&m, 1, 10);
        let (s2, e2, w2) = run(&m, 2, 10);
        assert!(
            e1.iter().any(|e| e.kind == EventKind::Rupture),
            "no bar broke"
        );
        assert_eq!(e1, e2);
        assert_eq!(w1, w2);
        assert_eq!(bits(&s1.x), bits(&s2.x));
        assert_eq!(bits(&s1.v), bits(&s2.v));
    }

    /// Measuring energies takes the one-bar path through the sweep, not measuring the
    /// two-bar one: the motion is bitwise the same either way.
    #[test]
    fn measuring_does_not_change_the_motion() {
        let m = model();
        let (s1, e1, _) = run(&m, 1, 1);
        let (s2, e2, _) = run(&m, 1, u64::MAX);
        assert_eq!(e1, e2);
        assert_eq!(bits(&s1.x), bits(&s2.x));
        assert_eq!(bits(&s1.v), bits(&s2.v));
    }

    /// The strain and force the snapshots compute equal those of the sweep's law, and the
    /// model's bars are in sweep order.
    #[test]
    fn bars_in_sweep_order_and_strain_force_consistent() {
        let m = model();
        for w in m.bar_nodes.windows(2) {
            assert!(w[0][0] < w[0][1] && (w[0][0], w[0][1]) < (w[1][0], w[1][1]));
        }
        let (s, _, _) = run(&m, 1, 50);
        for b in (0..m.bars()).step_by(97) {
            let (eps, f) = s.bar_strain_force(&m, b);
            let em = s.max_strain[b].max(eps);
            let expected =
                bilinear_force(eps, em, m.ea[b], m.critical_strain[b], m.limit_strain[b]);
            assert_eq!(f.to_bits(), expected.to_bits());
        }
    }
}
