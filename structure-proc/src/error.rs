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
    /// The time step exceeds a limit the structure enforces (refused before the step is taken).
    TimeStepTooLarge {
        /// Which limit (e.g. `contact step delta_max / v_d`) and the parameter that sets its factor.
        limit: String,
        /// The requested time step, s.
        dt_s: f64,
        /// The largest accepted time step, s.
        limit_s: f64,
        /// Step counter at the time of the call.
        step: u64,
    },
    /// A contact penetration exceeded the stop limit: members are passing through each other or a wall.
    ContactPenetration {
        /// Element whose sphere penetrates.
        element_id: u64,
        /// Penetration, m.
        penetration_m: f64,
        /// Radius of the penetrating sphere, m.
        radius_m: f64,
        /// Stop limit as a fraction of the radius.
        limit_over_radius: f64,
        /// Step counter.
        step: u64,
        /// Simulated time at the end of the step, s.
        time_s: f64,
    },
    /// The energy balance grew beyond the stop limit (numerical instability).
    EnergyGrowth {
        /// E(t) - E(0) - W_ext(t), J.
        excess_j: f64,
        /// The energy scale E(0) + sum |dW_ext|, J.
        scale_j: f64,
        /// Allowed excess as a fraction of the scale.
        limit: f64,
        /// Step counter.
        step: u64,
        /// Simulated time at the end of the step, s.
        time_s: f64,
    },
    /// A nodal rotation increment exceeded the limit: the step is too large for the rotation rate (the
    /// one-step Newmark update of a fast rotation stretches the members and creates spurious energy).
    RotationIncrement {
        /// Largest |d theta| of the step, rad.
        rotation_rad: f64,
        /// The limit (`params.rotation_increment_limit_rad`), rad.
        limit_rad: f64,
        /// Node with the largest increment.
        node_id: u64,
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
    /// A checkpoint state cannot be written, or does not fit the setup it is restored into
    /// (another case, a truncated or corrupt payload); [`crate::checkpoint`].
    Checkpoint {
        /// What is wrong.
        reason: String,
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
            StructureError::TimeStepTooLarge {
                limit,
                dt_s,
                limit_s,
                step,
            } => write!(
                f,
                "structure step {step}: dt = {dt_s:.3e} s exceeds the {limit} = {limit_s:.3e} s; \
                 refused before stepping"
            ),
            StructureError::ContactPenetration {
                element_id,
                penetration_m,
                radius_m,
                limit_over_radius,
                step,
                time_s,
            } => write!(
                f,
                "structure step {step} (t = {time_s:.6} s): contact penetration {penetration_m:.3e} m of \
                 element {element_id} exceeds {limit_over_radius} x sphere radius {radius_m:.3e} m \
                 (params.contact.max_penetration_over_radius): members pass through each other or a wall"
            ),
            StructureError::EnergyGrowth {
                excess_j,
                scale_j,
                limit,
                step,
                time_s,
            } => write!(
                f,
                "structure step {step} (t = {time_s:.6} s): energy balance E - E0 - W_ext = {excess_j:.3e} J \
                 exceeds {limit} x {scale_j:.3e} J (params.energy_growth_limit): unstable"
            ),
            StructureError::RotationIncrement {
                rotation_rad,
                limit_rad,
                node_id,
                step,
            } => write!(
                f,
                "structure step {step}: rotation increment {rotation_rad:.3e} rad at node {node_id} \
                 exceeds params.rotation_increment_limit_rad = {limit_rad:.3e} rad: the time step is \
                 too large for this rotation rate; the step was not applied"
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
            StructureError::Checkpoint { reason } => write!(f, "structure checkpoint: {reason}"),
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
