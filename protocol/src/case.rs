//! The case file schema: the scene every participant of a run shares.
//!
//! The coordinator owns case loading, overrides and validation (`coordinator::case_file`); the
//! schema lives here because the participants receive the validated case as TOML text in
//! [`crate::control::Welcome`] and parse it with the same types. Units are in the key names (SI).
//! Every key, its unit, default and the default's source is documented in `docs/case-format.md`;
//! keep that file in step with this one.
//!
//! Solver-specific numerics live in `[fluid.options]` and `[structure.options]`, which this schema
//! keeps as raw TOML tables: each solver parses and checks its own (`<solver> --check`).

use serde::Deserialize;

pub mod defaults;
mod finite;
mod probe;

pub use finite::non_finite_floats;
pub use probe::{Component, Probe, ProbeKind};

/// A whole case file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Optional one-line title, shown in progress output and the summary.
    #[serde(default)]
    pub title: String,
    /// Time stepping and run control.
    pub run: RunSection,
    /// Physical constants.
    #[serde(default)]
    pub physics: Physics,
    /// The tank: an axis-aligned box with walls.
    pub tank: Tank,
    /// Solid boxes inside the tank (walls for the fluid, contact for the structure).
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<Obstacle>,
    /// The fluid participant and its water; absent = no fluid process.
    pub fluid: Option<FluidSection>,
    /// The structure participant; absent with members present = built-in `structure-proc`.
    pub structure: Option<StructureSection>,
    /// Materials referenced by members.
    #[serde(default, rename = "material")]
    pub materials: Vec<Material>,
    /// Structural members; none = no structure process.
    #[serde(default, rename = "member")]
    pub members: Vec<Member>,
    /// The unresolved coupling model (paper section 4).
    #[serde(default)]
    pub coupling: Coupling,
    /// Probes written to `probes.csv`.
    #[serde(default, rename = "probe")]
    pub probes: Vec<Probe>,
    /// Output files.
    #[serde(default)]
    pub output: Output,
}

/// `[run]`: time stepping and deadlines.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Window (coupling step) length, s. Paper Table 1: 5.0e-4 s.
    pub dt_s: f64,
    /// Simulated end time, s. Paper: 0.5 s (1000 steps).
    pub end_time_s: f64,
    /// Longest a participant may take to answer within a window before the run is stopped, s.
    #[serde(default = "defaults::step_timeout_s")]
    pub step_timeout_s: f64,
    /// Longest a participant may take to start and set itself up, s.
    #[serde(default = "defaults::handshake_timeout_s")]
    pub handshake_timeout_s: f64,
    /// A participant without heartbeat is taken for hung when a window runs longer than this
    /// many times the slowest window of its kind so far (and longer than `hang_floor_s`).
    #[serde(default = "defaults::hang_factor")]
    pub hang_factor: f64,
    /// The shortest silence after which a participant is taken for hung, s: with heartbeats,
    /// the time without one; without, the least a window may run before `hang_factor` applies.
    #[serde(default = "defaults::hang_floor_s")]
    pub hang_floor_s: f64,
    /// Windows at the start that `hang_factor` does not judge (they may include set-up work).
    #[serde(default = "defaults::hang_after_windows")]
    pub hang_after_windows: u64,
}

/// `[physics]`: constants shared by both solvers and the coupling model.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Gravitational acceleration, m/s². Paper Tables 1–2: 9.8 m/s² downwards (−z).
    #[serde(default = "defaults::gravity_m_s2")]
    pub gravity_m_s2: [f64; 3],
    /// Water density, kg/m³. Paper Table 1: 1000.
    #[serde(default = "defaults::water_density_kg_m3")]
    pub water_density_kg_m3: f64,
    /// Kinematic viscosity of water, m²/s. Paper Table 1: 1.0e-6.
    #[serde(default = "defaults::kinematic_viscosity_m2_s")]
    pub kinematic_viscosity_m2_s: f64,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            gravity_m_s2: defaults::gravity_m_s2(),
            water_density_kg_m3: defaults::water_density_kg_m3(),
            kinematic_viscosity_m2_s: defaults::kinematic_viscosity_m2_s(),
        }
    }
}

