//! Time integration: Newmark's method in the incremental form of the seed's eq. (14), the state
//! update by a displacement increment (positions, triads, section forces, hinge bookkeeping), the
//! time-step limits computed up front, sub-stepping inside a coupling window, and the totals and
//! health checks of each step (energy balance, penetration, refused steps).

/// Totals (mass, momenta, energies) and the health checks of a step (time-step refusal, penetration, energy balance).
///
pub mod balance;
/// Advancing the state by a displacement increment: positions, triads, section forces, hinge bookkeeping.
///
pub mod kinematics;
/// Newmark's method in the incremental form of eq. (14) with the corrected (15')-(16').
///
pub mod newmark;
/// Sub-stepping inside one coupling window when a step is refused for too large a rotation increment.
///
pub mod substep;
/// Time-step limits computed before the first step: highest element frequency and the contact step.
///
pub mod time_step;
