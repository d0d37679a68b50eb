//! How a specimen is loaded (theory.md §6, "Loading through contact"; docs/deck.md,
//! "Boundaries", "Loads", "Platens", "Gauges"): the functions of time that scale a motion or a
//! force (`time_function`), prescribed motions and applied loads of node sets
//! (`boundary`), the surfaces of platens, rollers and jaws (`surface`), the platens with
//! their drives ([`platen`]) and spherical seats (`seat`), and the gauges a testing machine
//! reads (`gauge`). Reads the deck and the geometry.

pub(crate) mod boundary;
pub(crate) mod gauge;
pub mod platen;
pub(crate) mod platen_travel;
pub(crate) mod seat;
pub(crate) mod surface;
pub(crate) mod time_function;
