//! What a structure is made of: members, sections, materials, supports, walls and prescribed loads.
//!
//! These are plain data (serde `Deserialize`), checked by [`StructureSetup::validate`] before anything is
//! built. Lengths are in m, forces in N, stresses in Pa, times in s.

use crate::error::{StructureError, setup_error};
use crate::params::AsiGaussParams;
use serde::Deserialize;

/// Everything needed to build a [`crate::Structure`].
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct StructureSetup {
    /// Gravitational acceleration for self-weight, m/s^2 (zero vector = no self-weight).
    pub gravity_m_s2: [f64; 3],
    /// Structural members in case order; the member index is the position in this vector.
    pub members: Vec<MemberDef>,
    /// Contact walls (tank floor and walls, obstacles); used only when contact is enabled.
    pub walls: Vec<ContactWall>,
    /// Solver parameters.
    pub params: AsiGaussParams,
    /// Prescribed loads for structure-only runs (and static verification).
    pub prescribed_loads: Vec<PrescribedLoad>,
}

/// One structural member: a straight beam between two joints.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberDef {
    /// Name, used in events and errors.
    #[serde(default)]
    pub name: String,
    /// Start point, m.
    pub start_m: [f64; 3],
    /// End point, m.
    pub end_m: [f64; 3],
    /// Rectangular (or square) cross-section.
    pub section: RectSection,
    /// Reference vector for the local x' axis (the `width_m` direction); projected normal to the member
    /// axis. `None`: global X, or global Y when the member is nearly parallel to X.
    #[serde(default)]
    pub orientation: Option<[f64; 3]>,
    /// Material.
    pub material: Material,
    /// Support at the start joint.
    #[serde(default)]
    pub support_start: Support,
    /// Support at the end joint.
    #[serde(default)]
    pub support_end: Support,
    /// ASI-Gauss members (two elements each) this member is divided into; `None` uses
    /// [`AsiGaussParams::asi_members_per_member`].
    #[serde(default)]
    pub asi_members: Option<usize>,
    /// Initial translational velocity of the whole member, m/s (debris, impact tests). Default zero.
    /// Where members share a joint, the joint takes the velocity of the last member that names it.
    #[serde(default)]
    pub initial_velocity_m_s: [f64; 3],
}

/// Solid rectangular cross-section.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectSection {
    /// Side along the local x' axis, m.
    pub width_m: f64,
    /// Side along the local y' axis, m.
    pub depth_m: f64,
    /// Timoshenko shear correction factor k; `None`: 5/6, the rectangle value (`structure-asigauss.md`
    /// §2.1).
    #[serde(default)]
    pub shear_correction: Option<f64>,
}

/// Isotropic material of a member.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson ratio nu (G = E / (2 (1 + nu))).
    pub poisson_ratio: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Yield stress sigma_y, Pa; `None` = elastic member.
    #[serde(default)]
    pub yield_stress_pa: Option<f64>,
    /// Critical values of the fracture criterion eq. (17); `None` = this member never fractures.
    #[serde(default)]
    pub fracture: Option<FractureCriticalValues>,
}

impl Material {
    /// The seed paper's material (Table 2): E = 7.93e7 Pa, nu = 0.4, sigma_y = 5.98e6 Pa,
    /// rho = 491 kg/m^3; no fracture values (the paper does not print them).
    pub fn seed_table2() -> Material {
        Material {
            youngs_modulus_pa: 7.93e7,
            poisson_ratio: 0.4,
            density_kg_m3: 491.0,
            yield_stress_pa: Some(5.98e6),
            fracture: None,
        }
    }
}

/// Critical strains of the seed's fracture criterion eq. (17):
/// (chi_x/chi_x^c)^2 + (chi_y/chi_y^c)^2 + (eps_zz/eps_zz^c)^2 + (eps_xz/eps_xz^c)^2 + (eps_yz/eps_yz^c)^2 >= 1.
///
/// Curvatures are element curvatures (hinge rotation / element length), so chi^c depends on the mesh
/// (`structure-asigauss.md` §4.1). Shear strains are engineering strains gamma. A term whose critical
/// value is `None` does not count.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct FractureCriticalValues {
    /// chi_x^c, 1/m (bending about local x').
    pub curvature_x_per_m: Option<f64>,
    /// chi_y^c, 1/m (bending about local y').
    pub curvature_y_per_m: Option<f64>,
    /// eps_zz^c (axial strain).
    pub axial_strain: Option<f64>,
    /// eps_xz^c (engineering shear strain in the x'z' plane).
    pub shear_strain_xz: Option<f64>,
    /// eps_yz^c (engineering shear strain in the y'z' plane).
    pub shear_strain_yz: Option<f64>,
}

