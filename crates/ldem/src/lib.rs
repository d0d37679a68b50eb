//! ldem: the Lattice Discrete Element Method of the seed paper — a lattice of Nayfeh–Hefzy cubic
//! modules of bars with a bilinear damage law, Weibull random fracture energy, explicit central
//! differences — with virtual acoustic-emission sensors and the run folder of docs/files.md.
//!
//! Data flow: [`deck::Deck`] (parsed, range-checked) → [`model::Model`] (immutable) →
//! [`solver::State`] stepped by [`solver::Solver`] → [`run`] writes the run folder.

pub mod bench;
pub mod boundary;
pub mod checkpoint;
pub mod cut;
pub mod deck;
pub mod derived;
pub mod error;
pub mod follow;
pub mod gauge;
pub mod health;
pub mod held;
pub mod lattice;
pub mod material;
pub mod model;
pub mod nodeset;
pub mod observers;
pub mod output;
pub mod platen;
pub mod random;
pub mod ranks;
pub mod run;
pub mod seat;
pub mod snapshot_arrays;
pub mod solver;
mod stability;

pub use deck::Deck;
pub use error::{ModelError, RunError};
pub use model::Model;
