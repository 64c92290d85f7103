//! Scenes shared by the benchmarks.

use structure_proc::*;

/// Column grid nx x ny, nz storeys of height 0.3 m, bays 0.3 m; columns fixed at the floor.
pub fn frame(nx: usize, ny: usize, nz: usize, plastic: bool, asi_members: usize) -> StructureSetup {
    let (bay, storey) = (0.3, 0.3);
    let mut material = Material::seed_table2();
    // plastic: a yield stress low enough that the lateral loads form hinges (M_p = 0.16 N m against a
    // column base moment of ~0.3 N m); the frames then sway into a mechanism with many active hinges
    material.yield_stress_pa = if plastic { Some(5e3) } else { None };
    let mut members = Vec::new();
    let p = |i: usize, j: usize, k: usize| [i as f64 * bay, j as f64 * bay, k as f64 * storey];
    let mk = |a: [f64; 3], b: [f64; 3], support: Support| MemberDef {
        name: String::new(),
        start_m: a,
        end_m: b,
        section: RectSection {
            width_m: 0.05,
            depth_m: 0.05,
            shear_correction: None,
        },
        orientation: None,
        material: material.clone(),
        support_start: support,
        support_end: Support::Free,
        asi_members: Some(asi_members),
        initial_velocity_m_s: [0.0; 3],
    };
    for k in 0..nz {
        for i in 0..nx {
            for j in 0..ny {
                let support = if k == 0 {
                    Support::Fixed
                } else {
                    Support::Free
                };
                members.push(mk(p(i, j, k), p(i, j, k + 1), support));
                if i + 1 < nx {
                    members.push(mk(p(i, j, k + 1), p(i + 1, j, k + 1), Support::Free));
                }
                if j + 1 < ny {
                    members.push(mk(p(i, j, k + 1), p(i, j + 1, k + 1), Support::Free));
                }
            }
        }
    }
    // lateral loads at mid-height of every column, ramped over 0.02 s (drag-like)
    let prescribed_loads = (0..members.len())
        .filter(|&m| members[m].start_m[2] != members[m].end_m[2])
        .map(|m| PrescribedLoad {
            member: m,
            eta: 0.5,
            force_n: [2.0, 1.0, 0.0],
            history: LoadHistory::LinearRamp { ramp_time_s: 0.02 },
        })
        .collect();
    StructureSetup {
        gravity_m_s2: [0.0, 0.0, -9.8],
        members,
        walls: vec![],
        params: AsiGaussParams::default(),
        prescribed_loads,
    }
}

/// Grid (nx, ny, nz) whose frame has the member count closest to `target`.
pub fn grid_for(target: usize) -> (usize, usize, usize) {
    let mut best = (usize::MAX, (1, 1, 1));
    for nz in 1usize..=12 {
        for nx in 1..=30 {
            for ny in nx..=nx + 1 {
                let m: usize = nz * (nx * ny + (nx - 1) * ny + nx * (ny - 1));
                let d = m.abs_diff(target);
                if d < best.0 {
                    best = (d, (nx, ny, nz));
                }
            }
        }
    }
    best.1
}