/// Fixity of a joint, per global DOF (u_x, u_y, u_z, theta_x, theta_y, theta_z).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Support {
    /// All six DOFs fixed (clamped).
    Fixed,
    /// Translations fixed, rotations free.
    Pinned,
    /// Nothing fixed.
    #[default]
    Free,
    /// `true` = fixed, in the order u_x, u_y, u_z, theta_x, theta_y, theta_z (global axes).
    Custom([bool; 6]),
}

impl Support {
    /// Fixity flags in global DOF order.
    pub fn flags(&self) -> [bool; 6] {
        match self {
            Support::Fixed => [true; 6],
            Support::Pinned => [true, true, true, false, false, false],
            Support::Free => [false; 6],
            Support::Custom(f) => *f,
        }
    }
}

/// A rigid contact surface for members (`structure-asigauss.md` §4.3: "walls are the polygons of the
/// fluid model"; tank walls are half-spaces, obstacles boxes).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ContactWall {
    /// Half-space: solid on the side opposite to `normal`; members stay where (x - point) . n >= 0.
    Plane {
        /// A point on the plane, m.
        point_m: [f64; 3],
        /// Normal pointing out of the solid into the free side (normalised internally).
        normal: [f64; 3],
    },
    /// Solid axis-aligned box (an obstacle); members stay outside.
    Box {
        /// Lower corner, m.
        min_m: [f64; 3],
        /// Upper corner, m.
        max_m: [f64; 3],
    },
}

/// A load prescribed by the case for structure-only runs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedLoad {
    /// Index of the original member.
    pub member: usize,
    /// Position along the original member, 0 = start, 1 = end.
    pub eta: f64,
    /// Force at full load factor, N (global axes).
    pub force_n: [f64; 3],
    /// Load factor over time.
    #[serde(default)]
    pub history: LoadHistory,
}

/// Time history of a load factor.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LoadHistory {
    /// Factor 1 at all times.
    #[default]
    Constant,
    /// Factor t / ramp_time_s up to the ramp time, then 1.
    LinearRamp {
        /// Ramp duration, s.
        ramp_time_s: f64,
    },
    /// Piecewise-linear table; held at the first/last value outside the table.
    Table {
        /// Strictly increasing times, s.
        time_s: Vec<f64>,
        /// Load factor at each time.
        factor: Vec<f64>,
    },
}

impl LoadHistory {
    /// Load factor at time `t_s`.
    pub fn factor_at(&self, t_s: f64) -> f64 {
        match self {
            LoadHistory::Constant => 1.0,
            LoadHistory::LinearRamp { ramp_time_s } => (t_s / ramp_time_s).clamp(0.0, 1.0),
            LoadHistory::Table { time_s, factor } => {
                if time_s.is_empty() {
                    return 0.0;
                }
                if t_s <= time_s[0] {
                    return factor[0];
                }
                let last = time_s.len() - 1;
                if t_s >= time_s[last] {
                    return factor[last];
                }
                let k = time_s.partition_point(|&t| t <= t_s) - 1;
                let w = (t_s - time_s[k]) / (time_s[k + 1] - time_s[k]);
                factor[k] + w * (factor[k + 1] - factor[k])
            }
        }
    }
}

/// A point load from the coupling for one window: applied at (element, xi) by eqs. (22)–(23).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    /// Stable element id (from [`crate::Segment::element_id`]).
    pub element_id: u64,
    /// Element natural coordinate in [-1, 1] (-1 = first end point of the segment).
    pub xi: f64,
    /// Force, N (global axes).
    pub force_n: [f64; 3],
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn positive(quantity: String, v: f64) -> Result<(), StructureError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(setup_error(quantity, v, "must be a finite positive number"))
    }
}

