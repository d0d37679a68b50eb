//! Hit detection in a continuous signal: bursts in noise, HDT, HLT, maximum duration, and the
//! floating threshold in a continuous emission.

use ldem_ae::hits::{detect_hits, Floating, HitEnd, HitParams};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

const FS: f64 = 1e6; // 1 MHz: 1 µs per sample, so times below read as sample counts.

fn params(threshold: f64, hdt: usize, hlt: usize, max: usize) -> HitParams {
    HitParams {
        floating: None,
        threshold,
        hdt_s: hdt as f64 / FS,
        hlt_s: hlt as f64 / FS,
        max_duration_s: max as f64 / FS,
        pdt_s: None,
    }
}

/// Blocks of ±1 (alternating sign every sample) on a zero signal.
fn blocks(n: usize, ranges: &[(usize, usize)]) -> Vec<f64> {
    let mut x = vec![0.0; n];
    for &(a, b) in ranges {
        for (i, v) in x.iter_mut().enumerate().take(b + 1).skip(a) {
            *v = if i % 2 == 0 { 1.0 } else { -1.0 };
        }
    }
    x
}

#[test]
fn bursts_in_noise_give_one_hit_each_with_the_right_start() {
    // Decaying 100 kHz bursts that start on a crest of amplitude A (so the first sample of each
    // burst is the first above threshold, whatever the noise), in uniform noise of ±0.01, with
    // threshold 0.05: the noise never reaches it. Envelope e^(−t/20 µs): a burst of A = 0.5
    // stays above 0.05 for ≈ 20·ln(10) ≈ 46 µs, far less than the gaps.
    let mut rng = Pcg64::seed_from_u64(1);
    let n = 20_000;
    let mut x: Vec<f64> = (0..n).map(|_| rng.gen_range(-0.01..0.01)).collect();
    let starts = [1000usize, 4000, 4700, 9000, 15000];
    let amps = [1.0, 0.5, 0.8, 0.2, 0.6];
    for (&s, &a) in starts.iter().zip(&amps) {
        for k in 0..400 {
            let t = k as f64 / FS;
            x[s + k] += a * (-t / 20e-6).exp() * (2.0 * std::f64::consts::PI * 1e5 * t).cos();
        }
    }
    // HDT 100 µs, HLT 200 µs: the bursts at 4000 and 4700 are 700 µs apart, so separate hits.
    let hits = detect_hits(&x, FS, &params(0.05, 100, 200, 5000)).unwrap();
    let found: Vec<usize> = hits.iter().map(|h| h.start_index).collect();
    assert_eq!(found, starts.to_vec());
    for (h, &a) in hits.iter().zip(&amps) {
        assert_eq!(h.ended_by, HitEnd::Hdt);
        // Amplitude = A plus at most the noise at the crest: 0.01.
        assert!(
            (h.features.amplitude - a).abs() <= 0.01 + 1e-12,
            "amplitude {}",
            h.features.amplitude
        );
        // Rise time 0: the crest is the first sample. Duration: the last crossing is within one
        // 10-sample period of where the envelope meets the threshold, t = 20 µs·ln(A/0.05),
        // (noise shifts it by at most a period): tolerance 10 µs.
        assert_eq!(h.features.rise_time_s, 0.0);
        let expect = 20e-6 * (a / 0.05f64).ln();
        assert!(
            (h.features.duration_s - expect).abs() <= 10e-6,
            "duration {} vs {expect}",
            h.features.duration_s
        );
    }
}

#[test]
fn hdt_joins_crossings_up_to_hdt_apart() {
    // Block A 100..=199, block B from 199 + g. HDT = 50 samples, HLT = 0. A gap of exactly 50
    // samples is within HDT (one hit); 51 is not (two hits).
    let p = params(0.5, 50, 0, 10_000);
    let x = blocks(1000, &[(100, 199), (249, 300)]);
    let h = detect_hits(&x, FS, &p).unwrap();
    assert_eq!(h.len(), 1);
    assert_eq!((h[0].start_index, h[0].end_index), (100, 300));
    assert_eq!(h[0].close_index, 350); // last + HDT
    let x = blocks(1000, &[(100, 199), (250, 300)]);
    let h = detect_hits(&x, FS, &p).unwrap();
    assert_eq!(
        h.iter().map(|h| h.start_index).collect::<Vec<_>>(),
        vec![100, 250]
    );
    assert_eq!(h[0].end_index, 199);
    assert_eq!(h[0].close_index, 249);
}

