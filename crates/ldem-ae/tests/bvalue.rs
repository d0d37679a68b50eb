//! b-value estimators against SeismoStats' values, synthetic Gutenberg–Richter catalogues,
//! magnitude of completeness, Ib and sliding windows.

use ldem_ae::bvalue::{self, BMethod};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

const MAGS: [f64; 24] = [
    2.0, 2.5, 2.1, 2.2, 2.5, 2.2, 2.6, 2.3, 2.7, 2.2, 2.4, 2.0, 2.7, 2.2, 2.3, 2.1, 2.4, 2.6, 2.2,
    2.2, 2.7, 2.4, 2.2, 2.5,
];

#[test]
fn seismostats_reference_values() {
    // SeismoStats' values are printed to 16 digits; both codes evaluate the same closed forms
    // in f64, so they agree to rounding: 1e-12 relative.
    let t = bvalue::b_tinti_mulargia(&MAGS, 2.0, 0.1).unwrap();
    assert!(
        (t.b - 1.114920128810535).abs() < 1e-12 * 1.1,
        "Tinti {}",
        t.b
    );
    let u = bvalue::b_utsu(&MAGS, 2.0, 0.1).unwrap();
    assert!(
        (u.b - 1.1088369750721319).abs() < 1e-12 * 1.1,
        "Utsu {}",
        u.b
    );
    // Given to 6 significant digits: half a unit of the last digit, 5e-6.
    let a = bvalue::b_aki(&MAGS, 2.0).unwrap();
    assert!((a.b - 1.27111).abs() < 5e-6, "Aki {}", a.b);
    // Shi–Bolt σ of the Tinti–Mulargia estimate, given to 5 significant digits: 5e-6.
    assert!((t.sigma - 0.12767).abs() < 5e-6, "Shi-Bolt {}", t.sigma);
    assert_eq!(t.n, 24);
    // Tinti–Mulargia with Δm = 0 is Aki's estimator (same closed form): 1e-12.
    let t0 = bvalue::b_tinti_mulargia(&MAGS, 2.0, 0.0).unwrap();
    assert!((t0.b - a.b).abs() < 1e-12);
}

#[test]
fn magnitudes_below_mc_are_dropped() {
    // With m_c = 2.2, only the 18 magnitudes >= 2.15 are used; the 2.0s and 2.1s drop out.
    let u = bvalue::b_utsu(&MAGS, 2.2, 0.1).unwrap();
    assert_eq!(u.n, MAGS.iter().filter(|m| **m >= 2.15).count());
    assert_eq!(u.n, 20);
}

#[test]
fn mc_by_maximum_curvature() {
    // The most frequent bin of MAGS is 2.2 (8 of 24).
    let mc = bvalue::mc_max_curvature(&MAGS, 0.1, 0.0).unwrap();
    assert!((mc - 2.2).abs() < 1e-9);
    let mc = bvalue::mc_max_curvature(&MAGS, 0.1, 0.2).unwrap();
    assert!((mc - 2.4).abs() < 1e-9);
}

/// Continuous Gutenberg–Richter magnitudes above `mc`: `m = mc − ln(U)/(b·ln 10)`.
fn gr(n: usize, b: f64, mc: f64, rng: &mut Pcg64) -> Vec<f64> {
    let beta = b * std::f64::consts::LN_10;
    (0..n)
        .map(|_| {
            let u: f64 = 1.0 - rng.gen::<f64>(); // in (0, 1]
            mc - u.ln() / beta
        })
        .collect()
}

#[test]
fn synthetic_gutenberg_richter_catalogues() {
    // Each estimate must be within 3σ of the true b, σ being its own Shi–Bolt uncertainty
    // (≈ b/√n for these estimators). The ML estimators are asymptotically normal, so a correct
    // estimator lands outside 3σ with probability 0.3 %; the seeds are fixed, so the test is
    // deterministic, and a wrong formula (e.g. a missing Δm/2, which biases b by ~6 % at
    // Δm = 0.1, i.e. > 3σ for n = 5000) fails.
    let mut rng = Pcg64::seed_from_u64(20240601);
    for &b_true in &[0.8, 1.0, 1.5] {
        let n = 5000;
        let m = gr(n, b_true, 1.0, &mut rng);
        let a = bvalue::b_aki(&m, 1.0).unwrap();
        assert!(
            (a.b - b_true).abs() < 3.0 * a.sigma,
            "Aki b {} σ {} true {b_true}",
            a.b,
            a.sigma
        );
        // Binned at Δm = 0.1: generate above m_c − Δm/2 and round, which is the binned GR law.
        let dm = 0.1;
        let mb = bvalue::bin_magnitudes(&gr(n, b_true, 1.0 - dm / 2.0, &mut rng), dm).unwrap();
        for method in [BMethod::Utsu, BMethod::TintiMulargia] {
            let v = bvalue::estimate_b(&mb, 1.0, dm, method).unwrap();
            assert!(
                (v.b - b_true).abs() < 3.0 * v.sigma,
                "{method:?} b {} σ {} true {b_true}",
                v.b,
                v.sigma
            );
        }
        // Least squares on the cumulative distribution is noisier in its tail and its slope's
        // standard error understates that; 10 % of b is the usual accuracy for n = 5000 with
        // the sparse largest bins.
        let l = bvalue::b_least_squares(&mb, 1.0, dm).unwrap();
        assert!(
            (l.b - b_true).abs() < 0.1 * b_true,
            "LSQ b {} true {b_true}",
            l.b
        );
        // A biased estimator must fail: Aki on binned data with m_c at the bin centre ignores
        // Δm/2 and overestimates b by ≈ b·ln10·Δm/2 ≈ 11 % × b: far outside 3σ.
        let biased = bvalue::b_aki(&mb, 1.0).unwrap();
        assert!((biased.b - b_true).abs() > 3.0 * biased.sigma);
    }
}

