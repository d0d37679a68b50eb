//! The input deck (TOML) of `docs/deck.md`: serde structures, parsing with unknown
//! keys refused, `--set KEY=VALUE` overrides, and the range checks that name the key at fault.
//! Physical meaning of each key is in `docs/deck.md`.

use crate::error::ModelError;
use serde::{Deserialize, Serialize};

pub(crate) mod acquisition;
mod diff;
mod file;
pub(crate) mod platen;
mod validate;
pub use diff::changed_keys;
pub use file::{read_input, MAX_INPUT_BYTES};
pub use platen::{GaugeDeck, PlatenDeck, PlatenMotionDeck, PlatenShapeDeck, ServoDeck};
use validate::{check_name, check_node_set, check_table};

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// The whole deck.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Deck {
    /// A title for plots and reports.
    #[serde(default)]
    pub title: String,
    /// The lattice of modules.
    pub lattice: LatticeDeck,
    /// Material parameters.
    pub material: MaterialDeck,
    /// Time integration.
    pub solver: SolverDeck,
    /// Prescribed motions of node sets.
    #[serde(default)]
    pub boundary: Vec<BoundaryDeck>,
    /// Applied forces and pressures.
    #[serde(default)]
    pub load: Vec<LoadDeck>,
    /// Virtual AE sensors.
    #[serde(default)]
    pub sensor: Vec<SensorDeck>,
    /// Rigid platens, rollers and jaws in contact with the specimen.
    #[serde(default)]
    pub platen: Vec<PlatenDeck>,
    /// Gauges: relative displacements (CMOD, LVDT) written to `history.csv`.
    #[serde(default)]
    pub gauge: Vec<GaugeDeck>,
    /// Output cadence.
    #[serde(default)]
    pub output: OutputDeck,
    /// The run-wide keys of the virtual acquisition (`[acquisition]`: the time scale of virtual
    /// AE at laboratory time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acquisition: Option<acquisition::RunAcquisitionDeck>,
}

/// `[lattice]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeDeck {
    /// Module length `L`, m.
    pub module_length: f64,
    /// Modules along x, y, z of the block.
    pub modules: [usize; 3],
    /// Mesh orientation: rotation of the lattice about `rotation_axis` through the block's
    /// centre, degrees. The specimen's shape, supports and loads stay fixed in space.
    #[serde(default)]
    pub rotation_deg: f64,
    /// Axis of `rotation_deg` (default z).
    #[serde(default = "default_axis_z")]
    pub rotation_axis: Axis,
    /// Keep only the modules whose centre lies inside this shape.
    #[serde(default)]
    pub shape: Option<ShapeDeck>,
    /// Remove every bar that crosses one of these boxes (notches).
    #[serde(default)]
    pub cut: Vec<CutDeck>,
}

fn default_axis_z() -> Axis {
    Axis::Z
}

/// A specimen shape cut out of the block.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ShapeDeck {
    /// A cylinder (a disk if short) with its axis along `axis` through `center` (the two other
    /// coordinates, in axis order), of radius `radius`, m.
    Cylinder {
        /// The cylinder's axis.
        axis: Axis,
        /// The two other coordinates of the axis, m.
        center: [f64; 2],
        /// Radius, m.
        radius: f64,
    },
    /// A box `[[xmin, ymin, zmin], [xmax, ymax, zmax]]`, m.
    Box([[f64; 3]; 2]),
}

/// `[[lattice.cut]]`: a notch.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CutDeck {
    /// `[[min], [max]]`, m.
    #[serde(rename = "box")]
    pub bounds: [[f64; 3]; 2],
}

/// How the values of a random field are correlated in space (deck `material.correlation`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Correlation {
    /// One value per cubic cell of side `L_corr` (the paper's field).
    #[default]
    Cells,
    /// Standard normals at the cell corners, interpolated and renormalised, mapped to Weibull.
    Smooth,
}

