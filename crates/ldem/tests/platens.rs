//! Platens, rollers and jaws in contact, and gauges (theory.md §6, "Loading through contact"):
//! against elasticity, Newton's law and the energy balance.

use ldem::{run, RunOptions, Summary};
use ldem::{Deck, Model};
use ldem::{Solver, State};
use ldem_scratch::Edit;

mod common;
use common::History;

const PRESS: &str = include_str!("decks/platen_press.toml");
const PLATE: &str = include_str!("decks/plate_force_platens.toml");
const ROLLERS: &str = include_str!("decks/roller_beam.toml");
const DEMO: &str = include_str!("../../../examples/demo.toml");
const CAPPED_DISK: &str = include_str!("decks/capped_strips_disk.toml");
const SERVO_BEAM: &str = include_str!("decks/servo_beam.toml");
const SLIDING_BLOCK: &str = include_str!("decks/sliding_block.toml");

fn model(text: &str, set: &[String]) -> Model {
    Model::build(&Deck::parse(text, set).expect("deck")).expect("model")
}

/// Runs a deck into a scratch folder and returns its summary and `history.csv`.
fn run_deck(name: &str, text: &str, set: &[String]) -> (Summary, History) {
    let m = model(text, set);
    let dir = ldem_scratch::Scratch::new(&format!("platens-{name}"));
    let s = run(&m, &dir, &RunOptions::default(), &mut |_| {}).expect("run");
    (s, History::read(&dir))
}

/// Test 1. A rigid platen presses a 6×6×12 prism (60 × 60 × 120 mm, E = 30 GPa) on a sliding
/// support by 10 µm and holds: the stress `F/A` over the strain an extensometer reads over the
/// middle 60 mm is E within 2 % (the lattice of a 6-module prism is 1–2 % soft,
/// tests/elasticity.rs), every node of the top face is in contact, and the support's reaction
/// balances the platen's force within 0.1 %. The platen's own force over its travel is `E·A/h`
/// less the compliance of the two soft end half-layers (printed). When the platen withdraws
/// past the face, its force falls to zero and no node touches it.
#[test]
fn a_platen_pressing_a_prism_measures_e() {
    let (s, h) = run_deck("press", PRESS, &[]);
    assert!(s.completed, "{:?}", s.instability);
    let held = h
        .rows
        .iter()
        .min_by(|a, b| (a[0] - 4.5e-3).abs().total_cmp(&(b[0] - 4.5e-3).abs()))
        .unwrap();
    let (f, u, d) = (
        held[h.col("top_f")],
        held[h.col("top_u")],
        held[h.col("ext_d")],
    );
    let (a, e) = (0.06 * 0.06, 30e9);
    let e_measured = (f / a) / (-d / 0.06);
    println!(
        "F {f:.4e} N at u {u:.4e} m: E from the extensometer {:.4}·E, platen stiffness {:.4}·E·A/h",
        e_measured / e,
        (f / u) / (e * a / 0.12)
    );
    assert!((e_measured / e - 1.0).abs() < 0.02, "E {e_measured}");
    assert_eq!(
        held[h.col("top_contacts")],
        49.0,
        "7 × 7 corner nodes of the face"
    );
    let reaction = held[h.col("bottom_fz")];
    assert!(
        (reaction / f - 1.0).abs() < 1e-3,
        "reaction {reaction} against {f}"
    );
    let last = h.rows.last().unwrap();
    assert_eq!(last[h.col("top_f")], 0.0);
    assert_eq!(last[h.col("top_contacts")], 0.0);
    assert!(
        s.energy.balance_error < 0.01,
        "balance {}",
        s.energy.balance_error
    );
}

