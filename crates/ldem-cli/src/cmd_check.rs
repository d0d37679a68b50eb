//! `ldem check`: validates a deck and prints the derived model (the paper's Table 2 and more),
//! with a duration estimate from a few timed steps of the model itself.

use crate::load_model;
use anyhow::Result;
use ldem::solver::{Solver, State};
use ldem::Model;
use serde_json::Value;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `ldem check`.
#[derive(clap::Args)]
pub struct CheckArgs {
    /// The deck (TOML).
    pub deck: PathBuf,
    /// Override a deck value, e.g. --set material.young_modulus=30e9 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Worker threads of the timing (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// Seconds per step measured over a few steps of the model, with the energies measured every
/// `output.history_every` steps as in a run.
pub fn seconds_per_step(model: &Model, threads: usize) -> f64 {
    let every = model.deck.output.history_every.max(1) as u32;
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(_) => return f64::NAN,
    };
    pool.install(|| {
        let mut solver = Solver::new(model);
        let mut state = State::new(model);
        let mut ev = Vec::new();
        solver.step(&mut state, true, &mut ev);
        // time whole steps for at least 0.3 s (small models need many for a stable rate)
        let t = Instant::now();
        let mut n = 0u32;
        while n < 3 || (t.elapsed().as_secs_f64() < 0.3 && n < 100_000) {
            n += 1;
            solver.step(&mut state, n.is_multiple_of(every), &mut ev);
        }
        t.elapsed().as_secs_f64() / n as f64
    })
}

/// The derived model with the run's memory and duration estimates.
pub fn check_json(model: &Model, threads: usize) -> Value {
    let mut j = ldem::model::derived::model_json(model);
    let sps = seconds_per_step(model, threads);
    j["estimated_wall_seconds"] = (sps * model.steps as f64).into();
    // a process of `mpirun -n N ldem run` sweeps whole chunks
    j["sweep_chunks"] = Solver::new(model).chunks().into();
    j["estimate_threads"] = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map(|p| p.current_num_threads())
        .unwrap_or(1)
        .into();
    j
}

fn human_bytes(b: f64) -> String {
    if b > 1e9 {
        format!("{:.2} GB", b / 1e9)
    } else {
        format!("{:.1} MB", b / 1e6)
    }
}

fn human_seconds(s: f64) -> String {
    if s > 3600.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s > 60.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{s:.1} s")
    }
}

/// Runs `ldem check`.
pub fn run(args: CheckArgs) -> Result<()> {
    let model = load_model(&args.deck, &args.set, 1, !args.json, None)?;
    let j = check_json(&model, crate::cores::check_threads(args.threads)?);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&j)?);
        return Ok(());
    }
    print_rows(&model.deck.title, &j);
    print_bar_types(&j["material"]);
    print_random_field(&j["random_field"]);
    for w in j["warnings"].as_array().into_iter().flatten() {
        println!("warning: {}", w.as_str().unwrap_or_default());
    }
    print_estimates(&j);
    print_items(&j);
    Ok(())
}

/// The model's numbers, a row each.
fn print_rows(title: &str, j: &Value) {
    let f = |k: &str| j[k].as_f64().unwrap_or(f64::NAN);
    let m = &j["material"];
    let mf = |k: &str| m[k].as_f64().unwrap_or(f64::NAN);
    println!("{title}");
    println!("{}", "-".repeat(72));
    let rows: Vec<(String, String)> = vec![
        ("Total number of nodes".into(), format!("{}", j["nodes"])),
        (
            "Total number of bars (normal / diagonal)".into(),
            format!(
                "{} ({} / {})",
                j["bars"], j["bars_normal"], j["bars_diagonal"]
            ),
        ),
        ("Modules".into(), format!("{}", j["modules"])),
        (
            "Chunks of the sweep (most MPI processes)".into(),
            format!("{}", j["sweep_chunks"]),
        ),
        (
            "Basic module length".into(),
            format!("{:.5e} m", f("module_length_m")),
        ),
        (
            "Total mass".into(),
            format!("{:.6e} kg", f("total_mass_kg")),
        ),
        (
            "Integration time step".into(),
            format!(
                "{:.4e} s ({:.3} L/c_p)",
                f("time_step_s"),
                f("time_step_over_l_by_cp")
            ),
        ),
        (
            "Stability limit 2/w_max (Gershgorin bound)".into(),
            format!(
                "{:.4e} s ({:.4e} s)",
                f("stable_time_step_s"),
                f("gershgorin_time_step_s")
            ),
        ),
        (
            "Total time of integration / steps".into(),
            format!("{:.4e} s / {}", f("duration_s"), j["steps"]),
        ),
        (
            "Damping factor D_f / stiffness damping beta".into(),
            format!(
                "{:.4e} 1/s / {:.4e} s",
                f("damping_per_s"),
                f("stiffness_damping_s")
            ),
        ),
        (
            "Sensor sampling rate".into(),
            format!("{:.4e} Hz", f("sampling_rate_hz")),
        ),
        (
            "Young's modulus / Poisson's ratio".into(),
            format!("{:.4e} Pa / {}", mf("young_modulus_pa"), m["poisson_ratio"]),
        ),
        (
            "Specific mass".into(),
            format!("{} kg/m3", m["density_kg_m3"]),
        ),
        (
            "Specific fracture energy G_f (mean)".into(),
            format!("{} N/m", m["fracture_energy_n_per_m"]),
        ),
        (
            "delta / Phi".into(),
            format!("{:.6} / {:.6}", mf("delta"), mf("phi")),
        ),
        (
            "Equivalent length d_eq".into(),
            format!("{:.6e} m", mf("d_eq_m")),
        ),
        (
            "Critical strain eps_p (mean) / E eps_p".into(),
            format!(
                "{:.6e} / {:.4e} Pa",
                mf("critical_strain_mean"),
                mf("tensile_strength_bar_pa")
            ),
        ),
    ];
    for (k, v) in rows {
        println!("{k:<44} {v}");
    }
}

