//! What a process of a run over several builds and keeps of the model: the arrays of the bars
//! of its own chunks of the sweep ([`crate::parallel::ranks::owned_chunks`]), the other bars' given up
//! (docs/performance.md, "Several processes"). No equation of the paper. Process 0 builds the
//! whole model as one process does and sends each process the constants of its bars and the
//! time step; the others build the model without them (no random field drawn, no stable-step
//! estimate), so that only process 0's peak of memory is the whole model's, and every number
//! is bitwise that of one process. The nodes (but for the lattice's ideal positions, which
//! only the build reads), the cut of the sweep (`crate::model::cut`) and everything else of the
//! model stay whole; what rank 0 writes of the others' bars (their
//! events' rows, the bar arrays of a snapshot) comes from their owners.

use crate::deck::Deck;
use crate::error::ModelError;
use crate::model::{BarArrayOp, Model};
use crate::parallel::ranks::{owned_chunks, Transport};
use std::ops::Range;

/// The model of `deck` as rank `ranks.rank()` of a run over `ranks.size()` keeps it: rank 0
/// builds it whole ([`Model::build`]), gives every rank the time step and the constants of
/// its bars, and keeps its own; the others build it without the bars' constants
/// ([`Model::build_without_bar_constants`]) and keep the bars of their chunks with the
/// constants received. A sweep that cannot be spread over that many ranks is refused on every
/// rank, before anything is sent (`crate::model::cut::SweepCut::check_ranks`). A build that fails
/// on rank 0 (a time step above the stable one) leaves the others waiting for its time step:
/// `ldem run` says why and stops them all (`MPI_Abort`).
pub fn build_for_rank(deck: &Deck, ranks: &dyn Transport) -> Result<Model, ModelError> {
    let (rank, size) = (ranks.rank(), ranks.size());
    if size < 2 {
        return Model::build(deck);
    }
    let mut model = if rank == 0 {
        Model::build(deck)?
    } else {
        Model::build_without_bar_constants(deck)?
    };
    model.cut.check_ranks(size)?;
    let chunks = model.cut.chunks.len();
    share_time_step(&mut model, ranks);
    let parts: Vec<Range<usize>> = (0..size)
        .map(|r| model.cut.bars_of(owned_chunks(r, size, chunks)))
        .collect();
    if rank == 0 {
        keep_all_bars(&mut model);
        // (rank 0's own part comes back too, and is dropped: it keeps its own arrays)
        let mut own = Vec::new();
        for array in constants(&mut model) {
            let of_ranks: Vec<&[f64]> = parts.iter().map(|p| &array[p.clone()]).collect();
            ranks.scatter(&of_ranks, &mut own);
            own = Vec::new();
        }
        hold_bars(&mut model, parts[0].clone());
    } else {
        hold_bars(&mut model, parts[rank].clone());
        for array in constants(&mut model) {
            ranks.scatter(&[], array);
        }
        // the same division as the build's, so the same bits: not sent
        model.inv_l0 = crate::model::inverse_lengths(&model.l0);
    }
    crate::sys::give_back_freed_memory();
    Ok(model)
}

/// Rank 0's time step, stable step, Gershgorin bound, steps and power iterations on every rank.
fn share_time_step(model: &mut Model, ranks: &dyn Transport) {
    let mut words = [
        model.time_step.to_bits(),
        model.stable_time_step.to_bits(),
        model.gershgorin_time_step.to_bits(),
        model.steps,
        model.power_iterations as u64,
    ];
    ranks.broadcast(&mut words);
    model.time_step = f64::from_bits(words[0]);
    model.stable_time_step = f64::from_bits(words[1]);
    model.gershgorin_time_step = f64::from_bits(words[2]);
    model.steps = words[3];
    model.power_iterations = words[4] as usize;
}

/// The model's arrays of the bars' constants that process 0 sends, in the order it sends them
/// (Young's modulus only when it is random; else an array that stays empty; `1/ℓ0` is not
/// sent, but computed from `ℓ0`).
fn constants(model: &mut Model) -> Vec<&mut Vec<f64>> {
    let random_e = model.deck.material.young_modulus_cv > 0.0;
    let mut all = vec![
        &mut model.ea,
        &mut model.l0,
        &mut model.critical_strain,
        &mut model.limit_strain,
    ];
    if random_e {
        all.push(&mut model.young_modulus);
    }
    all
}

/// Keeps what `model.json` says of all the bars, before the model gives some up.
fn keep_all_bars(model: &mut Model) {
    if model.all_bars.is_none() {
        model.all_bars = Some(crate::model::derived::all_bars(model));
    }
}

/// Keeps the arrays of the bars of rank `rank`'s chunks of a run over `size` ranks, of a model
/// built whole (what [`build_for_rank`] gives that rank; the tests run their ranks' models so).
/// A run that cannot be spread so (more ranks than chunks) keeps every bar, and is refused when
/// its solver is made (`Solver::check_ranks`); one rank keeps every bar.
#[cfg(test)]
pub fn hold_bars_of_rank(model: &mut Model, rank: usize, size: usize) {
    let chunks = model.cut.chunks.len();
    if size < 2 || size > chunks || rank >= size {
        return;
    }
    let bars = model.cut.bars_of(owned_chunks(rank, size, chunks));
    keep_all_bars(model);
    hold_bars(model, bars);
    crate::sys::give_back_freed_memory();
}

/// Keeps the arrays of the bars `bars` (of whole chunks, among those held; an array left
/// empty stays so), and frees the others'.
fn hold_bars(model: &mut Model, bars: Range<usize>) {
    if model.held_bars() == bars {
        return;
    }
    struct Keep(Range<usize>);
    impl BarArrayOp for Keep {
        fn apply<T: Copy>(&mut self, v: &mut Vec<T>) {
            if !v.is_empty() {
                *v = v[self.0.clone()].to_vec();
            }
        }
    }
    let local = model.local_bars(bars.clone());
    model.each_bar_array(&mut Keep(local));
    model.first_held_bar = bars.start;
    // the ideal positions are read by the build alone (the specimen's size is kept)
    model.lattice.positions = Vec::new();
}
