//! Builders shared by the verification tests.
#![allow(dead_code)]

use structure_proc::*;

/// Steel-like material (E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3); `yield_pa` None = elastic.
pub fn steel(yield_pa: Option<f64>) -> Material {
    Material {
        youngs_modulus_pa: 2.1e11,
        poisson_ratio: 0.3,
        density_kg_m3: 7850.0,
        yield_stress_pa: yield_pa,
        fracture: None,
    }
}

/// A member with the given geometry; `section` = (width, depth), `supports` = (start, end).
pub fn member(
    name: &str,
    start: [f64; 3],
    end: [f64; 3],
    (width, depth): (f64, f64),
    material: Material,
    (support_start, support_end): (Support, Support),
    asi_members: usize,
) -> MemberDef {
    MemberDef {
        name: name.into(),
        start_m: start,
        end_m: end,
        section: RectSection {
            width_m: width,
            depth_m: depth,
            shear_correction: None,
        },
        orientation: None,
        material,
        support_start,
        support_end,
        asi_members: Some(asi_members),
        initial_velocity_m_s: [0.0; 3],
    }
}

/// A constant prescribed load.
pub fn load(member: usize, eta: f64, force: [f64; 3]) -> PrescribedLoad {
    PrescribedLoad {
        member,
        eta,
        force_n: force,
        history: LoadHistory::Constant,
    }
}

/// Setup without gravity.
pub fn setup(members: Vec<MemberDef>, loads: Vec<PrescribedLoad>) -> StructureSetup {
    StructureSetup {
        gravity_m_s2: [0.0; 3],
        members,
        walls: vec![],
        params: AsiGaussParams::default(),
        prescribed_loads: loads,
    }
}

/// Elastic constants of a section: (E I about the bending axis, k G A) for bending that deflects along
/// the section side `bending_side` (the other side is `other_side`).
pub fn bending_constants(m: &Material, bending_side: f64, other_side: f64) -> (f64, f64) {
    let i = other_side * bending_side.powi(3) / 12.0;
    let g = m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
    (
        m.youngs_modulus_pa * i,
        5.0 / 6.0 * g * bending_side * other_side,
    )
}

pub fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
