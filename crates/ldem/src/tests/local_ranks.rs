//! Ranks as threads of one process, standing in for MPI processes in the tests of a run over
//! several ranks (`ranks.rs`): the same collectives in the same order. No equation.

use crate::parallel::ranks::Transport;
use std::sync::{Arc, Barrier, Mutex};

/// What the ranks of [`LocalRanks`] share: a slot per rank and a barrier.
struct Board {
    slots: Mutex<Vec<Vec<f64>>>,
    words: Mutex<Vec<u64>>,
    barrier: Barrier,
}

/// Ranks as threads of one process: one [`LocalRanks`] per thread, each calling the
/// collectives in the same order, as MPI processes do.
pub struct LocalRanks {
    rank: usize,
    size: usize,
    board: Arc<Board>,
}

impl LocalRanks {
    /// `size` ranks that talk to each other, one for each thread of the run.
    pub fn group(size: usize) -> Vec<LocalRanks> {
        let board = Arc::new(Board {
            slots: Mutex::new(vec![Vec::new(); size]),
            words: Mutex::new(Vec::new()),
            barrier: Barrier::new(size),
        });
        (0..size)
            .map(|rank| LocalRanks {
                rank,
                size,
                board: board.clone(),
            })
            .collect()
    }

    fn slots(&self) -> std::sync::MutexGuard<'_, Vec<Vec<f64>>> {
        self.board.slots.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Posts `mine` and takes what rank `from` posted (none: nothing).
    fn swap(&self, mine: &[f64], from: Option<usize>, got: &mut Vec<f64>) {
        self.slots()[self.rank] = mine.to_vec();
        self.board.barrier.wait();
        got.clear();
        if let Some(r) = from {
            got.extend_from_slice(&self.slots()[r]);
        }
        self.board.barrier.wait();
    }

    fn collect(&self, mine: &[f64], all: &mut Vec<f64>) {
        self.slots()[self.rank] = mine.to_vec();
        self.board.barrier.wait();
        all.clear();
        for s in self.slots().iter() {
            all.extend_from_slice(s);
        }
        self.board.barrier.wait();
    }
}

impl Transport for LocalRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn all_gather(&self, mine: &[f64], all: &mut Vec<f64>) {
        self.collect(mine, all);
    }

    fn gather_blocks(&self, mine: &[f64], take: &mut dyn FnMut(usize, &[f64])) {
        self.slots()[self.rank] = mine.to_vec();
        self.board.barrier.wait();
        if self.rank == 0 {
            for (r, part) in self.slots().iter().enumerate() {
                take(r, part);
            }
        }
        self.board.barrier.wait();
    }

    fn shift_up(&self, to_next: &[f64], from_prev: &mut Vec<f64>) {
        self.swap(to_next, self.below(), from_prev);
    }

    fn shift_down(&self, to_prev: &[f64], from_next: &mut Vec<f64>) {
        self.swap(to_prev, self.above(), from_next);
    }

    fn scatter(&self, parts: &[&[f64]], mine: &mut Vec<f64>) {
        if self.rank == 0 {
            let mut slots = self.slots();
            for (slot, part) in slots.iter_mut().zip(parts) {
                *slot = part.to_vec();
            }
        }
        self.board.barrier.wait();
        *mine = std::mem::take(&mut self.slots()[self.rank]);
        self.board.barrier.wait();
    }

    fn broadcast(&self, words: &mut [u64]) {
        let board = &self.board;
        if self.rank == 0 {
            *board.words.lock().unwrap_or_else(|e| e.into_inner()) = words.to_vec();
        }
        board.barrier.wait();
        if self.rank != 0 {
            let w = board.words.lock().unwrap_or_else(|e| e.into_inner());
            words.copy_from_slice(&w[..words.len()]);
        }
        board.barrier.wait();
    }
}

#[test]
fn local_ranks_gather_in_rank_order_broadcast_rank_zero_and_shift_to_neighbours() {
    let ranks = LocalRanks::group(3);
    std::thread::scope(|s| {
        for r in &ranks {
            s.spawn(move || {
                let mine: Vec<f64> = (0..=r.rank()).map(|i| (10 * r.rank() + i) as f64).collect();
                let mut all = Vec::new();
                r.all_gather(&mine, &mut all);
                assert_eq!(all, [0.0, 10.0, 11.0, 20.0, 21.0, 22.0]);
                r.gather(&mine, &mut all);
                assert_eq!(all.len(), if r.rank() == 0 { 6 } else { 0 });
                let mut w = [r.rank() as u64 + 7; 2];
                r.broadcast(&mut w);
                assert_eq!(w, [7, 7]);
                r.shift_up(&[r.rank() as f64], &mut all);
                let below: &[f64] = if r.rank() == 0 {
                    &[]
                } else {
                    &[r.rank() as f64 - 1.0]
                };
                assert_eq!(all, below);
                r.shift_down(&[r.rank() as f64], &mut all);
                let above: &[f64] = if r.rank() == 2 {
                    &[]
                } else {
                    &[r.rank() as f64 + 1.0]
                };
                assert_eq!(all, above);
            });
        }
    });
}
