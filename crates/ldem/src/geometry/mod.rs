//! The geometry of a specimen, before any material or loading: the Nayfeh–Hefzy lattice of
//! cubic modules with its shape, cuts and orientation ([`lattice`], theory.md §1–2), the node
//! sets a deck names (`nodeset`), and the random fields and mesh perturbation laid over it
//! ([`random`], §5, Eq. 17). Reads the deck only.

pub mod lattice;
pub(crate) mod nodeset;
pub mod random;
