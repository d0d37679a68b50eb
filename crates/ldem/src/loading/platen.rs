//! Platens, rollers and jaws (deck `[[platen]]`): rigid bodies that load the specimen as a
//! testing machine does, through unilateral contact with its nodes (theory.md §6, "Loading
//! through contact"). This file owns their geometry — which side of its surface a point lies
//! on and the shortest move that puts it back on the surface — the choice of candidate nodes,
//! and how each platen is driven: a prescribed motion along its normal, a prescribed total
//! force with the platen's own mass (Newton's law), or a servo that makes a gauge follow a rate.
//! The solver applies the contact (`solver::contact`).

use crate::deck::platen::unit;
use crate::deck::{Deck, PlatenDeck, PlatenMotionDeck, PlatenShapeDeck};
use crate::error::ModelError;
use crate::geometry::lattice::Lattice;
use crate::loading::seat::Seat;
use crate::loading::surface::{dot, Surface};
use crate::loading::time_function::TimeFunction;
use std::sync::Arc;

/// How a platen moves along its normal.
#[derive(Clone, Debug)]
pub enum Drive {
    /// `u(t)` prescribed: a time function, or none (fixed).
    Prescribed(Option<TimeFunction>),
    /// A total force `F(t)` (N) along the normal; the platen of mass `mass` moves by Newton's
    /// law under `F` minus the contact forces, with the model's damping.
    Force {
        /// `[[t, F], …]`
        table: Arc<Vec<[f64; 2]>>,
        /// kg
        mass: f64,
    },
    /// Velocity `gain·(e + ∫e dt / T_i)` with the error `e = rate·t − d(t)`, `d` the reading
    /// of gauge `gauge` since the start (a proportional loop when `reset` = `1/T_i` is 0).
    Servo {
        /// Index in [`crate::model::Model::gauges`].
        gauge: usize,
        /// m/s
        rate: f64,
        /// 1/s
        gain: f64,
        /// `1/T_i`, 1/s: the integral action's weight, 0 for none.
        reset: f64,
    },
}

/// A platen of the model.
#[derive(Clone, Debug)]
pub struct Platen {
    /// Name (history columns, summary channel).
    pub name: String,
    /// Its surface at rest.
    pub surface: Surface,
    /// The unit direction it moves and pushes in (zero for a fixed roller given none).
    pub normal: [f64; 3],
    /// How it moves.
    pub drive: Drive,
    /// Nodes in contact do not slide along it.
    pub stick: bool,
    /// The nodes that may touch it at rest: those within [`Platen::reach`] of its surface and
    /// within [`SKIN_MODULES`] of its edges (the solver adds those that come near later).
    pub candidates: Vec<u32>,
    /// For each candidate, the gap its cap fills at rest, m (zero where it bears bare): a
    /// capped node is held at that distance from the surface, an uncapped one on it.
    pub cap: Vec<f64>,
    /// How far it may travel along its normal, m: its candidates cover this much indentation.
    pub reach: f64,
    /// Smallest gap between its surface and a node at rest, m (≥ 0: it touches or is clear).
    pub initial_gap: f64,
    /// How far it was moved back along its normal to seat on the specimen at rest, m.
    pub seating: f64,
    /// Its spherical seat, when it tilts freely (`rotation = "free"`, a flat platen).
    pub seat: Option<Seat>,
}

/// Seats a platen that cuts into the specimen at rest (the nodes of a perturbed mesh stand out
/// of the ideal face by a few per cent of `L`): moves it back along its normal until its surface
/// touches the outermost node, as a testing machine's platen is brought to bear before a test.
/// Returns the surface and the distance it moved; a platen that would move more than one module
/// length, or a fixed roller given no normal, is refused.
fn seat(
    mut surface: Surface,
    normal: [f64; 3],
    x0: &[[f64; 3]],
    l: f64,
    key: &str,
) -> Result<(Surface, f64), ModelError> {
    let mut moved = 0.0;
    for _ in 0..50 {
        let offset = normal.map(|e| -e * moved);
        let gap = x0
            .iter()
            .map(|x| surface.gap(*x, offset))
            .fold(f64::INFINITY, f64::min);
        if gap >= -1e-9 * l {
            break;
        }
        if normal == [0.0; 3] || moved - gap > l {
            return Err(ModelError::invalid(
                format!("{key}.shape"),
                format!(
                    "the platen cuts {:.4e} m into the specimen at rest: place its surface on \
                     the specimen's face (ldem seats a platen that cuts in by less than one \
                     module length, along its normal)",
                    moved - gap
                ),
            ));
        }
        moved -= gap;
    }
    let shift = normal.map(|e| -e * moved);
    match &mut surface {
        Surface::Plane { point, .. } => (0..3).for_each(|c| point[c] += shift[c]),
        Surface::Cylinder { center, .. } | Surface::Jaw { center, .. } => {
            (0..3).for_each(|c| center[c] += shift[c])
        }
    }
    Ok((surface, moved))
}

