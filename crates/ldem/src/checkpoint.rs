//! Checkpoints of a run (`RUN_DIR/checkpoint.bin`, docs/files.md): everything the run loop
//! carries from one step to the next — the state of the lattice and the platens (with the
//! nodes their contact took on), the force
//! platens' last contact force, the load cells, the health monitor's largest work, the tallies
//! and peaks of the summary, the next snapshot — and how many rows each CSV file held, so that
//! `ldem run --resume` goes on from it and writes, bitwise, what the run would have written
//! had it not stopped. The file is little-endian binary behind a magic, a version and a
//! fingerprint of the model (deck, nodes, bars, step), and is replaced whole or not at all.

use crate::error::RunError;
use crate::model::Model;
use crate::output::io_error;
use crate::ranks::Transport;
use crate::run::{ChannelPeak, EnergySummary};
use crate::solver::{Solver, State};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const MAGIC: &[u8; 8] = b"LDEMCKPT";
const VERSION: u64 = 3;

/// The file name in the run folder.
pub const FILE: &str = "checkpoint.bin";

/// The counts of the bar events so far (the events observer's state).
#[derive(Clone, Copy, Debug, Default)]
pub struct EventCounts {
    /// Bars damaged and not broken.
    pub damaged: usize,
    /// Bars broken.
    pub broken: usize,
    /// Damage events so far.
    pub damage_events: usize,
    /// Rupture events so far.
    pub rupture_events: usize,
}

/// The energy balance over the history rows so far (the history observer's state).
#[derive(Clone, Debug, Default)]
pub struct EnergyTally {
    /// Worst balance residual, J.
    pub worst_residual: f64,
    /// Largest external work, J.
    pub max_work: f64,
    /// The energies of the last row.
    pub last: EnergySummary,
}

/// A checkpoint: taken at the start of a step, before it is made; the solver's state and each
/// observer's ([`crate::observers`]).
#[derive(Clone, Debug)]
pub struct Checkpoint {
    /// The lattice and platens.
    pub state: State,
    /// Each platen's contact force of the last step, N.
    pub platen_force: Vec<[f64; 3]>,
    /// Each seated platen's moment of the last step about its axes, N·m.
    pub platen_moment: Vec<[f64; 2]>,
    /// The health monitor's largest work, J.
    pub largest_work: f64,
    /// The events observer.
    pub counts: EventCounts,
    /// The peaks observer: the peak of each channel, and the load cells (running sums, steps
    /// in them, last means).
    pub peaks: Vec<ChannelPeak>,
    /// See `peaks`.
    pub cells: (Vec<[f64; 3]>, u32, Vec<[f64; 3]>),
    /// The history observer.
    pub energy: EnergyTally,
    /// The snapshot schedule: the next snapshot, and those written.
    pub next_snap: u64,
    /// See `next_snap`.
    pub snapshots: u64,
    /// Data rows of `history.csv`, `events.csv`, `sensors.csv`.
    pub rows: [u64; 3],
}

/// FNV-1a over the deck as written (but for how often it checkpoints), the model's size and its
/// step: a checkpoint resumes only the model it was taken of.
pub fn fingerprint(model: &Model) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    };
    let mut deck = model.deck.clone();
    deck.output.checkpoint_every = 0.0;
    eat(deck.to_toml().as_bytes());
    eat(&(model.nodes() as u64).to_le_bytes());
    eat(&(model.bars() as u64).to_le_bytes());
    eat(&model.time_step.to_bits().to_le_bytes());
    eat(&model.steps.to_le_bytes());
    h
}

/// Little-endian writer.
struct Out(Vec<u8>);

impl Out {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn f64s(&mut self, v: impl ExactSizeIterator<Item = f64>) {
        self.u64(v.len() as u64);
        v.for_each(|x| self.f64(x));
    }
    fn vec3s(&mut self, v: &[[f64; 3]]) {
        self.u64(3 * v.len() as u64);
        v.iter().flatten().for_each(|&x| self.f64(x));
    }
}

