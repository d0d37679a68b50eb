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
    assert_ok(&fine);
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
    assert_ok(&done);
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

/// The tiny prism made long enough (12 x 12 x 24 modules, about half a second) that two runs
/// started together overlap.
fn slow_deck(dir: &Path) -> std::path::PathBuf {
    let text = TINY.replace("modules = [3, 3, 8]", "modules = [12, 12, 24]");
    assert_ne!(text, TINY);
    write_deck(dir, &text)
}

/// `ldem run DECK --out OUT --quiet --no-report`, started and not waited for.
fn spawn_run(deck: &Path, out: &Path) -> std::process::Child {
    std::process::Command::new(env!("CARGO_BIN_EXE_ldem"))
        .args([
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--quiet", "--no-report"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("ldem starts")
}

/// Two `ldem run` into one `--out` at once: exactly one owns the folder (its lock,
/// `.ldem.lock`), the other exits non-zero naming the owner's pid, and the owner's folder is
/// byte for byte that of a run alone (before, both exited 0 with their rows interleaved). The
/// lock is gone when the run ends.
#[test]
fn two_runs_into_one_folder_at_once_one_owns_it() {
    let dir = tmp("twoatonce");
    let deck = slow_deck(dir.path());
    let alone = dir.join("alone");
    let solo = ldem_run(&deck, &alone, &["--no-report"]);
    assert_ok(&solo);
    let out = dir.join("shared");
    let (a, b) = (spawn_run(&deck, &out), spawn_run(&deck, &out));
    let pids = [a.id(), b.id()];
    let outs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
    let won: Vec<usize> = (0..2).filter(|&i| outs[i].status.success()).collect();
    assert_eq!(won.len(), 1, "exactly one run owns the folder");
    let (winner, loser) = (won[0], 1 - won[0]);
    assert_refused(
        &outs[loser],
        &["in use by", &format!("pid {}", pids[winner]), ".ldem.lock"],
    );
    assert!(!out.join(ldem::LOCK_FILE).exists(), "the lock is let go");
    ldem_scratch::assert_same_run_folders(&alone, &out);
}

/// A lock file left by a process that was killed (its pid and host in it, no process holding
/// it) is taken over with a warning naming that owner, and the run goes on.
#[test]
fn a_stale_lock_is_taken_over_with_a_warning() {
    let dir = tmp("stale");
    let deck = write_deck(dir.path(), TINY);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let owner = "pid 4194300 on host gone (ldem run)";
    std::fs::write(out.join(ldem::LOCK_FILE), format!("{owner}\n")).unwrap();
    let run = ldem(&[
        "run",
        deck.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-report",
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{err}");
    assert!(
        err.contains("took over the lock of") && err.contains(owner),
        "{err}"
    );
    assert!(!out.join(ldem::LOCK_FILE).exists());
}

/// `--out` naming a file says that it is a file, not a folder (it said "File exists (os error
/// 17)"), and leaves it as it was.
#[test]
fn an_out_that_is_a_file_is_refused_as_such() {
    let dir = tmp("outfile");
    let deck = write_deck(dir.path(), TINY);
    let file = dir.join("results.txt");
    std::fs::write(&file, "mine").unwrap();
    assert_refused(
        &ldem_run(&deck, &file, &[]),
        &["results.txt", "is a file, not a folder"],
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}

/// `ldem report DIR` on a folder that is not a run folder is refused before anything in it is
/// touched: the user's `report.html` and `plots/load_displacement.png` stay (before, the first
/// was overwritten and the second deleted).
#[test]
fn report_refuses_a_folder_that_is_not_a_run_folder_and_touches_nothing() {
    let dir = tmp("foreignreport");
    let foreign = dir.join("mine");
    std::fs::create_dir_all(foreign.join("plots")).unwrap();
    std::fs::write(foreign.join("report.html"), "my report").unwrap();
    std::fs::write(foreign.join("plots/load_displacement.png"), "my figure").unwrap();
    let r = ldem(&["report", foreign.to_str().unwrap()]);
    assert_refused(&r, &["mine", "not a run folder", "nothing was written"]);
    assert_eq!(
        std::fs::read_to_string(foreign.join("report.html")).unwrap(),
        "my report"
    );
    assert_eq!(
        std::fs::read_to_string(foreign.join("plots/load_displacement.png")).unwrap(),
        "my figure"
    );
}

/// A study stopped after a run reached its end but before its AE analysis (here: its
/// `ae/ae_summary.json` removed, as a kill between the two leaves it) has that analysis made
/// when it is run again, the run itself not redone, and `study.csv` gets a finite
/// `b_catalogue` (it was NaN: the run was taken as finished).
#[test]
fn a_study_stopped_before_an_analysis_makes_it_when_run_again() {
    let dir = tmp("studyae");
    write_deck(dir.path(), TINY);
    let study = dir.join("s.toml");
    std::fs::write(
        &study,
        "deck = \"deck.toml\"\nset = [\"output.snapshots=0\"]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let first = ldem(&args);
    assert_ok(&first);
    let run = out.join("base/seed-1");
    let history = std::fs::read(run.join("history.csv")).unwrap();
    let modified = std::fs::metadata(run.join("history.csv"))
        .unwrap()
        .modified()
        .unwrap();
    std::fs::remove_file(run.join("ae/ae_summary.json")).unwrap();
    let again = ldem(&args);
    let said = String::from_utf8_lossy(&again.stderr).to_string()
        + &String::from_utf8_lossy(&again.stdout);
    assert!(again.status.success(), "{said}");
    assert!(said.contains("its AE analysis made now"), "{said}");
    assert!(run.join("ae/ae_summary.json").is_file());
    assert_eq!(std::fs::read(run.join("history.csv")).unwrap(), history);
    let now = std::fs::metadata(run.join("history.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(now, modified, "the run was not redone");
    let table = std::fs::read_to_string(out.join("study.csv")).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split(',').collect()).collect();
    let b = rows[0]
        .iter()
        .position(|c| *c == "b_catalogue")
        .expect("b_catalogue column");
    let value: f64 = rows[1][b].parse().unwrap();
    assert!(value.is_finite(), "b_catalogue {value}");
}

/// A run whose files cannot grow past a limit (`ulimit -f`, the file-size limit a full disk
/// stands in for, with SIGXFSZ ignored so that the write fails with EFBIG) stops with exit 1
/// and a message naming the file; every CSV file ends on a whole row, each row of as many
/// fields as its header (before, they ended mid-row), and summary.json says
/// `stopped_by: "io_error"` with the error (it stayed the placeholder).
#[test]
fn a_write_that_fails_leaves_whole_rows_and_says_so_in_the_summary() {
    let dir = tmp("fsize");
    let deck = slow_deck(dir.path());
    let out = dir.join("out");
    // 64 KiB: deck.toml, model.json and summary.json fit; events.csv (about 860 kB) does not
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec {} run {} --out {} --quiet --no-report \
         --set output.snapshots=0",
        env!("CARGO_BIN_EXE_ldem"),
        deck.display(),
        out.display()
    );
    let run = std::process::Command::new("bash")
        .args(["-c", &script])
        .output()
        .expect("bash runs");
    assert_refused(&run, &["events.csv"]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stopped_by"], "io_error", "{summary}");
    assert_eq!(summary["completed"], false);
    let error = summary["error"].as_str().expect("the error");
    assert!(error.contains("events.csv"), "{error}");
    for name in ["events.csv", "history.csv", "sensors.csv"] {
        let text = std::fs::read_to_string(out.join(name)).unwrap();
        assert!(text.ends_with('\n'), "{name} ends mid-row");
        let mut lines = text.lines();
        let fields = lines.next().expect("a header").split(',').count();
        for (i, l) in lines.enumerate() {
            assert_eq!(l.split(',').count(), fields, "{name} row {}: {l}", i + 1);
        }
    }
    let events = std::fs::metadata(out.join("events.csv")).unwrap().len();
    assert!(
        events <= 64 * 1024 && events > 1024,
        "{events} bytes of events.csv"
    );
}

/// A run folder whose `history.csv` holds its header only and whose `sensors.csv` holds NaN is
/// reported with a problem each (before, without a word: a load curve of 0 N); an empty
/// `sensors.csv` is said to be empty by the AE analysis (it said "the deck has none" of a deck
/// with a sensor).
#[test]
fn report_and_analysis_say_what_is_wrong_with_the_files_they_read() {
    let dir = tmp("badfiles");
    let deck = write_deck(dir.path(), TINY);
    let out = dir.join("out");
    let done = ldem_run(&deck, &out, &["--no-report"]);
    assert_ok(&done);
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    std::fs::write(
        out.join("history.csv"),
        history.lines().next().unwrap().to_string() + "\n",
    )
    .unwrap();
    let sensors = std::fs::read_to_string(out.join("sensors.csv")).unwrap();
    let nan: Vec<String> = sensors
        .lines()
        .enumerate()
        .map(|(i, l)| match i {
            0 => l.to_string(),
            _ => format!("{},NaN", l.split(',').next().unwrap()),
        })
        .collect();
    std::fs::write(out.join("sensors.csv"), nan.join("\n") + "\n").unwrap();
    let report = ldem(&["report", out.to_str().unwrap()]);
    let said = String::from_utf8_lossy(&report.stdout);
    assert!(said.contains("history.csv holds its header only"), "{said}");
    assert!(said.contains("channel S1 is not finite"), "{said}");
    std::fs::write(out.join("sensors.csv"), "").unwrap();
    let ae = ldem(&["ae", "analyze", out.to_str().unwrap()]);
    assert_ok(&ae);
    let summary = std::fs::read_to_string(out.join("ae/ae_summary.json")).unwrap();
    assert!(summary.contains("the file is empty"), "{summary}");
    assert!(!summary.contains("the deck has none"), "{summary}");
}

/// SIGINT while the AE analysis and the report of a run are made (the run's files whole,
/// `summary.json` listing both in `unfinished`) ends `ldem run` with exit 130, the summary
/// still listing what was not made, and no lock left behind (before, the signal was ignored and
/// the exit was 0); `ldem ae analyze` and `ldem report` then make each and drop it from the
/// list, and the summary is that of a run never interrupted.
#[test]
fn sigint_during_the_analysis_or_report_stops_with_130_and_lists_what_is_unfinished() {
    let dir = tmp("sigintae");
    let text = TINY
        .replace("modules = [3, 3, 8]", "modules = [12, 12, 24]")
        .replace("snapshots = 4", "snapshots = 20");
    let deck = write_deck(dir.path(), &text);
    let whole = dir.join("whole");
    let w = ldem_run(&deck, &whole, &[]);
    assert_ok(&w);
    let out = dir.join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ldem"))
        .args([
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let summary = out.join("summary.json");
    let start = std::time::Instant::now();
    while !std::fs::read_to_string(&summary).is_ok_and(|s| s.contains("unfinished")) {
        assert!(
            start.elapsed().as_secs() < 60,
            "the run never reached its analysis"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let listed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let unfinished: Vec<&str> = listed["unfinished"]
        .as_array()
        .expect("unfinished listed")
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(unfinished.contains(&"report"), "{unfinished:?}");
    assert!(!out.join(ldem::LOCK_FILE).exists());
    let ae = ldem(&["ae", "analyze", out.to_str().unwrap()]);
    assert_ok(&ae);
    let report = ldem(&["report", out.to_str().unwrap()]);
    assert_ok(&report);
    let after = std::fs::read_to_string(&summary).unwrap();
    assert!(!after.contains("unfinished"), "{after}");
    let strip = |dir: &Path| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        for k in ["wall_seconds", "bar_updates_per_second"] {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    assert_eq!(strip(&out), strip(&whole));
}
