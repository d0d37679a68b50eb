//! The arrays of a snapshot that depend on the state (docs/files.md, "snapshots"): each node's
//! displacement, each bar's state code, damage `1 − k_secant/k_0` (its envelope, docs/theory.md
//! §4), strain and axial force. A process computes them for its own nodes and bars; in a run
//! over several processes rank 0 writes each array as the ranks' parts arrive, in rank order,
//! so that it never reads its stale copy of the others' state (`output::Snapshots::write`).

use crate::material::envelope_force;
use crate::model::Model;
use crate::solver::State;
use std::ops::Range;

/// One state-dependent array of a snapshot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateArray {
    /// Per node, 3 components, m.
    Displacement,
    /// Per bar, the state code (`solver::bar_state`).
    Code,
    /// Per bar.
    Damage,
    /// Per bar.
    Strain,
    /// Per bar, N.
    Force,
}

/// The state-dependent arrays in the order a snapshot writes them.
pub const STATE_ARRAYS: [StateArray; 5] = [
    StateArray::Displacement,
    StateArray::Code,
    StateArray::Damage,
    StateArray::Strain,
    StateArray::Force,
];

/// Damage of bar `b`: 0 below `ε_p`, 1 at and beyond `ε_r`, and between them
/// `1 − σ_envelope/(E·ε_max)`.
pub fn bar_damage(model: &Model, state: &State, b: usize) -> f64 {
    let (ep, er, em) = (
        model.critical_strain[b],
        model.limit_strain[b],
        state.max_strain[b],
    );
    if em <= ep {
        0.0
    } else if em >= er {
        1.0
    } else {
        1.0 - envelope_force(em, 1.0, ep, er) / em
    }
}

impl StateArray {
    /// Values per node or bar.
    pub fn components(self) -> usize {
        match self {
            StateArray::Displacement => 3,
            _ => 1,
        }
    }

    /// The array's name in the snapshot.
    pub fn name(self) -> &'static str {
        match self {
            StateArray::Displacement => "displacement",
            StateArray::Code => "state",
            StateArray::Damage => "damage",
            StateArray::Strain => "strain",
            StateArray::Force => "force",
        }
    }

    /// Whether the array is one of the nodes (else of the bars).
    pub fn of_nodes(self) -> bool {
        self == StateArray::Displacement
    }

    /// The value of bar `b` (not for [`StateArray::Displacement`]).
    pub fn bar_value(self, model: &Model, state: &State, b: usize) -> f64 {
        match self {
            StateArray::Displacement => unreachable!("displacement is an array of the nodes"),
            StateArray::Code => state.bar_state[b] as f64,
            StateArray::Damage => bar_damage(model, state, b),
            StateArray::Strain => state.bar_strain_force(model, b).0,
            StateArray::Force => state.bar_strain_force(model, b).1,
        }
    }

    /// Appends the values of `nodes` (the displacement) or of `bars` (the others) to `out`.
    pub fn fill(
        self,
        model: &Model,
        state: &State,
        [nodes, bars]: [Range<usize>; 2],
        out: &mut Vec<f64>,
    ) {
        if self.of_nodes() {
            out.extend(nodes.flat_map(|n| state.displacement(model, n)));
        } else {
            out.extend(bars.map(|b| self.bar_value(model, state, b)));
        }
    }
}
