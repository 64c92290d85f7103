//! The unresolved coupling model of the paper (section 4, eqs. (18)–(24)), in one place.
//!
//! Neither solver contains any of this: the structure only reports its element segments and
//! applies point loads at (element, ξ); the fluid only samples velocity and λ_min at points and
//! spreads point reactions. Per window the coordinator calls [`CouplingModel::plan`] (segments →
//! sub-members → sample points) and [`CouplingModel::evaluate`] (samples → drag, buoyancy →
//! loads for the structure, reactions for the fluid, per-member totals for `forces.csv`).

pub mod drag_coefficient;
pub mod hydrodynamics;
mod reaction_points;
pub mod self_induced;
pub mod sub_members;

use std::collections::HashMap;

use protocol::case::{AxialDrag, Case, ReactionSpread, SampledVelocity, Tank, Upstream};
use protocol::control::ReactionSpreading;
use protocol::wire::{
    ElementSegment, PointLoad, PointReaction, SEGMENT_MEMBER_FRACTURED, Sample, SamplePoint,
};

use drag_coefficient::DragCoefficient;
use hydrodynamics::{ForceParams, V3, split_normal_axial, sub_member_force};
use self_induced::{SelfInduction, SpreadKernel, WetSub};
use sub_members::{SegmentError, SubMember, split_element, upstream_point};

/// Per-member sums of one window (one row of `forces.csv`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MemberTotals {
    /// Drag (normal + axial), N.
    pub drag: V3,
    /// Buoyancy, N.
    pub buoyancy: V3,
    /// Sum of the fluid velocities the drag law used at the wet sub-members (the sampled ones,
    /// or their undisturbed estimates, `coupling.sampled_velocity`), m/s.
    pub velocity_sum: V3,
    /// Sum of the sampled fluid velocities of the wet sub-members, m/s.
    pub sampled_velocity_sum: V3,
    /// Sum of the velocities the reactions induced at their sampling points (the fluid's
    /// reaction-induced field; zero where the fluid keeps none), m/s.
    pub induced_velocity_sum: V3,
    /// Sum over the wet sub-members of the speed the member's own reactions take from their
    /// samples by the linear estimate ([`self_induced`]), m/s; NaN where the fluid declared
    /// no kernel.
    pub self_slowing_sum: f64,
    /// Number of wet sub-members.
    pub wet: u32,
    /// Number of sub-members.
    pub subs: u32,
    /// Submerged length, m.
    pub wet_length: f64,
}

impl MemberTotals {
    /// Mean fluid velocity the drag law used over the wet sub-members (zero if none is wet).
    pub fn mean_velocity(&self) -> V3 {
        self.mean_of(&self.velocity_sum)
    }

    /// Mean sampled fluid velocity over the wet sub-members (zero if none is wet).
    pub fn mean_sampled_velocity(&self) -> V3 {
        self.mean_of(&self.sampled_velocity_sum)
    }

    /// Mean reaction-induced velocity at the sampling points of the wet sub-members (zero if
    /// none is wet or the fluid keeps no induced field).
    pub fn mean_induced_velocity(&self) -> V3 {
        self.mean_of(&self.induced_velocity_sum)
    }

    /// Mean estimated self-slowing over the wet sub-members (zero if none is wet, NaN if not
    /// estimated).
    pub fn mean_self_slowing(&self) -> f64 {
        if self.wet == 0 {
            0.0
        } else {
            self.self_slowing_sum / f64::from(self.wet)
        }
    }

    fn mean_of(&self, sum: &V3) -> V3 {
        if self.wet == 0 {
            V3::zeros()
        } else {
            sum / f64::from(self.wet)
        }
    }
}

/// What went wrong in the coupling model; names the participant whose data was bad.
#[derive(Debug, Clone, PartialEq)]
pub enum CouplingError {
    /// The structure sent an unusable segment.
    Segment {
        /// Element id.
        element_id: u64,
        /// Why.
        reason: String,
    },
    /// The fluid sent an unusable sample.
    Sample {
        /// Index of the sample.
        index: usize,
        /// Where it was asked for, m.
        position: [f64; 3],
        /// Why.
        reason: String,
    },
}

