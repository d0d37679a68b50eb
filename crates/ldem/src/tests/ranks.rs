//! A run over several ranks gives bitwise the run folder of one process (issue 15; the ranks
//! are threads of this process, [`LocalRanks`], standing in for MPI processes: the same
//! collectives in the same order). Tolerance: none — every file byte for byte, but for the
//! wall times, throughput, threads and processes of `summary.json`.

use super::local_ranks::LocalRanks;
use crate::model::Model;
use crate::parallel::ranks::Transport;
use crate::run::options::{Progress, RunOptions};
use crate::run::output::Snapshots;
use crate::run::time_loop::run;
use crate::solver::{Solver, State};
use ldem_format::files::{checkpoint_piece_path, CHECKPOINT_FILE};
use ldem_format::Summary;
use ldem_scratch::{assert_same_run_folders, Scratch};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

const TINY_DISK: &str = include_str!("../../tests/decks/tiny_disk.toml");
const PRISM: &str = include_str!("../../tests/decks/prism_on_boundary.toml");
const FORCE_PLATENS: &str = include_str!("../../tests/decks/plate_force_platens.toml");

/// Runs `model` into `out` on `ranks` ranks (one thread each; two threads on one rank).
fn run_on(model: &Model, out: &Path, ranks: usize, resume: bool) -> Summary {
    run_interrupted(model, out, ranks, resume, false)
}

/// The same, interrupted at rank 0's first progress report (after half a second) when `stop`.
fn run_interrupted(model: &Model, out: &Path, ranks: usize, resume: bool, stop: bool) -> Summary {
    run_with(model, out, [ranks, 1], resume, stop)
}

/// The same on `ranks` ranks of `threads` threads each (`[1, _]`: one process of two threads).
fn run_with(
    model: &Model,
    out: &Path,
    [ranks, threads]: [usize; 2],
    resume: bool,
    stop: bool,
) -> Summary {
    let flag = Arc::new(AtomicBool::new(false));
    let set = flag.clone();
    let mut progress = move |_: &Progress| set.store(stop, Ordering::Relaxed);
    if ranks == 1 {
        let opts = RunOptions {
            threads: 2,
            resume,
            interrupt: Some(flag),
            ..Default::default()
        };
        return run(model, out, &opts, &mut progress).expect("run");
    }
    let mut progress = Some(progress);
    let group = LocalRanks::group(ranks);
    // each rank keeps its own bars, as `ldem run` under mpirun does
    let models: Vec<Model> = (0..ranks)
        .map(|r| {
            let mut m = model.clone();
            crate::parallel::held::hold_bars_of_rank(&mut m, r, ranks);
            m
        })
        .collect();
    std::thread::scope(|s| {
        let runs: Vec<_> = group
            .into_iter()
            .zip(&models)
            .map(|(r, model)| {
                let mut progress = progress.take();
                let flag = flag.clone();
                s.spawn(move || {
                    let opts = RunOptions {
                        threads,
                        resume,
                        interrupt: Some(flag),
                        ranks: Some(Arc::new(r) as Arc<dyn Transport>),
                        folder_locked: false,
                    };
                    let mut report = |p: &Progress| {
                        if let Some(f) = progress.as_mut() {
                            f(p)
                        }
                    };
                    run(model, out, &opts, &mut report).expect("run")
                })
            })
            .collect();
        let mut summaries: Vec<Summary> = runs.into_iter().map(|h| h.join().unwrap()).collect();
        summaries.swap_remove(0)
    })
}

fn tiny_disk() -> Model {
    super::model(TINY_DISK)
}

/// Runs `model` on one process and on each of `ranks`, asserts that every run folder is the
/// one-process folder, and returns the one-process summary and each run's.
fn on_one_and_on(model: &Model, name: &str, ranks: &[usize]) -> (Summary, Vec<Summary>) {
    let one = Scratch::new(&format!("{name}-1"));
    let s = run_on(model, one.path(), 1, false);
    let others = ranks
        .iter()
        .map(|&n| {
            let dir = Scratch::new(&format!("{name}-{n}"));
            let sn = run_on(model, dir.path(), n, false);
            assert_same_run_folders(one.path(), dir.path());
            sn
        })
        .collect();
    (s, others)
}

