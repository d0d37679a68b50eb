//! The arrays of a snapshot (docs/files.md, "snapshots") as the process that holds the nodes
//! and bars computes them: of the state, each node's displacement, each bar's state code,
//! damage `1 − k_secant/k_0` (its envelope, docs/theory.md §4), strain and axial force; of the
//! model, each bar's type, critical strain `ε_p`, fracture energy `G_f = d_eq·E·ε_p²` (Eq. 12),
//! Young's modulus when it is random, and its end nodes (the cells' connectivity). A process
//! computes them for its own nodes and bars; in a run over several processes rank 0 writes
//! each array as the ranks' parts arrive, in rank order, so that it needs neither the others'
//! state nor their bars (`output::Snapshots::write`, `crate::parallel::held`).

use super::state::State;
use crate::geometry::lattice::BarType;
use crate::material::envelope_force;
use crate::model::Model;
use std::ops::Range;

/// One array of a snapshot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SnapshotArray {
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
    /// Per bar, 0 normal, 1 diagonal.
    Type,
    /// Per bar, `ε_p`.
    CriticalStrain,
    /// Per bar, `G_f`, N/m.
    FractureEnergy,
    /// Per bar, Pa (only when it is random).
    YoungModulus,
    /// Per bar, its two end nodes (the connectivity of the cells).
    Ends,
}

/// The arrays of the state in the order a snapshot writes them (its point data, then the
/// first of its cell data).
pub const STATE_ARRAYS: [SnapshotArray; 5] = [
    SnapshotArray::Displacement,
    SnapshotArray::Code,
    SnapshotArray::Damage,
    SnapshotArray::Strain,
    SnapshotArray::Force,
];

/// Every array of a snapshot of `model` in the order the file holds them: those of the state,
/// the bars' material (cell data after the state's), and last the connectivity.
pub fn snapshot_arrays(model: &Model) -> Vec<SnapshotArray> {
    let mut all = STATE_ARRAYS.to_vec();
    all.extend(material_arrays(model));
    all.push(SnapshotArray::Ends);
    all
}

/// The cell data of the bars' material: type, `ε_p`, `G_f` and, when it is random, `E`.
pub fn material_arrays(model: &Model) -> Vec<SnapshotArray> {
    let mut all = vec![
        SnapshotArray::Type,
        SnapshotArray::CriticalStrain,
        SnapshotArray::FractureEnergy,
    ];
    if model.deck.material.young_modulus_cv > 0.0 {
        all.push(SnapshotArray::YoungModulus);
    }
    all
}

/// Damage of bar `b` (an index into the arrays of the bars held): 0 below `ε_p`, 1 at and
/// beyond `ε_r`, and between them `1 − σ_envelope/(E·ε_max)`.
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

impl SnapshotArray {
    /// Values per node or bar.
    pub fn components(self) -> usize {
        match self {
            SnapshotArray::Displacement => 3,
            SnapshotArray::Ends => 2,
            _ => 1,
        }
    }

    /// The array's name in the snapshot.
    pub fn name(self) -> &'static str {
        match self {
            SnapshotArray::Displacement => "displacement",
            SnapshotArray::Code => "state",
            SnapshotArray::Damage => "damage",
            SnapshotArray::Strain => "strain",
            SnapshotArray::Force => "force",
            SnapshotArray::Type => "type",
            SnapshotArray::CriticalStrain => "critical_strain",
            SnapshotArray::FractureEnergy => "fracture_energy",
            SnapshotArray::YoungModulus => "young_modulus",
            SnapshotArray::Ends => "connectivity",
        }
    }

    /// Whether the array is one of the nodes (else of the bars).
    pub fn of_nodes(self) -> bool {
        self == SnapshotArray::Displacement
    }

    /// Whether its values are stored as bytes (whole numbers 0–255).
    pub fn as_u8(self) -> bool {
        matches!(self, SnapshotArray::Code | SnapshotArray::Type)
    }

    /// The value of bar `b` (an index into the arrays of the bars held; not for
    /// [`SnapshotArray::Displacement`] and [`SnapshotArray::Ends`], of several values).
    pub fn bar_value(self, model: &Model, state: &State, b: usize) -> f64 {
        match self {
            SnapshotArray::Displacement | SnapshotArray::Ends => {
                unreachable!("{} has several values a node or bar", self.name())
            }
            SnapshotArray::Code => state.bar_state[b] as f64,
            SnapshotArray::Damage => bar_damage(model, state, b),
            SnapshotArray::Strain => state.bar_strain_force(model, b).0,
            SnapshotArray::Force => state.bar_strain_force(model, b).1,
            SnapshotArray::Type => (model.bar_type(b) == BarType::Diagonal) as u8 as f64,
            SnapshotArray::CriticalStrain => model.critical_strain[b],
            SnapshotArray::FractureEnergy => model.bar_fracture_energy(b),
            SnapshotArray::YoungModulus => model.bar_young_modulus(b),
        }
    }

    /// Appends the values of `nodes` (the displacement) or of `bars` (the others; indices
    /// into the arrays of the bars held) to `out`.
    pub fn fill(
        self,
        model: &Model,
        state: &State,
        [nodes, bars]: [Range<usize>; 2],
        out: &mut Vec<f64>,
    ) {
        match self {
            SnapshotArray::Displacement => {
                out.extend(nodes.flat_map(|n| state.displacement(model, n)))
            }
            SnapshotArray::Ends => {
                out.extend(model.bar_nodes[bars].iter().flat_map(|e| e.map(f64::from)))
            }
            _ => out.extend(bars.map(|b| self.bar_value(model, state, b))),
        }
    }
}
