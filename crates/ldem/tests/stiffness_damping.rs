//! Stiffness-proportional damping `solver.stiffness_damping` (theory.md §3): the decay of a
//! single mode against `½(D_f + β·ω²)`, the energy balance with it, and its stability limit.

mod common;
use common::*;
use ldem::{run, RunOptions};
use ldem::{Deck, Model, ModelError};
use ldem::{Solver, State};
use ldem_scratch::Edit;

const TENSION: &str = include_str!("decks/tiny_tension.toml");

/// `y = K·x` for the lattice's linear stiffness `K = Σ (EA/ℓ0)·n nᵀ` over its bars, written
/// here from the bar data alone (an independent assembly, not the solver's sweep).
fn stiffness_product(m: &Model, x: &[[f64; 3]], y: &mut [[f64; 3]]) {
    y.iter_mut().for_each(|v| *v = [0.0; 3]);
    for (b, &[a, c]) in m.bar_nodes.iter().enumerate() {
        let (a, c) = (a as usize, c as usize);
        let n: [f64; 3] = std::array::from_fn(|i| (m.x0[c][i] - m.x0[a][i]) / m.l0[b]);
        let k = m.ea[b] / m.l0[b];
        let stretch: f64 = (0..3).map(|i| n[i] * (x[c][i] - x[a][i])).sum();
        for i in 0..3 {
            y[a][i] -= k * stretch * n[i];
            y[c][i] += k * stretch * n[i];
        }
    }
}

/// The highest mode of `M⁻¹K` by 6 000 power iterations on `M^{-½} K M^{-½}`: its shape (mass
/// normalised, `φᵀMφ = 1`) and circular frequency `ω` from its Rayleigh quotient.
fn top_mode(m: &Model) -> (Vec<[f64; 3]>, f64) {
    let n = m.x0.len();
    let s: Vec<f64> = m.mass.iter().map(|&w| 1.0 / w.sqrt()).collect();
    let mut psi: Vec<[f64; 3]> = (0..n)
        .map(|i| std::array::from_fn(|c| ((i * 3 + c) as f64 * 0.754_877).sin()))
        .collect();
    let (mut x, mut y) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    let mut lambda = 0.0;
    for _ in 0..6000 {
        (0..n).for_each(|i| x[i] = psi[i].map(|v| v * s[i]));
        stiffness_product(m, &x, &mut y);
        let z: Vec<[f64; 3]> = (0..n).map(|i| y[i].map(|v| v * s[i])).collect();
        let dot = |a: &[[f64; 3]], b: &[[f64; 3]]| -> f64 {
            a.iter()
                .zip(b)
                .map(|(p, q)| (0..3).map(|c| p[c] * q[c]).sum::<f64>())
                .sum()
        };
        lambda = dot(&psi, &z) / dot(&psi, &psi);
        let norm = dot(&z, &z).sqrt();
        psi = z.iter().map(|v| v.map(|e| e / norm)).collect();
    }
    let phi = (0..n).map(|i| psi[i].map(|v| v * s[i])).collect();
    (phi, lambda.sqrt())
}

/// Test 2a. A free 3×3×3 block started in its highest mode (amplitude 1e-9 L, at rest) with
/// `D_f = 0.02·ω` and `β = 0.1/ω`, at a twentieth of the stable step: its modal coordinate
/// `q = φᵀM(x − x0)` follows the two-step recurrence `q_{n+1} = p1·q_n + p2·q_{n−1}` of a
/// damped mode, and `−p2`, the square of the decay per step, is `(1 − c − a)/(1 + c)` with
/// `c = D_f·Δt/2`, `a = β·ω²·Δt` — the scheme's own — to 1e-7 (the mode of 6 000 power
/// iterations is pure to about 1e-8), and the decay rate `−ln(−p2)/(2Δt)` is the continuous
/// `½(D_f + β·ω²)` within 2 % (the scheme's own departure, `≈ a/4`, is 0.5 % at this step and
/// 1.9 % at a fifth of the stable step).
#[test]
fn a_mode_decays_at_half_df_plus_beta_omega_squared() {
    let probe = model(&(block([3, 3, 3], 0.01) + "[solver]\nduration = 1.0\n"));
    let (phi, omega) = top_mode(&probe);
    let (df, beta) = (0.02 * omega, 0.1 / omega);
    let text = |dt: f64| {
        block([3, 3, 3], 0.01)
            + &format!(
                "[solver]\nduration = 1.0\ndamping = {df}\nstiffness_damping = {beta}\ntime_step = {dt}\n"
            )
    };
    let bound = model(&text(1e-9)).stable_time_step;
    let m = model(&text(0.05 * bound));
    let dt = m.time_step;
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    let amp = 1e-9 * 0.01;
    for (i, p) in phi.iter().enumerate() {
        state.x[i] = std::array::from_fn(|c| m.x0[i][c] + amp * p[c]);
    }
    let modal = |s: &State| -> f64 {
        (0..m.x0.len())
            .map(|i| {
                (0..3)
                    .map(|c| m.mass[i] * phi[i][c] * (s.x[i][c] - m.x0[i][c]))
                    .sum::<f64>()
            })
            .sum()
    };
    let mut q = vec![modal(&state)];
    for _ in 0..800 {
        solver.step(&mut state, false, &mut Vec::new());
        q.push(modal(&state));
    }
    // least squares for (p1, p2) over the 2×2 normal equations
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for w in q.windows(3) {
        let (q0, q1, q2) = (w[0], w[1], w[2]);
        s11 += q1 * q1;
        s12 += q1 * q0;
        s22 += q0 * q0;
        r1 += q2 * q1;
        r2 += q2 * q0;
    }
    let det = s11 * s22 - s12 * s12;
    let p2 = (s11 * r2 - s12 * r1) / det;
    let (c, a) = (0.5 * df * dt, beta * omega * omega * dt);
    let scheme = (1.0 - c - a) / (1.0 + c);
    let rate = -(-p2).ln() / (2.0 * dt);
    let theory = 0.5 * (df + beta * omega * omega);
    println!(
        "ω = {omega:.4e} 1/s, ω·Δt = {:.3}, −p2 = {:.10} (scheme {scheme:.10}), decay {rate:.5e} \
         1/s against ½(D_f + βω²) = {theory:.5e} 1/s",
        omega * dt,
        -p2
    );
    assert!((-p2 / scheme - 1.0).abs() < 1e-7, "{} vs {scheme}", -p2);
    assert!((rate / theory - 1.0).abs() < 0.02, "{rate} vs {theory}");
}

