//! `analyze_run` on synthetic run folders written in a temporary directory.

use std::fmt::Write as _;
use std::fs;
use std::path::Path;

use ldem_ae::analyze::{analyze_run, AnalyzeOptions};
use ldem_scratch::Scratch;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn temp_run(name: &str) -> Scratch {
    Scratch::new(&format!("ae-test-{name}"))
}

const FS: f64 = 2e6; // a 0.5 µs solver step
const BURSTS_MS: [f64; 5] = [3.0, 4.0, 5.0, 6.0, 7.0];
const AMPS: [f64; 5] = [1.0, 0.5, 0.2, 0.8, 0.3];

/// Two sensors, 10 ms at 2 MHz: uniform noise ±1e-3 m/s², and the same five decaying 100 kHz
/// bursts (1 ms apart, much more than HDT + HLT + burst length) on both, the second sensor's
/// 20 µs later and half as strong.
fn write_sensors(dir: &Path) {
    let mut rng = Pcg64::seed_from_u64(3);
    let n = 20_000;
    let mut s = String::from("time_s,S1,S2\n");
    for i in 0..n {
        let t = (i + 1) as f64 / FS;
        let mut a = [rng.gen_range(-1e-3..1e-3), rng.gen_range(-1e-3..1e-3)];
        for (k, delay, gain) in [(0usize, 0.0, 1.0), (1, 20e-6, 0.5)] {
            for (&tb, &amp) in BURSTS_MS.iter().zip(&AMPS) {
                let tau = t - (tb * 1e-3 + delay);
                if (0.0..400e-6).contains(&tau) {
                    a[k] += gain
                        * amp
                        * (-tau / 20e-6).exp()
                        * (2.0 * std::f64::consts::PI * 1e5 * tau).sin();
                }
            }
        }
        writeln!(s, "{t:.7e},{:.6e},{:.6e}", a[0], a[1]).unwrap();
    }
    fs::write(dir.join("sensors.csv"), s).unwrap();
}

fn write_events(dir: &Path) {
    // First damage at 2.5 ms (the automatic threshold uses the noise before it); three AE
    // events: two bars together at 2.5 ms, one far away at 2.502 ms, two bars at 6 ms.
    let s = "time_s,t_norm,bar,kind,type,x_m,y_m,z_m,critical_strain,energy_j\n\
             2.5e-3,0.25,10,damage,normal,0.10,0.05,0.0,1.7e-4,1e-6\n\
             2.503e-3,0.2503,11,damage,diagonal,0.104,0.05,0.0,1.7e-4,2e-6\n\
             2.502e-3,0.2502,40,damage,normal,0.30,0.05,0.0,1.7e-4,4e-6\n\
             6.0e-3,0.6,10,rupture,normal,0.10,0.05,0.0,1.7e-4,8e-6\n\
             6.001e-3,0.6001,12,rupture,normal,0.101,0.052,0.0,1.7e-4,1e-5\n";
    fs::write(dir.join("events.csv"), s).unwrap();
}

const FILES: [(&str, &str); 4] = [
    ("hits.csv", "sensor,hit,time_s,amplitude,amplitude_db,rise_time_s,duration_s,counts,energy,signal_strength,rms,ra,af_hz,class,threshold"),
    ("bvalue_time.csv", "source,window_end_time_s,b,sigma,n"),
    ("cumulative.csv", "time_s,source,cumulative_hits,cumulative_energy"),
    ("catalogue_events.csv", "event,time_s,x_m,y_m,z_m,bars,energy_j,magnitude"),
];

