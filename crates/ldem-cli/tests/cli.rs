//! The `ldem` command line end to end (issue 3): a tiny deck runs and writes its run folder,
//! `ldem check --json` works on every preset, each preset runs a few hundred steps, `--set`
//! reaches model.json, and bad input gives one clear message and a non-zero exit, never a panic.

mod common;

use common::*;
use ldem_scratch::Edit;
use std::path::Path;
use std::process::Command;

/// The study's run folder `run` holds the history that `ldem run DECK` makes with the study's
/// `output.snapshots=0` and the `--set` overrides `sets`, bitwise.
fn assert_study_run_is_the_direct_run(run: &Path, deck: &Path, sets: &[&str]) {
    let direct = run
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .with_extension("direct");
    let mut extra = vec!["--no-report", "--set", "output.snapshots=0"];
    sets.iter().for_each(|s| extra.extend(["--set", s]));
    let d = ldem_run(deck, &direct, &extra);
    assert_ok(&d);
    assert_eq!(
        std::fs::read(run.join("history.csv")).unwrap(),
        std::fs::read(direct.join("history.csv")).unwrap()
    );
}

/// A deck without sensors runs and is analysed: its bar events make the AE catalogue, its
/// `ae_summary.json` says that the deck has no sensors, and no warning of a column missing from
/// `sensors.csv` is printed (the analysis used to refuse such a file); the report is drawn.
#[test]
fn a_deck_without_sensors_gets_its_catalogue_of_bar_events() {
    let dir = tmp("no-sensors");
    let text = TINY.edited("[[sensor]]\nname = \"S1\"\nat = [0.0, 0.015, 0.04]\n", "");
    let deck = write_deck(&dir, &text);
    let out = dir.join("run");
    let r = ldem_run(&deck, &out, &[]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(!err.contains("could not be done"), "{err}");
    let ae: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("ae/ae_summary.json")).unwrap())
            .unwrap();
    assert!(
        ae["missing_inputs"][0]
            .as_str()
            .unwrap()
            .contains("has none"),
        "{ae}"
    );
    let catalogue = std::fs::read_to_string(out.join("ae/catalogue_events.csv")).unwrap();
    assert!(
        catalogue.lines().count() > 1,
        "no catalogue event: {catalogue}"
    );
    assert!(out.join("report.html").exists());
}

#[test]
fn tiny_deck_runs_and_writes_its_run_folder() {
    let dir = tmp("tiny");
    let deck = write_deck(&dir, TINY);
    let out = dir.join("run");
    let r = ldem_run(&deck, &out, &["--threads", "2"]);
    assert_ok(&r);
    for f in [
        "deck.toml",
        "model.json",
        "summary.json",
        "history.csv",
        "events.csv",
        "sensors.csv",
        "snapshots.pvd",
        "report.html",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["completed"], true);
    assert_eq!(s["threads"], 2);
    assert!(out.join("plots").read_dir().unwrap().count() > 0);
    // the AE analysis of the run: the simulated sensor gives hits, every ae/ file is written
    for f in [
        "hits.csv",
        "bvalue_time.csv",
        "cumulative.csv",
        "catalogue_events.csv",
        "ae_summary.json",
    ] {
        assert!(out.join("ae").join(f).exists(), "ae/{f}");
    }
    let hits = std::fs::read_to_string(out.join("ae/hits.csv")).unwrap();
    assert!(
        hits.lines().skip(1).any(|l| l.starts_with("S1,")),
        "no hit on S1: {hits}"
    );
    let again = ldem(&["ae", "analyze", out.to_str().unwrap()]);
    assert_ok(&again);
    // the acquisition options in the documented A,B form, and one value too few refused
    let run = out.to_str().unwrap();
    let chain = ldem(&[
        "ae",
        "analyze",
        run,
        "--band",
        "1e5,1e6",
        "--resonance",
        "1.5e5,20",
        "--float",
        "3",
    ]);
    assert_ok(&chain);
    let summary = std::fs::read_to_string(out.join("ae/ae_summary.json")).unwrap();
    assert!(
        summary.contains("100000") && summary.contains("floating"),
        "{summary}"
    );
    let short = ldem(&["ae", "analyze", run, "--band", "1e5"]);
    let err = String::from_utf8_lossy(&short.stderr);
    assert!(
        !short.status.success() && err.contains("--band takes two values"),
        "{err}"
    );
}

