//! The ranks one run is spread over, and the collective operations the run needs from
//! them (docs/performance.md, "Several processes"). No equation of the paper: it carries the
//! fixed summation order of the threaded sweep across processes.
//!
//! Under `mpirun` the transport is MPI (the `mpi` feature of `ldem-cli`); the white-box tests'
//! `LocalRanks` (`src/tests/local_ranks.rs`) stand in for it with threads of one process, so
//! that the decomposition is tested without MPI.
//! Every rank has the same model but for the bars: it keeps those of its own chunks
//! (`crate::parallel::held`: rank 0 builds the model whole and sends the others their bars' constants,
//! and only rank 0 knows what `model.json` says of all of them); rank `r` of `N` owns
//! the chunks `r·C/N .. (r+1)·C/N` of the sweep (`solver::Solver`), which is the same cut for
//! any `N`, so that every sum is taken in the same order as on one process.

/// The collective operations of a run over several ranks. Every rank calls each operation in
/// the same order (they are collective: a rank that skips one blocks the others).
pub trait Transport: Send + Sync {
    /// This rank, `0..size()`.
    fn rank(&self) -> usize;
    /// Ranks of the run.
    fn size(&self) -> usize;
    /// Every rank's `mine`, concatenated in rank order, into `all` on every rank.
    fn all_gather(&self, mine: &[f64], all: &mut Vec<f64>);
    /// Every rank's `mine` to rank 0, in rank order, handed to `take` a block at a time:
    /// `take(r, block)` for consecutive blocks of rank `r`'s part (rank 0's own first), so that
    /// rank 0 need not hold them all at once; `take` is not called on the other ranks.
    fn gather_blocks(&self, mine: &[f64], take: &mut dyn FnMut(usize, &[f64]));

    /// [`Transport::all_gather`] on rank 0 only; `all` is left empty on the other ranks.
    fn gather(&self, mine: &[f64], all: &mut Vec<f64>) {
        all.clear();
        self.gather_blocks(mine, &mut |_, block| all.extend_from_slice(block));
    }
    /// Rank 0's `words` into `words` on every rank.
    fn broadcast(&self, words: &mut [u64]);
    /// Rank 0's `parts[r]` into `mine` on each rank `r` (its own too); `parts` is read on rank
    /// 0 only (one slice per rank), `mine` holds exactly the part received.
    fn scatter(&self, parts: &[&[f64]], mine: &mut Vec<f64>);
    /// Sends `to_next` to rank + 1 (nothing from the last rank) and receives into `from_prev`
    /// what rank − 1 sent (left empty on rank 0).
    fn shift_up(&self, to_next: &[f64], from_prev: &mut Vec<f64>);
    /// Sends `to_prev` to rank − 1 (nothing from rank 0) and receives into `from_next` what
    /// rank + 1 sent (left empty on the last rank).
    fn shift_down(&self, to_prev: &[f64], from_next: &mut Vec<f64>);

    /// The rank below this one (none on rank 0).
    fn below(&self) -> Option<usize> {
        self.rank().checked_sub(1)
    }

    /// The rank above this one (none on the last rank).
    fn above(&self) -> Option<usize> {
        (self.rank() + 1 < self.size()).then_some(self.rank() + 1)
    }
}

impl std::fmt::Debug for dyn Transport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "rank {} of {}", self.rank(), self.size())
    }
}

/// The chunks of the sweep that rank `rank` of `size` owns: `rank·chunks/size ..
/// (rank+1)·chunks/size` (empty for a rank beyond the chunks).
pub fn owned_chunks(rank: usize, size: usize, chunks: usize) -> std::ops::Range<usize> {
    rank * chunks / size..(rank + 1) * chunks / size
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chunks_of_the_ranks_partition_them_in_order() {
        for size in 1..6 {
            for chunks in [1, 3, 4, 16, 17] {
                let mut next = 0;
                for r in 0..size {
                    let own = owned_chunks(r, size, chunks);
                    assert_eq!(own.start, next);
                    next = own.end;
                }
                assert_eq!(next, chunks);
            }
        }
    }
}
