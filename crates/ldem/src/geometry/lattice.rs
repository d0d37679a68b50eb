//! The Nayfeh–Hefzy lattice (theory.md §1–2, Fig. 1a–b): corner and centre nodes of a block of
//! cubic modules, normal bars (edges and centre–centre) and diagonal bars, the area shares of
//! edge bars on faces and specimen edges, specimen shapes (box, cylinder/disk), notches (cuts)
//! and the mesh orientation (a rotation of the lattice relative to the specimen).

use crate::deck::{Axis, LatticeDeck, ShapeDeck};

/// Relative tolerance of geometric selections, as a fraction of the module length (§5).
pub const GEOMETRY_TOLERANCE: f64 = 1e-6;

/// The two kinds of bar of the Nayfeh–Hefzy module.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BarType {
    /// Module edges and centre–centre bars, length `L`.
    Normal,
    /// Centre-to-corner bars, length `(√3/2)·L`.
    Diagonal,
}

impl BarType {
    /// The name used in output files (`normal`, `diagonal`).
    pub fn name(self) -> &'static str {
        match self {
            BarType::Normal => "normal",
            BarType::Diagonal => "diagonal",
        }
    }
}

/// Keeps the items of `v` whose flag in `keep` is set, in their order.
fn retain_flagged<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut flags = keep.iter();
    v.retain(|_| *flags.next().expect("one flag per item"));
}

/// Which of the two node families a node belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// A module corner, shared by up to 8 modules.
    Corner,
    /// A module centre.
    Centre,
}

/// The lattice topology and its ideal (unperturbed) geometry in space.
#[derive(Clone, Debug)]
pub struct Lattice {
    /// Module length `L`, m.
    pub module_length: f64,
    /// Ideal positions of the nodes in space (rotation applied, no perturbation), m.
    pub positions: Vec<[f64; 3]>,
    /// Corner or centre.
    pub node_kind: Vec<NodeKind>,
    /// Lumped mass of each node in units of `ρ·L³` (½ from its module for a centre, 1/16 from
    /// each module for a corner).
    pub mass_share: Vec<f64>,
    /// Outward surface normal of corner nodes on the specimen's surface (unit; zero inside).
    pub surface_normal: Vec<[f64; 3]>,
    /// End nodes of each bar.
    pub bars: Vec<[u32; 2]>,
    /// Type of each bar.
    pub bar_type: Vec<BarType>,
    /// Share of the interior cross-section in quarters: 4, or for an edge bar the number of
    /// kept modules around it (2 on a face, 1 on a specimen edge); see [`Lattice::area_factor`].
    pub area_quarters: Vec<u8>,
    /// Number of modules kept.
    pub modules: usize,
    /// Rotation from lattice axes to space.
    pub rotation: [[f64; 3]; 3],
    /// The `[[lattice.cut]]`s (by index) that removed no bar: their box lies outside the body
    /// (or only where earlier cuts had removed the bars), which the model warns of.
    pub empty_cuts: Vec<usize>,
}