impl std::fmt::Display for CouplingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CouplingError::Segment { element_id, reason } => {
                write!(f, "sent element {element_id} with {reason}")
            }
            CouplingError::Sample {
                index,
                position,
                reason,
            } => write!(
                f,
                "sent sample {index} (point ({:.4}, {:.4}, {:.4}) m) with {reason}",
                position[0], position[1], position[2]
            ),
        }
    }
}

/// The hydrodynamic description of one case member.
#[derive(Debug, Clone, Copy)]
struct MemberHydro {
    widths: Option<[f64; 2]>,
    coupled: bool,
}

/// The state a [`CouplingModel`] carries between windows ([`CouplingModel::state`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CouplingState {
    /// Normal relative velocity of each sub-member in the last window, by (element id,
    /// sub-member index), m/s.
    pub flow_memory: Vec<((u64, u32), [f64; 3])>,
    /// Member-windows where the undisturbed-velocity estimate had no fixed point.
    pub estimate_fallbacks: u64,
}

/// The coupling model of one run.
pub struct CouplingModel {
    /// Density, gravity, C_D, λ thresholds and buoyancy switch of eqs. (18)–(21).
    force: ForceParams,
    sub_length: f64,
    upstream: Upstream,
    upstream_direction: V3,
    upstream_distance_widths: f64,
    relative_velocity: bool,
    axial_drag: AxialDrag,
    reaction: bool,
    reaction_spread: ReactionSpread,
    sampled_velocity: SampledVelocity,
    tank: Tank,
    /// The undisturbed-velocity estimate, once the fluid's kernel is known
    /// ([`CouplingModel::use_reaction_spreading`]).
    self_induced: Option<SelfInduction>,
    /// The fluid's particle diameter d, m (the spacing of section reaction points).
    particle_diameter: f64,
    members: Vec<MemberHydro>,
    subs: Vec<SubMember>,
    /// Normal relative velocity of each sub-member in the previous window (for
    /// `upstream = "local_flow"`), keyed by (element id, sub-member index).
    flow_memory: HashMap<(u64, u32), V3>,
    next_memory: HashMap<(u64, u32), V3>,
    /// Work arrays of [`CouplingModel::evaluate`].
    scratch: Scratch,
    /// Member-windows where the undisturbed-velocity estimate had no fixed point.
    estimate_fallbacks: u64,
}

/// One wet sub-member of the window being evaluated.
#[derive(Debug, Clone, Copy)]
struct Wet {
    /// Index into the plan's sub-members (and samples).
    sub: usize,
    /// Sampled fluid velocity, m/s.
    sampled: V3,
    /// The reaction-induced velocity the fluid reported at the sampling point, m/s.
    induced: V3,
    /// λ_min at its sampling point.
    lambda: f64,
    /// Relative velocity the drag law uses (sampled, then corrected), m/s.
    v_rel: V3,
    /// The forces of eqs. (18)–(21) at `v_rel`.
    force: hydrodynamics::SubMemberForce,
    /// Speed its member's reactions take from its sample by the linear estimate (NaN: none).
    slowing: f64,
}

#[derive(Debug, Default)]
struct Scratch {
    wet: Vec<Wet>,
    /// Per member: whether some of its sub-members are not fully wet (eq. (20)), i.e. it
    /// pierces the free surface.
    at_surface: Vec<bool>,
    /// (member, index into `wet`), sorted by member.
    order: Vec<(usize, usize)>,
    member_wet: Vec<WetSub>,
    corrected: Vec<V3>,
    drags: Vec<V3>,
    delta: Vec<f64>,
}

