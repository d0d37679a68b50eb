//! The range checks of a deck ([`Deck::validate`]): each names the key at fault and what is
//! valid, section by section (lattice, material, solver, platens and gauges, boundaries and
//! loads, sensors, output). The first fault found in that order is the one reported.

use std::collections::HashSet;

use super::{
    check_ramp, platen, BoundaryDeck, Deck, DirectionDeck, LatticeDeck, LoadDeck, MaterialDeck,
    MotionDeck, NodeSetDeck, OutputDeck, SensorDeck, ShapeDeck, SolverDeck, TimeStepDeck,
};
use crate::error::ModelError;

impl Deck {
    /// Range checks, each naming its key and the valid range.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.check_finite()?;
        check_lattice(&self.lattice)?;
        check_material(&self.material)?;
        self.check_solver(&self.solver)?;
        platen::validate(&self.platen, &self.gauge)?;
        let mut names = HashSet::new();
        for (i, b) in self.boundary.iter().enumerate() {
            check_boundary(&format!("boundary[{i}]"), b, &mut names)?;
        }
        for (i, l) in self.load.iter().enumerate() {
            check_load(&format!("load[{i}]"), l, &mut names)?;
        }
        self.check_platen_and_gauge_names(&names)?;
        let mut sensor_names = HashSet::new();
        for (i, s) in self.sensor.iter().enumerate() {
            check_sensor(i, s, &mut sensor_names)?;
        }
        super::acquisition::check_sensitivities(&self.sensor)?;
        if let Some(a) = &self.acquisition {
            a.validate()?;
        }
        self.check_output(&self.output)
    }

    fn check_solver(&self, s: &SolverDeck) -> Result<(), ModelError> {
        non_negative("solver.damping", s.damping)?;
        non_negative("solver.stiffness_damping", s.stiffness_damping)?;
        positive("solver.duration", s.duration)?;
        match &s.time_step {
            TimeStepDeck::Value(v) => positive("solver.time_step", *v)?,
            TimeStepDeck::Keyword(k) if k == "auto" => {}
            TimeStepDeck::Keyword(k) => {
                return Err(ModelError::invalid(
                    "solver.time_step",
                    format!("must be a number of seconds or \"auto\", got \"{k}\""),
                ))
            }
        }
        non_negative("solver.failure_after", s.failure_after)?;
        if s.sweep_chunks == Some(0) {
            return Err(ModelError::invalid(
                "solver.sweep_chunks",
                "must be at least 1 (leave it out for the automatic cut)",
            ));
        }
        if let Some(f) = s.failure_load_fraction {
            if !(f > 0.0 && f < 1.0) {
                return Err(ModelError::invalid(
                    "solver.failure_load_fraction",
                    format!("must lie in (0, 1), got {f}"),
                ));
            }
        }
        if let Some(b) = &s.failure_boundary {
            if !self.boundary_names().contains(b) {
                return Err(ModelError::invalid(
                    "solver.failure_boundary",
                    format!(
                        "no boundary or platen is named \"{b}\"; they are: {}",
                        self.boundary_names().join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A platen or gauge may not share the name of a boundary or load (`names`).
    fn check_platen_and_gauge_names(&self, names: &HashSet<String>) -> Result<(), ModelError> {
        for (kind, list) in [
            (
                "platen",
                self.platen.iter().map(|p| &p.name).collect::<Vec<_>>(),
            ),
            ("gauge", self.gauge.iter().map(|g| &g.name).collect()),
        ] {
            for (i, n) in list.into_iter().enumerate() {
                if names.contains(n) {
                    return Err(ModelError::invalid(
                        format!("{kind}[{i}].name"),
                        format!(
                            "\"{n}\" is also the name of a boundary or load; names must be unique"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_output(&self, o: &OutputDeck) -> Result<(), ModelError> {
        if o.history_every == 0 {
            return Err(ModelError::invalid(
                "output.history_every",
                "must be at least 1",
            ));
        }
        if o.sensors_every == 0 {
            return Err(ModelError::invalid(
                "output.sensors_every",
                "must be at least 1",
            ));
        }
        if let Some(g) = &o.load_against {
            if !self.gauge.iter().any(|x| &x.name == g) {
                let names: Vec<&str> = self.gauge.iter().map(|x| x.name.as_str()).collect();
                return Err(ModelError::invalid(
                    "output.load_against",
                    format!("no [[gauge]] is named \"{g}\" (gauges: {names:?})"),
                ));
            }
        }
        if o.checkpoint_every.is_nan() || o.checkpoint_every < 0.0 {
            return Err(ModelError::invalid(
                "output.checkpoint_every",
                format!(
                    "must be the seconds between checkpoints (0 for none), got {}",
                    o.checkpoint_every
                ),
            ));
        }
        Ok(())
    }
}

/// `v` must be a positive number.
fn positive(key: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ModelError::invalid(
            key,
            format!("must be a positive number, got {v}"),
        ))
    }
}

/// `v` must be zero or a positive number.
fn non_negative(key: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ModelError::invalid(
            key,
            format!("must be zero or positive, got {v}"),
        ))
    }
}

fn check_lattice(l: &LatticeDeck) -> Result<(), ModelError> {
    positive("lattice.module_length", l.module_length)?;
    if l.modules.contains(&0) {
        return Err(ModelError::invalid(
            "lattice.modules",
            format!("every count must be at least 1, got {:?}", l.modules),
        ));
    }
    if !l.rotation_deg.is_finite() {
        return Err(ModelError::invalid(
            "lattice.rotation_deg",
            "must be a finite angle",
        ));
    }
    if let Some(ShapeDeck::Cylinder { radius, .. }) = &l.shape {
        positive("lattice.shape.cylinder.radius", *radius)?;
    }
    if let Some(ShapeDeck::Box(b)) = &l.shape {
        check_box("lattice.shape.box", b)?;
    }
    for (i, c) in l.cut.iter().enumerate() {
        check_box(&format!("lattice.cut[{i}].box"), &c.bounds)?;
    }
    Ok(())
}

fn check_material(m: &MaterialDeck) -> Result<(), ModelError> {
    positive("material.young_modulus", m.young_modulus)?;
    if !(m.poisson_ratio > 0.0 && m.poisson_ratio < 0.5) {
        return Err(ModelError::invalid(
            "material.poisson_ratio",
            format!(
                "must lie in (0, 0.5) and should lie in [0.20, 0.30] where the lattice is near \
                 isotropic (0.25 exact), got {}",
                m.poisson_ratio
            ),
        ));
    }
    positive("material.density", m.density)?;
    positive("material.fracture_energy", m.fracture_energy)?;
    for (key, v) in [
        ("material.fracture_energy_cv", m.fracture_energy_cv),
        ("material.young_modulus_cv", m.young_modulus_cv),
    ] {
        if !(v.is_finite() && (0.0..=3.0).contains(&v)) {
            return Err(ModelError::invalid(
                key,
                format!("must lie in [0, 3] (0 = deterministic), got {v}"),
            ));
        }
    }
    non_negative("material.correlation_length", m.correlation_length)?;
    if !(m.mesh_perturbation_cv.is_finite() && (0.0..=0.2).contains(&m.mesh_perturbation_cv)) {
        return Err(ModelError::invalid(
            "material.mesh_perturbation_cv",
            format!(
                "must lie in [0, 0.2] (a fraction of the module length; the paper uses 0.025 \
                 and 0.075), got {}",
                m.mesh_perturbation_cv
            ),
        ));
    }
    match (m.critical_strain, m.d_eq) {
        (Some(_), Some(_)) => {
            return Err(ModelError::invalid(
                "material.critical_strain",
                "give either critical_strain or d_eq, not both",
            ))
        }
        (None, None) => {
            return Err(ModelError::invalid(
                "material.critical_strain",
                "give the mean critical strain (critical_strain) or the equivalent length d_eq",
            ))
        }
        (Some(e), None) => positive("material.critical_strain", e)?,
        (None, Some(d)) => positive("material.d_eq", d)?,
    }
    for (i, r) in m.region.iter().enumerate() {
        check_box(&format!("material.region[{i}].box"), &r.bounds)?;
        positive(
            &format!("material.region[{i}].critical_strain_factor"),
            r.critical_strain_factor,
        )?;
    }
    Ok(())
}

/// `name` (of the item `key`) must be new among `names`, which it joins.
fn check_unique(key: &str, name: &str, names: &mut HashSet<String>) -> Result<(), ModelError> {
    check_name(&format!("{key}.name"), name)?;
    if !names.insert(name.to_string()) {
        return Err(ModelError::invalid(
            format!("{key}.name"),
            format!("\"{name}\" is used twice; names must be unique"),
        ));
    }
    Ok(())
}

fn check_boundary(
    key: &str,
    b: &BoundaryDeck,
    names: &mut HashSet<String>,
) -> Result<(), ModelError> {
    check_unique(key, &b.name, names)?;
    check_node_set(&format!("{key}.nodes"), &b.nodes)?;
    for (c, m) in [("ux", &b.ux), ("uy", &b.uy), ("uz", &b.uz)] {
        if let Some(m) = m {
            check_motion(&format!("{key}.{c}"), m)?;
            if b.affine.is_some() {
                return Err(ModelError::invalid(
                    format!("{key}.{c}"),
                    "give either affine or ux/uy/uz, not both",
                ));
            }
        }
    }
    if let Some(a) = &b.affine {
        match (&a.rate, &a.table) {
            (Some(_), None) => {}
            (None, Some(t)) => check_table(&format!("{key}.affine.table"), t)?,
            _ => {
                return Err(ModelError::invalid(
                    format!("{key}.affine"),
                    "give exactly one of rate (1/s) or table ([[t, g], ...])",
                ))
            }
        }
    }
    if b.ux.is_none() && b.uy.is_none() && b.uz.is_none() && b.affine.is_none() {
        return Err(ModelError::invalid(
            format!("{key} ({})", b.name),
            "prescribes nothing: give ux, uy, uz (\"fixed\", { velocity = V } or { table = [[t, u], ...] }) or affine",
        ));
    }
    Ok(())
}

fn check_load(key: &str, l: &LoadDeck, names: &mut HashSet<String>) -> Result<(), ModelError> {
    check_unique(key, &l.name, names)?;
    check_node_set(&format!("{key}.nodes"), &l.nodes)?;
    match (&l.force, &l.pressure) {
        (Some(_), None) => {}
        (None, Some(_)) => {
            if !matches!(l.nodes, NodeSetDeck::Face(_)) {
                return Err(ModelError::invalid(
                    format!("{key}.pressure"),
                    "a pressure needs a face node set, e.g. nodes = { face = \"x-\" }",
                ));
            }
        }
        _ => {
            return Err(ModelError::invalid(
                key,
                "give exactly one of force = [fx, fy, fz] (N) or pressure (Pa)",
            ))
        }
    }
    if let Some(r) = &l.ramp {
        check_table(&format!("{key}.ramp"), r)?;
    }
    Ok(())
}

fn check_sensor(i: usize, s: &SensorDeck, names: &mut HashSet<String>) -> Result<(), ModelError> {
    // unique among the sensors only (a set of their own), with the shorter message of before
    check_name(&format!("sensor[{i}].name"), &s.name)?;
    if !names.insert(s.name.clone()) {
        return Err(ModelError::invalid(
            format!("sensor[{i}].name"),
            format!("\"{}\" is used twice", s.name),
        ));
    }
    if let Some(a) = &s.acquisition {
        a.validate(i)?;
    }
    match &s.direction {
        DirectionDeck::Keyword(k) if k == "normal" => {}
        DirectionDeck::Keyword(k) => {
            return Err(ModelError::invalid(
                format!("sensor[{i}].direction"),
                format!("must be \"normal\" or a vector [x, y, z], got \"{k}\""),
            ))
        }
        DirectionDeck::Vector(v) => {
            if v.iter().map(|x| x * x).sum::<f64>() == 0.0 {
                return Err(ModelError::invalid(
                    format!("sensor[{i}].direction"),
                    "the vector must not be zero",
                ));
            }
        }
    }
    Ok(())
}

pub(super) fn check_name(key: &str, name: &str) -> Result<(), ModelError> {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(ModelError::invalid(
            key,
            format!("\"{name}\" must be non-empty and use only letters, digits, _ and - (it names CSV columns)"),
        ));
    }
    Ok(())
}

pub(super) fn check_box(key: &str, b: &[[f64; 3]; 2]) -> Result<(), ModelError> {
    if b.iter().flatten().any(|v| !v.is_finite()) || (0..3).any(|i| b[0][i] > b[1][i]) {
        return Err(ModelError::invalid(
            key,
            format!("must be [[xmin, ymin, zmin], [xmax, ymax, zmax]] with min <= max, got {b:?}"),
        ));
    }
    Ok(())
}

pub(super) fn check_node_set(key: &str, n: &NodeSetDeck) -> Result<(), ModelError> {
    match n {
        NodeSetDeck::Box(b) => check_box(&format!("{key}.box"), b),
        NodeSetDeck::Surface(b) => check_box(&format!("{key}.surface"), b),
        NodeSetDeck::Face(f) => {
            if super::parse_face(f).is_none() {
                Err(ModelError::invalid(
                    format!("{key}.face"),
                    format!("\"{f}\" is not a face; valid: x-, x+, y-, y+, z-, z+"),
                ))
            } else {
                Ok(())
            }
        }
        NodeSetDeck::Nearest(p) => {
            if p.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(ModelError::invalid(
                    format!("{key}.nearest"),
                    "must be a finite point",
                ))
            }
        }
    }
}

pub(super) fn check_table(key: &str, t: &[[f64; 2]]) -> Result<(), ModelError> {
    if t.is_empty() {
        return Err(ModelError::invalid(
            key,
            "needs at least one [t, value] row",
        ));
    }
    if t.iter().flatten().any(|v| !v.is_finite()) || t.windows(2).any(|w| w[1][0] <= w[0][0]) {
        return Err(ModelError::invalid(
            key,
            "rows must be finite [t, value] with strictly increasing times",
        ));
    }
    Ok(())
}

pub(super) fn check_motion(key: &str, m: &MotionDeck) -> Result<(), ModelError> {
    match m {
        MotionDeck::Keyword(k) if k == "fixed" => Ok(()),
        MotionDeck::Keyword(k) => Err(ModelError::invalid(
            key,
            format!(
                "\"{k}\" is not a motion; valid: \"fixed\", {{ velocity = V }}, {{ table = [[t, u], ...] }}"
            ),
        )),
        MotionDeck::Velocity { velocity, ramp } => {
            if velocity.is_finite() {
                check_ramp(key, *ramp)
            } else {
                Err(ModelError::invalid(key, "velocity must be finite"))
            }
        }
        MotionDeck::Table { table } => check_table(&format!("{key}.table"), table),
    }
}
