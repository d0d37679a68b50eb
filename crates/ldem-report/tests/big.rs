//! Timing of a paper-sized run folder: about a million bars, 100 000 bar events and 400 000 rows
//! of sensor signals. Run with `cargo test -p ldem-report --release --test big -- --ignored --nocapture`.

mod common;

use common::*;
use ldem_report::{report, ReportOptions};
use std::time::Instant;

#[test]
#[ignore]
fn paper_sized_run_draws_in_seconds() {
    let dir = temp_dir("big");
    let t0 = Instant::now();
    let (nodes, bars) = write_run(
        &dir,
        &Spec {
            title: "paper-sized synthetic beam".into(),
            modules: [168, 20, 20],
            damage_events: 80_000,
            rupture_events: 20_000,
            sensor_rows: 400_000,
            history_rows: 4_000,
            snapshots: 5,
            strength: 1.0,
            with_ae: true,
        },
    );
    eprintln!(
        "wrote a run folder of {} nodes, {} bars in {:.1} s",
        nodes,
        bars,
        t0.elapsed().as_secs_f64()
    );
    let t1 = Instant::now();
    let out = report(&dir, &ReportOptions::default()).unwrap();
    let secs = t1.elapsed().as_secs_f64();
    eprintln!(
        "report: {} figures in {:.2} s; problems: {:?}",
        out.figures.len(),
        secs,
        out.problems
    );
    for f in &out.figures {
        let png = std::fs::metadata(&f.png).unwrap().len();
        let svg = f
            .svg
            .as_ref()
            .map(|s| std::fs::metadata(s).unwrap().len())
            .unwrap_or(0);
        eprintln!(
            "  {:<24} png {:>7.0} kB  svg {:>7.0} kB",
            f.name,
            png as f64 / 1e3,
            svg as f64 / 1e3
        );
    }
    eprintln!(
        "report.html {:.1} MB",
        std::fs::metadata(&out.html).unwrap().len() as f64 / 1e6
    );
    assert!(bars > 900_000);
    // the fixture holds every file (snapshots, AE), so every figure is drawn
    assert_eq!(out.figures.len(), ldem_report::FIGURES.len());
    assert!(secs < 30.0, "drawing took {:.1} s", secs);
}
