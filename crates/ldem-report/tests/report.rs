//! The report on synthetic run folders: every figure is drawn, decodes as a PNG of the stated
//! size and is not blank; the page embeds the figures and the summary; `compare` draws every
//! run; a damaged run folder gives clear messages and still draws the rest.

mod common;

use common::*;
use ldem_report::{compare, report, ReportError, ReportOptions, FIGURES};
use std::collections::HashSet;
use std::path::Path;

/// Decodes a PNG into (width, height, RGB bytes).
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(
        std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {}", path.display(), e)),
    );
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Distinct colours inside the central part of the image (where the plot area is).
fn colours_inside(w: u32, h: u32, rgb: &[u8]) -> HashSet<[u8; 3]> {
    let mut set = HashSet::new();
    for y in (h / 8)..(h * 7 / 8) {
        for x in (w / 8)..(w * 7 / 8) {
            let i = 3 * (y * w + x) as usize;
            set.insert([rgb[i], rgb[i + 1], rgb[i + 2]]);
        }
    }
    set
}

fn has_colour(rgb: &[u8], c: [u8; 3]) -> bool {
    rgb.chunks_exact(3).any(|p| p == c)
}

#[test]
fn tiny_run_draws_every_figure_and_the_page() {
    let dir = temp_dir("tiny");
    write_run(&dir, &Spec::tiny("Notched beam, synthetic"));
    let opts = ReportOptions::default();
    let out = report(&dir, &opts).unwrap();
    assert!(
        out.problems.is_empty(),
        "unexpected problems: {:?}",
        out.problems
    );
    let names: Vec<&str> = out.figures.iter().map(|f| f.name.as_str()).collect();
    for n in FIGURES {
        assert!(
            names.contains(&n),
            "figure {} not drawn (drawn: {:?})",
            n,
            names
        );
    }
    // and nothing else, in the order of the page
    assert_eq!(names, FIGURES);
    for f in &out.figures {
        assert!(f.png.exists(), "{}", f.png.display());
        let svg = f.svg.as_ref().unwrap();
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(
            text.starts_with("<svg") && text.contains("</svg>"),
            "{}",
            svg.display()
        );
        let (w, h, rgb) = decode(&f.png);
        assert_eq!((w, h), (opts.width, opts.height), "{}", f.png.display());
        let c = colours_inside(w, h, &rgb);
        assert!(c.len() > 1, "{} is blank inside", f.png.display());
        assert!(
            c.len() > 4,
            "{} has only {} colours inside",
            f.png.display(),
            c.len()
        );
        assert!(!f.title.is_empty() && !f.caption.is_empty());
    }
    // the page: every figure embedded, the summary and model values shown
    let html = std::fs::read_to_string(&out.html).unwrap();
    assert_eq!(out.html, dir.join("report.html"));
    assert_eq!(
        html.matches("src=\"data:image/png;base64,").count(),
        out.figures.len()
    );
    for f in &out.figures {
        assert!(html.contains(&format!("id=\"{}\"", f.name)));
        assert!(
            html.contains(&ldem_report_html_escape(&f.title)),
            "{}",
            f.title
        );
    }
    assert!(
        !html.contains("src=\"plots/"),
        "images must be embedded, not linked"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(html.contains("channels.top.peak_force_n"));
    let peak = summary
        .pointer("/channels/top/peak_force_n")
        .unwrap()
        .as_f64()
        .unwrap();
    assert!(
        html.contains(&ldem_report_value(peak)),
        "peak force {} not in the page",
        peak
    );
    assert!(html.contains("energy.balance_error") && html.contains("0.0123"));
    assert!(html.contains(">20000<"), "steps");
    assert!(html.contains("material.normal.kr") && html.contains("18.9"));
    assert!(html.contains("material.diagonal.l_cr_m") && html.contains("0.0613"));
    assert!(html.contains("Notched beam, synthetic"));
    // embedded data decodes back to the PNG on disk
    let f0 = &out.figures[0];
    let start = html.find("base64,").unwrap() + 7;
    let end = start + html[start..].find('"').unwrap();
    use base64::Engine;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(&html[start..end])
        .unwrap();
    assert_eq!(bytes, std::fs::read(&f0.png).unwrap());

    // the damage state shows damaged and broken bars in their two colours
    let fin = out
        .figures
        .iter()
        .find(|f| f.name == "damage_state_final")
        .unwrap();
    let (_, _, rgb) = decode(&fin.png);
    assert!(has_colour(&rgb, [255, 140, 0]), "no damaged-bar colour");
    assert!(has_colour(&rgb, [200, 0, 0]), "no broken-bar colour");

    // a second report over the same folder replaces the figures
    let again = report(&dir, &opts).unwrap();
    assert_eq!(again.figures.len(), out.figures.len());
}

fn ldem_report_html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// How the page prints a number (six significant digits).
fn ldem_report_value(v: f64) -> String {
    let a = v.abs();
    let d = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
    let s = format!("{:.*}", d, v);
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[test]
fn compare_draws_every_run() {
    let root = temp_dir("compare");
    let a = root.join("run_a");
    let b = root.join("run_b");
    write_run(
        &a,
        &Spec {
            strength: 1.0,
            ..Spec::tiny("Precompression 0 MPa")
        },
    );
    write_run(
        &b,
        &Spec {
            strength: 1.4,
            with_ae: false,
            ..Spec::tiny("Precompression 3 MPa")
        },
    );
    let out_dir = root.join("cmp");
    let out = compare(&[a.clone(), b.clone()], &out_dir, &ReportOptions::default()).unwrap();
    assert!(out.problems.is_empty(), "{:?}", out.problems);
    assert_eq!(out.html, out_dir.join("report.html"));
    let names: Vec<&str> = out.figures.iter().map(|f| f.name.as_str()).collect();
    for n in [
        "load_displacement",
        "energy_balance",
        "ae_signals",
        "critical_strain_time",
        "damage_state_final",
        "events_cumulative",
    ] {
        assert!(names.contains(&n), "{} missing from {:?}", n, names);
        let svg =
            std::fs::read_to_string(out_dir.join("plots").join(format!("{}.svg", n))).unwrap();
        assert!(
            svg.contains("Precompression 0 MPa"),
            "{}: first run's label missing",
            n
        );
        assert!(
            svg.contains("Precompression 3 MPa"),
            "{}: second run's label missing",
            n
        );
        // both runs' colours in the PNG (the damage state uses the state colours)
        if n == "damage_state_final" {
            continue;
        }
        let (_, _, rgb) = decode(&out_dir.join("plots").join(format!("{}.png", n)));
        assert!(
            has_colour(&rgb, [31, 119, 180]) && has_colour(&rgb, [214, 39, 40]),
            "{}: a run's colour is missing",
            n
        );
    }
    // one location figure per run
    assert!(names.contains(&"damage_locations_1") && names.contains(&"damage_locations_2"));
    let html = std::fs::read_to_string(&out.html).unwrap();
    assert!(html.contains("Precompression 0 MPa") && html.contains("Precompression 3 MPa"));
    // the summary table has one column per run
    assert!(html.contains("<th>Precompression 0 MPa</th><th>Precompression 3 MPa</th>"));
    // the runs' own folders are left alone
    assert!(!a.join("report.html").exists());
}

#[test]
fn damaged_run_folder_gives_clear_messages_and_draws_the_rest() {
    let dir = temp_dir("damaged");
    write_run(
        &dir,
        &Spec {
            with_ae: false,
            ..Spec::tiny("cut short")
        },
    );
    std::fs::remove_file(dir.join("history.csv")).unwrap();
    // cut events.csv in the middle of a line, as a run killed while writing would
    let ev = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let lines: Vec<&str> = ev.lines().collect();
    let keep = 123; // header + 121 rows + half of the next
    let mut cut = lines[..keep - 1].join("\n");
    cut.push('\n');
    cut.push_str(&lines[keep - 1][..lines[keep - 1].len() / 2]);
    std::fs::write(dir.join("events.csv"), cut).unwrap();
    // and one snapshot file lost
    std::fs::remove_file(dir.join("snapshots/snap_0002.vtu")).unwrap();

    let out = report(&dir, &ReportOptions::default()).unwrap();
    let p = out.problems.join("\n");
    assert!(p.contains("history.csv missing"), "{}", p);
    assert!(p.contains("no load–displacement figure"), "{}", p);
    assert!(p.contains("no energy-balance figure"), "{}", p);
    assert!(
        p.contains("events.csv truncated at line 123: drew the 121 rows before"),
        "{}",
        p
    );
    assert!(p.contains("snapshot files that are missing"), "{}", p);
    let names: Vec<&str> = out.figures.iter().map(|f| f.name.as_str()).collect();
    assert!(!names.contains(&"load_displacement") && !names.contains(&"energy_balance"));
    for n in [
        "ae_signals",
        "critical_strain_time",
        "damage_locations",
        "damage_coordinate_time",
        "damage_state_final",
        "events_cumulative",
    ] {
        assert!(
            names.contains(&n),
            "{} should still be drawn: {:?}",
            n,
            names
        );
    }
    let html = std::fs::read_to_string(&out.html).unwrap();
    assert!(html.contains("Problems met") && html.contains("history.csv missing"));
}

#[test]
fn ae_files_with_only_their_header_say_they_have_no_rows() {
    let dir = temp_dir("ae_header_only");
    write_run(&dir, &Spec::tiny("no hit yet"));
    // an AE analysis cut short before its first hit: each table holds only its header
    for f in ["hits.csv", "cumulative.csv", "bvalue_time.csv"] {
        let path = dir.join("ae").join(f);
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, format!("{}\n", text.lines().next().unwrap())).unwrap();
    }
    let out = report(&dir, &ReportOptions::default()).unwrap();
    assert_eq!(
        out.problems,
        [
            "ae/cumulative.csv has no rows: no cumulative-hits or hit-energy figure",
            "ae/hits.csv has no rows: no hit-amplitude figure",
            "ae/hits.csv has no rows: no amplitude-distribution figure",
            "ae/bvalue_time.csv has no rows: no b-value figure",
            "ae/hits.csv has no rows: no RA–AF figure",
        ]
    );
    let names: Vec<&str> = out.figures.iter().map(|f| f.name.as_str()).collect();
    let from_ae = [
        "ae_cumulative_hits",
        "ae_cumulative_energy",
        "ae_amplitude_time",
        "ae_amplitude_distribution",
        "ae_bvalue",
        "ae_ra_af",
    ];
    for n in FIGURES {
        assert_eq!(
            names.contains(&n),
            !from_ae.contains(&n),
            "{} (drawn: {:?})",
            n,
            names
        );
    }
    let html = std::fs::read_to_string(&out.html).unwrap();
    assert!(html.contains("ae/hits.csv has no rows"));
}

#[test]
fn an_empty_folder_draws_nothing_but_says_why() {
    let dir = temp_dir("empty");
    let out = report(&dir, &ReportOptions::default()).unwrap();
    assert!(out.figures.is_empty());
    let p = out.problems.join("\n");
    for f in [
        "summary.json missing",
        "model.json missing",
        "history.csv missing",
        "events.csv missing",
        "sensors.csv missing",
        "snapshots.pvd missing",
    ] {
        assert!(p.contains(f), "{} not said in {}", f, p);
    }
    assert!(out.html.exists());
}

#[test]
fn a_missing_folder_is_an_error() {
    let e = report(
        Path::new("/nonexistent/ldem/run"),
        &ReportOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, ReportError::RunDirMissing(_)));
    assert!(e.to_string().contains("/nonexistent/ldem/run"));
    let e = compare(&[], Path::new("/tmp"), &ReportOptions::default()).unwrap_err();
    assert!(matches!(e, ReportError::NoRuns));
}

