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
