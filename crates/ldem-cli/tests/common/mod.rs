//! What the tests of the command line share: running the binary, scratch folders, the tiny
//! deck, and the check of a refusal.

#![allow(dead_code)] // each test file uses its own share of these

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `ldem` with `args` and waits for it.
pub fn ldem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ldem"))
        .args(args)
        .output()
        .expect("ldem runs")
}

/// A scratch folder of its own for the test `name`.
pub fn tmp(name: &str) -> ldem_scratch::Scratch {
    ldem_scratch::Scratch::new(&format!("cli-{name}"))
}

/// The tiny prism pulled apart that the library's run-folder tests use too.
pub const TINY: &str = include_str!("../../../ldem/tests/decks/tiny_tension.toml");

/// Writes `text` as `dir/deck.toml`.
pub fn write_deck(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("deck.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Fails with a non-zero exit and a message on stderr containing every `needle`, and no panic.
pub fn assert_refused(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted; stderr: {err}");
    assert_eq!(out.status.code(), Some(1), "{err}");
    for n in needles {
        assert!(err.contains(n), "message lacks `{n}`: {err}");
    }
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{err}"
    );
}

/// `ldem run DECK --out OUT --quiet` with `extra` arguments.
pub fn ldem_run(deck: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        deck.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    ldem(&args)
}

/// Succeeded (exit 0), or fails showing its standard error.
pub fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
