//! `model.json` (docs/files.md): the derived model as the engine builds it before the first step
//! and `ldem check` prints it — counts, masses, the time step and its bounds, the loading's
//! boundaries, platens, gauges and sensors, the material constants of both bar types and the
//! random fields as asked for and as realised. The file's keys are in alphabetical order
//! ([`DerivedModel::to_json`]); a number that is not finite is `null`, read back as NaN.

use crate::FormatError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `model.json`.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct DerivedModel {
    /// The version of the run folder's format ([`crate::FORMAT_VERSION`]).
    #[serde(default = "crate::version::unversioned")]
    pub format_version: String,
    /// The deck's title.
    pub title: String,
    /// Nodes.
    pub nodes: usize,
    /// Bars.
    pub bars: usize,
    /// Normal bars (edges and centre–centre).
    pub bars_normal: usize,
    /// Diagonal bars (centre–corner).
    pub bars_diagonal: usize,
    /// Modules kept by the shape.
    pub modules: usize,
    /// `L`, m.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub module_length_m: f64,
    /// The sum of the nodal masses, kg.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub total_mass_kg: f64,
    /// The step the run uses, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub time_step_s: f64,
    /// The estimated stability limit, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub stable_time_step_s: f64,
    /// The Gershgorin bound of the stability limit, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub gershgorin_time_step_s: f64,
    /// Power iterations of the estimate.
    pub power_iterations: usize,
    /// `Δt·c_p/L`.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub time_step_over_l_by_cp: f64,
    /// The lattice's uniaxial-strain wave speed, m/s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub p_wave_speed_m_per_s: f64,
    /// Steps of the run.
    pub steps: u64,
    /// s
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub duration_s: f64,
    /// The mass damping `D_f`, 1/s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub damping_per_s: f64,
    /// The stiffness damping `β`, s.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub stiffness_damping_s: f64,
    /// The gauge the report plots the load against.
    pub load_against: Option<String>,
    /// Hz
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub sampling_rate_hz: f64,
    /// The memory the run needs, bytes.
    pub memory_estimate_bytes: usize,
    /// The deck's `[[boundary]]`s.
    pub boundaries: Vec<BoundaryInfo>,
    /// The deck's `[[load]]`s.
    pub loads: Vec<NodeSetInfo>,
    /// Steps between two scans of a block beside a platen (none without platens).
    pub contact_scan_every_steps: Option<u64>,
    /// The deck's `[[platen]]`s.
    pub platens: Vec<PlatenInfo>,
    /// The deck's `[[gauge]]`s.
    pub gauges: Vec<NodeSetInfo>,
    /// The deck's `[[sensor]]`s.
    pub sensors: Vec<SensorInfo>,
    /// The material and both bar types.
    pub material: MaterialInfo,
    /// The random fields, asked for and realised.
    pub random_field: RandomFieldInfo,
    /// Warnings about the model.
    pub warnings: Vec<String>,
}

/// A boundary: its name, nodes and the direction of its motion (zero for a fixed one).
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct BoundaryInfo {
    /// Its name.
    pub name: String,
    /// Its nodes.
    pub nodes: usize,
    /// Unit, or zero.
    pub motion_direction: [f64; 3],
}

/// A load or a gauge: its name and nodes.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct NodeSetInfo {
    /// Its name.
    pub name: String,
    /// Its nodes.
    pub nodes: usize,
}

/// A platen, roller or jaw.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct PlatenInfo {
    /// Its name.
    pub name: String,
    /// `fixed`, `prescribed`, `force` or `servo`.
    pub drive: String,
    /// Its normal, into the specimen (unit).
    pub normal: [f64; 3],
    /// Nodes it looks at from the start.
    pub candidate_nodes: usize,
    /// Of them, those under its cap.
    pub capped_nodes: usize,
    /// m
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub initial_gap_m: f64,
    /// How far it was moved back to touch the specimen, m.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub seating_m: f64,
    /// m
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub reach_m: f64,
    /// A force platen's mass, kg.
    pub mass_kg: Option<f64>,
    /// A servo's gain, 1/s.
    pub servo_gain_per_s: Option<f64>,
    /// A servo's integral time, s (none: proportional).
    pub servo_integral_time_s: Option<f64>,
    /// `fixed` or `free` (a spherical seat).
    pub rotation: String,
    /// A seat's tilt axes.
    pub seat_axes: Option<[[f64; 3]; 2]>,
    /// A seat's inertia about each axis, kg m² (none where it does not tilt).
    pub seat_inertia_kg_m2: Option<[Option<f64>; 2]>,
}