/// `[material]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDeck {
    /// Young's modulus `E`, Pa.
    pub young_modulus: f64,
    /// Poisson's ratio `ν` (0.20–0.30 for a near-isotropic lattice; 0.25 is exact).
    pub poisson_ratio: f64,
    /// Density `ρ`, kg/m³.
    pub density: f64,
    /// Mean specific fracture energy `μ(G_f)`, N/m.
    pub fracture_energy: f64,
    /// Coefficient of variation of the Weibull field of `G_f` (0 = deterministic).
    #[serde(default)]
    pub fracture_energy_cv: f64,
    /// Correlation length of the random fields, m (0 = independent per bar).
    #[serde(default)]
    pub correlation_length: f64,
    /// How the random fields are correlated within `correlation_length`: `"cells"` (one value
    /// per cubic cell, the paper's field) or `"smooth"` (a continuous field with the same
    /// Weibull marginal).
    #[serde(default)]
    pub correlation: Correlation,
    /// Mean critical strain `ε_p`; give this or `d_eq`.
    #[serde(default)]
    pub critical_strain: Option<f64>,
    /// Equivalent length `d_eq`, m; give this or `critical_strain`.
    #[serde(default)]
    pub d_eq: Option<f64>,
    /// Coefficient of variation of a Weibull field of Young's modulus (0 = uniform).
    #[serde(default)]
    pub young_modulus_cv: f64,
    /// `CV_p`: standard deviation of the node perturbation as a fraction of `L` (Eq. 17).
    #[serde(default)]
    pub mesh_perturbation_cv: f64,
    /// Regions whose bars have their critical strain scaled.
    #[serde(default)]
    pub region: Vec<RegionDeck>,
}

/// `[[material.region]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionDeck {
    /// `[[min], [max]]`, m: bars whose midpoint lies inside.
    #[serde(rename = "box")]
    pub bounds: [[f64; 3]; 2],
    /// Factor on `ε_p` (and on `ε_r`; the fracture energy scales with its square).
    pub critical_strain_factor: f64,
    /// Nodes inside the box keep their unperturbed positions (the paper does so in the
    /// Brazilian test's loading regions). Default false.
    #[serde(default)]
    pub unperturbed: bool,
}

/// `solver.time_step`: `"auto"` or a value in s.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum TimeStepDeck {
    /// A step in seconds.
    Value(f64),
    /// `"auto"`.
    Keyword(String),
}

impl Default for TimeStepDeck {
    fn default() -> Self {
        TimeStepDeck::Keyword("auto".into())
    }
}

/// `[solver]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverDeck {
    /// Mass-proportional damping `D_f`, 1/s.
    #[serde(default)]
    pub damping: f64,
    /// Stiffness-proportional damping `β`, s: a viscous force `β·EA·ε̇` in each unbroken bar
    /// (scaled by its secant stiffness once it softens), the Rayleigh term `β·K`.
    #[serde(default)]
    pub stiffness_damping: f64,
    /// Time step, s, or `"auto"` (0.9 of the stability limit).
    #[serde(default)]
    pub time_step: TimeStepDeck,
    /// Simulated time, s.
    pub duration: f64,
    /// Seed of every random number of the model.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Plane strain: no motion along this axis.
    #[serde(default)]
    pub plane_strain: Option<Axis>,
    /// Stop when the force of `failure_boundary` has fallen below this fraction of its peak
    /// after the peak (failure). Absent: run for `duration`.
    #[serde(default)]
    pub failure_load_fraction: Option<f64>,
    /// The boundary whose force defines failure (default: the first with a non-fixed motion).
    #[serde(default)]
    pub failure_boundary: Option<String>,
    /// Failure is looked for only after this time, s (a plate pre-compressed before it is
    /// sheared does not fail during the pre-compression).
    #[serde(default)]
    pub failure_after: f64,
    /// The least number of chunks the step's sweep is cut into: the most processes a run over
    /// several (`mpirun -n N`) can use. Absent: as few as keep each chunk 16 bands of the node
    /// order thick. More chunks mean more bars across chunks (a slower step on one process);
    /// the results are bitwise the same for any number of threads and processes, but not the
    /// same as with another cut.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep_chunks: Option<usize>,
}

fn default_seed() -> u64 {
    1
}

/// A node set.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum NodeSetDeck {
    /// Nodes inside `[[min], [max]]` (boundary included), reference coordinates, m.
    Box([[f64; 3]; 2]),
    /// Nodes on a face of the specimen's bounding box: `x-`, `x+`, `y-`, `y+`, `z-`, `z+`.
    Face(String),
    /// The node nearest to a point.
    Nearest([f64; 3]),
    /// The surface nodes (corner nodes of the specimen's outer surface) inside a box: the rim
    /// of a disk under a loading strip, say.
    Surface([[f64; 3]; 2]),
}

