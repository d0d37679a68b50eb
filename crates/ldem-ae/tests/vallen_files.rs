//! The Vallen files of vallenae's steel-plate example (tests/data/vallen_steel_plate, MIT
//! licence) read by `ldem_ae::vallen` against what vallenae reads from them
//! (`vallenae_files.json`, written by `vallenae_files.py` there): every hit of `sample.pridb`,
//! every record of `sample.tradb` (FLAC) and `sample_plain.tradb` (raw), the parametric records
//! and markers, the features of `sample.trfdb`; a status record and an unknown column converted
//! by hand; and hostile files refused with a message naming the file.

use ldem_ae::vallen::{pridb, tradb, trfdb};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/vallen_steel_plate")
}

fn expected() -> Value {
    let text = std::fs::read_to_string(dir().join("vallenae_files.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v}"))
}

/// `a` within `rel` of `b` (relative to `b`; exactly for 0).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// Every hit and every field: vallenae's `read_hits` in SI, to 1e-9 relative (both compute
/// raw × parameter × factor in double precision; the tolerance covers the order of the
/// products), the integers exactly.
#[test]
fn the_hits_of_the_pridb_are_vallenaes() {
    let exp = expected();
    let want = exp["hits"].as_array().unwrap();
    let got = pridb::read_hits(&dir().join("sample.pridb")).unwrap();
    assert_eq!(got.len(), want.len());
    for (h, w) in got.iter().zip(want) {
        let fields = [
            ("time_s", h.time_s),
            ("threshold_v", h.threshold_v),
            ("amplitude_v", h.amplitude_v),
            ("rise_time_s", h.rise_time_s),
            ("duration_s", h.duration_s),
            ("energy_eu", h.energy_eu),
            ("rms_v", h.rms_v),
            ("signal_strength_nvs", h.signal_strength_nvs),
        ];
        for (key, ours) in fields {
            assert!(
                close(ours, num(w, key), 1e-9),
                "hit {}: {key} {ours} vs {}",
                h.set_id,
                w[key]
            );
        }
        let ints = [
            ("set_id", h.set_id),
            ("channel", h.channel),
            ("param_id", h.param_id),
            ("counts", h.counts),
            ("trai", h.trai),
        ];
        for (key, ours) in ints {
            assert_eq!(ours, w[key].as_i64().unwrap(), "hit {}: {key}", h.set_id);
        }
    }
}

/// Every record of both `.tradb` files: its fields as vallenae reads them, its samples to
/// vallenae's float32 precision (vallenae scales the 16-bit values in float32: `TR_mV` rounded
/// to float32, a product and a quotient, each rounding by at most 2^-24, so 2^-22 of a sample
/// bounds the difference: every 997th sample and the largest within that, the sum within n ×
/// 2^-22 × the largest, the sum of squares within 1e-6 relative); and the FLAC and raw files give
/// the same samples, every one exactly.
#[test]
fn the_records_of_both_tradb_files_are_vallenaes_and_flac_equals_raw() {
    let exp = expected();
    let flac = tradb::read_records(&dir().join("sample.tradb"), true).unwrap();
    let raw = tradb::read_records(&dir().join("sample_plain.tradb"), true).unwrap();
    assert_eq!(flac, raw, "FLAC and raw records and samples");
    for (records, key) in [(&flac, "tradb"), (&raw, "tradb_plain")] {
        let want = exp[key].as_array().unwrap();
        assert_eq!(records.len(), want.len());
        for ((r, x), w) in records.iter().zip(want) {
            assert_eq!(r.trai, w["trai"].as_i64().unwrap());
            assert_eq!(r.channel, w["channel"].as_i64().unwrap());
            assert_eq!(r.samples as u64, w["samples"].as_u64().unwrap());
            assert_eq!(r.pretrigger, w["pretrigger"].as_i64().unwrap());
            assert_eq!(x.len(), r.samples);
            for (k, ours) in [
                ("time_s", r.time_s),
                ("samplerate_hz", r.samplerate_hz),
                ("threshold_v", r.threshold_v),
            ] {
                assert!(close(ours, num(w, k), 1e-9), "TRAI {}: {k}", r.trai);
            }
            let max = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let f32_step = 2f64.powi(-22);
            assert!(
                close(max, num(w, "max_abs_v"), f32_step),
                "TRAI {}: max",
                r.trai
            );
            let sum: f64 = x.iter().sum();
            assert!(
                (sum - num(w, "sum_v")).abs() <= x.len() as f64 * f32_step * max,
                "TRAI {}: sum",
                r.trai
            );
            let sq: f64 = x.iter().map(|v| v * v).sum();
            assert!(
                close(sq, num(w, "sum_squares_v2"), 1e-6),
                "TRAI {}: sum of squares",
                r.trai
            );
            let every = w["every_997th_v"].as_array().unwrap();
            for (i, v) in every.iter().enumerate() {
                let (ours, theirs) = (x[997 * i], v.as_f64().unwrap());
                assert!(
                    (ours - theirs).abs() <= f32_step * ours.abs(),
                    "TRAI {}: sample {}",
                    r.trai,
                    997 * i
                );
            }
        }
    }
}