/// A virtual AE sensor.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct SensorInfo {
    /// Its column in `sensors.csv`.
    pub name: String,
    /// Its node.
    pub node: u32,
    /// The node's initial position, m.
    pub position_m: [f64; 3],
    /// The direction it records (unit).
    pub direction: [f64; 3],
    /// Its acquisition chain as the deck gives it (docs/deck.md, "Sensors"), or none.
    pub acquisition: Option<serde_json::Value>,
}

/// The material and the derived constants of both bar types.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct MaterialInfo {
    /// Pa
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub young_modulus_pa: f64,
    /// –
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub poisson_ratio: f64,
    /// kg/m³
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub density_kg_m3: f64,
    /// `G_f`, N/m.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub fracture_energy_n_per_m: f64,
    /// `Φ` of Eq. 1.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub phi: f64,
    /// `δ` of Eq. 2.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub delta: f64,
    /// m
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub d_eq_m: f64,
    /// `ε_p`, mean.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub critical_strain_mean: f64,
    /// `E·ε_p`, Pa.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub tensile_strength_bar_pa: f64,
    /// Normal bars.
    pub normal: BarTypeInfo,
    /// Diagonal bars.
    pub diagonal: BarTypeInfo,
}

/// The constants of one bar type.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct BarTypeInfo {
    /// m
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub length_m: f64,
    /// m²
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub area_m2: f64,
    /// N
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub ea_n: f64,
    /// m²
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub fracture_area_m2: f64,
    /// `K_r` of Eq. 15.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub kr: f64,
    /// m
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub l_cr_m: f64,
    /// `K_r·ε_p`, mean.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub limit_strain_mean: f64,
    /// J
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub fracture_energy_per_bar_j: f64,
}

/// The random fields as asked for and as realised over the bars.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct RandomFieldInfo {
    /// `cells` or `smooth`.
    pub correlation: String,
    /// m
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub correlation_length_m: f64,
    /// What the deck asked for.
    pub requested: RequestedField,
    /// `G_f` per bar as the field drew it (before a region's factor), N/m.
    pub fracture_energy_n_per_m: Realised,
    /// `ε_p` per bar as the field gives it (before a region's factor).
    pub critical_strain: Realised,
    /// `E` per bar, Pa.
    pub young_modulus_pa: Realised,
    /// The bars of each `[[material.region]]` with a critical-strain factor, apart: their
    /// values with the factor (absent without such regions).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub regions: Vec<RegionField>,
}

/// The bars of one `[[material.region]]` whose factor scales `ε_p` (and, squared, `G_f`).
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct RegionField {
    /// Its index among the deck's `[[material.region]]`s.
    pub region: usize,
    /// Its factor on `ε_p`.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub critical_strain_factor: f64,
    /// Bars whose midpoint lies in it.
    pub bars: usize,
    /// Their `G_f`, the factor's square included, N/m (null fields when it holds no bar).
    pub fracture_energy_n_per_m: Realised,
    /// Their `ε_p`, the factor included.
    pub critical_strain: Realised,
}

/// The random fields the deck asked for.
#[derive(Clone, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct RequestedField {
    /// N/m
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub fracture_energy_mean_n_per_m: f64,
    /// –
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub fracture_energy_cv: f64,
    /// –
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub young_modulus_cv: f64,
}

/// Mean, coefficient of variation, smallest and largest of a value over the bars.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, Default, PartialEq)]
#[serde(default)]
pub struct Realised {
    /// The mean.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub mean: f64,
    /// Sample standard deviation over the mean.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub cv: f64,
    /// The smallest.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub min: f64,
    /// The largest.
    #[serde(deserialize_with = "crate::num::nan_if_null")]
    pub max: f64,
}

impl Realised {
    /// Of the values `v`.
    pub fn of(v: impl ExactSizeIterator<Item = f64> + Clone) -> Realised {
        let n = v.len() as f64;
        let mean = v.clone().sum::<f64>() / n;
        let var = v.clone().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        let (min, max) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        Realised {
            mean,
            cv: var.sqrt() / mean,
            min,
            max,
        }
    }
}

impl DerivedModel {
    /// As a JSON value, its objects' keys in alphabetical order (the file's order).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_default()
    }

    /// Reads `dir/model.json`, refusing a newer major format version.
    pub fn read(dir: &Path) -> Result<DerivedModel, FormatError> {
        crate::json::read(&dir.join("model.json"), "model.json")
    }
}
