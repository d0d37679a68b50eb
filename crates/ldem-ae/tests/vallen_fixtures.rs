//! The four real waveforms of `tests/data/vallen_steel_plate/` (see its README: vallenae's
//! example data, MIT licence) against the features and
//! picks that vallenae computed from them (`expected.json`), and loosely against the features the
//! acquisition hardware stored.

use std::path::PathBuf;

use ldem_ae::features::hit_features;
use ldem_ae::io::read_waveform_csv;
use ldem_ae::pickers;
use serde_json::Value;

fn fixture_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/vallen_steel_plate"
    ))
}

fn expected() -> Value {
    let text = std::fs::read_to_string(fixture_dir().join("expected.json")).expect("expected.json");
    serde_json::from_str(&text).expect("expected.json is JSON")
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("expected.json: `{key}` is not a number"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn features_match_vallenae() {
    let exp = expected();
    let waves = exp["waveforms"].as_object().expect("waveforms");
    assert_eq!(waves.len(), 4, "the fixture has four waveforms");
    for (file, e) in waves {
        let w = read_waveform_csv(&fixture_dir().join(file)).unwrap();
        let x = &w.channel(None).unwrap().samples;
        let fs = f(e, "sample_rate_hz");
        assert_eq!(
            x.len() as u64,
            e["samples"].as_u64().unwrap(),
            "{file}: samples"
        );
        // The sample rate comes from the time column (printed with 8 significant digits): it
        // must agree with the stated 5 MHz to 1e-9 relative (the CSV's rounding is far smaller
        // than one sample over the record).
        assert!(
            rel(w.sample_rate_hz, fs) < 1e-9,
            "{file}: fs {}",
            w.sample_rate_hz
        );
        let thr = f(e, "threshold_v");
        // Use the stated 5 MHz, as vallenae did.
        let h = hit_features(x, fs, thr).unwrap();
        let v = &e["vallenae"];
        // 1e-4 relative, as the issue asks: vallenae stores float32 results (its energy is
        // printed as 27995096.0, a float32 value), so its last digits differ from our f64 sums
        // by up to ~1.5e-7 relative (measured). 1e-4 catches a wrong unit, scale or fs, but not
        // a change of the summation range (summing only between the first and last crossing
        // changes SS by 4e-5..7e-5 and energy by 2e-7..5e-7): the next test guards that.
        let pairs = [
            ("peak_amplitude_v", h.amplitude),
            ("energy_eu", h.energy_eu()),
            ("signal_strength_nvs", h.signal_strength_nvs()),
            ("rms_v", h.rms),
        ];
        for (key, ours) in pairs {
            let r = rel(ours, f(v, key));
            assert!(
                r < 1e-4,
                "{file}: {key} ours {ours} vallenae {} rel {r:e}",
                f(v, key)
            );
        }
        // dB_AE is a logarithm of the amplitude: 1e-4 relative of A is 8.7e-4 dB; 1e-3 dB.
        assert!(
            (h.amplitude_db - f(v, "peak_amplitude_db")).abs() < 1e-3,
            "{file}: dB"
        );
        // Indices and counts are integers: exact.
        assert_eq!(
            h.first_crossing_index as u64,
            v["first_threshold_crossing_index"].as_u64().unwrap(),
            "{file}: first crossing"
        );
        assert_eq!(h.counts, v["counts"].as_u64().unwrap(), "{file}: counts");
        // Times: within one sample (0.2 µs); our values are in fact exact multiples of 1/fs.
        let dt = 1.0 / fs;
        for (key, ours) in [("rise_time_s", h.rise_time_s), ("duration_s", h.duration_s)] {
            assert!(
                (ours - f(v, key)).abs() <= dt,
                "{file}: {key} ours {ours} vallenae {}",
                f(v, key)
            );
        }

        // Hardware: the AE system computes its features on the hit as it saw it: from its own
        // threshold crossing to the end of the hit (DDT 250 µs), on the raw ADC samples before
        // the export to volts, with its own rounding of the amplitude. So energy and signal
        // strength differ from the whole-waveform values in the 4th-5th digit, counts by a few
        // (crossings in the 500 pre-trigger samples and after the hit's end are counted by
        // vallenae only), amplitude by less than one ADC step. Loose tolerances: 2e-2 relative
        // for amplitude, energy and signal strength, 2 % for counts, 1 µs for rise time and
        // duration — loose enough for those systematic differences, tight enough to catch a
        // wrong unit or definition (a factor 1e3 or 2).
        let hw = &e["hardware"];
        assert!(
            rel(h.amplitude, f(hw, "amplitude_v")) < 2e-2,
            "{file}: hw amplitude"
        );
        assert!(
            rel(h.energy_eu(), f(hw, "energy_eu")) < 2e-2,
            "{file}: hw energy"
        );
        assert!(
            rel(h.signal_strength_nvs(), f(hw, "signal_strength_nvs")) < 2e-2,
            "{file}: hw SS"
        );
        assert!(
            rel(h.counts as f64, f(hw, "counts")) < 2e-2,
            "{file}: hw counts"
        );
        assert!(
            (h.rise_time_s - f(hw, "rise_time_s")).abs() < 1e-6,
            "{file}: hw rise time"
        );
        assert!(
            (h.duration_s - f(hw, "duration_s")).abs() < 1e-6,
            "{file}: hw duration"
        );
    }
}

#[test]
fn signal_strength_is_over_the_whole_waveform() {
    // Guards the summation range: our whole-waveform signal strength agrees with vallenae's to
    // better than 1e-7 relative (measured: at most 9.8e-8, the float32 rounding of vallenae's
    // result), so 1e-6 has a margin of 10; summing only from the first to the last threshold
    // crossing leaves out the pre-trigger noise (~3 µV) and is 4e-5 to 7e-5 low, i.e. at least
    // 40 × that tolerance. (Energy cannot tell the two apart: its difference, 2e-7..5e-7, is
    // comparable to the float32 rounding.)
    let exp = expected();
    for (file, e) in exp["waveforms"].as_object().unwrap() {
        let w = read_waveform_csv(&fixture_dir().join(file)).unwrap();
        let x = &w.channel(None).unwrap().samples;
        let fs = f(e, "sample_rate_hz");
        let h = hit_features(x, fs, f(e, "threshold_v")).unwrap();
        let want = f(&e["vallenae"], "signal_strength_nvs");
        let inner = ldem_ae::features::signal_strength(
            &x[h.first_crossing_index..=h.last_crossing_index],
            fs,
        ) * 1e9;
        assert!(rel(h.signal_strength_nvs(), want) < 1e-6, "{file}");
        assert!(rel(inner, want) > 1e-5, "{file}");
    }
}

#[test]
fn pickers_match_vallenae_on_first_5000_samples() {
    let exp = expected();
    for (file, e) in exp["waveforms"].as_object().unwrap() {
        let w = read_waveform_csv(&fixture_dir().join(file)).unwrap();
        let x = &w.channel(None).unwrap().samples[..5000];
        let p = &e["pickers_first_5000"];
        let want = |k: &str| p[k].as_u64().unwrap() as usize;
        // Indices exactly, as the issue asks.
        assert_eq!(
            pickers::hinkley(x, 5.0).unwrap().index,
            want("hinkley_alpha5"),
            "{file}"
        );
        assert_eq!(
            pickers::hinkley(x, 10.0).unwrap().index,
            want("hinkley_alpha10"),
            "{file}"
        );
        assert_eq!(pickers::aic(x).unwrap().index, want("aic"), "{file}");
        assert_eq!(
            pickers::energy_ratio(x, 100).unwrap().index,
            want("energy_ratio_L100"),
            "{file}"
        );
        assert_eq!(
            pickers::modified_energy_ratio(x, 100).unwrap().index,
            want("modified_energy_ratio_L100"),
            "{file}"
        );
    }
}