impl StructureSetup {
    /// Checks every quantity; the first problem found is returned with its dotted path.
    pub fn validate(&self) -> Result<(), StructureError> {
        let p = &self.params;
        if !finite3(&self.gravity_m_s2) {
            return Err(setup_error(
                "gravity_m_s2",
                format!("{:?}", self.gravity_m_s2),
                "must be finite",
            ));
        }
        positive("params.newmark_beta".into(), p.newmark_beta)?;
        if !(p.newmark_delta.is_finite() && p.newmark_delta >= 0.5) {
            return Err(setup_error(
                "params.newmark_delta",
                p.newmark_delta,
                "must be >= 1/2 (below 1/2 the Newmark scheme amplifies)",
            ));
        }
        let beta_min = (p.newmark_delta + 0.5).powi(2) / 4.0;
        if p.newmark_beta < beta_min * (1.0 - 1e-12) {
            return Err(setup_error(
                "params.newmark_beta",
                p.newmark_beta,
                format!(
                    "must be >= (delta + 1/2)^2 / 4 = {beta_min:.6} for unconditional stability \
                     (structure-asigauss.md §3.2)"
                ),
            ));
        }
        if p.asi_members_per_member == 0 {
            return Err(setup_error(
                "params.asi_members_per_member",
                0,
                "must be at least 1",
            ));
        }
        let d = &p.damping;
        for (q, v) in [
            (
                "params.damping.mass_coefficient_per_s",
                d.mass_coefficient_per_s,
            ),
            (
                "params.damping.stiffness_coefficient_s",
                d.stiffness_coefficient_s,
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(setup_error(q, v, "must be finite and >= 0"));
            }
        }
        positive(
            "params.joint_merge_tolerance_m".into(),
            p.joint_merge_tolerance_m,
        )?;
        positive("params.divergence_limit_m".into(), p.divergence_limit_m)?;
        let c = &p.contact;
        if !(c.restitution > 0.0 && c.restitution <= 1.0) {
            return Err(setup_error(
                "params.contact.restitution",
                c.restitution,
                "must be in (0, 1]",
            ));
        }
        if !(c.friction_coefficient.is_finite() && c.friction_coefficient >= 0.0) {
            return Err(setup_error(
                "params.contact.friction_coefficient",
                c.friction_coefficient,
                "must be finite and >= 0",
            ));
        }
        positive(
            "params.contact.friction_regularization_velocity_m_s".into(),
            c.friction_regularization_velocity_m_s,
        )?;
        positive(
            "params.contact.penetration_tolerance_over_radius".into(),
            c.penetration_tolerance_over_radius,
        )?;
        positive(
            "params.contact.design_impact_velocity_m_s".into(),
            c.design_impact_velocity_m_s,
        )?;
        positive(
            "params.contact.sphere_spacing_over_radius".into(),
            c.sphere_spacing_over_radius,
        )?;
        if !(c.exemption_gap_over_radius.is_finite() && c.exemption_gap_over_radius >= 0.0) {
            return Err(setup_error(
                "params.contact.exemption_gap_over_radius",
                c.exemption_gap_over_radius,
                "must be finite and >= 0",
            ));
        }
        positive(
            "params.contact.max_dt_over_contact_limit".into(),
            c.max_dt_over_contact_limit,
        )?;
        positive(
            "params.contact.max_penetration_over_radius".into(),
            c.max_penetration_over_radius,
        )?;
        positive(
            "params.rotation_increment_limit_rad".into(),
            p.rotation_increment_limit_rad,
        )?;
        positive("params.energy_growth_limit".into(), p.energy_growth_limit)?;
        positive(
            "params.energy_growth_floor_j".into(),
            p.energy_growth_floor_j,
        )?;
        if p.energy_growth_steps == 0 {
            return Err(setup_error(
                "params.energy_growth_steps",
                0,
                "must be at least 1",
            ));
        }
        if c.spheres_across == 0 {
            return Err(setup_error(
                "params.contact.spheres_across",
                0,
                "must be at least 1",
            ));
        }
        if self.members.is_empty() {
            return Err(setup_error(
                "members",
                "[]",
                "a structure needs at least one member",
            ));
        }
        for (i, m) in self.members.iter().enumerate() {
            validate_member(i, m)?;
        }
        self.validate_counts()?;
        for (i, w) in self.walls.iter().enumerate() {
            validate_wall(i, w)?;
        }
        for (i, l) in self.prescribed_loads.iter().enumerate() {
            let q = format!("prescribed_loads[{i}]");
            if l.member >= self.members.len() {
                return Err(setup_error(
                    format!("{q}.member"),
                    l.member,
                    format!("there are only {} members", self.members.len()),
                ));
            }
            if !(l.eta.is_finite() && (0.0..=1.0).contains(&l.eta)) {
                return Err(setup_error(format!("{q}.eta"), l.eta, "must be in [0, 1]"));
            }
            if !finite3(&l.force_n) {
                return Err(setup_error(
                    format!("{q}.force_n"),
                    format!("{:?}", l.force_n),
                    "must be finite",
                ));
            }
            validate_history(&q, &l.history)?;
        }
        Ok(())
    }
}

