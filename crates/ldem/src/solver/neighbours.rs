//! What a rank of a run over several processes exchanges with the ranks beside it
//! (docs/performance.md, "Several processes"), found once with the layout: the halo slots it
//! sends up and receives from below, the nodes whose positions and velocities go down and come
//! from above, and the shared deferred nodes every rank reads. No equation of the paper.

use super::chunk::Chunk;
use super::SHARED;
use crate::parallel::ranks::Transport;
use std::ops::Range;

/// What a rank exchanges with the ranks beside it, built with the layout.
#[derive(Clone, Debug, Default)]
pub(super) struct Neighbours {
    /// The halo slots of this rank's last chunk, whose nodes are the next rank's (sent up).
    pub(super) up_slots: Range<usize>,
    /// Those of the previous rank, whose nodes are this rank's (received from below).
    pub(super) below_slots: Range<usize>,
    /// The nodes of `below_slots`, whose positions and velocities go down, increasing.
    pub(super) down_nodes: Vec<u32>,
    /// The nodes of `up_slots`, whose positions and velocities come from above, increasing.
    pub(super) above_nodes: Vec<u32>,
    /// The deferred slots of the shared nodes of every rank, increasing.
    pub(super) shared: Vec<u32>,
}

impl Neighbours {
    /// For rank `ranks.rank()` of a layout whose halo bars reach into the next chunk only,
    /// with at least a chunk per rank; `halo_nodes` is the node of each halo slot.
    pub(super) fn new(
        chunks: &[Chunk],
        halo_nodes: &[u32],
        deferred: &[u32],
        node_flags: &[u8],
        ranks: &dyn Transport,
    ) -> Neighbours {
        let (r, size) = (ranks.rank(), ranks.size());
        let last_slots = |rank: usize| {
            let c = crate::parallel::ranks::owned_chunks(rank, size, chunks.len());
            let ch = &chunks[c.end - 1];
            ch.halo0..ch.halo1
        };
        let nodes_of = |slots: &Range<usize>| {
            let mut n = halo_nodes[slots.clone()].to_vec();
            n.sort_unstable();
            n.dedup();
            n
        };
        let up_slots = if r + 1 < size { last_slots(r) } else { 0..0 };
        let below_slots = if r > 0 { last_slots(r - 1) } else { 0..0 };
        Neighbours {
            down_nodes: nodes_of(&below_slots),
            above_nodes: nodes_of(&up_slots),
            up_slots,
            below_slots,
            shared: (0..deferred.len() as u32)
                .filter(|&d| node_flags[deferred[d as usize] as usize] & SHARED != 0)
                .collect(),
        }
    }
}
