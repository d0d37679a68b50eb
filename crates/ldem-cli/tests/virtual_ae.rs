//! `ldem ae analyze RUN_DIR --time-scale F` (issue 36): a prism with three weak bars that break
//! one at a time, 2.7 ms apart, its AE synthesised at laboratory time.

mod common;

use common::*;
use serde_json::Value;

/// A prism of 4 × 4 × 8 modules pulled slowly, three of its bars weaker (ε_p × 0.3, 0.45, 0.6):
/// they break at 5.8, 8.5 and 11.3 ms, alone, and the run stops before the rest fails.
const WEAK_BARS: &str = include_str!("../../ldem/tests/decks/weak_bars.toml");

/// A folder `to` holding the files of `run` an analysis reads (its own `ae/` apart).
fn inputs_of(run: &std::path::Path, to: &std::path::Path) -> std::path::PathBuf {
    std::fs::create_dir_all(to).unwrap();
    for file in [
        "deck.toml",
        "events.csv",
        "sensors.csv",
        "model.json",
        "summary.json",
    ] {
        std::fs::copy(run.join(file), to.join(file)).unwrap();
    }
    to.to_path_buf()
}

fn summary(run: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(run.join("ae/ae_summary.json")).unwrap()).unwrap()
}

fn column(run: &std::path::Path, file: &str, col: &str) -> Vec<f64> {
    let t = ldem::format::read_csv(&run.join("ae"), file, &["sensor", "class", "source"], &[]);
    t.table.unwrap().col(col).unwrap().to_vec()
}

/// At `F = 1` and `F = 50` (no noise, a given threshold of 50 m/s², some 8 times below the
/// waves' peaks): `synthesis` names the three ruptures and clusters and the Green's functions'
/// length (40 dB at D_f = 5000 s⁻¹ take 2 ln 100 / D_f = 1.84 ms; at least that, at most 20 ms);
/// each cluster is at 50 times its time; each sensor has the same hits at both, each at the
/// same delay from its cluster (within a sample): the waves are the same, moved.
#[test]
fn the_ruptures_are_placed_at_the_time_scale_and_keep_their_waves() {
    let scratch = tmp("virtual-ae");
    let deck = write_deck(scratch.path(), WEAK_BARS);
    let run = scratch.join("run");
    assert_ok(&ldem_run(&deck, &run, &["--no-report"]));
    let events = std::fs::read_to_string(run.join("events.csv")).unwrap();
    assert_eq!(events.matches(",rupture,").count(), 3, "{events}");
    let mut at = Vec::new();
    for f in ["1", "50"] {
        let copy = inputs_of(&run, &scratch.join(format!("run-{f}")));
        let c = copy.to_str().unwrap();
        let args = [
            "ae",
            "analyze",
            c,
            "--time-scale",
            f,
            "--noise-rms",
            "0",
            "--threshold",
            "50",
        ];
        assert_ok(&ldem(&args));
        at.push(copy);
    }
    let (one, fifty) = (&at[0], &at[1]);
    let s = summary(fifty);
    let syn = &s["synthesis"];
    assert_eq!(syn["time_scale"], 50.0);
    assert_eq!(syn["sources"], 3);
    assert_eq!(syn["clusters"], 3);
    assert_eq!(syn["noise_from"], "given");
    let g = syn["green_function_s"].as_f64().unwrap();
    assert!((1.84e-3..=0.02).contains(&g), "{g}");
    let (c1, c50) = (
        column(one, "catalogue_events.csv", "time_s"),
        column(fifty, "catalogue_events.csv", "time_s"),
    );
    assert_eq!(c1.len(), 3);
    for (a, b) in c1.iter().zip(&c50) {
        assert!((b - 50.0 * a).abs() <= 1e-12 * b, "{a} {b}");
    }
    let (h1, h50) = (
        column(one, "hits.csv", "time_s"),
        column(fifty, "hits.csv", "time_s"),
    );
    assert!(h1.len() >= 6, "two sensors, three bursts: {h1:?}");
    assert_eq!(h1.len(), h50.len());
    let dt = 1.0
        / summary(one)["sensors"][0]["sample_rate_hz"]
            .as_f64()
            .unwrap();
    // the delay from the nearest cluster (a rupture's wave starts at its damage event, before the
    // rupture the catalogue dates it by)
    let after = |t: f64, c: &[f64]| {
        let near = c
            .iter()
            .min_by(|x, y| (t - **x).abs().total_cmp(&(t - **y).abs()));
        t - near.unwrap()
    };
    for (a, b) in h1.iter().zip(&h50) {
        let (d1, d50) = (after(*a, &c1), after(*b, &c50));
        assert!(
            (d1 - d50).abs() <= 1.01 * dt,
            "hit {a} / {b}: delays {d1}, {d50}"
        );
    }
    // a time scale below 1, or one whose records would not fit, is refused
    let c = one.to_str().unwrap();
    assert_refused(
        &ldem(&["ae", "analyze", c, "--time-scale", "0.5"]),
        &["--time-scale", "at least 1"],
    );
    assert_refused(
        &ldem(&["ae", "analyze", c, "--time-scale", "1e6"]),
        &["--time-scale", "samples"],
    );
}

