//! Source location from arrival times at 4 or more sensors with a known wave speed, in 2-D or
//! 3-D.
//!
//! Unknowns: the source position `x` (D coordinates, m) and the origin time `t0` (s). Residual of
//! sensor `i` at `s_i` with arrival `t_i`: `r_i = t_i − t0 − |x − s_i| / v`. The solution
//! minimises `Σ r_i²` by Levenberg–Marquardt (the origin time is carried as `v·t0`, in metres, so
//! that the unknowns have one scale). Starting points: the linearised solution (differences of
//! the squared range equations, when the geometry gives one), the sensors' centroid, and points
//! between the centroid and each sensor; the best converged one is kept.
//!
//! The reported residual is the RMS of `r_i`, in s.

use serde::Serialize;

use crate::AeError;

/// A located source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SourceLocation<const D: usize> {
    /// Position, m.
    #[serde(with = "array_serde")]
    pub position: [f64; D],
    /// Origin time, s (same clock as the arrival times).
    pub origin_time_s: f64,
    /// RMS of the time residuals, s.
    pub residual_s: f64,
    /// Largest absolute time residual, s.
    pub max_residual_s: f64,
    /// Iterations of the winning start.
    pub iterations: usize,
}

mod array_serde {
    use serde::Serializer;
    pub fn serialize<S: Serializer, const D: usize>(v: &[f64; D], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter())
    }
}

/// Solves the small dense system `a·x = b` (n × n) by Gaussian elimination with partial pivoting;
/// `None` when singular.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let scale = a
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    for c in 0..n {
        let p = (c..n).max_by(|i, j| a[*i][c].abs().total_cmp(&a[*j][c].abs()))?;
        if a[p][c].abs() <= 1e-14 * scale {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        let (top, rest) = a.split_at_mut(c + 1);
        let pivot = &top[c];
        for (k, row) in rest.iter_mut().enumerate() {
            let f = row[c] / pivot[c];
            for (x, y) in row.iter_mut().zip(pivot.iter()).skip(c) {
                *x -= f * y;
            }
            b[c + 1 + k] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|k| a[c][k] * x[k]).sum();
        x[c] = (b[c] - s) / a[c][c];
    }
    if x.iter().all(|v| v.is_finite()) {
        Some(x)
    } else {
        None
    }
}

/// Least-squares solution of the overdetermined `rows·x = rhs` through the normal equations.
fn lstsq(rows: &[Vec<f64>], rhs: &[f64]) -> Option<Vec<f64>> {
    let m = rows.first()?.len();
    let mut ata = vec![vec![0.0; m]; m];
    let mut atb = vec![0.0; m];
    for (r, y) in rows.iter().zip(rhs) {
        for i in 0..m {
            atb[i] += r[i] * y;
            for j in 0..m {
                ata[i][j] += r[i] * r[j];
            }
        }
    }
    solve(ata, atb)
}

