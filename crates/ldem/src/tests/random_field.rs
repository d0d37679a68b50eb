//! The random fields over the bars of a real model (the `brazilian-disk` preset's lattice:
//! 40×40×5 modules of 3.75 mm cut to a disk, 90 229 bars): the realised marginal has the
//! requested mean and CV, one cell holds one value, cells two apart are independent, and the
//! model's per-bar `G_f` and `E` are the field's values (theory.md §5).

use crate::deck::Correlation;
use crate::deck::Deck;
use crate::geometry::lattice::Lattice;
use crate::geometry::random::{Stream, WeibullField};
use crate::model::Model;

const PRESET: &str = include_str!("../../../../examples/brazilian-disk.toml");

/// The preset's lattice, and its deck with `overrides`.
fn preset(overrides: &[&str]) -> (Deck, Lattice) {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let deck = Deck::parse(PRESET, &set).expect("the preset parses");
    let lattice = Lattice::build(&deck.lattice);
    (deck, lattice)
}

/// Mean and CV of all values.
fn mean_cv(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt() / mean)
}

/// Seeds pooled in [`marginal_has_the_requested_mean_and_cv`].
const SEEDS: u64 = 30;

/// Over the disk's bars, pooled over 30 seeds, G_f and E have the requested mean and CV within
/// 3 %, for CV 0.6 and 1.0, with `L_corr = 2L` (cells) and 0 (one value per bar), and for the
/// smooth field at 2L. The disk holds about 1 000 cells of 2L, so 30 seeds give about 30 000
/// independent values: the standard error of the sample CV is then at most
/// CV·sqrt((κ − 1)/(4n)) ≈ 0.85 % for CV 1 (an exponential, kurtosis κ = 9) and 0.5 % for 0.6,
/// so 3 % is 3.5 standard errors or more. (The trilinear field this replaced gave 0.318 for a
/// requested 0.6 here.)
#[test]
fn marginal_has_the_requested_mean_and_cv() {
    let (_, lattice) = preset(&[]);
    let origin = lattice.bounding_box()[0];
    for (correlation, lc) in [
        (Correlation::Cells, 7.5e-3),
        (Correlation::Cells, 0.0),
        (Correlation::Smooth, 7.5e-3),
    ] {
        for cv in [0.6, 1.0] {
            for (stream, mean) in [(Stream::FractureEnergy, 90.0), (Stream::YoungModulus, 30e9)] {
                let mut all = Vec::new();
                for seed in 1..=SEEDS {
                    let f = WeibullField::new(mean, cv, correlation, lc, origin, seed, stream);
                    all.extend(f.bar_values(&lattice));
                }
                let (m, c) = mean_cv(&all);
                let what = format!("{correlation:?} L_corr {lc} {stream:?} CV {cv}");
                println!("{what}: mean/asked {:.4}, CV {c:.4}", m / mean);
                assert!((m / mean - 1.0).abs() < 0.03, "{what}: mean {m}");
                assert!((c / cv - 1.0).abs() < 0.03, "{what}: CV {c}");
            }
        }
    }
}

/// Every bar of one cell of side 2L has the same value, for every seed (correlation 1 exactly);
/// the values of cells two apart along x, over every such pair of bars on the disk and 10
/// seeds, have a sample correlation below 4/√n (n the number of distinct cell pairs, so a
/// false alarm has probability 6e-5).
#[test]
fn one_value_per_cell_and_independent_cells_apart() {
    let (_, lattice) = preset(&[]);
    let origin = lattice.bounding_box()[0];
    let lc = 7.5e-3;
    let cell_of = |b: usize| -> [i64; 3] {
        let p = lattice.bar_midpoint(b);
        std::array::from_fn(|i| ((p[i] - origin[i]) / lc).floor() as i64)
    };
    let mut by_cell = std::collections::BTreeMap::new();
    for b in 0..lattice.bars.len() {
        by_cell.entry(cell_of(b)).or_insert_with(Vec::new).push(b);
    }
    let mut pairs = Vec::new();
    for seed in 1..=10 {
        let f = WeibullField::new(
            90.0,
            0.6,
            Correlation::Cells,
            lc,
            origin,
            seed,
            Stream::FractureEnergy,
        );
        let v = f.bar_values(&lattice);
        for (cell, bars) in &by_cell {
            assert!(
                bars.iter().all(|&b| v[b] == v[bars[0]]),
                "cell {cell:?}, seed {seed}"
            );
            if let Some(other) = by_cell.get(&[cell[0] + 2, cell[1], cell[2]]) {
                pairs.push((v[bars[0]], v[other[0]]));
            }
        }
    }
    let n = pairs.len() as f64;
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / n,
        pairs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let va: f64 = pairs.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let vb: f64 = pairs.iter().map(|p| (p.1 - mb).powi(2)).sum();
    let r = cov / (va * vb).sqrt();
    println!(
        "{} cells; two cells apart: r = {r:.4} over {n} pairs",
        by_cell.len()
    );
    assert!(by_cell.len() > 800, "{} cells", by_cell.len());
    assert!(r.abs() < 4.0 / n.sqrt(), "r = {r} over {n} pairs");
}

