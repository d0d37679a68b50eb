//! The run folder of docs/files.md, end to end through `ldem::run` on a tiny deck: every file
//! exists and parses, history has the columns of each boundary, summary.json has every key,
//! VTU snapshots read back with the right numbers of points and cells, events match the
//! summary's counts, and a run stopped early keeps its files with `completed: false`.

use ldem::{run, RunOptions};
use ldem::{Deck, Model};
use ldem_scratch::Edit;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

const TINY: &str = include_str!("decks/tiny_tension.toml");

fn tmp(name: &str) -> ldem_scratch::Scratch {
    ldem_scratch::Scratch::new(&format!("test-{name}"))
}

#[test]
fn run_folder_has_every_file_of_the_contract() {
    let model = Model::build(&Deck::parse(TINY, &[]).unwrap()).unwrap();
    let out = tmp("folder");
    let s = run(&model, &out, &RunOptions::default(), &mut |_| {}).unwrap();
    assert!(s.completed && s.steps == model.steps);
    for f in [
        "deck.toml",
        "model.json",
        "summary.json",
        "history.csv",
        "events.csv",
        "sensors.csv",
        "snapshots.pvd",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // deck.toml is a deck that parses to the same model
    let again = Deck::parse(
        &std::fs::read_to_string(out.join("deck.toml")).unwrap(),
        &[],
    )
    .unwrap();
    assert_eq!(Model::build(&again).unwrap().bars(), model.bars());
    // summary keys
    let sum: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for k in [
        "steps",
        "time_step_s",
        "simulated_time_s",
        "wall_seconds",
        "threads",
        "nodes",
        "bars",
        "bar_updates_per_second",
        "bars_damaged",
        "bars_broken",
        "energy",
        "channels",
        "completed",
    ] {
        assert!(sum.get(k).is_some(), "summary.json lacks {k}");
    }
    for k in [
        "external_work_j",
        "kinetic_j",
        "elastic_j",
        "damping_j",
        "damage_j",
        "balance_error",
    ] {
        assert!(sum["energy"].get(k).is_some(), "energy lacks {k}");
    }
    for k in ["peak_force_n", "peak_time_s", "displacement_at_peak_m"] {
        assert!(sum["channels"]["top"].get(k).is_some());
    }
    // the top pulls: its peak is a positive resistance to the motion
    assert!(sum["channels"]["top"]["peak_force_n"].as_f64().unwrap() > 0.0);
    // model.json keys of `ldem check --json`
    let mj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    for k in [
        "nodes",
        "bars",
        "bars_normal",
        "bars_diagonal",
        "modules",
        "total_mass_kg",
        "time_step_s",
        "stable_time_step_s",
        "steps",
    ] {
        assert!(mj.get(k).is_some(), "model.json lacks {k}");
    }
    for k in ["phi", "delta", "d_eq_m", "critical_strain_mean"] {
        assert!(mj["material"].get(k).is_some());
    }
    for t in ["normal", "diagonal"] {
        for k in [
            "length_m",
            "area_m2",
            "ea_n",
            "fracture_area_m2",
            "kr",
            "l_cr_m",
        ] {
            assert!(mj["material"][t].get(k).is_some(), "{t}.{k}");
        }
    }
    // history columns and rows
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = hist.lines().next().unwrap().split(',').collect();
    for b in ["bottom", "top"] {
        for c in ["ux", "uy", "uz", "fx", "fy", "fz"] {
            assert!(header.contains(&format!("{b}_{c}").as_str()), "{b}_{c}");
        }
    }
    for c in [
        "time_s",
        "kinetic_j",
        "elastic_j",
        "damping_j",
        "damage_j",
        "external_work_j",
        "bars_damaged",
        "bars_broken",
    ] {
        assert!(header.contains(&c), "{c}");
    }
    let rows = hist.lines().count() - 1;
    // a row every 50 steps and one at the last step
    let expected = (0..model.steps)
        .filter(|s| s % 50 == 0 || s + 1 == model.steps)
        .count();
    assert_eq!(rows, expected);
    // displacements go with the forces at the row's time: the first row is the state at rest
    let first: Vec<f64> = hist
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let top_uz = header.iter().position(|h| *h == "top_uz").unwrap();
    assert_eq!((first[0], first[top_uz]), (0.0, 0.0));
    for l in hist.lines().skip(1) {
        assert_eq!(l.split(',').count(), header.len());
        assert!(l.split(',').all(|v| v.parse::<f64>().is_ok()), "{l}");
    }
    // the balance closes on this damaging run
    assert!(
        s.energy.balance_error < 0.02,
        "balance {}",
        s.energy.balance_error
    );
    // sensors: one row per step
    let sens = std::fs::read_to_string(out.join("sensors.csv")).unwrap();
    assert_eq!(sens.lines().next().unwrap(), "time_s,S1");
    assert_eq!(sens.lines().count() as u64 - 1, model.steps);
    // events: counts match the summary
    let ev = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert_eq!(
        ev.lines().next().unwrap(),
        ldem::format::files::EVENTS_HEADER.join(",")
    );
    let ruptures = ev.lines().filter(|l| l.contains(",rupture,")).count();
    let damages = ev.lines().filter(|l| l.contains(",damage,")).count();
    assert!(
        damages > 0 && ruptures > 0,
        "the tiny run should break bars"
    );
    assert_eq!(ruptures, s.rupture_events);
    assert_eq!(damages, s.damage_events);
    assert_eq!(ruptures, s.bars_broken);
    // snapshots: 4 over the run plus the final state
    let pvd = ldem_vtk::read_pvd(&out.join("snapshots.pvd")).unwrap();
    assert_eq!(pvd.len(), 5);
    let last = ldem_vtk::read_vtu(&out.join(&pvd.last().unwrap().1)).unwrap();
    assert_eq!(last.points.len(), model.nodes());
    assert_eq!(last.lines.len(), model.bars());
    let state = last.cell_field("state").unwrap();
    let broken = state.values.iter().filter(|&&v| v == 2.0).count();
    assert_eq!(broken, s.bars_broken);
    for f in ["damage", "strain", "force"] {
        assert_eq!(last.cell_field(f).unwrap().values.len(), model.bars());
    }
    assert_eq!(last.point_field("displacement").unwrap().components, 3);
}

#[test]
fn interrupted_run_keeps_its_files() {
    let model = Model::build(&Deck::parse(TINY, &[]).unwrap()).unwrap();
    let out = tmp("interrupt");
    let flag = Arc::new(AtomicBool::new(true));
    let opts = RunOptions {
        threads: 1,
        interrupt: Some(flag),
        ..Default::default()
    };
    let s = run(&model, &out, &opts, &mut |_| {}).unwrap();
    assert!(!s.completed);
    let sum: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(sum["completed"], serde_json::Value::Bool(false));
    assert_eq!(sum["stopped_by"], "interrupt");
    assert!(out.join("history.csv").exists() && out.join("snapshots.pvd").exists());
}

/// A run stopped at failure ends there, renormalises `t_norm` by the failure time, and its
/// history's last row is its last step (issue 13, 6: it was up to `history_every` steps stale).
#[test]
fn failure_stops_the_run_and_renormalises_time() {
    let text = TINY.edited(
        "duration = 1.5e-3",
        "duration = 0.02\nfailure_load_fraction = 0.2\nfailure_boundary = \"top\"",
    );
    let model = Model::build(&Deck::parse(&text, &[]).unwrap()).unwrap();
    let out = tmp("failure");
    let s = run(&model, &out, &RunOptions::default(), &mut |_| {}).unwrap();
    assert_eq!(s.stopped_by, "failure");
    assert!(s.completed && s.steps < model.steps);
    let tf = s.failure_time_s.unwrap();
    assert_eq!(s.t_norm_reference, "failure");
    let ev = std::fs::read_to_string(out.join("events.csv")).unwrap();
    for l in ev.lines().skip(1) {
        let v: Vec<f64> = l.split(',').take(2).map(|x| x.parse().unwrap()).collect();
        // t_norm = t / t_failure to the 7 digits written; the last events come from the one
        // step the run takes after it detects failure (to measure the state it stops in)
        assert!((v[1] - v[0] / tf).abs() < 1e-6, "{l}");
        assert!(v[0] <= tf + model.time_step * (1.0 + 1e-9), "{l}");
    }
    // history ends on the last step: its last row is at the final state's t_n
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let last: f64 = hist
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (last - (s.steps - 1) as f64 * model.time_step).abs() < 1e-12,
        "last row at {last}"
    );
}

/// More snapshots than steps: a warning, and one snapshot at every step plus the final state
/// (issue 13, 8: only two files were written).
#[test]
fn more_snapshots_than_steps_writes_one_a_step() {
    let text = TINY.edited("snapshots = 4", "snapshots = 1000");
    let deck = Deck::parse(&text, &["solver.duration=1e-5".to_string()]).unwrap();
    let model = Model::build(&deck).unwrap();
    assert!(model.steps < 1000);
    assert!(
        model
            .warnings
            .iter()
            .any(|w| w.contains("output.snapshots")),
        "{:?}",
        model.warnings
    );
    let out = tmp("snapshots");
    run(&model, &out, &RunOptions::default(), &mut |_| {}).unwrap();
    let n = std::fs::read_dir(out.join("snapshots")).unwrap().count() as u64;
    assert_eq!(n, model.steps + 1);
}
