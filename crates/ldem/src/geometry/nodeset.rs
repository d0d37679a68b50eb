//! Node sets of the deck (`box`, `face`, `nearest`, `surface`), selected on the ideal lattice positions so
//! that the mesh perturbation does not move nodes out of a set; boundaries included within
//! [`GEOMETRY_TOLERANCE`]·L (theory.md §5).

use crate::deck::{parse_face, NodeSetDeck};
use crate::error::ModelError;
use crate::geometry::lattice::{in_box, Lattice, GEOMETRY_TOLERANCE};

/// The nodes of a set, in increasing order; an empty set is an error naming `key`.
pub fn select(lattice: &Lattice, set: &NodeSetDeck, key: &str) -> Result<Vec<u32>, ModelError> {
    let tol = GEOMETRY_TOLERANCE * lattice.module_length;
    let nodes: Vec<u32> = match set {
        NodeSetDeck::Box(b) => (0..lattice.nodes() as u32)
            .filter(|&n| in_box(lattice.positions[n as usize], b, tol))
            .collect(),
        NodeSetDeck::Surface(b) => (0..lattice.nodes() as u32)
            .filter(|&n| {
                lattice.surface_normal[n as usize] != [0.0; 3]
                    && in_box(lattice.positions[n as usize], b, tol)
            })
            .collect(),
        NodeSetDeck::Face(f) => {
            let (axis, side) = parse_face(f).ok_or_else(|| {
                ModelError::invalid(
                    format!("{key}.face"),
                    format!("\"{f}\" is not a face; valid: x-, x+, y-, y+, z-, z+"),
                )
            })?;
            let bb = lattice.bounding_box();
            let plane = bb[side as usize][axis];
            (0..lattice.nodes() as u32)
                .filter(|&n| (lattice.positions[n as usize][axis] - plane).abs() <= tol)
                .collect()
        }
        NodeSetDeck::Nearest(p) => nearest(lattice, *p, |_| true).into_iter().collect(),
    };
    if nodes.is_empty() {
        return Err(ModelError::EmptyNodeSet {
            key: key.to_string(),
            detail: format!("{set:?}"),
        });
    }
    Ok(nodes)
}

/// The node nearest to `p` among those accepted by `filter` (lowest index on ties).
pub fn nearest(lattice: &Lattice, p: [f64; 3], filter: impl Fn(usize) -> bool) -> Option<u32> {
    let mut best: Option<(f64, u32)> = None;
    for (n, q) in lattice.positions.iter().enumerate() {
        if !filter(n) {
            continue;
        }
        let d = (0..3).map(|i| (q[i] - p[i]).powi(2)).sum::<f64>();
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, n as u32));
        }
    }
    best.map(|b| b.1)
}