#[test]
fn full_run_folder() {
    let dir = temp_run("full");
    write_sensors(&dir);
    write_events(&dir);
    // the raw signal: this test is of the detector and its thresholds; every bar event enters
    // the catalogue: it is of the clustering too
    let opts = AnalyzeOptions {
        bvalue_window: 3,
        bvalue_step: 1,
        band_hz: None,
        catalogue_kinds: ldem_ae::catalogue::KindFilter::All,
        ..AnalyzeOptions::default()
    };
    let s = analyze_run(&dir, &opts).unwrap();
    assert!(s.missing_inputs.is_empty());
    for (f, header) in FILES {
        let text = fs::read_to_string(dir.join("ae").join(f)).unwrap();
        assert_eq!(text.lines().next(), Some(header), "{f}");
    }
    assert!(dir.join("ae/ae_summary.json").is_file());

    // Five bursts per sensor → five hits each; automatic threshold = 2 × peak noise before the
    // first event, i.e. at most 2e-3 m/s² and at least 2 × (a peak of ~5000 uniform samples in
    // ±1e-3, > 0.99e-3 with overwhelming probability) — well below the weakest burst (0.1).
    assert_eq!(s.sensors.len(), 2);
    for sensor in &s.sensors {
        assert_eq!(sensor.hits, 5, "{}", sensor.name);
        assert_eq!(sensor.threshold_source, "automatic");
        assert!(
            sensor.threshold > 1.98e-3 && sensor.threshold <= 2e-3,
            "{}",
            sensor.threshold
        );
        assert_eq!(sensor.noise_end_time_s, Some(2.5e-3));
        assert_eq!(sensor.ra_af.tensile + sensor.ra_af.shear, 5);
    }
    // hits.csv: 10 rows; the hit times are the burst onsets to within 2 samples (the first
    // sample of a sine burst above 2e-3 is its 1st or 2nd: sin(2π·1e5·0.5 µs)·A ≈ 0.31 A).
    let hits = fs::read_to_string(dir.join("ae/hits.csv")).unwrap();
    let rows: Vec<Vec<String>> = hits
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 10);
    for (k, r) in rows.iter().filter(|r| r[0] == "S1").enumerate() {
        let t: f64 = r[2].parse().unwrap();
        assert!(
            (t - BURSTS_MS[k] * 1e-3).abs() <= 2.0 / FS,
            "hit {k} at {t}"
        );
        // Amplitude ≈ A·(peak of e^(−t/τ) sin) — within 20 % of A (the first crest, at 2.5 µs,
        // is e^(−0.125) ≈ 0.88 of A) plus noise.
        let a: f64 = r[3].parse().unwrap();
        assert!((a / AMPS[k] - 0.88).abs() < 0.05, "amplitude {a}");
        assert!(r[13] == "tensile" || r[13] == "shear");
    }
    // Catalogue: 5 bar events → 3 clustered events (R = 1 cm, T = 10 µs).
    let cat = s.catalogue.as_ref().unwrap();
    assert_eq!((cat.bar_events, cat.clustered_events), (5, 3));
    let ce = fs::read_to_string(dir.join("ae/catalogue_events.csv")).unwrap();
    assert_eq!(ce.lines().count(), 4);
    // cumulative.csv: one row per hit (10) and per clustered event (3).
    let cu = fs::read_to_string(dir.join("ae/cumulative.csv")).unwrap();
    assert_eq!(cu.lines().count(), 1 + 10 + 3);
    // bvalue_time.csv has windows of 3 hits: some rows for the sensors.
    let bt = fs::read_to_string(dir.join("ae/bvalue_time.csv")).unwrap();
    assert!(bt.lines().skip(1).any(|l| l.starts_with("S1,")), "{bt}");
    // The summary JSON states units.
    let j: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("ae/ae_summary.json")).unwrap()).unwrap();
    assert_eq!(j["units"]["amplitude"], "m/s^2");
    assert_eq!(j["units"]["energy"], "(m/s^2)^2 s");
    assert_eq!(j["sensors"][0]["hits"], 5);
    assert_eq!(j["catalogue"]["clustered_events"], 3);
}

