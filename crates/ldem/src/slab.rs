//! What a process of a run over several keeps of the model: the arrays of the bars of its own
//! chunks of the sweep ([`crate::ranks::owned_chunks`]), the other bars' given up after the
//! build (docs/performance.md, "Several processes"). No equation of the paper. The nodes, the
//! cut of the sweep ([`crate::cut`]) and everything else of the model stay whole; what rank 0
//! writes of the others' bars (their events' rows, the bar arrays of a snapshot) comes from
//! their owners.

use crate::model::Model;
use crate::ranks::owned_chunks;
use std::ops::Range;

/// Keeps the arrays of the bars of rank `rank`'s chunks of a run over `size` ranks. A run
/// that cannot be spread so (more ranks than chunks) keeps every bar, and is refused when its
/// solver is made (`Solver::check_ranks`); one rank keeps every bar.
pub fn hold_bars_of_rank(model: &mut Model, rank: usize, size: usize) {
    let chunks = model.cut.chunks.len();
    if size < 2 || size > chunks || rank >= size {
        return;
    }
    let bars = model.cut.bars_of(owned_chunks(rank, size, chunks));
    hold_bars(model, bars);
}

/// Keeps the arrays of the bars `bars` (of whole chunks, among those held), and frees the
/// others'. What `model.json` says of all the bars is kept first.
pub fn hold_bars(model: &mut Model, bars: Range<usize>) {
    if model.held_bars() == bars {
        return;
    }
    if model.all_bars_json.is_none() {
        model.all_bars_json = Some(crate::derived::all_bars_json(model));
    }
    let local = model.local_bars(bars.clone());
    fn keep<T: Copy>(v: &mut Vec<T>, local: &Range<usize>) {
        if !v.is_empty() {
            *v = v[local.clone()].to_vec();
        }
    }
    keep(&mut model.bar_nodes, &local);
    keep(&mut model.ea, &local);
    keep(&mut model.l0, &local);
    keep(&mut model.inv_l0, &local);
    keep(&mut model.critical_strain, &local);
    keep(&mut model.limit_strain, &local);
    keep(&mut model.young_modulus, &local);
    keep(&mut model.lattice.bar_type, &local);
    keep(&mut model.lattice.area_quarters, &local);
    model.first_held_bar = bars.start;
    crate::model::give_back_freed_memory();
}
