//! The prescribed motions and applied loads of a deck's node sets: `[[boundary]]` (fixed,
//! velocity, table and affine motions of components, `x_c(t) = x0_c + scale·h(t)`) and
//! `[[load]]` (forces or a face pressure on nodes, times a ramp), with the kinematic constraints
//! (prescribed components, the plane-strain axis) they put on the nodes. No equation of the
//! paper beyond its boundary conditions; a face node's pressure load uses its tributary area
//! (theory.md §2, the area shares of Eqs. 1–2).

use crate::deck::{interpolate, Axis, Deck, MotionDeck, NodeSetDeck};
use crate::error::ModelError;
use crate::geometry::lattice::Lattice;
use crate::geometry::nodeset;
use crate::loading::time_function::TimeFunction;
use std::sync::Arc;

/// One prescribed component of a boundary: the component, its time function (None = fixed)
/// and the scale of the function at a node's initial position.
type ComponentSpec = (usize, Option<usize>, Box<dyn Fn([f64; 3]) -> f64>);

/// One prescribed component of one node: `x_c(t) = x0_c + scale·h(t)`.
#[derive(Clone, Debug)]
pub struct PrescribedDof {
    /// Component 0, 1, 2.
    pub component: u8,
    /// Scale of the time function (1 for velocity/table motions, `Σ_j G_cj (x_j − x0_j)` for an
    /// affine one, 0 for a fixed one).
    pub scale: f64,
    /// Index into [`crate::model::Model::time_functions`] (None for fixed).
    pub function: Option<usize>,
}

/// The prescribed components of one node.
#[derive(Clone, Debug)]
pub struct PrescribedNode {
    /// The node.
    pub node: u32,
    /// The boundary it belongs to.
    pub boundary: usize,
    /// Its prescribed components.
    pub dofs: Vec<PrescribedDof>,
}

/// A named boundary: its nodes and the direction of its motion.
#[derive(Clone, Debug)]
pub struct Boundary {
    /// Name (history columns `NAME_fx`, …).
    pub name: String,
    /// The nodes, increasing.
    pub nodes: Vec<u32>,
    /// Unit direction of its mean motion over the run (zero for a fixed or antisymmetric one):
    /// its peak force is the largest force component along it.
    pub motion_direction: [f64; 3],
}

/// An applied load: per-node forces times a ramp.
#[derive(Clone, Debug)]
pub struct AppliedLoad {
    /// Name.
    pub name: String,
    /// The nodes.
    pub nodes: Vec<u32>,
    /// Force on each node at multiplier 1, N.
    pub node_force: Vec<[f64; 3]>,
    /// Multiplier over time (None = 1).
    pub ramp: Option<Vec<[f64; 2]>>,
}

impl AppliedLoad {
    /// The multiplier at time `t`.
    pub fn multiplier(&self, t: f64) -> f64 {
        self.ramp.as_ref().map_or(1.0, |r| interpolate(r, t))
    }
}

/// What the `[[boundary]]` tables put on the nodes.
pub struct Constraints {
    /// Per node, a bit per component that does not move freely (prescribed, or the
    /// plane-strain axis).
    pub constrained: Vec<u8>,
    /// The nodes with prescribed components, boundary by boundary.
    pub prescribed: Vec<PrescribedNode>,
    /// The time functions the prescribed components refer to.
    pub time_functions: Vec<TimeFunction>,
    /// The boundaries, in deck order.
    pub boundaries: Vec<Boundary>,
}

/// The constraints of `deck`'s boundaries on `lattice`, with the perturbed positions `x0` (the
/// scale of an affine motion is taken there). A component prescribed twice, or a motion along
/// the plane-strain axis, is refused naming the key.
pub fn constraints(
    deck: &Deck,
    lattice: &Lattice,
    x0: &[[f64; 3]],
) -> Result<Constraints, ModelError> {
    let nn = lattice.nodes();
    let mut c = Constraints {
        constrained: vec![0u8; nn],
        prescribed: Vec::new(),
        time_functions: Vec::new(),
        boundaries: Vec::new(),
    };
    if let Some(axis) = deck.solver.plane_strain {
        for k in c.constrained.iter_mut() {
            *k |= 1 << axis.index();
        }
    }
    // the boundary that prescribes each component of each node
    let mut owner: Vec<[Option<usize>; 3]> = vec![[None; 3]; nn];
    for bi in 0..deck.boundary.len() {
        c.add_boundary(deck, lattice, x0, bi, &mut owner)?;
    }
    Ok(c)
}