#[test]
fn set_changes_what_model_json_reports() {
    let dir = tmp("set");
    let deck = write_deck(&dir, TINY);
    let out = dir.join("run");
    let r = ldem(&[
        "run",
        deck.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-report",
        "--set",
        "material.young_modulus=20e9",
        "--set",
        "lattice.modules=[3, 3, 4]",
    ]);
    assert_ok(&r);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    assert_eq!(m["material"]["young_modulus_pa"].as_f64(), Some(20e9));
    assert_eq!(m["modules"], 36);
    let d = std::fs::read_to_string(out.join("deck.toml")).unwrap();
    assert!(
        d.contains("20000000000"),
        "deck.toml as run holds the override: {d}"
    );
}

#[test]
fn presets_check_and_run_a_few_hundred_steps() {
    let list = ldem(&["preset", "list"]);
    let names: Vec<String> = String::from_utf8_lossy(&list.stdout)
        .lines()
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect();
    for n in [
        "demo",
        "notched-beam",
        "shear-plate",
        "shear-plate-1mpa",
        "shear-plate-3mpa",
        "brazilian-disk",
    ] {
        assert!(names.iter().any(|x| x == n), "preset {n} missing");
    }
    let dir = tmp("presets");
    for n in &names {
        let text = ldem(&["preset", n]).stdout;
        let deck = dir.join(format!("{n}.toml"));
        std::fs::write(&deck, &text).unwrap();
        let c = ldem(&["check", deck.to_str().unwrap(), "--json"]);
        assert!(
            c.status.success(),
            "{n}: {}",
            String::from_utf8_lossy(&c.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&c.stdout).unwrap();
        for k in [
            "nodes",
            "bars",
            "bars_normal",
            "bars_diagonal",
            "modules",
            "total_mass_kg",
            "time_step_s",
            "stable_time_step_s",
            "steps",
            "material",
        ] {
            assert!(j.get(k).is_some(), "{n}: {k}");
        }
        assert!(j["time_step_s"].as_f64() <= j["stable_time_step_s"].as_f64());
        // a few hundred steps of the paper-sized preset: duration = 300 time steps
        let dt = j["time_step_s"].as_f64().unwrap();
        let out = dir.join(format!("run-{n}"));
        let r = ldem(&[
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--no-report",
            "--set",
            &format!("solver.duration={:e}", 300.0 * dt),
            "--set",
            "output.snapshots=0",
        ]);
        assert!(
            r.status.success(),
            "{n}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["steps"], 300, "{n}");
        assert!(
            s["energy"]["balance_error"].as_f64().unwrap() < 0.05,
            "{n}: {}",
            s["energy"]
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn bad_input_gives_one_clear_message() {
    let dir = tmp("bad");
    let check = |text: &str, needles: &[&str]| {
        let deck = write_deck(&dir, text);
        assert_refused(&ldem(&["check", deck.to_str().unwrap()]), needles);
    };
    check(
        &TINY.edited("poisson_ratio", "poisson_ration"),
        &["poisson_ration", "did you mean `poisson_ratio`"],
    );
    check(
        &TINY.edited("young_modulus = 30e9", "young_modulus = -30e9"),
        &["material.young_modulus", "positive"],
    );
    check(
        &TINY.edited("poisson_ratio = 0.25", "poisson_ratio = 0.6"),
        &["material.poisson_ratio", "0.5"],
    );
    // K_r < 1: a module far longer than L_cr
    check(
        &TINY.edited("module_length = 0.01", "module_length = 5.0"),
        &["K_r", "L_cr", "module length"],
    );
    check(
        &TINY.edited("duration = 1.5e-3", "duration = 1.5e-3\ntime_step = 1e-3"),
        &["solver.time_step", "stability limit"],
    );
    check(
        &TINY.edited(
            "nodes = { face = \"z+\" }",
            "nodes = { box = [[5.0, 5.0, 5.0], [6.0, 6.0, 6.0]] }",
        ),
        &["boundary[1] (top).nodes", "no node"],
    );
    check(
        &TINY.edited(
            "[[boundary]]\nname = \"bottom\"",
            "[[boundary]]\nname = \"bottom\"\nunknown_thing = 1",
        ),
        &["unknown_thing"],
    );
    let missing = ldem(&["run", dir.join("nope.toml").to_str().unwrap()]);
    assert_refused(&missing, &["nope.toml", "cannot read"]);
    let deck = write_deck(&dir, TINY);
    assert_refused(
        &ldem(&[
            "check",
            deck.to_str().unwrap(),
            "--set",
            "material.young_modulus",
        ]),
        &["--set", "KEY=VALUE"],
    );
    assert_refused(
        &ldem(&[
            "check",
            deck.to_str().unwrap(),
            "--set",
            "boundary.9.uz=\"fixed\"",
        ]),
        &["boundary", "out of range"],
    );
    assert_refused(&ldem(&["preset", "nope"]), &["no preset", "demo"]);
    assert_refused(&ldem(&["bench", "--modules", "3x3"]), &["--modules"]);
}

/// Ctrl-C (SIGINT), and SIGTERM and SIGHUP as `kill` and batch schedulers send them, end a run
/// cleanly: exit 130, `summary.json` says it was interrupted, history ends on a full row, the
/// report and the final snapshot are written (issue 13, 4).
#[cfg(unix)]
#[test]
fn signals_end_the_run_cleanly() {
    for signal in ["INT", "TERM", "HUP"] {
        a_signal_ends_the_run_cleanly(signal);
    }
}

#[cfg(unix)]
fn a_signal_ends_the_run_cleanly(signal: &str) {
    let dir = tmp(&format!("sig{signal}"));
    // long enough to be still running when the signal comes (about 10 s of steps)
    let deck = write_deck(
        &dir,
        &TINY
            .edited("duration = 1.5e-3", "duration = 2.0")
            .edited("modules = [3, 3, 8]", "modules = [10, 10, 20]"),
    );
    let out = dir.join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ldem"))
        .args([
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .spawn()
        .unwrap();
    // wait until the run has started writing, then interrupt
    let start = std::time::Instant::now();
    while !out.join("history.csv").exists() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    let killed = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{signal}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["completed"], false);
    assert_eq!(s["stopped_by"], "interrupt");
    assert!(s["steps"].as_u64().unwrap() > 0);
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert!(
        hist.ends_with('\n') && hist.lines().count() > 1,
        "history closed on a full line"
    );
    assert!(out.join("report.html").exists());
    let snaps = std::fs::read_dir(out.join("snapshots")).unwrap().count();
    assert!(
        snaps >= 2,
        "{signal}: the final snapshot is written ({snaps} files)"
    );
}

/// `ldem run` keeps the user's files (issue 13, 1): into a folder that is not empty and holds no
/// ldem run it refuses to write, with a message naming `--overwrite`; with `--overwrite` it
/// writes beside the user's files and removes none; a second run into the same folder removes
/// the first run's snapshots it would not overwrite (4 snapshots + the final state, then 2 + 1)
/// and its figures and AE files by their names, but keeps a file of the user's in `plots/sub/`,
/// `snapshots/` and `ae/`.
#[test]
fn run_keeps_the_users_files() {
    let dir = tmp("keep");
    let deck = write_deck(&dir, TINY);
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("plots/sub")).unwrap();
    std::fs::write(out.join("plots/sub/keep.png"), "mine").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        ldem(&args)
    };
    assert_refused(&run(&[]), &["not empty", "--overwrite"]);
    let first = run(&["--overwrite"]);
    assert_ok(&first);
    let count = |sub: &str| std::fs::read_dir(out.join(sub)).map_or(0, |d| d.count());
    assert_eq!(count("snapshots"), 5);
    std::fs::write(out.join("snapshots/mine.vtu"), "mine").unwrap();
    std::fs::write(out.join("ae/mine.csv"), "mine").unwrap();
    let second = run(&["--set", "output.snapshots=2", "--no-report"]);
    assert_ok(&second);
    assert_eq!(
        count("snapshots"),
        3 + 1,
        "two snapshots, the final state and the user's file"
    );
    for f in [
        "plots/sub/keep.png",
        "notes.txt",
        "snapshots/mine.vtu",
        "ae/mine.csv",
    ] {
        assert_eq!(std::fs::read_to_string(out.join(f)).unwrap(), "mine", "{f}");
    }
    assert!(
        !out.join("plots/load_displacement.png").exists(),
        "a stale figure"
    );
    assert!(
        !out.join("ae/hits.csv").exists() && !out.join("report.html").exists(),
        "stale AE or report"
    );
}

/// `ldem report --compare` refuses to draw into one of the runs it compares, whose own report it
/// would replace (issue 13, 8).
#[test]
fn compare_does_not_overwrite_a_compared_run() {
    let dir = tmp("compare");
    let deck = write_deck(&dir, TINY);
    let (a, b) = (dir.join("a"), dir.join("b"));
    for out in [&a, &b] {
        let r = ldem(&[
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--no-report",
        ]);
        assert_ok(&r);
    }
    let (sa, sb) = (a.to_str().unwrap(), b.to_str().unwrap());
    assert_refused(
        &ldem(&["report", "--compare", sa, sb, "--out", sa]),
        &["one of the runs compared"],
    );
    let ok = ldem(&[
        "report",
        "--compare",
        sa,
        sb,
        "--out",
        dir.join("cmp").to_str().unwrap(),
    ]);
    assert_ok(&ok);
}

/// A run whose report cannot be written (its `plots` is a file, as a full disk would fail it)
/// ends with exit status 4 and one message naming the file and the cause once, and leaves no
/// temporary or empty file: each file is written beside its place and renamed over it (issue
/// 13, 5).
#[test]
fn a_failed_report_is_an_error_and_leaves_no_partial_file() {
    let dir = tmp("report-fails");
    let deck = write_deck(&dir, TINY);
    let out = dir.join("out");
    let (d, o) = (deck.to_str().unwrap(), out.to_str().unwrap());
    let first = ldem(&["run", d, "--out", o, "--quiet"]);
    assert!(first.status.success());
    std::fs::remove_dir_all(out.join("plots")).unwrap();
    std::fs::write(out.join("plots"), "in the way").unwrap();
    let second = ldem(&["run", d, "--out", o, "--overwrite"]);
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(4), "{err}");
    assert!(
        err.contains("report could not be drawn") && err.contains("plots"),
        "{err}"
    );
    assert_eq!(err.matches("os error").count(), 1, "{err}");
    let mut stack = vec![out.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.file_name().unwrap().to_string_lossy().to_string();
                assert!(!name.ends_with(".tmp"), "{}", p.display());
                assert!(
                    std::fs::metadata(&p).unwrap().len() > 0,
                    "empty {}",
                    p.display()
                );
            }
        }
    }
}

/// A run killed with SIGKILL (no chance to clean up: a scheduler's hard limit, a crash), or
/// stopped by SIGTERM or Ctrl-C, and resumed with `--resume` writes, bitwise, the history,
/// events, sensors, snapshots and collection of a run that was never stopped, and the same
/// summary but for its wall time (issue 13: checkpoints). The demo, checkpointed every 50 ms of wall time
/// (`output.checkpoint_every`), killed 0.3 s after its first checkpoint, resumed with
/// `ldem run --resume RUN_DIR` and one thread where it ran with two.
#[test]
fn a_killed_run_resumes_to_the_same_files() {
    let dir = tmp("resume");
    let deck = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/demo.toml");
    let run_args = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "run".to_string(),
            deck.to_string(),
            "--out".into(),
            out.display().to_string(),
            "--quiet".into(),
            "--no-report".into(),
            "--set".into(),
            "output.checkpoint_every=0.05".into(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let whole = dir.join("whole");
    let a = Command::new(env!("CARGO_BIN_EXE_ldem"))
        .args(run_args(&whole, &["--threads", "2"]))
        .output()
        .unwrap();
    assert_ok(&a);
    for (signal, threads) in [("KILL", "1"), ("TERM", "2"), ("INT", "1")] {
        let cut = dir.join(format!("cut-{signal}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_ldem"))
            .args(run_args(&cut, &["--threads", "2"]))
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while !cut.join("checkpoint.bin").exists() && t0.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
        let sent = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert!(!status.success(), "the run ended before SIG{signal}");
        let b = ldem(&[
            "run",
            "--resume",
            cut.to_str().unwrap(),
            "--threads",
            threads,
            "--quiet",
            "--no-report",
        ]);
        assert_ok(&b);
        same_run_folders(&whole, &cut, signal);
        resumed_wall_counts_every_run(&cut, signal);
    }
}

/// A resumed run's `wall_seconds` holds the loop's time before its checkpoint (at least the
/// 0.05 s of `checkpoint_every` after which the first one is taken), and its update rate is the
/// documented `bars × steps / wall_seconds`, of all the steps (to 1e-12, rounding).
fn resumed_wall_counts_every_run(cut: &Path, what: &str) {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).unwrap()).unwrap();
    let f = |k: &str| s[k].as_f64().unwrap();
    assert!(f("wall_seconds") >= 0.05, "{what}: {s}");
    let updates = f("bars") * f("steps");
    let rate = updates / f("wall_seconds");
    assert!(
        (f("bar_updates_per_second") - rate).abs() <= 1e-12 * rate,
        "{what}: {} against {rate}",
        f("bar_updates_per_second")
    );
}