/// A force-controlled platen on the elastic prism of test 1 (its bars kept elastic: `ε_p` = 1e-3
/// against a strain of 1e-4), 10.8 kN ramped over 3 ms and held to 30 ms, comes to rest where
/// the prescribed platen of the same prism needs that force: `u = 10 µm × 10.8 kN / F(10 µm)`,
/// within 0.1 % (a static reading of a linear model; the run's last 5 ms scatter by 0.01 %), at
/// the paper's damping (`D_f` = 500 1/s). Its work is then the elastic energy `F·u/2` within
/// 0.5 % and its kinetic energy below 1e-5 of it. Without damping its oscillation from the ramp
/// must not grow: the largest kinetic energy of the last 10 ms stays below twice that of the
/// 10 ms before. A platen moved by the contact force of the step before (the lag
/// `solver::settle` removes) pumped the same prism to 0.36 J of kinetic energy, five times
/// its elastic energy, and 6 J of work.
#[test]
fn a_force_platen_comes_to_rest_where_its_force_is_borne() {
    let elastic = [
        "material.critical_strain=1e-3",
        "material.fracture_energy=9e3",
    ]
    .map(String::from);
    let (_, h) = run_deck("press-prescribed", PRESS, &elastic);
    let hold: Vec<f64> = (h.rows.iter().filter(|r| r[0] > 4e-3 && r[0] < 5e-3))
        .map(|r| r[h.col("top_f")])
        .collect();
    let f10 = hold.iter().sum::<f64>() / hold.len() as f64;
    let (force, u_borne) = (1.08e4, 1e-5 * 1.08e4 / f10);
    for damping in ["500", "0"] {
        let mut set = elastic.to_vec();
        set.extend([
            format!("solver.damping={damping}"),
            "solver.duration=0.03".into(),
            "platen.0.motion={ force = [[0.0, 0.0], [3e-3, 1.08e4], [1.0, 1.08e4]] }".into(),
        ]);
        let (s, h) = run_deck(&format!("press-force-{damping}"), PRESS, &set);
        assert!(s.completed, "{:?}", s.instability);
        let (t, k) = (h.col("time_s"), h.col("kinetic_j"));
        let top_k = |a: f64, b: f64| {
            (h.rows.iter().filter(|r| r[t] > a && r[t] <= b))
                .map(|r| r[k])
                .fold(0.0, f64::max)
        };
        let last = &h.rows[h.rows.len() - 2];
        let u = last[h.col("top_u")];
        println!(
            "D_f {damping}: u {u:.6e} m against {u_borne:.6e} m; work {:.6e} J, F·u/2 {:.6e} J; \
             largest kinetic energy 10-20 ms {:.3e} J, 20-30 ms {:.3e} J",
            last[h.col("external_work_j")],
            0.5 * force * u_borne,
            top_k(0.01, 0.02),
            top_k(0.02, 0.03)
        );
        if damping == "500" {
            assert!((u / u_borne - 1.0).abs() < 1e-3, "u {u} against {u_borne}");
            let work = last[h.col("external_work_j")];
            assert!(
                (work / (0.5 * force * u_borne) - 1.0).abs() < 5e-3,
                "work {work}"
            );
            assert!(top_k(0.02, 0.03) < 1e-5 * work, "{}", top_k(0.02, 0.03));
        } else {
            assert!(top_k(0.02, 0.03) < 2.0 * top_k(0.01, 0.02));
        }
    }
}

/// Test 2. Four force-controlled platens hold a 100 × 100 × 8 mm plate at 3 MPa (2 400 N on
/// each edge, ramped over 1 ms) while its edges are sheared until 2 000 and more bars have
/// broken. A rigid platen under Newton's law feels the contact of every node that touches or
/// leaves it, so its force fluctuates from step to step; its momentum stays bounded, so over the
/// hold the mean force equals the prescribed one: within 0.5 %, and every 0.5 ms mean within 5 %
/// (the force of a history row scatters by about 8 % about the mean, so a 0.5 ms mean of its ~55
/// rows has a standard error near 1 %: 5 % is some 4.5 of them).
/// No fragment outruns the run's speed limit (the run completes, where nodal loads on the same
/// plate fly apart: src/tests/health.rs), the kinetic energy stays below the damage energy, and the
/// energy balance (the platens' work, kinetic energy and damping included) closes within 1 %.
#[test]
fn force_platens_hold_their_force_while_the_plate_cracks() {
    let (s, h) = run_deck("plate", PLATE, &[]);
    assert!(
        s.completed && s.instability.is_none(),
        "{:?}",
        s.instability
    );
    assert!(s.bars_broken > 1000, "{} bars broken", s.bars_broken);
    for p in ["pxm", "pxp", "pym", "pyp"] {
        let c = h.col(&format!("{p}_f"));
        let hold: Vec<(f64, f64)> = h
            .rows
            .iter()
            .filter(|r| r[0] > 1.2e-3)
            .map(|r| (r[0], r[c]))
            .collect();
        let mean = hold.iter().map(|h| h.1).sum::<f64>() / hold.len() as f64;
        println!("{p}: mean force over the hold {mean:.2} N (prescribed 2400)");
        assert!((mean / 2400.0 - 1.0).abs() < 0.005, "{p}: mean {mean}");
        for w in 3..12 {
            let win: Vec<f64> = hold
                .iter()
                .filter(|h| (h.0 / 5e-4) as usize == w)
                .map(|h| h.1)
                .collect();
            if !win.is_empty() {
                let m = win.iter().sum::<f64>() / win.len() as f64;
                assert!((m / 2400.0 - 1.0).abs() < 0.05, "{p}: window {w}: {m}");
            }
        }
    }
    assert!(s.energy.kinetic_j < s.energy.damage_j, "{:?}", s.energy);
    assert!(
        s.energy.balance_error < 0.01,
        "balance {}",
        s.energy.balance_error
    );
}