/// Little-endian reader that refuses to read past the end.
struct In<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl In<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.bytes.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_bits(self.u64()?))
    }
    fn f64s(&mut self, expect: usize) -> Option<Vec<f64>> {
        let n = self.u64()? as usize;
        (n == expect).then_some(())?;
        (0..n).map(|_| self.f64()).collect()
    }
    fn vec3s(&mut self, expect: usize) -> Option<Vec<[f64; 3]>> {
        let flat = self.f64s(3 * expect)?;
        Some(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }
}

impl Checkpoint {
    /// The solver of the state it holds (on `ranks`, none for one process), with the platens'
    /// contact forces of its last step, which the next step's force platens read.
    pub fn solver<'m>(&self, model: &'m Model, ranks: Option<Arc<dyn Transport>>) -> Solver<'m> {
        let mut solver = Solver::on_ranks(model, &self.state.platen_added, ranks);
        solver.measures.platen_force = self.platen_force.clone();
        solver.measures.platen_moment = self.platen_moment.clone();
        solver
    }

    /// Writes `run_dir/checkpoint.bin` whole or not at all.
    pub fn write(&self, model: &Model, run_dir: &Path) -> Result<(), RunError> {
        let s = &self.state;
        let mut o = Out(Vec::with_capacity(
            64 + 56 * s.x.len() + 9 * s.max_strain.len(),
        ));
        o.0.extend_from_slice(MAGIC);
        o.u64(VERSION);
        o.u64(fingerprint(model));
        o.u64(s.step);
        o.f64(s.time);
        o.vec3s(&s.x);
        o.vec3s(&s.v);
        o.f64s(s.max_strain.iter().copied());
        o.u64(s.bar_state.len() as u64);
        o.0.extend_from_slice(&s.bar_state);
        o.f64(s.external_work);
        o.f64(s.damping_energy);
        o.f64s(s.platen_u.iter().copied());
        o.f64s(s.platen_v.iter().copied());
        o.f64s(s.platen_tilt.as_flattened().iter().copied());
        o.f64s(s.platen_spin.as_flattened().iter().copied());
        for added in &s.platen_added {
            o.u64(added.len() as u64);
            added.iter().for_each(|&n| o.u64(n as u64));
        }
        s.contact_due.iter().for_each(|&d| o.u64(d));
        o.vec3s(&self.platen_force);
        o.f64s(self.platen_moment.as_flattened().iter().copied());
        o.vec3s(&self.cells.0);
        o.u64(self.cells.1 as u64);
        o.vec3s(&self.cells.2);
        o.f64(self.largest_work);
        let c = &self.counts;
        for v in [c.damaged, c.broken, c.damage_events, c.rupture_events] {
            o.u64(v as u64);
        }
        o.u64(self.peaks.len() as u64);
        for p in &self.peaks {
            o.f64(p.peak_force_n);
            o.f64(p.peak_time_s);
            o.f64(p.displacement_at_peak_m);
        }
        o.u64(self.next_snap);
        o.f64(self.energy.worst_residual);
        o.f64(self.energy.max_work);
        let e = &self.energy.last;
        for v in [
            e.external_work_j,
            e.kinetic_j,
            e.elastic_j,
            e.damping_j,
            e.damage_j,
        ] {
            o.f64(v);
        }
        self.rows.iter().for_each(|&r| o.u64(r));
        o.u64(self.snapshots);
        let path = run_dir.join(FILE);
        ldem_vtk::replace::replace(&path, &o.0).map_err(|e| io_error(&path, e))
    }

    /// Reads the checkpoint of `run_dir` for `model`, with one clear message when there is
    /// none or it is not one of this model.
    pub fn read(model: &Model, run_dir: &Path, channels: usize) -> Result<Checkpoint, RunError> {
        let path = run_dir.join(FILE);
        let bytes = std::fs::read(&path).map_err(|e| {
            let why = if e.kind() == std::io::ErrorKind::NotFound {
                std::io::Error::other(
                    "no checkpoint to resume from: the run ended, or it stopped before its \
                     first checkpoint (ldem run --checkpoint-every sets how often they are taken)",
                )
            } else {
                e
            };
            io_error(&path, why)
        })?;
        let bad = |what: &str| io_error(&path, std::io::Error::other(what.to_string()));
        let mut r = In {
            bytes: &bytes,
            at: 0,
        };
        if r.take(8) != Some(MAGIC.as_slice()) || r.u64() != Some(VERSION) {
            return Err(bad("not a checkpoint of this version of ldem"));
        }
        if r.u64() != Some(fingerprint(model)) {
            return Err(bad(
                "the checkpoint is of another deck or model: resume with the deck.toml of the \
                 run folder and the same --set overrides",
            ));
        }
        decode(&mut r, model, channels).ok_or_else(|| bad("the checkpoint is truncated or damaged"))
    }

    /// The path of the checkpoint of `run_dir`.
    pub fn path(run_dir: &Path) -> PathBuf {
        run_dir.join(FILE)
    }
}

