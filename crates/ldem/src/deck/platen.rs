//! The deck's `[[platen]]` and `[[gauge]]` tables (docs/deck.md): rigid bodies that load the
//! specimen through unilateral contact, and the relative displacements a test measures. Input
//! only, range-checked here; `crate::loading::platen` and `crate::loading::gauge` build them.

use super::{check_name, check_node_set, check_ramp, check_table, Axis, NodeSetDeck};
use crate::error::ModelError;
use serde::{Deserialize, Serialize};

/// `[[platen]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatenDeck {
    /// Name: history columns `NAME_u`, `NAME_f`, `NAME_contacts` (and `NAME_ux` … `NAME_fz`).
    pub name: String,
    /// Its surface.
    pub shape: PlatenShapeDeck,
    /// How it moves along its normal.
    pub motion: PlatenMotionDeck,
    /// `"fixed"` (the platen translates along its normal) or, for a plane, `"free"` (it also
    /// tilts on a spherical seat at its `point`).
    #[serde(default = "default_rotation")]
    pub rotation: String,
    /// `"none"` (frictionless) or `"stick"` (nodes in contact do not slide along it).
    #[serde(default = "default_friction")]
    pub friction: String,
    /// Mass of a force-controlled platen, kg (default: the mass of the nodes within its reach).
    #[serde(default)]
    pub mass: Option<f64>,
    /// Depth of a cap, m: the specimen's surface nodes facing the platen within this depth of
    /// its seated surface bear on it from the start, as through a capping compound or a bearing
    /// strip that fills the gaps of an uneven face (default: none, bare contact).
    #[serde(default)]
    pub cap: Option<f64>,
}

fn default_rotation() -> String {
    "fixed".into()
}

fn default_friction() -> String {
    "none".into()
}

/// The surface of a platen. `normal` is the unit direction the platen pushes in (into the
/// specimen) and moves along.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum PlatenShapeDeck {
    /// A flat platen through `point`, infinite, or a strip of `half_width` (m) on each side of
    /// `point` along `width_axis`.
    Plane {
        /// A point of its face at rest, m.
        point: [f64; 3],
        /// Direction it pushes in.
        normal: [f64; 3],
        /// Half its width, m (absent: unbounded).
        #[serde(default)]
        half_width: Option<f64>,
        /// The axis its width lies along.
        #[serde(default)]
        width_axis: Option<Axis>,
    },
    /// A roller or loading nose: a cylinder of `radius` about an `axis` through `center`
    /// (the two coordinates across the axis, m).
    Cylinder {
        /// Axis of the cylinder.
        axis: Axis,
        /// Its centre across the axis, m.
        center: [f64; 2],
        /// m
        radius: f64,
        /// Direction it pushes in (default: none; needed unless its motion is `"fixed"`).
        #[serde(default)]
        normal: Option<[f64; 3]>,
    },
    /// A concave jaw (the curved jaws of the ISRM Brazilian test): the inside of a cylinder of
    /// `radius` about an `axis` through `center`, over the arc within `half_width` (m) of the
    /// line from `center` against `normal`.
    Jaw {
        /// Axis of its curvature.
        axis: Axis,
        /// Its centre of curvature across the axis, m.
        center: [f64; 2],
        /// m
        radius: f64,
        /// Direction it pushes in.
        normal: [f64; 3],
        /// Half the chord of its arc, m.
        half_width: f64,
    },
}

/// `motion`: `"fixed"`, `{ velocity = V }`, `{ table = [[t, u], …] }`, `{ force = [[t, F], …] }`
/// or `{ servo = { gauge = NAME, rate = R } }`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PlatenMotionDeck {
    /// `"fixed"`.
    Keyword(String),
    /// Constant velocity along the normal, m/s, optionally reached from rest over `ramp` s.
    Velocity {
        /// m/s
        velocity: f64,
        /// s
        #[serde(default)]
        ramp: Option<f64>,
    },
    /// Displacement along the normal (m) over time (s), constant after the last point.
    Table {
        /// `[[t, u], …]`
        table: Vec<[f64; 2]>,
    },
    /// Total force along the normal (N) over time (s); the platen moves by Newton's law.
    Force {
        /// `[[t, F], …]`
        force: Vec<[f64; 2]>,
    },
    /// Velocity set by a controller so that a gauge opens at `rate`.
    Servo {
        /// The controller.
        servo: ServoDeck,
    },
}