/// `[tank]`: an axis-aligned box; walls on all faces but (by default) the top.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Lower corner, m.
    pub min_m: [f64; 3],
    /// Upper corner, m.
    pub max_m: [f64; 3],
    /// Whether the top face (z = max) has no wall.
    #[serde(default = "defaults::yes")]
    pub open_top: bool,
    /// Periodic axes, `"x"` and/or `"y"` (default none): such an axis has no walls on its two
    /// faces, and what leaves through one comes back through the other (docs/case-format.md).
    #[serde(default)]
    pub periodic: Vec<String>,
}

/// `[[obstacle]]`: a solid box inside the tank.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Name, unique among obstacles.
    pub name: String,
    /// Lower corner, m.
    pub min_m: [f64; 3],
    /// Upper corner, m.
    pub max_m: [f64; 3],
}

/// `[fluid]`: the fluid participant.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSection {
    /// Built-in solver name (`fluid-proc`, `prescribed-flow`) or a path to an executable that
    /// speaks the protocol (relative paths are relative to the case folder).
    #[serde(default = "defaults::fluid_solver")]
    pub solver: String,
    /// Extra command-line arguments for the solver.
    #[serde(default)]
    pub args: Vec<String>,
    /// Particle diameter d (initial lattice spacing), m. Paper Table 1: 5.0e-3 m.
    pub particle_diameter_m: f64,
    /// Boxes filled with water at t = 0.
    #[serde(default, rename = "water")]
    pub water: Vec<WaterBlock>,
    /// Fixed boxes resolved by the fluid (the paper's resolved reference prism).
    #[serde(default, rename = "resolved_body")]
    pub resolved_bodies: Vec<ResolvedBody>,
    /// Piston wave makers: tank faces that move along their normal.
    #[serde(default, rename = "wave_maker")]
    pub wave_makers: Vec<WaveMaker>,
    /// Solver-specific options, checked by the solver itself.
    #[serde(default)]
    pub options: toml::Table,
}

/// `[[fluid.water]]`: a box of water at rest at t = 0.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterBlock {
    /// Lower corner, m.
    pub min_m: [f64; 3],
    /// Upper corner, m.
    pub max_m: [f64; 3],
}

/// `[[fluid.resolved_body]]`: a fixed solid box resolved by the fluid; its pressure force is
/// reported as probes `<name>_fx_n`, `<name>_fy_n`, `<name>_fz_n` (and a second estimator).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedBody {
    /// Name, used in the probe columns.
    pub name: String,
    /// Lower corner, m.
    pub min_m: [f64; 3],
    /// Upper corner, m.
    pub max_m: [f64; 3],
    /// How the fluid sees the body (docs/isph.md §6.5).
    #[serde(default)]
    pub boundary: BodyBoundary,
}

/// `fluid.resolved_body.boundary`: the body's wall treatment in the fluid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyBoundary {
    /// Fixed solid particles that take part in the PPE (PMS, Koshizuka, Nobe & Oka 1998; the
    /// paper's resolved reference; docs/isph.md §6).
    #[default]
    Particles,
    /// Mirror-image walls on its faces, the treatment of the tank walls (docs/isph.md §3);
    /// the force is the face integral of the water's pressure (docs/isph.md §6.5).
    Walls,
}

/// `[[fluid.wave_maker]]`: a piston wave maker, a side face of the tank that moves as a rigid
/// wall along its inward normal by a prescribed displacement: a table (`time_s`,
/// `displacement_m`) or a solitary wave generated by Goring's method (`solitary`), one of the
/// two (docs/isph.md, "Piston wave maker").
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaveMaker {
    /// The tank face that moves.
    pub face: TankFace,
    /// Times of the displacement table, s (strictly increasing).
    #[serde(default)]
    pub time_s: Vec<f64>,
    /// Displacement into the tank at `time_s`, m (the first 0, none negative).
    #[serde(default)]
    pub displacement_m: Vec<f64>,
    /// A solitary wave instead of a table.
    #[serde(default)]
    pub solitary: Option<SolitaryWave>,
}