/// Every candidate node of every platen, at every step, lies on or outside its surface
/// (unilateral contact holds, to 1e-9 of the module length), and some lie on it.
fn no_node_crosses_a_platen(m: &Model, steps: usize) -> Vec<usize> {
    let mut solver = Solver::new(m);
    let mut state = State::new(m);
    let mut touching = vec![0; m.platens.len()];
    let tol = 1e-9 * m.lattice.module_length;
    for _ in 0..steps {
        solver.step(&mut state, false, &mut Vec::new());
        for (j, p) in m.platens.iter().enumerate() {
            let offset = p.normal.map(|e| e * state.platen_u[j]);
            let surface = p.surface_at(state.platen_tilt[j]);
            touching[j] = 0;
            for &n in &p.candidates {
                let g = surface.gap(state.x[n as usize], offset);
                assert!(g >= -tol, "platen {}: node {n} is {g:e} m inside", p.name);
                touching[j] += (g < tol) as usize;
            }
        }
    }
    touching
}

/// Test 4 (the part that holds). Rollers under and on a beam, and jaws on the demo's disk, on
/// the ideal lattice and one rotated by 30°: no node ever crosses a platen and each platen bears
/// on some nodes; on the ideal beam the two supports carry the load within 1 % (equilibrium)
/// and the balance closes within 1 % for rollers and jaws.
#[test]
fn rollers_and_jaws_bear_on_the_nodes_that_touch_them() {
    for deg in ["0", "30"] {
        let set = vec![format!("lattice.rotation_deg={deg}")];
        let m = model(ROLLERS, &set);
        let touching = no_node_crosses_a_platen(&m, m.steps as usize);
        println!("rollers at {deg}°: nodes on each roller {touching:?}");
        assert!(touching.iter().all(|&t| t > 0), "{touching:?}");
        let (s, h) = run_deck(&format!("rollers{deg}"), ROLLERS, &set);
        assert!(
            s.energy.balance_error < 0.01,
            "balance {}",
            s.energy.balance_error
        );
        let last = h.rows.last().unwrap();
        let (load, left, right) = (
            last[h.col("load_f")],
            last[h.col("left_f")],
            last[h.col("right_f")],
        );
        println!("  load {load:.4e} N, supports {left:.4e} + {right:.4e} N");
        if deg == "0" {
            assert!(
                ((left + right) / load - 1.0).abs() < 0.01,
                "{load} vs {left} + {right}"
            );
        }
    }
    let jaws = jaw_demo(&[]);
    for deg in ["0", "30"] {
        let set = [
            format!("lattice.rotation_deg={deg}"),
            "solver.duration=1e-3".to_string(),
        ];
        let m = model(&jaws, &set);
        let touching = no_node_crosses_a_platen(&m, m.steps as usize);
        println!("jaws at {deg}°: nodes on each jaw {touching:?}");
        assert!(touching.iter().all(|&t| t > 0), "{touching:?}");
        let (s, ..) = run_deck(&format!("jaws{deg}"), &jaws, &set);
        assert!(
            s.energy.balance_error < 0.01,
            "balance {}",
            s.energy.balance_error
        );
    }
}

