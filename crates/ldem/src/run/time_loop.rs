//! The run loop: steps the model, feeds the observers at their cadence (history, events,
//! sensors, snapshots, peaks per channel, failure; `crate::run::observers`), takes checkpoints,
//! stops at the end, at failure, on interrupt or instability, and writes `summary.json`. The
//! folder layout is docs/files.md's.

use crate::error::RunError;
use crate::model::derived::derived_model;
use crate::model::Model;
use crate::run::checkpoint::Checkpoint;
use crate::run::control::Control;
use crate::run::lock::FolderLock;
use crate::run::observers::{Failure, Observers, Peaks};
use crate::run::options::{solver_of, Progress, RunOptions};
use crate::run::output::{io_error, renormalise_events};
use crate::run::summary::{write_summary, Stop};
use crate::solver::{BarEvent, Solver, State};
use ldem_format::Summary;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// Runs the model and writes the run folder `out`. `progress` is called about twice a second.
pub fn run(
    model: &Model,
    out: &Path,
    options: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<Summary, RunError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()
        .map_err(|e| io_error(out, std::io::Error::other(e.to_string())))?;
    let threads = pool.current_num_threads();
    match &options.ranks {
        Some(r) if r.rank() != 0 => {
            pool.install(|| crate::run::follow::follow(model, out, options))
        }
        _ => {
            let lock = (!options.folder_locked)
                .then(|| FolderLock::take(out, "a run"))
                .transpose()?;
            let took_over = lock.as_ref().and_then(FolderLock::taken_over_message);
            let run = || run_in_pool(model, out, options, threads, took_over, progress);
            pool.install(run)
        }
    }
}

/// Makes the run folder ready: for a new run, creates it and removes what an earlier run wrote
/// there under ldem's names; writes `deck.toml`, `model.json` and the placeholder
/// `summary.json` (its warnings the model's and `took_over`, the lock taken over), which it
/// returns.
fn open_folder(
    model: &Model,
    out: &Path,
    options: &RunOptions,
    threads: usize,
    took_over: Option<String>,
) -> Result<Summary, RunError> {
    if !options.resume {
        std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
        // A folder reused for a new run loses what an earlier run wrote beside the new
        // results: its snapshots, report and checkpoint, by their names, and nothing else.
        crate::run::output::remove_own_files(out)?;
        crate::run::checkpoint::remove(out);
    }
    let deck = &model.deck;
    let write = |name: &str, text: String| {
        let p = out.join(name);
        ldem_vtk::replace::replace(&p, text.as_bytes()).map_err(|e| io_error(&p, e))
    };
    write("deck.toml", deck.to_toml())?;
    write(
        "model.json",
        serde_json::to_string_pretty(&derived_model(model).to_json()).unwrap_or_default(),
    )?;
    let summary = Summary {
        format_version: ldem_format::FORMAT_VERSION.into(),
        title: deck.title.clone(),
        time_step_s: model.time_step,
        threads,
        processes: options.ranks.as_ref().map_or(1, |r| r.size()),
        nodes: model.nodes(),
        bars: model.bars(),
        stopped_by: "interrupt".into(),
        t_norm_reference: "duration".into(),
        t_norm_reference_s: deck.solver.duration,
        warnings: model.warnings.iter().cloned().chain(took_over).collect(),
        ..Default::default()
    };
    write_summary(&summary, out)?;
    Ok(summary)
}