/// The deck's `[acquisition] time_scale` makes the analysis of `ldem run` the synthesised one,
/// which the report's AE figures name;
/// a time scale below 1, and a noise without a time scale, are refused naming the key.
#[test]
fn the_decks_time_scale_is_the_runs_analysis() {
    let scratch = tmp("virtual-ae-deck");
    let text = format!("{WEAK_BARS}\n[acquisition]\ntime_scale = 20.0\nnoise_rms = 0.01\n");
    let deck = write_deck(scratch.path(), &text);
    let run = scratch.join("run");
    assert_ok(&ldem_run(&deck, &run, &[]));
    let s = summary(&run);
    assert_eq!(s["synthesis"]["time_scale"], 20.0);
    assert_eq!(s["synthesis"]["noise_rms"][0], 0.01);
    // the report's AE figures say which record they show
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(html.contains("synthesised at laboratory time (three weak bars at time scale 20"));
    for (bad, key) in [
        (
            "[acquisition]\ntime_scale = 0.5\n",
            "acquisition.time_scale",
        ),
        ("[acquisition]\nnoise_rms = 0.1\n", "acquisition.noise_rms"),
    ] {
        let deck = write_deck(scratch.path(), &format!("{WEAK_BARS}\n{bad}"));
        assert_refused(&ldem(&["check", deck.to_str().unwrap()]), &[key]);
    }
}

/// The hits of `run`'s `ae/hits.csv` of two counts or more: sensor, time, amplitude.
fn hits(run: &std::path::Path) -> Vec<(String, f64, f64)> {
    let t = ldem::format::read_csv(&run.join("ae"), "hits.csv", &["sensor", "class"], &[]);
    let t = t.table.unwrap();
    let (s, time) = (t.text("sensor").unwrap(), t.col("time_s").unwrap());
    let (amp, counts) = (t.col("amplitude").unwrap(), t.col("counts").unwrap());
    (0..t.rows)
        .filter(|&i| counts[i] >= 2.0)
        .map(|i| (s[i].clone(), time[i], amp[i]))
        .collect()
}

/// Test 3 of issue 36: where the emission does not overlap (three bars breaking alone, 2.7 ms
/// apart, a prism pulled at 0.5 mm/s), the record synthesised at `F` = 1 against the direct one,
/// both analysed with the defaults: the same hits of two counts or more (3 and 3 per sensor; the
/// synthesised record has besides a hit of one count, a lone peak of a coda, as a laboratory's
/// front-end filter would drop), each within two samples of the direct one (measured: 0 to 2),
/// and the median ratio of their amplitudes within 0.8–1.25 (measured 0.93; each 0.68–1.07).
/// The sources are the bars' forces as the run had them.
#[test]
fn where_the_emission_does_not_overlap_the_synthesised_hits_are_the_direct_ones() {
    let scratch = tmp("virtual-ae-direct");
    let deck = write_deck(scratch.path(), WEAK_BARS);
    let run = scratch.join("run");
    assert_ok(&ldem_run(&deck, &run, &["--no-report"]));
    let synth = inputs_of(&run, &scratch.join("synth"));
    let (r, s) = (run.to_str().unwrap(), synth.to_str().unwrap());
    assert_ok(&ldem(&["ae", "analyze", r]));
    assert_ok(&ldem(&["ae", "analyze", s, "--time-scale", "1"]));
    let (direct, synthesised) = (hits(&run), hits(&synth));
    let (nd, ns) = (direct.len() as f64, synthesised.len() as f64);
    assert!(
        (nd - ns).abs() <= 0.1 * nd,
        "{nd} direct hits, {ns} synthesised"
    );
    let dt = 1.0
        / summary(&run)["sensors"][0]["sample_rate_hz"]
            .as_f64()
            .unwrap();
    let mut ratios = Vec::new();
    for (sensor, t, a) in &direct {
        let nearest = (synthesised.iter())
            .filter(|h| h.0 == *sensor)
            .min_by(|x, y| (x.1 - t).abs().total_cmp(&(y.1 - t).abs()))
            .unwrap();
        assert!(
            (nearest.1 - t).abs() <= 2.01 * dt,
            "{sensor} at {t}: {nearest:?}"
        );
        ratios.push(nearest.2 / a);
    }
    assert_eq!(ratios.len(), 6, "three bursts on each sensor");
    ratios.sort_by(f64::total_cmp);
    let median = 0.5 * (ratios[2] + ratios[3]);
    assert!(
        (0.8..=1.25).contains(&median),
        "amplitude ratios {ratios:?}"
    );
}