#[test]
fn sensitivity_turns_features_into_volts_and_threshold_can_be_given() {
    let dir = temp_run("volts");
    write_sensors(&dir);
    // 0.01 V per m/s² and a given threshold of 0.01 m/s² (= 1e-4 V).
    let opts = AnalyzeOptions {
        sensitivity_v_per_ms2: Some(0.01),
        threshold: Some(0.01),
        ..AnalyzeOptions::default()
    };
    let s = analyze_run(&dir, &opts).unwrap();
    assert_eq!(s.missing_inputs, vec!["events.csv".to_string()]);
    assert_eq!(s.units["amplitude"], "V");
    assert_eq!(s.units["energy"], "eu (1e-14 V^2 s)");
    // Threshold scaled exactly by the sensitivity (one multiplication: 1e-15 relative).
    assert!((s.sensors[0].threshold - 1e-4).abs() < 1e-19);
    assert_eq!(s.sensors[0].threshold_source, "given");
    assert_eq!(s.sensors[0].hits, 5);
    // Amplitudes in V: 0.01 × (≈ 0.88 m/s² for the first burst).
    let hits = fs::read_to_string(dir.join("ae/hits.csv")).unwrap();
    let first: Vec<&str> = hits.lines().nth(1).unwrap().split(',').collect();
    let a: f64 = first[3].parse().unwrap();
    assert!((a / 0.01 - 0.88).abs() < 0.05, "{a}");
    // No events: the catalogue file has only its header.
    let ce = fs::read_to_string(dir.join("ae/catalogue_events.csv")).unwrap();
    assert_eq!(ce.lines().count(), 1);
}

#[test]
fn events_only_and_nothing_at_all() {
    let dir = temp_run("events-only");
    write_events(&dir);
    let s = analyze_run(&dir, &AnalyzeOptions::default()).unwrap();
    assert_eq!(s.missing_inputs, vec!["sensors.csv".to_string()]);
    assert!(s.sensors.is_empty());
    for (f, _) in FILES {
        assert!(dir.join("ae").join(f).is_file(), "{f}");
    }
    let empty = temp_run("empty");
    assert!(analyze_run(&empty, &AnalyzeOptions::default()).is_err());
    // A malformed events.csv names the file, line and column.
    fs::write(
        empty.join("events.csv"),
        "time_s,bar,kind,x_m,y_m,z_m,energy_j\n0.1,1,explosion,0,0,0,1\n",
    )
    .unwrap();
    let e = analyze_run(&empty, &AnalyzeOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("events.csv") && e.contains("line 2") && e.contains("kind"),
        "{e}"
    );
}

/// The acquisition band removes a structure's vibration. Five 100 kHz bursts (amplitudes 0.2–1)
/// ride on a 2 kHz vibration of amplitude 5 that starts with the record, as a specimen rings
/// under its loading: on the raw signal the threshold (from the noise window, which holds the
/// vibration) lies above every burst and the vibration itself makes the hits; through the default
/// 20 kHz – 1 MHz band (the 2 kHz vibration is attenuated by (2/20)^4 = 1e-4) the five bursts
/// are exactly the five hits, each within 5 µs of its onset (the band-pass's group delay at 100
/// kHz is about 3 µs).
#[test]
fn the_band_removes_the_structural_vibration() {
    let dir = temp_run("band");
    let mut s = String::from("time_s,S1\n");
    let n = 20_000;
    for i in 0..n {
        let t = (i + 1) as f64 / FS;
        let mut a = 5.0 * (2.0 * std::f64::consts::PI * 2e3 * t).sin();
        for (&tb, &amp) in BURSTS_MS.iter().zip(&AMPS) {
            let tau = t - tb * 1e-3;
            if (0.0..400e-6).contains(&tau) {
                a += amp * (-tau / 20e-6).exp() * (2.0 * std::f64::consts::PI * 1e5 * tau).sin();
            }
        }
        writeln!(s, "{t:.7e},{a:.9e}").unwrap();
    }
    fs::write(dir.join("sensors.csv"), s).unwrap();
    write_events(&dir);
    let raw = analyze_run(
        &dir,
        &AnalyzeOptions {
            band_hz: None,
            ..AnalyzeOptions::default()
        },
    )
    .unwrap();
    let filtered = analyze_run(&dir, &AnalyzeOptions::default()).unwrap();
    println!(
        "raw: {} hits, threshold {:.3e}; filtered ({}): {} hits, threshold {:.3e}",
        raw.sensors[0].hits,
        raw.sensors[0].threshold,
        filtered.sensors[0].filter,
        filtered.sensors[0].hits,
        filtered.sensors[0].threshold
    );
    assert_ne!(raw.sensors[0].hits, 5);
    assert_eq!(filtered.sensors[0].hits, 5);
    let hits = fs::read_to_string(dir.join("ae/hits.csv")).unwrap();
    for (k, line) in hits.lines().skip(1).enumerate() {
        let t: f64 = line.split(',').nth(2).unwrap().parse().unwrap();
        assert!((t - BURSTS_MS[k] * 1e-3).abs() < 5e-6, "hit {k} at {t}");
    }
}

