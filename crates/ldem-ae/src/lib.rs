//! ldem-ae: acoustic-emission (AE) analysis of waveforms, hits and event catalogues.
//!
//! The crate does not depend on the simulator: a laboratory can run it on measured waveforms
//! (volts) as well as on the virtual sensors of an `ldem` run (acceleration, m/s²).
//!
//! | module | what it owns |
//! |---|---|
//! | [`features`] | features of one hit (vallenae definitions): amplitude, dB_AE, rise time, duration, counts, energy, signal strength, RMS, RA, AF |
//! | [`pickers`] | arrival-time pickers: Hinkley, AIC, energy ratio, modified energy ratio |
//! | [`filter`] | the acquisition filters: Butterworth band-pass, resonant sensor (causal second-order sections) |
//! | [`hitevents`] | hits of several sensors grouped into events, located, and matched with the bar-event catalogue |
//! | [`hits`] | hit detection in a continuous signal (threshold, HDT, HLT, maximum duration) and the automatic threshold from pre-damage noise |
//! | [`bvalue`] | b-value estimators (Aki, Utsu, Tinti–Mulargia, least squares), Shi–Bolt σ, magnitude of completeness, Ib, sliding windows |
//! | [`rafa`] | RA–AF crack classification (tensile vs shear) |
//! | [`locate`] | source location from arrival times (2-D and 3-D least squares) |
//! | [`catalogue`] | the simulation's bar-event catalogue: space–time clustering into AE events and their magnitudes |
//! | [`io`] | reading the CSV inputs (waveforms, arrivals, event catalogues, numeric columns) |
//! | [`analyze`] | the analysis of a run folder, writing `RUN_DIR/ae/` |
//! | [`synth`] | virtual AE at laboratory time: ruptures through the sensors' Green's functions, placed at a time scale |
//! | [`vallen`] | Vallen's files: `.pridb`, `.tradb`, `.trfdb` read, a run's hits written |
//! | [`chain`] | each sensor's acquisition chain from its deck keys |
//! | [`error`] | the crate's error type |
//!
//! Units are SI unless a name says otherwise (`_db`, `_eu`, `_nvs`). Functions never panic on bad
//! input: they return an [`AeError`] naming the file, column or parameter.

#![forbid(unsafe_code)]

pub mod analyze;
pub mod bvalue;
pub mod catalogue;
pub mod chain;
pub mod error;
pub mod features;
pub mod filter;
pub mod hitevents;
pub mod hits;
pub mod io;
pub mod locate;
pub mod pickers;
pub mod rafa;
pub mod synth;
pub mod vallen;

pub use error::AeError;
