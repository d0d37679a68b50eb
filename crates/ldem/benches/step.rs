//! The solver's step on the bench lattice (`ldem bench`'s deck: random `G_f`, perturbed mesh,
//! stretched to half the mean critical strain and pulled on, so bars get damaged), on two sizes:
//! 40×10×10 modules (about 57 000 bars, in cache) and the notched beam's 168×20×20 (948 128
//! bars). One sample is one step without energies; `measure` adds the energy sums of a history
//! step. Run with `cargo bench -p ldem --bench step`; `cargo test` builds it but runs nothing.

use ldem::bench::{bench_deck, prestrain};
use ldem::Model;
use ldem::{Solver, State};
use std::sync::OnceLock;

fn main() {
    divan::main();
}

fn model(size: usize) -> &'static Model {
    static SMALL: OnceLock<Model> = OnceLock::new();
    static BEAM: OnceLock<Model> = OnceLock::new();
    let (cell, modules) = match size {
        0 => (&SMALL, [40, 10, 10]),
        _ => (&BEAM, [168, 20, 20]),
    };
    cell.get_or_init(|| Model::build(&bench_deck(modules)).expect("bench deck builds"))
}

fn run_steps(bencher: divan::Bencher, size: usize, measure: bool) {
    let m = model(size);
    let mut solver = Solver::new(m);
    let mut state = State::new(m);
    prestrain(m, &mut state);
    let mut events = Vec::with_capacity(1 << 16);
    for _ in 0..3 {
        solver.step(&mut state, false, &mut events);
    }
    bencher
        .counter(divan::counter::ItemsCount::new(m.bars()))
        .bench_local(|| {
            events.clear();
            solver.step(&mut state, measure, &mut events);
        });
}

/// One step on 40×10×10 modules (56 960 bars); items are bar updates.
#[divan::bench(args = [false, true], sample_count = 30)]
fn small(bencher: divan::Bencher, measure: bool) {
    run_steps(bencher, 0, measure);
}

/// One step on the notched beam's 168×20×20 modules (948 128 bars); items are bar updates.
#[divan::bench(args = [false, true], sample_count = 10, sample_size = 1)]
fn beam(bencher: divan::Bencher, measure: bool) {
    run_steps(bencher, 1, measure);
}
