//! Randomness of the model (theory.md §5): the Weibull random fields of the fracture energy and
//! of Young's modulus with their spatial correlation, and the mesh perturbation of Eq. 17.
//!
//! The paper's field is constant within the correlation length: space is cut into cubic cells
//! of side `L_corr` from the lattice's bounding-box corner, each cell gets one independent
//! Weibull value, and every bar whose midpoint lies in a cell takes it, so every bar's marginal
//! is exactly the Weibull law asked for ([`Correlation::Cells`]). [`Correlation::Smooth`]
//! interpolates independent standard normals on the grid of cell corners trilinearly, divides
//! by `sqrt(Σ w²)` so that each point is N(0, 1) again, and maps it through the normal CDF and
//! the Weibull quantile: a continuous field with the same exact marginal. `L_corr = 0` gives an
//! independent value per bar.
//!
//! A cell's (or a grid point's, or a bar's) value is a function of the seed, the stream and the
//! cell's integer coordinates only ([`unit_uniform`], a counter-based generator): no grid is
//! stored, so a tiny correlation length costs no memory, and the field does not depend on the
//! order of evaluation or on the number of threads.

use crate::deck::Correlation;
use crate::geometry::lattice::Lattice;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;

/// The independent random streams of a model, one per purpose.
#[derive(Clone, Copy, Debug)]
pub enum Stream {
    /// Grid values of the fracture-energy field.
    FractureEnergy = 1,
    /// Grid values of the Young's-modulus field.
    YoungModulus = 2,
    /// Node perturbation.
    Perturbation = 3,
    /// Start vector of the stability-limit estimate.
    PowerIteration = 4,
}

/// A generator for one purpose of a model with seed `seed`.
pub fn rng(seed: u64, stream: Stream) -> Pcg64 {
    Pcg64::new(
        0xcafe_f00d_d15e_a5e5_u128 ^ ((seed as u128) << 64 | seed as u128),
        stream as u128,
    )
}

