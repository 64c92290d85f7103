//! Per-step statistics returned by [`crate::Fluid::step`].

/// Wall-clock time of each phase of one step, s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Neighbour lists and wall images (start of step) plus the end-of-step reorder, cell
    /// list and wall proximity.
    pub neighbours_s: f64,
    /// Summation density, moment matrices and λ_min.
    pub density_s: f64,
    /// Free-surface detection (both stages) and the singular-blob guard.
    pub free_surface_s: f64,
    /// PPE matrix and right-hand side.
    pub ppe_assembly_s: f64,
    /// Preconditioner set-up and the CG solve.
    pub ppe_solve_s: f64,
    /// Everything else: predictor (viscosity), corrector, position update, checks.
    pub rest_s: f64,
}

impl PhaseTimes {
    /// Sum of all phases.
    pub fn total_s(&self) -> f64 {
        self.neighbours_s
            + self.density_s
            + self.free_surface_s
            + self.ppe_assembly_s
            + self.ppe_solve_s
            + self.rest_s
    }

    /// Element-wise sum.
    pub fn add(&mut self, o: &PhaseTimes) {
        self.neighbours_s += o.neighbours_s;
        self.density_s += o.density_s;
        self.free_surface_s += o.free_surface_s;
        self.ppe_assembly_s += o.ppe_assembly_s;
        self.ppe_solve_s += o.ppe_solve_s;
        self.rest_s += o.rest_s;
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    /// Index of the step just completed (1 for the first).
    pub step: u64,
    /// Simulated time after the step, s.
    pub time_s: f64,
    /// Time step used, s.
    pub dt_s: f64,
    /// CG iterations of the PPE solve.
    pub ppe_iterations: usize,
    /// Final relative residual of the PPE solve.
    pub ppe_relative_residual: f64,
    /// Unknown pressures (fluid not on the free surface, plus solid particles).
    pub n_unknowns: usize,
    /// Fluid particles flagged free surface.
    pub n_free_surface: usize,
    /// Particles that needed Marrone's stage-2 scan.
    pub n_surface_candidates: usize,
    /// Blobs without a free-surface particle whose top particle was pinned to p = 0.
    pub n_pinned_blobs: usize,
    /// Approaching particle pairs closer than the collision distance (collision model).
    pub n_collisions: usize,
    /// Particles moved back by the wall safety net.
    pub n_wall_corrections: usize,
    /// Largest fluid speed after the step, m/s.
    pub max_speed_m_s: f64,
    /// CFL number max|v| dt/d after the step (the next step is refused above `max_cfl`).
    pub cfl: f64,
    /// Sample points answered since the previous step without a neighbour search, because
    /// they lay at least r_e outside the particles' bounding box (`Fluid::sample`).
    pub n_samples_skipped: usize,
    /// Whether this step searched the neighbour pairs (always without a Verlet skin; with one,
    /// only after a particle moved more than skin/2).
    pub neighbour_search: bool,
    /// Phase timings.
    pub timings: PhaseTimes,
}