/// The prescribed components of boundary `bd`, their time functions added to `time_functions`:
/// `ux`, `uy`, `uz` (scale 1), then those of an affine motion (scale `Σ_j G_cj·(x_j − o_j)`).
fn component_specs(
    bd: &crate::deck::BoundaryDeck,
    time_functions: &mut Vec<TimeFunction>,
) -> Vec<ComponentSpec> {
    let mut specs: Vec<ComponentSpec> = Vec::new();
    for (c, mo) in [(0usize, &bd.ux), (1, &bd.uy), (2, &bd.uz)] {
        let Some(mo) = mo else { continue };
        let f = match mo {
            MotionDeck::Keyword(_) => None,
            MotionDeck::Velocity { velocity, ramp } => {
                time_functions.push(TimeFunction::velocity(*velocity, *ramp));
                Some(time_functions.len() - 1)
            }
            MotionDeck::Table { table } => {
                time_functions.push(TimeFunction::Table(Arc::new(table.clone())));
                Some(time_functions.len() - 1)
            }
        };
        specs.push((c, f, Box::new(|_| 1.0)));
    }
    if let Some(a) = &bd.affine {
        time_functions.push(match (&a.rate, &a.table) {
            (Some(r), _) => TimeFunction::Linear(*r),
            (None, Some(t)) => TimeFunction::Table(Arc::new(t.clone())),
            _ => unreachable!("validated"),
        });
        let f = time_functions.len() - 1;
        let comps = (a.components.clone()).unwrap_or_else(|| vec![Axis::X, Axis::Y, Axis::Z]);
        for c in comps.iter().map(|c| c.index()) {
            let (g, o) = (a.gradient[c], a.origin);
            specs.push((
                c,
                Some(f),
                Box::new(move |x: [f64; 3]| {
                    g[0] * (x[0] - o[0]) + g[1] * (x[1] - o[1]) + g[2] * (x[2] - o[2])
                }),
            ));
        }
    }
    specs
}

impl Constraints {
    /// Adds boundary `bi` of `deck`: its node set, the prescribed components of each node and
    /// the direction of its mean motion at the end of the run.
    fn add_boundary(
        &mut self,
        deck: &Deck,
        lattice: &Lattice,
        x0: &[[f64; 3]],
        bi: usize,
        owner: &mut [[Option<usize>; 3]],
    ) -> Result<(), ModelError> {
        let bd = &deck.boundary[bi];
        let key = format!("boundary[{bi}] ({})", bd.name);
        let nodes = nodeset::select(lattice, &bd.nodes, &format!("{key}.nodes"))?;
        let specs = component_specs(bd, &mut self.time_functions);
        let mut mean_end = [0.0f64; 3];
        for &n in &nodes {
            let mut dofs = Vec::new();
            for (c, f, scale) in &specs {
                let c = *c;
                if deck.solver.plane_strain.is_some_and(|a| a.index() == c) {
                    if f.is_some() {
                        return Err(ModelError::invalid(
                            format!("{key}.u{}", ["x", "y", "z"][c]),
                            "moves along the plane-strain axis, where nothing can move",
                        ));
                    }
                    continue;
                }
                if let Some(other) = owner[n as usize][c] {
                    return Err(ModelError::invalid(
                        format!("{key}.nodes"),
                        format!(
                            "node {n} at {:?} is also in boundary \"{}\", which prescribes the same component u{}; a component can be prescribed once",
                            lattice.positions[n as usize], deck.boundary[other].name, ["x", "y", "z"][c]
                        ),
                    ));
                }
                owner[n as usize][c] = Some(bi);
                self.constrained[n as usize] |= 1 << c;
                let s = f.map_or(0.0, |_| scale(x0[n as usize]));
                if let Some(fi) = f {
                    mean_end[c] += s * self.time_functions[*fi].at(deck.solver.duration);
                }
                let (component, function) = (c as u8, *f);
                dofs.push(PrescribedDof {
                    component,
                    scale: s,
                    function,
                });
            }
            if !dofs.is_empty() {
                let (node, boundary) = (n, bi);
                self.prescribed.push(PrescribedNode {
                    node,
                    boundary,
                    dofs,
                });
            }
        }
        let norm = mean_end.iter().map(|v| v * v).sum::<f64>().sqrt();
        let relative = norm / nodes.len() as f64;
        let motion_direction = if relative > 1e-12 * deck.lattice.module_length {
            mean_end.map(|v| v / norm)
        } else {
            [0.0; 3]
        };
        let name = bd.name.clone();
        self.boundaries.push(Boundary {
            name,
            nodes,
            motion_direction,
        });
        Ok(())
    }
}

/// The applied loads of `deck`'s `[[load]]` tables: a total force shared equally by the nodes,
/// or a pressure on a face times each face node's tributary area.
pub fn loads(deck: &Deck, lattice: &Lattice) -> Result<Vec<AppliedLoad>, ModelError> {
    let l = deck.lattice.module_length;
    let mut loads = Vec::new();
    for (li, ld) in deck.load.iter().enumerate() {
        let key = format!("load[{li}] ({})", ld.name);
        let nodes = nodeset::select(lattice, &ld.nodes, &format!("{key}.nodes"))?;
        let node_force: Vec<[f64; 3]> = match (&ld.force, &ld.pressure, &ld.nodes) {
            (Some(f), _, _) => {
                let k = nodes.len() as f64;
                vec![[f[0] / k, f[1] / k, f[2] / k]; nodes.len()]
            }
            (None, Some(p), NodeSetDeck::Face(face)) => {
                let (axis, side) = crate::deck::parse_face(face).expect("validated");
                let inward = if side { -1.0 } else { 1.0 };
                nodes
                    .iter()
                    .map(|&n| {
                        // tributary area of a face node: (kept modules at the node)/4 · L²
                        let area = 4.0 * lattice.mass_share[n as usize] * l * l;
                        let mut f = [0.0; 3];
                        f[axis] = inward * p * area;
                        f
                    })
                    .collect()
            }
            _ => unreachable!("validated"),
        };
        loads.push(AppliedLoad {
            name: ld.name.clone(),
            nodes,
            node_force,
            ramp: ld.ramp.clone(),
        });
    }
    Ok(loads)
}
