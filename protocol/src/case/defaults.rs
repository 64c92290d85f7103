//! Default values of the case schema, each with its source (also listed in
//! docs/case-format.md).

use super::{AxialDrag, ReactionSpread, SampledVelocity, Support, Upstream};

/// Generous for the paper case (one 128 000-particle step takes about a second).
pub fn step_timeout_s() -> f64 {
    120.0
}
/// Solvers may build large initial states.
pub fn handshake_timeout_s() -> f64 {
    60.0
}
/// Windows of one kind vary far less within a run: in the README's main job (d = 10 mm, on
/// 2 cores shared with other jobs) the slowest PPE solve took 5 × the mean and the PPE
/// iterations peaked at 1.3 × their mean; the rest is room for a fracture's re-assembly and a
/// busier machine (docs/protocol.md, "Deadlines").
pub fn hang_factor() -> f64 {
    10.0
}
/// Ten heartbeat intervals ([`crate::control::HEARTBEAT_INTERVAL`]): far above the scheduling
/// delay of a sleeping thread on a loaded machine, and short enough to find a stopped
/// participant of the README's main job within 10 s.
pub fn hang_floor_s() -> f64 {
    5.0
}
/// The first windows may include set-up work (first neighbour search and PPE without a warm
/// start, buffers touched for the first time); they count towards the slowest window but are
/// not judged by it.
pub fn hang_after_windows() -> u64 {
    5
}
/// Paper Tables 1–2.
pub fn gravity_m_s2() -> [f64; 3] {
    [0.0, 0.0, -9.8]
}
/// Paper Table 1.
pub fn water_density_kg_m3() -> f64 {
    1000.0
}
/// Paper Table 1.
pub fn kinematic_viscosity_m2_s() -> f64 {
    1.0e-6
}
/// The built-in ISPH solver.
pub fn fluid_solver() -> String {
    "fluid-proc".into()
}
/// The built-in ASI-Gauss solver.
pub fn structure_solver() -> String {
    "structure-proc".into()
}
/// Complete checkpoints kept: 2 (the newest and one to fall back on).
pub fn checkpoint_keep() -> u64 {
    2
}
/// Every member in `forces.csv`: `["*"]`.
pub fn forces_members() -> Vec<String> {
    vec!["*".to_string()]
}

/// `true`.
pub fn yes() -> bool {
    true
}
/// `1.0`.
pub fn one() -> f64 {
    1.0
}
/// Global x as the section's x' reference.
pub fn orientation() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
/// A member end is free unless the case says otherwise.
pub fn support_free() -> Support {
    Support::Free
}
/// Paper section 4 (1): sampled along a fixed direction.
pub fn upstream() -> Upstream {
    Upstream::Fixed
}
/// Paper section 4 (1): −X, the dam-break flow direction.
pub fn upstream_direction() -> [f64; 3] {
    [-1.0, 0.0, 0.0]
}
/// Paper section 6.
pub fn axial_drag() -> AxialDrag {
    AxialDrag::AfterFracture
}
/// `section`: eq. (24) over the member's cross-section (the paper's centroid for members
/// no wider than d). The literal centroid cut the 5.1 force at d = 5 mm to a third of the
/// d = 10 mm value; over the section the two agree within 2 %
/// (docs/paper-reproduction.md, "5.1 at the paper's resolution").
pub fn reaction_spread() -> ReactionSpread {
    ReactionSpread::Section
}
/// `paper`: eq. (19) as written. The `undisturbed` estimate (docs/coupling.md) measures
/// better but not yet within the acceptance of issue #16 (3 % in the towed-member test),
/// which the issue sets for making it the default.
pub fn sampled_velocity() -> SampledVelocity {
    SampledVelocity::Paper
}
/// Paper eq. (20).
pub fn lambda_surface() -> f64 {
    0.5
}
/// Paper eq. (20).
pub fn lambda_inner() -> f64 {
    0.9
}
