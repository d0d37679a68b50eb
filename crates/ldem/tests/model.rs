//! Building the model: regions that keep the lattice unperturbed (the paper's loading regions of
//! the Brazilian test) and scale the critical strain.

mod common;
use common::*;
use ldem::{Deck, Model};
use ldem_scratch::Edit;

/// Nodes inside an `unperturbed` region keep their ideal positions exactly; every other node
/// is perturbed as it would be without the region (same random draws); bars whose midpoint lies
/// in the region have their critical strain doubled, and only those.
#[test]
fn unperturbed_region_keeps_the_ideal_lattice() {
    let base = block([6, 6, 4], 0.01) + "mesh_perturbation_cv = 0.05\n";
    let region = "[[material.region]]\nbox = [[0.0, 0.0, 0.0], [0.03, 0.06, 0.04]]\ncritical_strain_factor = 2.0\nunperturbed = true\n";
    let solver = "[solver]\nduration = 1e-3\n";
    let plain = model(&format!("{base}{solver}"));
    let with = model(&format!("{base}{region}{solver}"));
    let mut inside = 0;
    for (n, p) in with.lattice.positions.iter().enumerate() {
        // node numbering is the same in both models (same lattice, same renumbering)
        assert_eq!(plain.lattice.positions[n], *p);
        if p[0] <= 0.03 + 1e-9 {
            assert_eq!(with.x0[n], *p, "node {n} in the region moved");
            inside += 1;
        } else {
            assert_eq!(
                with.x0[n], plain.x0[n],
                "node {n} outside the region changed"
            );
            assert_ne!(with.x0[n], *p);
        }
    }
    assert!(inside > 0);
    let mut doubled = 0;
    for b in 0..with.bars() {
        let [a, c] = with.bar_nodes[b];
        let mid_x =
            0.5 * (with.lattice.positions[a as usize][0] + with.lattice.positions[c as usize][0]);
        let ratio = with.critical_strain[b] / plain.critical_strain[b];
        if mid_x <= 0.03 + 1e-9 {
            assert!((ratio - 2.0).abs() < 1e-12, "bar {b}: {ratio}");
            doubled += 1;
        } else {
            assert!((ratio - 1.0).abs() < 1e-12, "bar {b}: {ratio}");
        }
    }
    assert!(doubled > 0);
}

/// The size bound of a disk (radius 75 mm, modules of 3.75 mm, 3 layers) cut from a block of
/// 1000 x 1000 x 3 modules is that of the disk, not of the block: at least the model's nodes
/// and bars, and at most 1.5 times its bars (it counts 14 bars a module and 3 a corner, which
/// the modules on the disk's rim do not all have; the block's bound would be 250 times the
/// disk's). The disk keeps π·r²/L² = 1 257 modules a layer, within 1 % of the 1 264 whose
/// centres fall inside it.
#[test]
fn the_size_bound_of_a_shape_is_that_of_the_shape_not_its_block() {
    let text = block([1000, 1000, 3], 3.75e-3).edited(
        "modules = [1000, 1000, 3]",
        "modules = [1000, 1000, 3]\nshape = { cylinder = { axis = \"z\", center = [0.075, 0.075], radius = 0.075 } }",
    ) + "[solver]\nduration = 1e-5\n";
    let deck = Deck::parse(&text, &[]).expect("deck");
    let [nodes, bars] = ldem::size_bound(&deck);
    let m = Model::build(&deck).expect("model");
    assert!(
        nodes >= m.nodes() as u128 && bars >= m.bars() as u128,
        "{nodes} {bars}"
    );
    assert!(
        (bars as f64) < 1.5 * m.bars() as f64,
        "{bars} against {} bars",
        m.bars()
    );
    let per_layer = std::f64::consts::PI * 0.075f64.powi(2) / 3.75e-3f64.powi(2);
    let modules = ldem::derived_model(&m).modules as f64;
    assert!(
        (modules / 3.0 / per_layer - 1.0).abs() < 0.01,
        "{modules} modules"
    );
}

/// `model.json`'s `random_field` describes the field as the deck asked for it, apart from the
/// regions that scale `ε_p`: with a field of one value (CV 0) and a region doubling `ε_p`, the
/// field's `G_f` is that value on every bar (mean as asked, CV 0 to rounding) although the
/// region's bars have four times it, and `random_field.regions` lists those bars — as many as
/// the bars whose `ε_p` is twice that of the same model without the region — with `G_f` 4×
/// the value. (Before, the region's bars were pooled in: a mean above and a CV beside the
/// deck's.)
#[test]
fn the_realised_field_is_the_fields_alone_and_each_region_is_apart() {
    let base = block([6, 6, 4], 0.01) + "fracture_energy_cv = 0.0\n";
    let region = "[[material.region]]\nbox = [[0.0, 0.0, 0.0], [0.03, 0.06, 0.04]]\ncritical_strain_factor = 2.0\n";
    let solver = "[solver]\nduration = 1e-3\n";
    let plain = model(&format!("{base}{solver}"));
    let with = model(&format!("{base}{region}{solver}"));
    let gf = with.deck.material.fracture_energy;
    let field = ldem::derived_model(&with).random_field;
    let g = field.fracture_energy_n_per_m;
    assert!((g.mean / gf - 1.0).abs() < 1e-12 && g.cv < 1e-12, "{g:?}");
    let doubled = (0..with.bars())
        .filter(|&b| (with.critical_strain[b] / plain.critical_strain[b] - 2.0).abs() < 1e-12)
        .count();
    assert_eq!(field.regions.len(), 1);
    let r = &field.regions[0];
    assert_eq!((r.region, r.bars), (0, doubled));
    assert!(doubled > 0);
    let scaled = r.fracture_energy_n_per_m;
    assert!(
        (scaled.mean / (4.0 * gf) - 1.0).abs() < 1e-12 && scaled.cv < 1e-12,
        "{scaled:?}"
    );
}