/// The parametric records and markers of `sample.pridb` as vallenae reads them: times to 1e-9
/// (vallenae multiplies the ticks by 1e-7, ldem divides them by `TimeBase`), the rest exactly;
/// each marker's kind by its `SetType` as Vallen numbers them (4 label, 5 date, 6 section).
#[test]
fn the_parametric_records_and_markers_are_vallenaes() {
    let exp = expected();
    let file = pridb::read(&dir().join("sample.pridb")).unwrap();
    let want = exp["parametric"].as_array().unwrap();
    assert_eq!(file.parametric.len(), want.len());
    for (p, w) in file.parametric.iter().zip(want) {
        assert!(close(p.time_s, num(w, "time_s"), 1e-9), "{}", p.set_id);
        let ints = [
            ("set_id", p.set_id),
            ("param_id", p.param_id),
            ("status", p.status),
            ("pctd", p.pctd),
            ("pcta", p.pcta),
        ];
        for (key, ours) in ints {
            assert_eq!(
                ours,
                w[key].as_i64().unwrap(),
                "parametric {}: {key}",
                p.set_id
            );
        }
    }
    let want = exp["markers"].as_array().unwrap();
    assert_eq!(file.markers.len(), want.len());
    for (m, w) in file.markers.iter().zip(want) {
        assert_eq!(m.set_id, w["set_id"].as_i64().unwrap());
        assert_eq!(m.set_type, w["set_type"].as_i64().unwrap());
        let kind = ["label", "datetime", "section"][(m.set_type - 4) as usize];
        assert_eq!(m.kind, kind);
        assert!(close(m.time_s, num(w, "time_s"), 1e-9), "{}", m.set_id);
        assert_eq!(m.number, w["number"].as_i64(), "marker {}", m.set_id);
        assert_eq!(m.data, w["data"].as_str().unwrap());
    }
    // the hits read alone are the file's hits
    assert_eq!(
        file.hits,
        pridb::read_hits(&dir().join("sample.pridb")).unwrap()
    );
    assert!(file.status.is_empty(), "the sample has no status records");
}

/// A status record and an extra column added to a copy of `sample.pridb`, read in ldem's units
/// computed here from the file's own `ae_params` row 2 (ADC_µV 1.5222644109346688, ADC_TE
/// 9.269154336182668e-05, ADC_SS 0.0003044528590140462, read with sqlite3) and `ae_fieldinfo`
/// (RMS factor 0.0065536), to 1e-12: the unknown column is kept under its name, as an
/// integer, and the cascade fields of the hits are kept beside them.
#[test]
fn a_status_record_and_an_unknown_column_are_read_in_the_files_units() {
    let scratch = ldem_scratch::Scratch::new("vallen-status");
    let path = copy("sample.pridb", &scratch);
    spoil(
        &path,
        r#"alter table ae_data add column "Xtra" INT;
           insert into ae_data (SetID, SetType, Time, Chan, Status, ParamID, Thr, Eny, SS, RMS, Xtra)
           values (19, 3, 12345678, 1, 0, 2, 66, 1000, 2000, 300, 7);"#,
    );
    let file = pridb::read(&path).unwrap();
    let [s] = file.status.as_slice() else {
        panic!("one status record: {:?}", file.status)
    };
    let (adc_uv, adc_te, adc_ss) = (
        1.5222644109346688,
        9.269154336182668e-05,
        0.0003044528590140462,
    );
    assert_eq!((s.set_id, s.channel, s.param_id), (19, 1, 2));
    assert!(close(s.time_s, 1.2345678, 1e-12));
    assert!(close(s.threshold_v, 66.0 * adc_uv * 1e-6, 1e-12));
    assert!(close(s.energy_eu, 1000.0 * adc_te, 1e-12));
    assert!(close(s.signal_strength_nvs, 2000.0 * adc_ss, 1e-12));
    assert!(close(s.rms_v, 300.0 * 0.0065536 * adc_uv * 1e-6, 1e-12));
    assert_eq!(s.extra.get("Xtra"), Some(&serde_json::json!(7)));
    let h = &file.hits[0];
    assert_eq!(h.extra.get("CCnt"), Some(&serde_json::json!(2193)));
    assert!(h.extra.contains_key("CEny_eu") && h.extra.contains_key("CSS_nvs"));
    assert!(!h.extra.contains_key("Xtra"), "a null field is left out");
}