/// Rank 0's run, or that of one process: the run folder opened, the time loop, the folder
/// closed.
fn run_in_pool(
    model: &Model,
    out: &Path,
    options: &RunOptions,
    threads: usize,
    took_over: Option<String>,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<Summary, RunError> {
    let channels = Peaks::names(model).len();
    let resumed = if options.resume {
        Some(Checkpoint::read(model, out, channels)?)
    } else {
        None
    };
    let solver = solver_of(model, resumed.as_ref(), options)?;
    let mut summary = open_folder(model, out, options, threads, took_over)?;
    let ran = step_and_close(model, out, options, solver, resumed, &mut summary, progress);
    if let Err(e @ RunError::Io { .. }) = &ran {
        // a file that could not be written stops the run: the summary says which, and why
        summary.stopped_by = "io_error".into();
        summary.error = Some(e.to_string());
        summary.completed = false;
        let _ = write_summary(&summary, out);
    }
    ran.map(|_| summary)
}

/// The time loop of a run whose folder is open, from the start or from `resumed`, and the
/// folder closed; on an error, `summary` holds the steps made.
fn step_and_close(
    model: &Model,
    out: &Path,
    options: &RunOptions,
    solver: Solver,
    resumed: Option<Checkpoint>,
    summary: &mut Summary,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<(), RunError> {
    let obs = Observers::open(model, out, resumed.as_ref())?;
    let mut run = TimeLoop::new(model, out, options, solver, obs, resumed);
    let stop = run.steps(summary, progress).inspect_err(|_| {
        summary.steps = run.state.step;
        summary.simulated_time_s = run.state.time;
    })?;
    // the other ranks send their parts of the last snapshot (close_folder) and stop
    Control::stop(stop, run.obs.snapshots.writer.is_some()).send(&options.ranks);
    let flushed = run.obs.flush();
    let wall = run.wall();
    summary.bar_updates_per_second = model.bars() as f64 * run.state.step as f64 / wall.max(1e-9);
    summary.wall_seconds = wall;
    summary.failure_time_s = run.failure_time;
    let TimeLoop {
        state,
        mut solver,
        obs,
        ..
    } = run;
    let closed = close_folder(model, out, &state, &mut solver, obs, summary, stop);
    flushed.and(closed)
}

/// The warnings of the platens that never touched the body: their load cell read 0 N at every
/// history row of the run.
fn untouched_platens(model: &Model, summary: &Summary) -> Vec<String> {
    let untouched = |name: &String| summary.channels.get(name).map(|c| c.peak_force_n) == Some(0.0);
    (model.platens.iter())
        .filter(|p| untouched(&p.name))
        .map(|p| {
            format!(
                "platen {} never touched the body in the run: its force stayed 0 N to the end \
                 ({:.4e} s)",
                p.name, summary.simulated_time_s
            )
        })
        .collect()
}

/// What the time loop of rank 0 (or of one process) carries from step to step.
struct TimeLoop<'m, 'o> {
    model: &'m Model,
    out: &'o Path,
    options: &'o RunOptions,
    solver: Solver<'m>,
    state: State,
    obs: Observers,
    failure: Failure,
    /// The bar events of the step being made.
    events: Vec<BarEvent>,
    /// Checkpoints taken in the run folder so far.
    checkpoints: u64,
    /// The time loop's wall time in the runs before a resume, s.
    wall_before: f64,
    start: Instant,
    last_progress: Instant,
    last_checkpoint: Instant,
    failure_time: Option<f64>,
    /// Once the run has decided to stop (interrupt, failure), it takes one more step that
    /// measures its energies, unless the step that decided was one: history.csv and the
    /// summary then end on the state the run stops in.
    finishing: Option<Stop>,
}

impl<'m, 'o> TimeLoop<'m, 'o> {
    /// The loop at the start of a run, or at the checkpoint `resumed`.
    fn new(
        model: &'m Model,
        out: &'o Path,
        options: &'o RunOptions,
        solver: Solver<'m>,
        obs: Observers,
        resumed: Option<Checkpoint>,
    ) -> Self {
        let checkpoints = resumed.as_ref().map_or(0, |c| c.generation);
        let wall_before = resumed.as_ref().map_or(0.0, |c| c.wall_seconds);
        let state = resumed.map_or_else(|| State::new(model), |c| c.state);
        let failure = Failure::new(model, &obs.peaks.names);
        TimeLoop {
            model,
            out,
            options,
            solver,
            state,
            obs,
            failure,
            events: Vec::with_capacity(1024),
            checkpoints,
            wall_before,
            start: Instant::now(),
            last_progress: Instant::now(),
            last_checkpoint: Instant::now(),
            failure_time: None,
            finishing: None,
        }
    }

    /// The time loop's wall time so far, over every run that led to this one, s.
    fn wall(&self) -> f64 {
        self.wall_before + self.start.elapsed().as_secs_f64()
    }

    /// Steps to the end of the run, or until it stops: why it stopped.
    fn steps(
        &mut self,
        summary: &mut Summary,
        progress: &mut (dyn FnMut(&Progress) + Send),
    ) -> Result<Stop, RunError> {
        let first_step = self.state.step;
        for s in first_step..self.model.steps {
            if let Some(stop) = self.step(s, summary)? {
                return Ok(stop);
            }
            self.report(s, first_step, progress);
        }
        Ok(self.finishing.unwrap_or(Stop::Duration))
    }

    /// Step `s`, with a checkpoint before it when one is due, and what the observers take of
    /// it; why the run stops after it, if it does (an instability goes into `summary`).
    fn step(&mut self, s: u64, summary: &mut Summary) -> Result<Option<Stop>, RunError> {
        let model = self.model;
        let output = &model.deck.output;
        let interrupted = self.finishing.is_none()
            && (self.options.interrupt.as_ref()).is_some_and(|f| f.load(Ordering::Relaxed));
        // A checkpoint is of the state before step s, with every row before it on disk.
        let every = output.checkpoint_every;
        let checkpoint = every > 0.0
            && self.finishing.is_none()
            && (interrupted || self.last_checkpoint.elapsed().as_secs_f64() >= every);
        if interrupted {
            self.finishing = Some(Stop::Interrupt);
        }
        let measure = s.is_multiple_of(output.history_every as u64)
            || s + 1 == model.steps
            || self.finishing.is_some();
        let snapshot = self.obs.snapshots.written_before(model, s);
        // rank 0 decides; the other ranks step, send it their parts of a snapshot's arrays,
        // and write their pieces of a checkpoint
        let generation = if checkpoint { self.checkpoints + 1 } else { 0 };
        Control::step(measure, snapshot, generation).send(&self.options.ranks);
        if checkpoint {
            self.checkpoint(generation)?;
        }
        (self.obs.snapshots).before_step(model, s, &self.state, &mut self.solver)?;
        self.events.clear();
        self.solver.step(&mut self.state, measure, &mut self.events);
        let scan = match measure {
            true => self.solver.scan_nodes(&self.state),
            false => None,
        };
        let m = &self.solver.measures;
        (self.obs).record(model, s, &self.state, m, &self.events, measure)?;
        if let Some(i) = self.obs.check(model, &self.state, m, scan.as_ref()) {
            summary.instability = Some(i);
            return Ok(Some(Stop::Instability));
        }
        if let Some(reason) = self.finishing {
            return Ok(Some(reason));
        }
        if self
            .failure
            .failed(m, &self.obs.peaks, &self.obs.events.counts)
        {
            self.failure_time = Some(m.time);
            if measure {
                return Ok(Some(Stop::Failure));
            }
            self.finishing = Some(Stop::Failure);
        }
        Ok(None)
    }

    /// Checkpoint `generation`, of the state before the step about to be made: every rank's
    /// piece first, then `checkpoint.bin`.
    fn checkpoint(&mut self, generation: u64) -> Result<(), RunError> {
        let flushed = self.obs.flush();
        crate::run::checkpoint::pieces_written(&mut self.solver, self.out, generation, flushed)?;
        self.checkpoints = generation;
        let c = (self.obs).checkpoint(&self.state, &self.solver, generation, self.wall());
        c.write(self.model, self.out, &self.solver)?;
        self.last_checkpoint = Instant::now();
        Ok(())
    }

    /// Tells `progress` where the run is after step `s`, at most about twice a second.
    fn report(&mut self, s: u64, first_step: u64, progress: &mut (dyn FnMut(&Progress) + Send)) {
        if self.last_progress.elapsed().as_secs_f64() <= 0.5 {
            return;
        }
        self.last_progress = Instant::now();
        let counts = &self.obs.events.counts;
        let channel = self.failure.channel.unwrap_or(0);
        progress(&Progress {
            step: s + 1,
            steps: self.model.steps,
            time: self.state.time,
            steps_per_second: (s + 1 - first_step) as f64 / self.start.elapsed().as_secs_f64(),
            peak_force: (self.obs.peaks.peaks.get(channel)).map_or(0.0, |p| p.peak_force_n),
            bars_broken: counts.broken,
            bars_damaged: counts.damaged,
        });
    }
}

/// Ends the run folder of a run that stopped for `stop`: the summary's tallies and why it
/// stopped, `t_norm` of `events.csv` by the run's reference time, `summary.json`, the last
/// snapshot, and the checkpoint removed unless the run was interrupted. The last snapshot is
/// written even when what comes before it failed: in a run over several processes the others
/// wait on its gathers.
fn close_folder(
    model: &Model,
    out: &Path,
    state: &State,
    solver: &mut Solver,
    mut obs: Observers,
    summary: &mut Summary,
    stop: Stop,
) -> Result<(), RunError> {
    let deck = &model.deck;
    let counts = obs.events.counts;
    drop(obs.events.file);
    summary.steps = state.step;
    summary.simulated_time_s = state.time;
    summary.bars_damaged = counts.damaged;
    summary.bars_broken = counts.broken;
    summary.damage_events = counts.damage_events;
    summary.rupture_events = counts.rupture_events;
    summary.energy = obs.history.energy.last.clone();
    // Work below a billionth of one module's crack energy is the rounding noise of a lattice
    // at rest, against which no balance is worth a ratio.
    let l = deck.lattice.module_length;
    let work_floor = 1e-9 * deck.material.fracture_energy * l * l;
    let tally = &obs.history.energy;
    summary.energy.balance_error = if tally.max_work > work_floor {
        tally.worst_residual / tally.max_work
    } else {
        0.0
    };
    summary.channels = obs.peaks.names.into_iter().zip(obs.peaks.peaks).collect();
    summary.warnings.extend(untouched_platens(model, summary));
    summary.contact_nodes_added = model
        .platens
        .iter()
        .zip(&state.platen_added)
        .map(|(p, a)| (p.name.clone(), a.len()))
        .collect();
    summary.stopped_by = stop.as_str().into();
    summary.completed = matches!(stop, Stop::Duration | Stop::Failure);
    let (reference, t_ref) = match (stop, summary.failure_time_s) {
        (Stop::Failure, Some(t)) => ("failure", t),
        (Stop::Interrupt | Stop::Instability, _) => ("interrupt", state.time.max(model.time_step)),
        _ => ("duration", deck.solver.duration),
    };
    // always, so that a run resumed after an interrupt (whose rows were normalised by the
    // time it reached) ends with the file of a run that was never stopped
    let renormalised = renormalise_events(&out.join("events.csv"), t_ref);
    summary.t_norm_reference = reference.into();
    summary.t_norm_reference_s = t_ref;
    // the summary first, so that a failure writing the last snapshot cannot lose it
    let written = renormalised.and_then(|_| write_summary(summary, out));
    // the state at the end: one more snapshot
    let last = (obs.snapshots.writer.as_mut()).map_or(Ok(()), |w| w.write(model, state, solver));
    written.and(last)?;
    // an interrupted run keeps its checkpoint, to be resumed; a finished one needs none
    if stop != Stop::Interrupt {
        crate::run::checkpoint::remove(out);
    }
    Ok(())
}
