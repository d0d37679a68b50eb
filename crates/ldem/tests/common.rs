//! Helpers shared by the physics tests: decks from TOML text and small measurements.
#![allow(dead_code)]

use ldem::solver::{BarEvent, Solver, State};
use ldem::{Deck, Model};

/// Builds the model of a deck given as TOML text.
pub fn model(toml: &str) -> Model {
    let deck = Deck::parse(toml, &[]).expect("test deck parses");
    Model::build(&deck).expect("test model builds")
}

/// Mean of one displacement component over the nodes whose ideal coordinate `axis` is `value`
/// (within 1e-9 m), among corner and centre nodes alike.
pub fn layer_mean_displacement(
    model: &Model,
    state: &State,
    axis: usize,
    value: f64,
    component: usize,
) -> f64 {
    let mut s = 0.0;
    let mut n = 0;
    for (i, p) in model.lattice.positions.iter().enumerate() {
        if (p[axis] - value).abs() < 1e-9 {
            s += state.displacement(model, i)[component];
            n += 1;
        }
    }
    assert!(n > 0, "no node at {axis} = {value}");
    s / n as f64
}

/// Runs `steps` steps, measuring energies every `every` steps; returns the events.
pub fn run_steps(solver: &mut Solver, state: &mut State, steps: usize) -> Vec<BarEvent> {
    let mut events = Vec::new();
    for _ in 0..steps {
        solver.step(state, false, &mut events);
    }
    events
}