/// A closed-loop controller: the platen's velocity is `gain × (e + ∫e dt / integral_time)`,
/// with the error `e = rate·t − d(t)` and `d` the gauge's reading (its change from the start),
/// so that the gauge follows `rate`; without `integral_time` the loop is proportional only.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoDeck {
    /// The `[[gauge]]` it follows.
    pub gauge: String,
    /// m/s of the gauge.
    pub rate: f64,
    /// 1/s: platen velocity per metre of gauge error (default: see docs/deck.md).
    #[serde(default)]
    pub gain: Option<f64>,
    /// s: the integral action's time `T_i` (none: a proportional loop).
    #[serde(default)]
    pub integral_time: Option<f64>,
}

/// `[[gauge]]`: the relative displacement of two node sets (`from`, `to`, along `direction`),
/// or the mean displacement of one set (`nodes`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaugeDeck {
    /// Name: history columns `NAME_d`, `NAME_dx`, `NAME_dy`, `NAME_dz`, or `NAME_ux` … `NAME_uz`.
    pub name: String,
    /// First end.
    #[serde(default)]
    pub from: Option<NodeSetDeck>,
    /// Second end.
    #[serde(default)]
    pub to: Option<NodeSetDeck>,
    /// Direction of `NAME_d` (default: from `from` to `to` at rest).
    #[serde(default)]
    pub direction: Option<[f64; 3]>,
    /// Instead of `from`/`to`: the nodes whose mean displacement it reads.
    #[serde(default)]
    pub nodes: Option<NodeSetDeck>,
}

/// `v` with unit length, or an error naming `key`.
pub fn unit(key: &str, v: [f64; 3]) -> Result<[f64; 3], ModelError> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 {
        Ok([v[0] / n, v[1] / n, v[2] / n])
    } else {
        Err(ModelError::invalid(key, "the vector must not be zero"))
    }
}

/// Range checks of the platens and gauges, naming the key.
pub fn validate(platens: &[PlatenDeck], gauges: &[GaugeDeck]) -> Result<(), ModelError> {
    let mut names = std::collections::HashSet::new();
    for (i, g) in gauges.iter().enumerate() {
        let key = format!("gauge[{i}]");
        check_name(&format!("{key}.name"), &g.name)?;
        if !names.insert(g.name.clone()) {
            return Err(ModelError::invalid(
                format!("{key}.name"),
                format!("\"{}\" is used twice", g.name),
            ));
        }
        match (&g.from, &g.to, &g.nodes) {
            (Some(a), Some(b), None) => {
                check_node_set(&format!("{key}.from"), a)?;
                check_node_set(&format!("{key}.to"), b)?;
            }
            (None, None, Some(n)) => check_node_set(&format!("{key}.nodes"), n)?,
            _ => {
                return Err(ModelError::invalid(
                    key,
                    "give from and to (a relative displacement) or nodes (a mean displacement)",
                ))
            }
        }
        if let Some(d) = g.direction {
            unit(&format!("{key}.direction"), d)?;
        }
    }
    for (i, p) in platens.iter().enumerate() {
        let key = format!("platen[{i}]");
        check_name(&format!("{key}.name"), &p.name)?;
        if !names.insert(p.name.clone()) {
            return Err(ModelError::invalid(
                format!("{key}.name"),
                format!("\"{}\" is used twice", p.name),
            ));
        }
        validate_shape(&format!("{key}.shape"), &p.shape)?;
        validate_motion(&format!("{key}.motion"), &p.motion, &p.shape, gauges)?;
        let flat = matches!(p.shape, PlatenShapeDeck::Plane { .. });
        if p.rotation != "fixed" && !(p.rotation == "free" && flat) {
            return Err(ModelError::invalid(
                format!("{key}.rotation"),
                format!(
                    "must be \"fixed\" (the platen translates along its normal) or, for a \
                     plane platen, \"free\" (it also tilts on a spherical seat at its point), \
                     got \"{}\"{}",
                    p.rotation,
                    if p.rotation == "free" {
                        " on a roller or jaw"
                    } else {
                        ""
                    }
                ),
            ));
        }
        if p.friction != "none" && p.friction != "stick" {
            return Err(ModelError::invalid(
                format!("{key}.friction"),
                format!("must be \"none\" or \"stick\", got \"{}\"", p.friction),
            ));
        }
        if let Some(m) = p.mass {
            positive(&format!("{key}.mass"), m)?;
        }
        if let Some(c) = p.cap {
            positive(&format!("{key}.cap"), c)?;
        }
    }
    Ok(())
}

