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
pub mod sub_members;

use std::collections::HashMap;

use protocol::case::{AxialDrag, Case, ReactionSpread, Upstream};
use protocol::wire::{
    ElementSegment, PointLoad, PointReaction, SEGMENT_MEMBER_FRACTURED, Sample, SamplePoint,
};

use drag_coefficient::DragCoefficient;
use hydrodynamics::{ForceParams, V3, split_normal_axial, sub_member_force};
use sub_members::{SegmentError, SubMember, split_element, upstream_point};

/// Per-member sums of one window (one row of `forces.csv`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MemberTotals {
    /// Drag (normal + axial), N.
    pub drag: V3,
    /// Buoyancy, N.
    pub buoyancy: V3,
    /// Sum of the sampled fluid velocities of the wet sub-members, m/s.
    pub velocity_sum: V3,
    /// Number of wet sub-members.
    pub wet: u32,
    /// Number of sub-members.
    pub subs: u32,
    /// Submerged length, m.
    pub wet_length: f64,
}

impl MemberTotals {
    /// Mean sampled fluid velocity over the wet sub-members (zero if none is wet).
    pub fn mean_velocity(&self) -> V3 {
        if self.wet == 0 {
            V3::zeros()
        } else {
            self.velocity_sum / f64::from(self.wet)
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

/// The coupling model of one run.
pub struct CouplingModel {
    density: f64,
    gravity: V3,
    cd: DragCoefficient,
    sub_length: f64,
    upstream: Upstream,
    upstream_direction: V3,
    upstream_distance_widths: f64,
    relative_velocity: bool,
    axial_drag: AxialDrag,
    lambda_surface: f64,
    lambda_inner: f64,
    buoyancy: bool,
    reaction: bool,
    reaction_spread: ReactionSpread,
    /// The fluid's particle diameter d, m (the spacing of section reaction points).
    particle_diameter: f64,
    members: Vec<MemberHydro>,
    subs: Vec<SubMember>,
    /// Normal relative velocity of each sub-member in the previous window (for
    /// `upstream = "local_flow"`), keyed by (element id, sub-member index).
    flow_memory: HashMap<(u64, u32), V3>,
    next_memory: HashMap<(u64, u32), V3>,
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
            density: case.physics.water_density_kg_m3,
            gravity: V3::new(g[0], g[1], g[2]),
            cd: c
                .drag_coefficient
                .as_ref()
                .map(DragCoefficient::from_table)
                .unwrap_or_else(DragCoefficient::default_square),
            sub_length: c.sub_member_length_m.unwrap_or(particle_diameter_m),
            upstream: c.upstream,
            upstream_direction: dir.normalize(),
            upstream_distance_widths: c.upstream_distance_widths,
            relative_velocity: c.relative_velocity,
            axial_drag: c.axial_drag,
            lambda_surface: c.lambda_surface,
            lambda_inner: c.lambda_inner,
            buoyancy: c.buoyancy,
            reaction: c.reaction,
            reaction_spread: c.reaction_spread,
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
        }
    }

    /// Where C_D came from (for the summary).
    pub fn drag_coefficient_source(&self) -> &str {
        &self.cd.source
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
        let params = ForceParams {
            density: self.density,
            gravity: self.gravity,
            lambda_surface: self.lambda_surface,
            lambda_inner: self.lambda_inner,
            cd: &self.cd,
            buoyancy: self.buoyancy,
        };
        for (i, sub) in self.subs.iter().enumerate() {
            totals[sub.member_index].subs += 1;
            let sample = &samples[i];
            let v = V3::new(
                sample.velocity_m_s[0],
                sample.velocity_m_s[1],
                sample.velocity_m_s[2],
            );
            if !(v.iter().all(|c| c.is_finite()) && sample.lambda_min.is_finite()) {
                let p = sub.upstream;
                return Err(CouplingError::Sample {
                    index: i,
                    position: [p.x, p.y, p.z],
                    reason: format!(
                        "a non-finite value (velocity {:?}, lambda_min {})",
                        sample.velocity_m_s, sample.lambda_min
                    ),
                });
            }
            let v_rel = if self.relative_velocity {
                v - sub.velocity
            } else {
                v
            };
            if self.upstream == Upstream::LocalFlow {
                let _ = self.next_memory.insert(
                    (sub.element_id, sub.k),
                    split_normal_axial(&v_rel, &sub.axis).0,
                );
            }
            if sample.lambda_min <= self.lambda_surface {
                // dry by eq. (20): no drag or buoyancy to evaluate
                continue;
            }
            let f = sub_member_force(
                &params,
                &v_rel,
                sample.lambda_min,
                &sub.axis,
                &sub.e_x,
                &sub.e_y,
                sub.widths,
                sub.length,
                sub.axial,
            );
            if f.wet_length <= 0.0 {
                continue;
            }
            let total = &mut totals[sub.member_index];
            total.drag += f.drag();
            total.buoyancy += f.buoyancy;
            total.velocity_sum += v;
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
}

#[cfg(test)]
mod tests;