/// The default servo's time constant in P-wave transits across the specimen (the diagonal of
/// its bounding box over `sqrt(E/ρ)`): the gauge answers the platen after at most about one
/// transit, and a proportional loop with a delay `T` is stable for `gain·r·T` below π/2, with
/// `r` the gauge's opening per unit of platen travel. At `gain = 1/(4·transit)` that holds with
/// a margin of six for `r ≤ 1`, and the loop stays clear of the contact's own chatter: at one
/// transit the notched beam's load swung by ±30 % about its mean while the CMOD rate held. A
/// notched beam's CMOD opens at 0.26 of the deflection while it is elastic and about half of it
/// once cracked, so the loop's time constant `1/(gain·r)` is 8–16 transits (on the beam preset
/// the damping bound of [`default_servo_gain`] sets it at 4–8 ms, against a test of 80 ms).
pub const SERVO_TRANSITS: f64 = 4.0;

/// The default gain of a servo (1/s) on a specimen whose P-wave transit takes `transit` s, under
/// mass-proportional damping `damping` (`D_f`, 1/s): `1/(SERVO_TRANSITS·transit)`, and at most
/// `D_f`. The second bound is the structure's own: a proportional loop that drives a platen's
/// velocity against a vibration mode damped by `D_f` (`2ζω = D_f` for every mode) has a gain
/// margin of about `D_f/(gain·r)` at the mode's frequency, whatever the mode, so a small
/// specimen (a short transit) with the paper's `D_f` would get a loop that rings the specimen's
/// first bending mode into chatter on its rollers. Measured on an elastic 96 × 24 × 2 mm beam
/// (`D_f` = 500 1/s, `r` = 0.7): stable at gains of 250, 500 and 1 000 1/s, ringing to a 96 %
/// load drop at 2 000 (docs/notes/servo-and-snap-back.md). Without mass damping only the transit bound holds.
pub fn default_servo_gain(transit: f64, damping: f64) -> f64 {
    let gain = 1.0 / (SERVO_TRANSITS * transit);
    if damping > 0.0 {
        gain.min(damping)
    } else {
        gain
    }
}

/// The skin of a platen's contact, in module lengths: every node within it of the platen
/// (its `Surface::clearance`) is one of its candidates, at rest and at every refresh.
pub const SKIN_MODULES: f64 = 2.0;

/// The platens a node may touch at once: three, a corner of a specimen between three platens.
pub const PLATENS_PER_NODE: usize = 3;

/// A warning when some node is a candidate of more platens than [`PLATENS_PER_NODE`] (its
/// contact takes the first of them only), naming the node and its platens.
pub fn crowding_warning(platens: &[Platen], x0: &[[f64; 3]]) -> Option<String> {
    let mut count = vec![0usize; x0.len()];
    for p in platens {
        p.candidates.iter().for_each(|&n| count[n as usize] += 1);
    }
    let n = count.iter().position(|&c| c > PLATENS_PER_NODE)?;
    let names: Vec<&str> = platens
        .iter()
        .filter(|p| p.candidates.contains(&(n as u32)))
        .map(|p| p.name.as_str())
        .collect();
    Some(format!(
        "node {n} (at {:?} m) lies near {} platens ({}): its contact takes the first \
         {PLATENS_PER_NODE} only; keep the platens' edges apart by more than two module lengths",
        x0[n],
        names.len(),
        names.join(", ")
    ))
}

/// Travel allowed to a force- or servo-driven platen, as a fraction of the specimen's size.
pub const FREE_TRAVEL_FRACTION: f64 = 0.005;

/// A cap may be at most this many module lengths deep: deeper, it would reach past the
/// specimen's first layer of modules.
pub const CAP_MODULES: f64 = 2.0;