/// The features of `sample.trfdb` as vallenae reads them (in the file's units) times the
/// factor of each unit `trf_fieldinfo` names (kHz to Hz 1e3, mV to V 1e-3, µs to s 1e-6), to
/// 1e-12; `CTP`, a count, an integer.
#[test]
fn the_features_of_the_trfdb_are_vallenaes_in_si() {
    let exp = expected();
    let want = exp["trfdb"].as_array().unwrap();
    let got = trfdb::read(&dir().join("sample.trfdb")).unwrap();
    assert_eq!(got.len(), want.len());
    let keys = [
        ("FFT_CoG", "FFT_CoG_hz", 1e3),
        ("FFT_FoM", "FFT_FoM_hz", 1e3),
        ("PA", "PA_v", 1e-3),
        ("RT", "RT_s", 1e-6),
        ("Dur", "Dur_s", 1e-6),
        ("FI", "FI_hz", 1e3),
        ("FR", "FR_hz", 1e3),
        ("CTP", "CTP", 1.0),
    ];
    for (r, w) in got.iter().zip(want) {
        assert_eq!(r.trai, w["trai"].as_i64().unwrap());
        assert_eq!(r.features.len(), keys.len(), "{:?}", r.features);
        for (theirs, ours, factor) in keys {
            let v = r.features[ours].as_f64().unwrap();
            assert!(
                close(v, num(w, theirs) * factor, 1e-12),
                "TRAI {}: {ours}",
                r.trai
            );
        }
        assert!(r.features["CTP"].is_i64());
    }
}

/// A copy of a fixture in a scratch folder, to spoil.
fn copy(name: &str, scratch: &ldem_scratch::Scratch) -> PathBuf {
    let to = scratch.join(name);
    std::fs::copy(dir().join(name), &to).unwrap();
    let mut p = std::fs::metadata(&to).unwrap().permissions();
    #[allow(clippy::permissions_set_readonly_false)]
    p.set_readonly(false);
    std::fs::set_permissions(&to, p).unwrap();
    to
}

/// Runs `sql` on the database `path`.
fn spoil(path: &Path, sql: &str) {
    rusqlite::Connection::open(path)
        .unwrap()
        .execute_batch(sql)
        .unwrap();
}

/// A text file named `.pridb`, a `.pridb` without `ae_data`, a `.tradb` whose FLAC blob is cut
/// short, and one of an unknown `DataFormat`: each an error that names the file and the cause.
#[test]
fn hostile_files_are_refused_by_name() {
    let scratch = ldem_scratch::Scratch::new("vallen-hostile");
    let text = scratch.join("notes.pridb");
    std::fs::write(&text, "not a database, just some text\n".repeat(200)).unwrap();
    let e = pridb::read_hits(&text).unwrap_err().to_string();
    assert!(
        e.contains("notes.pridb") && e.contains("not a .pridb"),
        "{e}"
    );
    let no_data = copy("sample.pridb", &scratch);
    spoil(
        &no_data,
        "drop view view_ae_markers; drop view view_ae_data; drop table ae_data;",
    );
    let e = pridb::read_hits(&no_data).unwrap_err().to_string();
    assert!(
        e.contains("sample.pridb") && e.contains("table ae_data"),
        "{e}"
    );
    let cut = copy("sample.tradb", &scratch);
    spoil(
        &cut,
        "update tr_data set Data = substr(Data, 1, 2000) where TRAI = 2;",
    );
    let e = tradb::read_records(&cut, true).unwrap_err().to_string();
    assert!(
        e.contains("sample.tradb") && e.contains("TRAI 2") && e.contains("FLAC"),
        "{e}"
    );
    let unknown = copy("sample_plain.tradb", &scratch);
    spoil(
        &unknown,
        "update tr_data set DataFormat = 7 where TRAI = 3;",
    );
    let e = tradb::read_records(&unknown, true).unwrap_err().to_string();
    assert!(e.contains("TRAI 3") && e.contains("DataFormat 7"), "{e}");
    // the records' fields read without their samples, which are not decoded then
    assert_eq!(tradb::read_records(&unknown, false).unwrap().len(), 4);
}