/// Test 4, the stiffness. The paper's disk, elastic, between two capped bearing strips: its
/// stiffness (the top strip's force over its travel, secant from 5 to 20 µm, past the ramp) at
/// 30° equals that at 0° within 2 %, as the isotropic elasticity the lattice is built to have
/// (theory.md §2) requires of a rotated mesh once both are loaded over the same width. Bare
/// strips fail it: they touch 54 nodes at 0° and 6 step corners at 30° (3.2 times softer).
/// Each strip bears on the same force, and the balance closes within 1 %.
#[test]
fn capped_strips_give_a_disk_the_same_stiffness_at_any_rotation() {
    let stiffness = |deg: &str| {
        let set = [format!("lattice.rotation_deg={deg}")];
        let (s, h) = run_deck(&format!("capped{deg}"), CAPPED_DISK, &set);
        assert!(s.completed && s.energy.balance_error < 0.01, "{s:?}");
        let (u, f, fb) = (h.col("top_u"), h.col("top_f"), h.col("bottom_f"));
        let at = |d: f64| {
            let w = h
                .rows
                .windows(2)
                .find(|w| w[0][u] <= d && d <= w[1][u])
                .unwrap();
            let t = (d - w[0][u]) / (w[1][u] - w[0][u]);
            (
                w[0][f] + t * (w[1][f] - w[0][f]),
                w[0][fb] + t * (w[1][fb] - w[0][fb]),
            )
        };
        let ((f1, _), (f2, b2)) = (at(5e-6), at(20e-6));
        println!(
            "{deg}°: k = {:.4e} N/m, top {f2:.1} N, bottom {b2:.1} N",
            (f2 - f1) / 15e-6
        );
        assert!((b2 / f2 - 1.0).abs() < 0.01, "top {f2} N, bottom {b2} N");
        (f2 - f1) / 15e-6
    };
    let (k0, k30) = (stiffness("0"), stiffness("30"));
    assert!((k30 / k0 - 1.0).abs() < 0.02, "{k0:.4e} vs {k30:.4e} N/m");
}

/// The demo's disk loaded through two concave jaws of its own radius over the paper's loaded
/// width (β = 0.225, half chord 16.875 mm), the top one at 10 mm/s, the bottom one fixed.
fn jaw_demo(_: &[String]) -> String {
    let a = DEMO.find("[[boundary]]").expect("the demo has boundaries");
    let b = DEMO.find("[[sensor]]").expect("the demo has sensors");
    let jaw = |name: &str, ny: f64, motion: &str| {
        format!(
            "[[platen]]\nname = \"{name}\"\nshape = {{ jaw = {{ axis = \"z\", center = [0.075, 0.075], radius = 0.075, normal = [0.0, {ny}, 0.0], half_width = 0.016875 }} }}\nmotion = {motion}\n\n"
        )
    };
    format!(
        "{}{}{}{}",
        &DEMO[..a],
        jaw("top", -1.0, "{ velocity = 0.01 }"),
        jaw("bottom", 1.0, "\"fixed\""),
        &DEMO[b..]
    )
}

/// A cap deeper than two module lengths, a negative cap, a ramp of zero time, a
/// `load_against` that names no gauge and a free rotation on a roller are refused, each naming
/// its key.
#[test]
fn bad_caps_ramps_and_gauges_are_refused() {
    let try_build = |set: &[&str]| {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        match Deck::parse(CAPPED_DISK, &set) {
            Err(e) => e.to_string(),
            Ok(d) => match Model::build(&d) {
                Err(e) => e.to_string(),
                Ok(_) => String::new(),
            },
        }
    };
    let deep = CAPPED_DISK.replacen("cap = 7.5e-3", "cap = 8e-3", 1);
    let e = match Model::build(&Deck::parse(&deep, &[]).unwrap()) {
        Err(e) => e.to_string(),
        Ok(_) => String::new(),
    };
    assert!(
        e.contains("platen[0] (top).cap") && e.contains("2 module lengths"),
        "{e}"
    );
    let negative = CAPPED_DISK.replacen("cap = 7.5e-3", "cap = -1e-3", 1);
    let e = Deck::parse(&negative, &[])
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("platen[0].cap"), "{e}");
    let ramp = CAPPED_DISK.replacen("ramp = 1e-3", "ramp = 0.0", 1);
    let e = Deck::parse(&ramp, &[]).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("motion.ramp"), "{e}");
    let e = try_build(&["output.load_against=\"cmod\""]);
    assert!(
        e.contains("output.load_against") && e.contains("no [[gauge]]"),
        "{e}"
    );
    // a spherical seat is for a flat platen; a roller does not tilt
    let roller = ROLLERS.replacen(
        "motion = \"fixed\"",
        "motion = \"fixed\"\nrotation = \"free\"",
        1,
    );
    let e = Deck::parse(&roller, &[])
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("rotation") && e.contains("roller or jaw"), "{e}");
    // a servo's integral time is a time: positive
    let set = [
        "platen.2.motion={ servo = { gauge = \"cmod\", rate = 1e-3, integral_time = 0.0 } }"
            .to_string(),
    ];
    let e = Deck::parse(SERVO_BEAM, &set)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("servo.integral_time") && e.contains("positive"),
        "{e}"
    );
}

