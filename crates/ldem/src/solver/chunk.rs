//! One chunk of the sweep as the step walks it (`crate::model::cut` makes the cut; `layout`
//! places each chunk's deferred nodes and force ring): its nodes, bars, halo slots, event
//! tiles, deferred nodes and ring. No equation of the paper.

use crate::model::cut::CutChunk;

/// One chunk of the sweep: nodes `n0..n1`, the bars whose first node is among them
/// (`b0..b1`, numbered among all the model's bars: [`Chunk::local`] numbers them among those
/// this process holds), their halo slots `halo0..halo1`, their event tiles from `tile0`, their
/// deferred nodes `deferred0..deferred1` in the deferred list, and their force rings from
/// `ring0`.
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

impl Chunk {
    /// The chunk of the cut, its deferred nodes and ring not yet placed.
    pub(super) fn of(c: &CutChunk) -> Chunk {
        Chunk {
            n0: c.n0,
            n1: c.n1,
            b0: c.b0,
            b1: c.b1,
            halo0: c.halo0,
            halo1: c.halo1,
            tile0: c.tile0,
            deferred0: 0,
            deferred1: 0,
            ring0: 0,
        }
    }

    /// The same chunk with its bars numbered among the bars a process holds, the first of
    /// which is bar `first` of the model: the indices of the model's and the state's arrays
    /// of bars. Only for a chunk of those bars.
    pub(super) fn local(&self, first: usize) -> Chunk {
        Chunk {
            b0: self.b0 - first,
            b1: self.b1 - first,
            ..*self
        }
    }
}
