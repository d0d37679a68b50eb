//! The spherical seat of a flat platen (deck `[[platen]] rotation = "free"`, theory.md §6,
//! "Spherical seat"): the platen tilts about two axes in its face through its seat point, the
//! face's `point`, as the upper platen of a compression machine does on its ball, so that the
//! resultant of the contact forces passes through the seat. This file owns the tilt axes, the
//! rotational inertia, the tilted surface (Rodrigues' rotation of the normal and width
//! direction about the seat), the levers and moment of the contact reactions about the seat,
//! and the central-difference prediction of the tilt, `I·θ̈_k = M_k − D_f·I·θ̇_k` for each axis
//! `k` under the moment of the previous step (`solver::settle` makes it that of the step).

use crate::loading::surface::{dot, Surface};

/// A platen's spherical seat.
#[derive(Clone, Copy, Debug)]
pub struct Seat {
    /// The seat point at rest, m (the face's `point`, after seating).
    pub point: [f64; 3],
    /// The two tilt axes at rest, unit, in the face and perpendicular to each other.
    pub axes: [[f64; 3]; 2],
    /// Moment of inertia about each axis, kg·m² (`∞`: the candidates lie on that axis's line
    /// and give no lever, so the platen does not tilt about it).
    pub inertia: [f64; 2],
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalised(v: [f64; 3]) -> [f64; 3] {
    let n = dot(v, v).sqrt();
    v.map(|c| c / n)
}

/// `v` rotated by the rotation vector `phi` (its direction the axis, its length the angle).
pub fn rotate(v: [f64; 3], phi: [f64; 3]) -> [f64; 3] {
    let angle = dot(phi, phi).sqrt();
    if angle == 0.0 {
        return v;
    }
    let k = phi.map(|c| c / angle);
    let (s, c) = angle.sin_cos();
    let kxv = cross(k, v);
    let kv = dot(k, v);
    std::array::from_fn(|i| v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c))
}

impl Seat {
    /// The seat of a flat platen with unit `normal`, seated at `point`, whose candidate nodes
    /// at rest are `x` with masses `m`: the first axis along the strip's width direction
    /// `width` when it has one (else the lattice axis most across the normal, projected into
    /// the face), the second `normal × first`; the inertia about each axis that of the
    /// candidates' masses about it, as a force platen's default mass is theirs.
    pub fn new(
        point: [f64; 3],
        normal: [f64; 3],
        width: Option<[f64; 3]>,
        x: impl Iterator<Item = ([f64; 3], f64)>,
    ) -> Seat {
        let first = width.unwrap_or_else(|| {
            let axis = (0..3)
                .min_by(|&a, &b| normal[a].abs().total_cmp(&normal[b].abs()))
                .unwrap();
            let mut e = [0.0; 3];
            e[axis] = 1.0;
            let along = dot(e, normal);
            normalised(std::array::from_fn(|i| e[i] - along * normal[i]))
        });
        let second = cross(normal, first);
        let mut inertia = [0.0; 2];
        for (p, m) in x {
            let r: [f64; 3] = std::array::from_fn(|i| p[i] - point[i]);
            // a tilt about the first axis moves a node by its lever along the second
            inertia[0] += m * dot(r, second).powi(2);
            inertia[1] += m * dot(r, first).powi(2);
        }
        Seat {
            point,
            axes: [first, second],
            inertia: inertia.map(|i| if i > 0.0 { i } else { f64::INFINITY }),
        }
    }

    /// The rotation vector of the tilt `tilt` (rad about each axis).
    pub fn rotation(&self, tilt: [f64; 2]) -> [f64; 3] {
        std::array::from_fn(|i| tilt[0] * self.axes[0][i] + tilt[1] * self.axes[1][i])
    }

    /// The flat surface `rest` tilted by `tilt` about its seat point.
    pub fn tilted(&self, rest: Surface, tilt: [f64; 2]) -> Surface {
        let phi = self.rotation(tilt);
        match rest {
            Surface::Plane {
                point,
                normal,
                strip,
            } => Surface::Plane {
                point,
                normal: rotate(normal, phi),
                strip: strip.map(|(w, hw)| (rotate(w, phi), hw)),
            },
            other => other,
        }
    }

