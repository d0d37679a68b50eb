//! Virtual AE at laboratory time (docs/theory.md, "Virtual AE at laboratory time"): the record
//! a sensor would give if each rupture's wave reached it alone, at the time a laboratory test
//! would have it. A rupture is its bar losing its force `T` (the force at `ε_p`) over its
//! rupture time `τ` (from `ε_p` to `ε_r`), which at the sensor gives
//!
//! `a(t) = T · (1/τ) ∫₀^τ g(t − t₀ − θ) dθ`,
//!
//! `g` the sensor's Green's function of the bar (its rate of elongation after a unit impulse at
//! the sensor, by reciprocity: `ldem::green`), `t₀` the rupture's start. With the time scale `F`
//! (laboratory seconds per simulated second) each cluster of ruptures starts at `F` times its
//! simulated time and its members keep their offsets from it, so that each wave keeps its
//! physical duration; `F = 1` places every rupture at its own time. The record carries a
//! Gaussian noise floor, seeded for reproducibility.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// One rupture: the `green`-th of a sensor's Green's functions, its force and its time.
#[derive(Debug, Clone, PartialEq)]
pub struct Rupture {
    /// Its bar's index among the Green's functions.
    pub green: usize,
    /// When the bar reached `ε_p`, simulated s.
    pub start_s: f64,
    /// Its rupture time (to `ε_r`), s (at least one sample).
    pub duration_s: f64,
    /// The force it loses, N.
    pub force_n: f64,
    /// The force it loses in each sample from its start, N, as the run had it; empty: `force_n`
    /// lost evenly over `duration_s`.
    pub losses: Vec<f64>,
}

/// The start of each rupture in laboratory time: its cluster's time (`cluster_time_s[c]` of the
/// cluster `cluster_of[i]` it belongs to, or its own time when none) times `time_scale`, plus
/// its offset from the cluster.
pub fn laboratory_starts(
    ruptures: &[Rupture],
    cluster_of: &[Option<usize>],
    cluster_time_s: &[f64],
    time_scale: f64,
) -> Vec<f64> {
    (ruptures.iter().zip(cluster_of))
        .map(|(r, c)| match c {
            Some(c) => time_scale * cluster_time_s[*c] + (r.start_s - cluster_time_s[*c]),
            None => time_scale * r.start_s,
        })
        .collect()
}

/// Adds the waves of `ruptures`, starting at `starts` (laboratory s), to `record` (samples every
/// `dt` s from 0), each through its Green's function `green(r.green)` (sampled every `dt` from
/// `dt/2`): each sample's loss of force times `g` from that sample on ([`EXACT_LOSSES`] says
/// which), or without the losses the box mean of `g` over the rupture's samples, by prefix sums.
pub fn add_ruptures<'g>(
    record: &mut [f64],
    dt: f64,
    green: impl Fn(usize) -> &'g [f32],
    ruptures: &[Rupture],
    starts: &[f64],
) {
    let mut prefix: Vec<f64> = Vec::new();
    for (r, &t0) in ruptures.iter().zip(starts) {
        let g = green(r.green);
        prefix.clear();
        prefix.push(0.0);
        let mut acc = 0.0;
        for v in g {
            acc += *v as f64;
            prefix.push(acc);
        }
        if r.losses.is_empty() {
            let width = ((r.duration_s / dt).round() as usize).max(1);
            add_box(
                record,
                g,
                &prefix,
                (t0 / dt).round() as usize,
                width,
                r.force_n,
            );
        } else {
            add_losses(record, dt, g, &prefix, &r.losses, t0);
        }
    }
}

/// The last samples of a rupture's losses sent through its Green's function as they are: its
/// collapse (a bar keeps most of its force until the last steps of its softening). The losses
/// before them, a slow softening that radiates little in the band, go as one even loss over
/// their span: so a rupture costs at most this many passes over its Green's function, however
/// long it softened.
pub const EXACT_LOSSES: usize = 32;

