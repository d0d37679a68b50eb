//! Gauges (deck `[[gauge]]`): what a testing machine measures beside the load, as a clip gauge
//! across a notch (CMOD), an LVDT or an extensometer does: the relative displacement of two
//! node sets along a direction, or the mean displacement of one set. Written to `history.csv`
//! every row; a servo-controlled platen follows one.

use crate::deck::platen::unit;
use crate::deck::GaugeDeck;
use crate::error::ModelError;
use crate::geometry::lattice::Lattice;
use crate::geometry::nodeset;

/// What a gauge reads.
#[derive(Clone, Debug)]
pub enum GaugeKind {
    /// Mean displacement of `to` minus that of `from`, with `direction` for the scalar.
    Relative {
        /// First end.
        from: Vec<u32>,
        /// Second end.
        to: Vec<u32>,
        /// Unit direction of the scalar reading.
        direction: [f64; 3],
    },
    /// Mean displacement of a set.
    Mean {
        /// The nodes.
        nodes: Vec<u32>,
    },
}

/// A gauge of the model.
#[derive(Clone, Debug)]
pub struct Gauge {
    /// Its name (history columns).
    pub name: String,
    /// What it reads.
    pub kind: GaugeKind,
}

fn mean(nodes: &[u32], disp: &impl Fn(usize) -> [f64; 3]) -> [f64; 3] {
    let mut s = [0.0; 3];
    for &n in nodes {
        let d = disp(n as usize);
        for c in 0..3 {
            s[c] += d[c];
        }
    }
    let k = nodes.len().max(1) as f64;
    s.map(|v| v / k)
}

impl Gauge {
    /// Builds gauge `i` of the deck on `lattice` (node sets on the ideal positions).
    pub fn build(i: usize, g: &GaugeDeck, lattice: &Lattice) -> Result<Gauge, ModelError> {
        let key = format!("gauge[{i}] ({})", g.name);
        let set = |s, part: &str| nodeset::select(lattice, s, &format!("{key}.{part}"));
        let kind = match (&g.from, &g.to, &g.nodes) {
            (Some(a), Some(b), _) => {
                let (from, to) = (set(a, "from")?, set(b, "to")?);
                let centre = |ns: &[u32]| mean(ns, &|n| lattice.positions[n]);
                let (pa, pb) = (centre(&from), centre(&to));
                let direction = match g.direction {
                    Some(d) => unit(&format!("{key}.direction"), d)?,
                    None => unit(
                        &format!("{key}.direction"),
                        std::array::from_fn(|c| pb[c] - pa[c]),
                    )
                    .map_err(|_| {
                        ModelError::invalid(
                            format!("{key}.direction"),
                            "from and to are at one point: give a direction",
                        )
                    })?,
                };
                GaugeKind::Relative {
                    from,
                    to,
                    direction,
                }
            }
            (_, _, Some(n)) => GaugeKind::Mean {
                nodes: set(n, "nodes")?,
            },
            _ => unreachable!("validated"),
        };
        Ok(Gauge {
            name: g.name.clone(),
            kind,
        })
    }

    /// The vector reading (m) from the nodes' displacements `disp(n)`.
    pub fn vector(&self, disp: impl Fn(usize) -> [f64; 3]) -> [f64; 3] {
        match &self.kind {
            GaugeKind::Relative { from, to, .. } => {
                let (a, b) = (mean(from, &disp), mean(to, &disp));
                std::array::from_fn(|c| b[c] - a[c])
            }
            GaugeKind::Mean { nodes } => mean(nodes, &disp),
        }
    }

    /// The scalar reading (m): the vector along the direction (a relative gauge), or the
    /// magnitude of the mean displacement (a mean gauge).
    pub fn scalar(&self, v: [f64; 3]) -> f64 {
        match &self.kind {
            GaugeKind::Relative { direction: d, .. } => v[0] * d[0] + v[1] * d[1] + v[2] * d[2],
            GaugeKind::Mean { .. } => (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
        }
    }

    /// History columns.
    pub fn columns(&self) -> Vec<String> {
        let n = &self.name;
        match self.kind {
            GaugeKind::Relative { .. } => vec![
                format!("{n}_d"),
                format!("{n}_dx"),
                format!("{n}_dy"),
                format!("{n}_dz"),
            ],
            GaugeKind::Mean { .. } => vec![format!("{n}_ux"), format!("{n}_uy"), format!("{n}_uz")],
        }
    }

    /// The nodes the gauge reads.
    pub fn nodes(&self) -> Vec<u32> {
        match &self.kind {
            GaugeKind::Relative { from, to, .. } => from.iter().chain(to).copied().collect(),
            GaugeKind::Mean { nodes } => nodes.clone(),
        }
    }

    /// Renumbers its nodes (`new_of[old]`).
    pub fn renumber(&mut self, new_of: &[u32]) {
        let map = |v: &mut Vec<u32>| v.iter_mut().for_each(|n| *n = new_of[*n as usize]);
        match &mut self.kind {
            GaugeKind::Relative { from, to, .. } => {
                map(from);
                map(to);
            }
            GaugeKind::Mean { nodes } => map(nodes),
        }
    }
}