/// Rotation matrix about `axis` by `deg` degrees.
pub fn rotation_matrix(axis: Axis, deg: f64) -> [[f64; 3]; 3] {
    let (s, c) = deg.to_radians().sin_cos();
    match axis {
        Axis::X => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        Axis::Y => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        Axis::Z => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

fn mat_t_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// Whether a point lies inside an axis-aligned box, boundary included within `tol`.
pub fn in_box(p: [f64; 3], b: &[[f64; 3]; 2], tol: f64) -> bool {
    (0..3).all(|i| p[i] >= b[0][i] - tol && p[i] <= b[1][i] + tol)
}

/// Whether the segment `a`–`b` passes through the interior of box `bx` shrunk by `tol`
/// (a bar that only touches the box's boundary does not cross it).
pub fn segment_crosses_box(a: [f64; 3], b: [f64; 3], bx: &[[f64; 3]; 2], tol: f64) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..3 {
        let lo = bx[0][i] + tol;
        let hi = bx[1][i] - tol;
        if lo >= hi {
            return false;
        }
        let d = b[i] - a[i];
        if d.abs() < 1e-300 {
            if a[i] <= lo || a[i] >= hi {
                return false;
            }
        } else {
            let (mut s0, mut s1) = ((lo - a[i]) / d, (hi - a[i]) / d);
            if s0 > s1 {
                std::mem::swap(&mut s0, &mut s1);
            }
            t0 = t0.max(s0);
            t1 = t1.min(s1);
            if t0 >= t1 {
                return false;
            }
        }
    }
    true
}

fn in_shape(p: [f64; 3], shape: &Option<ShapeDeck>, tol: f64) -> bool {
    match shape {
        None => true,
        Some(ShapeDeck::Box(b)) => in_box(p, b, tol),
        Some(ShapeDeck::Cylinder {
            axis,
            center,
            radius,
        }) => {
            let a = axis.index();
            let (u, v) = ((a + 1) % 3, (a + 2) % 3);
            // center is given in axis order of the two other coordinates
            let (cu, cv) = if u < v {
                (center[0], center[1])
            } else {
                (center[1], center[0])
            };
            let (du, dv) = (p[u] - cu, p[v] - cv);
            (du * du + dv * dv).sqrt() <= radius + tol
        }
    }
}

/// The block of modules, in lattice coordinates, that covers the specimen (the whole rotated
/// block and a module more on each side when the lattice is rotated), and which of them are
/// kept: those whose centre lies in the block and the shape.
struct Grid {
    /// Module length, m.
    l: f64,
    /// The lattice index of the first module along each axis.
    lo: [i64; 3],
    /// Modules along each axis.
    dims: [usize; 3],
    /// The lattice's rotation and the centre of the block it turns about.
    rot: [[f64; 3]; 3],
    centre: [f64; 3],
    /// Whether each module (by [`Grid::module`]) is kept.
    kept: Vec<bool>,
}

/// The most modules [`kept_size`] counts one by one (a grid of flags a byte each): beyond, the
/// size of a shape is bounded by its whole block.
pub const COUNTED_MODULES: u128 = 100_000_000;

/// The modules and corners that the shape of `deck` keeps of its block (a disk cut from a
/// square block keeps π/4 of it), before the cuts, which remove only bars: `None` for a grid of
/// more than [`COUNTED_MODULES`], or one without a shape (the whole block).
pub fn kept_size(deck: &LatticeDeck) -> Option<[u128; 2]> {
    let n = deck.modules.map(|n| n as u128);
    let whole = deck.shape.is_none() && deck.rotation_deg == 0.0;
    if whole || n[0] * n[1] * n[2] > COUNTED_MODULES {
        return None;
    }
    let grid = Grid::new(deck);
    let d = grid.dims;
    // the corners of the kept modules, marked in a bit set of the grid's corners
    let mut marked = vec![0u64; (grid.corner_dims().iter().product::<usize>()).div_ceil(64)];
    let mut modules = 0u128;
    for (m, _) in grid.kept.iter().enumerate().filter(|(_, &k)| k) {
        modules += 1;
        let (i, j, k) = (m / (d[1] * d[2]), (m / d[2]) % d[1], m % d[2]);
        for c in 0..8 {
            let at = grid.corner(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
            marked[at / 64] |= 1 << (at % 64);
        }
    }
    let corners = marked.iter().map(|w| w.count_ones() as u128).sum();
    Some([modules, corners])
}

impl Grid {
    fn new(deck: &LatticeDeck) -> Grid {
        let l = deck.module_length;
        let tol = GEOMETRY_TOLERANCE * l;
        let n = deck.modules;
        let block = [
            [0.0; 3],
            [n[0] as f64 * l, n[1] as f64 * l, n[2] as f64 * l],
        ];
        let centre = [block[1][0] / 2.0, block[1][1] / 2.0, block[1][2] / 2.0];
        let rot = rotation_matrix(deck.rotation_axis, deck.rotation_deg);
        let (lo, hi) = if deck.rotation_deg == 0.0 {
            ([0i64; 3], [n[0] as i64, n[1] as i64, n[2] as i64])
        } else {
            let mut lo = [i64::MAX; 3];
            let mut hi = [i64::MIN; 3];
            for c in 0..8 {
                let p = [
                    block[c & 1][0] - centre[0],
                    block[(c >> 1) & 1][1] - centre[1],
                    block[(c >> 2) & 1][2] - centre[2],
                ];
                let q = mat_t_vec(&rot, p);
                for i in 0..3 {
                    let qi = (q[i] + centre[i]) / l;
                    lo[i] = lo[i].min(qi.floor() as i64 - 1);
                    hi[i] = hi[i].max(qi.ceil() as i64 + 1);
                }
            }
            (lo, hi)
        };
        let dims = [
            (hi[0] - lo[0]) as usize,
            (hi[1] - lo[1]) as usize,
            (hi[2] - lo[2]) as usize,
        ];
        let mut grid = Grid {
            l,
            lo,
            dims,
            rot,
            centre,
            kept: vec![false; dims[0] * dims[1] * dims[2]],
        };
        for i in 0..dims[0] {
            for j in 0..dims[1] {
                for k in 0..dims[2] {
                    let (c, m) = (grid.module_centre(i, j, k), grid.module(i, j, k));
                    grid.kept[m] = in_box(c, &block, tol) && in_shape(c, &deck.shape, tol);
                }
            }
        }
        grid
    }

    /// Index of module `(i, j, k)`, x slowest.
    fn module(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.dims[1] + j) * self.dims[2] + k
    }

    /// Corners along each axis.
    fn corner_dims(&self) -> [usize; 3] {
        [self.dims[0] + 1, self.dims[1] + 1, self.dims[2] + 1]
    }

    /// Index of corner `(i, j, k)`, x slowest.
    fn corner(&self, i: usize, j: usize, k: usize) -> usize {
        let c = self.corner_dims();
        (i * c[1] + j) * c[2] + k
    }

    /// The lattice point at `(i, j, k)` module lengths from the first module, unrotated.
    fn point(&self, i: f64, j: f64, k: f64) -> [f64; 3] {
        [
            (self.lo[0] as f64 + i) * self.l,
            (self.lo[1] as f64 + j) * self.l,
            (self.lo[2] as f64 + k) * self.l,
        ]
    }

    /// A lattice point turned about the block's centre.
    fn to_space(&self, q: [f64; 3]) -> [f64; 3] {
        let c = self.centre;
        let r = mat_vec(&self.rot, [q[0] - c[0], q[1] - c[1], q[2] - c[2]]);
        [r[0] + c[0], r[1] + c[1], r[2] + c[2]]
    }

    /// The centre of module `(i, j, k)` in space.
    fn module_centre(&self, i: usize, j: usize, k: usize) -> [f64; 3] {
        self.to_space(self.point(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5))
    }

    /// Whether module `(i, j, k)` (any integers) is in the grid and kept.
    fn is_kept(&self, i: i64, j: i64, k: i64) -> bool {
        let d = self.dims;
        i >= 0
            && j >= 0
            && k >= 0
            && (i as usize) < d[0]
            && (j as usize) < d[1]
            && (k as usize) < d[2]
            && self.kept[self.module(i as usize, j as usize, k as usize)]
    }

    /// The kept modules, of the four around the edge from corner `c` along `axis`.
    fn modules_around_edge(&self, c: [usize; 3], axis: usize) -> u8 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut count = 0;
        for du in 0..2 {
            for dv in 0..2 {
                let mut m = [c[0] as i64, c[1] as i64, c[2] as i64];
                m[u] += du - 1;
                m[v] += dv - 1;
                if self.is_kept(m[0], m[1], m[2]) {
                    count += 1;
                }
            }
        }
        count
    }
}