/// Adds to `record` the wave of the force `losses` lost sample by sample from `t0` through `g`
/// (the last [`EXACT_LOSSES`] as they are, the earlier as their sum spread evenly over them).
fn add_losses(record: &mut [f64], dt: f64, g: &[f32], prefix: &[f64], losses: &[f64], t0: f64) {
    let first = (t0 / dt).round() as usize;
    let split = losses.len().saturating_sub(EXACT_LOSSES);
    let early: f64 = losses[..split].iter().sum();
    if early > 0.0 {
        add_box(record, g, prefix, first, split, early);
    }
    for (q, &loss) in losses
        .iter()
        .enumerate()
        .skip(split)
        .filter(|(_, l)| **l != 0.0)
    {
        let samples = record.iter_mut().skip(first + q).take(g.len());
        for (out, gk) in samples.zip(g) {
            *out += loss * *gk as f64;
        }
    }
}

/// Adds `force` lost evenly over `width` samples from sample `first`, through `g` (its prefix
/// sums `prefix`): at sample `n` the sum of `g` over the `width` samples before it, times
/// `force / width`.
fn add_box(record: &mut [f64], g: &[f32], prefix: &[f64], first: usize, width: usize, force: f64) {
    let width = width.max(1);
    let scale = force / width as f64;
    let last = (first + g.len() + width).min(record.len());
    for (n, out) in record.iter_mut().enumerate().take(last).skip(first) {
        let hi = (n - first + 1).min(g.len());
        let lo = (n + 1).saturating_sub(first + width).min(g.len());
        *out += scale * (prefix[hi] - prefix[lo]);
    }
}

/// Adds a Gaussian noise of standard deviation `rms` to `record`, from the seed `seed`.
pub fn add_noise(record: &mut [f64], rms: f64, seed: u64) {
    if !(rms > 0.0 && rms.is_finite()) {
        return;
    }
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let normal = Normal::new(0.0, rms).expect("a finite standard deviation");
    for v in record {
        *v += normal.sample(&mut rng);
    }
}

/// The standard deviation of `x` about its mean (0 for fewer than two samples): the noise of a
/// record before its first event.
pub fn noise_rms(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rupture of one sample adds `T · g` shifted to its start; of three samples, the running
    /// mean of `g` over three; with its losses, each loss times `g` from its sample on; a
    /// cluster's members keep their offsets at a time scale.
    #[test]
    fn a_rupture_adds_its_force_times_the_box_mean_of_its_green_function() {
        let g: Vec<f32> = vec![1.0, 2.0, 4.0, 8.0];
        let one = Rupture {
            green: 0,
            start_s: 0.0,
            duration_s: 1.0,
            force_n: 2.0,
            losses: Vec::new(),
        };
        let mut x = vec![0.0; 8];
        add_ruptures(&mut x, 1.0, |_| &g, std::slice::from_ref(&one), &[2.0]);
        assert_eq!(x, [0.0, 0.0, 2.0, 4.0, 8.0, 16.0, 0.0, 0.0]);
        let three = Rupture {
            duration_s: 3.0,
            force_n: 3.0,
            ..one.clone()
        };
        let mut y = vec![0.0; 8];
        add_ruptures(&mut y, 1.0, |_| &g, &[three], &[0.0]);
        assert_eq!(y, [1.0, 3.0, 7.0, 14.0, 12.0, 8.0, 0.0, 0.0]);
        // losses of 1 N then 3 N, the second a sample later: g and 3 g one sample on
        let shaped = Rupture {
            losses: vec![1.0, 3.0],
            ..one.clone()
        };
        let mut z = vec![0.0; 8];
        add_ruptures(&mut z, 1.0, |_| &g, &[shaped], &[1.0]);
        assert_eq!(z, [0.0, 1.0, 5.0, 10.0, 20.0, 24.0, 0.0, 0.0]);
        let later = Rupture {
            start_s: 0.5,
            ..one.clone()
        };
        let starts = laboratory_starts(&[one, later], &[Some(0), Some(0)], &[0.4], 10.0);
        assert_eq!(starts, [4.0 - 0.4, 4.0 + 0.1]);
    }
}
