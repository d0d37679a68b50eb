//! `ldem check`: validates a deck and prints the derived model (the paper's Table 2 and more),
//! with a duration estimate from a few timed steps of the model itself.

use crate::load_model;
use anyhow::Result;
use ldem::format::{BarTypeInfo, DerivedModel, MaterialInfo, PlatenInfo, RandomFieldInfo};
use ldem::Model;
use ldem::{Solver, State};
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

/// What `ldem check` adds to the derived model: the duration estimate from timed steps, the
/// threads it was timed on, and the chunks of the sweep (the most processes of `mpirun`).
pub struct Estimates {
    estimated_wall_seconds: f64,
    estimate_threads: usize,
    sweep_chunks: usize,
}

/// The derived model with the run's duration estimate.
pub fn check_model(model: &Model, threads: usize) -> (DerivedModel, Estimates) {
    let sps = seconds_per_step(model, threads);
    let estimates = Estimates {
        estimated_wall_seconds: sps * model.steps as f64,
        // a process of `mpirun -n N ldem run` sweeps whole chunks
        sweep_chunks: Solver::new(model).chunks(),
        estimate_threads: rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map(|p| p.current_num_threads())
            .unwrap_or(1),
    };
    (ldem::derived_model(model), estimates)
}

/// `ldem check --json`: `model.json` with the estimates' three keys.
fn check_json(d: &DerivedModel, e: &Estimates) -> Value {
    let mut j = d.to_json();
    j["estimated_wall_seconds"] = e.estimated_wall_seconds.into();
    j["sweep_chunks"] = e.sweep_chunks.into();
    j["estimate_threads"] = e.estimate_threads.into();
    j
}

/// A value as JSON writes it (`2400.0`, `[0.0,-1.0,0.0]`, `null`), as the table shows it.
fn js(v: impl serde::Serialize) -> String {
    serde_json::to_string(&v).unwrap_or_default()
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
    let (d, e) = check_model(&model, crate::cores::check_threads(args.threads)?);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&check_json(&d, &e))?);
        return Ok(());
    }
    print_rows(&model.deck.title, &d, &e);
    print_bar_types(&d.material);
    print_random_field(&d.random_field);
    for w in &d.warnings {
        println!("warning: {w}");
    }
    print_estimates(&d, &e);
    print_items(&d);
    Ok(())
}

/// The model's numbers, a row each.
fn print_rows(title: &str, j: &DerivedModel, e: &Estimates) {
    println!("{title}");
    println!("{}", "-".repeat(72));
    let rows: Vec<(&str, String)> = vec![
        ("Total number of nodes", format!("{}", j.nodes)),
        (
            "Total number of bars (normal / diagonal)",
            format!("{} ({} / {})", j.bars, j.bars_normal, j.bars_diagonal),
        ),
        ("Modules", format!("{}", j.modules)),
        (
            "Chunks of the sweep (most MPI processes)",
            format!("{}", e.sweep_chunks),
        ),
        (
            "Basic module length",
            format!("{:.5e} m", j.module_length_m),
        ),
        ("Total mass", format!("{:.6e} kg", j.total_mass_kg)),
        (
            "Integration time step",
            format!(
                "{:.4e} s ({:.3} L/c_p)",
                j.time_step_s, j.time_step_over_l_by_cp
            ),
        ),
        (
            "Stability limit 2/w_max (Gershgorin bound)",
            format!(
                "{:.4e} s ({:.4e} s)",
                j.stable_time_step_s, j.gershgorin_time_step_s
            ),
        ),
        (
            "Total time of integration / steps",
            format!("{:.4e} s / {}", j.duration_s, j.steps),
        ),
        (
            "Damping factor D_f / stiffness damping beta",
            format!(
                "{:.4e} 1/s / {:.4e} s",
                j.damping_per_s, j.stiffness_damping_s
            ),
        ),
        (
            "Sensor sampling rate",
            format!("{:.4e} Hz", j.sampling_rate_hz),
        ),
    ];
    for (k, v) in rows.into_iter().chain(material_rows(&j.material)) {
        println!("{k:<44} {v}");
    }
}

/// The material's rows of the table.
fn material_rows(m: &MaterialInfo) -> Vec<(&'static str, String)> {
    vec![
        (
            "Young's modulus / Poisson's ratio",
            format!("{:.4e} Pa / {}", m.young_modulus_pa, js(m.poisson_ratio)),
        ),
        ("Specific mass", format!("{} kg/m3", js(m.density_kg_m3))),
        (
            "Specific fracture energy G_f (mean)",
            format!("{} N/m", js(m.fracture_energy_n_per_m)),
        ),
        ("delta / Phi", format!("{:.6} / {:.6}", m.delta, m.phi)),
        ("Equivalent length d_eq", format!("{:.6e} m", m.d_eq_m)),
        (
            "Critical strain eps_p (mean) / E eps_p",
            format!(
                "{:.6e} / {:.4e} Pa",
                m.critical_strain_mean, m.tensile_strength_bar_pa
            ),
        ),
    ]
}

