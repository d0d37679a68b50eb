//! ldem: the Lattice Discrete Element Method of the seed paper — a lattice of Nayfeh–Hefzy cubic
//! modules of bars with a bilinear damage law, Weibull random fracture energy, explicit central
//! differences — with virtual acoustic-emission sensors and the run folder of docs/files.md.
//!
//! Data flow: [`Deck`] (parsed, range-checked) → [`Model`] (immutable) → [`State`] stepped by
//! [`Solver`] → [`run()`] writes the run folder, which [`format`](mod@format) reads back.
//!
//! # The library's API
//! What a program that drives ldem needs is at the crate's root: the deck ([`Deck`], with its
//! `--set` overrides), the ready decks ([`presets`]), the model ([`Model`]), a run
//! ([`run()`], [`RunOptions`], [`Progress`], [`Summary`]), stepping a model by hand
//! ([`Solver`], [`State`]), a study over seeds and parameters ([`Study`], [`run_study`]), the
//! run folder's schema and readers ([`format`](mod@format)) and the errors ([`ModelError`],
//! [`RunError`], [`StudyError`]). A run of the demo cut short, read back from its folder:
//!
//! ```
//! use ldem::{presets, run, Deck, Model, RunOptions};
//!
//! let demo = presets::find("demo").expect("the demo preset");
//! let sets = ["solver.duration=2e-4".to_string(), "output.snapshots=0".to_string()];
//! let deck = Deck::parse(&demo.text, &sets)?;
//! let model = Model::build(&deck)?;
//! let out = std::env::temp_dir().join(format!("ldem-doc-{}", std::process::id()));
//! let summary = run(&model, &out, &RunOptions::default(), &mut |_| {})?;
//! assert_eq!(summary.steps, model.steps);
//! let read = ldem::format::Summary::read(&out)?;
//! assert_eq!(read.steps, summary.steps);
//! assert_eq!(read.format_version, ldem::format::FORMAT_VERSION);
//! let history = ldem::format::read_csv(&out, "history.csv", &[], &["time_s"]);
//! assert!(history.table.expect("history.csv").rows > 0);
//! # std::fs::remove_dir_all(&out).ok();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The layers
//! The modules are layers, each importing only those listed before it:
//! [`error`] → [`deck`] → [`geometry`] → [`material`] → [`loading`] → [`model`] →
//! [`parallel`] → [`solver`] → [`run`](mod@run) → [`study`] and [`bench`](mod@bench); `sys` (the calls into the operating
//! system) stands below them all, [`presets`] beside them (deck texts). Unsafe code is denied
//! but in `sys`, the solver's views (`solver/view.rs`) and its SIMD kernels (`solver/simd/`);
//! `tests/layers.rs` checks that no two modules import each other in a cycle.

#![deny(unsafe_code)]

pub mod bench;
pub mod deck;
pub mod error;
pub mod geometry;
pub mod loading;
pub mod material;
pub mod model;
pub mod parallel;
pub mod presets;
pub mod run;
pub mod solver;
pub mod study;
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
pub use study::plan::Study;
pub use study::{run_study, StudyError};
