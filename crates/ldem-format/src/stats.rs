//! Statistics of a study's runs (docs/files.md, "Studies"): the mean, the sample standard
//! deviation, the CV and the 95 % confidence interval of the mean, `mean ± t(0.975, n−1)·s/√n`
//! with Student's t, as `summary.csv` gives them and the study figures draw them.

/// Student's `t(0.975, df)` for df = 1…30 (two-sided 95 %); beyond, `1.96 + 2.4/df`, within
/// 0.1 % of the exact quantile from df = 30 on.
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => T[df - 1],
        _ => 1.96 + 2.4 / df as f64,
    }
}

/// `n, mean, std, cv, ci_low, ci_high` of the finite values of `v`.
pub fn stats(v: &[f64]) -> (usize, f64, f64, f64, f64, f64) {
    let x: Vec<f64> = v.iter().copied().filter(|a| a.is_finite()).collect();
    let n = x.len();
    if n == 0 {
        return (0, f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN);
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        (x.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        f64::NAN
    };
    let half = t975(n - 1) * sd / (n as f64).sqrt();
    (n, mean, sd, sd / mean.abs(), mean - half, mean + half)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean, sample standard deviation and the t interval of 2, 4, 4, 4, 5, 5, 7, 9 (mean 5,
    /// s = 2.138, t(0.975, 7) = 2.365): the textbook values.
    #[test]
    fn statistics_of_a_sample() {
        let (n, mean, sd, cv, lo, hi) = stats(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0, f64::NAN]);
        assert_eq!(n, 8);
        assert!((mean - 5.0).abs() < 1e-12);
        assert!((sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert!((cv - sd / 5.0).abs() < 1e-12);
        let half = 2.365 * sd / 8f64.sqrt();
        assert!((lo - (5.0 - half)).abs() < 1e-12 && (hi - (5.0 + half)).abs() < 1e-12);
        assert!((t975(60) - 2.000).abs() < 2e-3 && (t975(120) - 1.980).abs() < 2e-3);
    }
}