#[test]
fn hlt_locks_out_crossings_after_the_hit_closes() {
    // Hit A 100..=199 closes at 249 (HDT 50). With HLT 100 the detector re-arms after 349.
    let p = params(0.5, 50, 100, 10_000);
    // B (300..=320) lies wholly in the lockout: ignored, one hit.
    let x = blocks(1000, &[(100, 199), (300, 320)]);
    let h = detect_hits(&x, FS, &p).unwrap();
    assert_eq!(h.len(), 1);
    assert_eq!(h[0].end_index, 199);
    // B (300..=400) straddles the end of the lockout: a new hit starts at 350, the first
    // above-threshold sample after 349.
    let x = blocks(1000, &[(100, 199), (300, 400)]);
    let h = detect_hits(&x, FS, &p).unwrap();
    assert_eq!(
        h.iter().map(|h| h.start_index).collect::<Vec<_>>(),
        vec![100, 350]
    );
    // Without HLT the same B is a hit from 300.
    let h = detect_hits(&x, FS, &params(0.5, 50, 0, 10_000)).unwrap();
    assert_eq!(
        h.iter().map(|h| h.start_index).collect::<Vec<_>>(),
        vec![100, 300]
    );
}

#[test]
fn max_duration_cuts_long_hits() {
    // One block of 1000 samples, maximum duration 300 samples, HLT 0: a hit closes at
    // start + 300 and the next starts at the next sample: 0..300, 301..601, 602..902, 903..999.
    let x = blocks(1000, &[(0, 999)]);
    let h = detect_hits(&x, FS, &params(0.5, 50, 0, 300)).unwrap();
    assert_eq!(
        h.iter().map(|h| h.start_index).collect::<Vec<_>>(),
        vec![0, 301, 602, 903]
    );
    assert_eq!(h[0].ended_by, HitEnd::MaxDuration);
    assert_eq!(h[0].end_index, 300);
    assert_eq!(h[3].ended_by, HitEnd::EndOfSignal);
    // Counts of the first hit: upward crossings of +0.5 in 0..=300 are at the even indices
    // 2, 4, ..., 300 (x[odd] = −1 before them): 150. Index 0 has no sample before it.
    assert_eq!(h[0].features.counts, 150);
    // The second hit starts at 301 (odd, x = −1); crossings at 302..=600 even: 150.
    assert_eq!(h[1].features.counts, 150);
}

#[test]
fn no_crossing_and_bad_parameters() {
    let x = vec![0.1; 100];
    assert!(detect_hits(&x, FS, &params(0.5, 10, 10, 100))
        .unwrap()
        .is_empty());
    assert!(detect_hits(&[], FS, &params(0.5, 10, 10, 100))
        .unwrap()
        .is_empty());
    assert!(detect_hits(&x, FS, &params(0.0, 10, 10, 100)).is_err());
    assert!(detect_hits(&x, 0.0, &params(0.5, 10, 10, 100)).is_err());
    let mut p = params(0.5, 10, 10, 100);
    p.max_duration_s = 0.0;
    assert!(detect_hits(&x, FS, &p).is_err());
    p = params(0.5, 10, 10, 100);
    p.hdt_s = -1.0;
    assert!(detect_hits(&x, FS, &p).is_err());
    assert!(detect_hits(&[0.0, f64::INFINITY], FS, &params(0.5, 10, 10, 100)).is_err());
}

