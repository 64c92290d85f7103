//! `prescribed-flow`: a reference fluid participant with an analytic flow field.
//!
//! It verifies the framework (the coupling model's drag and buoyancy against closed forms) and
//! shows the smallest complete fluid participant. The velocity is uniform, or varies linearly in
//! z from `bottom_velocity_m_s` at the tank floor to `velocity_m_s` at the free surface; λ_min is
//! 1 below the flat surface at `surface_height_m` and 0 above it, or, with `surface_ramp`, falls
//! linearly over one particle diameter d centred on the surface, like the λ of a particle fluid
//! (λ = 0.5 at the surface). Point reactions are summed and reported (probes
//! `reaction_sum_{x,y,z}_n`, and `reaction_applied_{x,y,z}_n` in each step report), so the
//! momentum balance across the seam can be checked.
//!
//! It depends on `protocol` only.

use std::path::Path;
use std::process::ExitCode;

use protocol::case::{Case, ProbeKind};
use protocol::control::ReactionKernel;
use protocol::runtime::{
    CheckError, FluidSolver, Participant, Setup, SolverError, StepReport, Window, parse_options,
    run_fluid,
};
use protocol::wire::{ParticleRecord, PointReaction, Sample, SamplePoint};
use serde::Deserialize;

/// `[fluid.options]` of this solver.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Options {
    /// Velocity at the free surface (the whole depth for a uniform flow), m/s.
    velocity_m_s: [f64; 3],
    /// Velocity at the tank floor, m/s; absent = `velocity_m_s` (uniform flow).
    bottom_velocity_m_s: Option<[f64; 3]>,
    /// Height of the flat free surface, m.
    surface_height_m: f64,
    /// λ falls linearly over one particle diameter around the surface instead of jumping.
    #[serde(default)]
    surface_ramp: bool,
}

struct PrescribedFlow {
    options: Options,
    floor_z: f64,
    d: f64,
    density: f64,
    gravity: f64,
    front_x: f64,
    probes: Vec<Probe>,
    reaction_sum: [f64; 3],
}

const KEY: &str = "fluid.options";

/// A case probe of the fluid role, answered from the analytic field.
struct Probe {
    name: String,
    kind: ProbeKind,
}

fn options_of(case: &Case) -> Result<Options, CheckError> {
    let table = case
        .fluid
        .as_ref()
        .map(|f| f.options.clone())
        .unwrap_or_default();
    parse_options(&table, KEY)
}

impl PrescribedFlow {
    fn velocity(&self, z: f64) -> [f64; 3] {
        let top = self.options.velocity_m_s;
        let Some(bottom) = self.options.bottom_velocity_m_s else {
            return top;
        };
        let h = self.options.surface_height_m;
        let w = ((z - self.floor_z) / (h - self.floor_z)).clamp(0.0, 1.0);
        [0, 1, 2].map(|k| bottom[k] + w * (top[k] - bottom[k]))
    }

    fn lambda(&self, z: f64) -> f64 {
        let h = self.options.surface_height_m;
        if self.options.surface_ramp {
            (0.5 + (h - z) / self.d).clamp(0.0, 1.0)
        } else if z < h {
            1.0
        } else if z > h {
            0.0
        } else {
            0.5
        }
    }
}

impl Participant for PrescribedFlow {
    const NAME: &'static str = "prescribed-flow";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");

    fn check(case: &Case, _case_dir: &Path) -> Vec<CheckError> {
        let mut problems = Vec::new();
        match options_of(case) {
            Err(e) => problems.push(e),
            Ok(o) => {
                let (lo, hi) = (case.tank.min_m[2], case.tank.max_m[2]);
                if !(o.surface_height_m > lo && o.surface_height_m <= hi) {
                    problems.push(CheckError::new(
                        format!("{KEY}.surface_height_m"),
                        format!(
                            "must lie above the tank floor ({lo} m) and not above its top ({hi} m)"
                        ),
                    ));
                }
                let all = o
                    .velocity_m_s
                    .iter()
                    .chain(o.bottom_velocity_m_s.iter().flatten());
                if !all.clone().all(|v| v.is_finite()) {
                    problems.push(CheckError::new(
                        format!("{KEY}.velocity_m_s"),
                        "must be finite",
                    ));
                }
            }
        }
        problems
    }

