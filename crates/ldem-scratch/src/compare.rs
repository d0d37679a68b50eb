//! Two run folders compared byte for byte (the tests of runs over several processes, issue 15):
//! every file but `summary.json`, whose wall time, throughput, threads and processes depend on
//! the machine and the launch, and are left out of its comparison.

use std::path::{Path, PathBuf};

/// Every file under `dir`, relative to it, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else if let Ok(rel) = p.strip_prefix(dir) {
                out.push(rel.to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// `summary.json` of `dir` without the keys that depend on the machine and the launch.
fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("summary.json parses");
    if let Some(o) = v.as_object_mut() {
        for k in [
            "wall_seconds",
            "bar_updates_per_second",
            "threads",
            "processes",
        ] {
            o.remove(k);
        }
    }
    v
}

/// Asserts that the run folders `a` and `b` hold the same files with the same bytes
/// (`summary.json` as said above).
///
/// # Panics
/// At the first difference, naming the file.
pub fn assert_same_run_folders(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    assert_eq!(
        fa,
        fb,
        "{} and {} hold different files",
        a.display(),
        b.display()
    );
    assert!(!fa.is_empty(), "{} is empty", a.display());
    for f in &fa {
        if f.as_os_str() == "summary.json" {
            assert_eq!(summary(a), summary(b), "summary.json differs");
            continue;
        }
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        assert!(
            x.is_ok() && x.ok() == y.ok(),
            "{} differs between {} and {}",
            f.display(),
            a.display(),
            b.display()
        );
    }
}
