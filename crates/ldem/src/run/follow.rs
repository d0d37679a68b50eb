//! The run loop of a rank other than 0 in a run over several processes (docs/performance.md,
//! "Several processes"): it has the model as rank 0 has it, with the bars of its own part only
//! (`crate::parallel::held`: their constants and the time step come from rank 0), and its state (or
//! reads it from the run folder's checkpoint), steps its part of the model as rank 0 tells it
//! ([`Control`]), sends rank 0 the health scan of its nodes at each history row and its parts
//! of a snapshot's arrays when asked, and writes nothing but its piece of each
//! checkpoint (`crate::run::checkpoint`).

use crate::error::RunError;
use crate::model::Model;
use crate::run::checkpoint::Checkpoint;
use crate::run::control::Control;
use crate::run::observers::Peaks;
use crate::run::options::{solver_of, RunOptions};
use crate::solver::State;
use ldem_format::Summary;
use std::path::Path;

/// Steps rank `options.ranks`' part of `model` until rank 0 stops the run; returns a summary
/// that holds only why the run stopped (rank 0 writes the real one).
pub fn follow(model: &Model, out: &Path, options: &RunOptions) -> Result<Summary, RunError> {
    let ranks = options
        .ranks
        .clone()
        .expect("follow is for a rank of a run over several processes");
    let resumed = if options.resume {
        Some(Checkpoint::read(model, out, Peaks::names(model).len())?)
    } else {
        None
    };
    let mut solver = solver_of(model, resumed.as_ref(), options)?;
    let mut state = resumed.map_or_else(|| State::new(model), |c| c.state);
    let mut events = Vec::with_capacity(1024);
    loop {
        let c = Control::receive(ranks.as_ref());
        // in rank 0's order: the checkpoint, then the snapshot, both of the state before the step
        if c.checkpoint > 0 {
            let written = Checkpoint::write_piece(model, out, &state, &solver, c.checkpoint);
            crate::run::checkpoint::pieces_written(&mut solver, out, c.checkpoint, written)?;
        }
        if c.snapshot {
            crate::run::output::Snapshots::send_parts(&mut solver, &state);
        }
        if let Some(stop) = c.stop {
            return Ok(Summary {
                stopped_by: stop.as_str().into(),
                completed: matches!(
                    stop,
                    crate::run::summary::Stop::Duration | crate::run::summary::Stop::Failure
                ),
                processes: ranks.size(),
                ..Default::default()
            });
        }
        events.clear();
        solver.step(&mut state, c.measure, &mut events);
        if c.measure {
            solver.scan_nodes(&state);
        }
    }
}