impl CouplingModel {
    /// Builds the model of a validated case; `particle_diameter_m` is the fluid's d.
    pub fn new(case: &Case, particle_diameter_m: f64) -> CouplingModel {
        let c = &case.coupling;
        let g = case.physics.gravity_m_s2;
        let dir = V3::new(
            c.upstream_direction[0],
            c.upstream_direction[1],
            c.upstream_direction[2],
        );
        CouplingModel {
            force: ForceParams {
                density: case.physics.water_density_kg_m3,
                gravity: V3::new(g[0], g[1], g[2]),
                lambda_surface: c.lambda_surface,
                lambda_inner: c.lambda_inner,
                cd: c
                    .drag_coefficient
                    .as_ref()
                    .map(DragCoefficient::from_table)
                    .unwrap_or_else(DragCoefficient::default_square),
                buoyancy: c.buoyancy,
            },
            sub_length: c.sub_member_length_m.unwrap_or(particle_diameter_m),
            upstream: c.upstream,
            upstream_direction: dir.normalize(),
            upstream_distance_widths: c.upstream_distance_widths,
            relative_velocity: c.relative_velocity,
            axial_drag: c.axial_drag,
            reaction: c.reaction,
            reaction_spread: c.reaction_spread,
            sampled_velocity: c.sampled_velocity,
            tank: case.tank.clone(),
            self_induced: None,
            particle_diameter: particle_diameter_m,
            members: case
                .members
                .iter()
                .map(|m| MemberHydro {
                    widths: m.drag_width_m.map(|w| [w, w]),
                    coupled: m.coupled,
                })
                .collect(),
            subs: Vec::new(),
            flow_memory: HashMap::new(),
            next_memory: HashMap::new(),
            scratch: Scratch::default(),
            estimate_fallbacks: 0,
        }
    }

    /// Takes the fluid's declaration of how it spreads reactions (protocol minor 1; `None` from
    /// a fluid of minor 0) and, with reactions on, sets up the linear estimate of the members'
    /// self-slowing with its kernel: reported in every mode (`forces.csv` `self_slowing_m_s`),
    /// removed from the sample under `coupling.sampled_velocity = "undisturbed"`. A fluid that
    /// spreads no reaction through a kernel (a prescribed flow) needs no estimate. Errors name
    /// what is missing or wrong in the fluid's declaration; in the paper's mode an unusable or
    /// missing kernel only leaves the diagnostic out.
    pub fn use_reaction_spreading(
        &mut self,
        spreading: Option<&ReactionSpreading>,
    ) -> Result<(), String> {
        self.self_induced = None;
        let needed = self.sampled_velocity == SampledVelocity::Undisturbed;
        if !self.reaction {
            return Ok(());
        }
        let Some(spreading) = spreading else {
            if !needed {
                return Ok(());
            }
            return Err(
                "does not declare how it spreads the member reactions (protocol minor \
                        0), which coupling.sampled_velocity = \"undisturbed\" needs; set \
                        coupling.sampled_velocity = \"paper\" or update the solver"
                    .into(),
            );
        };
        let Some(kernel) = &spreading.kernel else {
            return Ok(());
        };
        let kernel = match SpreadKernel::from_profile(kernel.radius_m, &kernel.profile) {
            Ok(k) => k,
            Err(e) if needed => return Err(format!("declared an unusable reaction kernel: {e}")),
            Err(_) => return Ok(()),
        };
        let mut closed = [true; 6];
        closed[5] = !self.tank.open_top;
        // A periodic axis has no walls (members stay r_e clear of its faces, validate.rs).
        for (k, a) in ["x", "y"].iter().enumerate() {
            if self.tank.periodic.iter().any(|p| p == a) {
                closed[2 * k] = false;
                closed[2 * k + 1] = false;
            }
        }
        self.self_induced = Some(SelfInduction::new(
            kernel,
            self.force.density,
            self.tank.min_m,
            self.tank.max_m,
            closed,
            self.force.gravity,
        ));
        Ok(())
    }

    /// How many times (member × window) the undisturbed-velocity estimate had no fixed point,
    /// so that the member's drag used its sampled velocity in that window.
    pub fn estimate_fallbacks(&self) -> u64 {
        self.estimate_fallbacks
    }

