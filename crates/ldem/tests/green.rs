//! The reciprocal runs of virtual AE (`ldem::green`, issue 36): reciprocity of the explicit,
//! damped lattice (test 1), and a sensor's direct record of a force pulse at a node against
//! the one synthesised from its Green's function (test 2).

use ldem::{at_rest, impulse_response, Deck, Model, Probe, Solver, State};

/// A small damped prism, its bottom held, its sensor on a side face; `extra` adds to the deck.
fn prism(extra: &str) -> Model {
    build(extra, "")
}

/// The prism with `solver` lines added to its `[solver]`.
fn prism_with(solver: &str) -> Model {
    build("", solver)
}

fn build(extra: &str, solver: &str) -> Model {
    let text = format!(
        r#"
[lattice]
module_length = 0.01
modules = [4, 4, 6]

[material]
young_modulus = 30e9
poisson_ratio = 0.25
density = 2400.0
fracture_energy = 30.0
critical_strain = 1e-4
mesh_perturbation_cv = 0.05

[solver]
damping = 2e3
duration = 1e-3
{solver}
[[boundary]]
name = "bottom"
nodes = {{ face = "z-" }}
uz = "fixed"

[[sensor]]
name = "S1"
at = [0.0, 0.02, 0.04]
{extra}
"#
    );
    Model::build(&Deck::parse(&text, &[]).unwrap()).unwrap()
}

/// The node of `model` nearest to `p`.
fn nearest(model: &Model, p: [f64; 3]) -> u32 {
    let d = |x: &[f64; 3]| (0..3).map(|k| (x[k] - p[k]).powi(2)).sum::<f64>();
    (0..model.x0.len())
        .min_by(|&a, &b| d(&model.x0[a]).total_cmp(&d(&model.x0[b])))
        .unwrap() as u32
}

/// Test 1: the velocity at B along `d_B` after a unit impulse at A along `d_A` equals the
/// velocity at A along `d_A` after one at B along `d_B`, step for step over 1 500 steps (the
/// waves cross the prism some 40 times), on the perturbed lattice with its bottom held, damped
/// by its mass and then also by its stiffness:
/// within 5e-6 of the largest response (measured 9e-7), the round-off of the positions at the
/// impulse's speed (`ldem::IMPULSE_VELOCITY` says why: it scales as 1/speed, 9e-5 at 1e-5 m/s);
/// a pair of points not in reciprocity (B along another direction) differs by far more.
#[test]
fn the_damped_lattice_is_reciprocal_step_for_step() {
    reciprocal(&prism(""));
    // with stiffness-proportional damping too (Q = 30 at 100 kHz), a second symmetric operator
    reciprocal(&prism_with("stiffness_damping = 5.3e-8\n"));
}

fn reciprocal(model: &Model) {
    let model = at_rest(model);
    let (a, b) = (
        nearest(&model, [0.01, 0.02, 0.03]),
        nearest(&model, [0.03, 0.01, 0.05]),
    );
    let (da, db) = ([1.0, 0.0, 0.0], [0.0, 0.6, 0.8]);
    let probe = |n, d| Probe {
        plus: n,
        minus: None,
        direction: d,
    };
    let steps = 1500;
    let ab = impulse_response(&model, a, da, &[probe(b, db)], steps);
    let ba = impulse_response(&model, b, db, &[probe(a, da)], steps);
    let peak = ab.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 0.0);
    let worst = ab
        .iter()
        .zip(&ba)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "reciprocity: largest difference {:e} of the peak",
        worst / peak
    );
    assert!(
        worst <= 5e-6 * peak,
        "largest difference {:e} of {peak:e}",
        worst / peak
    );
    let other = impulse_response(&model, b, [1.0, 0.0, 0.0], &[probe(a, da)], steps);
    let apart = ab
        .iter()
        .zip(&other)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(
        apart > 0.1 * peak,
        "another direction differs: {:e}",
        apart / peak
    );
}

