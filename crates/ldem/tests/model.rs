//! Building the model: regions that keep the lattice unperturbed (the paper's loading regions of
//! the Brazilian test) and scale the critical strain.

mod common;
use common::*;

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
