//! ISPH fluid solver of Ohinata, Omura, Asai & Isobe (the seed paper, section 2) as a library.
//!
//! - Projection scheme, paper eqs. (3)–(5), with the density-relaxation term α_d (ρ0 − ρ̂)/Δt²
//!   (α_d = 5e-3 at Δt = 5e-4 s, scaled ∝ Δt) and ρ̂ normalised by the initial lattice's
//!   summation density (the ρ0_ref of fluid-isph.md §2.3): [`Fluid::step`].
//! - SPH operators eqs. (7)–(9) on a compact kernel of radius r_e = 2.4 d ([`KernelKind`]).
//! - PPE assembled on the neighbour pattern and solved by preconditioned CG (multigrid or
//!   Jacobi), warm-started from the extrapolated pressure ([`PreconditionerKind`]).
//! - Free surface: Marrone et al. 2010, eqs. (10)–(13), both stages.
//! - Polygon walls by the method of images (fluid-isph.md §4.3): tank, box obstacles, planar
//!   polygons, contributing to density, moment matrix, PPE, gradient, divergence, viscosity
//!   and point sampling; slip ratio.
//! - Coupling services: [`Fluid::sample`] (velocity and λ_min at points, §5),
//!   [`Fluid::set_point_reactions`] (eq. (24)), resolved reference bodies with two force
//!   estimators ([`Fluid::resolved_body_forces`], §6), probes.
//!
//! Where the defaults depart from the paper's literal formulas (renormalised pressure gradient,
//! Marrone's normal plus a second scan direction, density relaxation only where the kernel
//! support is complete, an MPS particle-collision model, a d/2 wall distance), the reason and
//! the measurement are in `docs/isph.md` §2; each is a parameter of [`IsphParams`].
//!
//! The library knows nothing about processes, case files or the wire protocol.

#![warn(missing_docs)]
// Index loops over the three vector components (and over particle ranges that index several
// arrays at once) read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

mod body_force;
mod checkpoint;
mod error;
mod fluid;
mod free_surface;
mod initial_jitter;
mod kernel;
mod linalg3;
mod neighbours;
mod operators;
mod params;
mod particles;
mod ppe;
mod probes;
mod reactions;
mod sampling;
mod self_induced;
mod setup;
mod simd;
mod state_check;
mod stats;
mod walls;
mod wave_gauge;

pub use error::FluidError;
pub use fluid::{BodyForce, Fluid};
pub use free_surface::marrone2010::FreeSurfaceCounts;
pub use params::{
    IsphParams, KernelKind, MultigridCycle, PpeInitialGuess, PreconditionerKind, SurfaceNormal,
};
pub use particles::{ParticleKind, ParticleView};
pub use ppe::solve::PpeReport;
pub use reactions::ReactionSummary;
pub use sampling::PointSample;
pub use setup::{
    BodyBoundary, BoxFaces, BoxObstacle, BoxWalls, FluidSetup, ResolvedBody, SolitaryWave,
    TankFace, WallPolygon, WaterBlock, WaveMaker,
};
pub use stats::{PhaseTimes, StepStats};