impl Lattice {
    /// Builds the lattice of a `[lattice]` deck section: the modules of the block (rotated)
    /// whose centres lie in the block and the shape, their corner nodes and then their centre
    /// nodes, the edge bars and then each module's centre bars and diagonals, less the bars that
    /// cross a cut and the nodes left without bars.
    pub fn build(deck: &LatticeDeck) -> Lattice {
        let grid = Grid::new(deck);
        let mut lat = Lattice {
            module_length: deck.module_length,
            positions: Vec::new(),
            node_kind: Vec::new(),
            mass_share: Vec::new(),
            surface_normal: Vec::new(),
            bars: Vec::new(),
            bar_type: Vec::new(),
            area_quarters: Vec::new(),
            modules: 0,
            rotation: grid.rot,
            empty_cuts: Vec::new(),
        };
        let corner_id = lat.add_corner_nodes(&grid);
        let centre_id = lat.add_centre_nodes(&grid);
        lat.add_edge_bars(&grid, &corner_id);
        lat.add_centre_bars(&grid, &centre_id, &corner_id);
        for (i, cut) in deck.cut.iter().enumerate() {
            if lat.remove_bars_crossing(&cut.bounds) == 0 {
                lat.empty_cuts.push(i);
            }
        }
        lat.remove_nodes_without_bars();
        lat
    }

