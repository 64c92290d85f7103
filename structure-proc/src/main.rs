//! `structure-proc`: the ASI-Gauss library as a participant of a coupled run.
//!
//! Thin glue: maps the case (members, materials, supports, tank and obstacles as contact walls,
//! prescribed loads, `[structure.options]` as [`AsiGaussParams`]) onto a [`StructureSetup`],
//! and the library's segments, elements and events onto the wire records. All physics is in the
//! library.

use std::path::Path;
use std::process::ExitCode;

use protocol::case::{Case, Component, ProbeKind};
use protocol::control::SolverEvent;
use protocol::runtime::{
    CheckError, Participant, Setup, SolverError, StepReport, StructureSolver, Window,
    parse_options, run_structure,
};
use protocol::wire::{
    BEAM_MEMBER_FRACTURED, BEAM_PLASTIC_HINGE, BeamRecord, ElementSegment, PointLoad,
    SEGMENT_MEMBER_FRACTURED,
};
use structure_proc::{
    AsiGaussParams, ContactWall, FractureCriticalValues, LoadHistory, Material, MemberDef,
    PrescribedLoad, RectSection, Structure, StructureEvent, StructureSetup, Support,
};

const OPTIONS: &str = "structure.options";

/// A structure probe of the case, resolved to a member index.
enum Probe {
    Displacement {
        member: usize,
        eta: f64,
        component: Component,
    },
    Centroid {
        member: usize,
        component: Component,
    },
}

struct AsiGaussParticipant {
    structure: Structure,
    probe_names: Vec<String>,
    probes: Vec<Probe>,
}

/// The contact walls of the scene: the tank's faces as half-spaces, obstacles as solid boxes.
fn walls(case: &Case) -> Vec<ContactWall> {
    let (lo, hi) = (case.tank.min_m, case.tank.max_m);
    let mut walls = Vec::new();
    for axis in 0..3 {
        let mut n = [0.0; 3];
        n[axis] = 1.0;
        walls.push(ContactWall::Plane {
            point_m: lo,
            normal: n,
        });
        if axis < 2 || !case.tank.open_top {
            n[axis] = -1.0;
            walls.push(ContactWall::Plane {
                point_m: hi,
                normal: n,
            });
        }
    }
    walls.extend(case.obstacles.iter().map(|o| ContactWall::Box {
        min_m: o.min_m,
        max_m: o.max_m,
    }));
    walls
}

/// Maps the case onto the library's setup; errors name the case key.
fn setup_of(case: &Case) -> Result<StructureSetup, CheckError> {
    let params: AsiGaussParams = parse_options(&case.structure_section().options, OPTIONS)?;
    let mut members = Vec::new();
    for (i, m) in case.members.iter().enumerate() {
        let mat = case.material(&m.material).ok_or_else(|| {
            CheckError::new(
                format!("member[{i}].material"),
                format!("no material `{}`", m.material),
            )
        })?;
        members.push(MemberDef {
            name: m.name.clone(),
            start_m: m.start_m,
            end_m: m.end_m,
            section: RectSection {
                width_m: m.section.width_m,
                depth_m: m.section.depth_m,
                shear_correction: None,
            },
            orientation: Some(m.orientation),
            material: Material {
                youngs_modulus_pa: mat.youngs_modulus_pa,
                poisson_ratio: mat.poisson_ratio,
                density_kg_m3: mat.density_kg_m3,
                yield_stress_pa: mat.yield_stress_pa,
                fracture: mat.fracture.as_ref().map(|f| FractureCriticalValues {
                    curvature_x_per_m: f.curvature_x_per_m,
                    curvature_y_per_m: f.curvature_y_per_m,
                    axial_strain: f.axial_strain,
                    shear_strain_xz: f.shear_strain_xz,
                    shear_strain_yz: f.shear_strain_yz,
                }),
            },
            support_start: Support::Custom(m.start_dofs()),
            support_end: Support::Custom(m.end_dofs()),
            asi_members: m.asi_members.map(|n| n as usize),
            initial_velocity_m_s: [0.0; 3],
        });
    }
    let mut prescribed_loads = Vec::new();
    for (i, l) in case.structure_section().loads.iter().enumerate() {
        let member = case.member_index(&l.member).ok_or_else(|| {
            CheckError::new(
                format!("structure.load[{i}].member"),
                format!("no member `{}`", l.member),
            )
        })?;
        prescribed_loads.push(PrescribedLoad {
            member,
            eta: l.eta,
            force_n: l.force_n,
            history: if l.time_s.is_empty() {
                LoadHistory::Constant
            } else {
                LoadHistory::Table {
                    time_s: l.time_s.clone(),
                    factor: l.factor.clone(),
                }
            },
        });
    }
    let setup = StructureSetup {
        gravity_m_s2: case.physics.gravity_m_s2,
        members,
        walls: walls(case),
        params,
        prescribed_loads,
    };
    setup.validate().map_err(|e| setup_check_error(&e))?;
    Ok(setup)
}