/// A block driven up and sideways under a fixed strip that covers only its last column of
/// nodes at rest (`decks/sliding_block.toml`): the nodes that slide in under the strip were not
/// its candidates at rest, and its contact takes them on as they come within its skin
/// (`solver::refresh`). At every step no node of the block — candidate or not — lies inside the
/// strip by more than 1e-9 of the module length (unilateral contact, which without the refresh
/// failed at the first node that slid under); the run ends without an instability; and a solver
/// built anew halfway from the state (a resumed run) goes on bitwise as the one that never
/// stopped, so the nodes taken on are part of the state.
#[test]
fn nodes_that_slide_under_a_strip_join_its_contact() {
    let m = model(SLIDING_BLOCK, &[]);
    let at_rest = m.platens[0].candidates.len();
    assert!(at_rest < m.nodes() / 4);
    let tol = 1e-9 * m.lattice.module_length;
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    let half = m.steps / 2;
    let mut halfway = None;
    for s in 0..m.steps {
        if s == half {
            halfway = Some(state.clone());
        }
        solver.step(&mut state, false, &mut Vec::new());
        let p = &m.platens[0];
        let offset = p.normal.map(|e| e * state.platen_u[0]);
        for n in 0..m.nodes() {
            let g = p.surface.gap(state.x[n], offset);
            assert!(g >= -tol, "step {s}: node {n} is {g:e} m inside the strip");
        }
    }
    let added = state.platen_added[0].len();
    println!("strip: {at_rest} candidates at rest, {added} taken on");
    assert!(added > 0 && !m.platens[0].candidates.contains(&state.platen_added[0][0]));
    let mut resumed = halfway.unwrap();
    let mut again = Solver::for_state(&m, &resumed.platen_added);
    for _ in half..m.steps {
        again.step(&mut resumed, false, &mut Vec::new());
    }
    let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
    assert!(
        bits(&resumed.x) == bits(&state.x) && bits(&resumed.v) == bits(&state.v),
        "the resumed run differs"
    );
    assert_eq!(resumed.platen_added, state.platen_added);
    let dir = ldem_scratch::Scratch::new("platen-slide");
    let s = run(&m, &dir, &RunOptions::default(), &mut |_| {}).expect("run");
    assert!(s.instability.is_none(), "{:?}", s.instability);
    assert_eq!(s.contact_nodes_added["strip"], added);
}

