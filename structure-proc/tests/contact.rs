//! Particle (penalty-sphere) contact: member on the floor and member against member
//! (`structure-asigauss.md` §4.3, §6.7 "Contact").

mod common;
use common::*;
use structure_proc::*;

const B: f64 = 0.05;

fn contact_setup(members: Vec<MemberDef>, gravity: bool) -> StructureSetup {
    let mut s = setup(members, vec![]);
    if gravity {
        s.gravity_m_s2 = [0.0, 0.0, -9.8];
    }
    s.params.contact.enabled = true;
    s.walls = vec![ContactWall::Plane {
        point_m: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
    }];
    s
}

/// A horizontal 1 m member (seed material, 0.05 m square) dropped from 5 cm above the floor (impact
/// 0.99 m/s, below the 2 m/s design velocity) comes to rest on it: the penetration never exceeds the
/// stated tolerance delta_max = 0.05 r (§4.3), and after 0.6 s the member lies still at z = r (the static
/// penetration m g / k is 1e-6 r).
#[test]
fn member_dropped_on_floor_comes_to_rest_without_passing_through() {
    drop_on_floor(1);
}

/// The same with a 3 x 3 grid of spheres across the section (§4.3 "3x3 grid" for the corners): the
/// off-axis spheres load the rotations (o x F) and the member still comes to rest flat, at z = B / 2.
#[test]
fn member_dropped_on_floor_with_sphere_grid_comes_to_rest() {
    drop_on_floor(3);
}

fn drop_on_floor(spheres_across: usize) {
    let r = B / 2.0;
    let r_sphere = B / (2.0 * spheres_across as f64);
    let z0 = r + 0.05;
    let m = member(
        "log",
        [0.0, 0.0, z0],
        [1.0, 0.0, z0],
        (B, B),
        Material::seed_table2(),
        (Support::Free, Support::Free),
        4,
    );
    let mut s0 = contact_setup(vec![m], true);
    s0.params.contact.spheres_across = spheres_across;
    let tol = s0.params.contact.penetration_tolerance_over_radius * r_sphere;
    let mut s = Structure::new(s0).unwrap();
    let mut max_pen: f64 = 0.0;
    let mut min_z = f64::INFINITY;
    for _ in 0..3000 {
        s.step(2e-4, &[]).unwrap();
        max_pen = max_pen.max(s.max_contact_penetration_m());
        for eta in [0.0, 0.5, 1.0] {
            min_z = min_z.min(s.position_at(0, eta).unwrap()[2]);
        }
    }
    let z_end = s.position_at(0, 0.5).unwrap()[2];
    let v_end = norm(s.velocity_at(0, 0.5).unwrap());
    eprintln!(
        "floor drop: max penetration {:.3e} m ({:.3} of tolerance), lowest axis point {:.5} m, rest at z = {z_end:.6} m, |v| = {v_end:.2e}",
        max_pen,
        max_pen / tol,
        min_z
    );
    assert!(max_pen <= tol, "penetration {max_pen} > {tol}");
    assert!(min_z >= r - tol);
    assert!((z_end - r).abs() < 0.01 * tol, "rests on the floor");
    assert!(v_end < 1e-3, "at rest");
}

/// Two free members crossing at right angles, one moving at 1 m/s towards the other (no gravity): they
/// collide and separate; the sphere penetration stays below delta_max = 0.05 r at every step (§4.3); the
/// axes come no closer than the sphere chains allow, sqrt(4 r^2 - s^2 / 2) (crossing point midway between
/// spheres of spacing s on both members: 1.97 r for s = r / 2), minus delta_max; the total
/// linear momentum is conserved to round-off (equal and opposite contact forces, symmetric implicit
/// stiffness and dashpots; tolerance 1e-10), and the rebound of the centres of mass is inelastic
/// (e = 0.3, and some energy goes into bending vibration).
#[test]
fn crossing_members_collide_without_interpenetration() {
    let r = B / 2.0;
    let a = member(
        "a",
        [-0.5, 0.0, 0.0],
        [0.5, 0.0, 0.0],
        (B, B),
        Material::seed_table2(),
        (Support::Free, Support::Free),
        4,
    );
    let mut b = member(
        "b",
        [0.0, -0.5, 0.08],
        [0.0, 0.5, 0.08],
        (B, B),
        Material::seed_table2(),
        (Support::Free, Support::Free),
        4,
    );
    b.initial_velocity_m_s = [0.0, 0.0, -1.0];
    let mut st = contact_setup(vec![a, b], false);
    st.walls.clear();
    let tol = st.params.contact.penetration_tolerance_over_radius * r;
    let spacing = st.params.contact.sphere_spacing_over_radius * r;
    let contact_gap = (4.0 * r * r - spacing * spacing / 2.0).sqrt();
    let mut s = Structure::new(st).unwrap();
    let p0 = s.linear_momentum();
    let mut max_pen: f64 = 0.0;
    let mut min_gap = f64::INFINITY;
    for _ in 0..1500 {
        s.step(2e-4, &[]).unwrap();
        max_pen = max_pen.max(s.max_contact_penetration_m());
        let za = s.position_at(0, 0.5).unwrap()[2];
        let zb = s.position_at(1, 0.5).unwrap()[2];
        min_gap = min_gap.min(zb - za);
    }
    let p1 = s.linear_momentum();
    let va = s
        .centre_of_mass(&s.member_element_ids(0).unwrap())
        .unwrap()
        .1[2];
    let vb = s
        .centre_of_mass(&s.member_element_ids(1).unwrap())
        .unwrap()
        .1[2];
    eprintln!(
        "crossing members: max penetration {max_pen:.3e} m ({:.3} of tolerance), min axis gap {min_gap:.5} m (2r = {}), velocities after: a {va:.4}, b {vb:.4} m/s",
        max_pen / tol,
        2.0 * r
    );
    assert!(max_pen <= tol);
    assert!(
        min_gap >= contact_gap - tol,
        "{min_gap} < {contact_gap} - {tol}"
    );
    let drift = norm([p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]]);
    eprintln!(
        "crossing members: momentum drift {:.2e} relative",
        drift / norm(p0)
    );
    assert!(drift < 1e-10 * norm(p0), "momentum {p0:?} -> {p1:?}");
    assert!(
        vb > -1.0 && va < 0.0 && vb - va > 0.0,
        "separating after the impact"
    );
    assert!(vb - va < 1.0, "inelastic rebound");
}
