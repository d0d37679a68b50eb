//! The processes of `mpirun -n N ldem run` (the cargo feature `mpi`, off by default): MPI is
//! started, each process learns its rank, and the run's collectives ([`Transport`]) go through
//! MPI (docs/performance.md, "Several processes"). Without the feature, or with one process,
//! the run is the single-process run.

use ldem::Transport;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Set once this process knows it is one of several (see [`several`]).
static SEVERAL: AtomicBool = AtomicBool::new(false);

/// Whether this process is one of several of an MPI run: a panic must then end the process at
/// once, for `mpirun` to stop the others, which would otherwise wait for it.
pub fn several() -> bool {
    SEVERAL.load(Ordering::Relaxed)
}

/// The processes of this run: its ranks (none for one process) and, with MPI, the MPI
/// environment, finalized when this is dropped.
pub struct Processes {
    /// The ranks, when there are several.
    pub ranks: Option<Arc<dyn Transport>>,
    /// How many of the run's processes share this machine's memory (1 for one process).
    pub on_this_machine: usize,
    #[cfg(feature = "mpi")]
    universe: Option<mpi::environment::Universe>,
}

impl Processes {
    /// Starts MPI (with the `mpi` feature) and finds the ranks.
    pub fn start() -> anyhow::Result<Processes> {
        #[cfg(feature = "mpi")]
        {
            use mpi::traits::Communicator;
            let Some((universe, level)) =
                mpi::initialize_with_threading(mpi::Threading::Serialized)
            else {
                anyhow::bail!("MPI could not be initialized");
            };
            if level < mpi::Threading::Serialized {
                anyhow::bail!(
                    "this MPI gives only the thread level {level:?}; ldem needs Serialized (its \
                     collectives run on a worker thread)"
                );
            }
            let world = universe.world();
            let size = world.size() as usize;
            SEVERAL.store(size > 1, Ordering::Relaxed);
            // the processes that share this machine's memory (MPI_COMM_TYPE_SHARED)
            let on_this_machine = world.split_shared(world.rank()).size() as usize;
            let ranks = (size > 1)
                .then(|| Arc::new(mpi_transport::MpiRanks::new(world)) as Arc<dyn Transport>);
            Ok(Processes {
                ranks,
                on_this_machine,
                universe: Some(universe),
            })
        }
        #[cfg(not(feature = "mpi"))]
        {
            if let Some(n) = launched_processes().filter(|&n| n > 1) {
                anyhow::bail!(
                    "mpirun started {n} processes, but this ldem was built without MPI: each would \
                     run the whole model alone (a run, into the same folder). Build it with \
                     `cargo build --release -p ldem-cli --features mpi`, or run it without mpirun"
                );
            }
            Ok(Processes {
                ranks: None,
                on_this_machine: 1,
            })
        }
    }

    /// Whether this is rank 0 (or the only process): the one that writes and prints.
    pub fn is_root(&self) -> bool {
        self.ranks.as_ref().is_none_or(|r| r.rank() == 0)
    }

    /// After an error on this process: stops every process of the run (the others would wait
    /// for it forever), or nothing on one process.
    pub fn abort_others(&self, code: i32) {
        #[cfg(feature = "mpi")]
        if self.ranks.is_some() {
            if let Some(u) = &self.universe {
                use mpi::traits::Communicator;
                u.world().abort(code);
            }
        }
        let _ = code;
    }
}

/// The refusal of `ldem COMMAND` under an MPI launcher that started `n` processes, for the
/// commands that run in one process only (all but `run` and `bench`).
pub fn one_process_only(command: &str, n: usize) -> anyhow::Error {
    anyhow::anyhow!(
        "mpirun started {n} processes, but `ldem {command}` runs in one process: each of the \
         {n} would do all of it, writing the same output (and the same files) at once. Only \
         `ldem run` and `ldem bench` spread over processes; run `ldem {command}` without \
         mpirun"
    )
}

/// The processes an MPI launcher says it started (Open MPI, MPICH's Hydra, PMIx), if any.
pub fn launched_processes() -> Option<usize> {
    [
        "OMPI_COMM_WORLD_SIZE",
        "PMI_SIZE",
        "PMIX_SIZE",
        "MPI_LOCALNRANKS",
    ]
    .iter()
    .find_map(|k| std::env::var(k).ok()?.trim().parse().ok())
}

#[cfg(feature = "mpi")]
mod mpi_transport {
    use crate::sys::World;
    use ldem::Transport;
    use mpi::datatype::PartitionMut;
    use mpi::topology::SimpleCommunicator;
    use mpi::traits::*;
    use mpi::Count;
    use std::sync::Mutex;

    /// The world communicator, used by one thread at a time.
    pub struct MpiRanks {
        world: Mutex<World>,
        rank: usize,
        size: usize,
    }

    impl MpiRanks {
        pub fn new(world: SimpleCommunicator) -> MpiRanks {
            MpiRanks {
                rank: world.rank() as usize,
                size: world.size() as usize,
                world: Mutex::new(World(world)),
            }
        }