/// A setup error under the case key it is about: the library's `members[2] (post).section`
/// is the case's `member[2].section`, `params.…` is `structure.options.…`; other quantities
/// (walls, the model as a whole) under `structure`.
fn setup_check_error(e: &structure_proc::StructureError) -> CheckError {
    let key = match e {
        structure_proc::StructureError::InvalidSetup { quantity, .. } => case_key(quantity),
        _ => None,
    };
    CheckError::new(key.unwrap_or_else(|| "structure".into()), e.to_string())
}

fn case_key(quantity: &str) -> Option<String> {
    if let Some(rest) = quantity.strip_prefix("members[") {
        let (index, rest) = rest.split_once(']')?;
        let rest = rest.trim_start();
        let rest = match rest.strip_prefix('(') {
            Some(named) => named.split_once(')')?.1,
            None => rest,
        };
        return Some(format!("member[{index}]{rest}"));
    }
    if let Some(rest) = quantity.strip_prefix("prescribed_loads[") {
        return Some(format!("structure.load[{rest}"));
    }
    if let Some(rest) = quantity.strip_prefix("params.") {
        return Some(format!("{OPTIONS}.{rest}"));
    }
    (quantity == "gravity_m_s2").then(|| "physics.gravity_m_s2".into())
}

fn probes_of(case: &Case) -> (Vec<String>, Vec<Probe>) {
    let mut names = Vec::new();
    let mut probes = Vec::new();
    for p in &case.probes {
        let probe = match &p.kind {
            ProbeKind::Displacement {
                member,
                eta,
                component,
            } => case.member_index(member).map(|m| Probe::Displacement {
                member: m,
                eta: *eta,
                component: *component,
            }),
            ProbeKind::Centroid { member, component } => {
                case.member_index(member).map(|m| Probe::Centroid {
                    member: m,
                    component: *component,
                })
            }
            _ => None,
        };
        if let Some(probe) = probe {
            names.push(p.name.clone());
            probes.push(probe);
        }
    }
    (names, probes)
}

fn numerical(e: impl std::fmt::Display) -> SolverError {
    SolverError::numerical(e.to_string())
}

impl AsiGaussParticipant {
    /// The participant of `setup`: the structure at t = 0 ([`Participant::start`]), or with the
    /// state of a checkpoint put back ([`Participant::restore`]).
    fn build(setup: &Setup, state: Option<&[u8]>) -> Result<Self, SolverError> {
        let case = &setup.case;
        let lib_setup = setup_of(case)
            .map_err(|e| SolverError::config(format!("key `{}`: {}", e.key, e.reason)))?;
        let structure = match state {
            None => Structure::new(lib_setup),
            Some(bytes) => Structure::restore(lib_setup, bytes),
        }
        .map_err(|e| SolverError::config(e.to_string()))?;
        let (probe_names, probes) = probes_of(case);
        Ok(AsiGaussParticipant {
            structure,
            probe_names,
            probes,
        })
    }
}

impl Participant for AsiGaussParticipant {
    const NAME: &'static str = "structure-proc (ASI-Gauss)";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");

    /// Builds the model and checks the case's time step against the limits the structure
    /// computes up front (contact time scale), so that a run it would refuse at its first step
    /// is refused before anything starts.
    fn check(case: &Case, _case_dir: &Path) -> Vec<CheckError> {
        let setup = match setup_of(case) {
            Ok(s) => s,
            Err(e) => return vec![e],
        };
        match Structure::new(setup) {
            Err(e) => vec![setup_check_error(&e)],
            Ok(s) => match s.check_time_step(case.run.dt_s) {
                Ok(()) => Vec::new(),
                Err(e) => vec![CheckError::new("run.dt_s", e.to_string())],
            },
        }
    }

    fn start(setup: &Setup) -> Result<Self, SolverError> {
        Self::build(setup, None)
    }

    fn probe_names(&self) -> Vec<String> {
        self.probe_names.clone()
    }

    fn probes(&self, out: &mut Vec<f64>) {
        out.clear();
        for p in &self.probes {
            let value = match p {
                Probe::Displacement {
                    member,
                    eta,
                    component,
                } => self
                    .structure
                    .displacement_at(*member, *eta)
                    .map(|u| component.of(u)),
                Probe::Centroid { member, component } => self
                    .structure
                    .member_element_ids(*member)
                    .and_then(|ids| self.structure.centre_of_mass(&ids))
                    .map(|(x, _, _)| component.of(x)),
            };
            out.push(value.unwrap_or(f64::NAN));
        }
    }

