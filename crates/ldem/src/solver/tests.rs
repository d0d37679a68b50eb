//! The sweep against itself: chunks partition the model, 1 and 2 threads agree bitwise,
//! measuring energies does not change the motion, and snapshots see the sweep's bilinear
//! law (theory.md §4).

use super::*;
use crate::deck::Deck;
use crate::material::bilinear_force;

/// A prism with every kind of node the sweep treats apart: a pressure load (deferred), a
/// sensor, fixed and moving boundaries, plane strain, random `G_f` and a perturbed mesh,
/// stretched so that bars get damaged and break.
fn model() -> Model {
    let text = r#"
[lattice]
module_length = 0.01
modules = [5, 7, 30]
[material]
young_modulus = 30e9
poisson_ratio = 0.25
density = 2400.0
fracture_energy = 90.0
fracture_energy_cv = 0.6
correlation_length = 0.02
critical_strain = 1e-4
mesh_perturbation_cv = 0.05
[solver]
damping = 2e4
duration = 4e-4
plane_strain = "x"
seed = 7
[[boundary]]
name = "bottom"
nodes = { face = "z-" }
uz = "fixed"
[[boundary]]
name = "top"
nodes = { face = "z+" }
uz = { velocity = 1.0 }
[[load]]
name = "side"
nodes = { face = "y+" }
pressure = 1e6
[[sensor]]
name = "S"
at = [0.0, 0.07, 0.15]
"#;
    Model::build(&Deck::parse(text, &[]).unwrap()).unwrap()
}

fn run(m: &Model, threads: usize, measure_every: u64) -> (State, Vec<BarEvent>, Vec<u64>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut solver = Solver::new(m);
        let mut state = State::new(m);
        let mut events = Vec::new();
        let mut seen = Vec::new();
        for s in 0..m.steps {
            solver.step(&mut state, s % measure_every == 0, &mut events);
            seen.push(solver.measures.sensor_acceleration[0].to_bits());
            seen.push(solver.measures.boundary_force[1][2].to_bits());
            seen.push(state.external_work.to_bits());
        }
        (state, events, seen)
    })
}

fn bits(v: &[[f64; 3]]) -> Vec<u64> {
    v.iter().flatten().map(|x| x.to_bits()).collect()
}

/// The chunks partition the nodes and the bars, several chunks and halo bars exist here,
/// and 1 and 2 threads give bitwise the same states, events, reactions and sensors.
#[test]
fn chunks_partition_and_threads_agree() {
    let m = model();
    let s = Solver::new(&m);
    assert!(
        s.chunks() >= 2 && s.halo_bars() > 0,
        "{} chunks",
        s.chunks()
    );
    let (mut n, mut b) = (0, 0);
    for ch in &s.chunks {
        assert_eq!((ch.n0, ch.b0), (n, b));
        n = ch.n1;
        b = ch.b1;
    }
    assert_eq!((n, b), (m.nodes(), m.bars()));
    let (s1, e1, w1) = run(&m, 1, 10);
    let (s2, e2, w2) = run(&m, 2, 10);
    assert!(
        e1.iter().any(|e| e.kind == EventKind::Rupture),
        "no bar broke"
    );
    assert_eq!(e1, e2);
    assert_eq!(w1, w2);
    assert_eq!(bits(&s1.x), bits(&s2.x));
    assert_eq!(bits(&s1.v), bits(&s2.v));
}

/// Measuring energies takes the one-bar path through the sweep, not measuring the
/// two-bar one: the motion is bitwise the same either way.
#[test]
fn measuring_does_not_change_the_motion() {
    let m = model();
    let (s1, e1, _) = run(&m, 1, 1);
    let (s2, e2, _) = run(&m, 1, u64::MAX);
    assert_eq!(e1, e2);
    assert_eq!(bits(&s1.x), bits(&s2.x));
    assert_eq!(bits(&s1.v), bits(&s2.v));
}

/// The strain and force the snapshots compute equal those of the sweep's law, and the
/// model's bars are in sweep order.
#[test]
fn bars_in_sweep_order_and_strain_force_consistent() {
    let m = model();
    for w in m.bar_nodes.windows(2) {
        assert!(w[0][0] < w[0][1] && (w[0][0], w[0][1]) < (w[1][0], w[1][1]));
    }
    let (s, _, _) = run(&m, 1, 50);
    for b in (0..m.bars()).step_by(97) {
        let (eps, f) = s.bar_strain_force(&m, b);
        let em = s.max_strain[b].max(eps);
        let expected = bilinear_force(eps, em, m.ea[b], m.critical_strain[b], m.limit_strain[b]);
        assert_eq!(f.to_bits(), expected.to_bits());
    }
}