/// A constant of a bar type.
type OfBar = fn(&BarTypeInfo) -> f64;

/// The two bar types' geometry and law.
fn print_bar_types(m: &MaterialInfo) {
    println!("\n{:<20} {:>13} {:>13}", "bar type", "normal", "diagonal");
    let rows: [(&str, OfBar); 7] = [
        ("length (m)", |b| b.length_m),
        ("area A (m2)", |b| b.area_m2),
        ("stiffness EA (N)", |b| b.ea_n),
        ("A_f (m2)", |b| b.fracture_area_m2),
        ("K_r", |b| b.kr),
        ("L_cr (m)", |b| b.l_cr_m),
        ("eps_r (mean)", |b| b.limit_strain_mean),
    ];
    for (label, v) in rows {
        println!(
            "{label:<20} {:>13.6e} {:>13.6e}",
            v(&m.normal),
            v(&m.diagonal)
        );
    }
}

/// The memory and wall time the run will need.
fn print_estimates(j: &DerivedModel, e: &Estimates) {
    println!();
    println!(
        "{:<44} {}",
        "Memory the run will need (estimate)",
        human_bytes(j.memory_estimate_bytes as f64)
    );
    println!(
        "{:<44} {} on {} threads (from timed steps)",
        "Estimated duration of the run",
        human_seconds(e.estimated_wall_seconds),
        e.estimate_threads
    );
}

/// A servo's loop as words: its gain and its integral time, or that it is proportional only.
fn servo_loop(p: &PlatenInfo) -> String {
    let Some(gain) = p.servo_gain_per_s else {
        return String::new();
    };
    match p.servo_integral_time_s {
        Some(t) => format!(", gain {gain:.4e} 1/s, integral time {t:.4e} s"),
        None => format!(", gain {gain:.4e} 1/s, proportional"),
    }
}

/// The boundaries, loads, platens, gauges and sensors, a line each.
fn print_items(j: &DerivedModel) {
    for b in &j.boundaries {
        println!("boundary {:<16} {} nodes", b.name, b.nodes);
    }
    for b in &j.loads {
        println!("load     {:<16} {} nodes", b.name, b.nodes);
    }
    for p in &j.platens {
        print_platen(p);
    }
    for g in &j.gauges {
        println!("gauge    {:<16} {} nodes", g.name, g.nodes);
    }
    for s in &j.sensors {
        println!(
            "sensor   {:<16} node {} at {} along {}",
            s.name,
            s.node,
            js(s.position_m),
            js(s.direction)
        );
    }
}

/// A platen's line, and its seat's where it has one.
fn print_platen(p: &PlatenInfo) {
    println!(
        "platen   {:<16} {} along {}, {} candidate nodes ({} capped), seated {:.4e} m back{}",
        p.name,
        p.drive,
        js(p.normal),
        p.candidate_nodes,
        p.capped_nodes,
        p.seating_m,
        p.mass_kg
            .map_or(String::new(), |m| format!(", mass {m:.4e} kg"))
            + &servo_loop(p)
    );
    if p.rotation == "free" {
        let axes = p.seat_axes.unwrap_or_default();
        // an infinite inertia (no lever about that axis) is `null` in the JSON
        let inertia = |k: usize| {
            let i = p.seat_inertia_kg_m2.and_then(|i| i[k]);
            i.map_or("none (it does not tilt)".into(), |i| {
                format!("{i:.4e} kg m^2")
            })
        };
        println!(
            "{:<26}on a spherical seat: tilts about {} and {}, inertia {} and {}",
            "",
            js(axes[0]),
            js(axes[1]),
            inertia(0),
            inertia(1)
        );
    }
}

/// The random fields: asked for, and realised over the bars (mean, CV, range).
fn print_random_field(r: &RandomFieldInfo) {
    let q = &r.requested;
    println!(
        "\nRandom field: {} correlation, length {} m; asked for G_f mean {} N/m, CV {}; E CV {}",
        r.correlation,
        js(r.correlation_length_m),
        js(q.fracture_energy_mean_n_per_m),
        js(q.fracture_energy_cv),
        js(q.young_modulus_cv)
    );
    println!(
        "{:<20} {:>13} {:>13} {:>13} {:>13}",
        "field over the bars", "mean", "CV", "min", "max"
    );
    let row = |label: &str, v: &ldem::format::Realised| {
        println!(
            "{label:<20} {:>13.6e} {:>13.4} {:>13.6e} {:>13.6e}",
            v.mean, v.cv, v.min, v.max
        );
    };
    row("G_f (N/m)", &r.fracture_energy_n_per_m);
    row("eps_p", &r.critical_strain);
    row("E (Pa)", &r.young_modulus_pa);
    for g in &r.regions {
        println!(
            "material.region[{}]: {} bars, eps_p x {} (G_f x {}), with the factor:",
            g.region,
            g.bars,
            js(g.critical_strain_factor),
            js(g.critical_strain_factor.powi(2))
        );
        row("  G_f (N/m)", &g.fracture_energy_n_per_m);
        row("  eps_p", &g.critical_strain);
    }
}
