//! Run health and deck validation (theory.md §6, docs/files.md `instability`): decks with
//! non-finite or absurd numbers are refused naming the key, a sensor far from its point warns
//! or is refused, and each kind of numerical failure stops the run at once, naming the node.

use crate::deck::Deck;
use crate::error::ModelError;
use crate::model::Model;
use crate::run::health::HealthMonitor;
use crate::run::options::RunOptions;
use crate::run::time_loop::run;
use crate::solver::node_scan::NodeScan;
use crate::solver::{Solver, State};

const TINY: &str = include_str!("../../tests/decks/tiny_tension.toml");
const SHEAR_PLATE: &str = include_str!("../../../../examples/shear-plate.toml");

fn build(text: &str, set: &[&str]) -> Result<Model, ModelError> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Model::build(&Deck::parse(text, &set)?)
}

/// The message of a refused deck.
fn refusal(text: &str, set: &[&str]) -> String {
    match build(text, set) {
        Ok(_) => panic!("{set:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

/// Every kind of number of a deck must be finite; the message names the key.
#[test]
fn non_finite_numbers_are_refused_naming_the_key() {
    for (set, key) in [
        ("material.young_modulus=nan", "material.young_modulus"),
        ("boundary.1.uz={ velocity = -inf }", "boundary[1].uz.velocity"),
        ("sensor.0.at=[0.0, nan, 0.04]", "sensor[0].at[1]"),
        ("sensor.0.direction=[nan, 0.0, 1.0]", "sensor[0].direction[0]"),
        ("load=[{ name = \"p\", nodes = { face = \"x-\" }, pressure = nan }]", "load[0].pressure"),
        ("load=[{ name = \"f\", nodes = { face = \"x-\" }, force = [0.0, inf, 0.0] }]", "load[0].force[1]"),
        (
            "boundary.0.affine={ gradient = [[nan, 0, 0], [0, 0, 0], [0, 0, 0]], rate = 1.0, components = [\"x\"] }",
            "boundary[0].affine.gradient[0][0]",
        ),
    ] {
        let msg = refusal(TINY, &[set]);
        assert!(msg.contains(key) && msg.contains("finite"), "{set}: {msg}");
    }
}

/// A motion given two ways is refused, naming it, where the velocity used to win silently
/// (issue 13, 8).
#[test]
fn a_motion_given_two_ways_is_refused() {
    let msg = refusal(
        TINY,
        &["boundary.1.uz={ velocity = 0.05, table = [[0.0, 0.0], [1.0, 1e-3]] }"],
    );
    assert!(
        msg.contains("boundary[1].uz") && msg.contains("velocity and table"),
        "{msg}"
    );
}

/// A model without bars, a step that is not a positive number and an absurd step count are
/// refused with a message.
#[test]
fn models_that_cannot_run_are_refused() {
    let msg = refusal(TINY, &["lattice.cut=[{ box = [[-1, -1, -1], [1, 1, 1]] }]"]);
    assert!(msg.contains("remove every bar"), "{msg}");
    // E = 1e-300 makes the stable step 2/ω_max overflow to NaN
    let msg = refusal(TINY, &["material.young_modulus=1e-300"]);
    assert!(msg.contains("time step"), "{msg}");
    let msg = refusal(TINY, &["solver.duration=1e6"]);
    assert!(
        msg.contains("solver.duration") && msg.contains("steps"),
        "{msg}"
    );
}

/// A sensor whose node lies more than a module length from the point asked for is a warning;
/// farther than the specimen's size (a position in mm, not m) it is refused.
#[test]
fn sensors_far_from_their_point_warn_or_are_refused() {
    let ok = build(TINY, &[]).unwrap();
    assert!(ok.warnings.is_empty(), "{:?}", ok.warnings);
    // the prism is 30 × 30 × 80 mm: 25 mm inside it from the x− face, 15 mm from the nearest
    // surface node
    let m = build(TINY, &["sensor.0.at=[0.015, 0.015, 0.04]"]).unwrap();
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert!(m.warnings[0].contains("sensor[0].at"), "{:?}", m.warnings);
    let msg = refusal(TINY, &["sensor.0.at=[0.0, 15.0, 40.0]"]);
    assert!(
        msg.contains("sensor[0].at") && msg.contains("metres"),
        "{msg}"
    );
}

/// Corner nodes inside a notch slot lose all their bars; the model keeps no such node.
#[test]
fn nodes_without_bars_are_removed() {
    // a slot one module wide and 1e-4 m thick through the middle plane of the prism, up to
    // two thirds of its width: every bar that crosses it goes, corner nodes inside it lose all
    // their bars
    let m = build(
        TINY,
        &["lattice.cut=[{ box = [[-0.001, -0.001, 0.03995], [0.0205, 0.031, 0.04005]] }]"],
    )
    .unwrap();
    let mut bars_of = vec![0usize; m.nodes()];
    for [a, b] in &m.bar_nodes {
        bars_of[*a as usize] += 1;
        bars_of[*b as usize] += 1;
    }
    assert!(bars_of.iter().all(|&n| n > 0), "a node without bars");
    let full = build(TINY, &[]).unwrap();
    assert!(
        m.nodes() < full.nodes(),
        "{} vs {}",
        m.nodes(),
        full.nodes()
    );
}

/// The row checks' scan of every node of `state`, as one process makes it.
fn scan(model: &Model, state: &State) -> NodeScan {
    NodeScan::of(model, state, 0..model.nodes())
}

/// The checks on a state: a NaN position, a node faster than the limit, a kinetic energy
/// above the work done are each caught and name what they saw.
#[test]
fn each_kind_of_failure_is_caught_on_a_state() {
    let model = build(TINY, &[]).unwrap();
    let mut solver = Solver::new(&model);
    let mut state = State::new(&model);
    let mut events = Vec::new();
    for _ in 0..50 {
        solver.step(&mut state, false, &mut events);
    }
    solver.step(&mut state, true, &mut events);
    let mut health = HealthMonitor::new(&model);
    assert!(health
        .check_row(&model, &state, &solver.measures, &scan(&model, &state))
        .is_none());
    assert!(health
        .check_step(&model, &state, &solver.measures)
        .is_none());
    let n = model.nodes() / 2;
    let mut bad = state.clone();
    bad.x[n][1] = f64::NAN;
    let i = health
        .check_row(&model, &bad, &solver.measures, &scan(&model, &bad))
        .unwrap();
    assert_eq!((i.kind.as_str(), i.node), ("non_finite", Some(n)));
    let mut fast = state.clone();
    fast.v[n] = [0.0, 1.01 * health.speed_limit, 0.0];
    let i = health
        .check_row(&model, &fast, &solver.measures, &scan(&model, &fast))
        .unwrap();
    assert_eq!((i.kind.as_str(), i.node), ("runaway", Some(n)));
    assert!(
        i.value > i.limit && i.message.contains(&format!("node {n}")),
        "{i:?}"
    );
    let mut m = solver.measures.clone();
    m.energies.kinetic = 2.0 * m.energies.external_work + 1.0;
    let i = health
        .check_row(&model, &state, &m, &scan(&model, &state))
        .unwrap();
    assert_eq!(i.kind, "energy");
    m = solver.measures.clone();
    m.sensor_acceleration[0] = f64::INFINITY;
    assert_eq!(
        health.check_step(&model, &state, &m).unwrap().kind,
        "non_finite"
    );
}

/// The shear plate of the paper, cut down to 25 × 25 × 2 modules (100 × 100 × 8 mm), under
/// 3 MPa of nodal pre-compression: edge nodes that lose their bars are pushed off by the
/// constant load at up to `F/(D_f·m)` ≈ 2.5 km/s. The run stops as a runaway, names the node,
/// points to platens, writes its summary and keeps its files; the same plate without
/// pre-compression runs to the end.
#[test]
fn nodal_precompression_of_a_cracking_plate_is_stopped() {
    let mut set = vec![
        "lattice.modules=[25, 25, 2]".to_string(),
        "boundary.0.nodes={ box = [[0.0, 0.0, 0.0], [0.0, 0.1, 0.008]] }".into(),
        "boundary.1.nodes={ box = [[0.1, 0.0, 0.0], [0.1, 0.1, 0.008]] }".into(),
        "boundary.2.nodes={ box = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.008]] }".into(),
        "boundary.3.nodes={ box = [[0.0, 0.1, 0.0], [0.1, 0.1, 0.008]] }".into(),
        "sensor=[]".into(),
        // the preset's pre-compression platens and capped edges give way to the nodal loads
        // of earlier versions
        "platen=[]".into(),
        "material.region=[]".into(),
    ];
    for b in 0..4 {
        set.push(format!("boundary.{b}.affine.origin=[0.05, 0.05, 0.0]"));
    }
    let dir = tempdir("plate");
    let plain = Model::build(&Deck::parse(SHEAR_PLATE, &set).unwrap()).unwrap();
    let s = run(
        &plain,
        &dir.join("0mpa"),
        &RunOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    assert!(
        s.completed && s.instability.is_none(),
        "{:?}",
        s.instability
    );
    let loads: Vec<String> = [("xm", "x-"), ("xp", "x+"), ("ym", "y-"), ("yp", "y+")]
        .iter()
        .map(|(name, f)| {
            format!(
                "{{ name = \"pre_{name}\", nodes = {{ face = \"{f}\" }}, pressure = 3e6, ramp = [[0.0, 0.0], [1e-3, 1.0], [1.0, 1.0]] }}"
            )
        })
        .collect();
    set.push(format!("load=[{}]", loads.join(", ")));
    let loaded = Model::build(&Deck::parse(SHEAR_PLATE, &set).unwrap()).unwrap();
    let out = dir.join("3mpa");
    let s = run(&loaded, &out, &RunOptions::default(), &mut |_| {}).unwrap();
    assert!(!s.completed && s.stopped_by == "instability");
    let i = s.instability.expect("an instability");
    assert_eq!(i.kind, "runaway");
    assert!(i.node.is_some() && i.message.contains("platen"), "{i:?}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["instability"]["kind"], "runaway");
    assert_eq!(json["completed"], false);
    assert!(out.join("history.csv").is_file() && out.join("snapshots.pvd").is_file());
}

/// A fresh folder under the system's temporary directory, for one test, removed when dropped.
fn tempdir(name: &str) -> ldem_scratch::Scratch {
    ldem_scratch::Scratch::new(&format!("health-{name}"))
}

/// The row checks' scan of the nodes in pieces, merged in order, is the scan of all of them
/// (what rank 0 of a run over several processes does with its ranks' scans): on the tiny
/// tension prism with two equally fast free nodes (the first is the one named), then a NaN
/// after them (it wins over speed), cut at every tenth of the nodes and at the nodes themselves.
#[test]
fn a_scan_in_pieces_merged_in_order_is_the_scan_of_every_node() {
    let model = build(TINY, &[]).unwrap();
    let mut state = State::new(&model);
    let nodes = model.nodes();
    let free = (0..nodes).filter(|&n| model.constrained[n] == 0);
    let free: Vec<usize> = free.collect();
    let (a, b, c) = (
        free[free.len() / 3],
        free[2 * free.len() / 3],
        free[free.len() - 2],
    );
    state.v[a] = [3.0, 4.0, 0.0];
    state.v[b] = [0.0, 0.0, 5.0];
    let check = |state: &State, expect: &NodeScan| {
        let mut cuts: Vec<usize> = (0..=10).map(|k| k * nodes / 10).collect();
        cuts.extend([a, a + 1, b, b + 1, c, c + 1]);
        cuts.sort_unstable();
        let merged = cuts
            .windows(2)
            .map(|w| NodeScan::of(&model, state, w[0]..w[1]))
            .reduce(NodeScan::then)
            .unwrap();
        // as text, where a NaN equals itself
        assert_eq!(format!("{merged:?}"), format!("{expect:?}"));
        let mut words = Vec::new();
        merged.to_words(&mut words);
        assert_eq!(words.len(), NodeScan::words(model.platens.len()));
        let back = NodeScan::from_words(&words, model.platens.len());
        assert_eq!(format!("{back:?}"), format!("{expect:?}"));
    };
    let whole = scan(&model, &state);
    assert_eq!(whole.fastest.map(|f| (f.0, f.1)), Some((25.0, a)));
    assert_eq!(whole.non_finite, None);
    check(&state, &whole);
    state.v[c][0] = f64::NAN;
    let whole = scan(&model, &state);
    assert_eq!(whole.non_finite.map(|b| b.0), Some(c));
    check(&state, &whole);
}
