//! Pressure Poisson equation (paper eq. (5)): assembly on the neighbour pattern, the singular-blob
//! guard, and the preconditioned conjugate-gradient solve (fused, row-parallel; `solve`).

pub(crate) mod assemble;
pub(crate) mod envelope;
pub(crate) mod guard;
pub(crate) mod multigrid;
pub(crate) mod solve;
