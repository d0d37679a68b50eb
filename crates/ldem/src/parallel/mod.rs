//! One model over several processes (docs/performance.md, "Several processes"): the collective
//! operations a run needs from its ranks, with an in-process stand-in for MPI ([`ranks`]), and
//! what each process builds and keeps of the model ([`held`]). No equation of the paper.

pub mod held;
pub mod ranks;
