//! Typed errors of the structure solver.
//!
//! Every variant names the quantity, the offending value and (where it applies) the step, so that the
//! coordinator can stop a run with one clear line.

use std::fmt;

/// Everything that can go wrong while building or advancing a [`crate::Structure`].
#[derive(Debug, Clone, PartialEq)]
pub enum StructureError {
    /// The setup is malformed (negative size, zero-length member, bad Newmark parameters, ...).
    InvalidSetup {
        /// Dotted path of the offending quantity, e.g. `members[2].section.width_m`.
        quantity: String,
        /// The offending value, formatted.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A call argument is out of range (time step, member index, eta, ...).
    InvalidArgument {
        /// Name of the argument.
        quantity: String,
        /// The offending value, formatted.
        value: String,
        /// Why it is refused.
        reason: String,
        /// Step counter at the time of the call.
        step: u64,
    },
    /// A point load names an element id that is not (or no longer) alive.
    UnknownElement {
        /// The element id that was given.
        element_id: u64,
        /// Step counter at the time of the call.
        step: u64,
    },
    /// A non-finite number (NaN or infinity) appeared in the solution.
    NonFinite {
        /// What became non-finite (e.g. `displacement increment`).
        quantity: String,
        /// Step counter.
        step: u64,
        /// Simulated time at the start of the failing step, s.
        time_s: f64,
    },
    /// The sparse factorisation of the effective stiffness failed.
    Factorization {
        /// Step counter.
        step: u64,
        /// Message from the factorisation (e.g. zero pivot, matrix not positive definite).
        reason: String,
    },
    /// The displacement increment of one step exceeded the divergence limit.
    Divergence {
        /// Largest translational increment of the step, m.
        max_increment_m: f64,
        /// The limit it exceeded, m.
        limit_m: f64,
        /// Step counter.
        step: u64,
    },
    /// The quasi-static Newton iteration did not converge.
    StaticNonConvergence {
        /// Load factor that was attempted.
        load_factor: f64,
        /// Iterations spent.
        iterations: usize,
        /// Relative residual at the end.
        relative_residual: f64,
    },
    /// The static tangent stiffness is not positive definite: a mechanism (plastic collapse) or
    /// instability (buckling) at this load level.
    Mechanism {
        /// Load factor that was attempted.
        load_factor: f64,
        /// Message from the factorisation.
        reason: String,
    },
    /// A dense analysis (eigenvalues) was asked for a model that is too large for it.
    TooLarge {
        /// What was asked for.
        analysis: String,
        /// Number of free degrees of freedom of the model.
        dofs: usize,
        /// The limit of the dense analysis.
        limit: usize,
    },
}

impl fmt::Display for StructureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StructureError::InvalidSetup {
                quantity,
                value,
                reason,
            } => write!(f, "structure setup: {quantity} = {value}: {reason}"),
            StructureError::InvalidArgument {
                quantity,
                value,
                reason,
                step,
            } => write!(f, "structure step {step}: {quantity} = {value}: {reason}"),
            StructureError::UnknownElement { element_id, step } => write!(
                f,
                "structure step {step}: point load on element id {element_id}, which is not a live element"
            ),
            StructureError::NonFinite {
                quantity,
                step,
                time_s,
            } => write!(
                f,
                "structure step {step} (t = {time_s:.6} s): {quantity} is not finite (NaN or infinity)"
            ),
            StructureError::Factorization { step, reason } => write!(
                f,
                "structure step {step}: factorisation of the effective stiffness failed: {reason}"
            ),
            StructureError::Divergence {
                max_increment_m,
                limit_m,
                step,
            } => write!(
                f,
                "structure step {step}: displacement increment {max_increment_m:.3e} m exceeds the divergence limit {limit_m:.3e} m"
            ),
            StructureError::StaticNonConvergence {
                load_factor,
                iterations,
                relative_residual,
            } => write!(
                f,
                "quasi-static solve: load factor {load_factor:.6} did not converge in {iterations} iterations (relative residual {relative_residual:.3e})"
            ),
            StructureError::Mechanism {
                load_factor,
                reason,
            } => write!(
                f,
                "quasi-static solve: load factor {load_factor:.6}: tangent stiffness not positive definite (mechanism or instability): {reason}"
            ),
            StructureError::TooLarge {
                analysis,
                dofs,
                limit,
            } => write!(
                f,
                "{analysis}: {dofs} free degrees of freedom exceed the dense-analysis limit {limit}"
            ),
        }
    }
}

impl std::error::Error for StructureError {}

/// Shorthand for building an [`StructureError::InvalidSetup`].
pub(crate) fn setup_error(
    quantity: impl Into<String>,
    value: impl fmt::Display,
    reason: impl Into<String>,
) -> StructureError {
    StructureError::InvalidSetup {
        quantity: quantity.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}