/// Residuals in metres, `v·t_i − τ − |x − s_i|` negated: `r_i = d_i + τ − v·t_i`, for the
/// parameters `p = (x, τ = v·t0)`.
fn residuals<const D: usize>(p: &[f64], s: &[[f64; D]], vt: &[f64]) -> Vec<f64> {
    s.iter()
        .zip(vt)
        .map(|(si, vti)| {
            let d = (0..D).map(|k| (p[k] - si[k]).powi(2)).sum::<f64>().sqrt();
            d + p[D] - vti
        })
        .collect()
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Levenberg–Marquardt from `p0`; returns the parameters, the cost and the iterations.
fn levenberg_marquardt<const D: usize>(
    p0: Vec<f64>,
    s: &[[f64; D]],
    vt: &[f64],
    length_scale: f64,
) -> (Vec<f64>, f64, usize) {
    let m = D + 1;
    let mut p = p0;
    let mut r = residuals(&p, s, vt);
    let mut c = cost(&r);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for it in 0..500 {
        iterations = it + 1;
        // Jacobian rows: (x − s_i)/d_i, 1.
        let jac: Vec<Vec<f64>> = s
            .iter()
            .map(|si| {
                let d = (0..D).map(|k| (p[k] - si[k]).powi(2)).sum::<f64>().sqrt();
                let mut row: Vec<f64> = (0..D)
                    .map(|k| if d > 0.0 { (p[k] - si[k]) / d } else { 0.0 })
                    .collect();
                row.push(1.0);
                row
            })
            .collect();
        let mut jtj = vec![vec![0.0; m]; m];
        let mut jtr = vec![0.0; m];
        for (row, ri) in jac.iter().zip(&r) {
            for i in 0..m {
                jtr[i] -= row[i] * ri;
                for j in 0..m {
                    jtj[i][j] += row[i] * row[j];
                }
            }
        }
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for (i, row) in a.iter_mut().enumerate() {
                row[i] += lambda * (jtj[i][i] + 1e-12);
            }
            let Some(dp) = solve(a, jtr.clone()) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = p.iter().zip(&dp).map(|(a, b)| a + b).collect();
            let rt = residuals(&trial, s, vt);
            let ct = cost(&rt);
            if ct <= c {
                let step = dp.iter().map(|v| v * v).sum::<f64>().sqrt();
                p = trial;
                r = rt;
                let old = c;
                c = ct;
                lambda = (lambda * 0.3).max(1e-12);
                improved = true;
                if step <= 1e-14 * length_scale || old - c <= 1e-30 * length_scale.powi(2) {
                    return (p, c, iterations);
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (p, c, iterations)
}

/// The dimension of the space the sensors span (0 for one point, 1 collinear, 2 coplanar, …):
/// Gram–Schmidt on their offsets from the first, an offset counting when its part outside the
/// span so far exceeds 1e-9 of the array's size. Below `D` the location is ambiguous: a source
/// and its mirror image across the sensors' line (or plane) give the same arrival times.
pub fn sensor_span<const D: usize>(sensors: &[[f64; D]]) -> usize {
    let Some(first) = sensors.first() else {
        return 0;
    };
    let offsets: Vec<[f64; D]> = sensors
        .iter()
        .map(|p| std::array::from_fn(|i| p[i] - first[i]))
        .collect();
    let norm = |v: &[f64; D]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let size = offsets.iter().map(norm).fold(0.0, f64::max);
    let mut basis: Vec<[f64; D]> = Vec::new();
    for o in &offsets {
        let mut r = *o;
        for b in &basis {
            let d: f64 = (0..D).map(|i| r[i] * b[i]).sum();
            (0..D).for_each(|i| r[i] -= d * b[i]);
        }
        let n = norm(&r);
        if n > 1e-9 * size {
            basis.push(r.map(|x| x / n));
        }
    }
    basis.len()
}

/// Locates the source of `times` (s, one per sensor) recorded at `sensors` (m) for the wave
/// speed `speed` (m/s). Needs at least `max(4, D + 1)` sensors.
pub fn locate<const D: usize>(
    sensors: &[[f64; D]],
    times: &[f64],
    speed: f64,
) -> Result<SourceLocation<D>, AeError> {
    check_inputs(sensors, times, speed)?;
    // Times relative to the earliest arrival keep full precision for clocks like 3.99 s.
    let t_ref = times.iter().cloned().fold(f64::INFINITY, f64::min);
    let vt: Vec<f64> = times.iter().map(|t| speed * (t - t_ref)).collect();
    let n = sensors.len();
    let centroid = centroid_of(sensors);
    let length_scale = sensors
        .iter()
        .map(|s| {
            (0..D)
                .map(|k| (s[k] - centroid[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0f64, f64::max)
        .max(1e-12);
    let mut best: Option<(Vec<f64>, f64, usize)> = None;
    for p0 in starting_points(sensors, &vt, &centroid) {
        let (p, c, it) = levenberg_marquardt(p0, sensors, &vt, length_scale);
        if p.iter().all(|v| v.is_finite()) && best.as_ref().is_none_or(|b| c < b.1) {
            best = Some((p, c, it));
        }
    }
    let (p, _, iterations) = best.ok_or(AeError::Location {
        reason: "no start converged".into(),
    })?;
    let r = residuals(&p, sensors, &vt);
    let rms_m = (cost(&r) / n as f64).sqrt();
    let max_m = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut position = [0.0; D];
    position.copy_from_slice(&p[..D]);
    Ok(SourceLocation {
        position,
        origin_time_s: t_ref + p[D] / speed,
        residual_s: rms_m / speed,
        max_residual_s: max_m / speed,
        iterations,
    })
}

/// Refuses a location that cannot be made: a dimension of 0, a speed that is not positive,
/// times that do not match the sensors, too few sensors, or a value that is not finite.
fn check_inputs<const D: usize>(
    sensors: &[[f64; D]],
    times: &[f64],
    speed: f64,
) -> Result<(), AeError> {
    if D == 0 {
        return Err(AeError::param("dimension", D, "must be 2 or 3"));
    }
    if !(speed.is_finite() && speed > 0.0) {
        return Err(AeError::param(
            "speed",
            speed,
            "must be a finite speed > 0 m/s",
        ));
    }
    if sensors.len() != times.len() {
        return Err(AeError::param(
            "times",
            times.len(),
            "must have one arrival time per sensor",
        ));
    }
    let need = 4.max(D + 1);
    if sensors.len() < need {
        return Err(AeError::TooFewData {
            what: "source location (sensors)".into(),
            got: sensors.len(),
            need,
        });
    }
    if sensors
        .iter()
        .flatten()
        .chain(times)
        .any(|v| !v.is_finite())
    {
        return Err(AeError::Location {
            reason: "a sensor position or arrival time is not finite".into(),
        });
    }
    Ok(())
}

/// The mean of the sensors' positions.
fn centroid_of<const D: usize>(sensors: &[[f64; D]]) -> [f64; D] {
    let n = sensors.len();
    let mut centroid = [0.0; D];
    for s in sensors {
        for k in 0..D {
            centroid[k] += s[k] / n as f64;
        }
    }
    centroid
}

/// The starts of the iteration, as (position, `v·τ`): the linearised least-squares solution
/// when there are more equations than unknowns, the centroid, and the midpoint between the
/// centroid and each sensor, each with its best `τ`.
fn starting_points<const D: usize>(
    sensors: &[[f64; D]],
    vt: &[f64],
    centroid: &[f64; D],
) -> Vec<Vec<f64>> {
    let n = sensors.len();
    let mut starts: Vec<Vec<f64>> = Vec::new();
    // Linearised: 2(s_i − s_0)·x − 2(vt_i − vt_0)·τ = |s_i|² − |s_0|² − (vt_i² − vt_0²).
    let rows: Vec<Vec<f64>> = (1..n)
        .map(|i| {
            let mut r: Vec<f64> = (0..D)
                .map(|k| 2.0 * (sensors[i][k] - sensors[0][k]))
                .collect();
            r.push(-2.0 * (vt[i] - vt[0]));
            r
        })
        .collect();
    let rhs: Vec<f64> = (1..n)
        .map(|i| {
            let n2 = |s: &[f64; D]| s.iter().map(|v| v * v).sum::<f64>();
            n2(&sensors[i]) - n2(&sensors[0]) - (vt[i] * vt[i] - vt[0] * vt[0])
        })
        .collect();
    if rows.len() > D {
        if let Some(sol) = lstsq(&rows, &rhs) {
            starts.push(sol);
        }
    }
    let tau_for = |x: &[f64]| {
        // the best τ for a fixed position: mean of vt_i − d_i
        let d: f64 = sensors
            .iter()
            .zip(vt)
            .map(|(s, v)| v - (0..D).map(|k| (x[k] - s[k]).powi(2)).sum::<f64>().sqrt())
            .sum();
        d / n as f64
    };
    let mut c: Vec<f64> = centroid.to_vec();
    c.push(tau_for(&c));
    starts.push(c);
    for s in sensors {
        let mut p: Vec<f64> = (0..D).map(|k| 0.5 * (s[k] + centroid[k])).collect();
        p.push(tau_for(&p));
        starts.push(p);
    }
    starts
}
