//! Elastic behaviour of the lattice against elasticity theory (issue 2, tests 1–4 and 8).

mod common;
use common::*;
use ldem::material::{delta_phi, MaterialParams};
use ldem::{Deck, Model, ModelError};
use ldem::{Solver, State};
use ldem_scratch::Edit;

fn block_deck(n: [usize; 3], l: f64, extra: &str) -> String {
    block(n, l) + extra
}

/// Test 1: the elastic tensor `C_ijkl = (1/L³) Σ E·A·L_b·n_i n_j n_k n_l` over one module's
/// share of bars (the 20 bars of a lone module, whose 12 edges carry ¼ of the area each, plus
/// the 3 centre–centre bars a module owns in the bulk) equals the isotropic tensor at ν = 0.25
/// to 1e-12 relative, and the closed form of theory.md §2 at ν = 0.2 and 0.3.
#[test]
fn elastic_tensor_of_the_lattice() {
    for nu in [0.25, 0.2, 0.3] {
        let e = 30e9;
        let l = 0.01;
        let text = block_deck([1, 1, 1], l, "")
            .edited("poisson_ratio = 0.25", &format!("poisson_ratio = {nu}"))
            + "[solver]\nduration = 1e-5\n";
        let m = model(&text);
        let mut c = [[[[0.0f64; 3]; 3]; 3]; 3];
        let mut add = |ea: f64, len: f64, n: [f64; 3]| {
            for i in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        for q in 0..3 {
                            c[i][j][k][q] += ea * len * n[i] * n[j] * n[k] * n[q] / l.powi(3);
                        }
                    }
                }
            }
        };
        for (b, &[a, bb]) in m.bar_nodes.iter().enumerate() {
            let (pa, pb) = (m.x0[a as usize], m.x0[bb as usize]);
            let len = m.l0[b];
            let n = [
                (pb[0] - pa[0]) / len,
                (pb[1] - pa[1]) / len,
                (pb[2] - pa[2]) / len,
            ];
            add(m.ea[b], len, n);
        }
        let p = MaterialParams::new(l, e, nu, 90.0, 0.3);
        for axis in 0..3 {
            let mut n = [0.0; 3];
            n[axis] = 1.0;
            add(p.normal.ea_n, l, n);
        }
        let (delta, phi) = delta_phi(nu);
        let c11 = 2.0 * phi * e + 8.0 * delta * phi * e / 9.0;
        let c12 = 8.0 * delta * phi * e / 9.0;
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(
            rel(c[0][0][0][0], c11) < 1e-12,
            "nu {nu}: C11 {} vs {c11}",
            c[0][0][0][0]
        );
        assert!(rel(c[2][2][2][2], c11) < 1e-12);
        assert!(rel(c[0][0][1][1], c12) < 1e-12, "C12");
        assert!(rel(c[0][1][0][1], c12) < 1e-12, "C44 = C12");
        assert!(
            c[0][0][0][1].abs() < 1e-12 * c11,
            "no coupling of normal and shear"
        );
        if nu == 0.25 {
            // isotropic: λ = Eν/((1+ν)(1−2ν)), μ = E/(2(1+ν))
            let lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
            let mu = e / (2.0 * (1.0 + nu));
            assert!(rel(c[0][0][0][0], lam + 2.0 * mu) < 1e-12);
            assert!(rel(c[0][0][1][1], lam) < 1e-12);
            assert!(rel(c[0][1][0][1], mu) < 1e-12);
            assert!(rel(c11, 1.2 * e) < 1e-12);
        }
    }
}

