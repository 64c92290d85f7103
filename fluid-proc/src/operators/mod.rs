//! SPH operators of the paper (eqs. (7)–(10)), each one parallel pass over the neighbour and
//! image lists. Sign convention of ∇W: see [`crate::kernel`].

pub(crate) mod collision;
pub(crate) mod corrector;
pub(crate) mod density_moment;
pub(crate) mod lanes;
pub(crate) mod predictor;

use crate::kernel::Kernel;
use crate::walls::Walls;

/// Constants every operator needs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OpContext<'a> {
    pub kernel: &'a Kernel,
    pub walls: &'a Walls,
    /// Particle volume V = d³ (constant: keeps the PPE symmetric, fluid-isph.md §2.5).
    pub volume: f64,
    /// Reference density ρ0.
    pub rho0: f64,
}

/// One pair's term V g(r) (a_j − a_i)·(x_i − x_j) of the SPH divergence ⟨∇·a⟩_i (the PPE's
/// source, [`crate::ppe::assemble`]; `gf` the kernel's gradient factor at the pair's distance,
/// `rel` = x_i − x_j).
#[inline(always)]
pub(crate) fn divergence_term(
    volume: f64,
    gf: f64,
    a_i: [f64; 3],
    a_j: [f64; 3],
    rel: [f64; 3],
) -> f64 {
    volume
        * gf
        * ((a_j[0] - a_i[0]) * rel[0] + (a_j[1] - a_i[1]) * rel[1] + (a_j[2] - a_i[2]) * rel[2])
}