impl WaveMaker {
    /// The largest displacement, m: the table's largest value, or for a solitary wave the
    /// paddle's long-time stroke 2H/(k h) = √(16 H h / 3), k = √(3H/(4h³)) (Goring 1978),
    /// which bounds the stroke the paddle makes (0 for a height or depth that is not > 0).
    /// The bound both the coordinator's and the fluid's checks of the swept region use.
    pub fn stroke_bound_m(&self) -> f64 {
        match &self.solitary {
            Some(s) if s.height_m > 0.0 && s.depth_m > 0.0 => {
                (16.0 * s.height_m * s.depth_m / 3.0).sqrt()
            }
            Some(_) => 0.0,
            None => self.displacement_m.iter().fold(0.0, |a: f64, &b| a.max(b)),
        }
    }
}

/// A side face of the tank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TankFace {
    /// x = min.
    XMin,
    /// x = max.
    XMax,
    /// y = min.
    YMin,
    /// y = max.
    YMax,
}

impl TankFace {
    /// Index in the order [x_min, x_max, y_min, y_max, z_min, z_max].
    pub fn index(self) -> usize {
        match self {
            TankFace::XMin => 0,
            TankFace::XMax => 1,
            TankFace::YMin => 2,
            TankFace::YMax => 3,
        }
    }

    /// The case-file name (`"x_min"`, …).
    pub fn name(self) -> &'static str {
        ["x_min", "x_max", "y_min", "y_max"][self.index()]
    }
}

/// `[fluid.wave_maker.solitary]`: the paddle motion of Goring (1978) for a solitary wave of
/// height `height_m` in still water `depth_m` deep.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolitaryWave {
    /// Wave height H, m.
    pub height_m: f64,
    /// Still-water depth h, m.
    pub depth_m: f64,
    /// When the paddle starts, s (default 0).
    #[serde(default)]
    pub start_s: f64,
}

/// `[structure]`: the structure participant.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StructureSection {
    /// Built-in solver name (`structure-proc`, `rigid-structure`) or a path to an executable.
    #[serde(default = "defaults::structure_solver")]
    pub solver: String,
    /// Extra command-line arguments for the solver.
    #[serde(default)]
    pub args: Vec<String>,
    /// Prescribed loads (for runs without fluid, or in addition to it).
    #[serde(default, rename = "load")]
    pub loads: Vec<PrescribedLoad>,
    /// Solver-specific options, checked by the solver itself.
    #[serde(default)]
    pub options: toml::Table,
}

impl Default for StructureSection {
    fn default() -> Self {
        StructureSection {
            solver: defaults::structure_solver(),
            args: Vec::new(),
            loads: Vec::new(),
            options: toml::Table::new(),
        }
    }
}

/// `[[structure.load]]`: a point force on a member with a time history.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedLoad {
    /// Member name.
    pub member: String,
    /// Position along the member, 0 = start, 1 = end.
    #[serde(default = "defaults::one")]
    pub eta: f64,
    /// Force at factor 1, N.
    pub force_n: [f64; 3],
    /// Times of the piecewise-linear factor history, s (empty = constant factor 1).
    #[serde(default)]
    pub time_s: Vec<f64>,
    /// Factors at `time_s`; held constant outside the table.
    #[serde(default)]
    pub factor: Vec<f64>,
}

impl PrescribedLoad {
    /// Load factor at time `t` (piecewise linear in the table, constant outside it).
    pub fn factor_at(&self, t: f64) -> f64 {
        let (ts, fs) = (&self.time_s, &self.factor);
        if ts.is_empty() {
            return 1.0;
        }
        if t <= ts[0] {
            return fs[0];
        }
        for k in 1..ts.len() {
            if t <= ts[k] {
                let w = (t - ts[k - 1]) / (ts[k] - ts[k - 1]);
                return fs[k - 1] + w * (fs[k] - fs[k - 1]);
            }
        }
        fs[fs.len() - 1]
    }
}

/// `[[material]]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name, referenced by members.
    pub name: String,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Yield stress, Pa; absent = elastic.
    pub yield_stress_pa: Option<f64>,
    /// Critical values of the fracture criterion, paper eq. (17); absent = no fracture.
    pub fracture: Option<FractureLimits>,
}

/// Critical generalized strains of paper eq. (17); an absent term does not enter the criterion.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FractureLimits {
    /// Critical curvature about local x', 1/m.
    pub curvature_x_per_m: Option<f64>,
    /// Critical curvature about local y', 1/m.
    pub curvature_y_per_m: Option<f64>,
    /// Critical axial strain.
    pub axial_strain: Option<f64>,
    /// Critical shear strain in the x'z' plane.
    pub shear_strain_xz: Option<f64>,
    /// Critical shear strain in the y'z' plane.
    pub shear_strain_yz: Option<f64>,
}

