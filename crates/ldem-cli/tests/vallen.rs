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