    /// The two tilt axes `e'_k` at the tilt `tilt`.
    pub fn tilted_axes(&self, tilt: [f64; 2]) -> [[f64; 3]; 2] {
        let phi = self.rotation(tilt);
        self.axes.map(|e| rotate(e, phi))
    }

    /// How far the platen's face at `x` moves per radian of tilt about each tilted axis
    /// (`axes`, from [`Seat::tilted_axes`]) through the seat `centre`: `e'_k × (x − centre)`,
    /// m/rad.
    pub fn levers(axes: [[f64; 3]; 2], centre: [f64; 3], x: [f64; 3]) -> [[f64; 3]; 2] {
        let arm: [f64; 3] = std::array::from_fn(|i| x[i] - centre[i]);
        axes.map(|e| cross(e, arm))
    }

    /// The moment about each tilted axis, N·m, on the platen of the reactions of the nodes at
    /// `x` that it pushes with the forces `r` (the platen feels `−r`), about the seat `centre`:
    /// `M_k = −Σ r·(e'_k × (x − centre))`.
    pub fn moment(
        &self,
        tilt: [f64; 2],
        centre: [f64; 3],
        pushes: impl Iterator<Item = ([f64; 3], [f64; 3])>,
    ) -> [f64; 2] {
        let axes = self.tilted_axes(tilt);
        let mut m = [0.0; 2];
        for (x, r) in pushes {
            let g = Seat::levers(axes, centre, x);
            (0..2).for_each(|k| m[k] -= dot(r, g[k]));
        }
        m
    }

    /// One central-difference step of the tilt under the moment `moment` (at `t_n`), with
    /// mass-proportional damping `damping` (`D_f`) over `dt`: updates `spin` (`θ̇` at
    /// `t_{n+½}`) and `tilt` (at `t_{n+1}`). This is the prediction that `solver::settle` makes
    /// exact with the moment of the step itself, and whose energy it counts.
    pub fn step(
        &self,
        tilt: &mut [f64; 2],
        spin: &mut [f64; 2],
        moment: [f64; 2],
        dt: f64,
        damping: f64,
    ) {
        let c = 0.5 * damping * dt;
        for k in 0..2 {
            let i = self.inertia[k];
            if !i.is_finite() {
                continue;
            }
            spin[k] = ((1.0 - c) * spin[k] + dt * moment[k] / i) / (1.0 + c);
            tilt[k] += dt * spin[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quarter turn about z takes x to y; a rotation keeps lengths.
    #[test]
    fn rodrigues_turns_x_into_y() {
        let r = rotate([1.0, 0.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        assert!((r[0]).abs() < 1e-15 && (r[1] - 1.0).abs() < 1e-15 && r[2].abs() < 1e-15);
        let v = rotate([0.3, -1.2, 2.0], [0.1, 0.2, -0.3]);
        assert!((dot(v, v) - (0.09 + 1.44 + 4.0)).abs() < 1e-12);
    }

    /// Four unit masses at (±1, 0, ±2) under a platen of normal −y seated at the origin: axes x
    /// and z (the second `n × first`), inertia 4·2² about x (levers along z) and 4·1² about z.
    /// A push of 1 N at (1, 0, 0) along −y (into the specimen) turns the platen by +1 N·m
    /// about z: the node pushes back up on the platen's +x side, `(1, 0, 0) × (0, 1, 0)`.
    #[test]
    fn inertia_and_moment_of_a_square_of_nodes() {
        let x = [
            [1.0, 0.0, 2.0],
            [-1.0, 0.0, 2.0],
            [1.0, 0.0, -2.0],
            [-1.0, 0.0, -2.0],
        ];
        let s = Seat::new(
            [0.0; 3],
            [0.0, -1.0, 0.0],
            None,
            x.iter().map(|&p| (p, 1.0)),
        );
        assert_eq!(s.axes[0], [1.0, 0.0, 0.0]);
        assert_eq!(s.axes[1], [0.0, 0.0, 1.0]);
        assert_eq!(s.inertia, [16.0, 4.0]);
        let m = s.moment(
            [0.0; 2],
            [0.0; 3],
            [([1.0, 0.0, 0.0], [0.0, -1.0, 0.0])].into_iter(),
        );
        assert_eq!(m, [0.0, 1.0]);
    }
}
