//! `fluid-proc`: the ISPH library as a participant of a coupled run.
//!
//! Thin glue: maps the case (tank, obstacles, water, resolved bodies, physics, `[fluid.options]`
//! as [`IsphParams`]) onto a [`FluidSetup`], answers sample points with [`Fluid::sample`], applies
//! point reactions with [`Fluid::set_point_reactions`] (paper eq. (24)) and steps with
//! [`Fluid::step`]. All physics is in the library.

use std::path::Path;
use std::process::ExitCode;

use fluid_proc::{
    BoxFaces, BoxObstacle, BoxWalls, Fluid, FluidError, FluidSetup, IsphParams, ParticleKind,
    PointSample, WaterBlock,
};
use protocol::case::{Case, Component, ProbeKind, SampledVelocity};
use protocol::control::ReactionKernel;
use protocol::fault::FaultKind;
use protocol::runtime::{
    CheckError, FluidSolver, Participant, Setup, SolverError, StepReport, Window, parse_options,
    run_fluid,
};
use protocol::wire::{
    PARTICLE_FREE_SURFACE, PARTICLE_SOLID, ParticleRecord, PointReaction, Sample, SamplePoint,
};

const OPTIONS: &str = "fluid.options";

/// A fluid probe of the case.
enum Probe {
    SurgeFront,
    ColumnHeight(f64),
    WaterLevel([f64; 2]),
    Pressure([f64; 3]),
    FacePressure([f64; 3]),
    Velocity([f64; 3], Component),
}

struct IsphParticipant {
    fluid: Fluid,
    probe_names: Vec<String>,
    probes: Vec<Probe>,
    positions: Vec<[f64; 3]>,
    answers: Vec<PointSample>,
    centroids: Vec<[f64; 3]>,
    fallbacks: Vec<[f64; 3]>,
    forces: Vec<[f64; 3]>,
    faults: Vec<(FaultKind, u64)>,
}

/// Maps the case onto the library's setup; errors name the case key.
fn setup_of(case: &Case) -> Result<FluidSetup, CheckError> {
    let f = case
        .fluid
        .as_ref()
        .ok_or_else(|| CheckError::new("fluid", "the case has no [fluid] section"))?;
    let params: IsphParams = parse_options(&f.options, OPTIONS)?;
    Ok(FluidSetup {
        particle_diameter_m: f.particle_diameter_m,
        dt_s: case.run.dt_s,
        density_kg_m3: case.physics.water_density_kg_m3,
        kinematic_viscosity_m2_s: case.physics.kinematic_viscosity_m2_s,
        gravity_m_s2: case.physics.gravity_m_s2,
        tank: BoxWalls {
            min_m: case.tank.min_m,
            max_m: case.tank.max_m,
            faces: BoxFaces {
                z_max: !case.tank.open_top,
                ..BoxFaces::default()
            },
            periodic: [
                case.tank.periodic.iter().any(|a| a == "x"),
                case.tank.periodic.iter().any(|a| a == "y"),
                false,
            ],
        },
        obstacles: case
            .obstacles
            .iter()
            .map(|o| BoxObstacle {
                min_m: o.min_m,
                max_m: o.max_m,
            })
            .collect(),
        polygons: Vec::new(),
        water: f
            .water
            .iter()
            .map(|w| WaterBlock {
                min_m: w.min_m,
                max_m: w.max_m,
                initial_velocity_m_s: [0.0; 3],
            })
            .collect(),
        resolved_bodies: f.resolved_bodies.clone(),
        wave_makers: f.wave_makers.clone(),
        params,
    })
}

/// A library error as a solver error of the right class.
fn solver_error(e: FluidError) -> SolverError {
    match e {
        FluidError::InvalidSetup { .. } | FluidError::Checkpoint { .. } => {
            SolverError::config(e.to_string())
        }
        _ => SolverError::numerical(e.to_string()),
    }
}

fn probes_of(case: &Case) -> (Vec<String>, Vec<Probe>) {
    let mut names = Vec::new();
    let mut probes = Vec::new();
    for p in &case.probes {
        let probe = match &p.kind {
            ProbeKind::SurgeFront => Probe::SurgeFront,
            ProbeKind::ColumnHeight { x_max_m } => Probe::ColumnHeight(*x_max_m),
            ProbeKind::WaterLevel { position_m } => Probe::WaterLevel(*position_m),
            ProbeKind::Pressure { position_m } => Probe::Pressure(*position_m),
            ProbeKind::FacePressure { position_m, .. } => Probe::FacePressure(*position_m),
            ProbeKind::Velocity {
                position_m,
                component,
            } => Probe::Velocity(*position_m, *component),
            ProbeKind::Displacement { .. } | ProbeKind::Centroid { .. } => continue,
        };
        names.push(p.name.clone());
        probes.push(probe);
    }
    (names, probes)
}