/// A prescribed motion of one component: `"fixed"`, `{ velocity = V }` (optionally reached
/// from rest over `ramp` seconds) or `{ table = [[t, u], …] }`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum MotionDeck {
    /// `"fixed"`.
    Keyword(String),
    /// Constant velocity, m/s.
    Velocity {
        /// m/s
        velocity: f64,
        /// s: the velocity rises linearly from rest to `velocity` over this time.
        #[serde(default)]
        ramp: Option<f64>,
    },
    /// Piecewise-linear displacement (m) over time (s), constant after the last point.
    Table {
        /// `[[t, u], …]`
        table: Vec<[f64; 2]>,
    },
}

/// Range check of a velocity's `ramp` (s): positive when given.
pub fn check_ramp(key: &str, ramp: Option<f64>) -> Result<(), ModelError> {
    match ramp {
        Some(r) if r <= 0.0 => Err(ModelError::invalid(
            format!("{key}.ramp"),
            format!("must be a positive time in seconds, got {r}"),
        )),
        _ => Ok(()),
    }
}

/// An affine prescribed motion `u = g(t)·G·(x − x0)` (a homogeneous strain such as pure shear).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AffineDeck {
    /// Displacement gradient `G` (rows: components of u).
    pub gradient: [[f64; 3]; 3],
    /// Point `x0` that does not move, m.
    #[serde(default)]
    pub origin: [f64; 3],
    /// `g(t) = rate·t` (1/s).
    #[serde(default)]
    pub rate: Option<f64>,
    /// `g(t)` as a piecewise-linear table `[[t, g], …]`.
    #[serde(default)]
    pub table: Option<Vec<[f64; 2]>>,
    /// Components prescribed (default all three).
    #[serde(default)]
    pub components: Option<Vec<Axis>>,
}

/// `[[boundary]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundaryDeck {
    /// Name used for history columns (`NAME_fx`, …).
    pub name: String,
    /// The nodes.
    pub nodes: NodeSetDeck,
    /// Motion along x.
    #[serde(default)]
    pub ux: Option<MotionDeck>,
    /// Motion along y.
    #[serde(default)]
    pub uy: Option<MotionDeck>,
    /// Motion along z.
    #[serde(default)]
    pub uz: Option<MotionDeck>,
    /// Affine motion (instead of ux/uy/uz).
    #[serde(default)]
    pub affine: Option<AffineDeck>,
}

/// `[[load]]`: forces applied to a node set.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadDeck {
    /// Name used for history columns.
    pub name: String,
    /// The nodes.
    pub nodes: NodeSetDeck,
    /// Total force, N, shared equally by the nodes.
    #[serde(default)]
    pub force: Option<[f64; 3]>,
    /// Pressure, Pa, on a `face` node set, pointing into the body, shared by tributary area.
    #[serde(default)]
    pub pressure: Option<f64>,
    /// Multiplier over time `[[t, m], …]` (default 1 at all times).
    #[serde(default)]
    pub ramp: Option<Vec<[f64; 2]>>,
}

/// `direction` of a sensor: `"normal"` or a vector.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DirectionDeck {
    /// `"normal"`.
    Keyword(String),
    /// A vector (normalised).
    Vector([f64; 3]),
}

impl Default for DirectionDeck {
    fn default() -> Self {
        DirectionDeck::Keyword("normal".into())
    }
}

/// `[[sensor]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorDeck {
    /// Column name in `sensors.csv`.
    pub name: String,
    /// The sensor sits on the surface node nearest to this point, m.
    pub at: [f64; 3],
    /// Direction of the recorded acceleration.
    #[serde(default)]
    pub direction: DirectionDeck,
    /// Its acquisition chain for `ldem ae analyze` (default: the analysis' options).
    #[serde(default)]
    pub acquisition: Option<acquisition::AcquisitionDeck>,
}

/// `[output]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputDeck {
    /// Steps between rows of `history.csv`.
    #[serde(default = "default_history_every")]
    pub history_every: usize,
    /// Number of VTK snapshots over the run (0 = none).
    #[serde(default = "default_snapshots")]
    pub snapshots: usize,
    /// Steps between rows of `sensors.csv` (1 = every step, the AE sampling rate 1/Δt).
    #[serde(default = "default_sensors_every")]
    pub sensors_every: usize,
    /// Seconds of wall time between checkpoints (`checkpoint.bin`, also written when the run is
    /// interrupted); 0 = never.
    #[serde(default = "default_checkpoint_every")]
    pub checkpoint_every: f64,
    /// The `[[gauge]]` the report plots the load against (default: the loaded channel's own
    /// displacement).
    #[serde(default)]
    pub load_against: Option<String>,
}

