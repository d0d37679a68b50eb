//! Loads and prescribed motions against elasticity: a face pressure with a time ramp
//! (pre-compression) and the affine motion that imposes pure shear on a plate's edges.

mod common;
use common::*;
use ldem::{Solver, State};

/// A pressure of 2 MPa on the z+ face of a 6×6×12 prism, ramped over 3 ms and held, with the
/// z− face sliding (u_z fixed): in the interior the strain is −p/E within 2 % (the lattice's
/// surface layer makes a 6-module prism about 1 % soft, tests/elasticity.rs), and the reaction
/// of the support balances the applied load within 1 % once the motion has died out. The energy
/// balance closes: the work of the load equals the kinetic, elastic and damping energies within
/// 1 % (central differences close it to second order in the step; damage is absent).
#[test]
fn face_pressure_compresses_by_p_over_e() {
    let l = 0.01;
    let p = 2e6;
    let text = format!(
        r#"
{}
[solver]
damping = 4e4
duration = 8e-3
[[boundary]]
name = "bottom"
nodes = {{ face = "z-" }}
uz = "fixed"
[[load]]
name = "pressure"
nodes = {{ face = "z+" }}
pressure = {p}
ramp = [[0.0, 0.0], [3e-3, 1.0], [1.0, 1.0]]
"#,
        block([6, 6, 12], l)
    );
    let m = model(&text);
    // the tributary areas add up to the face
    let total: f64 = m.loads[0].node_force.iter().map(|f| f[2]).sum();
    assert!(
        (total / (-p * 0.06 * 0.06) - 1.0).abs() < 1e-12,
        "total load {total}"
    );
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    run_steps(&mut solver, &mut state, m.steps as usize - 1);
    let mut ev = Vec::new();
    solver.step(&mut state, true, &mut ev);
    let (z1, z2) = (3.0 * l, 9.0 * l);
    let eps = (layer_mean_displacement(&m, &state, 2, z2, 2)
        - layer_mean_displacement(&m, &state, 2, z1, 2))
        / (z2 - z1);
    println!("strain {eps:.4e}, -p/E = {:.4e}", -p / 30e9);
    assert!((eps / (-p / 30e9) - 1.0).abs() < 0.02, "strain {eps}");
    let reaction = solver.measures.boundary_force[0][2];
    assert!(
        (reaction / (p * 0.06 * 0.06) - 1.0).abs() < 0.01,
        "reaction {reaction}"
    );
    assert_balance_closes(&solver.measures.energies);
}

/// `|W − (K + U + D_damping + D_damage)| < 1 %` of `W`, with `W` well above zero.
fn assert_balance_closes(e: &ldem::Energies) {
    println!("energies {e:?}");
    assert!(e.external_work > 0.0 && e.elastic > 0.0, "{e:?}");
    assert!(
        e.balance_residual().abs() < 0.01 * e.external_work,
        "balance {} of {}",
        e.balance_residual(),
        e.external_work
    );
}

/// Pure shear of a 10×10×2 plate by the affine edge motions of the shear-plate preset
/// (u_y = g·(x − x0) on the x edges, u_x = g·(y − y0) on the y edges, normal motion free):
/// the shear force on an edge divided by its area is `τ = G·γ = 2·G·g` with `G = E/(2(1+ν))`,
/// within 5 % (the plate's corners and its soft surface half-layers, theory.md §2, take a few
/// per cent on a plate this small), and the interior strain is pure shear (ε_xx ≈ 0); the
/// work of the edge reactions balances the energies within 1 %.
#[test]
fn affine_edge_motion_gives_pure_shear() {
    let l = 0.01;
    let g = 1e-5;
    let w = 0.1;
    let edge = |name: &str, bx: &str, comp: &str, grad: &str| {
        format!(
            "[[boundary]]\nname = \"{name}\"\nnodes = {{ box = {bx} }}\naffine = {{ gradient = {grad}, origin = [0.05, 0.05, 0.0], table = [[0.0, 0.0], [3e-3, {g}], [1.0, {g}]], components = [\"{comp}\"] }}\n"
        )
    };
    let gx = "[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]";
    let gy = "[[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]";
    let text = block([10, 10, 2], l)
        + "[solver]\ndamping = 4e4\nduration = 7e-3\n"
        + &edge("xm", "[[0.0, 0.0, 0.0], [0.0, 0.1, 0.02]]", "y", gx)
        + &edge("xp", "[[0.1, 0.0, 0.0], [0.1, 0.1, 0.02]]", "y", gx)
        + &edge("ym", "[[0.0, 0.0, 0.0], [0.1, 0.0, 0.02]]", "x", gy)
        + &edge("yp", "[[0.0, 0.1, 0.0], [0.1, 0.1, 0.02]]", "x", gy);
    let m = model(&text);
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    run_steps(&mut solver, &mut state, m.steps as usize - 1);
    let mut ev = Vec::new();
    solver.step(&mut state, true, &mut ev);
    let xp = m.boundaries.iter().position(|b| b.name == "xp").unwrap();
    let fy = solver.measures.boundary_force[xp][1];
    let tau = fy / (w * 0.02);
    let shear_modulus = 30e9 / 2.5;
    println!(
        "tau {tau:.4e} Pa, 2 G g = {:.4e} Pa",
        2.0 * shear_modulus * g
    );
    assert!(
        (tau / (2.0 * shear_modulus * g) - 1.0).abs() < 0.05,
        "tau {tau}"
    );
    // interior: u_y grows with x at rate g, u_x does not grow with x
    let (xa, xb) = (0.035, 0.065);
    let mean_at = |x: f64, c: usize| {
        let mut s = 0.0;
        let mut n = 0;
        for (i, p) in m.lattice.positions.iter().enumerate() {
            if (p[0] - x).abs() < 1e-9 && (p[1] - 0.05).abs() < 0.006 {
                s += state.displacement(&m, i)[c];
                n += 1;
            }
        }
        s / n as f64
    };
    let duy_dx = (mean_at(xb, 1) - mean_at(xa, 1)) / (xb - xa);
    let dux_dx = (mean_at(xb, 0) - mean_at(xa, 0)) / (xb - xa);
    println!("du_y/dx {duy_dx:.4e} (g = {g:e}), du_x/dx {dux_dx:.3e}");
    assert!((duy_dx / g - 1.0).abs() < 0.05, "du_y/dx {duy_dx}");
    assert!(dux_dx.abs() < 0.05 * g, "du_x/dx {dux_dx}");
    assert_balance_closes(&solver.measures.energies);
}