    /// The corner nodes of the kept modules, by corner index (x slowest): their ids in
    /// `grid.corner` order (`u32::MAX` where no kept module touches the corner).
    fn add_corner_nodes(&mut self, grid: &Grid) -> Vec<u32> {
        let cdims = grid.corner_dims();
        let mut corner_id = vec![u32::MAX; cdims[0] * cdims[1] * cdims[2]];
        for i in 0..cdims[0] {
            for j in 0..cdims[1] {
                for k in 0..cdims[2] {
                    let (ii, jj, kk) = (i as i64, j as i64, k as i64);
                    let mut count = 0;
                    let mut normal = [0.0; 3];
                    for d in 0..8 {
                        let (di, dj, dk) = ((d & 1) as i64, ((d >> 1) & 1) as i64, (d >> 2) as i64);
                        if grid.is_kept(ii - 1 + di, jj - 1 + dj, kk - 1 + dk) {
                            count += 1;
                        } else {
                            // the missing module lies towards (di−½, dj−½, dk−½)
                            normal[0] += di as f64 - 0.5;
                            normal[1] += dj as f64 - 0.5;
                            normal[2] += dk as f64 - 0.5;
                        }
                    }
                    if count == 0 {
                        continue;
                    }
                    corner_id[grid.corner(i, j, k)] = self.positions.len() as u32;
                    self.positions
                        .push(grid.to_space(grid.point(i as f64, j as f64, k as f64)));
                    self.node_kind.push(NodeKind::Corner);
                    self.mass_share.push(count as f64 / 16.0);
                    let nn = (normal.iter().map(|x| x * x).sum::<f64>()).sqrt();
                    self.surface_normal.push(if count < 8 && nn > 0.0 {
                        mat_vec(&grid.rot, [normal[0] / nn, normal[1] / nn, normal[2] / nn])
                    } else {
                        [0.0; 3]
                    });
                }
            }
        }
        corner_id
    }

    /// The centre nodes of the kept modules, by module index: their ids in `grid.module` order
    /// (`u32::MAX` for a module left out).
    fn add_centre_nodes(&mut self, grid: &Grid) -> Vec<u32> {
        let dims = grid.dims;
        let mut centre_id = vec![u32::MAX; grid.kept.len()];
        for i in 0..dims[0] {
            for j in 0..dims[1] {
                for k in 0..dims[2] {
                    if grid.kept[grid.module(i, j, k)] {
                        centre_id[grid.module(i, j, k)] = self.positions.len() as u32;
                        self.positions.push(grid.module_centre(i, j, k));
                        self.node_kind.push(NodeKind::Centre);
                        self.mass_share.push(0.5);
                        self.surface_normal.push([0.0; 3]);
                        self.modules += 1;
                    }
                }
            }
        }
        centre_id
    }

    /// The edge bars between corner nodes, each with the share of its area that the kept
    /// modules around it give (in quarters).
    fn add_edge_bars(&mut self, grid: &Grid, corner_id: &[u32]) {
        let cdims = grid.corner_dims();
        for i in 0..cdims[0] {
            for j in 0..cdims[1] {
                for k in 0..cdims[2] {
                    let a = corner_id[grid.corner(i, j, k)];
                    if a == u32::MAX {
                        continue;
                    }
                    for axis in 0..3 {
                        let mut e = [i, j, k];
                        e[axis] += 1;
                        if e[axis] >= cdims[axis] {
                            continue;
                        }
                        let b = corner_id[grid.corner(e[0], e[1], e[2])];
                        if b == u32::MAX {
                            continue;
                        }
                        let count = grid.modules_around_edge([i, j, k], axis);
                        if count > 0 {
                            self.bars.push([a, b]);
                            self.bar_type.push(BarType::Normal);
                            self.area_quarters.push(count);
                        }
                    }
                }
            }
        }
    }

