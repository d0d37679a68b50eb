//! A run of a model into its run folder (docs/files.md): the time loop of rank 0 or of one
//! process (`time_loop`) and of the other ranks (`follow`), what rank 0 tells them
//! (`control`), the options (`options`), the observers that write the files ([`observers`],
//! [`output`]), the health checks ([`health`]), checkpoints ([`checkpoint`]) and `summary.json`
//! (`summary`).

pub mod checkpoint;
pub(crate) mod control;
pub(crate) mod follow;
pub mod health;
pub(crate) mod lock;
pub mod observers;
pub(crate) mod options;
pub mod output;
pub(crate) mod summary;
pub(crate) mod time_loop;