/// Test 2: slow uniaxial compression of an 8×8×24 prism with free lateral faces, heavily damped
/// so that it is quasi-static; both ends slide freely (only u_z prescribed), so the stress is
/// uniaxial everywhere and nothing excites the rigid-body modes of the symmetric model. The effective Young's modulus, from the reaction at the loaded end
/// and the strain between two layers a quarter of the height from each end, is within 3 % of E,
/// and Poisson's ratio, from the outermost planes of centre nodes at mid-height, within 0.02 of
/// 0.25. The remaining deviation is the surface layer of the lattice and falls as 1/n with the
/// modules across: measured E −2.2 %, ν 0.224 on 4×4 and E −1.1 %, ν 0.239 on 8×8 (between the
/// faces themselves ν reads 0.262, the soft half-layer at each face).
#[test]
fn uniaxial_compression_gives_e_and_nu() {
    let l = 0.01;
    let (nx, nz) = (8usize, 24usize);
    let h = nz as f64 * l;
    let strain = -1e-4;
    let text = block_deck([nx, nx, nz], l, "")
        + &format!(
            r#"
[solver]
damping = 4e4
duration = 12e-3
time_step = "auto"
{}"#,
            pulled_along_z(&format!(
                "{{ table = [[0.0, 0.0], [5e-3, {}], [1.0, {}]] }}",
                strain * h,
                strain * h
            ))
        );
    let m = model(&text);
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    let steps = m.steps as usize;
    run_steps(&mut solver, &mut state, steps - 1);
    let mut ev = Vec::new();
    solver.step(&mut state, true, &mut ev);
    let top = m.boundaries.iter().position(|b| b.name == "top").unwrap();
    let force = solver.measures.boundary_force[top][2];
    let area = (nx as f64 * l).powi(2);
    let stress = force / area; // negative: the support pushes down on the body
    let (z1, z2) = (6.0 * l, 18.0 * l);
    let u1 = layer_mean_displacement(&m, &state, 2, z1, 2);
    let u2 = layer_mean_displacement(&m, &state, 2, z2, 2);
    let eps_z = (u2 - u1) / (z2 - z1);
    let e_eff = stress / eps_z;
    // Lateral strain between the outermost planes of centre nodes (x = ½L and x = 3.5L) at
    // mid-height: the half-layer next to a free face is softer along its normal (theory.md §2),
    // so the faces themselves are not "away from" that effect.
    let (xa, xb) = (0.5 * l, (nx as f64 - 0.5) * l);
    let ux_minus = 0.5
        * (layer_mean_x_at(&m, &state, xa, 11.5 * l) + layer_mean_x_at(&m, &state, xa, 12.5 * l));
    let ux_plus = 0.5
        * (layer_mean_x_at(&m, &state, xb, 11.5 * l) + layer_mean_x_at(&m, &state, xb, 12.5 * l));
    let eps_x = (ux_plus - ux_minus) / (xb - xa);
    let nu = -eps_x / eps_z;
    let w = nx as f64 * l;
    let nu_faces = -(layer_mean_x_at(&m, &state, w, 12.0 * l)
        - layer_mean_x_at(&m, &state, 0.0, 12.0 * l))
        / w
        / eps_z;
    println!("nu between the faces {nu_faces:.4}");
    println!("E_eff = {e_eff:.4e} (E = 3e10), nu = {nu:.4}, eps_z = {eps_z:.3e}");
    assert!((e_eff / 30e9 - 1.0).abs() < 0.03, "E_eff {e_eff}");
    assert!((nu - 0.25).abs() < 0.02, "nu {nu}");
    assert!(state.bar_counts() == (0, 0), "compression must not damage");
}

fn layer_mean_x_at(m: &Model, s: &State, x: f64, z: f64) -> f64 {
    let mut sum = 0.0;
    let mut n = 0;
    for (i, p) in m.lattice.positions.iter().enumerate() {
        if (p[0] - x).abs() < 1e-9 && (p[2] - z).abs() < 1e-9 {
            sum += s.displacement(m, i)[0];
            n += 1;
        }
    }
    sum / n as f64
}

