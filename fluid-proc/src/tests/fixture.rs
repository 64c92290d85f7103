//! The set-up the fluid tests start from.

use super::Fluid;
use crate::linalg3::{norm2, sub};
use crate::params::IsphParams;
use crate::setup::{BoxFaces, BoxWalls, FluidSetup, WaterBlock};

/// Water at rest: one block from the origin to `water_max_m` in a tank from the origin to
/// `tank_max_m` with the default faces (closed but the top); ρ0 = 1000 kg/m³, inviscid,
/// g = 9.8 m/s² down, no obstacles, polygons or bodies, default numerics. A test changes the
/// fields it is about.
pub(crate) fn water_in_tank(
    particle_diameter_m: f64,
    dt_s: f64,
    tank_max_m: [f64; 3],
    water_max_m: [f64; 3],
) -> FluidSetup {
    FluidSetup {
        particle_diameter_m,
        dt_s,
        density_kg_m3: 1000.0,
        kinematic_viscosity_m2_s: 0.0,
        gravity_m_s2: [0.0, 0.0, -9.8],
        tank: BoxWalls {
            min_m: [0.0; 3],
            max_m: tank_max_m,
            faces: BoxFaces::default(),
            periodic: [false; 3],
        },
        obstacles: vec![],
        polygons: vec![],
        water: vec![WaterBlock {
            min_m: [0.0; 3],
            max_m: water_max_m,
            initial_velocity_m_s: [0.0; 3],
        }],
        resolved_bodies: vec![],
        wave_makers: vec![],
        params: IsphParams::default(),
    }
}

/// The index of the particle at `x` (to 1e-6 m); panics where there is none.
pub(crate) fn find(f: &Fluid, x: [f64; 3]) -> usize {
    f.parts
        .x
        .iter()
        .position(|p| norm2(sub(*p, x)) < 1e-12)
        .unwrap()
}