/// Test 3, the servo's part. The elastic notched beam of decks/servo_beam.toml under CMOD
/// control with the default gain (bounded by `D_f`): after the start-up (five of the loop's time
/// constants `1/(gain·r)`, with `r` = 0.7 the gauge's opening per unit of roller travel), the
/// CMOD opens at the prescribed rate within 2 % over every 1/8 of the rest of the run (a linear
/// fit per interval), the roller never loses the beam, and load over CMOD stays within 3 % of
/// its mean: an elastic beam's load is proportional to its opening, and a loop that rang the
/// bending mode would make the load swing (at four times the gain it falls by 96 % within
/// 0.2 ms). A servo that holds a crack through the peak, on a beam that snaps back under
/// load-point control, is tests/snap_back.rs.
#[test]
fn a_servo_opens_the_notch_at_its_rate() {
    let deck = Deck::parse(SERVO_BEAM, &[]).expect("deck");
    let ldem::deck::PlatenMotionDeck::Servo { servo } = &deck.platen[2].motion else {
        panic!("the load roller is servo-driven")
    };
    let rate = servo.rate;
    let derived = ldem::derived_model(&Model::build(&deck).expect("model"));
    let gain = derived.platens[2]
        .servo_gain_per_s
        .expect("the servo's gain");
    assert_eq!(gain, 500.0, "the transit bound (8 900 1/s) is above D_f");
    let (s, h) = run_deck("servo", SERVO_BEAM, &[]);
    assert!(s.completed, "{:?}", s.instability);
    assert_eq!(s.bars_damaged + s.bars_broken, 0, "elastic");
    let (t, d, f, n) = (
        h.col("time_s"),
        h.col("cmod_d"),
        h.col("load_f"),
        h.col("load_contacts"),
    );
    let start = 5.0 / (gain * 0.7);
    let after: Vec<&Vec<f64>> = h.rows.iter().filter(|r| r[t] >= start).collect();
    let end = after.last().unwrap()[t];
    for k in 0..8 {
        let (a, b) = (
            start + (end - start) * k as f64 / 8.0,
            start + (end - start) * (k + 1) as f64 / 8.0,
        );
        let w: Vec<(f64, f64)> = after
            .iter()
            .filter(|r| r[t] >= a && r[t] <= b)
            .map(|r| (r[t], r[d]))
            .collect();
        let slope = fit_slope(&w);
        println!(
            "{:.2}-{:.2} ms: CMOD rate {slope:.4e} m/s",
            a * 1e3,
            b * 1e3
        );
        assert!(
            (slope / rate - 1.0).abs() < 0.02,
            "rate {slope} in {a}-{b} s"
        );
    }
    assert!(after.iter().all(|r| r[n] > 0.0), "the roller lost the beam");
    let k: Vec<f64> = after.iter().map(|r| r[f] / r[d]).collect();
    let mean = k.iter().sum::<f64>() / k.len() as f64;
    let worst = k.iter().map(|k| (k / mean - 1.0).abs()).fold(0.0, f64::max);
    println!(
        "load/CMOD {mean:.4e} N/m, largest deviation {:.2} %",
        worst * 100.0
    );
    assert!(worst < 0.03, "load over CMOD varies by {worst}");
}

/// A PI servo's integral is part of the state a checkpoint keeps: the elastic servo beam with
/// `integral_time` = 2 ms, interrupted at its first progress report (half a second of wall
/// time, about a tenth of the run) and resumed on one thread where it ran on two, writes the run
/// folder of the run that never stopped, byte for byte (but wall times). A resumed integral
/// that restarted from zero would set other velocities from there on. The integral acts: the
/// same beam's proportional loop lags its target (CMOD) by `rate/(gain·r)` = 7 µm at the end,
/// the PI loop by less than a tenth of that.
#[test]
fn a_pi_servo_resumed_from_its_checkpoint_is_the_run_that_never_stopped() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let pi = [
        "platen.2.motion={ servo = { gauge = \"cmod\", rate = 2.5e-3, integral_time = 2e-3 } }"
            .to_string(),
    ];
    let m = model(SERVO_BEAM, &pi);
    let whole = ldem_scratch::Scratch::new("platens-pi-whole");
    let two = RunOptions {
        threads: 2,
        ..RunOptions::default()
    };
    let s = run(&m, &whole, &two, &mut |_| {}).expect("run");
    assert!(s.completed, "{:?}", s.instability);
    let cut = ldem_scratch::Scratch::new("platens-pi-cut");
    let flag = std::sync::Arc::new(AtomicBool::new(false));
    let stop = RunOptions {
        interrupt: Some(flag.clone()),
        ..two
    };
    let s = run(&m, &cut, &stop, &mut |_| {
        flag.store(true, Ordering::Relaxed)
    })
    .expect("run");
    assert!(s.steps > 0 && s.steps < m.steps, "{} steps", s.steps);
    let again = RunOptions {
        threads: 1,
        resume: true,
        ..RunOptions::default()
    };
    assert!(
        run(&m, &cut, &again, &mut |_| {})
            .expect("resume")
            .completed
    );
    ldem_scratch::assert_same_run_folders(&whole, &cut);
    let lag = |h: History| {
        let last = h.rows.last().unwrap();
        2.5e-3 * last[h.col("time_s")] - last[h.col("cmod_d")]
    };
    let (p, i) = (
        lag(run_deck("p-lag", SERVO_BEAM, &[]).1),
        lag(History::read(&whole)),
    );
    println!("CMOD behind its target at the end: {p:.3e} m proportional, {i:.3e} m PI");
    assert!(p > 5e-6 && i.abs() < 0.1 * p, "{p} {i}");
}

