//! The functions of time that scale a prescribed motion or a force: a constant rate, a rate
//! reached from rest over a ramp, or a piecewise-linear table (docs/deck.md, "Boundaries",
//! "Loads" and "Platens"). No equation of the paper.

use crate::deck::interpolate;
use std::sync::Arc;

/// A function of time that scales a prescribed displacement.
#[derive(Clone, Debug)]
pub enum TimeFunction {
    /// `h(t) = rate·t`.
    Linear(f64),
    /// A velocity `rate` reached from rest over `ramp` s at a constant acceleration:
    /// `h = rate·t²/(2·ramp)` before `ramp`, `rate·(t − ramp/2)` after.
    Ramp {
        /// 1/s times the unit of `h`
        rate: f64,
        /// s
        ramp: f64,
    },
    /// Piecewise-linear table, constant outside.
    Table(Arc<Vec<[f64; 2]>>),
}

impl TimeFunction {
    /// A constant velocity, reached from rest over `ramp` when given.
    pub fn velocity(rate: f64, ramp: Option<f64>) -> TimeFunction {
        match ramp {
            Some(ramp) => TimeFunction::Ramp { rate, ramp },
            None => TimeFunction::Linear(rate),
        }
    }

    /// `h(t)`.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            TimeFunction::Linear(r) => r * t,
            TimeFunction::Ramp { rate, ramp } if t < *ramp => rate * t * t / (2.0 * ramp),
            TimeFunction::Ramp { rate, ramp } => rate * (t - 0.5 * ramp),
            TimeFunction::Table(tab) => interpolate(tab, t),
        }
    }

    /// The largest `|dh/dt|` over time (the steepest segment of a table), 1/s times the unit of `h`.
    pub fn max_rate(&self) -> f64 {
        match self {
            TimeFunction::Linear(r) | TimeFunction::Ramp { rate: r, .. } => r.abs(),
            TimeFunction::Table(tab) => tab
                .windows(2)
                .map(|w| ((w[1][1] - w[0][1]) / (w[1][0] - w[0][0])).abs())
                .filter(|r| r.is_finite())
                .fold(0.0, f64::max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::TimeFunction;

    /// A ramped velocity: the displacement and the velocity are continuous where the ramp ends,
    /// the velocity grows linearly from rest (central differences of a quadratic are exact, so
    /// 1e-6 is rounding), and after the ramp the motion lags a constant velocity by `V·T/2`.
    #[test]
    fn a_ramp_reaches_its_velocity_from_rest() {
        let (v, t_r) = (2e-3, 4e-3);
        let f = TimeFunction::velocity(v, Some(t_r));
        let rate = |t: f64| (f.at(t + 1e-7) - f.at(t - 1e-7)) / 2e-7;
        assert_eq!(f.at(0.0), 0.0);
        assert!((rate(0.25 * t_r) / (0.25 * v) - 1.0).abs() < 1e-6);
        // across the kink the central difference is V·(1 − h/(4T)), h = 1e-7 s
        assert!((rate(t_r) / v - 1.0).abs() < 1e-5);
        assert!((f.at(t_r) - 0.5 * v * t_r).abs() < 1e-12 * v * t_r);
        assert!((f.at(3.0 * t_r) - v * 2.5 * t_r).abs() < 1e-12 * v * t_r);
        assert_eq!(f.max_rate(), v);
    }
}
