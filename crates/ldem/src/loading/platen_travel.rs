//! The warnings of a platen that may never load the body: one that starts far from it (more
//! than a module length), is fixed there, or whose prescribed motion takes it away from the
//! body or not far enough to reach it within the run. No equation of the paper.

use crate::loading::platen::{Drive, Platen};

/// Samples of a prescribed motion over the run, at which its farthest travel is read.
const SAMPLES: usize = 1000;

/// The warnings of `platens` in a run of `duration` s on a lattice of modules `module_length`.
pub fn travel_warnings(platens: &[Platen], duration: f64, module_length: f64) -> Vec<String> {
    platens
        .iter()
        .filter_map(|p| travel_warning(p, duration, module_length))
        .collect()
}

/// The warning of one platen, if it may never load the body.
fn travel_warning(p: &Platen, duration: f64, module_length: f64) -> Option<String> {
    let (name, gap) = (&p.name, p.initial_gap);
    let far = gap > module_length;
    let start = format!(
        "platen {name} starts {gap:.4e} m from the body, more than a module length \
         ({module_length:e} m)"
    );
    match &p.drive {
        Drive::Prescribed(None) => far.then(|| {
            format!("{start} and is fixed there: it holds nothing unless the body comes to it")
        }),
        Drive::Prescribed(Some(f)) => {
            let travel = (0..=SAMPLES)
                .map(|i| f.at(duration * i as f64 / SAMPLES as f64))
                .fold(f64::NEG_INFINITY, f64::max);
            if travel <= 0.0 && f.max_rate() > 0.0 {
                Some(format!(
                    "platen {name} moves away from the body (its motion is negative along its \
                     normal, which points into the body): it never loads it"
                ))
            } else if far && travel < gap {
                Some(format!(
                    "{start} and travels {travel:.4e} m in the run: it never reaches the body"
                ))
            } else {
                far.then(|| format!("{start}: it loads nothing until it has closed the gap"))
            }
        }
        Drive::Force { .. } | Drive::Servo { .. } => {
            far.then(|| format!("{start}: it loads nothing until it has closed the gap"))
        }
    }
}
