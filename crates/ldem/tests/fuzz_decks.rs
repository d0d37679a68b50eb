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

/// Pieces of study files: each key with values of the right and the wrong kind (a seed of 1.5,
/// one listed twice, `solver.seed` in `set`, a value listed twice in `[[vary]]`, a `with` list of
/// another length, a preset that does not exist).
const STUDY_LINES: [&str; 24] = [
    "title = \"fuzz\"",
    "title = 3",
    "deck = \"deck.toml\"",
    "deck = \"missing.toml\"",
    "preset = \"demo\"",
    "preset = \"nothing\"",
    "seeds = [1, 2]",
    "seeds = [1, 1]",
    "seeds = []",
    "seeds = [1.5]",
    "seeds = [-1]",
    "seeds = \"1\"",
    "set = [\"solver.duration=1e-5\"]",
    "set = [\"solver.seed=5\"]",
    "set = [\"material.young_modulus=nan\"]",
    "set = [\"nonsense\"]",
    "set = 1",
    "[[vary]]\nkey = \"material.fracture_energy\"\nvalues = [30.0, 60.0]",
    "[[vary]]\nkey = \"material.fracture_energy\"\nvalues = [80.0, 80.0]",
    "[[vary]]\nkey = \"solver.seed\"\nvalues = [1.5, 2.0]",
    "[[vary]]\nkey = \"title\"\nvalues = [\"a/b\", \"a_b\"]",
    "[[vary]]\nkey = \"material.density\"\nvalues = []",
    "[[vary]]\nkey = \"lattice.modules\"\nvalues = [[3, 3, 8], [4, 4, 8]]\nwith = { \"lattice.module_length\" = [0.01] }",
    "[[vary]]\nkey = \"preset\"\nvalues = [\"demo\", \"none\"]",
];

/// 200 study files of one to four random lines each beside the tiny deck (a fixed seed, so a
/// failure reproduces): each is refused with a message or loads, never panics, and none takes
/// a second to check (`Study::load` parses every run's deck).
#[test]
fn random_study_files_are_refused_or_loaded_without_panic() {
    let dir = ldem_scratch::Scratch::new("fuzz-study");
    std::fs::write(dir.join("deck.toml"), TINY).unwrap();
    let file = dir.join("study.toml");
    let mut rng = Pcg64::seed_from_u64(2027);
    let (mut loaded, mut refused) = (0, 0);
    for i in 0..200 {
        let n = rng.gen_range(1..=4);
        let mut lines: Vec<&str> = (0..n)
            .map(|_| STUDY_LINES[rng.gen_range(0..STUDY_LINES.len())])
            .collect();
        // top-level keys before the tables, as TOML wants them
        lines.sort_by_key(|l| l.starts_with("[[vary]]"));
        let text = lines.join("\n") + "\n";
        std::fs::write(&file, &text).unwrap();
        let start = Instant::now();
        let result = std::panic::catch_unwind(|| ldem::Study::load(&file).map(|s| s.jobs.len()));
        let took = start.elapsed();
        match result {
            Ok(Ok(_)) => loaded += 1,
            Ok(Err(e)) => {
                assert!(
                    !e.to_string().is_empty(),
                    "study {i}:\n{text}\nan empty message"
                );
                refused += 1;
            }
            Err(_) => panic!("study {i} panicked:\n{text}"),
        }
        assert!(
            took < Duration::from_secs(1),
            "study {i} took {took:?}:\n{text}"
        );
    }
    println!("{loaded} study files loaded, {refused} refused");
    assert!(loaded > 0 && refused > 0);
}
