//! The derived model as `ldem check` shows it and `model.json` stores it: counts, masses, the
//! time step and its stability bound, and the material constants of Eqs. 1–2, 7–8, 12–16 for
//! both bar types (the spirit of the paper's Table 2).

use crate::geometry::lattice::BarType;
use crate::model::Model;
use serde_json::{json, Value};

/// The derived model as one JSON object (keys of docs/files.md).
pub fn model_json(model: &Model) -> Value {
    let all = (model.all_bars_json.clone()).unwrap_or_else(|| all_bars_json(model));
    let normal = all["bars_normal"].as_u64().unwrap_or(0) as usize;
    let m = &model.material;
    let deck = &model.deck;
    let c_p = (deck.material.young_modulus / deck.material.density).sqrt();
    let l = deck.lattice.module_length;
    let bar_json = |t: BarType| {
        let p = m.of(t);
        json!({
            "length_m": p.length_m,
            "area_m2": p.area_m2,
            "ea_n": p.ea_n,
            "fracture_area_m2": p.fracture_area_m2,
            "kr": p.kr,
            "l_cr_m": p.l_cr_m,
            "limit_strain_mean": p.kr * m.critical_strain_mean,
            "fracture_energy_per_bar_j": deck.material.fracture_energy * p.fracture_area_m2,
        })
    };
    json!({
        "format_version": ldem_format::FORMAT_VERSION,
        "title": deck.title,
        "nodes": model.nodes(),
        "bars": model.bars(),
        "bars_normal": normal,
        "bars_diagonal": model.bars() - normal,
        "modules": model.lattice.modules,
        "module_length_m": l,
        "total_mass_kg": model.mass.iter().sum::<f64>(),
        "time_step_s": model.time_step,
        "stable_time_step_s": model.stable_time_step,
        "gershgorin_time_step_s": model.gershgorin_time_step,
        "power_iterations": model.power_iterations,
        // Δt in units of L/c_p with c_p = sqrt(E/ρ), the scale of theory.md §3
        "time_step_over_l_by_cp": model.time_step * c_p / l,
        // uniaxial-strain wave speed sqrt(C11/ρ), C11 = 2ΦE + 8δΦE/9 (theory.md §2)
        "p_wave_speed_m_per_s": ((2.0 * m.phi + 8.0 * m.delta * m.phi / 9.0) * deck.material.young_modulus / deck.material.density).sqrt(),
        "steps": model.steps,
        "duration_s": deck.solver.duration,
        "damping_per_s": model.damping,
        "stiffness_damping_s": model.stiffness_damping,
        "load_against": deck.output.load_against,
        "sampling_rate_hz": 1.0 / (model.time_step * deck.output.sensors_every as f64),
        "memory_estimate_bytes": model.memory_estimate_bytes(),
        "boundaries": model.boundaries.iter().map(|b| json!({
            "name": b.name, "nodes": b.nodes.len(), "motion_direction": b.motion_direction,
        })).collect::<Vec<_>>(),
        "loads": model.loads.iter().map(|l| json!({"name": l.name, "nodes": l.nodes.len()})).collect::<Vec<_>>(),
        "contact_scan_every_steps": (!model.platens.is_empty()).then(|| crate::model::scan::scan_interval(model)),
        "platens": model.platens.iter().zip(&deck.platen).map(|(p, d)| json!({
            "name": p.name, "drive": p.drive_name(), "normal": p.normal,
            "candidate_nodes": p.candidates.len(), "capped_nodes": p.capped(), "initial_gap_m": p.initial_gap, "seating_m": p.seating, "reach_m": p.reach,
            "mass_kg": match p.drive { crate::loading::platen::Drive::Force { mass, .. } => Some(mass), _ => None },
            "servo_gain_per_s": match p.drive { crate::loading::platen::Drive::Servo { gain, .. } => Some(gain), _ => None },
            "servo_integral_time_s": match &d.motion { crate::deck::PlatenMotionDeck::Servo { servo } => servo.integral_time, _ => None },
            "rotation": if p.seat.is_some() { "free" } else { "fixed" },
            "seat_axes": p.seat.map(|s| s.axes),
            "seat_inertia_kg_m2": p.seat.map(|s| s.inertia.map(|i| if i.is_finite() { Some(i) } else { None })),
        })).collect::<Vec<_>>(),
        "gauges": model.gauges.iter().map(|g| json!({"name": g.name, "nodes": g.nodes().len()})).collect::<Vec<_>>(),
        "sensors": model.sensors.iter().zip(&deck.sensor).map(|(s, d)| json!({
            "name": s.name, "node": s.node,
            "position_m": model.x0[s.node as usize], "direction": s.direction,
            "acquisition": d.acquisition,
        })).collect::<Vec<_>>(),
        "material": {
            "young_modulus_pa": deck.material.young_modulus,
            "poisson_ratio": deck.material.poisson_ratio,
            "density_kg_m3": deck.material.density,
            "fracture_energy_n_per_m": deck.material.fracture_energy,
            "phi": m.phi,
            "delta": m.delta,
            "d_eq_m": m.d_eq_m,
            "critical_strain_mean": m.critical_strain_mean,
            "tensile_strength_bar_pa": deck.material.young_modulus * m.critical_strain_mean,
            "normal": bar_json(BarType::Normal),
            "diagonal": bar_json(BarType::Diagonal),
        },
        "random_field": random_field_json(model, &all),
        "warnings": model.warnings,
    })
}

/// Mean, coefficient of variation (sample standard deviation over mean), smallest and largest
/// of the values.
pub fn realised_stats(v: impl ExactSizeIterator<Item = f64> + Clone) -> Value {
    let n = v.len() as f64;
    let mean = v.clone().sum::<f64>() / n;
    let var = v.clone().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    let (min, max) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    json!({ "mean": mean, "cv": var.sqrt() / mean, "min": min, "max": max })
}

/// The random fields as asked for and as realised over the model's bars (a region's
/// critical-strain factor scales `ε_p` and, squared, `G_f` of its bars, and so shows here).
fn random_field_json(model: &Model, all: &Value) -> Value {
    let m = &model.deck.material;
    json!({
        "correlation": m.correlation,
        "correlation_length_m": m.correlation_length,
        "requested": {
            "fracture_energy_mean_n_per_m": m.fracture_energy,
            "fracture_energy_cv": m.fracture_energy_cv,
            "young_modulus_cv": m.young_modulus_cv,
        },
        "fracture_energy_n_per_m": all["fracture_energy_n_per_m"],
        "critical_strain": all["critical_strain"],
        "young_modulus_pa": all["young_modulus_pa"],
    })
}

/// What `model.json` says of all the bars of a model that holds them all: the normal bars'
/// count and the random fields as realised over the bars ([`Model::all_bars_json`]).
pub fn all_bars_json(model: &Model) -> Value {
    assert_eq!(
        model.held_bars(),
        0..model.bars(),
        "a model that holds every bar"
    );
    let bars = 0..model.bars();
    let normal = (bars.clone())
        .filter(|&b| model.bar_type(b) == BarType::Normal)
        .count();
    json!({
        "bars_normal": normal,
        "fracture_energy_n_per_m": realised_stats(bars.clone().map(|b| model.bar_fracture_energy(b))),
        "critical_strain": realised_stats(model.critical_strain.iter().copied()),
        "young_modulus_pa": realised_stats(bars.map(|b| model.bar_young_modulus(b))),
    })
}