#[test]
fn the_channel_option_picks_the_boundary() {
    let dir = temp_dir("channel");
    write_run(
        &dir,
        &Spec {
            with_ae: false,
            snapshots: 2,
            ..Spec::tiny("channel")
        },
    );
    let out = report(
        &dir,
        &ReportOptions {
            channel: Some("bottom".into()),
            svg: false,
            ..Default::default()
        },
    )
    .unwrap();
    let f = out
        .figures
        .iter()
        .find(|f| f.name == "load_displacement")
        .unwrap();
    assert!(f.caption.contains("'bottom'"), "{}", f.caption);
    assert!(f.svg.is_none() && !dir.join("plots/load_displacement.svg").exists());
    let out = report(
        &dir,
        &ReportOptions {
            channel: Some("nope".into()),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        out.problems
            .iter()
            .any(|p| p.contains("\"nope\"") && p.contains("top")),
        "{:?}",
        out.problems
    );
}

/// The RA–AF dividing line takes its slope from `options.ra_af_slope` of `ae/ae_summary.json`
/// (the fixture's 2e10), else from the classes of the hits; an `ae_summary.json` of a newer major
/// format version is a problem, and its slope is not used.
#[test]
fn the_ra_af_line_takes_its_slope_from_the_ae_summary() {
    let dir = temp_dir("ra_af_slope");
    write_run(
        &dir,
        &Spec {
            snapshots: 2,
            ..Spec::tiny("slope")
        },
    );
    let opts = ReportOptions {
        svg: false,
        ..Default::default()
    };
    let caption = || {
        let out = report(&dir, &opts).unwrap();
        let f = out.figures.iter().find(|f| f.name == "ae_ra_af").unwrap();
        (f.caption.clone(), out.problems)
    };
    let (given, problems) = caption();
    assert!(problems.is_empty(), "{problems:?}");
    assert!(
        given.contains("k = 2.000e10 Hz per (s/unit), from ae/ae_summary.json"),
        "{given}"
    );
    let summary = dir.join("ae/ae_summary.json");
    std::fs::write(&summary, "{\"format_version\": \"1.0\", \"options\": {}}").unwrap();
    let (classes, _) = caption();
    assert!(
        classes.contains("from the classes of ae/hits.csv"),
        "{classes}"
    );
    std::fs::write(
        &summary,
        "{\"format_version\": \"2.0\", \"options\": {\"ra_af_slope\": 2e10}}",
    )
    .unwrap();
    let (newer, problems) = caption();
    assert!(newer.contains("from the classes of ae/hits.csv"), "{newer}");
    assert!(
        problems
            .iter()
            .any(|p| p.starts_with("ae/ae_summary.json is of format version 2.0")),
        "{problems:?}"
    );
}