/// Test 2b. The tiny prism pulled to fracture with `β = 2e-7 s` (ξ = 0.1 at its highest mode,
/// about 1e6 1/s) on top of its `D_f`: the energy balance closes below 1 %, and the damping
/// dissipates more than without β.
#[test]
fn the_balance_closes_with_stiffness_damping() {
    let dir = tempfile_dir("beta-balance");
    let mut dissipated = Vec::new();
    for beta in ["0.0", "2e-7"] {
        let set = [format!("solver.stiffness_damping={beta}")];
        let m = Model::build(&Deck::parse(TENSION, &set).unwrap()).unwrap();
        let out = dir.join(beta);
        let s = run(&m, &out, &RunOptions::default(), &mut |_| {}).expect("run");
        println!(
            "β = {beta} s: balance error {:.3e}, damping {:.4e} J, broken {}",
            s.energy.balance_error, s.energy.damping_j, s.bars_broken
        );
        assert!(s.energy.balance_error < 0.01, "{}", s.energy.balance_error);
        assert!(s.bars_broken > 0);
        dissipated.push(s.energy.damping_j);
    }
    assert!(dissipated[1] > dissipated[0], "{dissipated:?}");
}

fn tempfile_dir(name: &str) -> ldem_scratch::Scratch {
    ldem_scratch::Scratch::new(name)
}

/// Test 2c. With `β` the stable step is `(2/ω)(√(1+ξ²) − ξ)`, `ξ = β·ω/2` (the limit of the
/// recurrence of test 2a: `|det| ≤ 1` and `Ω² + 4ξΩ ≤ 4`): at `ξ = 0.5` on the highest mode the
/// model's limit is that formula on its undamped estimate (to rounding), a step 10 % above it
/// is refused, and at the limit, with every mode excited by random velocities, the energy
/// stays bounded for 20 000 steps. (The limit is a safe one: this block stayed bounded up to
/// 1.3 times it and grew at 1.6 times; docs/theory.md §3.)
#[test]
fn the_stable_step_with_stiffness_damping() {
    let base = block([5, 4, 3], 0.01) + "[solver]\nduration = 1.0\n";
    let undamped = model(&base).stable_time_step;
    let omega = 2.0 / undamped;
    let beta = 1.0 / omega; // ξ = 0.5
    let with_beta = base.edited(
        "duration = 1.0\n",
        &format!("duration = 1.0\nstiffness_damping = {beta}\n"),
    );
    let m = model(&with_beta);
    let expected = undamped * ((1.0f64 + 0.25).sqrt() - 0.5);
    assert!((m.stable_time_step / expected - 1.0).abs() < 1e-12);
    let refused = with_beta.edited(
        "duration = 1.0\n",
        &format!("duration = 1.0\ntime_step = {}\n", 1.1 * m.stable_time_step),
    );
    match Model::build(&Deck::parse(&refused, &[]).unwrap()) {
        Err(ModelError::Unstable(msg)) => assert!(msg.contains("stability limit"), "{msg}"),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("a step 10 % above the limit was accepted"),
    }
    let growth = |dt: f64| {
        let mut m = model(&with_beta);
        m.time_step = dt;
        let mut solver = Solver::new(&m);
        let mut state = State::new(&m);
        let mut r = 987654321u64;
        for v in state.v.iter_mut().flat_map(|v| v.iter_mut()) {
            r = r
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v = ((r >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 1e-3;
        }
        let mut ev = Vec::new();
        let mut worst: f64 = 0.0;
        for s in 0..20_000 {
            solver.step(&mut state, s % 100 == 0, &mut ev);
            if s % 100 == 0 {
                let e = solver.measures.energies.kinetic + solver.measures.energies.elastic;
                worst = worst.max(e);
                if !e.is_finite() || worst > 1e3 {
                    break;
                }
            }
        }
        worst
    };
    for f in [1.0, 1.15, 1.3, 1.6, 2.0, 2.5] {
        println!("{f}: {:.3e}", growth(f * m.stable_time_step));
    }
    let at = growth(m.stable_time_step);
    println!("largest K + U: {at:.3e} J at the limit");
    assert!(at < 1e-6, "unstable at the limit: {at}");
}
