//! The beam element: linear Timoshenko kinematics with one integration point, the ASI-Gauss placement
//! of that point, and the co-rotational (updated-Lagrangian) strain increment.

pub mod asi_gauss;
pub mod corotational;
pub mod timoshenko;
