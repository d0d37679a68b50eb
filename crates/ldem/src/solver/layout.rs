//! The layout of the step, built once from the model's cut of the sweep ([`crate::model::cut`]):
//! the chunks with their deferred nodes and rings, the halo slots of bars that cross into a
//! later chunk, the deferred nodes and their halo lists, and the slots of prescribed
//! components, loads and sensors. It reads no bar but those the model holds. No equation of
//! the paper; it fixes the order of summation (bitwise the same for any number of threads).

use super::chunk::Chunk;
use super::contact;
use super::neighbours;
use super::state::StepMeasures;
use super::view::ChunkSums;
use super::{Solver, DEFERRED, SHARED};
use crate::loading::platen::PLATENS_PER_NODE;
use crate::model::Model;
use crate::parallel::ranks::Transport;
use std::sync::Arc;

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
    /// list per platen, [`State::platen_added`](super::state::State::platen_added)): a resumed run,
    /// or a refresh of the contact (`solver::refresh`).
    pub fn for_state(model: &'m Model, added: &[Vec<u32>]) -> Self {
        Solver::on_ranks(model, added, None)
    }

    /// The same for rank `ranks.rank()` of a run over several ranks (none: one process),
    /// which sweeps its own chunks ([`crate::parallel::ranks::owned_chunks`]) and exchanges the rest
    /// (`solver::exchange`).
    pub fn on_ranks(
        model: &'m Model,
        added: &[Vec<u32>],
        ranks: Option<Arc<dyn Transport>>,
    ) -> Self {
        check_held_bars(model);
        let cut = &model.cut;
        let halo_nodes = &cut.halo_nodes;
        let mut chunks: Vec<Chunk> = cut.chunks.iter().map(Chunk::of).collect();
        let candidates = platen_candidates(model, added);
        let (node_flags, deferred) = mark_deferred(model, halo_nodes, &candidates);
        assert!(
            deferred.iter().all(|&n| (n as usize) < model.nodes()),
            "a deferred node that is not one of the model's"
        );
        let ring = place_rings(cut.ring, &mut chunks, &deferred);
        let nn = model.nodes();
        let mut slot_of = vec![u32::MAX; nn];
        for (i, &n) in deferred.iter().enumerate() {
            slot_of[n as usize] = i as u32;
        }
        let (deferred_halo_offsets, deferred_halo) =
            halo_lists(halo_nodes, &slot_of, deferred.len());
        let nd = deferred.len();
        let nchunks_built = chunks.len();
        let PlatenSlots {
            platen_slots,
            slot_platen,
            slot_cap,
        } = platen_slots(&candidates, &slot_of, nd);
        let own = ranks.as_ref().map_or(0..chunks.len(), |r| {
            crate::parallel::ranks::owned_chunks(r.rank(), r.size(), chunks.len())
        });
        // (the chunks this process sweeps are of the bars it holds: asserts)
        model.local_bars(cut.bars_of(own.clone()));
        let neighbours = match &ranks {
            Some(r) if r.size() > 1 && r.size() <= chunks.len() => {
                neighbours::Neighbours::new(&chunks, halo_nodes, &deferred, &node_flags, r.as_ref())
            }
            _ => neighbours::Neighbours::default(),
        };
        let solver = Solver {
            model,
            ranks,
            own,
            pack: Vec::new(),
            unpack: Vec::new(),
            neighbours,
            sent: [0; 2],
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
            tile_flags: vec![0; cut.tiles],
            deferred_halo_offsets,
            deferred_halo,
            deferred_force: vec![[0.0; 3]; nd],
            deferred_ext: vec![[0.0; 3]; nd],
            deferred_sums: vec![[0.0; 3]; nchunks_built],
            prescribed_dofs: prescribed_slots(model, &slot_of),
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
            contact_force: vec![[[0.0; 3]; PLATENS_PER_NODE]; nd],
            platen_v_before: vec![0.0; model.platens.len()],
            platen_spin_before: vec![[0.0; 2]; model.platens.len()],
            measures: StepMeasures::sized_for(model),
        };
        solver.check_layout();
        solver
    }
}

