//! Fracture energy of the lattice (issue 2, test 6) and determinism with threads (test 10).

mod common;
use common::*;
use ldem::{EventKind, Solver, State};
use ldem_scratch::Edit;

/// A 4×4×12 prism of the tests' concrete, G_f deterministic.
fn prism() -> String {
    block([4, 4, 12], 0.01) + "fracture_energy_cv = 0.0\n[solver]\nduration = 1e-5\n"
}

/// Test 6a (Eqs. 5–8): the fracture energies `½·E·A·ε_p·ε_r·ℓ0` of the bars crossing a plane
/// between a layer of corner nodes and a layer of centre nodes sum to `G_f` times the
/// cross-section to 1e-12 (face and edge bars included with their ½ and ¼ shares); in the
/// half-layer next to the end face, where no centre–centre bar crosses, to 19/22 of it.
#[test]
fn fracture_energy_of_a_plane_is_gf_times_area() {
    let m = model(&prism());
    let l = 0.01;
    let area = (4.0 * l) * (4.0 * l);
    let gf = 90.0;
    let crossing = |z: f64| -> f64 {
        (0..m.bars())
            .filter(|&b| {
                let [a, c] = m.bar_nodes[b];
                let (za, zc) = (m.x0[a as usize][2], m.x0[c as usize][2]);
                za.min(zc) < z && za.max(zc) > z
            })
            .map(|b| 0.5 * m.ea[b] * m.critical_strain[b] * m.limit_strain[b] * m.l0[b])
            .sum()
    };
    for k in [3.0, 6.0] {
        for frac in [0.25, 0.75] {
            let e = crossing((k + frac) * l);
            assert!(
                (e / (gf * area) - 1.0).abs() < 1e-12,
                "plane {k}+{frac}: {e}"
            );
        }
    }
    let e_end = crossing(0.25 * l);
    assert!(
        (e_end / (gf * area) - 19.0 / 22.0).abs() < 1e-12,
        "end half-layer {e_end}"
    );
}