/// A rectangular section.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Extent along the section's local x' axis, m.
    pub width_m: f64,
    /// Extent along the section's local y' axis, m.
    pub depth_m: f64,
}

/// Fixity of a member end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Support {
    /// All six degrees of freedom held.
    Fixed,
    /// Translations held, rotations free.
    Pinned,
    /// Nothing held.
    Free,
}

impl Support {
    /// Per-DOF fixity (u_x, u_y, u_z, θ_x, θ_y, θ_z); `true` = held.
    pub fn dofs(self) -> [bool; 6] {
        match self {
            Support::Fixed => [true; 6],
            Support::Pinned => [true, true, true, false, false, false],
            Support::Free => [false; 6],
        }
    }
}

/// `[[member]]`: a straight structural member.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Member {
    /// Name, used in `forces.csv` and probes.
    pub name: String,
    /// Start point, m.
    pub start_m: [f64; 3],
    /// End point, m.
    pub end_m: [f64; 3],
    /// Structural section.
    pub section: Section,
    /// Reference direction of the section's local x' axis (projected normal to the member axis).
    #[serde(default = "defaults::orientation")]
    pub orientation: [f64; 3],
    /// Material name.
    pub material: String,
    /// Fixity at the start point.
    #[serde(default = "defaults::support_free")]
    pub support_start: Support,
    /// Fixity at the end point.
    #[serde(default = "defaults::support_free")]
    pub support_end: Support,
    /// Per-DOF override of `support_start` (u_x, u_y, u_z, θ_x, θ_y, θ_z; true = held).
    pub support_start_dofs: Option<[bool; 6]>,
    /// Per-DOF override of `support_end`.
    pub support_end_dofs: Option<[bool; 6]>,
    /// ASI-Gauss members (two elements each) this member is divided into; absent = solver default.
    pub asi_members: Option<u32>,
    /// Hydrodynamic width D of a square section for drag and buoyancy, m; absent = the
    /// structural section (paper section 5.2 varies D with fixed section constants).
    pub drag_width_m: Option<f64>,
    /// Whether the fluid loads this member (false: dry, e.g. a frame above the water).
    #[serde(default = "defaults::yes")]
    pub coupled: bool,
}

impl Member {
    /// Effective fixity at the start.
    pub fn start_dofs(&self) -> [bool; 6] {
        self.support_start_dofs.unwrap_or(self.support_start.dofs())
    }

    /// Effective fixity at the end.
    pub fn end_dofs(&self) -> [bool; 6] {
        self.support_end_dofs.unwrap_or(self.support_end.dofs())
    }
}

/// Where the upstream sampling point of a sub-member lies (paper eq. (19), i^upper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Upstream {
    /// Along `upstream_direction` (the paper: −X, the dam-break direction).
    Fixed,
    /// Against the normal velocity sampled at the centroid (one extra sample per sub-member).
    LocalFlow,
}

/// When the drag along the member axis is computed (paper section 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxialDrag {
    /// Only on members that have fractured (the paper's choice).
    AfterFracture,
    /// On every member.
    Always,
    /// Never.
    Never,
}

/// Which width a drag-coefficient table is normalised with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CdReference {
    /// The side B of the square section.
    Side,
    /// The projected width normal to the flow, B (|cos α| + |sin α|).
    Projected,
}

/// `[coupling.drag_coefficient]`: C_D against attack angle of a square section.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragTable {
    /// Attack angles, degrees, increasing, within [0, 45] (extended by the square's symmetry).
    pub attack_angle_deg: Vec<f64>,
    /// Drag coefficients at those angles.
    pub cd: Vec<f64>,
    /// The width the coefficients are normalised with.
    pub reference: CdReference,
}