/// Four bursts (6·e^(−t/50 µs)·sin(2π·100 kHz·t), at 2, 4, 6 and 8 ms) on a continuous emission
/// of unit amplitude at 50 kHz that starts at 0, 10 ms in all. A fixed threshold of 0.5 sees one
/// hit that lasts the whole record; a floating threshold of 3 × the mean |x| over the last
/// millisecond (about 3·2/π = 1.9 over the emission alone) sees the emission's onset out of
/// the silence before it, closed once its own mean has raised the threshold, and then the four
/// bursts, each from its first 5 µs, with a threshold at least that of the emission alone.
#[test]
fn a_floating_threshold_finds_bursts_in_a_continuous_emission() {
    let tau = 50e-6;
    let x: Vec<f64> = (0..10_000)
        .map(|i| {
            let t = i as f64 / FS;
            let mut v = (2.0 * std::f64::consts::PI * 50e3 * t).sin();
            for k in 1..=4 {
                let s = t - 2e-3 * k as f64;
                if s >= 0.0 {
                    v += 6.0 * (-s / tau).exp() * (2.0 * std::f64::consts::PI * 100e3 * s).sin();
                }
            }
            v
        })
        .collect();
    let fixed = detect_hits(&x, FS, &params(0.5, 100, 100, 20_000)).unwrap();
    assert_eq!(fixed.len(), 1);
    assert_eq!(fixed[0].ended_by, HitEnd::EndOfSignal);
    let mut p = params(0.5, 100, 100, 20_000);
    p.floating = Some(Floating {
        factor: 3.0,
        window_s: 1e-3,
    });
    let hits = detect_hits(&x, FS, &p).unwrap();
    let starts: Vec<usize> = hits.iter().map(|h| h.start_index).collect();
    assert_eq!(hits.len(), 5, "{starts:?}");
    assert!(
        hits[0].start_index < 10 && hits[0].end_index < 200,
        "{:?}",
        hits[0]
    );
    for (k, h) in hits[1..].iter().enumerate() {
        let onset = 2000 * (k + 1);
        assert!(
            h.start_index >= onset && h.start_index <= onset + 5,
            "{starts:?}"
        );
        assert!(
            h.threshold >= 0.95 * 3.0 * 2.0 / std::f64::consts::PI,
            "{}",
            h.threshold
        );
        assert_eq!(h.ended_by, HitEnd::Hdt);
    }
    // a factor that is not a number > 0 is refused, naming it
    p.floating = Some(Floating {
        factor: 0.0,
        window_s: 1e-3,
    });
    let e = detect_hits(&x, FS, &p).unwrap_err().to_string();
    assert!(e.contains("float_factor"), "{e}");
}

/// The peak definition time: a burst whose first peak (0.5 at sample 12, two samples after the
/// first crossing at 10) is followed by a higher one (0.9 at sample 40). With a PDT of 20
/// samples the first peak is latched (no higher sample within 20 after it): amplitude 0.5, rise
/// time 2 samples. With 40 samples, or none, the second: amplitude 0.9, rise time 30 samples.
/// Counts, duration and energy do not depend on it.
#[test]
fn a_peak_definition_time_latches_the_first_peak() {
    let mut x = vec![0.0; 200];
    x[10] = 0.2;
    x[11] = 0.4;
    x[12] = 0.5;
    for v in &mut x[13..40] {
        *v = 0.3;
    }
    x[40] = 0.9;
    x[41] = 0.3;
    let with = |pdt: Option<usize>| {
        let mut p = params(0.1, 50, 0, 150);
        p.pdt_s = pdt.map(|n| n as f64 / FS);
        let hits = detect_hits(&x, FS, &p).unwrap();
        assert_eq!(hits.len(), 1);
        hits[0].features
    };
    let (short, long, none) = (with(Some(20)), with(Some(40)), with(None));
    assert_eq!((short.amplitude, short.peak_index), (0.5, 2));
    assert!((short.rise_time_s - 2.0 / FS).abs() < 1e-15);
    assert_eq!((long.amplitude, long.peak_index), (0.9, 30));
    assert_eq!((none.amplitude, none.peak_index), (0.9, 30));
    assert!((none.rise_time_s - 30.0 / FS).abs() < 1e-15);
    assert_eq!(
        (short.counts, short.duration_s),
        (none.counts, none.duration_s)
    );
    assert_eq!(short.energy, none.energy);
}
