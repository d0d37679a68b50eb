//! A checkpoint read back from its file (`ldem run --resume`): the reader decodes the file as it
//! reads it, and every way a file can be wrong gets one message that names the file. That the
//! state read back is the state written is checked by the resume tests, bitwise
//! (`src/tests/ranks.rs`, and `a_killed_run_resumes_to_the_same_files` of the command line).

use crate::model::Model;
use crate::run::checkpoint::Checkpoint;
use crate::run::observers::Peaks;
use crate::run::options::RunOptions;
use crate::run::time_loop::run;
use ldem_format::files::CHECKPOINT_FILE as FILE;
use ldem_scratch::Scratch;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

const TINY: &str = include_str!("../../tests/decks/tiny_tension.toml");

/// The model of the tiny prism, with `sets` applied.
fn tiny(sets: &[&str]) -> Model {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Model::build(&crate::deck::Deck::parse(TINY, &sets).unwrap()).unwrap()
}

/// A run of `model` into `out` interrupted before its first step, which writes a checkpoint
/// of the state at rest and keeps it.
fn interrupted(model: &Model, out: &Path) {
    let options = RunOptions {
        threads: 1,
        interrupt: Some(Arc::new(AtomicBool::new(true))),
        ..Default::default()
    };
    let summary = run(model, out, &options, &mut |_| {}).expect("run");
    assert_eq!(summary.stopped_by, "interrupt");
}

/// The error of reading the checkpoint of `dir` for `model`, as text.
fn error_of(model: &Model, dir: &Path) -> String {
    let channels = Peaks::names(model).len();
    match Checkpoint::read(model, dir, channels) {
        Ok(_) => panic!("{} read as a checkpoint", dir.display()),
        Err(e) => e.to_string(),
    }
}

/// The checkpoint reads back; cut short by one byte, or with one byte more, it is "truncated or
/// damaged"; of a deck with another fracture energy, "of another deck or model"; eight bytes of
/// something else are "not a checkpoint"; and a folder without one says there is none. Each
/// message names `checkpoint.bin`.
#[test]
fn a_checkpoint_that_is_cut_short_lengthened_foreign_or_missing_is_refused_by_name() {
    let model = tiny(&["output.checkpoint_every=1e3"]);
    let scratch = Scratch::new("checkpoint-read");
    interrupted(&model, scratch.path());
    let path = scratch.path().join(FILE);
    let bytes = std::fs::read(&path).expect("the interrupted run keeps its checkpoint");
    let channels = Peaks::names(&model).len();
    let read = Checkpoint::read(&model, scratch.path(), channels).expect("it reads back");
    assert_eq!((read.state.step, read.generation), (0, 1));

    let cases: [(&str, Vec<u8>); 3] = [
        ("truncated or damaged", bytes[..bytes.len() - 1].to_vec()),
        ("truncated or damaged", [bytes.as_slice(), &[0]].concat()),
        ("not a checkpoint of this version", b"LDEMCKPX".to_vec()),
    ];
    for (what, content) in cases {
        std::fs::write(&path, &content).unwrap();
        let e = error_of(&model, scratch.path());
        assert!(
            e.contains(what) && e.contains(FILE),
            "{} bytes: {e}",
            content.len()
        );
    }
    std::fs::write(&path, &bytes).unwrap();
    let other = tiny(&["output.checkpoint_every=1e3", "material.fracture_energy=31"]);
    let e = error_of(&other, scratch.path());
    assert!(e.contains("of another deck or model"), "{e}");
    // it names the key that changed, and only that one (the checkpoint's cadence may change)
    assert!(e.contains("material.fracture_energy differ"), "{e}");
    let cadence = tiny(&["output.checkpoint_every=5e2", "material.fracture_energy=31"]);
    let e = error_of(&cadence, scratch.path());
    assert!(e.contains(": material.fracture_energy differ"), "{e}");
    std::fs::remove_file(&path).unwrap();
    let e = error_of(&model, scratch.path());
    assert!(e.contains("no checkpoint to resume from"), "{e}");
}

/// One flipped bit anywhere in `checkpoint.bin` — in its header's fingerprint, in the positions
/// of process 0's piece, in the wall time of the tallies after it — is refused naming the file
/// and the part whose CRC-32 does not match (before, a bit in the state resumed without a word
/// to other results); the file as written reads back. The offsets follow the layout of
/// `run/checkpoint.rs`: a header of 40 bytes and its 8-byte seal, the count of pieces, process
/// 0's node and bar ranges (32 bytes) and the length of its positions, then the positions; the
/// tallies end 8 bytes before the file, whose last 8 bytes are their seal. The header's deck
/// follows its 40 bytes (its length and text) before the seal.
#[test]
fn a_flipped_bit_in_any_part_of_the_checkpoint_is_refused_naming_the_part() {
    let model = tiny(&["output.checkpoint_every=1e3"]);
    let scratch = Scratch::new("checkpoint-bit");
    interrupted(&model, scratch.path());
    let path = scratch.path().join(FILE);
    let bytes = std::fs::read(&path).expect("the interrupted run keeps its checkpoint");
    let deck = 8 + u64::from_le_bytes(bytes[40..48].try_into().unwrap()) as usize;
    let positions = 40 + deck + 8 + 8 + 32 + 8;
    let cases = [
        (20, "its header"),
        (positions + 100, "process 0's piece of the state"),
        (bytes.len() - 12, "the run's tallies"),
    ];
    for (at, part) in cases {
        let mut flipped = bytes.clone();
        flipped[at] ^= 0x10;
        std::fs::write(&path, &flipped).unwrap();
        let e = error_of(&model, scratch.path());
        assert!(
            e.contains(FILE) && e.contains("damaged") && e.contains(part),
            "bit at byte {at}: {e}"
        );
    }
    std::fs::write(&path, &bytes).unwrap();
    let channels = Peaks::names(&model).len();
    assert!(Checkpoint::read(&model, scratch.path(), channels).is_ok());
}