fn default_checkpoint_every() -> f64 {
    600.0
}

fn default_history_every() -> usize {
    100
}
fn default_snapshots() -> usize {
    20
}
fn default_sensors_every() -> usize {
    1
}

impl Default for OutputDeck {
    fn default() -> Self {
        OutputDeck {
            history_every: default_history_every(),
            snapshots: default_snapshots(),
            sensors_every: default_sensors_every(),
            checkpoint_every: default_checkpoint_every(),
            load_against: None,
        }
    }
}

/// The first value of the tree `value` (its key path in deck form, `load[0].force[1]`) for
/// which `check` finds something, depth first in key order.
fn find_in_tree<T>(
    value: &toml::Value,
    path: &str,
    check: &impl Fn(&toml::Value) -> Option<T>,
) -> Option<(String, T)> {
    if let Some(found) = check(value) {
        return Some((path.to_string(), found));
    }
    match value {
        toml::Value::Table(t) => t.iter().find_map(|(k, v)| {
            let key = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            find_in_tree(v, &key, check)
        }),
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, v)| find_in_tree(v, &format!("{path}[{i}]"), check)),
        _ => None,
    }
}

/// The first number in `value` that is not finite (NaN or ±inf), with its key path.
fn first_non_finite(value: &toml::Value) -> Option<(String, f64)> {
    find_in_tree(value, "", &|v| match v {
        toml::Value::Float(f) if !f.is_finite() => Some(*f),
        _ => None,
    })
}

impl Deck {
    /// Every number of the deck (positions, boxes, gradients, forces, pressures, directions,
    /// tables) must be finite: the first NaN or infinity is refused, naming its key.
    fn check_finite(&self) -> Result<(), ModelError> {
        let value =
            toml::Value::try_from(self).map_err(|e| ModelError::Parse(format!("deck: {e}")))?;
        match first_non_finite(&value) {
            Some((key, v)) => Err(ModelError::invalid(
                key,
                format!("must be a finite number, got {v}"),
            )),
            None => Ok(()),
        }
    }
}

/// The keys of a motion, of which a motion table holds exactly one.
const MOTION_KEYS: [&str; 4] = ["velocity", "table", "force", "servo"];

/// A motion given two ways (`{ velocity = V, table = … }`), which serde's untagged motions
/// would read as the first and silently drop the second: the first such table, with its path
/// and the keys it gives.
fn first_double_motion(value: &toml::Value) -> Option<(String, Vec<&'static str>)> {
    find_in_tree(value, "", &|v| {
        let t = v.as_table()?;
        let given: Vec<&'static str> = MOTION_KEYS
            .iter()
            .copied()
            .filter(|k| t.contains_key(*k))
            .collect();
        (given.len() > 1).then_some(given)
    })
}

/// Refuses a motion given two ways, naming it.
fn check_double_motion(table: &toml::Table) -> Result<(), ModelError> {
    match first_double_motion(&toml::Value::Table(table.clone())) {
        Some((key, given)) => Err(ModelError::invalid(
            key,
            format!(
                "gives both {}: a motion is one of velocity, table, force or servo",
                given.join(" and ")
            ),
        )),
        None => Ok(()),
    }
}

/// Parses deck text into a TOML table, without interpreting it.
pub fn parse_table(text: &str) -> Result<toml::Table, ModelError> {
    text.parse::<toml::Table>()
        .map_err(|e| ModelError::Parse(format!("not valid TOML: {}", e.message())))
}

