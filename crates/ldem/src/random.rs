//! Randomness of the model (physics.md §5): the Weibull random field of the fracture energy
//! (and optionally of Young's modulus) with a correlation length, and the mesh perturbation of
//! Eq. 17. Every stream is derived from the deck's one seed and filled in a fixed order, so the
//! model does not depend on the number of threads.

use rand::Rng;
use rand_distr::{Distribution, Normal, Weibull};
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

/// `Γ(x)` for `x > 0` (Lanczos approximation, g = 7, 9 terms; relative error below 1e-14).
pub fn gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma(1.0 - x))
    } else {
        let x = x - 1.0;
        let mut a = G[0];
        let t = x + 7.5;
        for (i, g) in G.iter().enumerate().skip(1) {
            a += g / (x + i as f64);
        }
        (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
    }
}

/// Weibull shape `k` and scale `λ` with mean `mean` and coefficient of variation `cv`:
/// `CV² = Γ(1+2/k)/Γ(1+1/k)² − 1`, `λ = mean/Γ(1+1/k)`.
pub fn weibull_parameters(mean: f64, cv: f64) -> (f64, f64) {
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

/// A scalar random field with a Weibull marginal: independent values on a grid of spacing
/// `correlation_length`, trilinearly interpolated between grid points; correlation length 0
/// gives independent values at each query in query order.
pub struct WeibullField {
    mean: f64,
    origin: [f64; 3],
    spacing: f64,
    dims: [usize; 3],
    values: Vec<f64>,
    sampler: Option<(Weibull<f64>, Pcg64)>,
}

impl WeibullField {
    /// A field of mean `mean` and CV `cv` over the box `bounds`.
    pub fn new(
        mean: f64,
        cv: f64,
        correlation_length: f64,
        bounds: [[f64; 3]; 2],
        mut rng: Pcg64,
    ) -> Self {
        let mut f = WeibullField {
            mean,
            origin: bounds[0],
            spacing: correlation_length,
            dims: [0; 3],
            values: Vec::new(),
            sampler: None,
        };
        if cv == 0.0 {
            return f;
        }
        let (k, lambda) = weibull_parameters(mean, cv);
        let dist = Weibull::new(lambda, k).expect("valid Weibull parameters");
        if correlation_length > 0.0 {
            for (i, d) in f.dims.iter_mut().enumerate() {
                *d = ((bounds[1][i] - bounds[0][i]) / correlation_length).ceil() as usize + 2;
            }
            let n = f.dims[0] * f.dims[1] * f.dims[2];
            f.values = (0..n).map(|_| dist.sample(&mut rng)).collect();
        } else {
            f.sampler = Some((dist, rng));
        }
        f
    }

    /// The field's value at `p` (call in a fixed order when the correlation length is 0).
    pub fn value(&mut self, p: [f64; 3]) -> f64 {
        if let Some((dist, rng)) = &mut self.sampler {
            return dist.sample(rng);
        }
        if self.values.is_empty() {
            return self.mean;
        }
        let mut idx = [0usize; 3];
        let mut w = [0.0f64; 3];
        for i in 0..3 {
            let s = ((p[i] - self.origin[i]) / self.spacing).max(0.0);
            let base = (s.floor() as usize).min(self.dims[i] - 2);
            idx[i] = base;
            w[i] = (s - base as f64).clamp(0.0, 1.0);
        }
        let at = |i: usize, j: usize, k: usize| {
            self.values[((idx[0] + i) * self.dims[1] + idx[1] + j) * self.dims[2] + idx[2] + k]
        };
        let mut v = 0.0;
        for c in 0..8 {
            let (i, j, k) = (c & 1, (c >> 1) & 1, c >> 2);
            let wt = (if i == 1 { w[0] } else { 1.0 - w[0] })
                * (if j == 1 { w[1] } else { 1.0 - w[1] })
                * (if k == 1 { w[2] } else { 1.0 - w[2] });
            v += wt * at(i, j, k);
        }
        v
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

    #[test]
    fn gamma_matches_known_values() {
        // Γ(5) = 24, Γ(½) = √π, Γ(1.5) = √π/2: to 1e-13 relative (Lanczos accuracy).
        assert!((gamma(5.0) / 24.0 - 1.0).abs() < 1e-13);
        assert!((gamma(0.5) / std::f64::consts::PI.sqrt() - 1.0).abs() < 1e-13);
        assert!((gamma(1.5) / (0.5 * std::f64::consts::PI.sqrt()) - 1.0).abs() < 1e-13);
    }

    /// 1e5 samples have the requested mean and CV within 2 % (CV 0.2, 0.6, 1.0). The standard
    /// error of the mean is CV/√n ≤ 0.3 %, that of the sample CV below 1 % even for the long
    /// tail of CV = 1 (an exponential distribution), so 2 % is about 2–6 σ.
    #[test]
    fn weibull_samples_have_requested_mean_and_cv() {
        for (i, cv) in [0.2, 0.6, 1.0].into_iter().enumerate() {
            let mut f = WeibullField::new(
                90.0,
                cv,
                0.0,
                [[0.0; 3], [1.0; 3]],
                rng(7 + i as u64, Stream::FractureEnergy),
            );
            let n = 100_000;
            let s: Vec<f64> = (0..n).map(|_| f.value([0.0; 3])).collect();
            let mean = s.iter().sum::<f64>() / n as f64;
            let var = s.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let got_cv = var.sqrt() / mean;
            assert!((mean / 90.0 - 1.0).abs() < 0.02, "cv {cv}: mean {mean}");
            assert!((got_cv / cv - 1.0).abs() < 0.02, "cv {cv}: got {got_cv}");
        }
        // CV = 1 is the exponential distribution: k = 1 (bisection to 1e-9).
        let (k, lambda) = weibull_parameters(2.0, 1.0);
        assert!((k - 1.0).abs() < 1e-9 && (lambda - 2.0).abs() < 1e-8);
    }

    /// Points closer than the correlation length are correlated, points farther than twice it
    /// are not. Over n = 4000 independent fields, the sample correlation of independent values
    /// has standard deviation 1/√n ≈ 0.016; we call |r| > 4/√n correlated (false-alarm rate
    /// 6e-5). Points 0.3·L_corr apart share most of their interpolation weights (expected r ≈ 0.5
    /// for the trilinear field with offsets along one axis in a random position).
    #[test]
    fn correlation_within_and_beyond_the_correlation_length() {
        let lc = 1.0;
        let n = 4000;
        let (mut near, mut far) = (Vec::new(), Vec::new());
        for s in 0..n {
            let mut f = WeibullField::new(
                1.0,
                0.6,
                lc,
                [[0.0; 3], [10.0; 3]],
                rng(s as u64, Stream::FractureEnergy),
            );
            let p = [3.37, 4.21, 5.55];
            let a = f.value(p);
            near.push((a, f.value([p[0] + 0.3 * lc, p[1], p[2]])));
            far.push((a, f.value([p[0] + 2.1 * lc, p[1], p[2]])));
        }
        let corr = |v: &[(f64, f64)]| {
            let m = v.len() as f64;
            let (ma, mb) = (
                v.iter().map(|x| x.0).sum::<f64>() / m,
                v.iter().map(|x| x.1).sum::<f64>() / m,
            );
            let cov: f64 = v.iter().map(|x| (x.0 - ma) * (x.1 - mb)).sum();
            let va: f64 = v.iter().map(|x| (x.0 - ma).powi(2)).sum();
            let vb: f64 = v.iter().map(|x| (x.1 - mb).powi(2)).sum();
            cov / (va * vb).sqrt()
        };
        let limit = 4.0 / (n as f64).sqrt();
        let (rn, rf) = (corr(&near), corr(&far));
        assert!(rn > limit, "near correlation {rn}");
        assert!(rf.abs() < limit, "far correlation {rf}");
    }
}