/// The two bar types' geometry and law.
fn print_bar_types(m: &Value) {
    println!("\n{:<20} {:>13} {:>13}", "bar type", "normal", "diagonal");
    for (k, label) in [
        ("length_m", "length (m)"),
        ("area_m2", "area A (m2)"),
        ("ea_n", "stiffness EA (N)"),
        ("fracture_area_m2", "A_f (m2)"),
        ("kr", "K_r"),
        ("l_cr_m", "L_cr (m)"),
        ("limit_strain_mean", "eps_r (mean)"),
    ] {
        println!(
            "{label:<20} {:>13.6e} {:>13.6e}",
            m["normal"][k].as_f64().unwrap_or(f64::NAN),
            m["diagonal"][k].as_f64().unwrap_or(f64::NAN)
        );
    }
}

/// The memory and wall time the run will need.
fn print_estimates(j: &Value) {
    let f = |k: &str| j[k].as_f64().unwrap_or(f64::NAN);
    println!();
    println!(
        "{:<44} {}",
        "Memory the run will need (estimate)",
        human_bytes(f("memory_estimate_bytes"))
    );
    println!(
        "{:<44} {} on {} threads (from timed steps)",
        "Estimated duration of the run",
        human_seconds(f("estimated_wall_seconds")),
        j["estimate_threads"]
    );
}

/// A servo's loop as words: its gain and its integral time, or that it is proportional only.
fn servo_loop(p: &Value) -> String {
    let Some(gain) = p["servo_gain_per_s"].as_f64() else {
        return String::new();
    };
    match p["servo_integral_time_s"].as_f64() {
        Some(t) => format!(", gain {gain:.4e} 1/s, integral time {t:.4e} s"),
        None => format!(", gain {gain:.4e} 1/s, proportional"),
    }
}

/// The boundaries, loads, platens, gauges and sensors, a line each.
fn print_items(j: &Value) {
    for b in j["boundaries"].as_array().into_iter().flatten() {
        println!(
            "boundary {:<16} {} nodes",
            b["name"].as_str().unwrap_or(""),
            b["nodes"]
        );
    }
    for b in j["loads"].as_array().into_iter().flatten() {
        println!(
            "load     {:<16} {} nodes",
            b["name"].as_str().unwrap_or(""),
            b["nodes"]
        );
    }
    for p in j["platens"].as_array().into_iter().flatten() {
        println!(
            "platen   {:<16} {} along {}, {} candidate nodes ({} capped), seated {:.4e} m back{}",
            p["name"].as_str().unwrap_or(""),
            p["drive"].as_str().unwrap_or(""),
            p["normal"],
            p["candidate_nodes"],
            p["capped_nodes"],
            p["seating_m"].as_f64().unwrap_or(0.0),
            p["mass_kg"]
                .as_f64()
                .map_or(String::new(), |m| format!(", mass {m:.4e} kg"))
                + &servo_loop(p)
        );
        if p["rotation"] == "free" {
            let axes = &p["seat_axes"];
            // an infinite inertia (no lever about that axis) is `null` in the JSON
            let inertia = |k: usize| {
                p["seat_inertia_kg_m2"][k]
                    .as_f64()
                    .map_or("none (it does not tilt)".into(), |i| {
                        format!("{i:.4e} kg m^2")
                    })
            };
            println!(
                "{:<26}on a spherical seat: tilts about {} and {}, inertia {} and {}",
                "",
                axes[0],
                axes[1],
                inertia(0),
                inertia(1)
            );
        }
    }
    for g in j["gauges"].as_array().into_iter().flatten() {
        println!(
            "gauge    {:<16} {} nodes",
            g["name"].as_str().unwrap_or(""),
            g["nodes"]
        );
    }
    for s in j["sensors"].as_array().into_iter().flatten() {
        println!(
            "sensor   {:<16} node {} at {} along {}",
            s["name"].as_str().unwrap_or(""),
            s["node"],
            s["position_m"],
            s["direction"]
        );
    }
}

/// The random fields: asked for, and realised over the bars (mean, CV, range).
fn print_random_field(r: &serde_json::Value) {
    let q = &r["requested"];
    println!(
        "\nRandom field: {} correlation, length {} m; asked for G_f mean {} N/m, CV {}; E CV {}",
        r["correlation"].as_str().unwrap_or("?"),
        r["correlation_length_m"],
        q["fracture_energy_mean_n_per_m"],
        q["fracture_energy_cv"],
        q["young_modulus_cv"]
    );
    println!(
        "{:<20} {:>13} {:>13} {:>13} {:>13}",
        "realised over bars", "mean", "CV", "min", "max"
    );
    for (k, label) in [
        ("fracture_energy_n_per_m", "G_f (N/m)"),
        ("critical_strain", "eps_p"),
        ("young_modulus_pa", "E (Pa)"),
    ] {
        let v = |s: &str| r[k][s].as_f64().unwrap_or(f64::NAN);
        println!(
            "{label:<20} {:>13.6e} {:>13.4} {:>13.6e} {:>13.6e}",
            v("mean"),
            v("cv"),
            v("min"),
            v("max")
        );
    }
}
