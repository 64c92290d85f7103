//! What the material does beyond elasticity: plastic hinges in section forces (yield function,
//! elasto-plastic section stiffness, return to the surface) and fracture by the strain criterion of
//! the seed's eq. (17), with the split of the fractured element from its node.

/// Fracture by the strain criterion of eq. (17) and the split of the fractured element from its node.
///
pub mod fracture;
/// Plastic hinges in section forces: yield function, D_ep, unloading test, return to the yield surface.
///
pub mod plasticity;
