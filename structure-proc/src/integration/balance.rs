//! Totals of the structure (mass, momenta, energies) and the health checks of a step: the time-step
//! refusal, the contact-penetration stop and the energy-balance stop (issue: "stable, or refused up front
//! with the limit named, or stopped at the step where it fails").

use crate::error::StructureError;
use crate::integration::time_step::{self, TimeStepLimits};
use crate::model::rotational_inertia_blocks;
use crate::structure::Structure;
use crate::views::Energies;
use nalgebra::Vector3;
use std::collections::BTreeSet;

impl Structure {
    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.model.nodes.iter().map(|n| n.mass).sum()
    }

    /// Total linear momentum sum m v, kg m/s.
    pub fn linear_momentum(&self) -> [f64; 3] {
        let mut p = [0.0; 3];
        for (k, n) in self.model.nodes.iter().enumerate() {
            for (d, pd) in p.iter_mut().enumerate() {
                *pd += n.mass * self.v[6 * k + d];
            }
        }
        p
    }

    /// Centre of mass, its velocity and the mass of the nodes carried by the given elements (each node
    /// counted once): pass the element ids of one piece to follow it after a fracture.
    pub fn centre_of_mass(
        &self,
        elements: &[u64],
    ) -> Result<([f64; 3], [f64; 3], f64), StructureError> {
        let mut seen = BTreeSet::new();
        for id in elements {
            let e = *self
                .element_index
                .get(id)
                .ok_or(StructureError::UnknownElement {
                    element_id: *id,
                    step: self.step,
                })?;
            seen.extend(self.model.elements[e].nodes);
        }
        let (mut m, mut x, mut v) = (0.0, Vector3::zeros(), Vector3::zeros());
        for k in seen {
            let mk = self.model.nodes[k].mass;
            m += mk;
            x += self.state.nodes[k].pos * mk;
            v += Vector3::from(Self::node_vec(&self.v, k)) * mk;
        }
        Ok(((x / m).into(), (v / m).into(), m))
    }

    /// Kinetic, elastic strain and contact penalty energy, and the accumulated external work.
    pub fn energies(&self) -> Energies {
        let mut kinetic = 0.0;
        for (k, n) in self.model.nodes.iter().enumerate() {
            let vt = Vector3::from(Self::node_vec(&self.v, k));
            let w = Vector3::new(self.v[6 * k + 3], self.v[6 * k + 4], self.v[6 * k + 5]);
            kinetic += 0.5 * n.mass * vt.norm_squared() + 0.5 * w.dot(&(self.rot_inertia[k] * w));
        }
        let mut strain = 0.0;
        for (e, el) in self.model.elements.iter().enumerate() {
            let d = self.model.members[el.member].section.elastic_d();
            let st = &self.state.elems[e];
            strain += 0.5
                * st.length
                * (0..6)
                    .map(|k| st.sigma[k] * st.sigma[k] / d[k])
                    .sum::<f64>();
        }
        Energies {
            kinetic_j: kinetic,
            strain_j: strain,
            contact_j: self
                .contact
                .as_ref()
                .map_or(0.0, |c| c.potential_energy_j()),
            external_work_j: self.external_work_j,
            absolute_work_j: self.absolute_work_j,
        }
    }

    /// Total mass, linear momentum and angular momentum about the origin (sum x x m v + J omega, with
    /// the rotational inertia of the current element frames).
    pub(crate) fn totals(&self) -> (f64, [f64; 3], [f64; 3]) {
        let mut blocks = Vec::new();
        rotational_inertia_blocks(&self.model, &self.state, &mut blocks);
        let (mut m, mut p, mut h) = (0.0, Vector3::zeros(), Vector3::zeros());
        for (k, n) in self.model.nodes.iter().enumerate() {
            let v = Vector3::from(Self::node_vec(&self.v, k));
            let w = Vector3::new(self.v[6 * k + 3], self.v[6 * k + 4], self.v[6 * k + 5]);
            m += n.mass;
            p += v * n.mass;
            h += self.state.nodes[k].pos.cross(&(v * n.mass)) + blocks[k] * w;
        }
        (m, p.into(), h.into())
    }

    /// Angular momentum about the origin, sum (x x m v + J omega), kg m^2/s.
    pub fn angular_momentum(&self) -> [f64; 3] {
        self.totals().2
    }

    /// Time-step limits of the current model ([`crate::integration::time_step`]): the highest element frequency
    /// (element eigenvalue inequality) and, with contact, the contact step delta_max / v_d. One 12 x 12
    /// eigenproblem per element: call it once (setup), not every step.
    pub fn time_step_limits(&self) -> TimeStepLimits {
        time_step::limits(
            &self.model,
            self.state.elems.iter().map(|e| e.s),
            self.contact.as_ref().map(|_| &self.params.contact),
        )
    }

    /// Refuses a time step the structure cannot take: with contact, dt above
    /// `params.contact.max_dt_over_contact_limit` times delta_max / v_d (detection would lag by more than
    /// the allowed penetration at the design impact velocity). Called by [`Structure::step`]; the
    /// participant can call it at setup with the case's dt to refuse the run before it starts.
    pub fn check_time_step(&self, dt: f64) -> Result<(), StructureError> {
        if let Some(limit) = self.contact_dt_s() {
            let factor = self.params.contact.max_dt_over_contact_limit;
            if dt > factor * limit {
                return Err(StructureError::TimeStepTooLarge {
                    limit: format!(
                        "contact step limit {factor} x delta_max / v_design \
                         (params.contact.max_dt_over_contact_limit)"
                    ),
                    dt_s: dt,
                    limit_s: factor * limit,
                    step: self.step,
                });
            }
        }
        Ok(())
    }

    /// Stops when a contact penetrates deeper than `params.contact.max_penetration_over_radius` of its
    /// sphere radius.
    pub(crate) fn check_penetration(&self) -> Result<(), StructureError> {
        let Some(c) = self.contact.as_ref().and_then(|c| c.deepest_relative()) else {
            return Ok(());
        };
        let limit = self.params.contact.max_penetration_over_radius;
        if c.penetration_m > limit * c.radius_m {
            return Err(StructureError::ContactPenetration {
                element_id: self.model.elements[c.a.0].id,
                penetration_m: c.penetration_m,
                radius_m: c.radius_m,
                limit_over_radius: limit,
                step: self.step,
                time_s: self.time_s,
            });
        }
        Ok(())
    }

    /// Makes the current state the reference of the energy-balance check (after a static solve put the
    /// structure into a prestressed state that no step produced).
    pub(crate) fn rebase_energy(&mut self) {
        self.initial_energy_j = self.energies().mechanical_j() - self.external_work_j;
        self.previous_excess_j = 0.0;
        self.energy_growth_count = 0;
    }

    /// The energy-balance stop of `params.energy_growth_limit`: E - E0 - W_ext must not stay above the
    /// limit times E0 + sum |dW_ext| while growing for `params.energy_growth_steps` consecutive steps
    /// (`structure-asigauss.md` §3.3, energy balance as health check).
    pub(crate) fn check_energy_balance(&mut self) -> Result<(), StructureError> {
        let e = self.energies();
        let excess = e.mechanical_j() - self.initial_energy_j - e.external_work_j;
        let scale = self.initial_energy_j + e.absolute_work_j;
        let limit = self.params.energy_growth_limit;
        let above = excess > limit * scale && excess > self.params.energy_growth_floor_j;
        self.energy_growth_count = if above && excess > self.previous_excess_j {
            self.energy_growth_count + 1
        } else {
            0
        };
        self.previous_excess_j = excess;
        if self.energy_growth_count >= self.params.energy_growth_steps || !excess.is_finite() {
            return Err(StructureError::EnergyGrowth {
                excess_j: excess,
                scale_j: scale,
                limit,
                step: self.step,
                time_s: self.time_s,
            });
        }
        Ok(())
    }
}