impl IsphParticipant {
    /// The participant of the case of `setup`, its fluid built by `build` from the library's
    /// setup ([`Fluid::new`] for a new run, [`Fluid::restore`] for a resumed one).
    fn with_fluid(
        setup: &Setup,
        build: impl FnOnce(FluidSetup) -> Result<Fluid, FluidError>,
    ) -> Result<Self, SolverError> {
        let lib_setup = setup_of(&setup.case)
            .map_err(|e| SolverError::config(format!("key `{}`: {}", e.key, e.reason)))?;
        let mut fluid = build(lib_setup).map_err(solver_error)?;
        let c = &setup.case.coupling;
        let asked = c.sampled_velocity == SampledVelocity::Induced || fluid.params().induced_field;
        if c.reaction && asked {
            fluid.enable_induced_field();
        }
        let (mut probe_names, probes) = probes_of(&setup.case);
        for body in fluid.resolved_body_forces() {
            probe_names.extend(body.channels().into_iter().map(|(name, _)| name));
        }
        Ok(IsphParticipant {
            fluid,
            probe_names,
            probes,
            positions: Vec::new(),
            answers: Vec::new(),
            centroids: Vec::new(),
            fallbacks: Vec::new(),
            forces: Vec::new(),
            faults: protocol::fault::requested(),
        })
    }
}

impl Participant for IsphParticipant {
    const NAME: &'static str = "fluid-proc (ISPH)";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const CHECKPOINTS: bool = true;

    fn check(case: &Case, _case_dir: &Path) -> Vec<CheckError> {
        match setup_of(case).and_then(|s| {
            s.check()
                .map_err(|e| CheckError::new("fluid", e.to_string()))
        }) {
            Ok(()) => Vec::new(),
            Err(e) => vec![e],
        }
    }

    fn start(setup: &Setup) -> Result<Self, SolverError> {
        IsphParticipant::with_fluid(setup, Fluid::new)
    }

    /// The fluid's state ([`Fluid::save_state`]); the participant's own buffers are scratch of
    /// one window and the fault list is read again from the environment on restore.
    fn save(&self, out: &mut Vec<u8>) -> Result<(), SolverError> {
        self.fluid.save_state(out).map_err(solver_error)
    }

    fn restore(setup: &Setup, state: &[u8]) -> Result<Self, SolverError> {
        let solver = IsphParticipant::with_fluid(setup, |s| Fluid::restore(s, state))?;
        // One fluid step per window.
        let steps = solver.fluid.step_count();
        if steps != setup.resume_step {
            return Err(SolverError::config(format!(
                "fluid checkpoint: its state is after {steps} steps, the run resumes after {} \
                 windows",
                setup.resume_step
            )));
        }
        Ok(solver)
    }

    fn probe_names(&self) -> Vec<String> {
        self.probe_names.clone()
    }

    fn probes(&self, out: &mut Vec<f64>) {
        out.clear();
        for p in &self.probes {
            out.push(match p {
                Probe::SurgeFront => self.fluid.surge_front_x_m(),
                Probe::ColumnHeight(x) => self.fluid.column_height_m(*x),
                Probe::WaterLevel(at) => self.fluid.water_level_m(*at),
                Probe::Pressure(at) => self.fluid.pressure_at(*at),
                Probe::FacePressure(at) => self.fluid.water_pressure_at(*at),
                Probe::Velocity(at, c) => {
                    let mut s = [PointSample::default()];
                    self.fluid.sample(&[*at], &mut s);
                    c.of(s[0].velocity_m_s)
                }
            });
        }
        for body in self.fluid.resolved_body_forces() {
            out.extend(body.channels().into_iter().map(|(_, v)| v));
        }
    }

    fn counts(&self) -> Vec<(String, u64)> {
        let view = self.fluid.particles();
        let solid = view
            .kind
            .iter()
            .filter(|k| **k != ParticleKind::Fluid)
            .count();
        vec![
            ("particles".into(), self.fluid.n_fluid_particles() as u64),
            ("solid_particles".into(), solid as u64),
        ]
    }
}

