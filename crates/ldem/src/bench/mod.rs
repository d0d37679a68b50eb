//! The solver benchmark behind `ldem bench`: a box lattice with the full damage law (random
//! `G_f`, perturbed mesh), loaded as in the pre-peak phase of a test: it starts stretched along
//! y to half the mean critical strain and keeps stretching at a constant rate (bottom fixed, top
//! pulled), so the weak bars of the random field start to soften one after another (about 1 500
//! damage events in 100 steps on the notched beam's 168×20×20 lattice, 2 600 in 200, with some
//! 3 500 bars softening by then; none reaches rupture so soon); energy terms measured at the
//! history cadence of a real run (every 100 steps), events recorded; bar updates per second and
//! the bytes a step moves; [`run_reference`] times the plain [`reference::ReferenceStep`] on the
//! same lattice and load.

pub mod reference;

use crate::deck::Deck;
use crate::error::ModelError;
use crate::model::Model;
use crate::parallel::ranks::Transport;
use crate::solver::{Solver, State};
use reference::ReferenceStep;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// The result of one benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    /// Modules nx, ny, nz.
    pub modules: [usize; 3],
    /// Nodes.
    pub nodes: usize,
    /// Bars.
    pub bars: usize,
    /// Steps timed.
    pub steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the timed steps, s.
    pub wall_seconds: f64,
    /// Bars × steps / wall seconds.
    pub bar_updates_per_second: f64,
    /// Bytes of memory traffic of one step per bar (arrays read and written once each).
    pub bytes_per_bar: f64,
    /// Achieved memory traffic, GB/s (bytes_per_bar × bar updates per second).
    pub traffic_gb_per_s: f64,
    /// Peak resident memory of the process, bytes (Linux `VmHWM`; 0 where unknown).
    pub peak_memory_bytes: u64,
    /// Peak memory per bar, bytes.
    pub peak_memory_per_bar: f64,
    /// Resident memory of the process after the timed steps, bytes (Linux `VmRSS`; 0 where
    /// unknown): below the peak, which is the build's, on a process of several, which holds
    /// only its own bars after it (`crate::parallel::held`).
    pub resident_memory_bytes: u64,
    /// Each process's peak and resident memory after the timed steps, bytes, in rank order
    /// (one entry on one process).
    pub memory_per_process: Vec<[u64; 2]>,
    /// Bar events recorded during the timed steps.
    pub events: usize,
    /// Bars damaged (not broken) at the end.
    pub bars_damaged: usize,
    /// Bars broken at the end.
    pub bars_broken: usize,
    /// Chunks of the sweep (parallel work items).
    pub chunks: usize,
    /// Bars whose force crosses into another chunk through a halo slot.
    pub halo_bars: usize,
    /// Nodes integrated after the sweep.
    pub deferred_nodes: usize,
    /// Processes (MPI ranks) the step was spread over.
    pub processes: usize,
    /// Bytes this rank sent in one step to the ranks beside it (the halo slots across the
    /// cut and the positions of the nodes they act on; 0 on one process).
    pub bytes_across_cut_per_step: usize,
    /// Bytes of this rank's piece of the step's all-gather, which every rank receives (chunk
    /// sums, events, the shared nodes of supports, loads, sensors, gauges and platens).
    pub bytes_gathered_per_step: usize,
}

/// The initial state of the bench: the lattice stretched along y by [`BENCH_PRESTRAIN`] and
/// moving as the uniform strain rate [`BENCH_STRAIN_RATE`] (what the boundaries impose).
pub fn prestrain(model: &Model, state: &mut State) {
    for (n, p) in model.x0.iter().enumerate() {
        state.x[n][1] += BENCH_PRESTRAIN * p[1];
        state.v[n][1] = BENCH_STRAIN_RATE * p[1];
    }
}

/// Strain along y the bench lattice starts from (half the mean critical strain 1e-4).
pub const BENCH_PRESTRAIN: f64 = 0.5e-4;
/// Strain rate along y of the bench, 1/s: the top face moves at this times the height.
pub const BENCH_STRAIN_RATE: f64 = 0.05;

/// The deck of the benchmark lattice.
pub fn bench_deck(modules: [usize; 3]) -> Deck {
    let l = 0.005;
    let top = modules[1] as f64 * l;
    let text = format!(
        r#"
title = "ldem bench"
[lattice]
module_length = {l}
modules = [{}, {}, {}]
[material]
young_modulus = 30e9
poisson_ratio = 0.25
density = 2400.0
fracture_energy = 90.0
fracture_energy_cv = 0.6
correlation_length = 0.01
critical_strain = 1e-4
mesh_perturbation_cv = 0.025
[solver]
damping = 500.0
duration = 1.0
[[boundary]]
name = "bottom"
nodes = {{ face = "y-" }}
uy = "fixed"
[[boundary]]
name = "top"
nodes = {{ face = "y+" }}
uy = {{ table = [[0.0, {u0}], [1.0, {u1}]] }}
[[sensor]]
name = "S1"
at = [0.0, {top}, 0.0]
"#,
        modules[0],
        modules[1],
        modules[2],
        u0 = BENCH_PRESTRAIN * top,
        u1 = (BENCH_PRESTRAIN + BENCH_STRAIN_RATE) * top,
    );
    Deck::parse(&text, &[]).expect("the bench deck is valid")
}

