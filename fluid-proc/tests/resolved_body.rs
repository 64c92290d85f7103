//! Resolved reference body (fluid-isph.md §6): fixed box of solid particles, fluid force by
//! the two estimators.

mod common;

use common::{G, block, scene};
use fluid_proc::{Fluid, IsphParams, ResolvedBody};

/// A 0.1 × 0.1 × 0.06 m box fully submerged in a hydrostatic tank (water 0.25 m deep) feels
/// the buoyancy ρ g V upwards within 3 % and no horizontal force (brief tolerance: 3 % on the
/// primary estimator; the horizontal force is compared with 1 % of ρ g V). The secondary pair
/// estimator only sums solid–fluid pairs with the solid particles' own pressures, which the PPE
/// does not make a smooth continuation of the fluid's across the face (the v* jump at the face
/// is a pressure source there): it reads about 10 % high here (measured, docs/isph.md), so it
/// is checked to 15 % only.
#[test]
fn submerged_box_buoyancy_equals_rho_g_v() {
    let d = 0.01;
    let mut setup = scene(
        d,
        [0.3, 0.2, 0.3],
        block([0.0; 3], [0.3, 0.2, 0.25]),
        IsphParams::default(),
    );
    setup.resolved_bodies.push(ResolvedBody {
        name: "box".into(),
        min_m: [0.1, 0.05, 0.08],
        max_m: [0.2, 0.15, 0.14],
    });
    let mut f = Fluid::new(setup).unwrap();
    let volume = 0.1 * 0.1 * 0.06;
    let buoyancy = 1000.0 * G * volume;
    for _ in 0..100 {
        f.step(5e-4).unwrap();
    }
    let forces = f.resolved_body_forces();
    assert_eq!(forces.len(), 1);
    let b = &forces[0];
    assert_eq!(b.name, "box");
    let ch = b.channels();
    assert_eq!(ch[0].0, "box_fx_n");
    assert_eq!(ch[2].0, "box_fz_n");
    println!(
        "primary {:?} secondary {:?} (rho g V = {buoyancy})",
        b.primary_n, b.secondary_n
    );
    for (name, fz, fx, fy, tol) in [
        (
            "primary",
            b.primary_n[2],
            b.primary_n[0],
            b.primary_n[1],
            0.03,
        ),
        (
            "pair",
            b.secondary_n[2],
            b.secondary_n[0],
            b.secondary_n[1],
            0.15,
        ),
    ] {
        assert!(
            (fz - buoyancy).abs() < tol * buoyancy,
            "{name}: F_z = {fz}, rho g V = {buoyancy}"
        );
        assert!(
            fx.abs() < 0.01 * buoyancy && fy.abs() < 0.01 * buoyancy,
            "{name}: {fx} {fy}"
        );
    }
    // Solid particles never move and are never free surface.
    let v = f.particles();
    for i in 0..v.id.len() {
        if v.kind[i] != fluid_proc::ParticleKind::Fluid {
            assert!(!v.free_surface[i]);
            assert_eq!(v.velocities_m_s[i], [0.0; 3]);
        }
    }
}
