//! ldem: the Lattice Discrete Element Method of the seed paper — a lattice of Nayfeh–Hefzy cubic
//! modules of bars with a bilinear damage law, Weibull random fracture energy, explicit central
//! differences — with virtual acoustic-emission sensors and the run folder of docs/files.md.
//!
//! Data flow: [`Deck`] (parsed, range-checked) → [`Model`] (immutable) → [`State`] stepped by
//! [`Solver`] → [`run()`] writes the run folder, which [`format`](mod@format) reads back.
//!
//! # The library's API
//! What a program that drives ldem needs is at the crate's root, with the modules [`deck`],
//! [`presets`], [`material`], [`bench`], [`format`](mod@format) and [`error`]: the deck ([`Deck`], with its `--set`
//! overrides), the ready decks ([`presets`]), the model ([`Model`], [`derived_model`], the memory
//! checks [`check_size_shared`] and [`size_bound`]), the bars' law ([`material`]), a run ([`run()`], [`RunOptions`],
//! [`Progress`], [`Summary`], the run folder's lock [`FolderLock`]), stepping a model by hand ([`Solver`], [`State`], what a step measures: [`StepMeasures`],
//! [`Energies`], [`BarEvent`]), a study over
//! seeds and parameters ([`Study`], [`run_study`]), a run over several processes ([`Transport`],
//! [`build_for_rank`]), the step's benchmark ([`run_bench`], [`bench`]), the run folder's schema and
//! readers ([`format`](mod@format)) and the errors ([`ModelError`], [`RunError`],
//! [`StudyError`]). The other modules are the crate's own (`pub(crate)`). A run of the demo cut short,
//! read back from its folder:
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
//! `error` → `deck` → `geometry` → `material` → `loading` → `model` → `parallel` → `solver` →
//! `green` (the reciprocal runs of virtual AE) → `run` → `study` and `bench`; `sys` (the calls into the operating
//! system) stands below them all, [`presets`] beside them (deck texts). Unsafe code is denied
//! but in `sys`, the solver's views (`solver/view.rs`) and its SIMD kernels (`solver/simd/`);
//! `tests/layers.rs` checks that no two modules import each other in a cycle. The white-box tests,
//! which reach into the layers, are in `src/tests/`; those of `tests/` use the API alone.

#![deny(unsafe_code)]

// The API is what the crate's root re-exports, with its public modules; `tests/layers.rs`
// fails when a module is made public without being named there.

pub mod bench;
pub mod deck;
pub mod error;
pub(crate) mod geometry;
pub(crate) mod green;
pub(crate) mod loading;
pub mod material;
pub(crate) mod model;
pub(crate) mod parallel;
pub mod presets;
pub(crate) mod run;
pub(crate) mod solver;
pub(crate) mod study;
#[allow(unsafe_code)]
mod sys;
#[cfg(test)]
mod tests;

pub use bench::{run_bench, run_reference, BenchResult, ReferenceResult};
pub use deck::Deck;
pub use error::{ModelError, RunError};
pub use green::synthesis::{
    analyze_as_the_deck_says, analyze_at_laboratory_time, deck_time_scale, SynthesisError,
};
pub use green::{
    at_rest, impulse_response, sensor_green, GreenFunctions, GreenLength, Probe, IMPULSE_VELOCITY,
};
pub use ldem_format as format;
pub use ldem_format::files::LOCK_FILE;
pub use ldem_format::Summary;
pub use model::derived::derived_model;
pub use model::{
    check_size_shared, size_bound, Model, BUILD_SECONDS_PER_BAR, POWER_MAX_ITERATIONS,
};
pub use parallel::held::build_for_rank;
pub use parallel::ranks::Transport;
pub use run::lock::FolderLock;
pub use run::options::{Progress, RunOptions};
pub use run::time_loop::run;
pub use solver::{BarEvent, Energies, EventKind, Solver, State, StepMeasures, BAR_CHUNK};
pub use study::plan::{run_dir, Case, Study, StudyFile};
pub use study::{run_study, StudyError};
