//! How a run is carried out ([`RunOptions`]: threads, interrupt, resume, the ranks of a run over
//! several processes), what its progress callback is told, and the solver those options ask for.

use crate::error::RunError;
use crate::model::Model;
use crate::parallel::ranks::Transport;
use crate::run::checkpoint::Checkpoint;
use crate::solver::Solver;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How a run is carried out.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// Set to true to stop the run cleanly (Ctrl-C).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Go on from the run folder's checkpoint instead of starting afresh (checkpoints are taken
    /// every `output.checkpoint_every` seconds of wall time and when interrupted).
    pub resume: bool,
    /// The ranks of a run over several processes (`mpirun`), none for one process: rank 0
    /// writes the run folder, the others step their part of the model (`crate::run::follow`).
    pub ranks: Option<Arc<dyn Transport>>,
    /// The caller holds the run folder's lock (`FolderLock::take`, taken before the model is
    /// built, as `ldem run` does); otherwise the run takes it itself (rank 0 for all of the
    /// ranks) and lets it go when it returns.
    pub folder_locked: bool,
}

/// What the progress callback is told, about twice a second.
#[derive(Clone, Debug)]
pub struct Progress {
    /// Steps done.
    pub step: u64,
    /// Steps of the run.
    pub steps: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Steps per second of wall time so far.
    pub steps_per_second: f64,
    /// Largest force of the loaded channel so far, N.
    pub peak_force: f64,
    /// Bars broken so far.
    pub bars_broken: usize,
    /// Bars damaged (not broken) so far.
    pub bars_damaged: usize,
}

/// The solver of a new run, or of the checkpoint it resumes, on `options.ranks`; refused, before
/// any file is written, when its sweep cannot be spread over that many processes.
pub(crate) fn solver_of<'m>(
    model: &'m Model,
    resumed: Option<&Checkpoint>,
    options: &RunOptions,
) -> Result<Solver<'m>, RunError> {
    let ranks = options.ranks.clone();
    let size = ranks.as_ref().map_or(1, |r| r.size());
    let solver = match resumed {
        Some(c) => c.solver(model, ranks),
        None => Solver::on_ranks(model, &[], ranks),
    };
    solver.check_ranks(size)?;
    Ok(solver)
}