/// The first node of rank 1 of 2.
fn first_node_of_rank_1_of_2(model: &Model) -> usize {
    let rank1 = LocalRanks::group(2).swap_remove(1);
    Solver::on_ranks(model, &[], Some(Arc::new(rank1)))
        .owned_nodes()
        .start
}

#[test]
fn the_tiny_disk_splits_into_enough_chunks_for_three_ranks() {
    let m = tiny_disk();
    let chunks = Solver::new(&m).chunks();
    assert!(
        chunks >= 4,
        "{chunks} chunks: the tests below would not split the sweep"
    );
}

/// The arrays of the constants of the bars a model holds: `E·A`, `ℓ0`, `1/ℓ0`, `ε_p`, `ε_r`.
fn bar_constants(m: &Model) -> Vec<&Vec<f64>> {
    vec![&m.ea, &m.l0, &m.inv_l0, &m.critical_strain, &m.limit_strain]
}

/// Each rank keeps the bars of its own chunks only (`crate::parallel::held`), and every test of this file
/// runs its ranks so: their bars tile the model's in order, each array of the bars holds the
/// whole model's values of those bars bitwise (and no room for the others'), and a rank holds
/// 1/N of the bars within one chunk's imbalance (the chunks have about equal bars).
#[test]
fn each_rank_holds_the_bars_of_its_own_chunks_only() {
    let m = tiny_disk();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let widest = (m.cut.chunks.iter()).map(|c| c.b1 - c.b0).max().unwrap();
    for n in [2, 3, 4] {
        let mut next = 0;
        for (r, t) in LocalRanks::group(n).into_iter().enumerate() {
            let mut mr = m.clone();
            crate::parallel::held::hold_bars_of_rank(&mut mr, r, n);
            let held = mr.held_bars();
            let solver = Solver::on_ranks(&mr, &[], Some(Arc::new(t)));
            assert_eq!(held, solver.owned_bars(), "rank {r} of {n}");
            assert_eq!(held.start, next, "rank {r} of {n}");
            next = held.end;
            let share = m.bars() as f64 / n as f64;
            assert!(
                (held.len() as f64 - share).abs() <= widest as f64,
                "rank {r} of {n} holds {} bars, 1/{n} of them is {share}",
                held.len()
            );
            assert_eq!(mr.bar_nodes, m.bar_nodes[held.clone()]);
            assert_eq!(mr.lattice.bar_type, m.lattice.bar_type[held.clone()]);
            for (mine, all) in bar_constants(&mr).into_iter().zip(bar_constants(&m)) {
                assert_eq!(bits(mine), bits(&all[held.clone()]), "rank {r} of {n}");
                assert_eq!(mine.capacity(), held.len(), "room for bars not held");
            }
            let state = State::new(&mr);
            assert_eq!(state.max_strain.len(), held.len());
            // what model.json says of all the bars is what the whole model says
            assert_eq!(
                crate::model::derived::derived_model(&mr),
                crate::model::derived::derived_model(&m)
            );
        }
        assert_eq!(next, m.bars(), "{n} ranks");
    }
}