/// The model takes the field's values: with the regions removed, each bar's `G_f` and `E` are
/// the fields' values at its ideal midpoint (the fields evaluated here anew, from the deck's
/// keys, at the midpoint of the bar's ideal nodes), to rounding (1e-12: `G_f` is kept as
/// `ε_p = sqrt(G_f/(d_eq·E))`, Eq. 13, and given back as `d_eq·E·ε_p²`); its `E·A` is
/// `E_bar·A` of its type and area share, while `ℓ0` is the perturbed length (Eq. 17).
#[test]
fn model_takes_the_field_values() {
    let (mut deck, _) = preset(&["material.young_modulus_cv=0.3"]);
    deck.material.region.clear();
    let model = Model::build(&deck).expect("the preset builds");
    let m = &deck.material;
    let origin = model.lattice.bounding_box()[0];
    let field = |mean, cv, stream| {
        let (c, lc, seed) = (m.correlation, m.correlation_length, deck.solver.seed);
        WeibullField::new(mean, cv, c, lc, origin, seed, stream)
    };
    let g_f = field(
        m.fracture_energy,
        m.fracture_energy_cv,
        Stream::FractureEnergy,
    );
    let young = field(m.young_modulus, m.young_modulus_cv, Stream::YoungModulus);
    let mut perturbed = 0;
    for b in 0..model.bars() {
        let [i, j] = model.bar_nodes[b];
        let (pi, pj) = (
            model.lattice.positions[i as usize],
            model.lattice.positions[j as usize],
        );
        let mid: [f64; 3] = std::array::from_fn(|c| 0.5 * (pi[c] + pj[c]));
        // the bar index matters only to a field without correlation length
        let (gf, e) = (g_f.value(b, mid), young.value(b, mid));
        assert!(
            (model.bar_fracture_energy(b) / gf - 1.0).abs() < 1e-12,
            "bar {b}: G_f"
        );
        assert_eq!(model.bar_young_modulus(b), e, "bar {b}: E");
        let p = model.material.of(model.bar_type(b));
        let ea = e * p.area_m2 * model.lattice.area_factor(b);
        assert!((model.ea[b] / ea - 1.0).abs() < 1e-12, "bar {b}: EA");
        let (xi, xj) = (model.x0[i as usize], model.x0[j as usize]);
        let l: f64 = (0..3).map(|c| (xj[c] - xi[c]).powi(2)).sum::<f64>().sqrt();
        assert!((model.l0[b] / l - 1.0).abs() < 1e-12, "bar {b}: l0");
        perturbed += ((l / p.length_m - 1.0).abs() > 1e-3) as usize;
    }
    // CV_p = 7.5 %: almost every bar's length differs from the ideal by more than 0.1 %
    assert!(
        perturbed * 10 > model.bars() * 9,
        "{perturbed} perturbed bars"
    );
    let g: Vec<f64> = (0..model.bars())
        .map(|b| model.bar_fracture_energy(b))
        .collect();
    let (m, c) = mean_cv(&g);
    assert!(
        (m / 90.0 - 1.0).abs() < 0.1 && (c / 0.6 - 1.0).abs() < 0.1,
        "G_f {m} {c}"
    );
}
