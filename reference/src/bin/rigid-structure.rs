//! `rigid-structure`: a reference structure participant made of rigid, straight members.
//!
//! Each case member is split into `elements_per_member` equal elements that do not deform; they
//! stand still, or all translate at the constant `tow_velocity_m_s` (a towing-tank run: a member
//! pulled through still water sees, in its own frame, a uniform stream of that speed). The
//! loads it receives are checked (known element, ξ in [−1, 1], finite force), split to the nodes
//! by paper eqs. (22)–(23), and summed per member; the sums are reported as probes
//! `<member>_load_{x,y,z}_n`. Displacement probes read the tow displacement, centroid probes the
//! member's midpoint moved by it. It shows the smallest complete structure participant and
//! verifies the load path of the framework.
//!
//! It depends on `protocol` only.

use std::collections::HashMap;
use std::path::Path;
use std::process::ExitCode;

use protocol::case::{Case, Component, ProbeKind};
use protocol::runtime::{
    CheckError, Participant, Setup, SolverError, StepReport, StructureSolver, Window,
    parse_options, run_structure,
};
use protocol::wire::{BeamRecord, ElementSegment, PointLoad};
use serde::Deserialize;

/// `[structure.options]` of this solver.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Options {
    /// Elements each member is split into.
    #[serde(default = "one")]
    elements_per_member: u32,
    /// Velocity at which every member translates, m/s (zero: fixed members).
    #[serde(default)]
    tow_velocity_m_s: [f64; 3],
}

fn one() -> u32 {
    1
}

const KEY: &str = "structure.options";
/// Most segments per member (each is one element sent every window).
const MAX_ELEMENTS: u32 = 1_000_000;

fn options_of(case: &Case) -> Result<Options, CheckError> {
    parse_options(&case.structure_section().options, KEY)
}

struct RigidStructure {
    segments: Vec<ElementSegment>,
    index: HashMap<u64, usize>,
    member_names: Vec<String>,
    member_loads: Vec<[f64; 3]>,
    /// The case's structure probes with their values at t = 0 and the component of the tow
    /// they move with (a displacement reads 0 at the start, a centroid is the member's
    /// midpoint).
    fixed_probes: Vec<(String, [f64; 3], Component)>,
    /// The segments' end positions at t = 0, m.
    initial: Vec<([f64; 3], [f64; 3])>,
    /// `tow_velocity_m_s`.
    tow: [f64; 3],
    /// Time of the segments' current positions, s.
    time_s: f64,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalized(v: [f64; 3]) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (n > 1e-12).then(|| v.map(|c| c / n))
}

impl Participant for RigidStructure {
    const NAME: &'static str = "rigid-structure";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");

    fn check(case: &Case, _case_dir: &Path) -> Vec<CheckError> {
        match options_of(case) {
            Err(e) => vec![e],
            Ok(o) if o.elements_per_member == 0 || o.elements_per_member > MAX_ELEMENTS => {
                vec![CheckError::new(
                    format!("{KEY}.elements_per_member"),
                    format!(
                        "must be between 1 and {MAX_ELEMENTS}, got {}",
                        o.elements_per_member
                    ),
                )]
            }
            Ok(o) if !o.tow_velocity_m_s.iter().all(|v| v.is_finite()) => {
                vec![CheckError::new(
                    format!("{KEY}.tow_velocity_m_s"),
                    format!("{:?} is not a finite velocity", o.tow_velocity_m_s),
                )]
            }
            Ok(_) => Vec::new(),
        }
    }