/// Test 6b: direct tension of a 4×4×12 prism (K_r = 20.5 for normal bars) to complete
/// separation: CV = 0, ends strengthened ×3 over two module layers, a band one module high at
/// mid-height weakened by f = 0.9. The crack forms in the band, the energy balance closes within
/// 2 % of the external work, and:
/// - the peak stress is 1.2–1.7 E·ε_p (an independent implementation gives about 1.4; here
///   1.42): the normal bars along the load soften first while the diagonals, strained a sixth as
///   much, keep loading, so damage is diffuse until the peak (theory.md §4);
/// - the energy of the broken bars is at least f²·G_f·A (a crack must cut every bar of a plane,
///   Eqs. 5–8) and at most 1.6 G_f·A. With CV = 0 and a one-module band the crack here is
///   planar (109 broken bars against the 105 bars crossing one plane), so it gives 1.01 f²;
///   the 1.1–1.6 of the independent implementation is for a rough crack that crosses more bars;
/// - the total damage energy (broken bars plus the diffuse softening of bars that did not
///   break) is above the broken-bar energy and below 1.8 G_f·A (measured 1.16, against 1.4–1.8
///   for a rough crack).
#[test]
fn direct_tension_to_separation() {
    let l = 0.01;
    let band = 0.9;
    let text = prism().edited(
        "duration = 1e-5",
        "duration = 3e-3\ndamping = 2e4\ntime_step = \"auto\"",
    ) + &format!(
        r#"
[[material.region]]
box = [[-1.0, -1.0, -1.0], [1.0, 1.0, 0.02]]
critical_strain_factor = 3.0
[[material.region]]
box = [[-1.0, -1.0, 0.10], [1.0, 1.0, 1.0]]
critical_strain_factor = 3.0
[[material.region]]
box = [[-1.0, -1.0, 0.055], [1.0, 1.0, 0.065]]
critical_strain_factor = {band}
{}"#,
        pulled_along_z("{ velocity = 0.02 }")
    );
    let m = model(&text);
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    let top = m.boundaries.iter().position(|b| b.name == "top").unwrap();
    let mut events = Vec::new();
    let (mut peak, mut worst_residual, mut max_work) = (0.0f64, 0.0f64, 0.0f64);
    let mut last = ldem::Energies::default();
    for s in 0..m.steps {
        let measure = s % 20 == 0;
        solver.step(&mut state, measure, &mut events);
        peak = peak.max(solver.measures.boundary_force[top][2]);
        if measure {
            let e = solver.measures.energies;
            max_work = max_work.max(e.external_work);
            worst_residual = worst_residual.max(e.balance_residual().abs());
            last = e;
        }
    }
    let final_force = solver.measures.boundary_force[top][2];
    let area = (4.0 * l) * (4.0 * l);
    let eps_p = 1e-4;
    let e_mod = 30e9;
    let gfa = 90.0 * area;
    let ruptures: Vec<_> = events
        .iter()
        .filter(|e| e.kind == EventKind::Rupture)
        .collect();
    let broken_energy: f64 = ruptures
        .iter()
        .map(|e| {
            let b = e.bar as usize;
            0.5 * m.ea[b] * m.critical_strain[b] * m.limit_strain[b] * m.l0[b]
        })
        .sum();
    let peak_ratio = peak / area / (e_mod * eps_p);
    println!(
        "peak {:.3} E·eps_p, broken bars {} with {:.3} G_f·A, total damage {:.3} G_f·A, balance error {:.2e}, final force {:.3e} of peak",
        peak_ratio,
        ruptures.len(),
        broken_energy / gfa,
        last.damage / gfa,
        worst_residual / max_work,
        final_force / peak
    );
    // complete separation: the force has fallen to (almost) nothing
    assert!(
        final_force.abs() < 0.02 * peak,
        "not separated: {final_force} of {peak}"
    );
    // every ruptured bar crosses or lies in the band (midpoint within one module of it)
    for e in &ruptures {
        let [a, c] = m.bar_nodes[e.bar as usize];
        let z = 0.5 * (m.x0[a as usize][2] + m.x0[c as usize][2]);
        assert!(
            (0.045..=0.075).contains(&z),
            "bar {} broke at z = {z}",
            e.bar
        );
    }
    assert!(
        worst_residual / max_work < 0.02,
        "balance error {}",
        worst_residual / max_work
    );
    assert!((1.2..=1.7).contains(&peak_ratio), "peak {peak_ratio}");
    let f2 = band * band;
    assert!(
        (f2..=1.6).contains(&(broken_energy / gfa)),
        "broken {}",
        broken_energy / gfa
    );
    assert!(
        last.damage > broken_energy && last.damage < 1.8 * gfa,
        "damage {}",
        last.damage / gfa
    );
}

/// Test 10: a run with damage, random G_f (CV 0.6, correlation length 2L) and a perturbed mesh
/// gives bitwise identical states and event lists with 1 and 2 threads. The 6×6×40 prism is cut
/// into 4 chunks of the sweep, so the threads really split the work and bars cross chunk
/// boundaries (halo bars, deferred nodes).
#[test]
fn identical_with_one_and_two_threads() {
    let text = prism()
        .edited("modules = [4, 4, 12]", "modules = [6, 6, 40]")
        .edited(
            "fracture_energy_cv = 0.0",
            "fracture_energy_cv = 0.6\ncorrelation_length = 0.02\nmesh_perturbation_cv = 0.05",
        )
        .edited(
            "duration = 1e-5",
            "duration = 1e-3\ndamping = 2e4\nseed = 42",
        )
        + &pulled_along_z("{ velocity = 0.05 }");
    let m = model(&text);
    assert!(m.bars() > 2 * ldem::BAR_CHUNK);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut solver = Solver::new(&m);
            println!("{} chunks", solver.chunk_count());
            assert!(
                solver.chunk_count() >= 4,
                "too few chunks to split: {}",
                solver.chunk_count()
            );
            let mut state = State::new(&m);
            let mut events = Vec::new();
            let mut energy = Vec::new();
            for s in 0..m.steps {
                solver.step(&mut state, s % 10 == 0, &mut events);
                energy.push(solver.measures.energies.damage.to_bits());
            }
            (state, events, energy)
        })
    };
    let (s1, e1, w1) = run(1);
    let (s2, e2, w2) = run(2);
    assert!(!e1.is_empty(), "the run must damage bars");
    assert_eq!(e1, e2);
    assert_eq!(w1, w2);
    let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&s1.x), bits(&s2.x));
    assert_eq!(bits(&s1.v), bits(&s2.v));
    assert_eq!(
        s1.max_strain
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>(),
        s2.max_strain
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    );
}
