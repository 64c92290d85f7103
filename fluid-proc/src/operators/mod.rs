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