/// What `ldem run` under mpirun builds on each rank (`crate::parallel::held::build_for_rank`: process 0
/// builds the whole model and sends the others their bars' constants and the time step; they
/// build it without them) is the whole model as that rank keeps it, bitwise: every array of the
/// nodes and of its bars, the cut, the time step and the steps, with random `E` too.
#[test]
fn each_rank_builds_the_model_it_keeps_with_process_0s_constants() {
    let sets = ["material.young_modulus_cv=0.2".to_string()];
    let deck = crate::deck::Deck::parse(TINY_DISK, &sets).unwrap();
    let whole = Model::build(&deck).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let flat = |v: &[[f64; 3]]| bits(v.as_flattened());
    for n in [2, 3] {
        let built: Vec<Model> = std::thread::scope(|s| {
            let runs: Vec<_> = (LocalRanks::group(n).into_iter())
                .map(|r| {
                    let deck = &deck;
                    s.spawn(move || crate::parallel::held::build_for_rank(deck, &r).unwrap())
                })
                .collect();
            runs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (r, m) in built.iter().enumerate() {
            let mut kept = whole.clone();
            crate::parallel::held::hold_bars_of_rank(&mut kept, r, n);
            assert!(
                kept.held_bars().len() < whole.bars(),
                "rank {r} of {n} keeps a part"
            );
            assert_eq!(m.held_bars(), kept.held_bars(), "rank {r} of {n}");
            assert_eq!(m.bar_nodes, kept.bar_nodes);
            assert_eq!(m.lattice.bar_type, kept.lattice.bar_type);
            assert_eq!(m.lattice.area_quarters, kept.lattice.area_quarters);
            let (mut mine, mut theirs) = (bar_constants(m), bar_constants(&kept));
            mine.extend([&m.young_modulus, &m.mass]);
            theirs.extend([&kept.young_modulus, &kept.mass]);
            for (a, b) in mine.into_iter().zip(theirs) {
                assert!(!a.is_empty());
                assert_eq!(bits(a), bits(b), "rank {r} of {n}");
            }
            assert_eq!(flat(&m.x0), flat(&kept.x0));
            assert_eq!(m.cut.chunks, kept.cut.chunks);
            assert_eq!(m.cut.halo_nodes, kept.cut.halo_nodes);
            let steps = |m: &Model| (m.time_step.to_bits(), m.stable_time_step.to_bits(), m.steps);
            assert_eq!(steps(m), steps(&whole), "rank {r} of {n}");
        }
    }
}

/// The runs of ranks that each build their own model as `ldem run` under mpirun does (rank 0
/// whole, the others without the bars' constants, which rank 0 sends) write the run folder of
/// one process, here with random `E` (whose snapshot field the ranks send too).
#[test]
fn ranks_that_build_their_own_models_write_the_run_folder_of_one_process() {
    let sets = ["material.young_modulus_cv=0.2".to_string()];
    let deck = crate::deck::Deck::parse(TINY_DISK, &sets).unwrap();
    let one = Scratch::new("built-1");
    run_on(&Model::build(&deck).unwrap(), one.path(), 1, false);
    for n in [2, 3] {
        let dir = Scratch::new(&format!("built-{n}"));
        std::thread::scope(|s| {
            for r in LocalRanks::group(n) {
                let (deck, out) = (&deck, dir.path());
                s.spawn(move || {
                    let m = crate::parallel::held::build_for_rank(deck, &r).unwrap();
                    let opts = RunOptions {
                        threads: 1,
                        ranks: Some(Arc::new(r) as Arc<dyn Transport>),
                        ..Default::default()
                    };
                    run(&m, out, &opts, &mut |_: &Progress| {}).expect("run");
                });
            }
        });
        assert_same_run_folders(one.path(), dir.path());
    }
}

#[test]
fn two_three_and_four_ranks_write_the_run_folder_of_one_process() {
    let (s, others) = on_one_and_on(&tiny_disk(), "disk", &[2, 3, 4]);
    assert!(
        s.bars_broken > 0 && s.bars_damaged > 0,
        "the test needs damage and ruptures"
    );
    assert!(s.completed);
    let processes: Vec<usize> = others.iter().map(|o| o.processes).collect();
    assert_eq!(processes, [2, 3, 4]);
}

/// Ranks with threads of their own (one process per machine, its cores sharing its chunks):
/// the chunks a rank owns are cut among its threads as on one process, and the folder is
/// still that of one process.
#[test]
fn two_ranks_of_two_threads_each_write_the_run_folder_of_one_process() {
    let m = tiny_disk();
    let one = Scratch::new("one-process");
    run_on(&m, one.path(), 1, false);
    let hybrid = Scratch::new("two-by-two");
    let s = run_with(&m, hybrid.path(), [2, 2], false, false);
    assert!(s.completed && s.processes == 2 && s.threads == 2);
    assert_same_run_folders(one.path(), hybrid.path());
}

/// A checkpoint before every step (`checkpoint_every` is in wall-clock seconds, and no step
/// takes less than a nanosecond), and snapshots before some of them: at those steps each rank
/// writes its piece of the checkpoint and then sends rank 0 its parts of the snapshot, in the
/// order rank 0 takes them (checked: with the other ranks sending the snapshot first, the run
/// hangs).
#[test]
fn checkpoints_at_the_steps_of_snapshots_give_the_run_folder_of_one_process() {
    let sets = ["output.checkpoint_every=1e-9", "solver.duration=5e-6"].map(String::from);
    let m = Model::build(&crate::deck::Deck::parse(TINY_DISK, &sets).unwrap()).unwrap();
    let one = Scratch::new("every-step-1");
    run_on(&m, one.path(), 1, false);
    let two = Scratch::new("every-step-2");
    let s = run_on(&m, two.path(), 2, false);
    assert!(s.completed && s.processes == 2);
    assert_same_run_folders(one.path(), two.path());
}

/// Rank 0 writes a snapshot from the others' parts, never from its own copy of their state:
/// with every largest strain and bar state of rank 1's bars and the positions of its nodes
/// (but the halo of rank 0's bars) spoilt in rank 0's copy, the snapshot of two ranks after
/// 300 steps is the one-process file byte for byte.
#[test]
fn rank_0_writes_a_snapshot_without_the_others_state() {
    let m = tiny_disk();
    let steps = 300;
    let step = |solver: &mut Solver, state: &mut State| {
        let mut events = Vec::new();
        for _ in 0..steps {
            solver.step(state, false, &mut events);
        }
    };
    let one = Scratch::new("snapshot-1");
    let mut solver = Solver::new(&m);
    let mut state = State::new(&m);
    step(&mut solver, &mut state);
    let mut snapshots = Snapshots::create(one.path()).unwrap();
    snapshots.write(&m, &state, &mut solver).unwrap();
    let two = Scratch::new("snapshot-2");
    std::thread::scope(|s| {
        for r in LocalRanks::group(2) {
            let (m, dir) = (&m, two.path());
            s.spawn(move || {
                let rank = r.rank();
                let mut solver = Solver::on_ranks(m, &[], Some(Arc::new(r)));
                let mut state = State::new(m);
                step(&mut solver, &mut state);
                if rank == 1 {
                    return Snapshots::send_parts(&mut solver, &state);
                }
                // rank 1's bars, and its nodes but those that rank 0's bars end on (the halo,
                // whose positions rank 0 receives every step)
                let b1 = solver.owned_bars().end..m.bars();
                let halo_end = m.bar_nodes[..b1.start].iter().map(|b| b[1] + 1).max();
                let n1 = halo_end.unwrap() as usize..m.nodes();
                assert!(n1.len() > m.nodes() / 4, "most of rank 1's nodes spoilt");
                state.x[n1.clone()].fill([f64::NAN; 3]);
                state.max_strain[b1.clone()].fill(f64::NAN);
                state.bar_state[b1.clone()].fill(7);
                let mut snapshots = Snapshots::create(dir).unwrap();
                snapshots.write(m, &state, &mut solver).unwrap();
            });
        }
    });
    let file = Path::new("snapshots/snapshot_0000.vtu");
    let read = |dir: &Path| std::fs::read(dir.join(file)).unwrap();
    assert!(read(one.path()) == read(two.path()), "the snapshots differ");
}

/// The prism of decks/prism_on_boundary.toml, checked to have rank 1 of 2 start on the plane
/// of its sensor and of its gauge's first node set.
fn prism_on_a_boundary() -> Model {
    let m = super::model(PRISM);
    let first = first_node_of_rank_1_of_2(&m);
    let plane = m.x0[first][0];
    let sensor = m.x0[m.sensors[0].node as usize];
    assert!(first > 0, "rank 1 owns nodes");
    assert!(
        (plane - 0.128).abs() < 1e-9 && (sensor[0] - plane).abs() < 1e-9,
        "rank 1 starts at x = {plane} m, the sensor is at x = {} m: mend the deck",
        sensor[0]
    );
    m
}

#[test]
fn platen_gauge_and_sensor_on_a_subdomain_boundary_read_as_on_one_process() {
    let m = prism_on_a_boundary();
    assert!(
        Solver::new(&m).chunks() >= 3,
        "the prism splits into chunks"
    );
    let (s, _) = on_one_and_on(&m, "prism", &[2, 3]);
    let top = &s.channels["top"];
    assert!(top.peak_force_n > 0.0, "the platen pressed the prism");
}

/// Force-controlled platens, which every rank moves on with the nodes they hold after the
/// contact of a step (`solver::settle`, from the exchanged shared nodes): the plate of
/// tests/platens.rs held at 3 MPa for its first 2 ms (its weakest bars break), on 2 and 3
/// ranks as on one process.
#[test]
fn force_platens_settle_on_every_rank_as_on_one_process() {
    let deck =
        crate::deck::Deck::parse(FORCE_PLATENS, &["solver.duration=2e-3".into()]).expect("deck");
    let m = Model::build(&deck).expect("model");
    assert!(
        Solver::new(&m).chunks() >= 3,
        "the plate splits into chunks"
    );
    let (s, _) = on_one_and_on(&m, "force-platens", &[2, 3]);
    assert!(
        s.bars_broken > 0,
        "the test needs ruptures under the platens"
    );
    assert!(
        s.channels["pxm"].peak_force_n > 2000.0,
        "the platens pressed"
    );
}

/// A seated platen across every rank: the prism's top platen on a spherical seat 28 mm off
/// the middle, whose tilt every rank settles alike after the contact (`solver::settle`), on 2
/// and 3 ranks as on one process.
#[test]
fn a_seat_across_ranks_tilts_as_on_one_process() {
    let text = PRISM
        .replace("point = [0.0, 0.006, 0.0]", "point = [0.1, 0.006, 0.0]")
        .replace("name = \"top\"\n", "name = \"top\"\nrotation = \"free\"\n");
    let m = super::model(&text);
    assert!(m.platens[0].seat.is_some(), "the deck has its seat");
    let (mut solver, mut state) = (Solver::new(&m), State::new(&m));
    while state.time < 4e-5 {
        solver.step(&mut state, false, &mut Vec::new());
    }
    let tilt = state.platen_tilt[0][0];
    assert!(tilt.abs() > 1e-4, "the seat tilts ({tilt} rad)");
    let (s, _) = on_one_and_on(&m, "seat", &[2, 3]);
    assert!(s.channels["top"].peak_force_n > 0.0, "the platen pressed");
}

#[test]
fn a_run_on_two_ranks_resumed_on_three_after_an_interrupt_equals_one_that_never_stopped() {
    let m = tiny_disk();
    let one = Scratch::new("whole");
    run_on(&m, one.path(), 1, false);
    let cut = Scratch::new("cut");
    let s = run_interrupted(&m, cut.path(), 2, false, true);
    assert_eq!(s.stopped_by, "interrupt");
    assert!(
        s.steps > 0 && s.steps < m.steps,
        "stopped halfway: {} steps",
        s.steps
    );
    // each rank wrote its piece of the state: rank 0 into checkpoint.bin, rank 1 beside it,
    // in the slot of the first checkpoint
    let piece = checkpoint_piece_path(cut.path(), 1, 1);
    assert!(cut.path().join(CHECKPOINT_FILE).is_file() && piece.is_file());
    // a missing piece is named, and nothing is run
    let aside = cut.path().join("aside.bin");
    std::fs::rename(&piece, &aside).unwrap();
    let opts = RunOptions {
        threads: 1,
        resume: true,
        ..Default::default()
    };
    let err = run(&m, cut.path(), &opts, &mut |_: &Progress| {}).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("checkpoint.rank-1.1.bin")
            && msg.contains("a piece of the checkpoint is missing"),
        "{msg}"
    );
    std::fs::rename(&aside, &piece).unwrap();
    // a piece with one bit flipped in its state is refused, naming it and its process
    let whole = std::fs::read(&piece).unwrap();
    let mut flipped = whole.clone();
    flipped[whole.len() / 2] ^= 0x04;
    std::fs::write(&piece, &flipped).unwrap();
    let msg = run(&m, cut.path(), &opts, &mut |_: &Progress| {})
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("checkpoint.rank-1.1.bin")
            && msg.contains("damaged")
            && msg.contains("process 1's piece"),
        "{msg}"
    );
    std::fs::write(&piece, &whole).unwrap();
    // the piece of a next checkpoint that never got its checkpoint.bin (the run killed while
    // writing it) lies in the other slot, and the last whole checkpoint is the one resumed
    std::fs::write(checkpoint_piece_path(cut.path(), 1, 0), b"half written").unwrap();
    // the pieces tile the nodes and bars: they resume on another number of ranks too, and a
    // finished run removes them all
    let r = run_on(&m, cut.path(), 3, true);
    assert!(r.completed);
    assert_same_run_folders(one.path(), cut.path());
}