/// A run folder whose `sensors.csv` and `events.csv` were cut in the middle of a row is
/// analysed from their complete rows, with a warning naming each (issue 13, 8).
#[test]
fn a_run_cut_short_is_analysed_with_a_warning() {
    let dir = temp_run("cut");
    write_sensors(&dir);
    write_events(&dir);
    for f in ["sensors.csv", "events.csv"] {
        let mut text = fs::read_to_string(dir.join(f)).unwrap();
        text.push_str("9.9e-3,0.0");
        fs::write(dir.join(f), text).unwrap();
    }
    let opts = AnalyzeOptions {
        band_hz: None,
        ..AnalyzeOptions::default()
    };
    let s = analyze_run(&dir, &opts).unwrap();
    assert_eq!(s.warnings.len(), 2, "{:?}", s.warnings);
    assert!(s.warnings.iter().all(|w| w.contains("partial last row")));
    assert_eq!(s.sensors[0].samples, 20_000);
    assert_eq!(s.sensors[0].hits, 5);
}

/// Location from the hits (`hitevents`): four sensors at the corners of a 200 mm square (from
/// model.json, as ldem writes it) record one burst each, arriving at `t0 + d_i/c` from a source
/// at (50, 120) mm at t0 = 3 ms with c = 4 000 m/s, all of one amplitude (so the threshold
/// crossing lags each onset by the same fraction of a sample). The four hits make one event,
/// located in 2-D within 1 mm of the source and matched with the catalogue event there (the
/// catalogue holds the ruptures by default: the damage event 2 ms before is not in it).
#[test]
fn hits_of_four_sensors_locate_their_source() {
    let dir = temp_run("locate");
    let sensors: [[f64; 2]; 4] = [[0.0, 0.0], [0.2, 0.0], [0.0, 0.2], [0.2, 0.2]];
    let (src, t0, c): ([f64; 2], f64, f64) = ([0.05, 0.12], 3e-3, 4000.0);
    let model = serde_json::json!({
        "p_wave_speed_m_per_s": c,
        "sensors": sensors.iter().enumerate().map(|(k, p)| serde_json::json!({
            "name": format!("S{}", k + 1), "position_m": [p[0], p[1], 0.0],
        })).collect::<Vec<_>>(),
    });
    fs::write(dir.join("model.json"), model.to_string()).unwrap();
    let arrivals: Vec<f64> = sensors
        .iter()
        .map(|p| t0 + ((p[0] - src[0]).powi(2) + (p[1] - src[1]).powi(2)).sqrt() / c)
        .collect();
    let mut s = String::from("time_s,S1,S2,S3,S4\n");
    for i in 0..20_000 {
        let t = (i + 1) as f64 / FS;
        s += &format!("{t:.7e}");
        for &ta in &arrivals {
            let tau = t - ta;
            let a = if (0.0..200e-6).contains(&tau) {
                (-tau / 20e-6).exp() * (2.0 * std::f64::consts::PI * 1e5 * tau).sin()
            } else {
                0.0
            };
            s += &format!(",{a:.9e}");
        }
        s.push('\n');
    }
    fs::write(dir.join("sensors.csv"), s).unwrap();
    let events = format!(
        "time_s,t_norm,bar,kind,type,x_m,y_m,z_m,critical_strain,energy_j\n\
         1.0e-3,0.1,1,damage,normal,0.15,0.15,0.0,1.7e-4,1e-6\n\
         {t0},0.3,2,rupture,normal,{},{},0.0,1.7e-4,1e-5\n",
        src[0], src[1]
    );
    fs::write(dir.join("events.csv"), events).unwrap();
    let opts = AnalyzeOptions {
        band_hz: None,
        threshold: Some(0.05),
        ..AnalyzeOptions::default()
    };
    let s = analyze_run(&dir, &opts).unwrap();
    let l = s.location.unwrap();
    println!("{l:?}");
    assert_eq!(
        (l.dimension, l.hit_events, l.located, l.matched),
        (2, 1, 1, 1)
    );
    assert!(l.error_median_m.unwrap() < 1e-3, "{:?}", l.error_median_m);
    let rows = fs::read_to_string(dir.join("ae/located_events.csv")).unwrap();
    let row: Vec<&str> = rows.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[5], "4");
    assert_eq!(
        row[7], "1",
        "the catalogue's one rupture event, at the source"
    );
}