/// The files of two run folders are bitwise the same, and their summaries but for wall time.
fn same_run_folders(whole: &Path, cut: &Path, what: &str) {
    let mut files = vec!["history.csv", "events.csv", "sensors.csv", "snapshots.pvd"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for e in std::fs::read_dir(whole.join("snapshots"))
        .unwrap()
        .flatten()
    {
        files.push(format!("snapshots/{}", e.file_name().to_string_lossy()));
    }
    assert!(files.len() > 6);
    for f in &files {
        let (x, y) = (
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(cut.join(f)),
        );
        assert!(y.as_ref().is_ok_and(|y| *y == x), "{what}: {f} differs");
    }
    let json = |d: &Path| -> serde_json::Value {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        for k in ["wall_seconds", "bar_updates_per_second", "threads"] {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    assert_eq!(json(whole), json(cut), "{what}");
    assert!(
        !cut.join("checkpoint.bin").exists(),
        "a finished run keeps no checkpoint"
    );
}

/// `ldem study`: the tiny prism for two fracture energies × two seeds, two runs at a time. Each
/// run folder holds the run `ldem run` makes of that case and seed (the same history, bitwise);
/// `study.csv` has the four runs and `summary.csv` the mean of each case's two peak forces; a
/// rerun skips the finished runs and writes the same tables, and a run folder deleted is run
/// again alone, to the same row (issue 14).
#[test]
fn a_study_runs_every_case_and_seed_once() {
    let dir = tmp("study");
    write_deck(&dir, TINY);
    let study = dir.join("s.toml");
    std::fs::write(
        &study,
        "title = \"tiny\"\ndeck = \"deck.toml\"\nseeds = [1, 2]\nset = [\"output.snapshots=0\"]\n\
         [[vary]]\nkey = \"material.fracture_energy\"\nvalues = [30.0, 60.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "study",
        study.to_str().unwrap(),
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    let first = ldem(&args);
    assert_ok(&first);
    assert_study_run_is_the_direct_run(
        &out.join("fracture_energy=60.0/seed-2"),
        &dir.join("deck.toml"),
        &["material.fracture_energy=60.0", "solver.seed=2"],
    );
    let table = std::fs::read_to_string(out.join("study.csv")).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 5, "{table}");
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    let peak = col("top_peak_force_n");
    let peaks: Vec<f64> = rows[1..3]
        .iter()
        .map(|r| r[peak].parse().unwrap())
        .collect();
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let line = summary
        .lines()
        .find(|l| l.starts_with("fracture_energy=30.0,top_peak_force_n,2,"))
        .unwrap();
    let mean: f64 = line.split(',').nth(3).unwrap().parse().unwrap();
    assert!((mean - 0.5 * (peaks[0] + peaks[1])).abs() < 1e-9 * mean);
    // the study's report: its two figures, and summary.csv as a table
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for fig in ["study_metrics", "study_load_displacement"] {
        assert!(
            out.join("plots").join(format!("{fig}.png")).is_file(),
            "{fig}"
        );
        assert!(html.contains(&format!("id=\"{fig}\"")), "{fig}");
    }
    assert!(html.contains("<th>ci95_low</th>"));
    let again = ldem(&args);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        again.status.success() && err.contains("4 runs already finished"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("study.csv")).unwrap(),
        table
    );
    // a deleted run folder is run again, alone, to the same row
    std::fs::remove_dir_all(out.join("fracture_energy=30.0/seed-1")).unwrap();
    let third = ldem(&args);
    let err = String::from_utf8_lossy(&third.stderr);
    assert!(
        third.status.success() && err.contains("3 runs already finished") && err.contains("[1/1]"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("study.csv")).unwrap(),
        table
    );
}

/// `[[vary]] key = "preset"`: each case runs its own preset (the demo and the Brazilian disk,
/// 20 µs each), its `--set` overrides applied to it; its run equals `ldem run` of that preset,
/// and a study that also names a deck is refused.
#[test]
fn a_study_varies_the_preset() {
    let dir = tmp("study-preset");
    let study = dir.join("p.toml");
    let body = "seeds = [1]\nset = [\"output.snapshots=0\", \"solver.duration=2e-5\"]\n\
                [[vary]]\nkey = \"preset\"\nvalues = [\"demo\", \"brazilian-disk\"]\n";
    std::fs::write(&study, body).unwrap();
    let out = dir.join("out");
    let args = [
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let r = ldem(&args);
    assert_ok(&r);
    let deck = dir.join("disk.toml");
    let p = ldem(&["preset", "brazilian-disk"]);
    std::fs::write(&deck, &p.stdout).unwrap();
    assert_study_run_is_the_direct_run(
        &out.join("preset=brazilian-disk/seed-1"),
        &deck,
        &["solver.duration=2e-5", "solver.seed=1"],
    );
    assert!(out.join("preset=demo/seed-1/summary.json").is_file());
    std::fs::write(&study, format!("preset = \"demo\"\n{body}")).unwrap();
    let both = ldem(&args);
    assert_refused(&both, &["leave out deck and preset"]);
}

/// A sensor's own acquisition chain (`[[sensor]] acquisition`): the tiny prism with a second
/// sensor that records raw, at a fixed threshold. `ldem run` writes it to model.json and its AE
/// analysis applies it to S2 alone; `ldem ae analyze --band` overrides the deck's band for every
/// sensor and leaves the threshold it did not give; a band with its corners the wrong way round
/// is refused, naming the key.
#[test]
fn a_sensor_keeps_its_own_acquisition_chain() {
    let dir = tmp("chain");
    let s2 = "\n[[sensor]]\nname = \"S2\"\nat = [0.03, 0.015, 0.04]\n\
              acquisition = { band = \"none\", threshold = 50.0 }\n";
    let text = TINY.edited("[output]", &format!("{s2}\n[output]"));
    let deck = write_deck(&dir, &text);
    let out = dir.join("run");
    let r = ldem_run(&deck, &out, &[]);
    assert_ok(&r);
    let sensors = |path: &Path| -> Vec<serde_json::Value> {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        s["sensors"].as_array().unwrap().clone()
    };
    let model = sensors(&out.join("model.json"));
    assert_eq!(model[1]["acquisition"]["threshold"], 50.0);
    let ae = sensors(&out.join("ae/ae_summary.json"));
    assert!(ae[0]["filter"]
        .as_str()
        .unwrap()
        .starts_with("Butterworth band-pass 20000 Hz"));
    assert_eq!(ae[1]["filter"], "none (raw signal)");
    assert_eq!(
        (
            ae[1]["threshold"].as_f64(),
            ae[1]["threshold_source"].as_str()
        ),
        (Some(50.0), Some("given"))
    );
    assert_eq!(ae[0]["threshold_source"], "automatic");
    let again = ldem(&["ae", "analyze", out.to_str().unwrap(), "--band", "1e5,1e6"]);
    assert_ok(&again);
    let ae = sensors(&out.join("ae/ae_summary.json"));
    for s in &ae {
        assert!(
            s["filter"]
                .as_str()
                .unwrap()
                .starts_with("Butterworth band-pass 100000 Hz"),
            "{s}"
        );
    }
    assert_eq!(ae[1]["threshold"], 50.0);
    let bad = write_deck(&dir, &text.edited("band = \"none\"", "band = [2e5, 1e5]"));
    let refused = ldem(&["check", bad.to_str().unwrap()]);
    assert_refused(&refused, &["sensor[1].acquisition.band", "0 < low < high"]);
}

/// `mpirun -n 2 ldem run` with an ldem built without the `mpi` feature would start two whole,
/// independent runs writing one folder: refused, naming the feature (issue 15).
#[cfg(not(feature = "mpi"))]
#[test]
fn a_build_without_mpi_refuses_to_run_under_mpirun() {
    let dir = tmp("no-mpi");
    let deck = write_deck(dir.path(), TINY);
    let out = Command::new(env!("CARGO_BIN_EXE_ldem"))
        .args(["run", "--quiet", "--no-report", "--out"])
        .arg(dir.join("run"))
        .arg(&deck)
        .env("OMPI_COMM_WORLD_SIZE", "2")
        .output()
        .expect("ldem runs");
    assert_refused(&out, &["mpirun started 2 processes", "--features mpi"]);
    assert!(!dir.join("run").exists(), "nothing was written");
}

/// The commands that run in one process (all but `run` and `bench`) refuse to start under an
/// MPI launcher that started several processes (here its environment, as `mpirun -n 2` sets
/// it, with or without the `mpi` feature): each would do the whole work, two studies into one
/// folder. Refused before anything is written, naming the command and the two that spread.
#[test]
fn commands_of_one_process_refuse_to_start_under_mpirun() {
    let dir = tmp("one-process-only");
    let study =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/discretisation.toml");
    let deck = write_deck(dir.path(), TINY);
    let out = dir.join("study");
    let study_args = [
        "study".as_ref(),
        study.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ];
    let check_args = ["check".as_ref(), deck.as_os_str()];
    for (args, name) in [(&study_args[..], "study"), (&check_args[..], "check")] {
        let refused = Command::new(env!("CARGO_BIN_EXE_ldem"))
            .args(args)
            .env("OMPI_COMM_WORLD_SIZE", "2")
            .output()
            .expect("ldem runs");
        let command = format!("`ldem {name}` runs in one process");
        assert_refused(
            &refused,
            &[
                "mpirun started 2 processes",
                &command,
                "`ldem run` and `ldem bench`",
            ],
        );
    }
    assert!(!out.exists(), "nothing was written");
    // one process started by mpirun (`mpirun -n 1`) is one process: it checks as without it
    let one = Command::new(env!("CARGO_BIN_EXE_ldem"))
        .args(check_args)
        .env("OMPI_COMM_WORLD_SIZE", "1")
        .output()
        .expect("ldem runs");
    assert_ok(&one);
}

/// Every study file of `examples/studies/` is valid: `ldem study --check` parses and
/// range-checks each run's deck, writes nothing, and lists one run per case and seed (the seeds
/// times the values of each `[[vary]]`, counted here from the file itself). A study with a bad
/// `set` is refused, naming the case, the seed and the key.
#[test]
fn every_example_study_checks_without_running() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies");
    let scratch = tmp("study-check");
    let out = scratch.join("out");
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let args = [
            "study",
            path.to_str().unwrap(),
            "--check",
            "--out",
            out.to_str().unwrap(),
        ];
        let r = ldem(&args);
        assert!(
            r.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&r.stderr)
        );
        let study: toml::Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let seeds = study
            .get("seeds")
            .and_then(|s| s.as_array())
            .map_or(1, |s| s.len());
        let cases: usize = study
            .get("vary")
            .and_then(|v| v.as_array())
            .map_or(1, |vary| {
                vary.iter()
                    .map(|v| v["values"].as_array().unwrap().len())
                    .product()
            });
        let listed = String::from_utf8_lossy(&r.stdout).lines().count();
        assert_eq!(listed, seeds * cases, "{}", path.display());
        assert!(!out.exists(), "--check wrote {}", out.display());
        files += 1;
    }
    assert!(files >= 8, "only {files} study files");
    let bad = scratch.join("bad.toml");
    std::fs::write(
        &bad,
        "preset = \"demo\"\nseeds = [2]\nset = [\"material.density=-1\"]\n",
    )
    .unwrap();
    let r = ldem(&[
        "study",
        bad.to_str().unwrap(),
        "--check",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_refused(&r, &["seed 2", "material.density"]);
}

/// `ldem check` names a platen's spherical seat: the press of the platens' tests with its top
/// platen on a seat 5 mm off the axis tilts about x and y of its face (60 × 60 mm, normal −z),
/// with the inertia of its face's nodes about each: not zero, and about y (levers along x, the
/// seat off-centre along x) larger than about x.
#[test]
fn check_names_a_platens_seat_and_its_inertia() {
    let press = include_str!("../../ldem/tests/decks/platen_press.toml")
        .replace("point = [0.03, 0.03, 0.12]", "point = [0.035, 0.03, 0.12]")
        .replace("name = \"top\"\n", "name = \"top\"\nrotation = \"free\"\n");
    let dir = tmp("seat-check");
    let deck = write_deck(&dir, &press);
    let out = ldem(&["check", deck.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_ok(&out);
    let line = text
        .lines()
        .find(|l| l.contains("on a spherical seat"))
        .unwrap_or_else(|| panic!("no seat line: {text}"));
    let inertia: Vec<f64> = line
        .split("inertia ")
        .nth(1)
        .unwrap()
        .split(" and ")
        .map(|s| s.split_whitespace().next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(inertia.len(), 2, "{line}");
    assert!(inertia[0] > 0.0 && inertia[1] > inertia[0], "{line}");
}

/// `ldem check` prints a servo's loop: the elastic servo beam's default gain (its damping
/// bound, `D_f` = 500 1/s, tests/platens.rs) and that it is proportional; with an integral
/// time, that time.
#[test]
fn check_prints_a_servos_gain_and_integral_time() {
    let beam = include_str!("../../ldem/tests/decks/servo_beam.toml");
    let dir = tmp("servo-check");
    let deck = write_deck(&dir, beam);
    let line = |extra: &[&str]| {
        let mut args = vec!["check", deck.to_str().unwrap()];
        args.extend_from_slice(extra);
        let out = ldem(&args);
        assert_ok(&out);
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        let load = text.lines().find(|l| l.starts_with("platen   load"));
        load.unwrap_or_else(|| panic!("no load platen: {text}"))
            .to_string()
    };
    let p = line(&[]);
    assert!(p.ends_with("gain 5.0000e2 1/s, proportional"), "{p}");
    let set =
        "platen.2.motion={ servo = { gauge = \"cmod\", rate = 2.5e-3, integral_time = 2e-3 } }";
    let pi = line(&["--set", set]);
    assert!(
        pi.ends_with("gain 5.0000e2 1/s, integral time 2.0000e-3 s"),
        "{pi}"
    );
}
