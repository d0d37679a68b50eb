//! Checkpoints of a run (`RUN_DIR/checkpoint.bin`, docs/files.md): everything the run loop
//! carries from one step to the next — the state of the lattice and the platens (with the
//! nodes their contact took on), the force
//! platens' last contact force, the load cells, the health monitor's largest work, the tallies
//! and peaks of the summary, the next snapshot — and how many rows each CSV file held, so that
//! `ldem run --resume` goes on from it and writes, bitwise, what the run would have written
//! had it not stopped. The file is little-endian binary behind a magic, a version and a
//! fingerprint of the model (deck, nodes, bars, step), and is replaced whole or not at all.
//! Each of its parts — the header, every piece of the state, the rest — ends in its CRC-32
//! (`crc32fast`, the IEEE polynomial), so that a changed byte is refused naming the part.
//!
//! The state of the lattice comes in *pieces*, one per rank of the run: the positions and
//! velocities of the nodes the rank integrates and the history of its bars
//! (`Solver::owned_nodes`, `Solver::owned_bars`). Rank 0's piece is in `checkpoint.bin`; rank
//! `k > 0` writes its own to `checkpoint.rank-k.SLOT.bin`, so no process gathers the state for a
//! checkpoint. The ranks write their pieces, agree that every piece is on disk, and only then
//! does rank 0 replace `checkpoint.bin`, which names the pieces' slot: the slot alternates
//! between 0 and 1 from one checkpoint to the next, so a run stopped while writing one keeps
//! the last whole checkpoint. The pieces tile the nodes and bars in order, so a run resumes
//! from them on any number of processes.

use crate::error::RunError;
use crate::model::Model;
use crate::parallel::ranks::Transport;
use crate::run::output::io_error;
use crate::solver::{Solver, State};
use ldem_format::files::{
    checkpoint_piece_path as piece_path, is_checkpoint_piece, CHECKPOINT_FILE as FILE,
};
use ldem_format::{ChannelPeak, EnergySummary};
use std::borrow::Borrow;
use std::fs::File;
use std::io::{BufReader, Read, Write};
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

const MAGIC: &[u8; 8] = b"LDEMCKPT";
const VERSION: u64 = 7;