/// Checks the lengths of the model's arrays, that it holds the bars of whole chunks of its cut
/// and that they are those the cut was made from, in the sweep's order (by first node, each
/// bar's second node after its first): with the cut's chunks, what makes the sweep's
/// unchecked indexing sound.
fn check_held_bars(model: &Model) {
    let nn = model.nodes();
    let nb = model.bar_nodes.len();
    assert!(
        nn < u32::MAX as usize && model.bars() < u32::MAX as usize,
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
    let held = model.held_bars();
    let mut prev = 0u32;
    for ch in &model.cut.chunks {
        if ch.b1 <= held.start || ch.b0 >= held.end {
            continue;
        }
        assert!(
            held.start <= ch.b0 && ch.b1 <= held.end,
            "bars held that are not those of whole chunks of the cut"
        );
        // the cut was made from these bars: their first nodes are the chunk's, and as many
        // of them cross into a later chunk as it has halo slots
        let bars = &model.bar_nodes[model.local_bars(ch.b0..ch.b1)];
        let mut crossing = 0;
        for &[a, c] in bars {
            assert!(
                a < c && (c as usize) < nn && a >= prev && (ch.n0..ch.n1).contains(&(a as usize)),
                "bars not in sweep order, or not those of the cut"
            );
            prev = a;
            crossing += (c as usize >= ch.n1) as usize;
        }
        assert_eq!(crossing, ch.halo1 - ch.halo0, "bars not those of the cut");
    }
}

/// Each node's flags (the model's constraints, [`DEFERRED`] for the halo nodes and the shared
/// ones, [`SHARED`] for those the passes after the sweep read on every rank, the gauges' at
/// every step: prescribed, sensor, gauge, load and platen nodes), and the deferred nodes in
/// increasing order.
fn mark_deferred(
    model: &Model,
    halo_nodes: &[u32],
    candidates: &[Vec<(u32, f64)>],
) -> (Vec<u8>, Vec<u32>) {
    let mut node_flags = model.constrained.clone();
    for &c in halo_nodes {
        node_flags[c as usize] |= DEFERRED;
    }
    let shared = (model.prescribed.iter().map(|p| p.node))
        .chain(model.sensors.iter().map(|s| s.node))
        .chain(model.gauges.iter().flat_map(|g| g.nodes()))
        .chain(model.loads.iter().flat_map(|l| l.nodes.iter().copied()))
        .chain(candidates.iter().flatten().map(|c| c.0));
    for n in shared {
        node_flags[n as usize] |= DEFERRED | SHARED;
    }
    let deferred: Vec<u32> = (0..model.nodes() as u32)
        .filter(|&n| node_flags[n as usize] & DEFERRED != 0)
        .collect();
    (node_flags, deferred)
}

/// Sets each chunk's range of deferred nodes and its ring of `ring` node forces (the cut's,
/// [`crate::model::cut::SweepCut::ring`]), and returns `ring`.
fn place_rings(ring: usize, chunks: &mut [Chunk], deferred: &[u32]) -> usize {
    for (i, ch) in chunks.iter_mut().enumerate() {
        ch.deferred0 = deferred.partition_point(|&d| (d as usize) < ch.n0);
        ch.deferred1 = deferred.partition_point(|&d| (d as usize) < ch.n1);
        ch.ring0 = ring * i;
    }
    ring
}

/// For each of the `nd` deferred nodes (by its slot, `slot_of`), the halo slots that end on it:
/// offsets (CSR) and the halo slots, in halo order.
fn halo_lists(halo_nodes: &[u32], slot_of: &[u32], nd: usize) -> (Vec<u32>, Vec<u32>) {
    let mut offsets = vec![0u32; nd + 1];
    for &c in halo_nodes {
        offsets[slot_of[c as usize] as usize + 1] += 1;
    }
    for i in 0..nd {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut halo = vec![0u32; halo_nodes.len()];
    for (h, &c) in halo_nodes.iter().enumerate() {
        let i = slot_of[c as usize] as usize;
        halo[fill[i] as usize] = h as u32;
        fill[i] += 1;
    }
    (offsets, halo)
}

/// Which platens each deferred node may touch, with the gap each one's cap fills, and each
/// platen's candidates as (deferred slot, index among that node's platens).
struct PlatenSlots {
    platen_slots: Vec<Vec<(u32, u8)>>,
    slot_platen: Vec<[u16; PLATENS_PER_NODE]>,
    slot_cap: Vec<[f64; PLATENS_PER_NODE]>,
}

/// A node near several platens (a corner) touches each, up to
/// [`PLATENS_PER_NODE`] (the model warns of a node near more).
fn platen_slots(candidates: &[Vec<(u32, f64)>], slot_of: &[u32], nd: usize) -> PlatenSlots {
    let mut slot_platen = vec![[contact::NO_PLATEN; PLATENS_PER_NODE]; nd];
    let mut slot_cap = vec![[0.0; PLATENS_PER_NODE]; nd];
    let platen_slots = candidates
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
    PlatenSlots {
        platen_slots,
        slot_platen,
        slot_cap,
    }
}

/// The prescribed components, each with its node's deferred slot (`slot_of`).
fn prescribed_slots(model: &Model, slot_of: &[u32]) -> Vec<PrescribedSlot> {
    model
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
        .collect()
}
