//! Issue 11's test 3, its second half (docs/notes/servo-and-snap-back.md, "A slender beam"): a servo on the
//! notch's opening takes a beam through the snap-back that load-point control jumps. The beam
//! is examples/snap-back-beam-slender.toml (span/depth 16, the crack confined to the notch's
//! column of ductile bars), run for 45 ms under each control, two runs at once of one thread
//! each (about 100 s).

mod common;

use common::History;
use ldem::{run, RunOptions, Summary};
use ldem::{Deck, Model};

const SLENDER: &str = include_str!("../../../examples/snap-back-beam-slender.toml");
/// The servo's opening rate, m/s.
const RATE: f64 = 1.5e-3;
/// The start-up left out of both runs, s: the weightless beam settling onto its rollers (its
/// supports' reactions fall to zero at 4.4–4.5 ms) and the servo's PI loop settling (see the
/// test).
const START_UP: f64 = 8e-3;
/// The softening examined: from the peak to the load's first fall below this fraction of it.
const SOFTENED: f64 = 0.7;

/// A run's load on the roller, sum of the supports' reactions, CMOD and roller travel, row by
/// row, and the first row after the start-up.
struct Curve {
    t: Vec<f64>,
    load: Vec<f64>,
    supports: Vec<f64>,
    cmod: Vec<f64>,
    roller: Vec<f64>,
    start: usize,
}

/// Runs the beam with the overrides `set` on one thread into a scratch folder `name`.
fn run_curve(name: &str, set: &[String]) -> (Summary, Curve) {
    let m = Model::build(&Deck::parse(SLENDER, set).expect("deck")).expect("model");
    let dir = ldem_scratch::Scratch::new(&format!("snap-back-{name}"));
    let opts = RunOptions {
        threads: 1,
        ..RunOptions::default()
    };
    let s = run(&m, &dir, &opts, &mut |_| {}).expect("run");
    let h = History::read(&dir);
    let abs = |name: &str| -> Vec<f64> { h.column(name).iter().map(|f| f.abs()).collect() };
    let (left, right) = (abs("left_f"), abs("right_f"));
    let t = h.column("time_s");
    let curve = Curve {
        start: t.iter().position(|&t| t >= START_UP).unwrap(),
        t,
        load: abs("load_f"),
        supports: left.iter().zip(&right).map(|(a, b)| a + b).collect(),
        cmod: h.column("cmod_d"),
        roller: h.column("load_u"),
    };
    (s, curve)
}

/// The largest fall of `force` within `window` s in rows `a..=b` of times `t`, over its value
/// at row `peak`.
fn largest_fall(t: &[f64], force: &[f64], peak: usize, [a, b]: [usize; 2], window: f64) -> f64 {
    let mut largest: f64 = 0.0;
    let mut j = a;
    for i in a..=b {
        while t[j] < t[i] - window {
            j += 1;
        }
        let high = force[j..=i].iter().copied().fold(0.0, f64::max);
        largest = largest.max(high - force[i]);
    }
    largest / force[peak]
}

impl Curve {
    /// The rows of the load's peak after the start-up and of its first fall below `SOFTENED`
    /// of it.
    fn softening(&self) -> (usize, usize) {
        let mut peak = self.start;
        for i in self.start..self.t.len() {
            if self.load[i] > self.load[peak] {
                peak = i;
            }
            if self.load[i] < SOFTENED * self.load[peak] {
                return (peak, i);
            }
        }
        panic!("the load never fell below {SOFTENED} of its peak");
    }

    /// The fastest opening of the CMOD over `window` s in rows `a..=b`, over its mean rate
    /// from the start-up to row `a`.
    fn cmod_surge(&self, a: usize, b: usize, window: f64) -> f64 {
        let first = self.start;
        let mean = (self.cmod[a] - self.cmod[first]) / (self.t[a] - self.t[first]);
        let mut fastest: f64 = 0.0;
        let mut j = a;
        for i in a..=b {
            while self.t[j] < self.t[i] - window {
                j += 1;
            }
            if self.t[i] - self.t[j] > 0.5 * window {
                fastest = fastest.max((self.cmod[i] - self.cmod[j]) / (self.t[i] - self.t[j]));
            }
        }
        fastest / mean
    }

    /// How far the roller went back behind its farthest travel so far, at most, in rows
    /// `a..=b`, m.
    fn roller_return(&self, a: usize, b: usize) -> f64 {
        let mut far = f64::NEG_INFINITY;
        let mut back: f64 = 0.0;
        for &u in &self.roller[a..=b] {
            far = far.max(u);
            back = back.max(far - u);
        }
        back
    }
}