/// Test 3: a pulse in a 3×3×80 column whose lateral faces cannot move normal to themselves
/// (uniaxial strain) travels at `sqrt(C11/ρ) = sqrt(1.2·E/ρ)` within 3 %. The front is a smooth
/// ramp over 20 L/c, long enough that lattice dispersion is negligible; its half-amplitude
/// crossing is timed at two layers 40 modules apart, with linear interpolation between steps.
#[test]
fn pulse_travels_at_the_p_wave_speed() {
    let l = 0.01;
    let nz = 80;
    let (e, rho): (f64, f64) = (30e9, 2400.0);
    let c = (1.2 * e / rho).sqrt();
    let rise = 20.0 * l / c;
    let amp = 1e-6;
    let text = block_deck([3, 3, nz], l, "")
        + &format!(
            r#"
[solver]
duration = {}
[[boundary]]
name = "xm"
nodes = {{ face = "x-" }}
ux = "fixed"
[[boundary]]
name = "xp"
nodes = {{ face = "x+" }}
ux = "fixed"
[[boundary]]
name = "ym"
nodes = {{ box = [[0.0, 0.0, 0.0], [0.03, 0.0, 0.8]] }}
uy = "fixed"
[[boundary]]
name = "yp"
nodes = {{ box = [[0.0, 0.03, 0.0], [0.03, 0.03, 0.8]] }}
uy = "fixed"
[[boundary]]
name = "bottom"
nodes = {{ box = [[0.001, 0.001, 0.0], [0.029, 0.029, 0.0]] }}
uz = {{ table = [[0.0, 0.0], [{rise}, {amp}], [1.0, {amp}]] }}
"#,
            95.0 * l / c
        );
    // The bottom's edge nodes lie on the lateral faces and are driven like the others through
    // the uniaxial-strain symmetry; the box above takes the interior bottom nodes only.
    let m = model(&text);
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    let (z1, z2) = (20.0 * l, 60.0 * l);
    let mut t_cross = [None::<f64>; 2];
    let mut prev = [0.0; 2];
    let mut ev = Vec::new();
    for _ in 0..m.steps {
        solver.step(&mut state, false, &mut ev);
        let t = state.time;
        for (k, z) in [z1, z2].into_iter().enumerate() {
            let u = layer_mean_displacement(&m, &state, 2, z, 2);
            if t_cross[k].is_none() && u >= 0.5 * amp {
                let f = (0.5 * amp - prev[k]) / (u - prev[k]);
                t_cross[k] = Some(t - m.time_step * (1.0 - f));
            }
            prev[k] = u;
        }
    }
    let speed = (z2 - z1) / (t_cross[1].unwrap() - t_cross[0].unwrap());
    println!("pulse speed {speed:.1} m/s, sqrt(1.2E/rho) = {c:.1} m/s");
    assert!((speed / c - 1.0).abs() < 0.03, "speed {speed} vs {c}");
}

