//! `ldem ae read` of Vallen files (issue 35): the hits of a `.pridb` and the records of a
//! `.tradb` as JSON and CSV, and a record's samples as a waveform CSV that `ldem ae features`
//! reads, giving the features of vallenae's own export of that record.

mod common;

use common::*;
use serde_json::Value;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../ldem-ae/tests/data/vallen_steel_plate")
        .join(name)
}

fn json_of(args: &[&str]) -> Value {
    let out = ldem(args);
    assert_ok(&out);
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// The JSON of the `.pridb` lists its 4 hits with the keys; the `.tradb`'s JSON its 4
/// records in TRAI order, and with `--samples --trai 1` the samples of that record only.
#[test]
fn read_prints_the_hits_and_records_of_vallen_files() {
    let pridb = data("sample.pridb");
    let v = json_of(&["ae", "read", pridb.to_str().unwrap(), "--json"]);
    assert_eq!(v["kind"], "pridb");
    let hits = v["hits"].as_array().unwrap();
    assert_eq!(hits.len(), 4);
    for key in [
        "set_id",
        "time_s",
        "channel",
        "param_id",
        "threshold_v",
        "amplitude_v",
        "rise_time_s",
        "duration_s",
        "energy_eu",
        "rms_v",
        "signal_strength_nvs",
        "counts",
        "trai",
    ] {
        assert!(hits[0].get(key).is_some(), "{key}");
    }
    let tradb = data("sample.tradb");
    let v = json_of(&["ae", "read", tradb.to_str().unwrap(), "--json"]);
    let trais: Vec<i64> = v["records"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["trai"].as_i64().unwrap())
        .collect();
    assert_eq!(trais, [1, 2, 3, 4]);
    let one = json_of(&[
        "ae",
        "read",
        tradb.to_str().unwrap(),
        "--json",
        "--trai",
        "1",
        "--samples",
    ]);
    let records = one["records"].as_array().unwrap();
    assert_eq!(records.len(), 1);
    assert_eq!(records[0]["samples_v"].as_array().unwrap().len(), 98_960);
    let csv = ldem(&["ae", "read", pridb.to_str().unwrap()]);
    assert_ok(&csv);
    assert_eq!(
        String::from_utf8_lossy(&csv.stdout).lines().count(),
        5,
        "a header and 4 hits"
    );
    assert_refused(
        &ldem(&[
            "ae",
            "read",
            data("steel_plate_trai1.csv").to_str().unwrap(),
        ]),
        &["give a Vallen .pridb"],
    );
}

/// A record's samples written as CSV by `ldem ae read --samples` and vallenae's own export of
/// it (steel_plate_trai2.csv, float32 volts): `ldem ae features` gives the same counts and
/// first crossing, and the amplitude within vallenae's float32 rounding (2^-22, see
/// crates/ldem-ae/tests/vallen_files.rs).
#[test]
fn a_record_read_as_csv_has_the_features_of_vallenaes_export() {
    let dir = tmp("vallen-read");
    let tradb = data("sample.tradb");
    let out = ldem(&[
        "ae",
        "read",
        tradb.to_str().unwrap(),
        "--trai",
        "2",
        "--samples",
    ]);
    assert_ok(&out);
    let wave = dir.join("trai2.csv");
    std::fs::write(&wave, &out.stdout).unwrap();
    let features = |path: &str| {
        json_of(&[
            "ae",
            "features",
            path,
            "--threshold",
            "1.0046945112168813e-4",
            "--json",
        ])
    };
    let ours = features(wave.to_str().unwrap());
    let export = features(data("steel_plate_trai2.csv").to_str().unwrap());
    assert_eq!(ours["counts"], export["counts"]);
    assert_eq!(ours["first_crossing_index"], export["first_crossing_index"]);
    let (a, b) = (
        ours["amplitude"].as_f64().unwrap(),
        export["amplitude"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 2f64.powi(-22) * b, "{a} {b}");
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// `ldem ae features sample.tradb --json`, each record with its own threshold, against the
/// features vallenae computes from the same records (`vallenae_files.json`, "tradb_features")
/// and against those Vallen's software stored in `sample.trfdb`. vallenae holds the samples in
/// float32 and sums in float32: the amplitude within 2^-22 (its scaling, see vallen_files.rs),
/// energy, signal strength and RMS within 1e-6 relative (float32 sums of ~1e5 terms, measured
/// 5e-8); indices and counts exactly (a sample counts when it is at or above the threshold in
/// double precision; here the threshold is 33.0000025 ADC steps, and both float32 and float64
/// put the samples at 33 steps below it); rise time and duration exactly in samples. The
/// `.trfdb`'s peak amplitude is the same within 2^-22 (stored in float32), its rise time and
/// duration within 0.2 µs (one sample, stored in float32 µs).
#[test]
fn features_of_each_tradb_record_are_vallenaes_and_the_trfdbs() {
    let tradb = data("sample.tradb");
    let got = json_of(&["ae", "features", tradb.to_str().unwrap(), "--json"]);
    let got = got.as_array().unwrap();
    let text = std::fs::read_to_string(data("vallenae_files.json")).unwrap();
    let exp: Value = serde_json::from_str(&text).unwrap();
    let want = exp["tradb_features"].as_array().unwrap();
    let trf = exp["trfdb"].as_array().unwrap();
    assert_eq!(got.len(), 4);
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"));
    for (g, w) in got.iter().zip(want) {
        let trai = g["trai"].as_i64().unwrap();
        assert_eq!(trai, w["trai"].as_i64().unwrap());
        assert_eq!(f(g, "threshold"), f(w, "threshold_v"), "TRAI {trai}");
        assert!(close(f(g, "amplitude"), f(w, "amplitude"), 2f64.powi(-22)));
        for k in ["energy_eu", "signal_strength_nvs", "rms"] {
            assert!(close(f(g, k), f(w, k), 1e-6), "TRAI {trai}: {k}");
        }
        for k in ["counts", "first_crossing_index"] {
            assert_eq!(g[k].as_i64(), w[k].as_i64(), "TRAI {trai}: {k}");
        }
        let sample = 1.0 / 5e6;
        for k in ["rise_time_s", "duration_s"] {
            assert!(
                (f(g, k) - f(w, k)).abs() < 1e-3 * sample,
                "TRAI {trai}: {k}"
            );
        }
        let t = trf.iter().find(|t| t["trai"] == trai).unwrap();
        assert!(close(f(g, "amplitude"), 1e-3 * f(t, "PA"), 2f64.powi(-22)));
        assert!((f(g, "rise_time_s") - 1e-6 * f(t, "RT")).abs() <= sample);
        assert!((f(g, "duration_s") - 1e-6 * f(t, "Dur")).abs() <= sample);
    }
    // a given threshold replaces the records' own; a CSV table has a row per record
    let one = json_of(&[
        "ae",
        "features",
        tradb.to_str().unwrap(),
        "--trai",
        "2",
        "--threshold",
        "0.001",
        "--json",
    ]);
    assert_eq!(one[0]["threshold"], 0.001);
    assert!(one[0]["counts"].as_u64().unwrap() < want[1]["counts"].as_u64().unwrap());
    let csv = ldem(&["ae", "features", tradb.to_str().unwrap()]);
    assert_ok(&csv);
    assert_eq!(String::from_utf8_lossy(&csv.stdout).lines().count(), 5);
    assert_refused(
        &ldem(&[
            "ae",
            "features",
            data("steel_plate_trai1.csv").to_str().unwrap(),
        ]),
        &["--threshold"],
    );
}

/// The other records of the `.pridb` (its 9 parametric records, its 5 markers, no status) in
/// its JSON, a table of them as CSV, and the `.trfdb`'s features.
#[test]
fn read_prints_the_other_records_of_a_pridb_and_the_trfdb() {
    let pridb = data("sample.pridb");
    let v = json_of(&["ae", "read", pridb.to_str().unwrap(), "--json"]);
    assert_eq!(v["parametric"].as_array().unwrap().len(), 9);
    assert_eq!(v["markers"].as_array().unwrap().len(), 5);
    assert_eq!(v["status"].as_array().unwrap().len(), 0);
    let csv = ldem(&["ae", "read", pridb.to_str().unwrap(), "--table", "markers"]);
    assert_ok(&csv);
    let text = String::from_utf8_lossy(&csv.stdout).to_string();
    assert!(
        text.starts_with("set_id,set_type,kind,time_s,number,data\n"),
        "{text}"
    );
    assert!(text.contains("18,4,label,100.07,3,10:56 Suspend"), "{text}");
    let trf = json_of(&[
        "ae",
        "read",
        data("sample.trfdb").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(trf["kind"], "trfdb");
    assert_eq!(trf["features"][0]["CTP"], 11);
}

/// The steel plate's sensors (vallenae's `sample.vaex`, `ChannelPos`, m) and its wave speed
/// there (`Location Velocity` 5 km/s).
const PLATE_SENSORS: [(i64, f64, f64); 4] = [
    (1, 0.6, 0.6),
    (2, 0.15, 0.6),
    (3, 0.15, 0.15),
    (4, 0.6, 0.15),
];
const PLATE_SPEED: f64 = 5000.0;

/// The source of arrivals `(channel, time)` by brute force, independent of ldem's solver: the
/// point of a 0.5 mm grid over the plate (0–0.8 m) whose travel times leave the arrival times
/// the least spread (RMS about their mean, the origin time).
fn grid_source(arrivals: &[(i64, f64)]) -> (f64, f64) {
    let (mut best, mut at) = (f64::INFINITY, (0.0, 0.0));
    for i in 0..=1600 {
        for j in 0..=1600 {
            let (x, y) = (i as f64 * 5e-4, j as f64 * 5e-4);
            let r: Vec<f64> = (arrivals.iter())
                .map(|(c, t)| {
                    let s = PLATE_SENSORS.iter().find(|s| s.0 == *c).unwrap();
                    t - ((x - s.1).powi(2) + (y - s.2).powi(2)).sqrt() / PLATE_SPEED
                })
                .collect();
            let mean = r.iter().sum::<f64>() / r.len() as f64;
            let spread = r.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
            if spread < best {
                (best, at) = (spread, (x, y));
            }
        }
    }
    at
}

/// Test 5 of issue 35: `ldem ae analyze --pridb sample.pridb --tradb sample.tradb --sensors …
/// --speed 5000 --out DIR` writes the six tables of `ae/` and the AE figures with their page;
/// each channel is a sensor `ch<N>` with its one hit, whose features are those vallenae computes
/// from its transient record (the tolerances of the test above); the four hits make one
/// located event within 1 mm of the grid search's source (0.5 mm grid); the normalised time's
/// end is the last hit, or `--end-time`. Without the `.tradb` the features are the `.pridb`'s
/// (vallenae's `read_hits`, to 1e-9). `ldem report DIR` redraws its figures.
#[test]
fn analyze_writes_a_laboratory_tests_tables_and_figures() {
    let scratch = tmp("lab-analyze");
    let sensors = scratch.join("sensors.csv");
    let rows: String = (PLATE_SENSORS.iter())
        .map(|(c, x, y)| format!("{c},{x},{y}\n"))
        .collect();
    std::fs::write(&sensors, format!("channel,x_m,y_m\n{rows}")).unwrap();
    let out = scratch.join("lab");
    let (pridb, tradb) = (data("sample.pridb"), data("sample.tradb"));
    let args = |more: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["ae", "analyze", "--pridb", pridb.to_str().unwrap()]
            .iter()
            .map(|s| s.to_string())
            .collect();
        v.extend(more.iter().map(|s| s.to_string()));
        v
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        ldem(&a)
    };
    let o = out.to_str().unwrap();
    assert_ok(&run(args(&[
        "--tradb",
        tradb.to_str().unwrap(),
        "--sensors",
        sensors.to_str().unwrap(),
        "--speed",
        "5000",
        "--out",
        o,
    ])));
    for f in ldem_ae::analyze::OUTPUT_FILES {
        assert!(out.join("ae").join(f).is_file(), "ae/{f}");
    }
    for f in [
        "plots/ae_cumulative_hits.png",
        "plots/ae_ra_af.png",
        "report.html",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let text = std::fs::read_to_string(data("vallenae_files.json")).unwrap();
    let exp: Value = serde_json::from_str(&text).unwrap();
    let hits = ldem::format::read_csv(&out.join("ae"), "hits.csv", &["sensor", "class"], &[]);
    let hits = hits.table.unwrap();
    assert_eq!(hits.rows, 4);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("ae/ae_summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["laboratory"]["features_from"], "tradb");
    assert_eq!(summary["laboratory"]["end_time_s"], 3.9928143);
    let pri = exp["hits"].as_array().unwrap();
    let feats = exp["tradb_features"].as_array().unwrap();
    for row in 0..hits.rows {
        let sensor = &hits.text("sensor").unwrap()[row];
        let channel: i64 = sensor.strip_prefix("ch").unwrap().parse().unwrap();
        let hit = pri.iter().find(|h| h["channel"] == channel).unwrap();
        let f = feats.iter().find(|f| f["trai"] == hit["trai"]).unwrap();
        let col = |k: &str| hits.col(k).unwrap()[row];
        // vallenae multiplies the ticks by 1e-7, ldem divides them by TimeBase
        assert!(close(col("time_s"), hit["time_s"].as_f64().unwrap(), 1e-12));
        let amp = f["amplitude"].as_f64().unwrap();
        assert!(close(col("amplitude"), amp, 2f64.powi(-22)), "{sensor}");
        assert!(close(col("energy"), f["energy_eu"].as_f64().unwrap(), 1e-6));
        assert_eq!(col("counts"), f["counts"].as_f64().unwrap());
    }
    let located = ldem::format::read_csv(&out.join("ae"), "located_events.csv", &[], &[]);
    let located = located.table.unwrap();
    assert_eq!(located.rows, 1, "the four hits are one event");
    let arrivals: Vec<(i64, f64)> = (pri.iter())
        .map(|h| {
            (
                h["channel"].as_i64().unwrap(),
                h["time_s"].as_f64().unwrap(),
            )
        })
        .collect();
    let (gx, gy) = grid_source(&arrivals);
    let (x, y) = (
        located.col("x_m").unwrap()[0],
        located.col("y_m").unwrap()[0],
    );
    assert!(
        ((x - gx).powi(2) + (y - gy).powi(2)).sqrt() < 1e-3,
        "located ({x}, {y}), grid ({gx}, {gy})"
    );
    // the .pridb's own features, and a given end of the test
    let bare = scratch.join("bare");
    assert_ok(&run(args(&[
        "--end-time",
        "10",
        "--out",
        bare.to_str().unwrap(),
    ])));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(bare.join("ae/ae_summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["laboratory"]["features_from"], "pridb");
    assert_eq!(summary["laboratory"]["end_time_s"], 10.0);
    let hits = ldem::format::read_csv(&bare.join("ae"), "hits.csv", &["sensor", "class"], &[]);
    let hits = hits.table.unwrap();
    for row in 0..hits.rows {
        let channel: i64 = hits.text("sensor").unwrap()[row][2..].parse().unwrap();
        let hit = pri.iter().find(|h| h["channel"] == channel).unwrap();
        let amp = hit["amplitude_v"].as_f64().unwrap();
        assert!(close(hits.col("amplitude").unwrap()[row], amp, 1e-9));
    }
    assert_ok(&ldem(&["report", bare.to_str().unwrap()]));
    // locating needs the wave speed
    assert_refused(
        &run(args(&[
            "--sensors",
            sensors.to_str().unwrap(),
            "--out",
            scratch.join("no-speed").to_str().unwrap(),
        ])),
        &["--speed"],
    );
}

/// The demo deck with an acquisition on both sensors: 0.01 V per m/s², a 100 µs pretrigger and
/// 500 µs records.
fn demo_with_acquisition() -> String {
    let demo = include_str!("../../../examples/demo.toml");
    let acq = "acquisition = { sensitivity = 0.01, pretrigger = 1e-4, record_length = 5e-4 }";
    demo.replace(
        "at = [0.15, 0.075, 0.009375]",
        &format!("at = [0.15, 0.075, 0.009375]\n{acq}"),
    )
    .replace(
        "at = [0.0, 0.075, 0.009375]",
        &format!("at = [0.0, 0.075, 0.009375]\n{acq}"),
    )
}

/// Test 3 of issue 35: a run of the demo with sensors, analysed with no band-pass (so that the
/// filtered signal is the recorded one, in volts through the sensitivity): `ae/hits.pridb`
/// read back by ldem's reader has `ae/hits.csv`'s hits, each on the channel its label marker
/// names, its time within half a tick of the file's `TimeBase`, its amplitude and threshold
/// within half an `ADC_µV` step (the channel's largest / (2³¹ − 1), bounded here by the largest
/// of all hits), its energy within
/// 2⁻⁴⁰ of the largest, its counts exactly; `ae/hits.tradb` holds one record per hit, 500 µs
/// long from 100 µs before it, whose samples are `sensors.csv`'s × 0.01 V per m/s² within half
/// a 16-bit step (`TR_mV`, the record's largest |sample| / 32 767), none clipped.
#[test]
fn a_runs_hits_and_records_export_as_vallen_files() {
    let scratch = tmp("vallen-export");
    let deck = write_deck(scratch.path(), &demo_with_acquisition());
    let run = scratch.join("run");
    assert_ok(&ldem_run(&deck, &run, &[]));
    let r = run.to_str().unwrap();
    assert_ok(&ldem(&["ae", "analyze", r, "--no-band"]));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("ae/ae_summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["signal_unit"], "V");
    assert_eq!(summary["sensitivity_v_per_ms2"], 0.01);
    let file = ldem_ae::vallen::pridb::read(&run.join("ae/hits.pridb")).unwrap();
    let channel_of = |sensor: &str| -> i64 {
        let m = (file.markers.iter())
            .find(|m| m.data.ends_with(&format!("= sensor {sensor}")))
            .unwrap_or_else(|| panic!("no label of {sensor}: {:?}", file.markers));
        m.data["channel ".len()..]
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let csv = ldem::format::read_csv(&run.join("ae"), "hits.csv", &["sensor", "class"], &[]);
    let csv = csv.table.unwrap();
    assert!(csv.rows > 10, "the demo's sensors have hits: {}", csv.rows);
    assert_eq!(file.hits.len(), csv.rows);
    let tick = 1e-7; // TimeBase 10 MHz, above the demo's 1.3 MHz sampling
    let largest = |k: &str| {
        csv.col(k)
            .unwrap()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    let (amp_step, te_step) = (
        largest("amplitude") / (2f64.powi(31) - 1.0),
        largest("energy") / 2f64.powi(40),
    );
    let sensors = csv.text("sensor").unwrap();
    for (row, sensor) in sensors.iter().enumerate() {
        let col = |k: &str| csv.col(k).unwrap()[row];
        let c = channel_of(sensor);
        let h = (file.hits.iter())
            .filter(|h| h.channel == c)
            .min_by(|a, b| {
                ((a.time_s - col("time_s")).abs()).total_cmp(&(b.time_s - col("time_s")).abs())
            })
            .unwrap();
        assert!(
            (h.time_s - col("time_s")).abs() <= 0.5 * tick + 1e-15,
            "row {row}"
        );
        assert!((h.amplitude_v - col("amplitude")).abs() <= 0.5 * amp_step * 1.0001);
        assert!((h.threshold_v - col("threshold")).abs() <= 0.5 * amp_step * 1.0001);
        assert!(
            (h.energy_eu - col("energy")).abs() <= te_step * 1.0001,
            "row {row}"
        );
        assert!((h.rise_time_s - col("rise_time_s")).abs() <= 0.5 * tick + 1e-15);
        assert_eq!(h.counts as f64, col("counts"));
    }
    // the records against the recorded signal
    let waves = ldem_ae::io::read_waveform_csv(&run.join("sensors.csv")).unwrap();
    let records = ldem_ae::vallen::tradb::read_records(&run.join("ae/hits.tradb"), true).unwrap();
    assert_eq!(records.len(), file.hits.len());
    let fs = waves.sample_rate_hz;
    for (rec, volts) in &records {
        let name = &waves.channels[rec.channel as usize - 1].name;
        let signal = &waves.channel(Some(name)).unwrap().samples;
        let at = waves.time_s.partition_point(|t| *t < rec.time_s - 0.5 / fs);
        assert_eq!(
            rec.pretrigger as usize,
            ((1e-4 * fs).round() as usize).min(at)
        );
        let want_len =
            ((5e-4 * fs).round() as usize).min(signal.len() - (at - rec.pretrigger as usize));
        assert_eq!(volts.len(), want_len, "TRAI {}", rec.trai);
        let from = at - rec.pretrigger as usize;
        let own: Vec<f64> = signal[from..from + volts.len()]
            .iter()
            .map(|a| 0.01 * a)
            .collect();
        let top = volts.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let half_step = 0.5 * top / 32767.0 * 1.0001;
        for (i, (v, w)) in volts.iter().zip(&own).enumerate() {
            assert!(
                (v - w).abs() <= half_step,
                "TRAI {} sample {i}: {v} vs {w}",
                rec.trai
            );
        }
    }
}

/// A sensitivity on one sensor of two, and a pretrigger longer than the record: each refused
/// naming its key.
#[test]
fn acquisition_keys_are_checked() {
    let scratch = tmp("vallen-acquisition");
    let demo = include_str!("../../../examples/demo.toml");
    let one = demo.replace(
        "at = [0.15, 0.075, 0.009375]",
        "at = [0.15, 0.075, 0.009375]\nacquisition = { sensitivity = 0.01 }",
    );
    let deck = write_deck(scratch.path(), &one);
    assert_refused(
        &ldem(&["check", deck.to_str().unwrap()]),
        &[
            "sensor[1].acquisition.sensitivity",
            "every sensor or to none",
        ],
    );
    let long = demo.replace(
        "at = [0.15, 0.075, 0.009375]",
        "at = [0.15, 0.075, 0.009375]\nacquisition = { pretrigger = 1e-3, record_length = 5e-4 }",
    );
    let deck = write_deck(scratch.path(), &long);
    assert_refused(
        &ldem(&["check", deck.to_str().unwrap()]),
        &[
            "sensor[0].acquisition.pretrigger",
            "shorter than record_length",
        ],
    );
}

/// `ldem report --compare RUN_DIR LAB.pridb --out DIR`: the laboratory test is analysed into
/// `DIR/lab-sample/` (its features from the `.tradb` beside it), and the AE figures draw both,
/// each series labelled with its test, the time of each over its own end (the demo's 0.02 s
/// run and the plate's 4 s test on one axis), with the amplitude distribution and b-values.
#[test]
fn report_compare_puts_a_laboratory_test_beside_a_run() {
    let scratch = tmp("vallen-compare");
    let run = scratch.join("run");
    let deck = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/demo.toml");
    assert_ok(&ldem_run(&deck, &run, &[]));
    let out = scratch.join("cmp");
    let pridb = data("sample.pridb");
    let done = ldem(&[
        "report",
        "--compare",
        run.to_str().unwrap(),
        pridb.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_ok(&done);
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("lab-sample/ae/ae_summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["laboratory"]["features_from"], "tradb");
    for (figure, axis) in [
        ("ae_cumulative_hits", "normalised time"),
        ("ae_cumulative_energy", "normalised time"),
        ("ae_amplitude_time", "normalised time"),
        ("ae_amplitude_distribution", "dB_AE re 1 uV"),
    ] {
        let svg = std::fs::read_to_string(out.join(format!("plots/{figure}.svg"))).unwrap();
        assert!(svg.contains(axis), "{figure}: {axis}");
        assert!(svg.contains("laboratory: sample.pridb: ch1"), "{figure}");
        assert!(svg.contains("Demo: coarse Brazilian disk: S1"), "{figure}");
    }
    // alone, a .pridb is not a run folder
    assert_refused(
        &ldem(&["report", pridb.to_str().unwrap()]),
        &["--compare", "ldem ae analyze --pridb"],
    );
}