    fn start(setup: &Setup) -> Result<Self, SolverError> {
        let case = &setup.case;
        let options = options_of(case)
            .map_err(|e| SolverError::config(format!("{}: {}", e.key, e.reason)))?;
        let d = case
            .fluid
            .as_ref()
            .map(|f| f.particle_diameter_m)
            .ok_or_else(|| SolverError::config("the case has no [fluid] section"))?;
        let probes = case
            .probes
            .iter()
            .filter(|p| p.kind.role() == protocol::Role::Fluid)
            .map(|p| Probe {
                name: p.name.clone(),
                kind: p.kind.clone(),
            })
            .collect();
        let g = case.physics.gravity_m_s2;
        Ok(PrescribedFlow {
            options,
            floor_z: case.tank.min_m[2],
            d,
            density: case.physics.water_density_kg_m3,
            gravity: (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt(),
            front_x: case.tank.max_m[0],
            probes,
            reaction_sum: [0.0; 3],
        })
    }

    fn probe_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.probes.iter().map(|p| p.name.clone()).collect();
        names.extend(["x", "y", "z"].map(|c| format!("reaction_sum_{c}_n")));
        names
    }

    fn probes(&self, out: &mut Vec<f64>) {
        out.clear();
        let h = self.options.surface_height_m;
        for p in &self.probes {
            out.push(match &p.kind {
                // the water fills the tank up to the flat surface
                ProbeKind::SurgeFront => self.front_x,
                ProbeKind::ColumnHeight { .. } => h - self.floor_z,
                ProbeKind::WaterLevel { .. } => h,
                ProbeKind::Pressure { position_m } | ProbeKind::FacePressure { position_m, .. } => {
                    self.density * self.gravity * (h - position_m[2]).max(0.0)
                }
                ProbeKind::Velocity {
                    position_m,
                    component,
                } => {
                    if position_m[2] <= h {
                        component.of(self.velocity(position_m[2]))
                    } else {
                        0.0
                    }
                }
                ProbeKind::Displacement { .. } | ProbeKind::Centroid { .. } => f64::NAN,
            });
        }
        out.extend(self.reaction_sum);
    }

    fn counts(&self) -> Vec<(String, u64)> {
        Vec::new()
    }
}

impl FluidSolver for PrescribedFlow {
    fn reaction_kernel(&self) -> Option<ReactionKernel> {
        // The prescribed field is not changed by the reactions it sums: nothing to undo.
        None
    }

    fn sample(&mut self, points: &[SamplePoint], out: &mut Vec<Sample>) -> Result<(), SolverError> {
        out.extend(points.iter().map(|p| {
            let z = p.position_m[2];
            let lambda = self.lambda(z);
            Sample {
                velocity_m_s: if lambda > 0.0 {
                    self.velocity(z)
                } else {
                    [0.0; 3]
                },
                lambda_min: lambda,
                n_neighbours: 0,
                // A prescribed flow is not changed by the reactions: nothing is induced.
                induced_velocity_m_s: [0.0; 3],
            }
        }));
        Ok(())
    }

    fn advance(
        &mut self,
        _window: &Window,
        reactions: &[PointReaction],
    ) -> Result<StepReport, SolverError> {
        let mut sum = [0.0; 3];
        for r in reactions {
            if !r.force_n.iter().chain(&r.centroid_m).all(|v| v.is_finite()) {
                return Err(SolverError::protocol(format!(
                    "a non-finite point reaction {r:?}"
                )));
            }
            for (s, f) in sum.iter_mut().zip(r.force_n) {
                *s += f;
            }
        }
        self.reaction_sum = sum;
        let stats = ["x", "y", "z"]
            .iter()
            .zip(sum)
            .map(|(c, v)| (format!("reaction_applied_{c}_n"), v))
            .collect();
        Ok(StepReport {
            stats,
            events: Vec::new(),
        })
    }

    fn snapshot(&self, out: &mut Vec<ParticleRecord>) {
        // An analytic field has no particles.
        out.clear();
    }
}

fn main() -> ExitCode {
    run_fluid::<PrescribedFlow>()
}