/// Under load-point control (the roller at 10 mm/s) the beam snaps back: past its peak the
/// crack runs, the CMOD opening at least 3 times as fast over 0.2 ms as it did on the way to
/// the peak, and the load falls by more than a tenth of its peak within 0.5 ms (5 µm of roller
/// travel, 1.3 % of its travel at the peak: a fall that steep in so small a step of the
/// control is a jump). Under a PI servo on the CMOD (1.5 mm/s, gain 1e4 1/s, integral time
/// T_i = 2 ms) the same beam passes its peak into the softening branch with none: within every
/// 0.5 ms (0.75 µm of CMOD, 1.9 % of its value at the peak) the load on the roller and the
/// supports' reactions fall by less than a tenth of their peak, and the CMOD opens no faster
/// than 1.5 times its rate. The path it follows does snap back: after the peak the servo turns
/// the roller back by at least 1 µm while the CMOD grows, which no control of the roller's
/// travel can follow. The CMOD follows its prescribed opening `R·t` within 2 % from the end of
/// the start-up to the end of the run: with the gauge's 0.1 µm of opening per µm of roller
/// travel the loop's gain is K = 1e3 1/s, so the PI loop has `ω_n = √(K/T_i)` = 707 rad/s and
/// `ζ = K/(2ω_n)` = 0.71 and settles within `4/(ζ·ω_n)` = 8 ms. Both balances close within
/// 1 %. The softening is examined from the peak to 0.7 of it. (Measured: LP 7.98 times the
/// rate, a fall of 0.143; servo 1.23 times, 0.064 on the roller and 0.019 at the supports, the
/// roller 2.11 µm back, the CMOD within 1.04 % of its target; docs/validation.md §8.)
#[test]
fn a_servo_takes_a_slender_beam_through_the_snap_back_that_load_point_control_jumps() {
    let duration = "solver.duration=0.045".to_string();
    let servo = format!(
        "platen.2.motion={{ servo = {{ gauge = \"cmod\", rate = {RATE}, gain = 1e4, \
         integral_time = 2e-3 }} }}"
    );
    let ((lp_summary, lp), (servo_summary, sv)) = std::thread::scope(|s| {
        let lp = s.spawn(|| run_curve("lp", std::slice::from_ref(&duration)));
        let sv = s.spawn(|| run_curve("servo", &[duration.clone(), servo.clone()]));
        (lp.join().unwrap(), sv.join().unwrap())
    });
    for s in [&lp_summary, &servo_summary] {
        assert!(s.completed, "{:?}", s.instability);
        assert!(s.energy.balance_error < 0.01, "{}", s.energy.balance_error);
    }

    let (a, b) = lp.softening();
    let fall = largest_fall(&lp.t, &lp.load, a, [a, b], 5e-4);
    let surge = lp.cmod_surge(a, b, 2e-4);
    println!(
        "load point: peak {:.3} N at {:.2} ms, {SOFTENED} of it at {:.2} ms; largest fall in \
         0.5 ms {fall:.3}; CMOD {surge:.2} times its rate",
        lp.load[a],
        lp.t[a] * 1e3,
        lp.t[b] * 1e3
    );
    assert!(
        fall > 0.1 && surge > 3.0,
        "no snap under load-point control"
    );

    let (a, b) = sv.softening();
    let fall = largest_fall(&sv.t, &sv.load, a, [a, b], 5e-4);
    let peak_supports = (sv.start..=b).max_by(|&i, &k| sv.supports[i].total_cmp(&sv.supports[k]));
    let at = peak_supports.unwrap();
    let fall_supports = largest_fall(&sv.t, &sv.supports, at, [at, b], 5e-4);
    let surge = sv.cmod_surge(a, b, 2e-4);
    let back = sv.roller_return(a, sv.t.len() - 1);
    let lag = (sv.start..sv.t.len())
        .map(|i| (sv.cmod[i] / (RATE * sv.t[i]) - 1.0).abs())
        .fold(0.0, f64::max);
    println!(
        "servo: peak {:.3} N at {:.2} ms, {SOFTENED} of it at {:.2} ms; largest fall in 0.5 ms \
         {fall:.3} (supports {fall_supports:.3}); CMOD {surge:.2} times its rate, at most {:.2} % \
         off its target; the roller {:.2} um back",
        sv.load[a],
        sv.t[a] * 1e3,
        sv.t[b] * 1e3,
        lag * 100.0,
        back * 1e6
    );
    assert!(lag < 0.02, "the CMOD is {lag} off its target");
    assert!(
        fall < 0.1 && fall_supports < 0.1 && surge < 1.5,
        "the servo's softening jumps"
    );
    assert!(back > 1e-6, "the path does not snap back: {back} m");
}
