//! A bounded fuzz of the deck (issue 13): random overrides of the keys of a small deck, with
//! values that are huge, tiny, negative, NaN, infinite, of the wrong type or wrongly nested, and
//! random empty node sets. Every deck is refused with a message or builds, never panics, and
//! each takes under a second (the build of the largest deck it makes).

use ldem::{Deck, Model};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::time::{Duration, Instant};

const TINY: &str = include_str!("decks/tiny_tension.toml");

const KEYS: [&str; 33] = [
    "lattice.module_length",
    "lattice.modules",
    "lattice.rotation_deg",
    "lattice.shape",
    "lattice.cut",
    "material.young_modulus",
    "material.poisson_ratio",
    "material.density",
    "material.fracture_energy",
    "material.fracture_energy_cv",
    "material.correlation_length",
    "material.correlation",
    "material.critical_strain",
    "material.mesh_perturbation_cv",
    "material.young_modulus_cv",
    "material.region",
    "solver.damping",
    "solver.duration",
    "solver.time_step",
    "solver.seed",
    "solver.plane_strain",
    "solver.failure_load_fraction",
    "solver.failure_boundary",
    "boundary.0.uz",
    "boundary.1.uz",
    "boundary.0.nodes",
    "sensor.0.at",
    "sensor.0.direction",
    "output.history_every",
    "output.snapshots",
    "output.sensors_every",
    "platen",
    "gauge",
];

const VALUES: [&str; 28] = [
    "0",
    "-1",
    "3",
    "0.5",
    "1e6",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-5",
    "18446744073709551615",
    "true",
    "\"x\"",
    "\"auto\"",
    "[]",
    "[1, 2]",
    "[0, 0, 0]",
    "[1e9, 1e9, 1e9]",
    "[[0.0, 0.0]]",
    "{}",
    "{ velocity = 1e300 }",
    "{ table = [] }",
    "{ box = [[0, 0, 0], [0, 0, 0]] }",
    "{ face = \"q\" }",
    "[{ box = [[-1, -1, -1], [1, 1, 1]] }]",
    "[{ name = \"p\", shape = { plane = { point = [0, 0, 0], normal = [0, 0, 0] } }, motion = \"fixed\" }]",
    "[{ name = \"g\", nodes = { nearest = [0, 0, 0] } }]",
];

/// 300 decks of one to three random overrides each (a fixed seed, so a failure reproduces):
/// none panics, none takes a second, every refusal has a message. (400 such decks through
/// `ldem check` found none either. The lattices of 2^32 modules a side that panicked before the
/// size check are in `health::models_that_cannot_run_are_refused`.)
#[test]
fn random_decks_are_refused_or_built_without_panic() {
    let mut rng = Pcg64::seed_from_u64(2026);
    let (mut built, mut refused) = (0, 0);
    for i in 0..300 {
        let n = rng.gen_range(1..=3);
        let sets: Vec<String> = (0..n)
            .map(|_| {
                let k = KEYS[rng.gen_range(0..KEYS.len())];
                let v = VALUES[rng.gen_range(0..VALUES.len())];
                format!("{k}={v}")
            })
            .collect();
        let start = Instant::now();
        let result = std::panic::catch_unwind(|| {
            Deck::parse(TINY, &sets).and_then(|d| Model::build(&d).map(|_| ()))
        });
        let took = start.elapsed();
        match result {
            Ok(Ok(())) => built += 1,
            Ok(Err(e)) => {
                assert!(
                    !e.to_string().is_empty(),
                    "deck {i} {sets:?}: an empty message"
                );
                refused += 1;
            }
            Err(_) => panic!("deck {i} {sets:?} panicked"),
        }
        assert!(
            took < Duration::from_secs(1),
            "deck {i} {sets:?} took {took:?}"
        );
    }
    println!("{built} decks built, {refused} refused");
    assert!(built > 0 && refused > 0);
}
