//! The virtual sensors against independent values (theory.md §6): the acceleration they report
//! comes from the forces, and must equal Newton's `F/m` where the force is known and the second
//! difference of the node's positions wherever it moves.

mod common;
use common::*;
use ldem::{Solver, State};

/// A free, undamped 3×3×8 block of modules of 1 cm with an equal force on every node: in the first
/// step, from rest and unstrained, the only force on a node is the applied one, so a sensor on
/// a corner node inside the x− face (4 modules around it, mass `4·ρL³/16`) reads
/// `(F/N)/m` along z, with N = 4·4·9 corners + 3·3·8 centres = 216 nodes. To rounding (1e-12).
#[test]
fn a_free_node_under_a_known_force_accelerates_as_f_over_m() {
    let (l, rho, force) = (0.01, 2400.0, 216.0);
    let text = block([3, 3, 8], l)
        + &format!(
            "[solver]\ndamping = 0.0\nduration = 1e-4\n\
             [[load]]\nname = \"all\"\nnodes = {{ box = [[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]] }}\nforce = [0.0, 0.0, {force}]\n\
             [[sensor]]\nname = \"S\"\nat = [0.0, 0.01, 0.04]\ndirection = [0.0, 0.0, 1.0]\n"
        );
    let m = model(&text);
    assert_eq!(m.nodes(), 216);
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    solver.step(&mut state, true, &mut Vec::new());
    let expected = (force / 216.0) / (4.0 * rho * l * l * l / 16.0);
    let a = solver.measures.sensor_acceleration[0];
    println!("sensor {a:.6e} m/s², F/m = {expected:.6e} m/s²");
    assert!((a / expected - 1.0).abs() < 1e-12, "{a} vs {expected}");
}

/// The tiny tension prism pulled at 0.05 m/s, damped: for 400 steps, through the start-up
/// wave, each sensor reading `a_n` equals `(x_{n+1} − 2x_n + x_{n−1})/Δt²` of its node along
/// its direction within 1e-6 of the largest reading plus the rounding of the difference
/// (4 ulp of the position over Δt²): the sensor is the exact acceleration of the scheme, not a
/// noisy estimate.
#[test]
fn sensor_reading_is_the_second_difference_of_positions() {
    let m = model(include_str!("decks/tiny_tension.toml"));
    let s = &m.sensors[0];
    let (n, dir) = (s.node as usize, s.direction);
    let dt = m.time_step;
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    let along = |x: [f64; 3]| x[0] * dir[0] + x[1] * dir[1] + x[2] * dir[2];
    let (mut prev, mut now) = (along(state.x[n]), along(state.x[n]));
    let mut rows = Vec::new();
    for step in 0..400 {
        solver.step(&mut state, false, &mut Vec::new());
        let next = along(state.x[n]);
        if step > 0 {
            rows.push((
                solver.measures.sensor_acceleration[0],
                (next - 2.0 * now + prev) / (dt * dt),
            ));
        }
        (prev, now) = (now, next);
    }
    let largest = rows.iter().map(|r| r.0.abs()).fold(0.0, f64::max);
    let rounding = 4.0 * f64::EPSILON * 0.1 / (dt * dt);
    assert!(largest > 1.0, "the sensor saw nothing: {largest}");
    for (i, (a, fd)) in rows.iter().enumerate() {
        assert!(
            (a - fd).abs() <= 1e-6 * largest + rounding,
            "step {}: {a} vs {fd}",
            i + 1
        );
    }
}
