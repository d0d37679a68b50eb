//! The scan of a range of nodes for what the run-health checks look for (`crate::run::health`):
//! the first non-finite position or velocity, the fastest free node, and a node inside a platen
//! that its contact has not taken on. Over several processes each scans its own nodes and the
//! scans are sent as words and merged in node order. No equation of the paper.

use super::state::State;
use crate::model::Model;

/// What the row checks look for among the nodes, found over a range of them: one rank's nodes
/// in a run over several processes, merged in node order on rank 0
/// (`solver::Solver::scan_nodes`), so that rank 0 checks every node without gathering them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeScan {
    /// The first node whose position or velocity is not finite, and that number (the scan then
    /// holds nothing else).
    pub non_finite: Option<(usize, f64)>,
    /// The fastest free node (the first of equals): its speed squared over its free
    /// components, m²/s², the node, and its distance from where it started, m.
    pub fastest: Option<(f64, usize, f64)>,
    /// For each platen, the first node inside it (by more than 1e-6 of the module length) that
    /// its contact has not taken on, and how deep, m. The contact takes on every node that
    /// comes within its skin (`solver::refresh`), so a node is found here only if it outran
    /// the speed limit between two history rows.
    pub inside: Vec<Option<(usize, f64)>>,
}

impl NodeScan {
    /// The numbers of a scan as [`NodeScan::to_words`] writes them, for `platens` platens.
    pub fn words(platens: usize) -> usize {
        7 + 3 * platens
    }

    /// Scans the nodes `nodes` of `state`.
    pub fn of(model: &Model, state: &State, nodes: std::ops::Range<usize>) -> NodeScan {
        let mut scan = NodeScan {
            inside: vec![None; model.platens.len()],
            ..NodeScan::default()
        };
        let mut fastest = 0.0f64;
        for n in nodes.clone() {
            let (x, v) = (state.x[n], state.v[n]);
            if let Some(bad) = x.iter().chain(&v).find(|c| !c.is_finite()) {
                // the checks stop at it: what else the scan saw does not matter
                scan.non_finite = Some((n, *bad));
                scan.fastest = None;
                return scan;
            }
            let free = !model.constrained[n];
            let speed2: f64 = (0..3)
                .filter(|c| free & (1 << c) != 0)
                .map(|c| v[c] * v[c])
                .sum();
            if speed2 > fastest {
                fastest = speed2;
                scan.fastest = Some((speed2, n, 0.0));
            }
        }
        if let Some((_, n, dist)) = scan.fastest.as_mut() {
            let d = state.displacement(model, *n);
            *dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        }
        let tol = 1e-6 * model.lattice.module_length;
        for (j, p) in model.platens.iter().enumerate() {
            let (surface, offset) = p.placed(state.platen_u[j], state.platen_tilt[j]);
            let candidate = |n: u32| {
                p.candidates.binary_search(&n).is_ok()
                    || state.platen_added[j].binary_search(&n).is_ok()
            };
            scan.inside[j] = nodes
                .clone()
                .map(|n| (n, surface.gap(state.x[n], offset)))
                .find(|&(n, g)| g < -tol && !candidate(n as u32))
                .map(|(n, g)| (n, -g));
        }
        scan
    }

    /// The scan of this scan's nodes followed by `later`'s, as one scan of both would find.
    pub fn then(mut self, later: NodeScan) -> NodeScan {
        if self.non_finite.is_some() {
            return self;
        }
        if later.non_finite.is_some() {
            return later;
        }
        if let Some(f) = later.fastest {
            if self.fastest.is_none_or(|s| f.0 > s.0) {
                self.fastest = Some(f);
            }
        }
        for (i, l) in self.inside.iter_mut().zip(later.inside) {
            *i = i.or(l);
        }
        self
    }

    /// The scan as [`NodeScan::words`] numbers (a flag, then the values, for each part).
    pub fn to_words(&self, out: &mut Vec<f64>) {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        let (n, bad) = self.non_finite.unwrap_or((0, 0.0));
        out.extend([flag(self.non_finite.is_some()), n as f64, bad]);
        let (s, n, d) = self.fastest.unwrap_or((0.0, 0, 0.0));
        out.extend([flag(self.fastest.is_some()), s, n as f64, d]);
        for i in &self.inside {
            let (n, depth) = i.unwrap_or((0, 0.0));
            out.extend([flag(i.is_some()), n as f64, depth]);
        }
    }

    /// The scan [`NodeScan::to_words`] wrote into `w`, of `platens` platens.
    pub fn from_words(w: &[f64], platens: usize) -> NodeScan {
        let some = |f: f64| f != 0.0;
        NodeScan {
            non_finite: some(w[0]).then(|| (w[1] as usize, w[2])),
            fastest: some(w[3]).then(|| (w[4], w[5] as usize, w[6])),
            inside: (0..platens)
                .map(|j| &w[7 + 3 * j..10 + 3 * j])
                .map(|p| some(p[0]).then(|| (p[1] as usize, p[2])))
                .collect(),
        }
    }
}