/// Removes the checkpoint of `run_dir`: `checkpoint.bin` and every piece (a new run in the
/// folder, or a run that reached its end). Nothing else.
pub fn remove(run_dir: &Path) {
    let _ = std::fs::remove_file(run_dir.join(FILE));
    if let Ok(rd) = std::fs::read_dir(run_dir) {
        for e in rd.flatten() {
            if e.file_name().to_str().is_some_and(is_checkpoint_piece) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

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
/// observer's ([`crate::run::observers`]).
#[derive(Clone, Debug)]
pub struct Checkpoint<S: Borrow<State> = State> {
    /// The lattice and platens (a [`State`] when read, a borrowed one when written).
    pub state: S,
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
    /// Checkpoints taken in the run folder, this one included: its pieces are in slot
    /// `generation % 2`.
    pub generation: u64,
    /// Wall time of the time loop up to this checkpoint, s, over every `ldem run` that led to
    /// it (a resumed run adds its own).
    pub wall_seconds: f64,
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
    eat(fingerprinted_deck(model).as_bytes());
    eat(&(model.nodes() as u64).to_le_bytes());
    eat(&(model.bars() as u64).to_le_bytes());
    eat(&model.time_step.to_bits().to_le_bytes());
    eat(&model.steps.to_le_bytes());
    h
}

/// The deck as the fingerprint reads it: as written, but for how often the run checkpoints.
fn fingerprinted_deck(model: &Model) -> String {
    let mut deck = model.deck.clone();
    deck.output.checkpoint_every = 0.0;
    deck.to_toml()
}

/// Little-endian writer into `W`, streamed (no copy of the state is built), with the CRC-32 of
/// what it wrote since the last [`Out::seal`]; the first error of `W` is kept and returned by
/// [`Out::finish`].
struct Out<W: Write> {
    w: W,
    crc: crc32fast::Hasher,
    error: Option<std::io::Error>,
}

impl<W: Write> Out<W> {
    fn new(w: W) -> Self {
        Out {
            w,
            crc: crc32fast::Hasher::new(),
            error: None,
        }
    }
    /// Ends a part: writes the CRC-32 of what was written since the last seal.
    fn seal(&mut self) {
        let crc = std::mem::take(&mut self.crc).finalize();
        self.u64(crc as u64);
        self.crc = crc32fast::Hasher::new();
    }
    fn finish(self) -> std::io::Result<()> {
        self.error.map_or(Ok(()), Err)
    }
    fn bytes(&mut self, b: &[u8]) {
        if self.error.is_none() {
            self.crc.update(b);
            self.error = self.w.write_all(b).err();
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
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

/// Little-endian reader of a file, read as it is decoded (never held whole), that refuses to
/// read past its end, with the CRC-32 of what it read since the last [`In::sealed`]; the first
/// I/O error other than the end of the file is kept for the message.
struct In<R: Read> {
    r: R,
    crc: crc32fast::Hasher,
    error: Option<std::io::Error>,
}

impl<R: Read> In<R> {
    /// Exactly `out.len()` bytes into `out`.
    fn fill(&mut self, out: &mut [u8]) -> Option<()> {
        match self.r.read_exact(out) {
            Ok(()) => {
                self.crc.update(out);
                Some(())
            }
            Err(e) => {
                if e.kind() != std::io::ErrorKind::UnexpectedEof {
                    self.error.get_or_insert(e);
                }
                None
            }
        }
    }
    /// Whether the file ends here (a read error is kept, as by [`In::fill`]).
    fn at_end(&mut self) -> bool {
        let mut one = [0u8; 1];
        match self.r.read(&mut one) {
            Ok(n) => n == 0,
            Err(e) => {
                self.error.get_or_insert(e);
                false
            }
        }
    }
    fn u64(&mut self) -> Option<u64> {
        let mut b = [0u8; 8];
        self.fill(&mut b)?;
        Some(u64::from_le_bytes(b))
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_bits(self.u64()?))
    }
    fn f64s(&mut self, expect: usize) -> Option<Vec<f64>> {
        let mut v = vec![0.0; expect];
        self.f64s_into(&mut v)?;
        Some(v)
    }
    fn vec3s(&mut self, expect: usize) -> Option<Vec<[f64; 3]>> {
        let mut v = vec![[0.0; 3]; expect];
        self.vec3s_into(&mut v)?;
        Some(v)
    }
    /// What [`Out::f64s`] wrote of exactly `out.len()` numbers, read into `out` (no copy).
    fn f64s_into(&mut self, out: &mut [f64]) -> Option<()> {
        (self.u64()? as usize == out.len()).then_some(())?;
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        Some(())
    }
    /// `n` bytes read and dropped (a read error is kept, as by [`In::fill`]).
    fn skip(&mut self, mut n: usize) -> Option<()> {
        let mut scratch = [0u8; 4096];
        while n > 0 {
            let k = n.min(scratch.len());
            self.fill(&mut scratch[..k])?;
            n -= k;
        }
        Some(())
    }
    /// What [`Out::f64s`] wrote of exactly `n` numbers, of which those `at..at + out.len()` are
    /// read into `out` (no copy) and the others skipped.
    fn f64s_part_into(&mut self, n: usize, at: usize, out: &mut [f64]) -> Option<()> {
        (self.u64()? as usize == n && at + out.len() <= n).then_some(())?;
        self.skip(8 * at)?;
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        self.skip(8 * (n - at - out.len()))
    }
    /// What [`Out::vec3s`] wrote of exactly `out.len()` vectors, read into `out` (no copy).
    fn vec3s_into(&mut self, out: &mut [[f64; 3]]) -> Option<()> {
        self.f64s_into(out.as_flattened_mut())
    }
    /// Whether the part read since the last seal ends in its CRC-32 ([`Out::seal`]): `None` if
    /// the file ends first.
    fn sealed(&mut self) -> Option<bool> {
        let crc = std::mem::take(&mut self.crc).finalize();
        let stored = self.u64()?;
        self.crc = crc32fast::Hasher::new();
        Some(stored == crc as u64)
    }
    /// Reads the seal of the part `part`: the error of a damaged one (a changed byte) or of a
    /// file that ends first.
    fn check_seal(&mut self, path: &Path, part: &str) -> Result<(), RunError> {
        match self.sealed() {
            Some(true) => Ok(()),
            Some(false) => Err(io_error(
                path,
                std::io::Error::other(format!(
                    "the checkpoint is damaged: the checksum of {part} does not match what \
                     was written (a byte changed on disk); it cannot be resumed — run the deck \
                     again without --resume"
                )),
            )),
            None => Err(self.failure(path, "the checkpoint is truncated or damaged")),
        }
    }
    /// The error of a file that could not be decoded: its I/O error if reading failed, else
    /// `what`.
    fn failure(&mut self, path: &Path, what: &str) -> RunError {
        let e = (self.error.take()).unwrap_or_else(|| std::io::Error::other(what.to_string()));
        io_error(path, e)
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

    /// Writes this rank's piece (a rank above 0 of `solver`'s) of `state` for checkpoint
    /// `generation`: the nodes and bars it integrates, whole or not at all.
    pub fn write_piece(
        model: &Model,
        run_dir: &Path,
        state: &State,
        solver: &Solver,
        generation: u64,
    ) -> Result<(), RunError> {
        let own = own_piece(solver);
        let [rank, _] = solver.rank_of();
        let path = piece_path(run_dir, rank, generation % 2);
        ldem_vtk::replace::replace_with(&path, |w| {
            let mut o = Out::new(w);
            header(&mut o, model, state.step, generation);
            o.u64(rank as u64);
            encode_piece(&mut o, model, state, own);
            o.seal();
            o.finish()
        })
        .map_err(|e| io_error(&path, e))
    }

    /// Reads the checkpoint of `run_dir` for `model` (`checkpoint.bin` and the pieces it names,
    /// whatever the number of processes that wrote them), with one clear message when there is
    /// none, a piece is missing, or it is not one of this model.
    pub fn read(model: &Model, run_dir: &Path, channels: usize) -> Result<Checkpoint, RunError> {
        let path = run_dir.join(FILE);
        let mut r = open(&path, &no_checkpoint(run_dir))?;
        let [step, generation] = read_header(&mut r, model, &path)?;
        let damaged = "the checkpoint is truncated or damaged";
        let pieces = r.u64().ok_or_else(|| r.failure(&path, damaged))?;
        let mut state = State::new(model);
        state.step = step;
        let at = decode_piece(&mut r, model, &mut state, [0, 0]);
        let mut at = at.ok_or_else(|| r.failure(&path, damaged))?;
        r.check_seal(&path, "process 0's piece of the state")?;
        let c = decode(&mut r, model, channels, state, generation);
        let mut c = c.ok_or_else(|| r.failure(&path, damaged))?;
        r.check_seal(&path, "the run's tallies (after the state)")?;
        if !r.at_end() {
            return Err(r.failure(
                &path,
                "the checkpoint is truncated or damaged: longer than what it holds",
            ));
        }
        for rank in 1..pieces as usize {
            at = read_piece(model, run_dir, rank, &mut c.state, at, generation)?;
        }
        if at != [model.nodes(), model.bars()] {
            let what = "the pieces of the checkpoint do not cover the model's nodes and bars";
            return Err(io_error(&path, std::io::Error::other(what)));
        }
        Ok(c)
    }
}

impl<S: Borrow<State>> Checkpoint<S> {
    /// Writes `run_dir/checkpoint.bin` whole or not at all: rank 0's piece of the state (the
    /// nodes and bars `solver` integrates) and everything else, for a run over as many ranks
    /// as `solver`'s, whose other pieces are on disk already ([`Checkpoint::write_piece`]).
    pub fn write(&self, model: &Model, run_dir: &Path, solver: &Solver) -> Result<(), RunError> {
        let (own, [_, pieces]) = (own_piece(solver), solver.rank_of());
        let s = self.state.borrow();
        let path = run_dir.join(FILE);
        ldem_vtk::replace::replace_with(&path, |w| {
            let mut o = Out::new(w);
            header(&mut o, model, s.step, self.generation);
            o.u64(pieces as u64);
            encode_piece(&mut o, model, s, own);
            o.seal();
            self.encode_rest(&mut o);
            o.seal();
            o.finish()
        })
        .map_err(|e| io_error(&path, e))
    }

    /// Everything of `checkpoint.bin` after rank 0's piece (what [`decode`] reads).
    fn encode_rest(&self, o: &mut Out<impl Write>) {
        let s = self.state.borrow();
        o.f64(s.time);
        o.f64(s.external_work);
        o.f64(s.damping_energy);
        o.f64s(s.platen_u.iter().copied());
        o.f64s(s.platen_v.iter().copied());
        o.f64s(s.platen_tilt.as_flattened().iter().copied());
        o.f64s(s.platen_spin.as_flattened().iter().copied());
        o.f64s(s.servo_error_integral.iter().copied());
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
        o.f64(self.wall_seconds);
    }
}

/// Whether every rank's part of checkpoint `generation` is on disk, after each wrote it
/// (`written`: this rank's result — its piece, or on rank 0 the flush of the CSV files that the
/// checkpoint counts the rows of). Every rank calls it at the same step, so that a failure on
/// one stops them all: with its own error on the rank that failed, and on the others one that
/// names that process, its file and the cause. Rank 0 writes `checkpoint.bin` only after it.
pub fn pieces_written(
    solver: &mut Solver,
    run_dir: &Path,
    generation: u64,
    written: Result<(), RunError>,
) -> Result<(), RunError> {
    let first = solver.first_failure(written.as_ref().err().map(RunError::os_code));
    written?;
    let Some((k, code)) = first else {
        return Ok(());
    };
    let [_, size] = solver.rank_of();
    let (path, what) = match k {
        0 => (run_dir.to_path_buf(), "its CSV files before checkpoint"),
        _ => (
            piece_path(run_dir, k, generation % 2),
            "its piece of checkpoint",
        ),
    };
    let cause = std::io::Error::from_raw_os_error(code);
    let hint = match cause.kind() {
        std::io::ErrorKind::NotFound => {
            "; the run folder must be on a file system that every process reaches"
        }
        _ => "",
    };
    let cause = match code {
        0 => "an error".to_string(),
        _ => cause.to_string(),
    };
    Err(io_error(
        &path,
        std::io::Error::other(format!(
            "process {k} of {size} could not write {what} {generation} ({cause}){hint}; an \
             earlier checkpoint, if any, is kept"
        )),
    ))
}

/// The nodes and bars whose state is this rank's piece: those `solver` integrates.
fn own_piece(solver: &Solver) -> [Range<usize>; 2] {
    [solver.owned_nodes(), solver.owned_bars()]
}

/// What begins the file of a checkpoint and of each of its pieces: the magic, the version, the
/// model's fingerprint, the step, the checkpoint's generation and the deck the fingerprint
/// read (its length and text: what a refused resume compares its own deck with).
fn header(o: &mut Out<impl Write>, model: &Model, step: u64, generation: u64) {
    o.bytes(MAGIC);
    o.u64(VERSION);
    o.u64(fingerprint(model));
    o.u64(step);
    o.u64(generation);
    let deck = fingerprinted_deck(model);
    o.u64(deck.len() as u64);
    o.bytes(deck.as_bytes());
    o.seal();
}

/// Reads [`header`] of `path`: the step and the generation, or why the file is not of this
/// model.
fn read_header(r: &mut In<impl Read>, model: &Model, path: &Path) -> Result<[u64; 2], RunError> {
    let mut magic = [0u8; 8];
    if r.fill(&mut magic).is_none() || &magic != MAGIC || r.u64() != Some(VERSION) {
        return Err(r.failure(path, "not a checkpoint of this version of ldem"));
    }
    let deck = |r: &mut In<_>| {
        let len = r.u64().filter(|&n| n <= crate::deck::MAX_INPUT_BYTES)?;
        let mut text = vec![0; len as usize];
        r.fill(&mut text)?;
        Some(String::from_utf8_lossy(&text).into_owned())
    };
    let (Some(print), Some(step), Some(generation)) = (r.u64(), r.u64(), r.u64()) else {
        return Err(r.failure(path, "the checkpoint is truncated or damaged"));
    };
    let Some(deck) = deck(r) else {
        return Err(r.failure(path, "the checkpoint is truncated or damaged"));
    };
    r.check_seal(path, "its header")?;
    if print != fingerprint(model) {
        return Err(r.failure(path, &of_another_deck(model, &deck)));
    }
    Ok([step, generation])
}

/// Why a checkpoint of another fingerprint, taken of the deck `taken_of`, is not this
/// model's: the keys in which this model's deck differs from it (but for
/// `output.checkpoint_every`, which a resume may change), or, when none does, a model built
/// otherwise from the same deck.
fn of_another_deck(model: &Model, taken_of: &str) -> String {
    let keys = crate::deck::changed_keys(taken_of, &fingerprinted_deck(model));
    match keys {
        Some(k) if !k.is_empty() => format!(
            "the checkpoint is of another deck or model: {} differ from the deck it was \
             taken of; resume with that deck (the run folder's deck.toml as the run wrote \
             it) and the same --set overrides",
            k.join(", ")
        ),
        _ => "the checkpoint is of another deck or model: the deck is the one it was taken \
              of, but the model built from it differs (its nodes, bars or time step: another \
              version of ldem?)"
            .into(),
    }
}

/// Why there is no checkpoint in `run_dir` to resume from, and what to do instead.
fn no_checkpoint(run_dir: &Path) -> String {
    let ended = ldem_format::Summary::read(run_dir).is_ok_and(|s| s.completed);
    if ended {
        format!(
            "no checkpoint to resume from: the run ended (summary.json says completed); an AE \
             analysis or report it lacks is made by `ldem ae analyze {0}` and `ldem report {0}`",
            run_dir.display()
        )
    } else {
        "no checkpoint to resume from: the run stopped before its first checkpoint (one is \
         taken every output.checkpoint_every seconds of wall time and when the run is \
         interrupted); run the deck again without --resume"
            .into()
    }
}

/// A rank's piece of the state: its nodes and bars (numbered among all), their positions,
/// velocities, largest strains and bar states.
fn encode_piece(
    o: &mut Out<impl Write>,
    model: &Model,
    s: &State,
    [nodes, bars]: [Range<usize>; 2],
) {
    for v in [nodes.start, nodes.end, bars.start, bars.end] {
        o.u64(v as u64);
    }
    o.vec3s(&s.x[nodes.clone()]);
    o.vec3s(&s.v[nodes]);
    let local = model.local_bars(bars);
    o.f64s(s.max_strain[local.clone()].iter().copied());
    o.u64(local.len() as u64);
    o.bytes(&s.bar_state[local]);
}

/// Reads into `s` a piece that starts at node and bar `from`; returns where the next begins.
/// Of its bars, those `model` holds go into `s` (all of them, but on a process of a run over
/// several: `crate::parallel::held`).
fn decode_piece(
    r: &mut In<impl Read>,
    model: &Model,
    s: &mut State,
    from: [usize; 2],
) -> Option<[usize; 2]> {
    let [n0, n1, b0, b1] = [r.u64()?, r.u64()?, r.u64()?, r.u64()?].map(|v| v as usize);
    let fits = [n0, b0] == from && n0 <= n1 && n1 <= s.x.len() && b0 <= b1;
    (fits && b1 <= model.bars()).then_some(())?;
    r.vec3s_into(&mut s.x[n0..n1])?;
    r.vec3s_into(&mut s.v[n0..n1])?;
    // the piece's bars that this process holds go into its arrays, in place; the others are
    // skipped
    let held = model.held_bars();
    let start = b0.max(held.start).min(b1);
    let end = b1.min(held.end).max(start);
    let local = model.local_bars(start..end);
    let (before, after) = (start - b0, b1 - end);
    r.f64s_part_into(b1 - b0, before, &mut s.max_strain[local.clone()])?;
    (r.u64()? as usize == b1 - b0).then_some(())?;
    r.skip(before)?;
    r.fill(&mut s.bar_state[local])?;
    r.skip(after)?;
    Some([n1, b1])
}

/// A reader of `path`, or an error that says `missing` when there is no such file.
fn open(path: &Path, missing: &str) -> Result<In<BufReader<File>>, RunError> {
    let file = File::open(path).map_err(|e| {
        let why = if e.kind() == std::io::ErrorKind::NotFound {
            std::io::Error::other(missing.to_string())
        } else {
            e
        };
        io_error(path, why)
    })?;
    Ok(In {
        r: BufReader::new(file),
        crc: crc32fast::Hasher::new(),
        error: None,
    })
}

/// Reads rank `rank`'s piece of checkpoint `generation` into `state`, from node and bar `from`;
/// returns where the next begins.
fn read_piece(
    model: &Model,
    run_dir: &Path,
    rank: usize,
    state: &mut State,
    from: [usize; 2],
    generation: u64,
) -> Result<[usize; 2], RunError> {
    let path = piece_path(run_dir, rank, generation % 2);
    let missing = format!(
        "a piece of the checkpoint is missing: {FILE} was written by a run over several \
         processes, each of which wrote a piece beside it; resume from the whole run folder"
    );
    let mut r = open(&path, &missing)?;
    let bad = |what: &str| io_error(&path, std::io::Error::other(what.to_string()));
    let [step, g] = read_header(&mut r, model, &path)?;
    let of = r.u64();
    if [step, g] != [state.step, generation] || of != Some(rank as u64) {
        return Err(bad(&format!(
            "this piece is not the one {FILE} names: it is of checkpoint {g} at step {step}, \
             written by process {of:?}, where {FILE} is checkpoint {generation} at step {} and \
             wants process {rank}'s",
            state.step
        )));
    }
    let damaged = "the piece of the checkpoint is truncated or damaged";
    let at = decode_piece(&mut r, model, state, from).ok_or_else(|| r.failure(&path, damaged))?;
    r.check_seal(&path, &format!("process {rank}'s piece of the state"))?;
    if !r.at_end() {
        return Err(r.failure(
            &path,
            "the piece of the checkpoint is truncated or damaged: longer than what it holds",
        ));
    }
    Ok(at)
}

/// The rest of `checkpoint.bin` after rank 0's piece, into a checkpoint of `state`.
fn decode(
    r: &mut In<impl Read>,
    model: &Model,
    channels: usize,
    mut state: State,
    generation: u64,
) -> Option<Checkpoint> {
    let (nn, np) = (model.nodes(), model.platens.len());
    state.time = r.f64()?;
    state.external_work = r.f64()?;
    state.damping_energy = r.f64()?;
    state.platen_u = r.f64s(np)?;
    state.platen_v = r.f64s(np)?;
    state.platen_tilt = pairs(r.f64s(2 * np)?);
    state.platen_spin = pairs(r.f64s(2 * np)?);
    state.servo_error_integral = r.f64s(np)?;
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
    let wall_seconds = r.f64()?;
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
        generation,
        wall_seconds,
    })
}

/// `[a, b, c, d, …]` as `[[a, b], [c, d], …]`.
fn pairs(v: Vec<f64>) -> Vec<[f64; 2]> {
    v.chunks_exact(2).map(|p| [p[0], p[1]]).collect()
}