    /// What the model carries from one window to the next, for a checkpoint: the previous
    /// window's flow per sub-member (`upstream = "local_flow"`), sorted by key, and the count of
    /// estimate fallbacks. Everything else is rebuilt from the case and the window's segments.
    pub fn state(&self) -> CouplingState {
        let mut flow_memory: Vec<((u64, u32), [f64; 3])> = self
            .flow_memory
            .iter()
            .map(|(k, v)| (*k, [v.x, v.y, v.z]))
            .collect();
        flow_memory.sort_by_key(|(k, _)| *k);
        CouplingState {
            flow_memory,
            estimate_fallbacks: self.estimate_fallbacks,
        }
    }

    /// Continues from a [`CouplingModel::state`] (a resumed run).
    pub fn restore(&mut self, state: &CouplingState) {
        self.flow_memory = state
            .flow_memory
            .iter()
            .map(|(k, v)| (*k, V3::new(v[0], v[1], v[2])))
            .collect();
        self.estimate_fallbacks = state.estimate_fallbacks;
    }

    /// Whether the drag law uses undisturbed-velocity estimates this run.
    pub fn corrects_sampled_velocity(&self) -> bool {
        self.self_induced.is_some() && self.sampled_velocity == SampledVelocity::Undisturbed
    }

    /// Where C_D came from (for the summary).
    pub fn drag_coefficient_source(&self) -> &str {
        &self.force.cd.source
    }

    /// Number of sub-members of the last plan.
    pub fn sub_member_count(&self) -> usize {
        self.subs.len()
    }

    /// Step 2 of the window: splits the segments into sub-members and writes one sample point
    /// per sub-member (its upstream point) into `points`.
    pub fn plan(
        &mut self,
        segments: &[ElementSegment],
        points: &mut Vec<SamplePoint>,
    ) -> Result<(), CouplingError> {
        self.subs.clear();
        points.clear();
        for seg in segments {
            let index = seg.member_index as usize;
            let Some(member) = self.members.get(index) else {
                return Err(CouplingError::Segment {
                    element_id: seg.element_id,
                    reason: format!(
                        "member index {index}, but the case has {} members",
                        self.members.len()
                    ),
                });
            };
            if !member.coupled {
                continue;
            }
            let widths = member.widths.unwrap_or(seg.section_size_m);
            let axial = match self.axial_drag {
                AxialDrag::Always => true,
                AxialDrag::Never => false,
                AxialDrag::AfterFracture => seg.flags & SEGMENT_MEMBER_FRACTURED != 0,
            };
            split_element(seg, index, self.sub_length, widths, axial, &mut self.subs).map_err(
                |e| CouplingError::Segment {
                    element_id: seg.element_id,
                    reason: match e {
                        SegmentError::NotFinite => "a non-finite position or velocity".into(),
                        SegmentError::ZeroLength => "zero length".into(),
                    },
                },
            )?;
        }
        for (tag, sub) in self.subs.iter_mut().enumerate() {
            let direction = match self.upstream {
                Upstream::Fixed => self.upstream_direction,
                Upstream::LocalFlow => self
                    .flow_memory
                    .get(&(sub.element_id, sub.k))
                    .filter(|v| v.norm() > 1e-9)
                    .map(|v| -v.normalize())
                    .unwrap_or(self.upstream_direction),
            };
            let p = upstream_point(sub, &direction, self.upstream_distance_widths);
            sub.upstream = p;
            points.push(SamplePoint {
                position_m: [p.x, p.y, p.z],
                tag: tag as u64,
            });
        }
        Ok(())
    }

