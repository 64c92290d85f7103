//! Typed errors of the fluid library.
//!
//! Every variant names the quantity, the offending value and, where it applies, the step, so that
//! the coordinator can print one clear line.

use std::fmt;

/// Everything that can go wrong when building or advancing the fluid.
#[derive(Debug, Clone, PartialEq)]
pub enum FluidError {
    /// A setup or parameter value is out of its admissible range.
    InvalidSetup {
        /// Name of the quantity (a key of [`crate::FluidSetup`] or [`crate::IsphParams`]).
        quantity: String,
        /// The offending value, formatted.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// The time step violates a stability limit (CFL, viscous or body-force limit).
    UnstableTimeStep {
        /// Step index at which the check failed (0 for the setup check).
        step: u64,
        /// Which limit: `"cfl"`, `"viscous"` or `"gravity"`.
        limit: &'static str,
        /// The time step that was asked for, in s.
        dt_s: f64,
        /// The largest admissible time step under that limit, in s.
        max_dt_s: f64,
    },
    /// The pressure Poisson solve did not reach its tolerance.
    PpeNotConverged {
        /// Step index.
        step: u64,
        /// Iterations performed.
        iterations: usize,
        /// Relative residual reached, ‖b − K p‖ / ‖b‖.
        relative_residual: f64,
        /// Tolerance that was asked for.
        tolerance: f64,
    },
    /// The PPE operator or its preconditioner was found not positive definite by CG.
    PpeNotPositiveDefinite {
        /// Step index.
        step: u64,
        /// Which operator failed (`"matrix"` or `"preconditioner"`).
        which: &'static str,
    },
    /// A NaN or infinite value appeared.
    NonFinite {
        /// Step index.
        step: u64,
        /// Quantity (`"pressure"`, `"velocity"`, `"position"`, ...).
        quantity: &'static str,
        /// Stable id of the first particle where it was seen.
        particle_id: u64,
    },
    /// A particle left the computational domain through a closed wall.
    ParticleLeftDomain {
        /// Step index.
        step: u64,
        /// Stable particle id.
        particle_id: u64,
        /// Its position, m.
        position_m: [f64; 3],
    },
    /// Input slices of a call have inconsistent lengths.
    LengthMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length received.
        got: usize,
    },
    /// A checkpoint's fluid state does not decode or does not fit the case
    /// ([`crate::Fluid::restore`]).
    Checkpoint {
        /// What is wrong.
        reason: String,
    },
}

impl fmt::Display for FluidError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FluidError::InvalidSetup {
                quantity,
                value,
                reason,
            } => write!(
                f,
                "fluid setup: `{quantity}` = {value} is invalid: {reason}"
            ),
            FluidError::UnstableTimeStep {
                step,
                limit,
                dt_s,
                max_dt_s,
            } => write!(
                f,
                "fluid step {step}: dt = {dt_s:e} s exceeds the {limit} stability limit {max_dt_s:e} s"
            ),
            FluidError::PpeNotConverged {
                step,
                iterations,
                relative_residual,
                tolerance,
            } => write!(
                f,
                "fluid step {step}: pressure Poisson solve did not converge: relative residual \
                 {relative_residual:e} after {iterations} iterations (tolerance {tolerance:e})"
            ),
            FluidError::PpeNotPositiveDefinite { step, which } => write!(
                f,
                "fluid step {step}: pressure Poisson {which} is not positive definite"
            ),
            FluidError::NonFinite {
                step,
                quantity,
                particle_id,
            } => write!(
                f,
                "fluid step {step}: non-finite {quantity} at particle id {particle_id}"
            ),
            FluidError::ParticleLeftDomain {
                step,
                particle_id,
                position_m,
            } => write!(
                f,
                "fluid step {step}: particle id {particle_id} left the domain at \
                 ({:.4}, {:.4}, {:.4}) m",
                position_m[0], position_m[1], position_m[2]
            ),
            FluidError::LengthMismatch {
                what,
                expected,
                got,
            } => write!(
                f,
                "fluid call: `{what}` has length {got}, expected {expected}"
            ),
            FluidError::Checkpoint { reason } => write!(f, "fluid checkpoint: {reason}"),
        }
    }
}

impl std::error::Error for FluidError {}

/// Shorthand for an [`FluidError::InvalidSetup`].
pub(crate) fn invalid(quantity: &str, value: impl fmt::Debug, reason: &str) -> FluidError {
    FluidError::InvalidSetup {
        quantity: quantity.to_string(),
        value: format!("{value:?}"),
        reason: reason.to_string(),
    }
}