/// The least-squares slope of `y` against `x`.
fn fit_slope(w: &[(f64, f64)]) -> f64 {
    let n = w.len() as f64;
    let (mx, my) = (
        w.iter().map(|p| p.0).sum::<f64>() / n,
        w.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = w.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = w.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// A spherical seat (`rotation = "free"`). The press of decks/platen_press.toml with its
/// platen's seat 5 mm off the prism's axis (`e`), pressed by 10 µm and held: the platen tilts
/// until its load passes through the seat. Checked on the prism itself, not on the platen: the
/// axial forces of the bars that cross the section at mid-height have their resultant at the
/// seat (within 2 % of the width `b` = 60 mm), where with a fixed platen it stays on the axis;
/// and the tilt is the top rotation of an elastic column under the moment `F·e` with its foot
/// held flat, `θ = F·e·h/(E·b⁴/12)` (h = 120 mm), within 10 % (the lattice of a 6-module
/// section is 1–2 % soft, the platen's face half-layers bend too). The balance closes within 1 %.
#[test]
fn a_platen_on_a_spherical_seat_tilts_until_its_load_passes_the_seat() {
    let seated = PRESS.edited("point = [0.03, 0.03, 0.12]", "point = [0.035, 0.03, 0.12]");
    let free = seated.edited("name = \"top\"\n", "name = \"top\"\nrotation = \"free\"\n");
    let set = ["solver.duration=5e-3".to_string()];
    let (x_fixed, _, _) = held_press(&seated, &set);
    let (x_free, f, tilt) = held_press(&free, &set);
    let (b, h, e, young): (f64, f64, f64, f64) = (0.06, 0.12, 0.005, 30e9);
    let theory = f * e * h / (young * b.powi(4) / 12.0);
    println!(
        "resultant at x = {x_fixed:.5} m (fixed), {x_free:.5} m (seat at 0.035); tilt {tilt:.4e} \
         rad against {theory:.4e} ({:.3})",
        tilt / theory
    );
    assert!((x_fixed - 0.03).abs() < 0.02 * b, "fixed platen: {x_fixed}");
    assert!((x_free - 0.035).abs() < 0.02 * b, "free platen: {x_free}");
    assert!(
        (tilt / theory - 1.0).abs() < 0.1,
        "tilt {tilt} against {theory}"
    );
    let (s, _) = run_deck("seat", &free, &set);
    assert!(s.energy.balance_error.abs() < 0.01, "{:?}", s.energy);
}

/// The same seat at the paper's damping, `D_f` = 500 1/s instead of 4e4. A seat that tilted
/// under the moment of the previous step fed its own rocking on the prism (about `Ω²` a step,
/// more than `D_f·Δt/2` takes out; `solver::settle`): the hold's kinetic energy grew from 3e-4
/// to 1e-2 J by 5.5 ms, the contacts fell from 49 to 28 and bars were damaged at a strain below
/// their peak. Now, over the hold (3.5–5 ms), the kinetic energy stays below 1e-4 of the work
/// (a little over twice the ringing of a fixed platen at this damping, 4.3e-5 of it), every node of the face stays in
/// contact, no bar is damaged, the tilt is that of the column under `F·e` (as above, within
/// 10 %), and the balance closes within 1 %.
#[test]
fn a_seat_at_the_papers_damping_comes_to_rest() {
    let free = PRESS
        .edited("point = [0.03, 0.03, 0.12]", "point = [0.035, 0.03, 0.12]")
        .edited("name = \"top\"\n", "name = \"top\"\nrotation = \"free\"\n");
    let set = [
        "solver.duration=5e-3".to_string(),
        "solver.damping=500".to_string(),
    ];
    let (s, h) = run_deck("seat-500", &free, &set);
    let (t, k, w, n) = (
        h.col("time_s"),
        h.col("kinetic_j"),
        h.col("external_work_j"),
        h.col("top_contacts"),
    );
    let hold: Vec<&Vec<f64>> = h.rows.iter().filter(|r| r[t] >= 3.5e-3).collect();
    let worst = hold.iter().map(|r| r[k] / r[w]).fold(0.0, f64::max);
    println!("hold: largest kinetic energy / work {worst:.2e}");
    assert!(worst < 1e-4, "the seat rocks: K/W = {worst}");
    assert!(
        hold.iter().all(|r| r[n] == 49.0),
        "the face left the platen"
    );
    assert_eq!(s.bars_damaged + s.bars_broken, 0, "elastic");
    assert!(s.energy.balance_error.abs() < 0.01, "{:?}", s.energy);
    let (_, f, tilt) = held_press(&free, &set);
    let (b, h, e, young): (f64, f64, f64, f64) = (0.06, 0.12, 0.005, 30e9);
    let theory = f * e * h / (young * b.powi(4) / 12.0);
    println!(
        "tilt {tilt:.4e} rad against {theory:.4e} ({:.3})",
        tilt / theory
    );
    assert!(
        (tilt / theory - 1.0).abs() < 0.1,
        "tilt {tilt} against {theory}"
    );
}

/// Runs a press deck into its hold (4.5 ms) and returns the x of the resultant of the bar
/// forces across the mid-height section z = 62.5 mm (between a corner and a centre layer),
/// the platen's force and the magnitude of its tilt.
fn held_press(text: &str, set: &[String]) -> (f64, f64, f64) {
    let m = model(text, set);
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    while state.time < 4.5e-3 {
        solver.step(&mut state, false, &mut Vec::new());
    }
    let z = 0.0625;
    let (mut fz, mut moment) = (0.0, 0.0);
    for bar in 0..m.bars() {
        let [a, c] = m.bar_nodes[bar];
        let (pa, pc) = (state.x[a as usize], state.x[c as usize]);
        if (pa[2] - z) * (pc[2] - z) >= 0.0 {
            continue;
        }
        let d: [f64; 3] = std::array::from_fn(|i| pc[i] - pa[i]);
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let w = (z - pa[2]) / d[2];
        let (_, force) = state.bar_strain_force(&m, bar);
        let f = force * d[2].abs() / len;
        fz += f;
        moment += f * (pa[0] + w * d[0]);
    }
    let t = solver.measures.platen_tilt[0];
    let f = solver.measures.platen_force[0][2].abs();
    (moment / fz, f, (t[0] * t[0] + t[1] * t[1]).sqrt())
}

/// A platen 15 mm off the prism (1.5 module lengths) that travels 9 µm in the run, one that
/// touches it but moves away, and a `[[lattice.cut]]` wholly outside the body are each warned
/// of when the model is built (before, all were accepted without a word and the run's peak was
/// 0 N); the far platen's run ends with summary.json naming it as never having touched the
/// body. The platen of the press deck as it is gets none of these warnings.
#[test]
fn a_platen_that_cannot_load_the_body_and_a_cut_outside_it_are_warned_of() {
    let quick = ["solver.duration=3e-4".to_string()];
    let far = PRESS.edited("0.03, 0.03, 0.12]", "0.03, 0.03, 0.135]");
    let m = model(&far, &quick);
    let said = m.warnings.join("\n");
    assert!(
        said.contains("platen top starts 1.5000e-2 m from the body")
            && said.contains("never reaches the body"),
        "{said}"
    );
    let (s, _) = run_deck("far", &far, &quick);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("platen top never touched the body")),
        "{:?}",
        s.warnings
    );
    let away = PRESS.edited(
        "motion = { table = [[0.0, 0.0], [3e-3, 1e-5], [5e-3, 1e-5], [7e-3, -1e-5], [9e-3, -1e-5]] }",
        "motion = { velocity = -1e-3 }",
    );
    let said = model(&away, &quick).warnings.join("\n");
    assert!(
        said.contains("platen top moves away from the body"),
        "{said}"
    );
    let outside = format!("{PRESS}\n[[lattice.cut]]\nbox = [[1.0, 1.0, 1.0], [1.1, 1.1, 1.1]]\n");
    let said = model(&outside, &quick).warnings.join("\n");
    assert!(said.contains("lattice.cut[0] removes no bar"), "{said}");
    assert_eq!(model(PRESS, &quick).warnings, Vec::<String>::new());
}