#[test]
fn nodes_that_slide_under_a_strip_across_a_rank_boundary_join_its_contact_as_on_one_process() {
    let m = super::model(include_str!("../../tests/decks/long_slide.toml"));
    let x = m.x0[first_node_of_rank_1_of_2(&m)][0];
    // the nodes that pass under the strip (2.524–2.536 m) start 0–66 mm before it
    assert!(
        (2.464..2.536).contains(&x),
        "rank 1 starts at x = {x} m, not among the nodes that slide under the strip"
    );
    let (s, _) = on_one_and_on(&m, "slide", &[2, 3]);
    assert!(
        s.completed && s.contact_nodes_added["strip"] > 0,
        "the strip took on nodes"
    );
}

/// The error of each of `ranks` ranks (one thread each) running `model` into `dir` (empty for
/// a rank whose run succeeded).
fn errors_on(model: &Model, dir: &Path, ranks: usize) -> Vec<String> {
    std::thread::scope(|s| {
        let runs: Vec<_> = LocalRanks::group(ranks)
            .into_iter()
            .map(|r| {
                s.spawn(move || {
                    let opts = RunOptions {
                        threads: 1,
                        ranks: Some(Arc::new(r) as Arc<dyn Transport>),
                        ..Default::default()
                    };
                    let run = run(model, dir, &opts, &mut |_: &Progress| {});
                    run.err().map(|e| e.to_string()).unwrap_or_default()
                })
            })
            .collect();
        runs.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// More ranks than the sweep has chunks: every rank refuses, naming the limit and how far
/// `solver.sweep_chunks` can cut (193 893 bars, at most one chunk per 4 096: 48 chunks), before
/// it writes a file. The tiny tension prism (1 chunk, 1 000-odd bars) cannot be
/// cut finer, which its refusal says instead.
#[test]
fn more_ranks_than_chunks_are_refused_before_a_file_is_written() {
    let scratch = Scratch::new("too-many");
    let dir = scratch.path().join("run");
    let disk = tiny_disk();
    assert_eq!(disk.bars().div_ceil(4096), 48, "the disk's bars");
    for e in errors_on(&disk, &dir, 9) {
        assert!(
            e.contains("mpirun -n") && e.contains("use at most 8") && e.contains("up to 48 chunks"),
            "{e}"
        );
    }
    assert!(!dir.exists(), "nothing written");
    let prism = super::model(include_str!("../../tests/decks/tiny_tension.toml"));
    assert!(prism.bars() <= 4096, "a prism of one chunk at the least");
    for e in errors_on(&prism, &dir, 2) {
        assert!(
            e.contains("use at most 1") && e.contains("cannot be cut finer"),
            "{e}"
        );
    }
    assert!(!dir.exists(), "nothing written");
}

/// A rank that cannot write its piece of a checkpoint (here a folder stands where rank 1 of 3
/// puts its piece) stops every rank, none waiting for the others: rank 1 with its own error,
/// the others naming process 1, its file and the cause; no `checkpoint.bin` is written.
#[test]
fn a_piece_that_cannot_be_written_stops_every_rank_naming_it() {
    let deck = crate::deck::Deck::parse(TINY_DISK, &["output.checkpoint_every=1e-6".to_string()]);
    let m = Model::build(&deck.unwrap()).unwrap();
    let scratch = Scratch::new("no-piece");
    let blocker = checkpoint_piece_path(scratch.path(), 1, 1);
    std::fs::create_dir_all(blocker.join("keep")).unwrap();
    let errors = errors_on(&m, scratch.path(), 3);
    for (rank, e) in errors.iter().enumerate() {
        let named = e.contains("checkpoint.rank-1.1.bin");
        let told = e.contains("process 1 of 3 could not write its piece of checkpoint 1")
            && e.contains("os error");
        assert!(named && (rank == 1 || told), "rank {rank}: {e}");
    }
    assert!(!scratch.path().join(CHECKPOINT_FILE).exists());
    assert!(
        blocker.join("keep").is_dir(),
        "the folder in the way is left alone"
    );
}

/// `solver.sweep_chunks` cuts the sweep finer, for more processes than the automatic cut's
/// chunks; the results are then those of one process with the same deck.
#[test]
fn a_finer_cut_runs_on_as_many_ranks_as_it_has_chunks() {
    let auto = Solver::new(&tiny_disk()).chunks();
    let deck =
        crate::deck::Deck::parse(TINY_DISK, &["solver.sweep_chunks=16".to_string()]).unwrap();
    let m = Model::build(&deck).unwrap();
    assert_eq!((auto, Solver::new(&m).chunks()), (8, 16));
    let zero = crate::deck::Deck::parse(TINY_DISK, &["solver.sweep_chunks=0".to_string()]);
    let refused = zero.map(|d| Model::build(&d).map(|_| ()));
    assert!(
        matches!(&refused, Err(e) | Ok(Err(e)) if e.to_string().contains("solver.sweep_chunks")),
        "{refused:?}"
    );
    on_one_and_on(&m, "fine", &[16]);
}

/// The health checks of a history row look at every node without gathering them: each rank
/// scans its own and rank 0 merges the scans (`Solver::scan_nodes`). A rim node of the tiny
/// disk's last rank, pulled out by a nodal load far beyond its bars' strength, runs away; the
/// run stops at the same step with the same instability, node and message on 2 and 3 ranks as
/// on one process.
#[test]
fn a_node_of_the_last_rank_that_runs_away_stops_the_run_as_on_one_process() {
    let pull = "load=[{ name = \"pull\", nodes = { box = [[0.0795, 0.0395, -0.001], \
                [0.081, 0.0405, 0.001]] }, force = [2000.0, 0.0, 0.0] }]";
    let deck = crate::deck::Deck::parse(TINY_DISK, &[pull.to_string()]).unwrap();
    let m = Model::build(&deck).unwrap();
    let (s, others) = on_one_and_on(&m, "runaway", &[2, 3]);
    let i = s.instability.expect("the pulled node runs away");
    assert_eq!(i.kind, "runaway", "{i:?}");
    let last = LocalRanks::group(3).pop().unwrap();
    let owned = Solver::on_ranks(&m, &[], Some(Arc::new(last))).owned_nodes();
    assert!(
        owned.contains(&i.node.unwrap()),
        "node {:?} is not the last rank's ({owned:?}): the test would not cross ranks",
        i.node
    );
    for o in others {
        assert_eq!(o.instability.as_ref(), Some(&i));
    }
}