#[test]
fn ib_value_of_a_gr_catalogue_is_on_the_b_scale() {
    // For continuous GR magnitudes above m_c = 0 (exponential, rate β = b·ln10, so μ = σ = 1/β)
    // N(w) = n·e^(−βw), and with α1 = 0.5, α2 = 1 (so that μ − α1σ stays above m_c):
    // Ib = log10(e)·β·(μ+σ − (μ−σ/2)) / (1.5σ) = b exactly in expectation.
    // Its noise is dominated by the upper count N(μ+σ) = n·e^(−2) ≈ 2700: the error of
    // log10 N is log10(e)/√N, i.e. an error of Ib of b/(1.5·√N) ≈ 0.015 b. Tolerance 3 ×
    // b/√N ≈ 0.07: 4.5 such standard errors, leaving room for the noise of μ and σ.
    let mut rng = Pcg64::seed_from_u64(7);
    let b = 1.2;
    let n = 20000;
    let m = gr(n, b, 0.0, &mut rng);
    let ib = bvalue::ib_value(&m, 0.5, 1.0).unwrap();
    let upper = n as f64 * (-2.0f64).exp();
    let tol = 3.0 * b / upper.sqrt();
    assert!((ib - b).abs() < tol, "Ib {ib} tol {tol}");
    assert!(bvalue::ib_value(&[1.0, 1.0], 1.0, 1.0).is_err());
}

#[test]
fn sliding_windows_follow_a_change_of_b() {
    // 500 hits with b = 1.5 then 500 with b = 0.7: windows of 100 moved by 50. Windows wholly
    // in the first half must give b within 3σ of 1.5 (σ ≈ 0.15), wholly in the second half
    // within 3σ of 0.7.
    let mut rng = Pcg64::seed_from_u64(99);
    let mut m = gr(500, 1.5, 0.0, &mut rng);
    m.extend(gr(500, 0.7, 0.0, &mut rng));
    let t: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-3).collect();
    let w = bvalue::b_value_windows(&t, &m, 100, 50, Some(0.0), 0.0, BMethod::Aki).unwrap();
    assert_eq!(w.len(), 19); // starts 0, 50, ..., 900
    for win in &w {
        let v = win.value;
        if win.window_end_time_s < 0.5 {
            assert!((v.b - 1.5).abs() < 3.0 * v.sigma, "early window b {}", v.b);
        } else if win.window_start_time_s >= 0.5 {
            assert!((v.b - 0.7).abs() < 3.0 * v.sigma, "late window b {}", v.b);
        }
    }
    // Bad parameters are errors, not panics.
    assert!(bvalue::b_value_windows(&t, &m, 1, 1, None, 0.1, BMethod::Aki).is_err());
    assert!(bvalue::b_value_windows(&t[..3], &m, 10, 1, None, 0.1, BMethod::Aki).is_err());
}

#[test]
fn undefined_estimates_are_errors() {
    assert!(bvalue::b_aki(&[], 1.0).is_err());
    assert!(bvalue::b_aki(&[1.0], 1.0).is_err());
    assert!(bvalue::b_aki(&[1.0, 1.0, 1.0], 1.0).is_err()); // mean == mc
    assert!(bvalue::b_utsu(&[1.0, f64::NAN], 1.0, 0.1).is_err());
    assert!(bvalue::mc_max_curvature(&[1.0], 0.0, 0.0).is_err());
    assert!(bvalue::b_least_squares(&[1.0, 1.0], 1.0, 0.1).is_err()); // one bin only
}

/// Identical magnitudes have no distribution: every estimator refuses them, where Aki's once
/// returned 8.69 ± 0 (log10(e) over the default binning offset).
#[test]
fn identical_magnitudes_have_no_b_value() {
    let m = vec![1.0; 50];
    for r in [
        bvalue::b_aki(&m, 0.95),
        bvalue::b_utsu(&m, 0.95, 0.1),
        bvalue::b_tinti_mulargia(&m, 0.95, 0.1),
        bvalue::b_least_squares(&m, 0.95, 0.1),
    ] {
        let e = r.expect_err("identical magnitudes");
        assert!(e.to_string().contains("equal"), "{e}");
    }
}