/// Test 4: undamped free vibration keeps K + U within 0.1 % over 10 000 steps at the automatic
/// step, and a step 20 % above the stability bound is refused with a message giving the limit.
#[test]
fn undamped_vibration_conserves_energy_and_unstable_step_is_refused() {
    let l = 0.01;
    let text = block_deck([6, 6, 6], l, "") + "[solver]\nduration = 1.0\n";
    let m = model(&text);
    assert!(
        m.stable_time_step >= m.gershgorin_time_step,
        "power estimate below Gershgorin"
    );
    let c_p = (30e9f64 / 2400.0).sqrt();
    println!(
        "stable step {:.4} L/c_p, Gershgorin {:.4} L/c_p",
        m.stable_time_step * c_p / l,
        m.gershgorin_time_step * c_p / l
    );
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    // a smooth bending-like velocity field, and a small random part to excite high modes too
    for (i, p) in m.x0.iter().enumerate() {
        let s = (std::f64::consts::PI * p[2] / 0.06).sin();
        state.v[i] = [0.01 * s, 0.0, 0.002 * (p[0] / 0.06 - 0.5)];
        if i % 7 == 0 {
            state.v[i][1] += 1e-4;
        }
    }
    let mut ev = Vec::new();
    let mut energies = Vec::new();
    for s in 0..10_000 {
        let measure = s % 500 == 0 || s == 9_999;
        solver.step(&mut state, measure, &mut ev);
        if measure {
            let e = solver.measures.energies;
            energies.push(e.kinetic + e.elastic);
        }
    }
    let e0 = energies[0];
    let worst = energies
        .iter()
        .map(|e| (e / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    println!("worst relative drift of K + U over 10 000 steps: {worst:.2e}");
    assert!(worst < 1e-3, "energy drift {worst}");
    assert!(ev.is_empty());
    // 20 % above the bound is refused
    let deck = Deck::parse(
        &(block_deck([6, 6, 6], l, "")
            + &format!(
                "[solver]\nduration = 1.0\ntime_step = {}\n",
                1.2 * m.stable_time_step
            )),
        &[],
    )
    .unwrap();
    match Model::build(&deck) {
        Err(ModelError::Unstable(msg)) => assert!(msg.contains("stability limit"), "{msg}"),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("a step 20 % above the limit was accepted"),
    }
}

/// Test 8: the total mass is `ρ·(modules)·L³` for a block and a disk (to rounding, 1e-12).
#[test]
fn total_mass() {
    let l = 0.01;
    let text = block_deck([7, 5, 3], l, "") + "[solver]\nduration = 1e-3\n";
    let m = model(&text);
    let total: f64 = m.mass.iter().sum();
    assert!((total / (2400.0 * 105.0 * l.powi(3)) - 1.0).abs() < 1e-12);
    let text = block_deck([10, 10, 2], l, "").edited(
        "[material]",
        "shape = { cylinder = { axis = \"z\", center = [0.05, 0.05], radius = 0.05 } }\n[material]",
    ) + "[solver]\nduration = 1e-3\n";
    let m = model(&text);
    let total: f64 = m.mass.iter().sum();
    let modules = m.lattice.modules as f64;
    assert!(modules < 200.0);
    assert!((total / (2400.0 * modules * l.powi(3)) - 1.0).abs() < 1e-12);
}

/// The stability bound is tight: with random initial velocities (every mode excited) an
/// undamped block stays bounded for 20 000 steps at the reported bound, and blows up at 1.15×
/// the bound (the bound carries a 5 % margin on ω², 2.5 % on the step, so 15 % is past the
/// true limit; if the estimate were far too low the first run would still pass but the second
/// would not blow up). The same on a perturbed lattice (CV_p 7.5 %) with a random E of CV 1,
/// one value per bar: an exponential E puts a few bars at several times the mean stiffness,
/// whose local modes set the limit, and the power iteration must converge to them.
#[test]
fn stability_bound_is_tight() {
    let l = 0.01;
    let plain = block_deck([5, 4, 3], l, "") + "[solver]\nduration = 1.0\n";
    let random = block_deck(
        [5, 4, 3],
        l,
        "young_modulus_cv = 1.0\nmesh_perturbation_cv = 0.075\n",
    ) + "[solver]\nduration = 1.0\n";
    for base in [plain, random] {
        check_stability_bound(&base);
    }
}

/// Energy growth at the model's stable step and 15 % above it (see [`stability_bound_is_tight`]).
fn check_stability_bound(base: &str) {
    let m = model(base);
    let bound = m.stable_time_step;
    println!(
        "bound {bound:.4e} s after {} power iterations (Gershgorin {:.4e} s)",
        m.power_iterations, m.gershgorin_time_step
    );
    assert!(
        m.power_iterations < ldem::POWER_MAX_ITERATIONS,
        "not converged"
    );
    let energy_growth = |dt: f64| {
        let mut m = model(base);
        m.time_step = dt; // bypass the refusal to probe beyond the bound
        let mut solver = Solver::new(&m);
        let mut state = State::new(&m);
        let mut r = 12345u64;
        for v in state.v.iter_mut() {
            for c in v.iter_mut() {
                r = r
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *c = ((r >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 1e-3;
            }
        }
        let mut ev = Vec::new();
        solver.step(&mut state, true, &mut ev);
        let e0 = solver.measures.energies.kinetic + solver.measures.energies.elastic;
        let mut worst: f64 = 1.0;
        for s in 0..20_000 {
            solver.step(&mut state, s % 100 == 0, &mut ev);
            if s % 100 == 0 {
                let e = solver.measures.energies.kinetic + solver.measures.energies.elastic;
                worst = worst.max((e / e0).abs());
                if !e.is_finite() || worst > 1e6 {
                    break;
                }
            }
        }
        worst
    };
    let at_bound = energy_growth(bound);
    let above = energy_growth(1.15 * bound);
    println!("energy growth at the bound {at_bound:.3e}, at 1.15x {above:.3e}");
    assert!(
        at_bound < 10.0,
        "unstable at the reported bound: {at_bound}"
    );
    assert!(above > 1e3, "still stable 15 % above the bound: {above}");
}