    /// Each kept module's bars to the centres of its neighbours along +x, +y, +z, then its
    /// eight diagonals to its corners.
    fn add_centre_bars(&mut self, grid: &Grid, centre_id: &[u32], corner_id: &[u32]) {
        let dims = grid.dims;
        for i in 0..dims[0] {
            for j in 0..dims[1] {
                for k in 0..dims[2] {
                    let c = centre_id[grid.module(i, j, k)];
                    if c == u32::MAX {
                        continue;
                    }
                    for axis in 0..3 {
                        let mut e = [i, j, k];
                        e[axis] += 1;
                        if e[axis] < dims[axis] {
                            let d = centre_id[grid.module(e[0], e[1], e[2])];
                            if d != u32::MAX {
                                self.bars.push([c, d]);
                                self.bar_type.push(BarType::Normal);
                                self.area_quarters.push(4);
                            }
                        }
                    }
                    for d in 0..8 {
                        let corner =
                            corner_id[grid.corner(i + (d & 1), j + ((d >> 1) & 1), k + (d >> 2))];
                        self.bars.push([c, corner]);
                        self.bar_type.push(BarType::Diagonal);
                        self.area_quarters.push(4);
                    }
                }
            }
        }
    }

    /// Removes the nodes that no bar joins (corner nodes inside a notch slot, which would keep
    /// their mass and could be chosen as surface or sensor nodes) and renumbers the others in
    /// their order.
    pub fn remove_nodes_without_bars(&mut self) {
        let mut new_id = vec![u32::MAX; self.nodes()];
        for &[a, b] in &self.bars {
            new_id[a as usize] = 0;
            new_id[b as usize] = 0;
        }
        let mut next = 0u32;
        for id in new_id.iter_mut().filter(|id| **id == 0) {
            *id = next;
            next += 1;
        }
        if next as usize == self.nodes() {
            return;
        }
        let keep: Vec<bool> = new_id.iter().map(|&id| id != u32::MAX).collect();
        retain_flagged(&mut self.positions, &keep);
        retain_flagged(&mut self.node_kind, &keep);
        retain_flagged(&mut self.mass_share, &keep);
        retain_flagged(&mut self.surface_normal, &keep);
        for bar in self.bars.iter_mut() {
            *bar = bar.map(|n| new_id[n as usize]);
        }
    }

    /// Removes every bar whose segment passes through the interior of the box (a notch);
    /// returns how many it removed.
    pub fn remove_bars_crossing(&mut self, bx: &[[f64; 3]; 2]) -> usize {
        let tol = GEOMETRY_TOLERANCE * self.module_length;
        let keep: Vec<bool> = self
            .bars
            .iter()
            .map(|&[a, b]| {
                !segment_crosses_box(
                    self.positions[a as usize],
                    self.positions[b as usize],
                    bx,
                    tol,
                )
            })
            .collect();
        retain_flagged(&mut self.bars, &keep);
        retain_flagged(&mut self.bar_type, &keep);
        retain_flagged(&mut self.area_quarters, &keep);
        keep.iter().filter(|&&k| !k).count()
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.positions.len()
    }

    /// Midpoint of bar `b` in the ideal (unperturbed) positions, m.
    pub fn bar_midpoint(&self, b: usize) -> [f64; 3] {
        let [na, nb] = self.bars[b];
        let (pa, pb) = (self.positions[na as usize], self.positions[nb as usize]);
        std::array::from_fn(|c| 0.5 * (pa[c] + pb[c]))
    }

    /// Share of bar `b`'s interior cross-section: 1, or for an edge bar the number of kept
    /// modules around it divided by 4 (½ on a face, ¼ on a specimen edge).
    pub fn area_factor(&self, b: usize) -> f64 {
        f64::from(self.area_quarters[b]) / 4.0
    }

    /// Axis-aligned bounding box of the ideal node positions.
    pub fn bounding_box(&self) -> [[f64; 3]; 2] {
        let mut b = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
        for p in &self.positions {
            for i in 0..3 {
                b[0][i] = b[0][i].min(p[i]);
                b[1][i] = b[1][i].max(p[i]);
            }
        }
        b
    }

