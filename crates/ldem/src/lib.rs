//! ldem: the Lattice Discrete Element Method of the seed paper — a lattice of Nayfeh–Hefzy cubic
//! modules of bars with a bilinear damage law, Weibull random fracture energy, explicit central
//! differences — with virtual acoustic-emission sensors and the run folder of docs/files.md.
//!
//! Data flow: [`deck::Deck`] (parsed, range-checked) → [`model::Model`] (immutable) →
//! [`solver::State`] stepped by [`solver::Solver`] → [`run`] writes the run folder.
//!
//! The modules are layers, each importing only those listed before it:
//! [`error`] → [`deck`] → [`geometry`] → [`material`] → [`loading`] → [`model`] →
//! [`parallel`] → [`solver`] → [`run`] → [`bench`]; `sys` (the calls into the operating
//! system) stands below them all. Unsafe code is denied but in `sys`, the solver's views
//! (`solver/view.rs`) and its SIMD kernels (`solver/simd/`).

#![deny(unsafe_code)]

pub mod bench;
pub mod deck;
pub mod error;
pub mod geometry;
pub mod loading;
pub mod material;
pub mod model;
pub mod parallel;
pub mod run;
pub mod solver;
#[allow(unsafe_code)]
mod sys;

pub use deck::Deck;
pub use error::{ModelError, RunError};
pub use ldem_format as format;
pub use ldem_format::Summary;
pub use model::Model;
pub use run::options::{Progress, RunOptions};
pub use run::time_loop::run;
pub use solver::{Solver, State};
