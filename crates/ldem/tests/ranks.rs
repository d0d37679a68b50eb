//! A run over several ranks gives bitwise the run folder of one process (issue 15; the ranks
//! are threads of this process, [`LocalRanks`], standing in for MPI processes: the same
//! collectives in the same order). Tolerance: none — every file byte for byte, but for the
//! wall times, throughput, threads and processes of `summary.json`.

mod common;

use ldem::ranks::{LocalRanks, Transport};
use ldem::run::{run, Progress, RunOptions, Summary};
use ldem::solver::Solver;
use ldem::Model;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

const TINY_DISK: &str = include_str!("decks/tiny_disk.toml");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ldem-ranks-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `model` into `out` on `ranks` ranks (one thread each; two threads on one rank).
fn run_on(model: &Model, out: &Path, ranks: usize, resume: bool) -> Summary {
    run_interrupted(model, out, ranks, resume, false)
}

/// The same, interrupted at rank 0's first progress report (after half a second) when `stop`.
fn run_interrupted(model: &Model, out: &Path, ranks: usize, resume: bool, stop: bool) -> Summary {
    let flag = Arc::new(AtomicBool::new(false));
    let set = flag.clone();
    let mut progress = move |_: &Progress| set.store(stop, Ordering::Relaxed);
    if ranks == 1 {
        let opts = RunOptions {
            threads: 2,
            resume,
            interrupt: Some(flag),
            ..Default::default()
        };
        return run(model, out, &opts, &mut progress).expect("run");
    }
    let mut progress = Some(progress);
    let group = LocalRanks::group(ranks);
    std::thread::scope(|s| {
        let runs: Vec<_> = group
            .into_iter()
            .map(|r| {
                let mut progress = progress.take();
                let flag = flag.clone();
                s.spawn(move || {
                    let opts = RunOptions {
                        threads: 1,
                        resume,
                        interrupt: Some(flag),
                        ranks: Some(Arc::new(r) as Arc<dyn Transport>),
                    };
                    let mut report = |p: &Progress| {
                        if let Some(f) = progress.as_mut() {
                            f(p)
                        }
                    };
                    run(model, out, &opts, &mut report).expect("run")
                })
            })
            .collect();
        let mut summaries: Vec<Summary> = runs.into_iter().map(|h| h.join().unwrap()).collect();
        summaries.swap_remove(0)
    })
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// `summary.json` without what depends on the machine and the processes.
fn summary_of(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in [
        "wall_seconds",
        "bar_updates_per_second",
        "threads",
        "processes",
    ] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

/// Asserts that two run folders hold the same files, byte for byte (summary.json as above).
fn assert_same_folders(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    assert_eq!(fa, fb, "the run folders hold different files");
    for f in &fa {
        if f.as_os_str() == "summary.json" {
            assert_eq!(summary_of(a), summary_of(b), "summary.json differs");
        } else {
            let (x, y) = (
                std::fs::read(a.join(f)).unwrap(),
                std::fs::read(b.join(f)).unwrap(),
            );
            assert!(
                x == y,
                "{} differs between {} and {}",
                f.display(),
                a.display(),
                b.display()
            );
        }
    }
}

fn tiny_disk() -> Model {
    common::model(TINY_DISK)
}

#[test]
fn the_tiny_disk_splits_into_enough_chunks_for_three_ranks() {
    let m = tiny_disk();
    let chunks = Solver::new(&m).chunks();
    assert!(
        chunks >= 4,
        "{chunks} chunks: the tests below would not split the sweep"
    );
}

#[test]
fn two_and_three_ranks_write_the_run_folder_of_one_process() {
    let m = tiny_disk();
    let one = tmp("disk-1");
    let s = run_on(&m, &one, 1, false);
    assert!(
        s.bars_broken > 0 && s.bars_damaged > 0,
        "the test needs damage and ruptures"
    );
    assert!(s.completed);
    for n in [2, 3] {
        let dir = tmp(&format!("disk-{n}"));
        let sn = run_on(&m, &dir, n, false);
        assert_eq!(sn.processes, n);
        assert_same_folders(&one, &dir);
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&one);
}

/// A prism along x (the sweep's axis) pressed by a platen over its whole top, with a sensor on
/// the first node of rank 1 of 2 and a gauge from the plane of that node to the next plane.
fn prism_on_a_boundary() -> Model {
    let body = |extra: &str| {
        format!(
            "title = \"prism on a subdomain boundary\"\n{}[solver]\ndamping = 2000.0\nduration = 4e-5\n\
             [[boundary]]\nname = \"bottom\"\nnodes = {{ face = \"y-\" }}\nuy = \"fixed\"\n\
             [[platen]]\nname = \"top\"\nshape = {{ plane = {{ point = [0.0, 0.006, 0.0], normal = [0.0, -1.0, 0.0] }} }}\n\
             motion = {{ velocity = 1.0, ramp = 1e-5 }}\n{extra}[output]\nhistory_every = 10\nsnapshots = 2\n",
            common::block([256, 6, 1], 1e-3)
        )
    };
    let bare = common::model(&body(""));
    let rank1 = LocalRanks::group(2).swap_remove(1);
    let solver = Solver::on_ranks(&bare, &[], Some(Arc::new(rank1)));
    let first = solver.owned_nodes().start;
    let [x, y, z] = bare.x0[first];
    assert!(first > 0 && y > 0.0, "rank 1 starts inside the prism");
    let extra = format!(
        "[[sensor]]\nname = \"edge\"\nat = [{x}, 0.006, {z}]\ndirection = [0.0, 1.0, 0.0]\n\
         [[gauge]]\nname = \"across\"\nfrom = {{ box = [[{a}, -0.001, -0.001], [{b}, 0.007, 0.002]] }}\n\
         to = {{ box = [[{c}, -0.001, -0.001], [{d}, 0.007, 0.002]] }}\ndirection = [1.0, 0.0, 0.0]\n",
        a = x - 1e-4,
        b = x + 1e-4,
        c = x + 1e-3 - 1e-4,
        d = x + 1e-3 + 1e-4,
    );
    common::model(&body(&extra))
}

#[test]
fn platen_gauge_and_sensor_on_a_subdomain_boundary_read_as_on_one_process() {
    let m = prism_on_a_boundary();
    assert!(
        Solver::new(&m).chunks() >= 3,
        "the prism splits into chunks"
    );
    let one = tmp("prism-1");
    let s = run_on(&m, &one, 1, false);
    let top = &s.channels["top"];
    assert!(top.peak_force_n > 0.0, "the platen pressed the prism");
    for n in [2, 3] {
        let dir = tmp(&format!("prism-{n}"));
        run_on(&m, &dir, n, false);
        assert_same_folders(&one, &dir);
        let _ = std::fs::remove_dir_all(&dir);
    }
    let _ = std::fs::remove_dir_all(&one);
}

#[test]
fn a_run_on_two_ranks_resumed_after_an_interrupt_equals_one_that_never_stopped() {
    let m = tiny_disk();
    let one = tmp("whole");
    run_on(&m, &one, 1, false);
    let cut = tmp("cut");
    let s = run_interrupted(&m, &cut, 2, false, true);
    assert_eq!(s.stopped_by, "interrupt");
    assert!(
        s.steps > 0 && s.steps < m.steps,
        "stopped halfway: {} steps",
        s.steps
    );
    let r = run_on(&m, &cut, 2, true);
    assert!(r.completed);
    assert_same_folders(&one, &cut);
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&cut);
}