fn decode(r: &mut In, model: &Model, channels: usize) -> Option<Checkpoint> {
    let (nn, nb, np) = (model.nodes(), model.bars(), model.platens.len());
    let mut state = State::new(model);
    state.step = r.u64()?;
    state.time = r.f64()?;
    state.x = r.vec3s(nn)?;
    state.v = r.vec3s(nn)?;
    state.max_strain = r.f64s(nb)?;
    (r.u64()? as usize == nb).then_some(())?;
    state.bar_state = r.take(nb)?.to_vec();
    state.external_work = r.f64()?;
    state.damping_energy = r.f64()?;
    state.platen_u = r.f64s(np)?;
    state.platen_v = r.f64s(np)?;
    state.platen_tilt = pairs(r.f64s(2 * np)?);
    state.platen_spin = pairs(r.f64s(2 * np)?);
    for added in state.platen_added.iter_mut() {
        let len = r.u64()? as usize;
        (len <= nn).then_some(())?;
        *added = (0..len)
            .map(|_| r.u64().filter(|&n| (n as usize) < nn).map(|n| n as u32))
            .collect::<Option<Vec<u32>>>()?;
        added.windows(2).all(|w| w[0] < w[1]).then_some(())?;
    }
    for due in state.contact_due.iter_mut() {
        *due = r.u64()?;
    }
    let platen_force = r.vec3s(np)?;
    let platen_moment = pairs(r.f64s(2 * np)?);
    let cells = (r.vec3s(np)?, r.u64()? as u32, r.vec3s(np)?);
    let largest_work = r.f64()?;
    let counts = EventCounts {
        damaged: r.u64()? as usize,
        broken: r.u64()? as usize,
        damage_events: r.u64()? as usize,
        rupture_events: r.u64()? as usize,
    };
    (r.u64()? as usize == channels).then_some(())?;
    let mut peaks = Vec::with_capacity(channels);
    for _ in 0..channels {
        peaks.push(ChannelPeak {
            peak_force_n: r.f64()?,
            peak_time_s: r.f64()?,
            displacement_at_peak_m: r.f64()?,
        });
    }
    let next_snap = r.u64()?;
    let (worst_residual, max_work) = (r.f64()?, r.f64()?);
    let last = EnergySummary {
        external_work_j: r.f64()?,
        kinetic_j: r.f64()?,
        elastic_j: r.f64()?,
        damping_j: r.f64()?,
        damage_j: r.f64()?,
        balance_error: 0.0,
    };
    let rows = [r.u64()?, r.u64()?, r.u64()?];
    let snapshots = r.u64()?;
    (r.at == r.bytes.len()).then_some(())?;
    Some(Checkpoint {
        state,
        platen_force,
        platen_moment,
        largest_work,
        counts,
        peaks,
        cells,
        energy: EnergyTally {
            worst_residual,
            max_work,
            last,
        },
        next_snap,
        snapshots,
        rows,
    })
}

/// `[a, b, c, d, …]` as `[[a, b], [c, d], …]`.
fn pairs(v: Vec<f64>) -> Vec<[f64; 2]> {
    v.chunks_exact(2).map(|p| [p[0], p[1]]).collect()
}
