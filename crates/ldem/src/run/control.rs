//! What rank 0 of a run over several processes tells the others before each step and when the
//! run stops ([`Control`], docs/performance.md, "Several processes"), as three words broadcast
//! over the ranks' transport. Nothing on one process.

use crate::parallel::ranks::Transport;
use crate::run::summary::Stop;
use std::sync::Arc;

/// What rank 0 tells the other ranks before each step, and once when the run stops: whether
/// the step measures its energies (after it they send rank 0 the health scan of their nodes,
/// for its history row), whether they send it their parts of a snapshot's arrays before the
/// step, whether they write their piece of a checkpoint before it, and why the run
/// stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Control {
    /// The step measures its energies.
    pub measure: bool,
    /// Every rank sends rank 0 its parts of a snapshot's arrays before the step (at a stop:
    /// of the last snapshot).
    pub snapshot: bool,
    /// Every rank writes its piece of checkpoint number `checkpoint` before the step (0: none;
    /// `crate::run::checkpoint`).
    pub checkpoint: u64,
    /// The run stopped (no step follows; the state is gathered once more).
    pub stop: Option<Stop>,
}

const STOPS: [Stop; 4] = [
    Stop::Duration,
    Stop::Failure,
    Stop::Interrupt,
    Stop::Instability,
];

impl Control {
    /// Before a step.
    pub fn step(measure: bool, snapshot: bool, checkpoint: u64) -> Control {
        Control {
            measure,
            snapshot,
            checkpoint,
            stop: None,
        }
    }

    /// When the run stopped for `reason`, with or without a last snapshot.
    pub fn stop(reason: Stop, snapshot: bool) -> Control {
        Control {
            measure: false,
            snapshot,
            checkpoint: 0,
            stop: Some(reason),
        }
    }

    /// Rank 0 sends it to the other ranks (nothing on one process).
    pub fn send(self, ranks: &Option<Arc<dyn Transport>>) {
        if let Some(r) = ranks {
            let stop = self
                .stop
                .and_then(|s| STOPS.iter().position(|&t| t == s))
                .map_or(0, |i| i as u64 + 1);
            let flags = self.measure as u64 | (self.snapshot as u64) << 1;
            r.broadcast(&mut [flags, stop, self.checkpoint]);
        }
    }

    /// What rank 0 sent.
    pub fn receive(ranks: &dyn Transport) -> Control {
        let mut w = [0u64; 3];
        ranks.broadcast(&mut w);
        Control {
            measure: w[0] & 1 != 0,
            snapshot: w[0] & 2 != 0,
            checkpoint: w[2],
            stop: (w[1] > 0).then(|| STOPS[(w[1] as usize - 1).min(3)]),
        }
    }
}
