//! What a run ends with: `summary.json` (docs/files.md) — its counts, energy terms, the peak of
//! each channel, why it stopped ([`Stop`]) and what went wrong — written atomically.

use crate::error::RunError;
use crate::run::health::Instability;
use crate::run::output::io_error;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// It reached its duration.
    Duration,
    /// Its load fell below `failure_load_fraction` of the peak.
    Failure,
    /// Ctrl-C, SIGTERM or SIGHUP.
    Interrupt,
    /// The run-health check stopped it.
    Instability,
}

impl Stop {
    /// The word of `summary.json`'s `stopped_by`.
    pub fn as_str(self) -> &'static str {
        match self {
            Stop::Duration => "duration",
            Stop::Failure => "failure",
            Stop::Interrupt => "interrupt",
            Stop::Instability => "instability",
        }
    }
}

/// The peak of one channel (a boundary or a load).
#[derive(Clone, Debug, Serialize, Default)]
pub struct ChannelPeak {
    /// Largest force along the motion (or largest magnitude), N.
    pub peak_force_n: f64,
    /// When, s.
    pub peak_time_s: f64,
    /// Magnitude of the channel's mean displacement then, m.
    pub displacement_at_peak_m: f64,
}

/// Energy terms at the end and the worst closure of the balance.
#[derive(Clone, Debug, Serialize, Default)]
pub struct EnergySummary {
    /// J
    pub external_work_j: f64,
    /// J
    pub kinetic_j: f64,
    /// J
    pub elastic_j: f64,
    /// J
    pub damping_j: f64,
    /// J
    pub damage_j: f64,
    /// `max_t |W − (K + U + D_damping + D_damage)| / max_t W`.
    pub balance_error: f64,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize, Default)]
pub struct Summary {
    /// Deck title.
    pub title: String,
    /// Steps done.
    pub steps: u64,
    /// s
    pub time_step_s: f64,
    /// s
    pub simulated_time_s: f64,
    /// s
    pub wall_seconds: f64,
    /// Worker threads (of each process).
    pub threads: usize,
    /// Processes the run was spread over (MPI ranks).
    pub processes: usize,
    /// Nodes.
    pub nodes: usize,
    /// Bars.
    pub bars: usize,
    /// Bars × steps / wall seconds.
    pub bar_updates_per_second: f64,
    /// Bars damaged, not broken, at the end.
    pub bars_damaged: usize,
    /// Bars broken at the end.
    pub bars_broken: usize,
    /// Damage-onset events.
    pub damage_events: usize,
    /// Rupture events.
    pub rupture_events: usize,
    /// Energy terms.
    pub energy: EnergySummary,
    /// Peaks per boundary and load.
    pub channels: BTreeMap<String, ChannelPeak>,
    /// `duration`, `failure`, `interrupt` or `instability`.
    pub stopped_by: String,
    /// What went wrong, when the run stopped by `instability`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instability: Option<Instability>,
    /// Warnings about the model (a sensor far from where it was asked for, …).
    pub warnings: Vec<String>,
    /// Time of failure (the load fell below `failure_load_fraction` of its peak), s.
    pub failure_time_s: Option<f64>,
    /// What `t_norm` in `events.csv` divides by: `duration`, `failure` or `interrupt`
    /// (the time reached, also after an instability).
    pub t_norm_reference: String,
    /// Its value, s.
    pub t_norm_reference_s: f64,
    /// Whether the run reached its end (its duration or failure).
    pub completed: bool,
    /// Per platen, the nodes its contact took on during the run (they came within its skin:
    /// fragments, or a specimen that deformed towards its edges), beside its candidates at rest.
    pub contact_nodes_added: BTreeMap<String, usize>,
}

impl Summary {
    /// Writes `summary.json` atomically: to a temporary file, then renamed over it, so that a
    /// crash or a full disk leaves the previous summary whole, never a half-written one.
    pub(crate) fn write(&self, dir: &Path) -> Result<(), RunError> {
        let path = dir.join("summary.json");
        let text = serde_json::to_string_pretty(self).unwrap_or_default();
        ldem_vtk::replace::replace(&path, text.as_bytes()).map_err(|e| io_error(&path, e))
    }
}