    /// Step 5 of the window: forces from the samples (same order as the planned points).
    ///
    /// Writes the structure's point loads (drag + buoyancy at each centroid), the fluid's point
    /// reactions (−drag at each centroid, or tiling its section, paper eq. (24) and
    /// `reaction_points.rs`, with the sampling point as the fallback
    /// where the fluid finds no particle around the centroid; buoyancy has no reaction because
    /// the unresolved fluid does not see the member's volume) and adds the per-member totals.
    /// With `coupling.sampled_velocity = "undisturbed"` the drag law uses the sampled velocity
    /// less the member's own disturbance ([`self_induced`]); the reactions stay −drag.
    pub fn evaluate(
        &mut self,
        samples: &[Sample],
        loads: &mut Vec<PointLoad>,
        reactions: &mut Vec<PointReaction>,
        totals: &mut [MemberTotals],
    ) -> Result<(), CouplingError> {
        loads.clear();
        reactions.clear();
        self.next_memory.clear();
        self.find_wet(samples, totals)?;
        self.estimate_wet();
        for w in &self.scratch.wet {
            let sub = &self.subs[w.sub];
            let f = w.force;
            let total = &mut totals[sub.member_index];
            total.drag += f.drag();
            total.buoyancy += f.buoyancy;
            // The fluid velocity behind v_rel: v_rel = v − v_member when relative.
            let used = if self.relative_velocity {
                w.v_rel + sub.velocity
            } else {
                w.v_rel
            };
            total.velocity_sum += used;
            total.sampled_velocity_sum += w.sampled;
            total.induced_velocity_sum += w.induced;
            total.self_slowing_sum += w.slowing;
            total.wet += 1;
            total.wet_length += f.wet_length;
            let force = f.total();
            loads.push(PointLoad {
                element_id: sub.element_id,
                xi: sub.xi,
                force_n: [force.x, force.y, force.z],
            });
            let drag = f.drag();
            if self.reaction && drag.norm() > 0.0 {
                reaction_points::push_reaction_points(
                    self.reaction_spread,
                    sub,
                    drag,
                    self.particle_diameter,
                    reactions,
                );
            }
        }
        std::mem::swap(&mut self.flow_memory, &mut self.next_memory);
        Ok(())
    }

    /// Checks the samples, remembers the local flow (`upstream = "local_flow"`), counts the
    /// sub-members and lists the wet ones (eq. (20)) with their sampled relative velocities.
    fn find_wet(
        &mut self,
        samples: &[Sample],
        totals: &mut [MemberTotals],
    ) -> Result<(), CouplingError> {
        let params = &self.force;
        let s = &mut self.scratch;
        s.wet.clear();
        s.at_surface.clear();
        s.at_surface.resize(self.members.len(), false);
        for (i, sub) in self.subs.iter().enumerate() {
            totals[sub.member_index].subs += 1;
            let sample = &samples[i];
            let v = V3::new(
                sample.velocity_m_s[0],
                sample.velocity_m_s[1],
                sample.velocity_m_s[2],
            );
            let induced = V3::new(
                sample.induced_velocity_m_s[0],
                sample.induced_velocity_m_s[1],
                sample.induced_velocity_m_s[2],
            );
            let finite = v.iter().chain(induced.iter()).all(|c| c.is_finite());
            if !(finite && sample.lambda_min.is_finite()) {
                let p = sub.upstream;
                return Err(CouplingError::Sample {
                    index: i,
                    position: [p.x, p.y, p.z],
                    reason: format!(
                        "a non-finite value (velocity {:?}, induced velocity {:?}, lambda_min {})",
                        sample.velocity_m_s, sample.induced_velocity_m_s, sample.lambda_min
                    ),
                });
            }
            // `"induced"`: the flow without the reactions is the sample less what they induced
            // (the fluid's reaction-induced field, docs/coupling.md).
            let flow = if self.sampled_velocity == SampledVelocity::Induced {
                v - induced
            } else {
                v
            };
            let v_rel = if self.relative_velocity {
                flow - sub.velocity
            } else {
                flow
            };
            if self.upstream == Upstream::LocalFlow {
                let _ = self.next_memory.insert(
                    (sub.element_id, sub.k),
                    split_normal_axial(&v_rel, &sub.axis).0,
                );
            }
            if sample.lambda_min <= params.lambda_inner {
                s.at_surface[sub.member_index] = true;
            }
            if sample.lambda_min <= params.lambda_surface {
                // dry by eq. (20): no drag or buoyancy to evaluate
                continue;
            }
            let force = force_at(params, sub, &v_rel, sample.lambda_min);
            if force.wet_length <= 0.0 {
                continue;
            }
            s.wet.push(Wet {
                sub: i,
                sampled: v,
                induced,
                lambda: sample.lambda_min,
                v_rel,
                force,
                slowing: f64::NAN,
            });
        }
        Ok(())
    }