fn positive(key: &str, v: f64) -> Result<(), ModelError> {
    if v > 0.0 {
        Ok(())
    } else {
        Err(ModelError::invalid(
            key,
            format!("must be a positive number, got {v}"),
        ))
    }
}

fn validate_shape(key: &str, s: &PlatenShapeDeck) -> Result<(), ModelError> {
    match s {
        PlatenShapeDeck::Plane {
            normal,
            half_width,
            width_axis,
            ..
        } => {
            let n = unit(&format!("{key}.plane.normal"), *normal)?;
            match (half_width, width_axis) {
                (None, None) => {}
                (Some(w), Some(a)) => {
                    positive(&format!("{key}.plane.half_width"), *w)?;
                    if n[a.index()].abs() > 1e-9 {
                        return Err(ModelError::invalid(
                            format!("{key}.plane.width_axis"),
                            "must lie in the platen's face (perpendicular to its normal)",
                        ));
                    }
                }
                _ => {
                    return Err(ModelError::invalid(
                        format!("{key}.plane"),
                        "give both half_width and width_axis for a strip, or neither",
                    ))
                }
            }
        }
        PlatenShapeDeck::Cylinder {
            axis,
            radius,
            normal,
            ..
        } => {
            positive(&format!("{key}.cylinder.radius"), *radius)?;
            if let Some(n) = normal {
                across_axis(&format!("{key}.cylinder.normal"), *n, *axis)?;
            }
        }
        PlatenShapeDeck::Jaw {
            axis,
            radius,
            normal,
            half_width,
            ..
        } => {
            positive(&format!("{key}.jaw.radius"), *radius)?;
            positive(&format!("{key}.jaw.half_width"), *half_width)?;
            across_axis(&format!("{key}.jaw.normal"), *normal, *axis)?;
            if half_width >= radius {
                return Err(ModelError::invalid(
                    format!("{key}.jaw.half_width"),
                    format!("must be less than the radius {radius} m"),
                ));
            }
        }
    }
    Ok(())
}

/// A motion direction of a roller or jaw must lie across its axis.
fn across_axis(key: &str, n: [f64; 3], axis: Axis) -> Result<(), ModelError> {
    let u = unit(key, n)?;
    if u[axis.index()].abs() > 1e-9 {
        return Err(ModelError::invalid(
            key,
            "must be perpendicular to the axis",
        ));
    }
    Ok(())
}

fn validate_motion(
    key: &str,
    m: &PlatenMotionDeck,
    shape: &PlatenShapeDeck,
    gauges: &[GaugeDeck],
) -> Result<(), ModelError> {
    match m {
        PlatenMotionDeck::Keyword(k) if k == "fixed" => return Ok(()),
        PlatenMotionDeck::Keyword(k) => {
            return Err(ModelError::invalid(
                key,
                format!(
                    "must be \"fixed\", {{ velocity = V }}, {{ table = [[t, u], ...] }}, \
                     {{ force = [[t, F], ...] }} or {{ servo = {{ gauge = NAME, rate = R }} }}, got \"{k}\""
                ),
            ))
        }
        PlatenMotionDeck::Velocity { ramp, .. } => check_ramp(key, *ramp)?,
        PlatenMotionDeck::Table { table } => check_table(&format!("{key}.table"), table)?,
        PlatenMotionDeck::Force { force } => check_table(&format!("{key}.force"), force)?,
        PlatenMotionDeck::Servo { servo } => {
            if !gauges.iter().any(|g| g.name == servo.gauge) {
                return Err(ModelError::invalid(
                    format!("{key}.servo.gauge"),
                    format!("no [[gauge]] is named \"{}\"", servo.gauge),
                ));
            }
            if let Some(g) = servo.gain {
                positive(&format!("{key}.servo.gain"), g)?;
            }
            if let Some(t) = servo.integral_time {
                positive(&format!("{key}.servo.integral_time"), t)?;
            }
        }
    }
    if let PlatenShapeDeck::Cylinder { normal: None, .. } = shape {
        return Err(ModelError::invalid(
            key.to_string(),
            "a moving cylinder needs shape.cylinder.normal, the direction it moves in",
        ));
    }
    Ok(())
}