    /// The diagonal of [`Lattice::bounding_box`], m: the specimen's size.
    pub fn diagonal(&self) -> f64 {
        let [lo, hi] = self.bounding_box();
        (0..3).map(|c| (hi[c] - lo[c]).powi(2)).sum::<f64>().sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::{CutDeck, LatticeDeck};

    fn block(n: [usize; 3]) -> LatticeDeck {
        LatticeDeck {
            module_length: 1.0,
            modules: n,
            rotation_deg: 0.0,
            rotation_axis: Axis::Z,
            shape: None,
            cut: vec![],
        }
    }

    /// Counts of theory.md §1: one module has 9 nodes and 20 bars; a block has
    /// (nx+1)(ny+1)(nz+1) + nx·ny·nz nodes; the total mass share is the number of modules.
    #[test]
    fn node_and_bar_counts() {
        let one = Lattice::build(&block([1, 1, 1]));
        assert_eq!((one.nodes(), one.bars.len()), (9, 20));
        let (nx, ny, nz) = (4usize, 3usize, 2usize);
        let b = Lattice::build(&block([nx, ny, nz]));
        assert_eq!(b.nodes(), (nx + 1) * (ny + 1) * (nz + 1) + nx * ny * nz);
        let edges = nx * (ny + 1) * (nz + 1) + (nx + 1) * ny * (nz + 1) + (nx + 1) * (ny + 1) * nz;
        let cc = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1);
        assert_eq!(b.bars.len(), edges + cc + 8 * nx * ny * nz);
        let m: f64 = b.mass_share.iter().sum();
        assert!((m - (nx * ny * nz) as f64).abs() < 1e-12);
    }

    /// A disk keeps exactly the modules whose centre lies inside the circle.
    #[test]
    fn disk_keeps_modules_inside_the_circle() {
        let mut d = block([10, 10, 2]);
        d.shape = Some(ShapeDeck::Cylinder {
            axis: Axis::Z,
            center: [5.0, 5.0],
            radius: 5.0,
        });
        let lat = Lattice::build(&d);
        let mut expected = 0;
        for i in 0..10 {
            for j in 0..10 {
                let (x, y) = (i as f64 + 0.5 - 5.0, j as f64 + 0.5 - 5.0);
                if x * x + y * y <= 25.0 {
                    expected += 2;
                }
            }
        }
        assert_eq!(lat.modules, expected);
        for (p, k) in lat.positions.iter().zip(&lat.node_kind) {
            if *k == NodeKind::Centre {
                assert!((p[0] - 5.0).powi(2) + (p[1] - 5.0).powi(2) <= 25.0 + 1e-9);
            }
        }
    }

    /// A notch removes exactly the bars whose segment crosses its box, checked against a
    /// brute-force sampling of each bar's points.
    #[test]
    fn notch_removes_exactly_the_bars_crossing_it() {
        let full = Lattice::build(&block([8, 4, 4]));
        let mut d = block([8, 4, 4]);
        let bx = [[3.5, 0.0, 0.0], [4.5, 2.0, 4.0]];
        d.cut = vec![CutDeck { bounds: bx }];
        let cut = Lattice::build(&d);
        let inside = |p: [f64; 3]| (0..3).all(|i| p[i] > bx[0][i] + 1e-9 && p[i] < bx[1][i] - 1e-9);
        let mut expected = 0;
        for &[a, b] in &full.bars {
            let (pa, pb) = (full.positions[a as usize], full.positions[b as usize]);
            let crosses = (1..1000).any(|s| {
                let t = s as f64 / 1000.0;
                inside([
                    pa[0] + t * (pb[0] - pa[0]),
                    pa[1] + t * (pb[1] - pa[1]),
                    pa[2] + t * (pb[2] - pa[2]),
                ])
            });
            if !crosses {
                expected += 1;
            }
        }
        assert_eq!(cut.bars.len(), expected);
        assert!(cut.bars.len() < full.bars.len());
    }

    /// A rotated lattice stays inside the block and keeps about the same number of modules.
    #[test]
    fn rotation_keeps_the_specimen_fixed() {
        let mut d = block([10, 10, 2]);
        d.rotation_deg = 30.0;
        let lat = Lattice::build(&d);
        for (p, k) in lat.positions.iter().zip(&lat.node_kind) {
            if *k == NodeKind::Centre {
                assert!(in_box(*p, &[[0.0; 3], [10.0, 10.0, 2.0]], 1e-9));
            }
        }
        // area of the square covered by rotated unit modules: within a perimeter layer
        assert!(
            (lat.modules as f64 / 200.0 - 1.0).abs() < 0.15,
            "{}",
            lat.modules
        );
    }
}