/// `[coupling]`: the unresolved drag model (paper section 4 and eqs. (18)–(24)).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    /// How the upstream sampling point is placed.
    #[serde(default = "defaults::upstream")]
    pub upstream: Upstream,
    /// Direction from the centroid to the upstream point for `upstream = "fixed"`. Paper: −X.
    #[serde(default = "defaults::upstream_direction")]
    pub upstream_direction: [f64; 3],
    /// Distance of the upstream point, in member widths D. Paper: one width.
    #[serde(default = "defaults::one")]
    pub upstream_distance_widths: f64,
    /// Drag on the velocity relative to the member (true), or on the fluid velocity as the paper
    /// writes eq. (19) (false; identical for a fixed member).
    #[serde(default = "defaults::yes")]
    pub relative_velocity: bool,
    /// Axial drag (paper section 6: after fracture, same C_D).
    #[serde(default = "defaults::axial_drag")]
    pub axial_drag: AxialDrag,
    /// λ below which a sub-member is dry, paper eq. (20): 0.5.
    #[serde(default = "defaults::lambda_surface")]
    pub lambda_surface: f64,
    /// λ above which a sub-member is fully wet, paper eq. (20): 0.9.
    #[serde(default = "defaults::lambda_inner")]
    pub lambda_inner: f64,
    /// Sub-member length, m; absent = the fluid particle diameter d (paper section 4 (1)).
    pub sub_member_length_m: Option<f64>,
    /// C_D(attack angle); absent = the default table (structure-asigauss.md §5.2).
    pub drag_coefficient: Option<DragTable>,
    /// Buoyancy, paper eq. (21).
    #[serde(default = "defaults::yes")]
    pub buoyancy: bool,
    /// Reaction on the fluid, paper eq. (24).
    #[serde(default = "defaults::yes")]
    pub reaction: bool,
    /// Where each sub-member's reaction enters the fluid (see [`ReactionSpread`]).
    #[serde(default = "defaults::reaction_spread")]
    pub reaction_spread: ReactionSpread,
    /// Which velocity the drag law uses (see [`SampledVelocity`]).
    #[serde(default = "defaults::sampled_velocity")]
    pub sampled_velocity: SampledVelocity,
}

/// Which velocity enters the drag law, paper eq. (19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SampledVelocity {
    /// The velocity sampled at the upstream point, as eq. (19) is written: it includes the
    /// slowing of the flow by the member's own reaction (eq. (24)).
    Paper,
    /// The sampled velocity with the member's own reactions' disturbance removed (a linearised
    /// estimate; other members' wakes stay), docs/coupling.md.
    Undisturbed,
    /// The sampled velocity less the velocity the reactions induced at the point, which the
    /// fluid computes itself from a linear companion of its projection step (the wire's
    /// [`crate::wire::Sample::induced_velocity_m_s`]; docs/coupling.md, "The reaction-induced
    /// velocity"). One member only for now: the fluid keeps one field for all reactions.
    Induced,
}

/// Where a sub-member's reaction −f_D is applied to the fluid (paper eq. (24) spreads it with
/// the kernel around a point).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReactionSpread {
    /// The paper's eq. (24) literally: one point, the sub-member's centroid.
    Centroid,
    /// Eq. (24) at points that tile the member's cross-section (spacing at most the particle
    /// diameter d, the force shared equally): the reaction acts on the fluid where the member
    /// is. For a member thinner than d this is the centroid alone, as in the paper; for a
    /// member several d wide it keeps the whole drag of a d-long slice from acting on the few
    /// particles within r_e of its axis (docs/paper-reproduction.md, "5.1 at the paper's
    /// resolution").
    Section,
}

