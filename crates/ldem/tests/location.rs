//! A synthetic AE source in the lattice, recorded by the virtual sensors and located from their
//! picked arrivals with `ldem-ae` (theory.md §7): the chain of a laboratory's source location,
//! checked against a source whose place the simulation knows.

use ldem::{run, RunOptions};
use ldem::{Deck, Model};
use ldem_ae::io::read_waveform_csv;
use ldem_ae::locate::locate;
use ldem_ae::pickers::aic;

/// A plane-strain plate 240 × 240 mm of 48 × 48 × 1 modules (L = 5 mm), elastic, undamped. The
/// source is a centre of compression at the centre node `source`: its four neighbouring
/// centre nodes, one module away, are pushed outwards by a force pulse of 1 N over 10 µs (a
/// triangle), which radiates P waves alike in every direction. Five sensors on the edges record
/// the acceleration normal to their edge.
fn plate(source: [f64; 2]) -> String {
    let mut s = String::from(
        r#"title = "a source in a plate"
[lattice]
module_length = 0.005
modules = [48, 48, 1]
[material]
young_modulus = 30e9
poisson_ratio = 0.25
density = 2400.0
fracture_energy = 1e6
critical_strain = 1e-4
[solver]
duration = 1.2e-4
plane_strain = "z"
[output]
history_every = 50
snapshots = 0
"#,
    );
    let pulse = "[[0.0, 0.0], [5e-6, 1.0], [1e-5, 0.0]]";
    for (i, (dx, dy)) in [(-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0)]
        .iter()
        .enumerate()
    {
        s += &format!(
            "[[load]]\nname = \"push{i}\"\nnodes = {{ nearest = [{}, {}, 0.0025] }}\nforce = [{dx}, {dy}, 0.0]\nramp = {pulse}\n",
            source[0] + 0.005 * dx,
            source[1] + 0.005 * dy
        );
    }
    for (name, at, dir) in SENSORS {
        s += &format!(
            "[[sensor]]\nname = \"{name}\"\nat = [{}, {}, 0.0]\ndirection = [{}, {}, 0.0]\n",
            at[0], at[1], dir[0], dir[1]
        );
    }
    s
}

const SENSORS: [(&str, [f64; 2], [f64; 2]); 5] = [
    ("S1", [0.0, 0.05], [1.0, 0.0]),
    ("S2", [0.24, 0.19], [1.0, 0.0]),
    ("S3", [0.04, 0.0], [0.0, 1.0]),
    ("S4", [0.20, 0.24], [0.0, 1.0]),
    ("S5", [0.24, 0.03], [1.0, 0.0]),
];

/// Test 4 of the AE issue. Each sensor's record, with a noise floor of 1 % of its peak, is
/// picked by the AIC picker up to the sample where it first reaches a tenth of its peak (the
/// P-wave onset, before the S wave and the reflections); the five picks locate the source with
/// the lattice's P-wave speed `sqrt(1.2·E/ρ)` (uniaxial strain, tests/elasticity.rs) within one
/// module length, 5 mm, for two sources (measured 2.9 and 1.8 mm; the origin time comes out
/// 3.5–4 µs before the pulse starts, as the source's four nodes stand 5 mm from its centre and
/// the pick leads the front by a sample or two). Without the noise floor the picker finds the
/// lattice's numerical precursor, and the errors were 3.3 and 11.7 mm.
#[test]
fn a_source_is_located_from_the_picked_arrivals() {
    for source in [[0.0925, 0.1325], [0.1575, 0.0675]] {
        let error = locate_source(source);
        assert!(error < 0.005, "{source:?}: {error} m");
    }
}

/// The distance between the located and the true source, m.
fn locate_source(source: [f64; 2]) -> f64 {
    let m = Model::build(&Deck::parse(&plate(source), &[]).unwrap()).unwrap();
    let dir = ldem_scratch::Scratch::new("location");
    run(&m, &dir, &RunOptions::default(), &mut |_| {}).expect("run");
    let w = read_waveform_csv(&dir.join("sensors.csv")).unwrap();
    let mut positions = Vec::new();
    let mut times = Vec::new();
    for (s, ch) in m.sensors.iter().zip(&w.channels) {
        let peak = ch.samples.iter().fold(0.0f64, |p, v| p.max(v.abs()));
        // a laboratory's noise floor, 1 % of the peak (40 dB below it): without one, the picker would find the
        // lattice's numerical precursor, a motion 1e-10 of the wave's that runs ahead of it
        let mut r = 7u64;
        let x: Vec<f64> = ch
            .samples
            .iter()
            .map(|v| {
                r = r
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                v + 1e-2 * peak * ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
            })
            .collect();
        let onset = x.iter().position(|v| v.abs() >= 0.1 * peak).unwrap();
        let pick = aic(&x[..onset + 1]).unwrap().index;
        positions.push([m.x0[s.node as usize][0], m.x0[s.node as usize][1]]);
        times.push(w.time_s[pick]);
    }
    let c_p = (1.2 * 30e9f64 / 2400.0).sqrt();
    let found = locate::<2>(&positions, &times, c_p).unwrap();
    let error =
        ((found.position[0] - source[0]).powi(2) + (found.position[1] - source[1]).powi(2)).sqrt();
    println!(
        "picks {times:?} s; source at {:?} m, origin {:.3e} s, residual {:.2e} s; error {:.2} mm",
        found.position,
        found.origin_time_s,
        found.residual_s,
        error * 1e3
    );
    error
}
