//! The surface of a platen, roller or jaw (deck `[[platen]] shape`, theory.md §6, "Loading
//! through contact"): a flat face or strip, the outside of a cylinder, or the inside of a
//! cylinder over an arc; which side of it a point lies on, its clearance, and the shortest move
//! that puts a point back on it. `crate::loading::platen` places it; the solver's contact
//! reads it.

/// The surface of a platen at rest; it moves by `u·normal`.
#[derive(Clone, Copy, Debug)]
pub enum Surface {
    /// A flat face through `point` with the outward normal `normal` (into the specimen); a
    /// strip when `strip` gives the width direction and half width.
    Plane {
        /// m
        point: [f64; 3],
        /// unit
        normal: [f64; 3],
        /// Width direction (unit) and half width (m).
        strip: Option<([f64; 3], f64)>,
    },
    /// The outside of a cylinder (a roller).
    Cylinder {
        /// Axis 0, 1 or 2.
        axis: usize,
        /// A point of the axis, m.
        center: [f64; 3],
        /// m
        radius: f64,
    },
    /// The inside of a cylinder over an arc (a curved jaw).
    Jaw {
        /// Axis 0, 1 or 2.
        axis: usize,
        /// A point of the axis, m.
        center: [f64; 3],
        /// m
        radius: f64,
        /// The direction from the centre to the middle of the arc (unit).
        towards: [f64; 3],
        /// The direction across the arc (unit) and half its chord, m.
        lateral: ([f64; 3], f64),
    },
}

/// `a·b`.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `p − c` without its component along axis `axis`.
fn across(p: [f64; 3], c: [f64; 3], axis: usize) -> [f64; 3] {
    let mut r: [f64; 3] = std::array::from_fn(|i| p[i] - c[i]);
    r[axis] = 0.0;
    r
}

impl Surface {
    /// The signed gap between point `x` and the surface moved by `offset`, m: positive where
    /// the point is free, negative inside the platen; `+∞` beside a strip or outside a jaw's arc.
    pub fn gap(&self, x: [f64; 3], offset: [f64; 3]) -> f64 {
        match self.face_and_edge(x, offset) {
            Ok((g, beyond)) if beyond <= 0.0 => g,
            _ => f64::INFINITY,
        }
    }

    /// How near `x` comes to the platen, m: the gap where it faces the surface, and beside a
    /// strip or a jaw (where the gap is infinite) its distance to the surface's nearer edge.
    /// Never more than the distance from `x` to the platen's body, so a node farther than a
    /// skin `s` cannot reach the platen before either has moved `s` (`solver::refresh`).
    pub fn clearance(&self, x: [f64; 3], offset: [f64; 3]) -> f64 {
        match self.face_and_edge(x, offset) {
            Ok((g, beyond)) if beyond <= 0.0 => g,
            Ok((g, beyond)) => beyond.hypot(g.max(0.0)),
            Err(behind) => behind,
        }
    }

    /// The signed distance of `x` from the surface's face along its normal (the gap, were the
    /// face unbounded) and how far beyond the nearer edge of a strip or a jaw it lies (m,
    /// negative within; −∞ for an unbounded plane or a roller). Behind a jaw's axis, where its
    /// arc faces away, `Err` with a lower bound of the distance to it: the arc lies beyond its
    /// chord, `√(R² − h²)` ahead of the axis.
    fn face_and_edge(&self, x: [f64; 3], offset: [f64; 3]) -> Result<(f64, f64), f64> {
        let moved = |p: [f64; 3]| std::array::from_fn(|i| p[i] + offset[i]);
        Ok(match self {
            Surface::Plane {
                point,
                normal,
                strip,
            } => {
                let p = moved(*point);
                let r: [f64; 3] = std::array::from_fn(|i| x[i] - p[i]);
                let beyond = strip.map_or(f64::NEG_INFINITY, |(w, hw)| dot(r, w).abs() - hw);
                (dot(r, *normal), beyond)
            }
            Surface::Cylinder {
                axis,
                center,
                radius,
            } => {
                let r = across(x, moved(*center), *axis);
                (dot(r, r).sqrt() - radius, f64::NEG_INFINITY)
            }
            Surface::Jaw {
                axis,
                center,
                radius,
                towards,
                lateral,
            } => {
                let r = across(x, moved(*center), *axis);
                let ahead = dot(r, *towards);
                if ahead <= 0.0 {
                    return Err((radius * radius - lateral.1 * lateral.1).max(0.0).sqrt() - ahead);
                }
                (
                    radius - dot(r, r).sqrt(),
                    dot(r, lateral.0).abs() - lateral.1,
                )
            }
        })
    }

    /// Whether `x` lies within `skin` of the platen: `clearance(x) <= skin`, with the
    /// faraway nodes of a plane or a roller turned down first without a square root (the
    /// scan of `solver::refresh` asks it of every node).
    #[inline]
    pub fn within(&self, x: [f64; 3], offset: [f64; 3], skin: f64) -> bool {
        match self {
            Surface::Plane { point, normal, .. } => {
                let r: [f64; 3] = std::array::from_fn(|i| x[i] - point[i] - offset[i]);
                dot(r, *normal) <= skin && self.clearance(x, offset) <= skin
            }
            Surface::Cylinder {
                axis,
                center,
                radius,
            } => {
                let c: [f64; 3] = std::array::from_fn(|i| center[i] + offset[i]);
                let r = across(x, c, *axis);
                dot(r, r) <= (radius + skin) * (radius + skin)
            }
            Surface::Jaw { .. } => self.clearance(x, offset) <= skin,
        }
    }

    /// For a strip or a jaw, how far `x` lies inside its width (m, along the width direction)
    /// and the unit direction out of its nearer side; `None` for an unbounded plane or a
    /// roller. A node that crossed the face by more than this came in through the side.
    pub fn side(&self, x: [f64; 3], offset: [f64; 3]) -> Option<(f64, [f64; 3])> {
        let (origin, (w, hw)) = match self {
            Surface::Plane {
                point,
                strip: Some(s),
                ..
            } => (*point, *s),
            Surface::Jaw {
                center, lateral, ..
            } => (*center, *lateral),
            _ => return None,
        };
        let r: [f64; 3] = std::array::from_fn(|i| x[i] - origin[i] - offset[i]);
        let along = dot(r, w);
        let out = if along >= 0.0 { w } else { w.map(|c| -c) };
        Some((hw - along.abs(), out))
    }

    /// The unit normal of the surface at (or nearest to) `x`, pointing out of the platen.
    pub fn normal_at(&self, x: [f64; 3], offset: [f64; 3]) -> [f64; 3] {
        let radial = |axis: usize, c: [f64; 3], sign: f64| {
            let c: [f64; 3] = std::array::from_fn(|i| c[i] + offset[i]);
            let r = across(x, c, axis);
            let d = dot(r, r).sqrt().max(f64::MIN_POSITIVE);
            r.map(|v| sign * v / d)
        };
        match self {
            Surface::Plane { normal, .. } => *normal,
            Surface::Cylinder { axis, center, .. } => radial(*axis, *center, 1.0),
            Surface::Jaw { axis, center, .. } => radial(*axis, *center, -1.0),
        }
    }
}