/// Most elements of one structure: building the model of 2e5 elements takes over a second
/// (release build), and a check must answer within one.
pub const MAX_ELEMENTS: f64 = 1e5;
/// Most contact spheres of one structure: placing 2e5 spheres and finding their initial
/// overlaps takes 0.6 s (release build), and the time grows faster than the count.
pub const MAX_CONTACT_SPHERES: f64 = 1e5;

impl StructureSetup {
    /// The element count and, with contact on, the contact-sphere count (the placement of
    /// `contact::ContactSystem`, computed without building anything) against their limits, so
    /// that a setup whose model would take minutes or all memory to build is refused at once.
    fn validate_counts(&self) -> Result<(), StructureError> {
        let p = &self.params;
        let c = &p.contact;
        let (mut elements, mut spheres) = (0.0, 0.0);
        for (i, m) in self.members.iter().enumerate() {
            let q = format!("members[{i}] ({})", m.name);
            let n_asi = m.asi_members.unwrap_or(p.asi_members_per_member) as f64;
            let n_el = 2.0 * n_asi;
            elements += n_el;
            if elements > MAX_ELEMENTS {
                return Err(setup_error(
                    format!("{q}.asi_members"),
                    n_asi,
                    format!("the members need more than {MAX_ELEMENTS:e} elements"),
                ));
            }
            if !c.enabled {
                continue;
            }
            let (w, d) = (m.section.width_m, m.section.depth_m);
            let length = norm3(&[
                m.end_m[0] - m.start_m[0],
                m.end_m[1] - m.start_m[1],
                m.end_m[2] - m.start_m[2],
            ]);
            let r = w.min(d) / (2.0 * c.spheres_across as f64);
            let across = (w / (2.0 * r)).round().max(1.0) * (d / (2.0 * r)).round().max(1.0);
            let along = (length / n_el / (c.sphere_spacing_over_radius * r))
                .ceil()
                .max(1.0);
            spheres += n_el * along * across;
            if spheres > MAX_CONTACT_SPHERES {
                let side = if d < w { "depth_m" } else { "width_m" };
                return Err(setup_error(
                    format!("{q}.section.{side}"),
                    format!("{w} x {d} m"),
                    format!(
                        "contact would place more than {MAX_CONTACT_SPHERES:e} spheres (radius \
                         min(width, depth) / (2 spheres_across) = {r:e} m along a {length} m \
                         member); check the section's width and depth"
                    ),
                ));
            }
        }
        Ok(())
    }
}

