//! `summary.json` (docs/files.md): what a run ends with — its counts, energy terms, the peak of
//! each channel, why it stopped and what went wrong — as the engine writes it and every reader
//! reads it. A number that is not finite is written as `null` and read back as NaN.

use crate::FormatError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The peak of one channel (a boundary or a load).
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct ChannelPeak {
    /// Largest force along the motion (or largest magnitude), N.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub peak_force_n: f64,
    /// When, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub peak_time_s: f64,
    /// Magnitude of the channel's mean displacement then, m.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub displacement_at_peak_m: f64,
}

/// Energy terms at the end and the worst closure of the balance.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct EnergySummary {
    /// J
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub external_work_j: f64,
    /// J
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub kinetic_j: f64,
    /// J
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub elastic_j: f64,
    /// J
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub damping_j: f64,
    /// J
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub damage_j: f64,
    /// `max_t |W − (K + U + D_damping + D_damage)| / max_t W`.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub balance_error: f64,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct Summary {
    /// The version of the run folder's format ([`crate::FORMAT_VERSION`]; absent, and so
    /// "1.0", in the files of runs before it was written).
    #[serde(default = "crate::version::unversioned")]
    pub format_version: String,
    /// Deck title.
    pub title: String,
    /// Steps done.
    pub steps: u64,
    /// s
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub time_step_s: f64,
    /// s
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub simulated_time_s: f64,
    /// s
    #[serde(deserialize_with = "crate::num::nan_if_null")]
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
    #[serde(deserialize_with = "crate::num::nan_if_null")]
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
    /// `duration`, `failure`, `interrupt`, `instability` or `io_error`.
    pub stopped_by: String,
    /// What went wrong, when the run stopped by `instability`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instability: Option<Instability>,
    /// The error that stopped the run, when it stopped by `io_error` (a file of the run folder
    /// that could not be written: a full disk, a file-size limit), naming the file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// What of the run folder is still to be made after the run: `"ae"` (made by `ldem ae
    /// analyze RUN_DIR`) and `"report"` (by `ldem report RUN_DIR`), listed while they are
    /// being made and left when they were interrupted; absent when nothing is missing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub unfinished: Vec<String>,
    /// Warnings about the model (a sensor far from where it was asked for, …).
    pub warnings: Vec<String>,
    /// Time of failure (the load fell below `failure_load_fraction` of its peak), s.
    pub failure_time_s: Option<f64>,
    /// What `t_norm` in `events.csv` divides by: `duration`, `failure` or `interrupt`
    /// (the time reached, also after an instability).
    pub t_norm_reference: String,
    /// Its value, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub t_norm_reference_s: f64,
    /// Whether the run reached its end (its duration or failure).
    pub completed: bool,
    /// Per platen, the nodes its contact took on during the run (they came within its skin:
    /// fragments, or a specimen that deformed towards its edges), beside its candidates at rest.
    pub contact_nodes_added: BTreeMap<String, usize>,
}

/// What went wrong, where and when (`summary.json` `instability`).
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct Instability {
    /// `non_finite`, `runaway`, `energy`, `platen_travel` or `platen_reach`.
    pub kind: String,
    /// Time `t_n` of the state in which it was seen, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub time_s: f64,
    /// Step at which it was seen.
    pub step: u64,
    /// The node, if one is to blame.
    pub node: Option<usize>,
    /// Its initial position, m.
    pub position_m: Option<[f64; 3]>,
    /// What was measured (a speed in m/s, an energy in J; NaN or ±inf for `non_finite`).
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub value: f64,
    /// The limit it broke (m/s or J; 0 for `non_finite`).
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub limit: f64,
    /// What happened and what to do, in words.
    pub message: String,
}

impl Summary {
    /// Reads `dir/summary.json`, refusing a newer major format version.
    pub fn read(dir: &Path) -> Result<Summary, FormatError> {
        crate::json::read(&dir.join("summary.json"), "summary.json")
    }

    /// Writes `dir/summary.json` whole or not at all (to a temporary file renamed over it), so
    /// that a crash or a full disk leaves the previous summary whole.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        ldem_vtk::replace::replace(&dir.join("summary.json"), text.as_bytes())
    }

    /// Lists `parts` (`"ae"`, `"report"`) as `unfinished` in the run folder `dir`'s
    /// `summary.json`: what is still to be made after the run.
    pub fn mark_unfinished(dir: &Path, parts: &[&str]) -> Result<(), FormatError> {
        Summary::edit_unfinished(dir, |u| {
            *u = parts.iter().map(|p| p.to_string()).collect();
        })
    }

    /// Marks `part` of the run folder `dir` as made: drops it from `unfinished` of its
    /// `summary.json`.
    pub fn mark_made(dir: &Path, part: &str) -> Result<(), FormatError> {
        Summary::edit_unfinished(dir, |u| u.retain(|p| p != part))
    }

    /// Applies `edit` to `unfinished` of `dir/summary.json`, which is rewritten only if that
    /// changed it.
    fn edit_unfinished(dir: &Path, edit: impl FnOnce(&mut Vec<String>)) -> Result<(), FormatError> {
        let mut s = Summary::read(dir)?;
        let before = s.unfinished.clone();
        edit(&mut s.unfinished);
        if s.unfinished == before {
            return Ok(());
        }
        s.write(dir).map_err(|error| FormatError::Io {
            path: dir.join("summary.json").display().to_string(),
            error,
        })
    }
}