/// Weibull shape `k` and scale `λ` with mean `mean` and coefficient of variation `cv`:
/// `CV² = Γ(1+2/k)/Γ(1+1/k)² − 1`, `λ = mean/Γ(1+1/k)`.
pub fn weibull_parameters(mean: f64, cv: f64) -> (f64, f64) {
    let gamma = libm::tgamma;
    let cv_of = |k: f64| (gamma(1.0 + 2.0 / k) / gamma(1.0 + 1.0 / k).powi(2) - 1.0).sqrt();
    // CV decreases monotonically with k; bisect on log k.
    let (mut lo, mut hi) = (0.05f64.ln(), 200f64.ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cv_of(mid.exp()) > cv {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let k = (0.5 * (lo + hi)).exp();
    (k, mean / gamma(1.0 + 1.0 / k))
}

/// The SplitMix64 finaliser: a bijection of `u64` whose output bits each depend on every input
/// bit (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", 2014).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in (0, 1], a function of `(seed, stream, key)` alone: the 53 high bits of
/// a chain of `mix` over the seed, the stream and the three integer coordinates of the key.
pub fn unit_uniform(seed: u64, stream: Stream, key: [i64; 3]) -> f64 {
    let mut h = mix(seed ^ 0x9e37_79b9_7f4a_7c15);
    h = mix(h ^ (stream as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
    for k in key {
        h = mix(h ^ (k as u64).wrapping_add(0x9e37_79b9_7f4a_7c15));
    }
    ((h >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal number, a function of `(seed, stream, key)` alone (Box–Muller on two
/// [`unit_uniform`]s of the key, the second with its last coordinate complemented).
fn unit_normal(seed: u64, stream: Stream, key: [i64; 3]) -> f64 {
    let u1 = unit_uniform(seed, stream, key);
    let u2 = unit_uniform(seed, stream, [key[0], key[1], !key[2]]);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A scalar random field with an exact Weibull marginal of mean `mean` and CV `cv`.
#[derive(Clone, Debug)]
pub struct WeibullField {
    mean: f64,
    /// Weibull shape `k` and scale `λ`; `None` for a deterministic field (CV 0).
    shape_scale: Option<(f64, f64)>,
    correlation: Correlation,
    correlation_length: f64,
    origin: [f64; 3],
    seed: u64,
    stream: Stream,
}

impl WeibullField {
    /// A field of mean `mean` and CV `cv` whose cells start at `origin` (the lattice's
    /// bounding-box corner); `stream` and `seed` choose its values.
    pub fn new(
        mean: f64,
        cv: f64,
        correlation: Correlation,
        correlation_length: f64,
        origin: [f64; 3],
        seed: u64,
        stream: Stream,
    ) -> Self {
        WeibullField {
            mean,
            shape_scale: (cv > 0.0).then(|| weibull_parameters(mean, cv)),
            correlation,
            correlation_length,
            origin,
            seed,
            stream,
        }
    }

    /// The Weibull quantile `λ·(−ln q)^(1/k)` of the upper-tail probability `q` in (0, 1].
    fn quantile(&self, q: f64) -> f64 {
        match self.shape_scale {
            Some((k, lambda)) => lambda * (-q.ln()).powf(1.0 / k),
            None => self.mean,
        }
    }

    /// The field over the bars of `lattice`, in its bar order, at their ideal midpoints.
    pub fn bar_values(&self, lattice: &Lattice) -> Vec<f64> {
        (0..lattice.bars.len())
            .map(|b| self.value(b, lattice.bar_midpoint(b)))
            .collect()
    }

    /// The value for the bar with index `bar` and midpoint `mid` (the ideal, unperturbed one).
    pub fn value(&self, bar: usize, mid: [f64; 3]) -> f64 {
        if self.shape_scale.is_none() {
            return self.mean;
        }
        if self.correlation_length <= 0.0 {
            return self.quantile(unit_uniform(self.seed, self.stream, [bar as i64, -1, -1]));
        }
        let s: [f64; 3] =
            std::array::from_fn(|i| (mid[i] - self.origin[i]) / self.correlation_length);
        let cell = s.map(|v| v.floor() as i64);
        match self.correlation {
            Correlation::Cells => self.quantile(unit_uniform(self.seed, self.stream, cell)),
            Correlation::Smooth => {
                let w: [f64; 3] = std::array::from_fn(|i| s[i] - cell[i] as f64);
                let (mut z, mut w2) = (0.0, 0.0);
                for c in 0..8usize {
                    let d = [c & 1, (c >> 1) & 1, c >> 2];
                    let wt: f64 = (0..3)
                        .map(|i| if d[i] == 1 { w[i] } else { 1.0 - w[i] })
                        .product();
                    let key = std::array::from_fn(|i| cell[i] + d[i] as i64);
                    z += wt * unit_normal(self.seed, self.stream, key);
                    w2 += wt * wt;
                }
                let z = z / w2.sqrt();
                // upper-tail probability of N(0, 1) at z, accurate far into both tails
                let q = (0.5 * libm::erfc(z / std::f64::consts::SQRT_2)).max(f64::MIN_POSITIVE);
                self.quantile(q)
            }
        }
    }
}

/// Perturbs every coordinate of every node by a normal number of mean 0 and standard deviation
/// `cv_p·L` (Eq. 17), in node order.
pub fn perturb(positions: &mut [[f64; 3]], cv_p: f64, module_length: f64, mut rng: Pcg64) {
    if cv_p == 0.0 {
        return;
    }
    let normal = Normal::new(0.0, cv_p * module_length).expect("valid normal");
    for p in positions.iter_mut() {
        for c in p.iter_mut() {
            *c += normal.sample(&mut rng);
        }
    }
}

/// A uniform number in [−1, 1) for the start vectors of power iterations.
pub fn symmetric_uniform(rng: &mut Pcg64) -> f64 {
    rng.gen_range(-1.0..1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sample mean and coefficient of variation.
    fn mean_cv(s: &[f64]) -> (f64, f64) {
        let n = s.len() as f64;
        let mean = s.iter().sum::<f64>() / n;
        let var = s.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt() / mean)
    }

    /// Sample correlation of pairs.
    fn correlation(v: &[(f64, f64)]) -> f64 {
        let m = v.len() as f64;
        let ma = v.iter().map(|x| x.0).sum::<f64>() / m;
        let mb = v.iter().map(|x| x.1).sum::<f64>() / m;
        let cov: f64 = v.iter().map(|x| (x.0 - ma) * (x.1 - mb)).sum();
        let va: f64 = v.iter().map(|x| (x.0 - ma).powi(2)).sum();
        let vb: f64 = v.iter().map(|x| (x.1 - mb).powi(2)).sum();
        cov / (va * vb).sqrt()
    }

    /// 1e5 independent values (correlation length 0, one per bar index) have the requested
    /// mean and CV within 2 % (CV 0.2, 0.6, 1.0). The standard error of the mean is
    /// CV/√n ≤ 0.3 %, that of the sample CV below 1 % even for the long tail of CV = 1 (an
    /// exponential distribution), so 2 % is about 2–6 σ. And CV = 1 is the exponential: k = 1.
    #[test]
    fn independent_values_have_requested_mean_and_cv() {
        for (i, cv) in [0.2, 0.6, 1.0].into_iter().enumerate() {
            let f = WeibullField::new(
                90.0,
                cv,
                Correlation::Cells,
                0.0,
                [0.0; 3],
                7 + i as u64,
                Stream::FractureEnergy,
            );
            let s: Vec<f64> = (0..100_000).map(|b| f.value(b, [0.0; 3])).collect();
            let (mean, got_cv) = mean_cv(&s);
            assert!((mean / 90.0 - 1.0).abs() < 0.02, "cv {cv}: mean {mean}");
            assert!((got_cv / cv - 1.0).abs() < 0.02, "cv {cv}: got {got_cv}");
        }
        let (k, lambda) = weibull_parameters(2.0, 1.0);
        assert!((k - 1.0).abs() < 1e-9 && (lambda - 2.0).abs() < 1e-8);
    }

    /// The cell field takes one value per cell: two points of one cell are equal for every
    /// seed (correlation exactly 1), and points two cells apart are independent. Over n = 4000
    /// seeds the sample correlation of independent values has standard deviation 1/√n ≈ 0.016;
    /// |r| > 4/√n would be a correlation (false-alarm rate 6e-5).
    #[test]
    fn cells_are_constant_inside_and_independent_apart() {
        let n = 4000;
        let (p, q, far) = ([3.1, 4.2, 5.3], [3.9, 4.05, 5.95], [5.2, 4.2, 5.3]);
        let mut pairs = Vec::new();
        for seed in 0..n {
            let f = WeibullField::new(
                1.0,
                0.6,
                Correlation::Cells,
                1.0,
                [0.0; 3],
                seed,
                Stream::FractureEnergy,
            );
            assert_eq!(f.value(0, p), f.value(1, q), "seed {seed}");
            pairs.push((f.value(0, p), f.value(2, far)));
        }
        let r = correlation(&pairs);
        assert!(
            r.abs() < 4.0 / (n as f64).sqrt(),
            "two cells apart: r = {r}"
        );
    }

    /// The smooth field keeps the Weibull marginal exactly: at a point between grid nodes
    /// (weights 0.3/0.7, 0.5/0.5, 0.9/0.1), over 20 000 seeds, its mean and CV are those asked
    /// for within 2 % (2–6 standard errors, as above), and its probability of falling below the
    /// Weibull median is ½ within 0.015 (4 standard errors of a proportion, 0.0035). Points
    /// 0.3·L_corr apart are correlated (r > 4/√n), points 2.5·L_corr apart are not.
    #[test]
    fn smooth_field_keeps_the_weibull_marginal() {
        let n = 20_000;
        let cv = 0.6;
        let (k, lambda) = weibull_parameters(1.0, cv);
        let median = lambda * std::f64::consts::LN_2.powf(1.0 / k);
        let p = [3.3, 4.5, 5.9];
        let (mut s, mut near, mut far) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 0..n {
            let f = WeibullField::new(
                1.0,
                cv,
                Correlation::Smooth,
                1.0,
                [0.0; 3],
                seed,
                Stream::YoungModulus,
            );
            let a = f.value(0, p);
            s.push(a);
            near.push((a, f.value(1, [p[0] + 0.3, p[1], p[2]])));
            far.push((a, f.value(2, [p[0] + 2.5, p[1], p[2]])));
        }
        let (mean, got_cv) = mean_cv(&s);
        assert!((mean - 1.0).abs() < 0.02, "mean {mean}");
        assert!((got_cv / cv - 1.0).abs() < 0.02, "cv {got_cv}");
        let below = s.iter().filter(|&&x| x < median).count() as f64 / n as f64;
        assert!((below - 0.5).abs() < 0.015, "P(below median) {below}");
        let limit = 4.0 / (n as f64).sqrt();
        let (rn, rf) = (correlation(&near), correlation(&far));
        assert!(rn > limit, "near: r = {rn}");
        assert!(rf.abs() < limit, "far: r = {rf}");
    }
}
