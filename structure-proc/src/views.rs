//! Plain-data views the coupling and the outputs read: element segments, element snapshots, events,
//! step statistics and energies.

use crate::element::asi_gauss::HingeEnd;

/// Geometry of one live element for the coupling (architecture step 1: "element segments at t_n").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Stable element id (never reused).
    pub element_id: u64,
    /// Original member index (kept after fracture).
    pub member: usize,
    /// End positions (node 1, node 2), m. xi = -1 at the first, +1 at the second.
    pub end_positions_m: [[f64; 3]; 2],
    /// End velocities, m/s.
    pub end_velocities_m_s: [[f64; 3]; 2],
    /// Local section axis x' (the `width_m` direction), unit vector in global axes.
    pub axis_x: [f64; 3],
    /// Section side along x', m.
    pub width_m: f64,
    /// Section side along y', m.
    pub depth_m: f64,
    /// The original member has fractured somewhere.
    pub member_fractured: bool,
}

/// Snapshot of one element for output (VTU).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementView {
    /// Stable element id.
    pub element_id: u64,
    /// Original member index.
    pub member: usize,
    /// Stable ids of the two nodes.
    pub node_ids: [u64; 2],
    /// End positions, m.
    pub end_positions_m: [[f64; 3]; 2],
    /// End displacements from the initial configuration, m.
    pub end_displacements_m: [[f64; 3]; 2],
    /// Local section axis x', unit vector in global axes.
    pub axis_x: [f64; 3],
    /// Section side along x', m.
    pub width_m: f64,
    /// Section side along y', m.
    pub depth_m: f64,
    /// Section forces (N, Q_x, Q_y, M_x, M_y, M_z) at the stress-evaluation point, N and N m (local axes).
    pub section_forces: [f64; 6],
    /// Section forces at the two element ends (moments extrapolated linearly, §2.2).
    pub end_section_forces: [[f64; 6]; 2],
    /// Integration point s in [-1, 1].
    pub integration_point: f64,
    /// Plastic hinge at one end, if any.
    pub plastic_hinge: Option<HingeEnd>,
    /// This element fractured (its forces were released).
    pub fractured: bool,
}

/// Something that happened during a step.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum StructureEvent {
    /// An element met the fracture criterion eq. (17) and split.
    Fracture(FractureEvent),
}

/// A fracture (seed eq. (17)).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FractureEvent {
    /// Simulated time at the end of the step, s.
    pub time_s: f64,
    /// Step counter (1 = first step).
    pub step: u64,
    /// Original member index.
    pub member: usize,
    /// Member name.
    pub member_name: String,
    /// Fractured element id.
    pub element_id: u64,
    /// Node the element separated from (keeps supports and other elements).
    pub node_id: u64,
    /// New node id carried by the fractured element (`None` when nothing was attached to separate from).
    pub new_node_id: Option<u64>,
    /// Position of the fracture section, m.
    pub position_m: [f64; 3],
    /// The five ratios of eq. (17): chi_x/chi_x^c, chi_y/chi_y^c, eps_zz/eps_zz^c, eps_xz/eps_xz^c,
    /// eps_yz/eps_yz^c.
    pub ratios: [f64; 5],
    /// Left-hand side of eq. (17) (>= 1).
    pub criterion: f64,
    /// Mass and momenta of the whole structure just before and just after this split
    /// (`structure-asigauss.md` §4.2 step 3: unchanged up to round-off).
    pub balance: SplitBalance,
}

/// Totals of the whole structure before (index 0) and after (index 1) one fracture split.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct SplitBalance {
    /// Total mass, kg.
    pub mass_kg: [f64; 2],
    /// Linear momentum sum m v, kg m/s.
    pub linear_momentum: [[f64; 3]; 2],
    /// Angular momentum about the origin, sum (x x m v + J omega), kg m^2/s.
    pub angular_momentum: [[f64; 3]; 2],
}

/// Cost and state summary of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepStats {
    /// Step counter after the step.
    pub step: u64,
    /// Time at the end of the step, s.
    pub time_s: f64,
    /// Wall time of the whole step, s.
    pub wall_s: f64,
    /// Assembly of K_eff and rhs, s.
    pub assembly_s: f64,
    /// Numeric (and, when `symbolic_factorization`, symbolic) factorisation, s.
    pub factorization_s: f64,
    /// Triangular solves, s.
    pub solve_s: f64,
    /// State update, element matrices of the new state, hinge and fracture checks, s.
    pub update_s: f64,
    /// Contact detection, s.
    pub contact_s: f64,
    /// A symbolic factorisation was computed this step (first step or topology change).
    pub symbolic_factorization: bool,
    /// Degrees of freedom (6 per node).
    pub dofs: usize,
    /// Stored entries of the upper triangle of K_eff.
    pub nnz: usize,
    /// Live elements.
    pub elements: usize,
    /// Plastic hinges after the step.
    pub plastic_hinges: usize,
    /// Hinges formed in this step.
    pub hinges_formed: usize,
    /// Hinges that unloaded in this step.
    pub hinges_unloaded: usize,
    /// Fractures in this step.
    pub fractures: usize,
    /// Active contacts for the next step.
    pub active_contacts: usize,
    /// Largest translational increment, m.
    pub max_increment_m: f64,
    /// Largest nodal rotation increment |d theta|, rad.
    pub max_rotation_increment_rad: f64,
}

/// Energies for health checks, J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energies {
    /// Kinetic energy 1/2 v^T M v (translation and rotation).
    pub kinetic_j: f64,
    /// Elastic strain energy stored in the elements, sum 1/2 l sigma^T D^-1 sigma.
    pub strain_j: f64,
    /// Penalty energy of the active contacts, sum 1/2 k_n delta^2 (0 without contact).
    pub contact_j: f64,
    /// Work of the external forces (self-weight, prescribed and coupling point loads; not the contact
    /// forces, whose elastic part is `contact_j`), trapezoidal.
    pub external_work_j: f64,
    /// Sum over steps of |work of the external forces in the step|, J: the energy scale of the
    /// energy-balance check.
    pub absolute_work_j: f64,
}

impl Energies {
    /// Kinetic + strain + contact energy, J.
    pub fn mechanical_j(&self) -> f64 {
        self.kinetic_j + self.strain_j + self.contact_j
    }
}