    fn counts(&self) -> Vec<(String, u64)> {
        vec![
            ("elements".into(), self.structure.element_count() as u64),
            ("nodes".into(), self.structure.node_count() as u64),
        ]
    }

    const CHECKPOINTS: bool = true;

    /// The library's state ([`Structure::save_state`]); the participant itself holds nothing
    /// else that changes (the probes are resolved from the case).
    fn save(&self, out: &mut Vec<u8>) -> Result<(), SolverError> {
        self.structure
            .save_state(out)
            .map_err(|e| SolverError::numerical(e.to_string()))
    }

    /// As [`Participant::start`], with the structure's state put back from `state`
    /// ([`Structure::restore`]: a state of another case, or a corrupt one, is refused).
    fn restore(setup: &Setup, state: &[u8]) -> Result<Self, SolverError> {
        Self::build(setup, Some(state))
    }
}

impl StructureSolver for AsiGaussParticipant {
    fn segments(&self, out: &mut Vec<ElementSegment>) -> u64 {
        out.clear();
        out.extend(self.structure.segments().map(|s| ElementSegment {
            element_id: s.element_id,
            member_index: s.member as u64,
            flags: if s.member_fractured {
                SEGMENT_MEMBER_FRACTURED
            } else {
                0
            },
            x0_m: s.end_positions_m[0],
            x1_m: s.end_positions_m[1],
            v0_m_s: s.end_velocities_m_s[0],
            v1_m_s: s.end_velocities_m_s[1],
            section_axis_x: s.axis_x,
            section_size_m: [s.width_m, s.depth_m],
        }));
        self.structure.topology_epoch()
    }

    fn advance(&mut self, window: &Window, loads: &[PointLoad]) -> Result<StepReport, SolverError> {
        let loads: Vec<structure_proc::PointLoad> = loads
            .iter()
            .map(|l| structure_proc::PointLoad {
                element_id: l.element_id,
                xi: l.xi,
                force_n: l.force_n,
            })
            .collect();
        // A window whose step would rotate a node by more than the limit is advanced in halved
        // steps (up to 1/64 of the window; structure-proc/src/integration/substep.rs).
        let window_stats = self
            .structure
            .step_subdivided(window.dt_s, &loads, 6)
            .map_err(numerical)?;
        let stats = &window_stats.last;
        let events = self
            .structure
            .take_events()
            .into_iter()
            .map(|e| match e {
                StructureEvent::Fracture(f) => SolverEvent {
                    kind: "fracture".into(),
                    time_s: f.time_s,
                    member: f.member_name.clone(),
                    position_m: f.position_m,
                    detail: format!(
                        "element {} at node {}; eq. (17) criterion {:.3} (curvature x {:.3}, curvature y {:.3}, axial {:.3}, shear xz {:.3}, shear yz {:.3})",
                        f.element_id,
                        f.node_id,
                        f.criterion,
                        f.ratios[0],
                        f.ratios[1],
                        f.ratios[2],
                        f.ratios[3],
                        f.ratios[4]
                    ),
                },
            })
            .collect();
        let stats = vec![
            ("assembly_s".into(), stats.assembly_s),
            ("factorization_s".into(), stats.factorization_s),
            ("solve_s".into(), stats.solve_s),
            ("update_s".into(), stats.update_s),
            ("contact_s".into(), stats.contact_s),
            ("dofs".into(), stats.dofs as f64),
            ("plastic_hinges".into(), stats.plastic_hinges as f64),
            ("fractures".into(), stats.fractures as f64),
            ("active_contacts".into(), stats.active_contacts as f64),
            ("max_increment_m".into(), stats.max_increment_m),
            (
                "max_rotation_increment_rad".into(),
                stats.max_rotation_increment_rad,
            ),
            ("steps_in_window".into(), f64::from(window_stats.steps)),
        ];
        Ok(StepReport { stats, events })
    }

    fn snapshot(&self, out: &mut Vec<BeamRecord>) {
        out.clear();
        out.extend(self.structure.elements().map(|e| {
            let mut flags = 0;
            if e.plastic_hinge.is_some() {
                flags |= BEAM_PLASTIC_HINGE;
            }
            if e.fractured {
                flags |= BEAM_MEMBER_FRACTURED;
            }
            BeamRecord {
                element_id: e.element_id,
                member_index: e.member as u64,
                flags,
                x0_m: e.end_positions_m[0],
                x1_m: e.end_positions_m[1],
                u0_m: e.end_displacements_m[0],
                u1_m: e.end_displacements_m[1],
                section_size_m: [e.width_m, e.depth_m],
                section_forces: e.section_forces,
            }
        }));
    }
}

fn main() -> ExitCode {
    run_structure::<AsiGaussParticipant>()
}
