//! Nothing lost, nothing mixed (issue 33): two runs cannot share a folder, a study's runs cannot
//! collide, damaged or foreign files are refused before anything is touched, and every input
//! that would be read without bound or silently replaced is refused naming what is wrong.

mod common;

use common::*;
use std::path::Path;

/// `ldem study FILE --check` on the study `text`, written beside the tiny deck.
fn check_study(dir: &Path, text: &str) -> std::process::Output {
    write_deck(dir, TINY);
    let study = dir.join("s.toml");
    std::fs::write(&study, text).unwrap();
    ldem(&["study", study.to_str().unwrap(), "--check"])
}

/// Cases that map to one folder — a value listed twice, a seed listed twice, two titles that
/// differ only in a character the folder name replaces — are refused when the file is read,
/// naming both cases (or the seed); before, `--check` passed and the second run overwrote the
/// first.
#[test]
fn a_study_whose_runs_share_a_folder_is_refused() {
    let dir = tmp("collide");
    let head = "deck = \"deck.toml\"\n";
    let twice = check_study(
        &dir,
        &format!("{head}[[vary]]\nkey = \"material.fracture_energy\"\nvalues = [80.0, 80.0]\n"),
    );
    assert_refused(
        &twice,
        &[
            "material.fracture_energy = 80.0",
            "one folder",
            "fracture_energy=80.0",
        ],
    );
    assert_refused(
        &check_study(&dir, &format!("{head}seeds = [1, 1]\n")),
        &["seeds lists 1 twice", "seed-1"],
    );
    let titles = check_study(
        &dir,
        &format!("{head}[[vary]]\nkey = \"title\"\nvalues = [\"a/b\", \"a_b\"]\n"),
    );
    assert_refused(
        &titles,
        &["title = \"a/b\"", "title = \"a_b\"", "title=a_b"],
    );
    // distinct values still pass
    let fine = check_study(
        &dir,
        &format!("{head}seeds = [1, 2]\n[[vary]]\nkey = \"title\"\nvalues = [\"a\", \"b\"]\n"),
    );
    assert!(
        fine.status.success(),
        "{}",
        String::from_utf8_lossy(&fine.stderr)
    );
}

/// `solver.seed` in a study's `set` or `[[vary]]` (where 1.5 was never validated) is refused
/// naming `seeds`, which would have replaced it without a word.
#[test]
fn a_study_that_sets_the_seed_is_refused_naming_seeds() {
    let dir = tmp("seedkey");
    let head = "deck = \"deck.toml\"\n";
    let set = check_study(&dir, &format!("{head}set = [\"solver.seed=5\"]\n"));
    assert_refused(&set, &["set gives solver.seed", "seeds = [...]"]);
    let vary = check_study(
        &dir,
        &format!("{head}[[vary]]\nkey = \"solver.seed\"\nvalues = [1.5, 2.0]\n"),
    );
    assert_refused(&vary, &["[[vary]] gives solver.seed", "seeds = [...]"]);
}

/// A deck or study file larger than 16 MiB (here an endless `/dev/zero`, and a file of 17 MiB
/// of comments) is refused naming the file, after reading at most 16 MiB of it.
#[test]
fn an_input_file_larger_than_16_mib_is_refused() {
    assert_refused(
        &ldem(&["check", "/dev/zero"]),
        &["/dev/zero", "larger than 16 MB"],
    );
    let dir = tmp("huge");
    let big = dir.join("big.toml");
    let line = "# a comment line of a deck, repeated until the file is larger than 16 MiB\n";
    std::fs::write(&big, line.repeat((17 << 20) / line.len())).unwrap();
    assert_refused(
        &ldem(&["study", big.to_str().unwrap(), "--check"]),
        &["big.toml", "larger than 16 MB"],
    );
}

/// `--resume` of a folder without a checkpoint says why and what to do: for a run that ended,
/// `ldem ae analyze` and `ldem report`; for one that stopped before its first checkpoint, the
/// deck key `output.checkpoint_every` (the message used to name an option that does not
/// exist).
#[test]
fn resume_without_a_checkpoint_says_what_to_do() {
    let dir = tmp("nockpt");
    let deck = write_deck(&dir, TINY);
    let out = dir.join("out");
    let done = ldem_run(&deck, &out, &["--no-report"]);
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let resume = ldem(&[
        "run",
        "--resume",
        out.to_str().unwrap(),
        "--quiet",
        "--no-report",
    ]);
    assert_refused(
        &resume,
        &["no checkpoint", "ldem ae analyze", "ldem report"],
    );
    // the folder of a run killed before its first checkpoint: summary.json's placeholder
    let path = out.join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    summary["completed"] = false.into();
    std::fs::write(&path, summary.to_string()).unwrap();
    let resume = ldem(&[
        "run",
        "--resume",
        out.to_str().unwrap(),
        "--quiet",
        "--no-report",
    ]);
    assert_refused(&resume, &["no checkpoint", "output.checkpoint_every"]);
    assert!(!String::from_utf8_lossy(&resume.stderr).contains("--checkpoint-every"));
}
