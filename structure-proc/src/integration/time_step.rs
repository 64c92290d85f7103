//! Time-step limits the structure can compute before the first step.
//!
//! * **Highest frequency** omega_max: the largest element eigenfrequency of K_e phi = omega^2 M_e phi with
//!   the element's elastic ASI-Gauss stiffness and its own lumped halves (rho A l0 / 2 and
//!   diag(rho I_x, rho I_y, rho (I_x + I_y)) l0 / 2, `structure-asigauss.md` §3.4). By the element
//!   eigenvalue inequality (Irons 1970; Hughes, *The Finite Element Method*, 2000, ch. 9) the
//!   assembled system's omega_max is at most the largest element value, so 2 / omega_max is a safe
//!   estimate of the central-difference limit. Newmark with beta = 4/9,
//!   delta = 5/6 is unconditionally stable for the linear problem (`structure-asigauss.md` §3.2): beyond
//!   this step the highest modes are not resolved and are damped (spectral radius -> 0.5), which is a
//!   statement about accuracy, not stability.
//! * **Contact** (`structure-asigauss.md` §4.3): the penalty k_n = m_eff v_d^2 / delta_max^2 makes the
//!   contact period pi sqrt(m_eff / k_n) = pi delta_max / v_d independent of the mass. Contacts are
//!   detected at the start of a step (explicit detection), so a sphere approaching at the design
//!   velocity v_d penetrates v_d dt before the penalty acts; the step at which that undetected
//!   penetration equals the allowed one is dt_c = delta_max / v_d (= contact period / pi). This is the
//!   limit [`crate::Structure::step`] enforces (with the factor
//!   [`crate::ContactParams::max_dt_over_contact_limit`]).

use crate::element::timoshenko::{Mat6, local_stiffness};
use crate::model::Model;
use crate::params::ContactParams;
use nalgebra::{SMatrix, SVector, SymmetricEigen};

/// Limits of the current model (see the module documentation for their meaning).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepLimits {
    /// Upper bound of the highest natural frequency of the model, rad/s (element eigenvalue inequality).
    pub omega_max_rad_s: f64,
    /// Element id that gives `omega_max_rad_s`.
    pub stiffest_element_id: u64,
    /// 2 / omega_max, s: the explicit (central-difference) limit; informative for the unconditionally
    /// stable Newmark scheme (steps above it damp the unresolved modes).
    pub explicit_dt_s: f64,
    /// Contact: delta_max / v_d, s (smallest sphere of the model); `None` without contact.
    pub contact_dt_s: Option<f64>,
    /// Contact: undamped contact period pi sqrt(m_eff / k_n) = pi delta_max / v_d, s; `None` without
    /// contact.
    pub contact_period_s: Option<f64>,
}

/// Largest eigenfrequency of one element with its own lumped masses (free-free, elastic, integration
/// point of the current state), rad/s.
pub fn element_omega_max(model: &Model, e: usize, s: f64) -> f64 {
    let el = &model.elements[e];
    let sec = &model.members[el.member].section;
    let d = Mat6::from_diagonal(&SVector::<f64, 6>::from(sec.elastic_d()));
    let k = local_stiffness(s, el.l0, &d, None);
    let m = 0.5 * sec.mass_per_length() * el.l0;
    let j = model.half_rotational_inertia(e);
    let diag = [m, m, m, j[0], j[1], j[2]];
    let inv_sqrt = SVector::<f64, 12>::from_fn(|i, _| 1.0 / diag[i % 6].sqrt());
    let a = SMatrix::<f64, 12, 12>::from_fn(|r, c| inv_sqrt[r] * k[(r, c)] * inv_sqrt[c]);
    let eig = SymmetricEigen::new(a);
    eig.eigenvalues.max().max(0.0).sqrt()
}

/// Sphere radius of one element's contact spheres, m (as placed by [`crate::contact`]).
pub fn contact_sphere_radius(model: &Model, e: usize, params: &ContactParams) -> f64 {
    let sec = &model.members[model.elements[e].member].section;
    sec.width_m.min(sec.depth_m) / (2.0 * params.spheres_across as f64)
}

/// Computes the limits; `integration_points` gives the current s of every element.
pub fn limits(
    model: &Model,
    integration_points: impl Iterator<Item = f64>,
    contact: Option<&ContactParams>,
) -> TimeStepLimits {
    let (mut omega, mut id) = (0.0, 0);
    for (e, s) in integration_points.enumerate() {
        let w = element_omega_max(model, e, s);
        if w > omega {
            omega = w;
            id = model.elements[e].id;
        }
    }
    let contact_dt = contact.map(|p| {
        let r_min = (0..model.elements.len())
            .map(|e| contact_sphere_radius(model, e, p))
            .fold(f64::INFINITY, f64::min);
        p.penetration_tolerance_over_radius * r_min / p.design_impact_velocity_m_s
    });
    TimeStepLimits {
        omega_max_rad_s: omega,
        stiffest_element_id: id,
        explicit_dt_s: 2.0 / omega,
        contact_dt_s: contact_dt,
        contact_period_s: contact_dt.map(|dt| std::f64::consts::PI * dt),
    }
}
