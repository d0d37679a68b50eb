//! The layout of the step, built once: the cut of the sweep into chunks of consecutive nodes
//! and their bars, the halo slots of bars that cross into a later chunk, the deferred nodes
//! and their halo lists, the rings of node forces, and the slots of prescribed components,
//! loads and sensors. No equation of the paper; it fixes the order of summation (bitwise
//! the same for any number of threads).

use super::contact;
use super::exchange;
use super::view::ChunkSums;
use super::{Solver, StepMeasures, BAND_FACTOR, BAR_CHUNK, BATCH, DEFERRED, SHARED, TILE};
use crate::model::Model;
use crate::ranks::Transport;
use std::sync::Arc;

/// One chunk of the sweep: nodes `n0..n1`, the bars whose first node is among them
/// (`b0..b1`), their halo slots `halo0..halo1`, their event tiles from `tile0`, their deferred
/// nodes `deferred0..deferred1` in the deferred list, and their force rings from `ring0`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Chunk {
    pub(super) n0: usize,
    pub(super) n1: usize,
    pub(super) b0: usize,
    pub(super) b1: usize,
    pub(super) halo0: usize,
    pub(super) halo1: usize,
    pub(super) tile0: usize,
    pub(super) deferred0: usize,
    pub(super) deferred1: usize,
    pub(super) ring0: usize,
}

/// One prescribed component: its node and the node's deferred index, its boundary, component,
/// time function (`u32::MAX` for none) and scale.
#[derive(Clone, Copy, Debug)]
pub(super) struct PrescribedSlot {
    pub(super) node: u32,
    pub(super) slot: u32,
    pub(super) boundary: u32,
    pub(super) component: u8,
    pub(super) function: u32,
    pub(super) scale: f64,
}

/// Each platen's candidate nodes with the gap its cap fills, increasing: those of the model
/// and, bare, those its contact took on during the run (`added`, one list per platen).
fn platen_candidates(model: &Model, added: &[Vec<u32>]) -> Vec<Vec<(u32, f64)>> {
    model
        .platens
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let mut all: Vec<(u32, f64)> =
                p.candidates.iter().copied().zip(p.cap.clone()).collect();
            all.extend(added.get(j).into_iter().flatten().map(|&n| (n, 0.0)));
            all.sort_unstable_by_key(|c| c.0);
            all
        })
        .collect()
}

impl<'m> Solver<'m> {
    /// Allocates the scratch for `model` at rest and cuts its sweep into chunks.
    pub fn new(model: &'m Model) -> Self {
        Solver::for_state(model, &[])
    }

    /// The same for a run whose platens' contact took on the nodes `added` (one increasing
    /// list per platen, [`State::platen_added`](super::State::platen_added)): a resumed run,
    /// or a refresh of the contact (`solver::refresh`).
    pub fn for_state(model: &'m Model, added: &[Vec<u32>]) -> Self {
        Solver::on_ranks(model, added, None)
    }