impl Default for Coupling {
    fn default() -> Self {
        Coupling {
            upstream: defaults::upstream(),
            upstream_direction: defaults::upstream_direction(),
            upstream_distance_widths: 1.0,
            relative_velocity: true,
            axial_drag: defaults::axial_drag(),
            lambda_surface: defaults::lambda_surface(),
            lambda_inner: defaults::lambda_inner(),
            sub_member_length_m: None,
            drag_coefficient: None,
            buoyancy: true,
            reaction: true,
            reaction_spread: defaults::reaction_spread(),
            sampled_velocity: defaults::sampled_velocity(),
        }
    }
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// VTU snapshot interval, s; absent = end time / 20; 0 = no VTU output.
    pub vtk_interval_s: Option<f64>,
    /// Write PNG plots of forces and probes at the end.
    #[serde(default = "defaults::yes")]
    pub plots: bool,
    /// Reference data (experiments, closed forms) drawn over a probe's plot and compared with it.
    #[serde(default, rename = "reference")]
    pub references: Vec<Reference>,
    /// Times at which a side-view PNG of particles and members is drawn (each must be a
    /// snapshot time), s.
    #[serde(default)]
    pub images_at_s: Vec<f64>,
    /// Checkpoint interval, s (rounded to whole windows); absent or 0 = no checkpoints
    /// (`coordinator run --checkpoint-every-s` sets it; docs/protocol.md, "Checkpoints").
    pub checkpoint_every_s: Option<f64>,
    /// How many complete checkpoints are kept (the newest); default 2, so that
    /// `coordinator resume --from-previous` has one to fall back on.
    #[serde(default = "defaults::checkpoint_keep")]
    pub checkpoint_keep: u64,
    /// Which members get rows in `forces.csv`: names or patterns (`*` any run of characters,
    /// `?` one character); default `["*"]`, every member.
    #[serde(default = "defaults::forces_members")]
    pub forces_members: Vec<String>,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            vtk_interval_s: None,
            plots: true,
            references: Vec::new(),
            images_at_s: Vec::new(),
            checkpoint_every_s: None,
            checkpoint_keep: defaults::checkpoint_keep(),
            forces_members: defaults::forces_members(),
        }
    }
}

impl Output {
    /// Whether member `name` gets rows in `forces.csv` (`forces_members`).
    pub fn writes_forces_of(&self, name: &str) -> bool {
        self.forces_members.iter().any(|p| glob_match(p, name))
    }

    /// Windows between checkpoints with windows of `dt_s` (0 = none).
    pub fn checkpoint_every(&self, dt_s: f64) -> u64 {
        match self.checkpoint_every_s {
            Some(t) if t > 0.0 => ((t / dt_s).round() as u64).max(1),
            _ => 0,
        }
    }

    /// Windows between snapshots for a run of `end_time_s` with `dt_s` (0 = no snapshots).
    pub fn snapshot_every(&self, end_time_s: f64, dt_s: f64) -> u64 {
        let interval = self.vtk_interval_s.unwrap_or(end_time_s / 20.0);
        if interval <= 0.0 {
            0
        } else {
            ((interval / dt_s).round() as u64).max(1)
        }
    }
}

/// Whether `name` matches `pattern`: `*` stands for any run of characters (none included),
/// `?` for one character, every other character for itself (case-sensitive).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    let (mut i, mut j) = (0, 0);
    // The last `*` seen and the name position it was tried at (backtracking point).
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || (p[i] != '*' && p[i] == n[j])) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            // let the last `*` take one more character
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|c| *c == '*')
}

/// `[[output.reference]]`: a two-column CSV (lines starting with `#` are comments, then one
/// header line) compared with a probe. Its columns may be non-dimensional: a reference point
/// (x, y) is drawn at time `x · time_scale_s` with value `y · value_scale + value_offset`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// The probe column it belongs to.
    pub probe: String,
    /// The CSV file, relative to the case folder.
    pub file: String,
    /// Legend label.
    pub label: String,
    /// Seconds per unit of the file's first column.
    #[serde(default = "defaults::one")]
    pub time_scale_s: f64,
    /// Probe units per unit of the file's second column.
    #[serde(default = "defaults::one")]
    pub value_scale: f64,
    /// Added after scaling, in probe units.
    #[serde(default)]
    pub value_offset: f64,
    /// The largest time by which the probe may lead the reference in the comparison, s (the
    /// best lead in [0, max_lead_s] is chosen and reported). Default 0: no shift. For a dam
    /// break the experiment's gate took time to open, so the numerical front leads
    /// (fluid-isph.md §8.2).
    #[serde(default)]
    pub max_lead_s: f64,
    /// Reference points before this time are left out of the comparison, s (default: none).
    #[serde(default)]
    pub compare_from_s: Option<f64>,
    /// Reference points after this time are left out of the comparison, s (default: none).
    #[serde(default)]
    pub compare_to_s: Option<f64>,
}

impl Case {
    /// Parses case text (already merged with overrides). Errors carry the dotted key path.
    pub fn parse(text: &str) -> Result<Case, crate::ProtocolError> {
        let value: toml::Table = toml::from_str(text)
            .map_err(|e| crate::ProtocolError::Case(format!("TOML syntax: {}", e.message())))?;
        Case::from_table(value)
    }