    /// Estimates each wet sub-member's self-slowing, member by member ([`self_induced`]),
    /// and under `"undisturbed"` replaces its sampled relative velocity by the undisturbed
    /// estimate; nothing without a kernel.
    fn estimate_wet(&mut self) {
        let correct = self.sampled_velocity == SampledVelocity::Undisturbed;
        let params = &self.force;
        let Some(estimate) = self.self_induced.as_mut() else {
            return;
        };
        let s = &mut self.scratch;
        s.order.clear();
        s.order.extend(
            s.wet
                .iter()
                .enumerate()
                .map(|(j, w)| (self.subs[w.sub].member_index, j)),
        );
        s.order.sort_unstable();
        for group in s.order.chunk_by(|a, b| a.0 == b.0) {
            s.member_wet.clear();
            for &(_, j) in group {
                let w = &s.wet[j];
                let sub = &self.subs[w.sub];
                let rise = 0.5 * sub.length * estimate.verticality(&sub.axis);
                let wet_rise = w.force.wet_length * estimate.verticality(&sub.axis);
                s.member_wet.push(WetSub {
                    member: sub.member_index,
                    v_rel: w.v_rel,
                    sample: sub.upstream,
                    centroid: sub.centroid,
                    reaction_points: reaction_points::reaction_points(
                        self.reaction_spread,
                        sub,
                        self.particle_diameter,
                    )
                    .collect(),
                    wet_top_up: estimate.up_of(&sub.centroid) - rise + wet_rise,
                });
            }
            let member = s.member_wet[0].member;
            let (subs, wet) = (&self.subs, &s.wet);
            let converged = correct
                && estimate
                    .correct_member(
                        &s.member_wet,
                        s.at_surface[member],
                        |k, v| {
                            let w = &wet[group[k].1];
                            force_at(params, &subs[w.sub], v, w.lambda).drag()
                        },
                        &mut s.corrected,
                        &mut s.delta,
                    )
                    .is_ok();
            if converged {
                for ((&(_, j), v), d) in group.iter().zip(&s.corrected).zip(&s.delta) {
                    let w = &mut s.wet[j];
                    w.v_rel = *v;
                    w.force = force_at(params, &self.subs[w.sub], v, w.lambda);
                    w.slowing = *d;
                }
            } else if correct {
                // The linear estimate says the member's own reaction would stop the flow that
                // brings it (docs/coupling.md, "Limits"): the member keeps its sample and no
                // self-slowing this window; counted and reported in summary.json.
                self.estimate_fallbacks += 1;
            } else {
                s.drags.clear();
                s.drags
                    .extend(group.iter().map(|&(_, j)| s.wet[j].force.drag()));
                estimate.slowing(&s.member_wet, s.at_surface[member], &s.drags, &mut s.delta);
                for (&(_, j), d) in group.iter().zip(&s.delta) {
                    s.wet[j].slowing = *d;
                }
            }
        }
    }
}

/// The forces of eqs. (18)–(21) on one sub-member at the relative velocity `v_rel`.
fn force_at(
    params: &ForceParams,
    sub: &SubMember,
    v_rel: &V3,
    lambda: f64,
) -> hydrodynamics::SubMemberForce {
    sub_member_force(
        params, v_rel, lambda, &sub.axis, &sub.e_x, &sub.e_y, sub.widths, sub.length, sub.axial,
    )
}

#[cfg(test)]
mod tests;