/// The share of the counting bound (one hit per HDT + HLT after the first hit), and its
/// warning. Five separate bursts in 10 ms fill 5 × 150 µs of the 7 ms after the first (at
/// 3 ms): a share of 0.107, within 1e-3 (a hit starts within 5 µs of its burst), and no warning.
/// A continuous emission fills more than a quarter: bursts at random times, 16 per millisecond
/// on average for 20 ms, each ringing longer than the time to the next. There the floating
/// threshold makes hits at a rate near the bound, whatever the bursts' rate, and the analysis
/// says so once, naming the sensor.
#[test]
fn a_hit_count_near_its_counting_bound_is_flagged() {
    let dir = temp_run("bound");
    write_sensors(&dir);
    write_events(&dir);
    let s = analyze_run(&dir, &AnalyzeOptions::default()).unwrap();
    let expected = 5.0 * 150e-6 / (10e-3 - 3e-3);
    for sensor in &s.sensors {
        assert!(
            (sensor.counting_bound_share - expected).abs() < 1e-3,
            "{sensor:?}"
        );
    }
    assert!(
        !s.warnings.iter().any(|w| w.contains("HDT + HLT")),
        "{:?}",
        s.warnings
    );

    let dense = temp_run("bound-dense");
    let mut rng = Pcg64::seed_from_u64(7);
    let n = 40_000;
    let onsets: Vec<(f64, f64)> = (0..320)
        .map(|_| (rng.gen_range(1e-3..20e-3), rng.gen_range(0.1..1.0)))
        .collect();
    let mut text = String::from("time_s,S1\n");
    for i in 0..n {
        let t = (i + 1) as f64 / FS;
        let mut a: f64 = rng.gen_range(-1e-3..1e-3);
        for &(tb, amp) in &onsets {
            let tau = t - tb;
            if (0.0..400e-6).contains(&tau) {
                a += amp * (-tau / 80e-6).exp() * (2.0 * std::f64::consts::PI * 1e5 * tau).sin();
            }
        }
        writeln!(text, "{t:.7e},{a:.6e}").unwrap();
    }
    fs::write(dense.join("sensors.csv"), text).unwrap();
    let s = analyze_run(&dense, &AnalyzeOptions::default()).unwrap();
    let share = s.sensors[0].counting_bound_share;
    println!("{} hits, share {share:.3}", s.sensors[0].hits);
    assert!(share > ldem_ae::analyze::SATURATED_SHARE, "share {share}");
    let flagged: Vec<_> = s
        .warnings
        .iter()
        .filter(|w| w.contains("HDT + HLT"))
        .collect();
    assert!(
        flagged.len() == 1 && flagged[0].starts_with("S1:"),
        "{:?}",
        s.warnings
    );
}
