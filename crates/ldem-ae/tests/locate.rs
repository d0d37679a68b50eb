//! Source location: the vallenae steel-plate example and synthetic 2-D / 3-D cases.

use ldem_ae::locate::locate;

#[test]
fn vallenae_steel_plate_example() {
    // Channels 1–4 and the hardware's arrival times of the steel-plate example, 5000 m/s.
    let sensors = [[0.6, 0.6], [0.15, 0.6], [0.15, 0.15], [0.6, 0.15]];
    let times = [3.9928143, 3.9927747, 3.9927710, 3.9928129];
    let loc = locate(&sensors, &times, 5000.0).unwrap();
    // Within 1 mm of (0.2219, 0.3659) m, as the issue asks. The times are given to 0.1 µs,
    // i.e. 0.5 mm of travel at 5000 m/s, so 1 mm is the data's own resolution.
    let (x, y) = (loc.position[0], loc.position[1]);
    assert!(
        (x - 0.2219).abs() < 1e-3 && (y - 0.3659).abs() < 1e-3,
        "({x}, {y})"
    );
    // The four times do not fit one source exactly (4 equations, 3 unknowns): the RMS residual
    // is about 0.2 µs (≈ 0.9 mm / 5000 m/s) — positive but below 1 µs.
    assert!(
        loc.residual_s > 0.0 && loc.residual_s < 1e-6,
        "residual {}",
        loc.residual_s
    );
    // The origin time precedes the first arrival.
    assert!(loc.origin_time_s < 3.9927710);
}

fn dist<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    (0..D).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn synthetic_3d_noise_free() {
    // Eight sensors at the corners of a 0.15 m × 0.15 m × 0.3 m block (a concrete prism),
    // P-wave speed 4000 m/s, sources inside and one outside near a face. Noise-free arrivals
    // must give the source back to 1e-6 m (the tolerance; the solver reaches ~1e-12 m,
    // the f64 rounding of times near 1 s times the speed).
    let c = [0.0, 0.15];
    let mut sensors = Vec::new();
    for x in c {
        for y in c {
            for z in [0.0, 0.3] {
                sensors.push([x, y, z]);
            }
        }
    }
    let v = 4000.0;
    let t0 = 1.234;
    for src in [
        [0.05, 0.1, 0.2],
        [0.075, 0.075, 0.15],
        [0.01, 0.14, 0.02],
        [0.2, 0.05, 0.1],
    ] {
        let times: Vec<f64> = sensors.iter().map(|s| t0 + dist(s, &src) / v).collect();
        let loc = locate(&sensors, &times, v).unwrap();
        assert!(
            dist(&loc.position, &src) < 1e-6,
            "{src:?} -> {:?}",
            loc.position
        );
        // Origin time to 1e-6 m / v.
        assert!((loc.origin_time_s - t0).abs() < 1e-6 / v);
        assert!(loc.residual_s < 1e-12);
    }
}

#[test]
fn synthetic_3d_with_five_sensors_and_2d_with_four() {
    // The minimum counts: 5 sensors in 3-D (the linearised start needs D + 2), 4 in 2-D.
    let s3 = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    let src = [0.3, 0.6, 0.2];
    let times: Vec<f64> = s3.iter().map(|s| dist(s, &src) / 3000.0).collect();
    let loc = locate(&s3, &times, 3000.0).unwrap();
    assert!(dist(&loc.position, &src) < 1e-6);
    let s2 = [[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5]];
    let src2 = [0.1, 0.35];
    let times: Vec<f64> = s2.iter().map(|s| 0.01 + dist(s, &src2) / 2000.0).collect();
    let loc = locate(&s2, &times, 2000.0).unwrap();
    assert!(dist(&loc.position, &src2) < 1e-6);
}

#[test]
fn bad_inputs_are_errors() {
    let s = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    assert!(locate(&s, &[0.0, 0.0, 0.0], 1000.0).is_err()); // 3 sensors < 4
    let s4 = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
    assert!(locate(&s4, &[0.0; 3], 1000.0).is_err()); // lengths differ
    assert!(locate(&s4, &[0.0; 4], 0.0).is_err()); // speed
    assert!(locate(&s4, &[0.0, f64::NAN, 0.0, 0.0], 1000.0).is_err());
}

/// The span of a sensor array: collinear sensors span 1 dimension, a square 2, a tetrahedron 3,
/// a square in space 2 (coplanar); a point off the line by 1e-6 of the array's size counts.
#[test]
fn sensor_span_finds_collinear_and_coplanar_arrays() {
    use ldem_ae::locate::sensor_span;
    assert_eq!(
        sensor_span(&[[0.0, 0.0], [0.1, 0.0], [0.3, 0.0], [0.2, 0.0]]),
        1
    );
    assert_eq!(
        sensor_span(&[[0.0, 0.0], [0.1, 0.0], [0.3, 0.0], [0.2, 3e-7]]),
        2
    );
    assert_eq!(
        sensor_span(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        2
    );
    let square: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.5],
        [1.0, 0.0, 0.5],
        [1.0, 1.0, 0.5],
        [0.0, 1.0, 0.5],
    ];
    assert_eq!(sensor_span(&square), 2);
    let tet: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    assert_eq!(sensor_span(&tet), 3);
}