/// Applies `KEY=VALUE` to a deck table: `KEY` is a dotted path (`material.young_modulus`, or
/// `boundary.0.uy` for the first `[[boundary]]`); `VALUE` is a TOML value (`30e9`, `"auto"`,
/// `[1, 2]`, `{ velocity = -0.01 }`); a bare word that is not TOML is taken as a string.
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ModelError> {
    let (key, value) = assignment.split_once('=').ok_or_else(|| {
        ModelError::Parse(format!(
            "--set {assignment}: expected KEY=VALUE, e.g. material.young_modulus=30e9"
        ))
    })?;
    let key = key.trim();
    let value_text = value.trim();
    if key.is_empty() || value_text.is_empty() {
        return Err(ModelError::Parse(format!(
            "--set {assignment}: expected KEY=VALUE with a non-empty key and value"
        )));
    }
    let value: toml::Value = format!("v = {value_text}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value_text.to_string()));
    let parts: Vec<&str> = key.split('.').collect();
    let mut root = toml::Value::Table(std::mem::take(table));
    let result = set_path(&mut root, &parts, value, assignment);
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    result
}

fn set_path(
    root: &mut toml::Value,
    parts: &[&str],
    value: toml::Value,
    assignment: &str,
) -> Result<(), ModelError> {
    let mut cur = root;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let idx: usize = part.parse().map_err(|_| {
                    ModelError::Parse(format!(
                        "--set {assignment}: `{}` is a list; give an index, e.g. {}.0",
                        parts[..i].join("."),
                        parts[..i].join(".")
                    ))
                })?;
                let len = a.len();
                let slot = a.get_mut(idx).ok_or_else(|| {
                    ModelError::Parse(format!(
                        "--set {assignment}: `{}` has {len} entries; index {idx} is out of range",
                        parts[..i].join(".")
                    ))
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(ModelError::Parse(format!(
                    "--set {assignment}: `{}` is a value, not a table",
                    parts[..i].join(".")
                )))
            }
        };
    }
    Ok(())
}

impl Deck {
    /// Parses deck text, applies the `--set` overrides in order, and range-checks every value.
    pub fn parse(text: &str, overrides: &[String]) -> Result<Deck, ModelError> {
        if overrides.is_empty() {
            check_double_motion(&parse_table(text)?)?;
            // Parsing the text directly keeps line and column in the message.
            let deck: Deck = toml::from_str(text)
                .map_err(|e| ModelError::Parse(with_suggestion(&e.to_string())))?;
            deck.validate()?;
            return Ok(deck);
        }
        let mut table = parse_table(text)?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        Self::from_table(table).map_err(|e| match e {
            // a value of the wrong type: the message names the TOML line, and here the
            // override that gave it
            ModelError::Parse(m) => match Self::culprit(text, overrides) {
                Some(o) => ModelError::Parse(format!("--set {o}: {m}")),
                None => ModelError::Parse(m),
            },
            other => other,
        })
    }

    /// The first of `overrides` after which the deck `text` no longer parses (none when the
    /// deck alone does not).
    fn culprit<'a>(text: &str, overrides: &'a [String]) -> Option<&'a str> {
        let mut table = parse_table(text).ok()?;
        Self::from_table(table.clone()).ok()?;
        for o in overrides {
            apply_override(&mut table, o).ok()?;
            if let Err(ModelError::Parse(_)) = Self::from_table(table.clone()) {
                return Some(o);
            }
        }
        None
    }

    /// Interprets a TOML table as a deck (unknown keys refused) and range-checks it. The table
    /// is written out and parsed again so that a message shows the line (with overrides
    /// applied) where the problem is.
    pub fn from_table(table: toml::Table) -> Result<Deck, ModelError> {
        check_double_motion(&table)?;
        let text = toml::to_string(&table)
            .map_err(|e| ModelError::Parse(format!("deck with overrides: {e}")))?;
        let deck: Deck = toml::from_str(&text).map_err(|e| {
            ModelError::Parse(format!(
                "{} (in the deck with the --set overrides applied)",
                with_suggestion(&e.to_string())
            ))
        })?;
        deck.validate()?;
        Ok(deck)
    }

    /// The deck as TOML text (what `deck.toml` of a run folder holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Names of the boundaries and then the platens, in deck order.
    pub fn boundary_names(&self) -> Vec<String> {
        let platens = self.platen.iter().map(|p| p.name.clone());
        self.boundary
            .iter()
            .map(|b| b.name.clone())
            .chain(platens)
            .collect()
    }
}

/// Appends "did you mean `…`?" to serde's "unknown field `x`, expected one of `a`, `b`" message,
/// with the valid key nearest to the unknown one (edit distance).
pub fn with_suggestion(message: &str) -> String {
    let message = &explain_variants(message);
    let Some(rest) = message.split("unknown field `").nth(1) else {
        return message.trim_end().to_string();
    };
    let Some((unknown, expected)) = rest.split_once('`') else {
        return message.trim_end().to_string();
    };
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    let best = candidates
        .iter()
        .min_by_key(|c| strsim::levenshtein(unknown, c));
    match best {
        Some(b) => format!(
            "{}\nunknown key `{unknown}`: did you mean `{b}`?",
            message.trim_end()
        ),
        None => message.trim_end().to_string(),
    }
}