/// Test 2: a force pulse on one node (a triangle of 10 µs and 1 N along z, some 1e-9 strain)
/// recorded by the sensor in the dynamic run, against the record synthesised from the sensor's
/// Green's function: by reciprocity, the velocity at the node after a unit impulse at the sensor,
/// `g`, gives the sensor's acceleration `a_n = Σ_m g[n−m] (F_m − F_{m−1}) / (1 − D_f·Δt/2)` (the
/// last factor: an impulse given as a velocity, not as a force over the first step). Arrival
/// (the first sample above 1 % of the peak) within one sample and the peak within 5 %, the
/// issue's bounds; the two agree in fact to the round-off of test 1 (within 5e-6 of the peak,
/// measured 8e-7).
#[test]
fn a_sensors_record_of_a_force_pulse_is_its_green_function_convolved_with_it() {
    let point = [0.02, 0.02, 0.03];
    let load = format!(
        "[[load]]\nname = \"pulse\"\nnodes = {{ nearest = {point:?} }}\nforce = [0.0, 0.0, 1.0]\n\
         ramp = [[0.0, 0.0], [5e-6, 1.0], [1e-5, 0.0]]\n"
    );
    let direct = prism(&load);
    let node = nearest(&direct, point);
    let steps = 1200;
    let mut solver = Solver::new(&direct);
    let mut state = State::new(&direct);
    let (mut recorded, mut force) = (Vec::new(), Vec::new());
    let ramp = |t: f64| (t / 5e-6).min(2.0 - t / 5e-6).max(0.0);
    let mut events = Vec::new();
    for _ in 0..steps {
        force.push(ramp(state.time));
        solver.step(&mut state, false, &mut events);
        recorded.push(solver.measures.sensor_acceleration[0]);
    }
    let rest = at_rest(&direct);
    let s = &rest.sensors[0];
    let probe = Probe {
        plus: node,
        minus: None,
        direction: [0.0, 0.0, 1.0],
    };
    let g = impulse_response(&rest, s.node, s.direction, &[probe], steps);
    let c = 0.5 * direct.damping * direct.time_step;
    let synthesised: Vec<f64> = (0..steps)
        .map(|n| {
            (0..=n)
                .map(|m| g[n - m] * (force[m] - if m > 0 { force[m - 1] } else { 0.0 }))
                .sum::<f64>()
                / (1.0 - c)
        })
        .collect();
    let peak = |x: &[f64]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (pd, ps) = (peak(&recorded), peak(&synthesised));
    assert!(pd > 0.0);
    let arrival = |x: &[f64], p: f64| x.iter().position(|v| v.abs() > 0.01 * p).unwrap();
    let (ad, at) = (arrival(&recorded, pd), arrival(&synthesised, ps));
    assert!(ad.abs_diff(at) <= 1, "arrivals {ad} and {at}");
    assert!((ps / pd - 1.0).abs() < 0.05, "peaks {pd} and {ps}");
    let worst = recorded
        .iter()
        .zip(&synthesised)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "superposition: arrivals {ad}, {at}; peaks {pd:e}, {ps:e}; largest difference {:e}",
        worst / pd
    );
    assert!(
        worst < 5e-6 * pd,
        "largest difference {:e} of the peak",
        worst / pd
    );
}

/// The peak |x| of `x[a..b]` and the first sample there above a tenth of it.
fn burst(x: &[f64], a: usize, b: usize) -> (f64, usize) {
    let p = x[a..b].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (p, (a..b).find(|&i| x[i].abs() > 0.1 * p).unwrap())
}

