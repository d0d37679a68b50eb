//! `mpirun -n N ldem run` gives bitwise the run folder of one process (issue 15), over Open MPI:
//! built only with the `mpi` feature (`cargo test --release -p ldem-cli --features mpi --test
//! mpi`; `.ci/run` installs Open MPI and runs it). The same decks as the library's in-process
//! tests of the decomposition (crates/ldem/src/tests/ranks.rs). Tolerance: none — every file byte
//! for byte, but for the wall time, throughput, threads and processes of `summary.json`.
#![cfg(feature = "mpi")]

use ldem_scratch::{assert_same_run_folders, Scratch};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

fn deck(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../ldem/tests/decks")
        .join(name)
}

/// `ldem run DECK --out OUT` (or `--resume OUT`) on one process with two threads, or under
/// `mpirun -n N` with one thread per rank, without the report.
fn ldem_run(deck: &Path, out: &Path, ranks: usize, resume: bool) -> Command {
    let exe = env!("CARGO_BIN_EXE_ldem");
    let mut c = if ranks == 0 {
        Command::new(exe)
    } else {
        let mut c = Command::new("mpirun");
        // a 2-core CI machine runs 3 ranks; root may run them there
        c.args(["--oversubscribe", "-n", &ranks.to_string(), exe])
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        c
    };
    let threads = if ranks == 0 { "2" } else { "1" };
    c.args(["run", "--quiet", "--no-report", "--threads", threads]);
    if resume {
        c.arg("--resume").arg(out);
    } else {
        c.arg(deck).arg("--out").arg(out);
    }
    c
}

fn status(mut c: Command) -> ExitStatus {
    c.status()
        .expect("ldem or mpirun starts (is Open MPI installed?)")
}

#[test]
fn the_tiny_disk_under_mpirun_1_2_3_writes_the_run_folder_of_one_process() {
    let d = deck("tiny_disk.toml");
    let one = Scratch::new("mpi-disk");
    assert!(status(ldem_run(&d, one.path(), 0, false)).success());
    for n in [1, 2, 3] {
        let dir = Scratch::new(&format!("mpi-disk-{n}"));
        assert!(status(ldem_run(&d, dir.path(), n, false)).success());
        assert_same_run_folders(one.path(), dir.path());
    }
}

#[test]
fn a_platen_gauge_and_sensor_on_a_rank_boundary_read_as_on_one_process() {
    let d = deck("prism_on_boundary.toml");
    let one = Scratch::new("mpi-prism");
    assert!(status(ldem_run(&d, one.path(), 0, false)).success());
    for n in [2, 3] {
        let dir = Scratch::new(&format!("mpi-prism-{n}"));
        assert!(status(ldem_run(&d, dir.path(), n, false)).success());
        assert_same_run_folders(one.path(), dir.path());
    }
}

/// The processes whose parent is `parent` (the ranks `mpirun` started).
fn children(parent: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        // pid (comm) state ppid ...: comm may hold spaces, so read after its closing bracket
        let ppid = stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.split_whitespace().nth(1))
            .and_then(|p| p.parse::<u32>().ok());
        if ppid == Some(parent) {
            out.push(pid);
        }
    }
    out
}

/// Sends SIGINT to every rank of `mpirun` once `out/history.csv` has 20 rows (Ctrl-C in a
/// terminal reaches each process of the job the same way); waits for the job's end.
fn interrupt_ranks(mut job: Child, out: &Path) -> ExitStatus {
    let start = Instant::now();
    loop {
        let rows =
            std::fs::read_to_string(out.join("history.csv")).map_or(0, |t| t.lines().count());
        if rows > 20 || start.elapsed() > Duration::from_secs(60) {
            break;
        }
        if let Some(s) = job.try_wait().expect("wait") {
            return s;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    for pid in children(job.id()) {
        let _ = Command::new("kill")
            .args(["-INT", &pid.to_string()])
            .status();
    }
    job.wait().expect("wait")
}

#[test]
fn resume_under_mpirun_2_after_an_interrupt_equals_the_run_that_never_stopped() {
    let d = deck("tiny_disk.toml");
    let one = Scratch::new("mpi-whole");
    assert!(status(ldem_run(&d, one.path(), 0, false)).success());
    let cut = Scratch::new("mpi-cut");
    let job = ldem_run(&d, cut.path(), 2, false)
        .spawn()
        .expect("mpirun starts");
    let s = interrupt_ranks(job, cut.path());
    assert!(!s.success(), "the run was interrupted (exit {s:?})");
    let summary = std::fs::read_to_string(cut.join("summary.json")).expect("summary.json");
    assert!(
        summary.contains("\"stopped_by\": \"interrupt\""),
        "{summary}"
    );
    // in pieces: rank 0's in checkpoint.bin, rank 1's beside it (the first checkpoint's slot)
    assert!(
        cut.path()
            .join(ldem::format::files::CHECKPOINT_FILE)
            .is_file()
            && ldem::format::files::checkpoint_piece_path(cut.path(), 1, 1).is_file(),
        "a checkpoint was left, a piece per process"
    );
    assert!(status(ldem_run(&d, cut.path(), 2, true)).success());
    assert_same_run_folders(one.path(), cut.path());
}