fn validate_member(i: usize, m: &MemberDef) -> Result<(), StructureError> {
    let q = format!("members[{i}] ({})", m.name);
    if !finite3(&m.start_m) || !finite3(&m.end_m) {
        return Err(setup_error(
            format!("{q}.start_m/end_m"),
            format!("{:?} {:?}", m.start_m, m.end_m),
            "must be finite",
        ));
    }
    let axis = [
        m.end_m[0] - m.start_m[0],
        m.end_m[1] - m.start_m[1],
        m.end_m[2] - m.start_m[2],
    ];
    let len = norm3(&axis);
    if len <= 0.0 {
        return Err(setup_error(
            format!("{q}.end_m"),
            format!("{:?}", m.end_m),
            "coincides with start_m (zero-length member)",
        ));
    }
    positive(format!("{q}.section.width_m"), m.section.width_m)?;
    positive(format!("{q}.section.depth_m"), m.section.depth_m)?;
    if let Some(k) = m.section.shear_correction
        && !(k.is_finite() && k > 0.0 && k <= 1.0)
    {
        return Err(setup_error(
            format!("{q}.section.shear_correction"),
            k,
            "must be in (0, 1]",
        ));
    }
    if let Some(o) = m.orientation {
        let on = norm3(&o);
        if !finite3(&o) || on == 0.0 {
            return Err(setup_error(
                format!("{q}.orientation"),
                format!("{o:?}"),
                "must be a finite non-zero vector",
            ));
        }
        let cos = (o[0] * axis[0] + o[1] * axis[1] + o[2] * axis[2]).abs() / (on * len);
        if cos > 1.0 - 1e-9 {
            return Err(setup_error(
                format!("{q}.orientation"),
                format!("{o:?}"),
                "is parallel to the member axis",
            ));
        }
    }
    let mat = &m.material;
    positive(
        format!("{q}.material.youngs_modulus_pa"),
        mat.youngs_modulus_pa,
    )?;
    positive(format!("{q}.material.density_kg_m3"), mat.density_kg_m3)?;
    if !(mat.poisson_ratio.is_finite() && mat.poisson_ratio > -1.0 && mat.poisson_ratio < 0.5) {
        return Err(setup_error(
            format!("{q}.material.poisson_ratio"),
            mat.poisson_ratio,
            "must be in (-1, 0.5)",
        ));
    }
    if let Some(sy) = mat.yield_stress_pa {
        positive(format!("{q}.material.yield_stress_pa"), sy)?;
    }
    if let Some(f) = &mat.fracture {
        let vals = [
            ("curvature_x_per_m", f.curvature_x_per_m),
            ("curvature_y_per_m", f.curvature_y_per_m),
            ("axial_strain", f.axial_strain),
            ("shear_strain_xz", f.shear_strain_xz),
            ("shear_strain_yz", f.shear_strain_yz),
        ];
        if vals.iter().all(|(_, v)| v.is_none()) {
            return Err(setup_error(
                format!("{q}.material.fracture"),
                "{}",
                "names no critical value",
            ));
        }
        for (name, v) in vals {
            if let Some(v) = v {
                positive(format!("{q}.material.fracture.{name}"), v)?;
            }
        }
    }
    if m.asi_members == Some(0) {
        return Err(setup_error(
            format!("{q}.asi_members"),
            0,
            "must be at least 1",
        ));
    }
    if !finite3(&m.initial_velocity_m_s) {
        return Err(setup_error(
            format!("{q}.initial_velocity_m_s"),
            format!("{:?}", m.initial_velocity_m_s),
            "must be finite",
        ));
    }
    Ok(())
}

fn validate_wall(i: usize, w: &ContactWall) -> Result<(), StructureError> {
    let q = format!("walls[{i}]");
    match w {
        ContactWall::Plane { point_m, normal } => {
            if !finite3(point_m) || !finite3(normal) || norm3(normal) == 0.0 {
                return Err(setup_error(
                    q,
                    format!("{w:?}"),
                    "point and normal must be finite, normal non-zero",
                ));
            }
        }
        ContactWall::Box { min_m, max_m } => {
            if !finite3(min_m) || !finite3(max_m) || (0..3).any(|k| max_m[k] <= min_m[k]) {
                return Err(setup_error(
                    q,
                    format!("{w:?}"),
                    "box corners must be finite with max > min on every axis",
                ));
            }
        }
    }
    Ok(())
}