    fn start(setup: &Setup) -> Result<Self, SolverError> {
        let case = &setup.case;
        let options = options_of(case)
            .map_err(|e| SolverError::config(format!("{}: {}", e.key, e.reason)))?;
        let n = options.elements_per_member;
        let mut segments = Vec::new();
        for (m, member) in case.members.iter().enumerate() {
            let (a, b) = (member.start_m, member.end_m);
            let axis = normalized([b[0] - a[0], b[1] - a[1], b[2] - a[2]]).ok_or_else(|| {
                SolverError::config(format!("member `{}` has zero length", member.name))
            })?;
            let r = member.orientation;
            let along = r[0] * axis[0] + r[1] * axis[1] + r[2] * axis[2];
            let e_x = normalized([
                r[0] - along * axis[0],
                r[1] - along * axis[1],
                r[2] - along * axis[2],
            ])
            .or_else(|| normalized(cross(axis, [0.0, 1.0, 0.0])))
            .or_else(|| normalized(cross(axis, [1.0, 0.0, 0.0])))
            .ok_or_else(|| SolverError::config("cannot orient a section"))?;
            for k in 0..n {
                let (w0, w1) = (f64::from(k) / f64::from(n), f64::from(k + 1) / f64::from(n));
                let at = |w: f64| [0, 1, 2].map(|i| a[i] + w * (b[i] - a[i]));
                segments.push(ElementSegment {
                    element_id: segments.len() as u64,
                    member_index: m as u64,
                    flags: 0,
                    x0_m: at(w0),
                    x1_m: at(w1),
                    v0_m_s: options.tow_velocity_m_s,
                    v1_m_s: options.tow_velocity_m_s,
                    section_axis_x: e_x,
                    section_size_m: [member.section.width_m, member.section.depth_m],
                });
            }
        }
        let index = segments
            .iter()
            .enumerate()
            .map(|(i, s)| (s.element_id, i))
            .collect();
        let fixed_probes = case
            .probes
            .iter()
            .filter_map(|p| match &p.kind {
                ProbeKind::Displacement { component, .. } => {
                    Some((p.name.clone(), [0.0; 3], *component))
                }
                ProbeKind::Centroid { member, component } => {
                    let m = &case.members[case.member_index(member)?];
                    let mid = [0, 1, 2].map(|k| 0.5 * (m.start_m[k] + m.end_m[k]));
                    Some((p.name.clone(), mid, *component))
                }
                _ => None,
            })
            .collect();
        let initial = segments.iter().map(|s| (s.x0_m, s.x1_m)).collect();
        Ok(RigidStructure {
            initial,
            segments,
            index,
            member_names: case.members.iter().map(|m| m.name.clone()).collect(),
            member_loads: vec![[0.0; 3]; case.members.len()],
            fixed_probes,
            tow: options.tow_velocity_m_s,
            time_s: 0.0,
        })
    }

    fn probe_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.fixed_probes.iter().map(|p| p.0.clone()).collect();
        names.extend(
            self.member_names
                .iter()
                .flat_map(|m| ["x", "y", "z"].map(|c| format!("{m}_load_{c}_n"))),
        );
        names
    }

    fn probes(&self, out: &mut Vec<f64>) {
        out.clear();
        let moved = |base: &[f64; 3]| [0, 1, 2].map(|k| base[k] + self.tow[k] * self.time_s);
        out.extend(self.fixed_probes.iter().map(|p| p.2.of(moved(&p.1))));
        out.extend(self.member_loads.iter().flatten());
    }

    fn counts(&self) -> Vec<(String, u64)> {
        vec![("elements".into(), self.segments.len() as u64)]
    }
}

impl StructureSolver for RigidStructure {
    fn segments(&self, out: &mut Vec<ElementSegment>) -> u64 {
        out.clear();
        out.extend_from_slice(&self.segments);
        0
    }

    fn advance(&mut self, window: &Window, loads: &[PointLoad]) -> Result<StepReport, SolverError> {
        self.member_loads.iter_mut().for_each(|l| *l = [0.0; 3]);
        for load in loads {
            let Some(&i) = self.index.get(&load.element_id) else {
                return Err(SolverError::protocol(format!(
                    "a load on unknown element {}",
                    load.element_id
                )));
            };
            if !(-1.0..=1.0).contains(&load.xi) || !load.force_n.iter().all(|f| f.is_finite()) {
                return Err(SolverError::protocol(format!("an invalid load {load:?}")));
            }
            // eqs. (22)–(23): what reaches the two nodes
            let (f1, f2) = load.nodal_split();
            let total = &mut self.member_loads[self.segments[i].member_index as usize];
            for (k, t) in total.iter_mut().enumerate() {
                *t += f1[k] + f2[k];
            }
        }
        // The members move on rigidly, placed from their start so no round-off accumulates.
        self.time_s = window.time_s + window.dt_s;
        for (s, (x0, x1)) in self.segments.iter_mut().zip(&self.initial) {
            for k in 0..3 {
                s.x0_m[k] = x0[k] + self.tow[k] * self.time_s;
                s.x1_m[k] = x1[k] + self.tow[k] * self.time_s;
            }
        }
        Ok(StepReport::default())
    }

    fn snapshot(&self, out: &mut Vec<BeamRecord>) {
        out.clear();
        out.extend(self.segments.iter().map(|s| BeamRecord {
            element_id: s.element_id,
            member_index: s.member_index,
            flags: 0,
            x0_m: s.x0_m,
            x1_m: s.x1_m,
            u0_m: self.tow.map(|v| v * self.time_s),
            u1_m: self.tow.map(|v| v * self.time_s),
            section_size_m: s.section_size_m,
            section_forces: [0.0; 6],
        }));
    }
}

fn main() -> ExitCode {
    run_structure::<RigidStructure>()
}