/// Replaces serde's "data did not match any variant of untagged enum X" with the forms valid
/// for that value.
fn explain_variants(message: &str) -> String {
    let forms = [
        ("MotionDeck", "a motion must be \"fixed\", { velocity = V } (m/s) or { table = [[t, u], ...] } (s, m)"),
        ("TimeStepDeck", "solver.time_step must be a number of seconds or \"auto\""),
        ("DirectionDeck", "a sensor direction must be \"normal\" or a vector [x, y, z]"),
    ];
    let mut m = message.to_string();
    for (name, text) in forms {
        m = m.replace(
            &format!("data did not match any variant of untagged enum {name}"),
            text,
        );
    }
    m
}

/// A face of the bounding box as a deck names it (`x-`, `y+`, …): axis index and side (false =
/// min, true = max).
pub fn parse_face(face: &str) -> Option<(usize, bool)> {
    let mut c = face.chars();
    let axis = match c.next()? {
        'x' => 0,
        'y' => 1,
        'z' => 2,
        _ => return None,
    };
    let side = match c.next()? {
        '-' => false,
        '+' => true,
        _ => return None,
    };
    c.next().is_none().then_some((axis, side))
}

/// Piecewise-linear interpolation in a `[[t, v], …]` table, constant outside it.
pub fn interpolate(table: &[[f64; 2]], t: f64) -> f64 {
    match table.iter().position(|r| r[0] > t) {
        None => table.last().map_or(0.0, |r| r[1]),
        Some(0) => table[0][1],
        Some(i) => {
            let (a, b) = (table[i - 1], table[i]);
            a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn override_sets_nested_and_indexed_values() {
        let mut t = parse_table("[a]\nb = 1\n[[c]]\nd = 2\n").unwrap();
        apply_override(&mut t, "a.b=3.5").unwrap();
        apply_override(&mut t, "c.0.d = { velocity = 1 }").unwrap();
        apply_override(&mut t, "a.e=auto").unwrap();
        assert_eq!(t["a"]["b"].as_float(), Some(3.5));
        assert_eq!(t["a"]["e"].as_str(), Some("auto"));
        assert_eq!(t["c"][0]["d"]["velocity"].as_integer(), Some(1));
        assert!(apply_override(&mut t, "nokey").is_err());
        assert!(apply_override(&mut t, "c.5.d=1").is_err());
        assert!(apply_override(&mut t, "a.b.c=1").is_err());
    }

    #[test]
    fn unknown_key_gets_the_nearest_valid_one() {
        let text = "[lattice]\nmodule_length = 0.01\nmodules = [1, 1, 1]\n[material]\nyoung_modulas = 1e9\n";
        let e = Deck::parse(text, &[]).unwrap_err().to_string();
        assert!(e.contains("did you mean `young_modulus`"), "{e}");
        assert!(e.contains("line 5"), "{e}");
    }

    #[test]
    fn bad_motion_names_the_valid_forms_and_the_line() {
        let text = "[lattice]\nmodule_length = 0.01\nmodules = [1, 1, 1]\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.25\ndensity = 1.0\nfracture_energy = 1.0\nd_eq = 1.0\n[solver]\nduration = 1.0\n[[boundary]]\nname = \"b\"\nnodes = { face = \"x-\" }\nux = { velocty = 1.0 }\n";
        let e = Deck::parse(text, &[]).unwrap_err().to_string();
        assert!(
            e.contains("{ velocity = V }") && e.contains("line 15"),
            "{e}"
        );
        let e = Deck::parse(text, &["solver.duration=2.0".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("{ velocity = V }") && e.contains("boundary.ux"),
            "{e}"
        );
    }

    #[test]
    fn interpolation_is_piecewise_linear_and_clamped() {
        let t = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]];
        assert_eq!(interpolate(&t, -1.0), 0.0);
        assert_eq!(interpolate(&t, 0.5), 1.0);
        assert_eq!(interpolate(&t, 2.0), 2.0);
        assert_eq!(interpolate(&t, 9.0), 2.0);
    }
}