    /// The same for rank `ranks.rank()` of a run over several ranks (none: one process),
    /// which sweeps its own chunks ([`crate::ranks::owned_chunks`]) and exchanges the rest
    /// (`solver::exchange`).
    pub fn on_ranks(
        model: &'m Model,
        added: &[Vec<u32>],
        ranks: Option<Arc<dyn Transport>>,
    ) -> Self {
        let nn = model.nodes();
        let nb = model.bars();
        assert!(
            nn < u32::MAX as usize && nb < u32::MAX as usize,
            "too large a model"
        );
        assert!(
            model.l0.len() == nb
                && model.inv_l0.len() == nb
                && model.ea.len() == nb
                && model.critical_strain.len() == nb
                && model.limit_strain.len() == nb
                && model.mass.len() == nn
                && model.constrained.len() == nn,
            "model arrays of inconsistent lengths"
        );
        // The sweep relies on this order (it makes its unchecked indexing sound).
        let mut prev = 0u32;
        let mut band = 0usize;
        for &[a, c] in &model.bar_nodes {
            assert!(
                a < c && (c as usize) < nn && a >= prev,
                "bars not in sweep order"
            );
            prev = a;
            band = band.max((c - a) as usize);
        }
        // first bar of each node (CSR by first node)
        let mut first_bar = vec![0usize; nn + 1];
        for &[a, _] in &model.bar_nodes {
            first_bar[a as usize + 1] += 1;
        }
        for n in 0..nn {
            first_bar[n + 1] += first_bar[n];
        }
        // Chunk size: at least BAR_CHUNK bars and BAND_FACTOR bands; a multiple of 4 chunks
        // when there are several, for an even split on 1, 2 or 4 threads.
        let band_bars = band * nb / nn.max(1);
        let target = BAR_CHUNK.max(BAND_FACTOR * band_bars);
        let mut nchunks = nb.div_ceil(target).max(1);
        if nchunks > 1 {
            nchunks = nchunks.next_multiple_of(4).min(nb.div_ceil(BAR_CHUNK));
        }
        // more if the deck asks (for more processes), of BAR_CHUNK bars at least
        if let Some(asked) = model.deck.solver.sweep_chunks {
            nchunks = nchunks.max(asked.min(nb.div_ceil(BAR_CHUNK)));
        }
        let per_chunk = nb.div_ceil(nchunks).max(1);
        let mut chunks = Vec::with_capacity(nchunks);
        let (mut n0, mut halo0, mut tile0) = (0usize, 0usize, 0usize);
        let mut halo_nodes = Vec::new();
        while n0 < nn {
            let b0 = first_bar[n0];
            let mut n1 = n0 + 1;
            while n1 < nn && first_bar[n1] < b0 + per_chunk {
                n1 += 1;
            }
            if chunks.len() + 1 == nchunks {
                n1 = nn;
            }
            let b1 = first_bar[n1];
            for &[_, c] in &model.bar_nodes[b0..b1] {
                if c as usize >= n1 {
                    halo_nodes.push(c);
                }
            }
            chunks.push(Chunk {
                n0,
                n1,
                b0,
                b1,
                halo0,
                halo1: halo_nodes.len(),
                tile0,
                deferred0: 0,
                deferred1: 0,
                ring0: 0,
            });
            halo0 = halo_nodes.len();
            tile0 += (b1 - b0).div_ceil(TILE);
            n0 = n1;
        }
        let mut node_flags = model.constrained.clone();
        for &c in &halo_nodes {
            node_flags[c as usize] |= DEFERRED;
        }
        // the nodes the passes after the sweep read (gauges at every step), on every rank
        let candidates = platen_candidates(model, added);
        let shared = (model.prescribed.iter().map(|p| p.node))
            .chain(model.sensors.iter().map(|s| s.node))
            .chain(model.gauges.iter().flat_map(|g| g.nodes()))
            .chain(model.loads.iter().flat_map(|l| l.nodes.iter().copied()))
            .chain(candidates.iter().flatten().map(|c| c.0));
        for n in shared {
            node_flags[n as usize] |= DEFERRED | SHARED;
        }
        let deferred: Vec<u32> = (0..nn as u32)
            .filter(|&n| node_flags[n as usize] & DEFERRED != 0)
            .collect();
        // Rings: a node's slot is live from its first bar in the sweep to its integration at
        // the end of a batch; the ring is longer than the longest such stretch of nodes.
        let mut span = 1usize;
        for ch in chunks.iter_mut() {
            ch.deferred0 = deferred.partition_point(|&d| (d as usize) < ch.n0);
            ch.deferred1 = deferred.partition_point(|&d| (d as usize) < ch.n1);
            let mut next = ch.n0;
            let mut j = ch.b0;
            while j < ch.b1 {
                let end = (j + BATCH).min(ch.b1);
                let a_next = if end < ch.b1 {
                    model.bar_nodes[end][0] as usize
                } else {
                    ch.n1
                };
                let mut top = a_next.max(next + 1) - 1;
                for &[_, c] in &model.bar_nodes[j..end] {
                    if (c as usize) < ch.n1 {
                        top = top.max(c as usize);
                    }
                }
                span = span.max(top + 1 - next);
                next = a_next;
                j = end;
            }
        }
        let ring = (span + 1).next_power_of_two();
        for (i, ch) in chunks.iter_mut().enumerate() {
            ch.ring0 = ring * i;
        }
        let mut slot_of = vec![u32::MAX; nn];
        for (i, &n) in deferred.iter().enumerate() {
            slot_of[n as usize] = i as u32;
        }
        let mut deferred_halo_offsets = vec![0u32; deferred.len() + 1];
        for &c in &halo_nodes {
            deferred_halo_offsets[slot_of[c as usize] as usize + 1] += 1;
        }
        for i in 0..deferred.len() {
            deferred_halo_offsets[i + 1] += deferred_halo_offsets[i];
        }
        let mut fill = deferred_halo_offsets.clone();
        let mut deferred_halo = vec![0u32; halo_nodes.len()];
        for (h, &c) in halo_nodes.iter().enumerate() {
            let i = slot_of[c as usize] as usize;
            deferred_halo[fill[i] as usize] = h as u32;
            fill[i] += 1;
        }
        let nd = deferred.len();
        let nchunks_built = chunks.len();
        // a node near several platens (a corner) touches each, up to PLATENS_PER_NODE (the
        // model warns of a node near more)
        let mut slot_platen = vec![[contact::NO_PLATEN; contact::PLATENS_PER_NODE]; nd];
        let mut slot_cap = vec![[0.0; contact::PLATENS_PER_NODE]; nd];
        let platen_slots: Vec<Vec<(u32, u8)>> = candidates
            .iter()
            .enumerate()
            .map(|(j, list)| {
                list.iter()
                    .filter_map(|&(n, cap)| {
                        let d = slot_of[n as usize];
                        let slots = &mut slot_platen[d as usize];
                        let kk = slots.iter().position(|&p| p == contact::NO_PLATEN)?;
                        slots[kk] = j as u16;
                        slot_cap[d as usize][kk] = cap;
                        Some((d, kk as u8))
                    })
                    .collect()
            })
            .collect();
        let own = ranks.as_ref().map_or(0..chunks.len(), |r| {
            crate::ranks::owned_chunks(r.rank(), r.size(), chunks.len())
        });
        let reach_next_only = chunks.windows(2).all(|w| {
            halo_nodes[w[0].halo0..w[0].halo1]
                .iter()
                .all(|&c| (c as usize) < w[1].n1)
        });
        let neighbours = match &ranks {
            Some(r) if r.size() > 1 && r.size() <= chunks.len() => {
                exchange::Neighbours::new(&chunks, &halo_nodes, &deferred, &node_flags, r.as_ref())
            }
            _ => exchange::Neighbours::default(),
        };
        Solver {
            model,
            ranks,
            own,
            pack: Vec::new(),
            unpack: Vec::new(),
            neighbours,
            sent: [0; 2],
            reach_next_only,
            chunk_sums: vec![ChunkSums::default(); chunks.len()],
            chunks,
            node_flags,
            node_coef: model
                .mass
                .iter()
                .map(|&m_| [1.0 / m_, model.damping * m_])
                .collect(),
            rings: vec![[0.0; 3]; ring * nchunks_built],
            ring_mask: ring - 1,
            halo: vec![[0.0; 3]; halo_nodes.len()],
            tile_flags: vec![0; tile0],
            deferred_halo_offsets,
            deferred_halo,
            deferred_force: vec![[0.0; 3]; nd],
            deferred_ext: vec![[0.0; 3]; nd],
            deferred_sums: vec![[0.0; 3]; nchunks_built],
            prescribed_dofs: model
                .prescribed
                .iter()
                .flat_map(|p| {
                    p.dofs.iter().map(|d| PrescribedSlot {
                        node: p.node,
                        slot: slot_of[p.node as usize],
                        boundary: p.boundary as u32,
                        component: d.component,
                        function: d.function.map_or(u32::MAX, |f| f as u32),
                        scale: d.scale,
                    })
                })
                .collect(),
            sensor_slot: model
                .sensors
                .iter()
                .map(|s| slot_of[s.node as usize])
                .collect(),
            load_slots: model
                .loads
                .iter()
                .map(|l| l.nodes.iter().map(|&n| slot_of[n as usize]).collect())
                .collect(),
            deferred,
            function_values: vec![0.0; model.time_functions.len()],
            contact_views: model
                .platens
                .iter()
                .map(|p| contact::ContactView {
                    surface: p.surface,
                    offset: [0.0; 3],
                    stick: p.stick,
                })
                .collect(),
            platen_nodes: candidates
                .iter()
                .map(|list| list.iter().map(|c| c.0).collect())
                .collect(),
            platen_slots,
            slot_platen,
            slot_cap,
            contact_force: vec![[[0.0; 3]; contact::PLATENS_PER_NODE]; nd],
            measures: StepMeasures {
                boundary_force: vec![[0.0; 3]; model.boundaries.len()],
                load_force: vec![[0.0; 3]; model.loads.len()],
                sensor_acceleration: vec![0.0; model.sensors.len()],
                platen_u: vec![0.0; model.platens.len()],
                platen_force: vec![[0.0; 3]; model.platens.len()],
                platen_contacts: vec![0; model.platens.len()],
                platen_tilt: vec![[0.0; 2]; model.platens.len()],
                platen_moment: vec![[0.0; 2]; model.platens.len()],
                gauge: vec![[0.0; 3]; model.gauges.len()],
                ..Default::default()
            },
        }
    }
}