impl FluidSolver for IsphParticipant {
    fn reaction_kernel(&self) -> Option<ReactionKernel> {
        // 257 points: the chord integrals of the interpolated table agree with a fine sum of W
        // within 0.3 % (coordinator test `ray_integrals_match_a_fine_sum`).
        Some(ReactionKernel {
            radius_m: self.fluid.influence_radius_m(),
            profile: self.fluid.reaction_kernel_profile(257),
        })
    }

    fn sample(&mut self, points: &[SamplePoint], out: &mut Vec<Sample>) -> Result<(), SolverError> {
        self.positions.clear();
        self.positions.extend(points.iter().map(|p| p.position_m));
        self.answers.clear();
        self.answers.resize(points.len(), PointSample::default());
        self.fluid.sample(&self.positions, &mut self.answers);
        out.extend(self.answers.iter().map(|a| Sample {
            velocity_m_s: a.velocity_m_s,
            lambda_min: a.lambda_min,
            n_neighbours: a.n_neighbours as u64,
            induced_velocity_m_s: a.induced_velocity_m_s,
        }));
        Ok(())
    }

    fn advance(
        &mut self,
        window: &Window,
        reactions: &[PointReaction],
    ) -> Result<StepReport, SolverError> {
        self.centroids.clear();
        self.fallbacks.clear();
        self.forces.clear();
        for r in reactions {
            self.centroids.push(r.centroid_m);
            self.fallbacks.push(r.fallback_m);
            self.forces.push(r.force_n);
        }
        let applied = self
            .fluid
            .set_point_reactions(&self.centroids, &self.fallbacks, &self.forces)
            .map_err(solver_error)?;
        if protocol::fault::armed(&self.faults, FaultKind::VelocityNan, window.step) {
            self.fluid.inject_nan_velocity();
        }
        let s = self.fluid.step(window.dt_s).map_err(solver_error)?;
        let t = &s.timings;
        let stats = vec![
            ("ppe_iterations".into(), s.ppe_iterations as f64),
            ("ppe_relative_residual".into(), s.ppe_relative_residual),
            ("ppe_unknowns".into(), s.n_unknowns as f64),
            ("free_surface_particles".into(), s.n_free_surface as f64),
            ("surface_candidates".into(), s.n_surface_candidates as f64),
            ("max_speed_m_s".into(), s.max_speed_m_s),
            ("cfl".into(), s.cfl),
            ("samples_skipped".into(), s.n_samples_skipped as f64),
            ("neighbours_s".into(), t.neighbours_s),
            ("density_s".into(), t.density_s),
            ("free_surface_s".into(), t.free_surface_s),
            ("ppe_assembly_s".into(), t.ppe_assembly_s),
            ("ppe_solve_s".into(), t.ppe_solve_s),
            ("rest_s".into(), t.rest_s),
            ("reaction_applied_x_n".into(), applied.total_applied_n[0]),
            ("reaction_applied_y_n".into(), applied.total_applied_n[1]),
            ("reaction_applied_z_n".into(), applied.total_applied_n[2]),
            (
                "reactions_at_fallback".into(),
                applied.at_fallback.len() as f64,
            ),
            (
                "reactions_without_support".into(),
                applied.without_support.len() as f64,
            ),
            ("volume_m3".into(), self.fluid.volume_m3()),
        ];
        Ok(StepReport {
            stats,
            events: Vec::new(),
        })
    }

    fn snapshot(&self, out: &mut Vec<ParticleRecord>) {
        out.clear();
        let v = self.fluid.particles();
        out.extend((0..v.positions_m.len()).map(|i| {
            let mut flags = 0;
            if v.free_surface[i] {
                flags |= PARTICLE_FREE_SURFACE;
            }
            if v.kind[i] != ParticleKind::Fluid {
                flags |= PARTICLE_SOLID;
            }
            ParticleRecord {
                id: v.id[i],
                flags,
                position_m: v.positions_m[i],
                velocity_m_s: v.velocities_m_s[i],
                pressure_pa: v.pressure_pa[i],
                lambda_min: v.lambda_min[i],
            }
        }));
    }
}

fn main() -> ExitCode {
    run_fluid::<IsphParticipant>()
}
