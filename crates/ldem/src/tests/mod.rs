//! The crate's white-box tests: those that reach past the public API into a layer — the random
//! field's generator, the health monitor's node scan, the checkpoint's reader, the ranks that
//! stand in for MPI processes. The tests of behaviour through the API are in `tests/`.

mod checkpoint;
mod health;
mod local_ranks;
mod random_field;
mod ranks;

use crate::deck::Deck;
use crate::model::Model;

/// Builds the model of a deck given as TOML text.
fn model(toml: &str) -> Model {
    let deck = Deck::parse(toml, &[]).expect("test deck parses");
    Model::build(&deck).expect("test model builds")
}
