//! The stable time step of central differences (theory.md §3): `Δt ≤ 2/ω_max`, `ω_max²` the
//! largest eigenvalue of `M⁻¹K` of the intact lattice at its initial positions, estimated by
//! power iterations on `M⁻¹ᐟ² K M⁻¹ᐟ²` (the Rayleigh quotient grows to `ω_max²` from below);
//! the safe Gershgorin bound; and the bound `(2/ω)(√(1+ξ²) − ξ)`, `ξ = β·ω/2`, with
//! stiffness-proportional damping. Run by [`Model::build`] in the lattice's own numbering,
//! before the renumbering, so that the step does not depend on it.

use crate::geometry::random::{rng, symmetric_uniform, Stream};
use crate::model::{
    Model, POWER_MAX_ITERATIONS, POWER_MIN_ITERATIONS, POWER_TOLERANCE, POWER_WINDOW,
};

impl Model {
    /// `y = M⁻¹ᐟ² K M⁻¹ᐟ² x` with the elastic stiffness of the intact lattice at `x0`.
    fn scaled_stiffness_product(&self, x: &[[f64; 3]], y: &mut [[f64; 3]], inv_sqrt_m: &[f64]) {
        y.iter_mut().for_each(|v| *v = [0.0; 3]);
        for (b, &[a, c]) in self.bar_nodes.iter().enumerate() {
            let (a, c) = (a as usize, c as usize);
            let (pa, pc) = (self.x0[a], self.x0[c]);
            let d = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
            let l = self.l0[b];
            let n = [d[0] / l, d[1] / l, d[2] / l];
            let k = self.ea[b] / l;
            let du: f64 = (0..3)
                .map(|i| n[i] * (x[c][i] * inv_sqrt_m[c] - x[a][i] * inv_sqrt_m[a]))
                .sum();
            for i in 0..3 {
                let f = k * du * n[i];
                y[c][i] += f * inv_sqrt_m[c];
                y[a][i] -= f * inv_sqrt_m[a];
            }
        }
    }

    /// Stability limit `2/√λ_max(M⁻¹K)` from power iterations on `M⁻¹ᐟ²KM⁻¹ᐟ²`: at least
    /// [`POWER_MIN_ITERATIONS`], then until the Rayleigh quotient grows by less than
    /// [`POWER_TOLERANCE`] (relative) over [`POWER_WINDOW`] iterations, at most
    /// [`POWER_MAX_ITERATIONS`]; with a 5 % margin on `λ` for an estimate that converges from
    /// below. Unconverged, the safe Gershgorin bound is taken instead. Returns the limit and
    /// the iterations done.
    pub(crate) fn estimate_stable_time_step(&self, seed: u64) -> (f64, usize) {
        let n = self.nodes();
        let inv_sqrt_m: Vec<f64> = self.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
        let mut r = rng(seed, Stream::PowerIteration);
        let mut x: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                [
                    symmetric_uniform(&mut r),
                    symmetric_uniform(&mut r),
                    symmetric_uniform(&mut r),
                ]
            })
            .collect();
        let mut y = vec![[0.0; 3]; n];
        let mut history = Vec::with_capacity(POWER_MAX_ITERATIONS);
        for _ in 0..POWER_MAX_ITERATIONS {
            self.scaled_stiffness_product(&x, &mut y, &inv_sqrt_m);
            let xy: f64 = x
                .iter()
                .zip(&y)
                .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
                .sum();
            let xx: f64 = x
                .iter()
                .map(|a| a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
                .sum();
            let yy: f64 = y
                .iter()
                .map(|a| a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
                .sum();
            history.push(xy / xx);
            let s = 1.0 / yy.sqrt();
            for (xi, yi) in x.iter_mut().zip(&y) {
                *xi = [yi[0] * s, yi[1] * s, yi[2] * s];
            }
            let k = history.len();
            if k >= POWER_MIN_ITERATIONS
                && history[k - 1] - history[k - 1 - POWER_WINDOW]
                    <= POWER_TOLERANCE * history[k - 1]
            {
                return (2.0 / (1.05 * history[k - 1]).sqrt(), k);
            }
        }
        (self.gershgorin_bound(), POWER_MAX_ITERATIONS)
    }

    /// The stability limit `(2/ω)(√(1+ξ²) − ξ)`, `ξ = β·ω/2`, of central differences whose
    /// stiffness-proportional damping takes the velocity of the half step before (theory.md
    /// §3), for the undamped limit `2/ω`.
    pub(crate) fn with_stiffness_damping(&self, undamped: f64) -> f64 {
        let omega = 2.0 / undamped;
        let xi = 0.5 * self.stiffness_damping * omega;
        undamped * ((1.0 + xi * xi).sqrt() - xi)
    }

    /// Gershgorin bound: `λ_max ≤ max_i Σ_j |(M⁻¹K)_ij|` (safe, about 25 % low on the step).
    pub(crate) fn gershgorin_bound(&self) -> f64 {
        let n = self.nodes();
        let mut row = vec![[0.0f64; 3]; n];
        for (b, &[a, c]) in self.bar_nodes.iter().enumerate() {
            let (pa, pc) = (self.x0[a as usize], self.x0[c as usize]);
            let l = self.l0[b];
            let nvec = [
                (pc[0] - pa[0]) / l,
                (pc[1] - pa[1]) / l,
                (pc[2] - pa[2]) / l,
            ];
            let k = self.ea[b] / l;
            for i in 0..3 {
                // row i of the 3×3 block k·n nᵀ, twice (diagonal and off-diagonal blocks)
                let s: f64 = (0..3).map(|j| (k * nvec[i] * nvec[j]).abs()).sum::<f64>() * 2.0;
                row[a as usize][i] += s;
                row[c as usize][i] += s;
            }
        }
        let lmax = row
            .iter()
            .zip(&self.mass)
            .map(|(r, m)| r[0].max(r[1]).max(r[2]) / m)
            .fold(0.0, f64::max);
        2.0 / lmax.sqrt()
    }
}
