//! How often the contact's scan must look at a block of nodes (theory.md §6, "Loading through
//! contact"; `crate::solver::refresh` runs the scan): a node and a platen, each at most at the
//! run's speed limit, close at most `2·v_max·Δt` a step, so a node at clearance `c` cannot come
//! within one module length `L` of a platen for `(c − L)/(2·v_max·Δt)` steps.

use crate::loading::platen::SKIN_MODULES;
use crate::model::Model;

/// Nodes per block of a scan: each block keeps the step at which it must next be scanned.
pub const SCAN_BLOCK: usize = 1024;

/// How far a node and a platen, each at most at the run's speed limit, close in one step:
/// `2·v_max·Δt`, m.
pub fn closing_per_step(model: &Model) -> f64 {
    2.0 * model.speed_limit() * model.time_step
}

/// Steps a node at clearance `c` from every platen takes at the least to come within `l` (the
/// module length) of one, closing `closing` m a step. At least one.
pub fn steps_to_close(c: f64, l: f64, closing: f64) -> u64 {
    ((c - l) / closing).floor().clamp(1.0, 1e15) as u64
}

/// The steps between two scans of a block whose nearest node lies just outside the skin.
pub fn scan_interval(model: &Model) -> u64 {
    let l = model.lattice.module_length;
    steps_to_close(SKIN_MODULES * l, l, closing_per_step(model))
}
