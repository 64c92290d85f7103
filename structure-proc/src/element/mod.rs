//! The beam element: linear Timoshenko kinematics with one integration point, the ASI-Gauss placement
//! of that point, the co-rotational (updated-Lagrangian) strain increment, and what they are built
//! on: the section constants of a solid rectangle and finite rotations.

/// ASI-Gauss placement of the integration point and its shift to the hinge-opposite end after yielding.
///
pub mod asi_gauss;
/// Co-rotated element axes and the updated-Lagrangian strain increment of one element.
///
pub mod corotational;
/// Finite rotations: exponential and logarithm maps (Rodrigues), skew matrices, re-orthonormalisation.
///
pub mod rotation;
/// Section constants of a solid rectangle, its elastic section stiffness and plastic capacities.
///
pub mod section;
/// The linear Timoshenko element: B(s), stiffness, internal force, string geometric stiffness, rotation to global axes.
///
pub mod timoshenko;