/// The gap a platen's cap of depth `depth` fills at each candidate `(node, gap)`: the gap
/// itself for a corner node on the specimen's surface that faces the platen (its outward
/// normal within 75° of the platen's, against it) and lies within `depth` of the seated
/// surface; zero for the others. The cap is the capping compound of a concrete cylinder or
/// the bearing strip of a splitting test: it fills the steps of a lattice's face, so that a
/// rotated lattice is loaded over the same width as an aligned one.
fn capped_gaps(
    depth: Option<f64>,
    surface: &Surface,
    lattice: &Lattice,
    gaps: &[(u32, f64)],
    l: f64,
    key: &str,
) -> Result<Vec<f64>, ModelError> {
    let Some(depth) = depth else {
        return Ok(vec![0.0; gaps.len()]);
    };
    if depth > CAP_MODULES * l {
        return Err(ModelError::invalid(
            format!("{key}.cap"),
            format!(
                "{depth:.4e} m is deeper than {CAP_MODULES} module lengths ({:.4e} m): a cap \
                 fills the steps of the specimen's face, it does not reach into it",
                CAP_MODULES * l
            ),
        ));
    }
    let x = &lattice.positions;
    Ok(gaps
        .iter()
        .map(|&(n, g)| {
            let outward = lattice.surface_normal[n as usize];
            let facing = dot(outward, surface.normal_at(x[n as usize], [0.0; 3])) < -0.25;
            if facing && g <= depth {
                g.max(f64::MIN_POSITIVE) // a capped node at the surface counts as capped
            } else {
                0.0
            }
        })
        .collect())
}

/// The surface and direction of motion of a platen deck.
fn surface_of(p: &PlatenDeck, key: &str) -> Result<(Surface, [f64; 3]), ModelError> {
    let centre3 = |axis: usize, c: [f64; 2]| {
        let mut v = [0.0; 3];
        let others: Vec<usize> = (0..3).filter(|&i| i != axis).collect();
        v[others[0]] = c[0];
        v[others[1]] = c[1];
        v
    };
    Ok(match &p.shape {
        PlatenShapeDeck::Plane {
            point,
            normal,
            half_width,
            width_axis,
        } => {
            let n = unit(&format!("{key}.shape.plane.normal"), *normal)?;
            let strip = match (half_width, width_axis) {
                (Some(w), Some(a)) => {
                    let mut d = [0.0; 3];
                    d[a.index()] = 1.0;
                    Some((d, *w))
                }
                _ => None,
            };
            (
                Surface::Plane {
                    point: *point,
                    normal: n,
                    strip,
                },
                n,
            )
        }
        PlatenShapeDeck::Cylinder {
            axis,
            center,
            radius,
            normal,
        } => {
            let n = match normal {
                Some(v) => unit(&format!("{key}.shape.cylinder.normal"), *v)?,
                None => [0.0; 3],
            };
            let axis = axis.index();
            (
                Surface::Cylinder {
                    axis,
                    center: centre3(axis, *center),
                    radius: *radius,
                },
                n,
            )
        }
        PlatenShapeDeck::Jaw {
            axis,
            center,
            radius,
            normal,
            half_width,
        } => {
            let n = unit(&format!("{key}.shape.jaw.normal"), *normal)?;
            let a = axis.index();
            let mut e = [0.0; 3];
            e[a] = 1.0;
            // lateral = axis × normal
            let lat = [
                e[1] * n[2] - e[2] * n[1],
                e[2] * n[0] - e[0] * n[2],
                e[0] * n[1] - e[1] * n[0],
            ];
            let towards = n.map(|v| -v);
            let surface = Surface::Jaw {
                axis: a,
                center: centre3(a, *center),
                radius: *radius,
                towards,
                lateral: (lat, *half_width),
            };
            (surface, n)
        }
    })
}

/// The largest `|u(t)|` of a prescribed motion over `[0, duration]`.
fn largest_travel(f: &TimeFunction, duration: f64) -> f64 {
    match f {
        TimeFunction::Linear(_) | TimeFunction::Ramp { .. } => f.at(duration).abs(),
        TimeFunction::Table(t) => t
            .iter()
            .filter(|p| p[0] <= duration)
            .map(|p| p[1].abs())
            .fold(f.at(duration).abs(), f64::max),
    }
}