    /// Builds a case from a parsed table; an error names the key (for a missing or unknown
    /// key, the key itself: `fluid.particle_diameter_m`, `probe[2].positon_m`). A non-finite
    /// float anywhere in the table is refused first.
    pub fn from_table(table: toml::Table) -> Result<Case, crate::ProtocolError> {
        if let Some((key, value)) = non_finite_floats(&table).into_iter().next() {
            return Err(crate::ProtocolError::Case(format!(
                "key `{key}`: {}",
                finite::reason(value)
            )));
        }
        from_value_at(toml::Value::Table(table), "").map_err(|(key, reason)| {
            if key.is_empty() {
                crate::ProtocolError::Case(reason)
            } else {
                crate::ProtocolError::Case(format!("key `{key}`: {reason}"))
            }
        })
    }

    /// The member index by name.
    pub fn member_index(&self, name: &str) -> Option<usize> {
        self.members.iter().position(|m| m.name == name)
    }

    /// The material by name.
    pub fn material(&self, name: &str) -> Option<&Material> {
        self.materials.iter().find(|m| m.name == name)
    }

    /// Whether the case has a fluid participant.
    pub fn has_fluid(&self) -> bool {
        self.fluid.is_some()
    }

    /// Whether the case has a structure participant.
    pub fn has_structure(&self) -> bool {
        !self.members.is_empty()
    }

    /// The structure section, defaulted when members exist without one.
    pub fn structure_section(&self) -> StructureSection {
        self.structure.clone().unwrap_or_default()
    }

    /// Number of windows: end time over dt, rounded to the nearest whole step.
    pub fn n_steps(&self) -> u64 {
        (self.run.end_time_s / self.run.dt_s).round().max(0.0) as u64
    }
}

/// Deserializes `value`, the table found at dotted key `prefix` of a case (empty: the whole
/// case), into `T`; an error is (key, reason) with the key that is wrong, as
/// [`Case::from_table`] names it (the coordinator reads the tables it expands, such as
/// `[[member_array]]`, with it).
pub fn from_value_at<T: serde::de::DeserializeOwned>(
    value: toml::Value,
    prefix: &str,
) -> Result<T, (String, String)> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().message().trim().to_string();
        let (key, reason) = key_and_reason(&path, &message);
        let key = match (prefix.is_empty(), key.is_empty()) {
            (true, _) => key,
            (false, true) => prefix.to_string(),
            (false, false) if key.starts_with('[') => format!("{prefix}{key}"),
            (false, false) => format!("{prefix}.{key}"),
        };
        (key, reason)
    })
}

/// The key and reason of a schema error at serde path `path` (`.` = the top level): a missing
/// or unknown key, or a key named by a probe's own reader (``key `x`: …``), is appended to the
/// path, so that the key named is the one that is wrong.
fn key_and_reason(path: &str, message: &str) -> (String, String) {
    let parent = if path == "." { "" } else { path };
    let join = |child: &str| {
        if parent.is_empty() {
            child.to_string()
        } else {
            format!("{parent}.{child}")
        }
    };
    let between = |text: &str, prefix: &str| {
        text.strip_prefix(prefix)
            .and_then(|r| r.split_once('`'))
            .map(|(k, rest)| (k.to_string(), rest.to_string()))
    };
    if let Some((key, rest)) = between(message, "key `")
        && let Some(reason) = rest.strip_prefix(": ")
    {
        return (join(&key), reason.to_string());
    }
    if let Some((key, _)) = between(message, "missing field `") {
        return (join(&key), "required key is missing".into());
    }
    if let Some((key, rest)) = between(message, "unknown field `") {
        // serde's path already ends with the unknown key.
        let key = if parent == key || parent.ends_with(&format!(".{key}")) {
            parent.to_string()
        } else {
            join(&key)
        };
        let expected = rest.trim_start_matches(',').trim();
        let reason = match expected {
            "there are no fields" => "unknown key (this table takes no keys)".to_string(),
            e => format!("unknown key, {e}"),
        };
        return (key, reason);
    }
    (parent.to_string(), message.to_string())
}

#[cfg(test)]
mod tests;