/// Test 2 with real ruptures and the damage around them (issue 36): the three weak bars of
/// `decks/weak_bars.toml` break alone in the dynamic run; each one's force, read every step,
/// through the sensors' Green's functions (of the intact lattice at rest) against the direct
/// record, both through the analysis's band-pass (20 kHz to 0.4 × the sample rate, order 4): the
/// bursts arrive at the same step (±1) and their peaks are 0.82–1.07 of the direct ones (each
/// within 0.75–1.33 asserted), the difference being what the intact-lattice approximation
/// neglects — the bars broken before, the loading — and the force's own shape: the bar keeps
/// three quarters of it until the last two steps of its softening. The same ruptures as a force
/// lost linearly from ε_p to ε_r give 0.17–0.31 of the peaks, as a step at the rupture 2.0–2.6
/// (docs/validation.md §6).
#[test]
fn ruptures_through_their_green_functions_give_the_direct_record() {
    let text = include_str!("decks/weak_bars.toml");
    let model = Model::build(&Deck::parse(text, &[]).unwrap()).unwrap();
    let (mut solver, mut state, mut events) = (Solver::new(&model), State::new(&model), Vec::new());
    let steps = model.steps as usize;
    let weak = [732usize, 1265, 543];
    let (mut direct, mut force) = (vec![Vec::new(); 2], vec![Vec::new(); 3]);
    for _ in 0..steps {
        solver.step(&mut state, false, &mut events);
        for (s, d) in direct.iter_mut().enumerate() {
            d.push(solver.measures.sensor_acceleration[s]);
        }
        for (f, &b) in force.iter_mut().zip(&weak) {
            let [i, j] = model.bar_nodes[b];
            let (p, q) = (state.x[i as usize], state.x[j as usize]);
            let l = (0..3).map(|c| (q[c] - p[c]).powi(2)).sum::<f64>().sqrt();
            let eps = (l - model.l0[b]) / model.l0[b];
            let (ea, ep, er) = (model.ea[b], model.critical_strain[b], model.limit_strain[b]);
            f.push(ldem::material::bilinear_force(
                eps,
                state.max_strain[b],
                ea,
                ep,
                er,
            ));
        }
    }
    let ruptures: Vec<f64> = (events.iter())
        .filter(|e| e.kind == ldem::EventKind::Rupture)
        .map(|e| e.time)
        .collect();
    assert_eq!(
        ruptures.len(),
        3,
        "the three weak bars, and only they, break"
    );
    let fs = 1.0 / model.time_step;
    let band = ldem_ae::filter::Filter::bandpass(4, 20e3, 0.4 * fs, fs).unwrap();
    let length = ldem::GreenLength {
        decay_db: 40.0,
        max_steps: 20_000,
        stride: 1,
    };
    let bars: Vec<u32> = weak.iter().map(|&b| b as u32).collect();
    for (s, record) in direct.iter().enumerate() {
        let g = ldem::sensor_green(&model, s, &bars, length).unwrap();
        let mut synthesised = vec![0.0; steps];
        for (k, f) in force.iter().enumerate() {
            // the force each step loses, through the bar's Green's function
            for m in 1..steps {
                let loss = f[m - 1] - f[m];
                if loss > 0.0 {
                    let gk = g.of(k);
                    for (n, out) in synthesised.iter_mut().enumerate().skip(m).take(gk.len()) {
                        *out += gk[n - m] as f64 * loss;
                    }
                }
            }
        }
        let (d, y) = (band.apply(record), band.apply(&synthesised));
        for &t in &ruptures {
            let i = (t / model.time_step) as usize;
            let (a, b) = (i - 50, (i + 1500).min(steps));
            let ((pd, ad), (py, ay)) = (burst(&d, a, b), burst(&y, a, b));
            eprintln!(
                "sensor {s}, rupture at {t:e} s: peaks {pd:.1} / {py:.1}, arrivals {ad} / {ay}"
            );
            assert!(ad.abs_diff(ay) <= 1, "arrivals {ad}, {ay}");
            assert!((0.75..=1.33).contains(&(py / pd)), "peaks {pd}, {py}");
        }
    }
}