impl Platen {
    /// Builds platen `i` of `deck` on the model's lattice at its initial positions `x0`
    /// (perturbed), with the nodal masses `mass` (kg) and `gauge_names` for servos.
    pub fn build(
        i: usize,
        deck: &Deck,
        lattice: &Lattice,
        x0: &[[f64; 3]],
        mass: &[f64],
        gauge_names: &[String],
    ) -> Result<Platen, ModelError> {
        let p = &deck.platen[i];
        let key = format!("platen[{i}] ({})", p.name);
        let (surface, normal) = surface_of(p, &key)?;
        let size = lattice.diagonal();
        let duration = deck.solver.duration;
        let l = lattice.module_length;
        let (drive, travel) = match &p.motion {
            PlatenMotionDeck::Keyword(_) => (Drive::Prescribed(None), 0.0),
            PlatenMotionDeck::Velocity { velocity, ramp } => {
                let f = TimeFunction::velocity(*velocity, *ramp);
                let t = largest_travel(&f, duration);
                (Drive::Prescribed(Some(f)), t)
            }
            PlatenMotionDeck::Table { table } => {
                let f = TimeFunction::Table(Arc::new(table.clone()));
                let t = largest_travel(&f, duration);
                (Drive::Prescribed(Some(f)), t)
            }
            PlatenMotionDeck::Force { force } => (
                Drive::Force {
                    table: Arc::new(force.clone()),
                    mass: p.mass.unwrap_or(0.0), // default set below, from the candidates
                },
                FREE_TRAVEL_FRACTION * size,
            ),
            PlatenMotionDeck::Servo { servo } => {
                let gauge = gauge_names
                    .iter()
                    .position(|g| g == &servo.gauge)
                    .expect("validated");
                let m = &deck.material;
                let transit = size / (m.young_modulus / m.density).sqrt();
                let gain = servo
                    .gain
                    .unwrap_or_else(|| default_servo_gain(transit, deck.solver.damping));
                (
                    Drive::Servo {
                        gauge,
                        rate: servo.rate,
                        gain,
                        reset: servo.integral_time.map_or(0.0, |t| 1.0 / t),
                    },
                    FREE_TRAVEL_FRACTION * size,
                )
            }
        };
        let reach = travel + 2.0 * l;
        let (surface, seating) = seat(surface, normal, x0, l, &key)?;
        let gaps: Vec<(u32, f64)> = (0..x0.len() as u32)
            .map(|n| (n, surface.gap(x0[n as usize], [0.0; 3])))
            .filter(|&(n, g)| {
                g <= reach + l || surface.clearance(x0[n as usize], [0.0; 3]) <= SKIN_MODULES * l
            })
            .collect();
        let initial_gap = gaps.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
        // the nodes it faces (not those beside its edges) give its default mass and inertia
        let facing = || gaps.iter().filter(|g| g.1 <= reach + l);
        if facing().next().is_none() {
            return Err(ModelError::invalid(
                format!("{key}.shape"),
                format!(
                    "no node lies within {:.4e} m of the platen: it would touch nothing",
                    reach + l
                ),
            ));
        }
        let cap = capped_gaps(p.cap, &surface, lattice, &gaps, l, &key)?;
        let drive = match drive {
            Drive::Force { table, mass: 0.0 } => Drive::Force {
                table,
                mass: facing().map(|g| mass[g.0 as usize]).sum(),
            },
            d => d,
        };
        let seat = match surface {
            Surface::Plane { point, strip, .. } if p.rotation == "free" => Some(Seat::new(
                point,
                normal,
                strip.map(|s| s.0),
                facing().map(|g| (x0[g.0 as usize], mass[g.0 as usize])),
            )),
            _ => None,
        };
        Ok(Platen {
            name: p.name.clone(),
            surface,
            normal,
            drive,
            stick: p.friction == "stick",
            candidates: gaps.iter().map(|g| g.0).collect(),
            cap,
            reach,
            initial_gap,
            seating,
            seat,
        })
    }

    /// Whether it moves (anything but a fixed support).
    pub fn moves(&self) -> bool {
        !matches!(self.drive, Drive::Prescribed(None))
    }