/// Peak resident memory of this process, bytes (0 where `/proc` is not available).
pub fn peak_memory_bytes() -> u64 {
    status_bytes("VmHWM:")
}

/// The resident memory of this process now, bytes (0 where `/proc` is not there).
pub fn resident_memory_bytes() -> u64 {
    status_bytes("VmRSS:")
}

/// Every process's peak and resident memory now, bytes, in rank order, on every process (a
/// collective over `ranks`; this process's alone without them).
fn memory_per_process(ranks: Option<&dyn Transport>) -> Vec<[u64; 2]> {
    let mine = [peak_memory_bytes(), resident_memory_bytes()];
    let Some(ranks) = ranks else {
        return vec![mine];
    };
    let mut all = Vec::new();
    ranks.all_gather(&mine.map(|b| b as f64), &mut all);
    all.chunks_exact(2)
        .map(|w| [w[0] as u64, w[1] as u64])
        .collect()
}

/// The size `/proc/self/status` gives under `key`, bytes (0 where it is not there).
fn status_bytes(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with(key)).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<u64>().ok())
            })
        })
        .map_or(0, |kb| kb * 1024)
}

/// A pool of `threads` workers (0 = all cores).
fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, ModelError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ModelError::invalid("--threads", e.to_string()))
}

/// Builds the bench lattice and times `steps` steps on `threads` threads (0 = all cores),
/// after 5 warm-up steps; energies are measured every 100 steps as in a run. With `ranks`,
/// this rank's part of the step (`mpirun -n N ldem bench`): every rank steps its chunks and
/// exchanges the rest; the wall time is rank 0's.
pub fn run_bench(
    modules: [usize; 3],
    steps: u64,
    threads: usize,
    ranks: Option<Arc<dyn Transport>>,
) -> Result<BenchResult, ModelError> {
    let processes = ranks.as_ref().map_or(1, |r| r.size());
    // over several processes, built as a run's processes build it (`crate::parallel::held`, which
    // refuses a sweep that cannot be spread over them)
    let deck = bench_deck(modules);
    let model = match &ranks {
        Some(r) => crate::parallel::held::build_for_rank(&deck, r.as_ref())?,
        None => Model::build(&deck)?,
    };
    let pool = thread_pool(threads)?;
    let threads = pool.current_num_threads();
    let transport = ranks.clone();
    Ok(pool.install(|| {
        let mut solver = Solver::on_ranks(&model, &[], ranks);
        let mut state = State::new(&model);
        prestrain(&model, &mut state);
        let mut events = Vec::with_capacity(1 << 16);
        for _ in 0..5 {
            solver.step(&mut state, false, &mut events);
        }
        events.clear();
        let start = Instant::now();
        for s in 0..steps {
            solver.step(&mut state, s % 100 == 0, &mut events);
        }
        let wall = start.elapsed().as_secs_f64();
        let (bars_damaged, bars_broken) = solver.bar_counts(&state);
        let rate = model.bars() as f64 * steps as f64 / wall;
        let bpb = solver.bytes_per_bar_update();
        let peak = peak_memory_bytes();
        BenchResult {
            modules,
            nodes: model.nodes(),
            bars: model.bars(),
            steps,
            threads,
            wall_seconds: wall,
            bar_updates_per_second: rate,
            bytes_per_bar: bpb,
            traffic_gb_per_s: bpb * rate / 1e9,
            peak_memory_bytes: peak,
            peak_memory_per_bar: peak as f64 / model.bars() as f64,
            resident_memory_bytes: resident_memory_bytes(),
            memory_per_process: memory_per_process(transport.as_deref()),
            events: events.len(),
            bars_damaged,
            bars_broken,
            chunks: solver.chunks(),
            halo_bars: solver.halo_bars(),
            deferred_nodes: solver.deferred_nodes(),
            processes,
            bytes_across_cut_per_step: solver.bytes_sent()[0],
            bytes_gathered_per_step: solver.bytes_sent()[1],
        }
    }))
}

/// The result of timing the reference step.
#[derive(Clone, Debug, Serialize)]
pub struct ReferenceResult {
    /// Steps timed.
    pub steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the timed steps, s.
    pub wall_seconds: f64,
    /// Bars × steps / wall seconds.
    pub bar_updates_per_second: f64,
}

/// Times `steps` steps of [`ReferenceStep`] on the bench lattice, from the bench's initial
/// state, on `threads` threads (0 = all cores), after 5 warm-up steps.
pub fn run_reference(
    modules: [usize; 3],
    steps: u64,
    threads: usize,
) -> Result<ReferenceResult, ModelError> {
    let model = Model::build(&bench_deck(modules))?;
    let pool = thread_pool(threads)?;
    let threads = pool.current_num_threads();
    Ok(pool.install(|| {
        let mut step = ReferenceStep::new(&model);
        let mut state = State::new(&model);
        prestrain(&model, &mut state);
        for _ in 0..5 {
            step.step(&mut state);
        }
        let start = Instant::now();
        for _ in 0..steps {
            step.step(&mut state);
        }
        let wall = start.elapsed().as_secs_f64();
        ReferenceResult {
            steps,
            threads,
            wall_seconds: wall,
            bar_updates_per_second: model.bars() as f64 * steps as f64 / wall,
        }
    }))
}