fn validate_history(q: &str, h: &LoadHistory) -> Result<(), StructureError> {
    match h {
        LoadHistory::Constant => Ok(()),
        LoadHistory::LinearRamp { ramp_time_s } => {
            positive(format!("{q}.history.ramp_time_s"), *ramp_time_s)
        }
        LoadHistory::Table { time_s, factor } => {
            if time_s.is_empty() || time_s.len() != factor.len() {
                return Err(setup_error(
                    format!("{q}.history"),
                    format!("{} times, {} factors", time_s.len(), factor.len()),
                    "table needs as many factors as times, at least one",
                ));
            }
            if time_s.iter().chain(factor.iter()).any(|v| !v.is_finite()) {
                return Err(setup_error(
                    format!("{q}.history"),
                    "table",
                    "all entries must be finite",
                ));
            }
            if time_s.windows(2).any(|w| w[1] <= w[0]) {
                return Err(setup_error(
                    format!("{q}.history.time_s"),
                    format!("{time_s:?}"),
                    "must be strictly increasing",
                ));
            }
            Ok(())
        }
    }
}

#[cfg(test)]
impl MemberDef {
    /// A free member "m" of the seed's Table 2 material (the unit tests' building block).
    pub(crate) fn free_seed(
        start_m: [f64; 3],
        end_m: [f64; 3],
        (width_m, depth_m): (f64, f64),
        asi_members: usize,
    ) -> MemberDef {
        MemberDef {
            name: "m".into(),
            start_m,
            end_m,
            section: RectSection {
                width_m,
                depth_m,
                shear_correction: None,
            },
            orientation: None,
            material: Material::seed_table2(),
            support_start: Support::Free,
            support_end: Support::Free,
            asi_members: Some(asi_members),
            initial_velocity_m_s: [0.0; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_history_table_interpolates_and_holds() {
        let h = LoadHistory::Table {
            time_s: vec![0.0, 1.0, 3.0],
            factor: vec![0.0, 2.0, 1.0],
        };
        assert_eq!(h.factor_at(-1.0), 0.0);
        assert!((h.factor_at(0.5) - 1.0).abs() < 1e-15);
        assert!((h.factor_at(2.0) - 1.5).abs() < 1e-15);
        assert_eq!(h.factor_at(5.0), 1.0);
        let r = LoadHistory::LinearRamp { ramp_time_s: 2.0 };
        assert!((r.factor_at(0.5) - 0.25).abs() < 1e-15);
        assert_eq!(r.factor_at(3.0), 1.0);
    }

    #[test]
    fn setup_deserializes_from_toml_and_refuses_unknown_keys() {
        let text = r#"
            gravity_m_s2 = [0.0, 0.0, -9.8]
            [params]
            newmark_beta = 0.4444444444444444
            [[members]]
            name = "prism"
            start_m = [0.4, 0.1, 0.0]
            end_m = [0.4, 0.1, 0.3]
            section = { width_m = 0.05, depth_m = 0.05 }
            material = { youngs_modulus_pa = 7.93e7, poisson_ratio = 0.4, density_kg_m3 = 491.0 }
            support_start = "fixed"
            [[walls]]
            kind = "plane"
            point_m = [0.0, 0.0, 0.0]
            normal = [0.0, 0.0, 1.0]
            [[prescribed_loads]]
            member = 0
            eta = 1.0
            force_n = [1.0, 0.0, 0.0]
            history = { kind = "linear_ramp", ramp_time_s = 0.1 }
        "#;
        let s: StructureSetup = toml::from_str(text).expect("valid setup");
        assert_eq!(s.members[0].support_start, Support::Fixed);
        assert_eq!(s.members[0].support_end, Support::Free);
        s.validate().expect("valid");
        let bad = text.replace("newmark_beta", "newmark_betta");
        assert!(toml::from_str::<StructureSetup>(&bad).is_err());
    }

    #[test]
    fn validation_names_the_quantity() {
        let mut s: StructureSetup = StructureSetup::default();
        s.members.push(MemberDef {
            name: "m".into(),
            start_m: [0.0; 3],
            end_m: [1.0, 0.0, 0.0],
            section: RectSection {
                width_m: -0.1,
                depth_m: 0.1,
                shear_correction: None,
            },
            orientation: None,
            material: Material::seed_table2(),
            support_start: Support::Fixed,
            support_end: Support::Free,
            asi_members: None,
            initial_velocity_m_s: [0.0; 3],
        });
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains("section.width_m"), "{e}");
        s.members[0].section.width_m = 0.1;
        s.params.newmark_beta = 0.25;
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains("newmark_beta"), "{e}");
    }
}