    /// The drive as a word: `fixed`, `prescribed`, `force` or `servo`.
    pub fn drive_name(&self) -> &'static str {
        match self.drive {
            Drive::Prescribed(None) => "fixed",
            Drive::Prescribed(Some(_)) => "prescribed",
            Drive::Force { .. } => "force",
            Drive::Servo { .. } => "servo",
        }
    }

    /// Its displacement `u(t)` along the normal when prescribed, m.
    pub fn prescribed_u(&self, t: f64) -> Option<f64> {
        match &self.drive {
            Drive::Prescribed(f) => Some(f.as_ref().map_or(0.0, |f| f.at(t))),
            _ => None,
        }
    }

    /// The prescribed force at `t`, N (force control only).
    pub fn force_at(&self, t: f64) -> Option<f64> {
        match &self.drive {
            Drive::Force { table, .. } => Some(crate::deck::interpolate(table, t)),
            _ => None,
        }
    }

    /// Renumbers its candidate nodes (`new_of[old]`), keeping them sorted with their caps.
    pub fn renumber(&mut self, new_of: &[u32]) {
        let mut pairs: Vec<(u32, f64)> = self
            .candidates
            .iter()
            .zip(&self.cap)
            .map(|(&n, &c)| (new_of[n as usize], c))
            .collect();
        pairs.sort_unstable_by_key(|p| p.0);
        (self.candidates, self.cap) = pairs.into_iter().unzip();
    }

    /// Its surface at the tilt `tilt` (its rest surface when it has no seat), before its
    /// translation along the normal.
    pub fn surface_at(&self, tilt: [f64; 2]) -> Surface {
        match &self.seat {
            Some(s) => s.tilted(self.surface, tilt),
            None => self.surface,
        }
    }

    /// Its surface and offset at the displacement `u` along its normal and the tilt `tilt`:
    /// where it is at that moment (`Surface::gap` takes the two).
    pub fn placed(&self, u: f64, tilt: [f64; 2]) -> (Surface, [f64; 3]) {
        (self.surface_at(tilt), self.normal.map(|e| e * u))
    }

    /// How many of its candidates bear on it through its cap from the start.
    pub fn capped(&self) -> usize {
        self.cap.iter().filter(|&&c| c > 0.0).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clearance is a lower bound of the distance to the platen's body, by hand geometry:
    /// for a strip (face y = 0, |x| ≤ 1, pushing towards −y) a point facing it at height 0.3
    /// is 0.3 away, one 0.4 beyond its edge and 0.3 up is 0.5 away (3-4-5), one beside it below
    /// the face 0.4 (its side); for a jaw of radius 2 and half chord 1.2 (its arc `√(4 − 1.44)`
    /// = 1.6 ahead of its axis at the least) a point 1 behind the axis is at least 2.6 away; a
    /// roller's clearance is the gap. `within` agrees with `clearance ≤ skin` for each.
    #[test]
    fn clearance_is_the_distance_to_a_strip_and_a_bound_behind_a_jaw() {
        let strip = Surface::Plane {
            point: [0.0; 3],
            normal: [0.0, -1.0, 0.0],
            strip: Some(([1.0, 0.0, 0.0], 1.0)),
        };
        let o = [0.0; 3];
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(strip.clearance([0.5, -0.3, 0.0], o), 0.3));
        assert!(close(strip.clearance([1.4, -0.3, 0.0], o), 0.5));
        assert!(close(strip.clearance([1.4, 0.2, 0.0], o), 0.4));
        assert!(strip.gap([1.4, -0.3, 0.0], o).is_infinite());
        let jaw = Surface::Jaw {
            axis: 2,
            center: [0.0; 3],
            radius: 2.0,
            towards: [0.0, 1.0, 0.0],
            lateral: ([1.0, 0.0, 0.0], 1.2),
        };
        assert!(close(jaw.clearance([0.0, -1.0, 0.0], o), 2.6));
        assert!(close(jaw.clearance([0.0, 1.5, 0.0], o), 0.5));
        let roller = Surface::Cylinder {
            axis: 2,
            center: [0.0; 3],
            radius: 1.0,
        };
        assert!(close(roller.clearance([0.0, 3.0, 0.0], o), 2.0));
        for (s, x) in [
            (&strip, [1.4, -0.3, 0.0]),
            (&jaw, [0.0, -1.0, 0.0]),
            (&roller, [0.0, 3.0, 0.0]),
        ] {
            for skin in [0.1, 0.45, 0.55, 2.5, 3.0] {
                assert_eq!(
                    s.within(x, o, skin),
                    s.clearance(x, o) <= skin,
                    "{x:?} {skin}"
                );
            }
        }
    }
}
