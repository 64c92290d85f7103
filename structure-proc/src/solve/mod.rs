//! Linear algebra of the global system: element matrices and their assembly, the sparse Cholesky
//! system with its reused symbolic analysis, the quasi-static Newton solver with the plastic-collapse
//! search, and small dense eigenanalyses (natural frequencies, buckling) for verification.

/// Element tangent stiffness and internal forces, computed element-parallel, and their global assembly.
///
pub mod assembly;
/// Small dense eigenanalyses for verification: natural frequencies and the linear buckling load factor.
///
pub mod modal;
/// The global sparse system: node-block pattern, scatter slots, faer's Cholesky with reused symbolic analysis.
///
pub mod sparse_system;
/// Quasi-static Newton solve and the plastic-collapse search by load control with bisection.
///
pub mod statics;