        /// The communicator, for one call.
        fn world(&self) -> std::sync::MutexGuard<'_, World> {
            self.world.lock().unwrap_or_else(|e| e.into_inner())
        }
    }

    impl MpiRanks {
        /// Sends `mine` to rank `to` and receives from rank `from` into `got` (a send that
        /// does not wait, then the receive: no two ranks wait on each other).
        fn shift(&self, mine: &[f64], to: Option<usize>, from: Option<usize>, got: &mut Vec<f64>) {
            got.clear();
            let world = self.world();
            let w = &world.0;
            mpi::request::scope(|scope| {
                let sent = to.map(|r| {
                    w.process_at_rank(r as mpi::Rank)
                        .immediate_send(scope, mine)
                });
                if let Some(r) = from {
                    let (v, _) = w.process_at_rank(r as mpi::Rank).receive_vec::<f64>();
                    *got = v;
                }
                if let Some(s) = sent {
                    s.wait();
                }
            });
        }
    }

    /// Numbers in one message of [`Transport::gather_blocks`] (512 KiB): a block per message keeps the
    /// gather of any state within MPI's 32-bit counts, at one message's latency a block.
    const GATHER_BLOCK: usize = 1 << 16;
    /// The tag of those messages.
    const GATHER_TAG: mpi::Tag = 15;
    /// The tag of the messages of [`Transport::scatter`] (blocks of [`GATHER_BLOCK`]).
    const SCATTER_TAG: mpi::Tag = 16;

    /// The offsets of consecutive pieces of `counts` elements (MPI counts them in 32 bits).
    fn offsets(counts: &[Count]) -> Vec<Count> {
        let mut at = 0usize;
        counts
            .iter()
            .map(|&c| {
                let d = count(at);
                at += c as usize;
                d
            })
            .collect()
    }

    fn count(n: usize) -> Count {
        Count::try_from(n).expect(
            "an all-gather of more than 2^31 numbers (a step's exchange is of the bars across one \
             plane of the cut and the shared nodes)",
        )
    }

    impl Transport for MpiRanks {
        fn rank(&self) -> usize {
            self.rank
        }

        fn size(&self) -> usize {
            self.size
        }

        fn all_gather(&self, mine: &[f64], all: &mut Vec<f64>) {
            let world = self.world();
            let mut counts = vec![0 as Count; self.size];
            world.0.all_gather_into(&count(mine.len()), &mut counts[..]);
            let displs = offsets(&counts);
            all.clear();
            all.resize(counts.iter().map(|&c| c as usize).sum(), 0.0);
            let mut part = PartitionMut::new(&mut all[..], counts, displs);
            world.0.all_gather_varcount_into(mine, &mut part);
        }

        fn gather_blocks(&self, mine: &[f64], take: &mut dyn FnMut(usize, &[f64])) {
            // rank by rank in blocks, not as one MPI gather: its counts and offsets are 32-bit,
            // which a snapshot's array of more than 2^31 bars (or the whole state of some 7e8
            // bars, `ldem bench`'s gather) overflows; and rank 0 holds one block of the others'
            // parts at a time
            let world = self.world();
            let root = world.0.process_at_rank(0);
            let len = mine.len() as u64;
            if self.rank == 0 {
                let mut lens = vec![0u64; self.size];
                root.gather_into_root(&len, &mut lens[..]);
                mine.chunks(GATHER_BLOCK).for_each(|b| take(0, b));
                let mut block = vec![0.0; GATHER_BLOCK];
                for (r, &n) in lens.iter().enumerate().skip(1) {
                    let from = world.0.process_at_rank(r as mpi::Rank);
                    let mut left = n as usize;
                    while left > 0 {
                        let got = &mut block[..left.min(GATHER_BLOCK)];
                        from.receive_into_with_tag(got, GATHER_TAG);
                        left -= got.len();
                        take(r, got);
                    }
                }
            } else {
                root.gather_into(&len);
                for block in mine.chunks(GATHER_BLOCK) {
                    root.send_with_tag(block, GATHER_TAG);
                }
            }
        }

        fn broadcast(&self, words: &mut [u64]) {
            self.world().0.process_at_rank(0).broadcast_into(words);
        }

        fn scatter(&self, parts: &[&[f64]], mine: &mut Vec<f64>) {
            // rank by rank in blocks, as gather_blocks and for its reasons (32-bit counts; the
            // model's arrays of a part may hold more than 2^31 numbers)
            let world = self.world();
            let root = world.0.process_at_rank(0);
            mine.clear();
            if self.rank == 0 {
                assert_eq!(parts.len(), self.size, "a part for each rank");
                let mut lens: Vec<u64> = parts.iter().map(|p| p.len() as u64).collect();
                root.broadcast_into(&mut lens[..]);
                mine.extend_from_slice(parts[0]);
                for (r, part) in parts.iter().enumerate().skip(1) {
                    let to = world.0.process_at_rank(r as mpi::Rank);
                    for block in part.chunks(GATHER_BLOCK) {
                        to.send_with_tag(block, SCATTER_TAG);
                    }
                }
            } else {
                let mut lens = vec![0u64; self.size];
                root.broadcast_into(&mut lens[..]);
                mine.resize(lens[self.rank] as usize, 0.0);
                for block in mine.chunks_mut(GATHER_BLOCK) {
                    root.receive_into_with_tag(block, SCATTER_TAG);
                }
            }
        }

        fn shift_up(&self, to_next: &[f64], from_prev: &mut Vec<f64>) {
            self.shift(to_next, self.above(), self.below(), from_prev);
        }

        fn shift_down(&self, to_prev: &[f64], from_next: &mut Vec<f64>) {
            self.shift(to_prev, self.below(), self.above(), from_next);
        }
    }
}
