//! The seed paper's structure scenario (Table 2): a 0.05 m square prism, 0.30 m tall, fixed at the floor,
//! dt = 5e-4 s, loaded by drag and buoyancy at sub-member centroids every 5 mm that change every step, as
//! the coupling will apply them (eqs. (19)–(23)). The load model here is a stand-in surge (not the
//! coupling): velocity U(t) and water depth h(t) of a dam-break front reaching the prism at 0.15 s.

mod common;
use common::*;
use structure_proc::*;

const B: f64 = 0.05;
const H: f64 = 0.30;
const D_SUB: f64 = 0.005;

fn surge(t: f64) -> (f64, f64) {
    let arrive = 0.15;
    if t < arrive {
        return (0.0, 0.0);
    }
    let u = 1.5 * ((t - arrive) / 0.02).min(1.0);
    let h = (2.0 * (t - arrive)).min(0.12);
    (u, h)
}

/// Drag 1/2 C_D rho |v_rel| v_rel D l (C_D = 2.1, relative velocity, axial part included as the seed
/// does after fracture) and buoyancy rho g A l on every submerged 5 mm sub-member, at its centroid.
fn surge_loads(s: &Structure, t: f64, out: &mut Vec<PointLoad>) {
    out.clear();
    let (u, h) = surge(t);
    for seg in s.segments() {
        let [x1, x2] = seg.end_positions_m;
        let [v1, v2] = seg.end_velocities_m_s;
        let len = norm([x2[0] - x1[0], x2[1] - x1[1], x2[2] - x1[2]]);
        let n = ((len / D_SUB).round() as usize).max(1);
        for k in 0..n {
            let xi = -1.0 + (2 * k + 1) as f64 / n as f64;
            let (w1, w2) = (0.5 * (1.0 - xi), 0.5 * (1.0 + xi));
            let z = w1 * x1[2] + w2 * x2[2];
            if z > h {
                continue;
            }
            let l = len / n as f64;
            let vrel: Vec<f64> = (0..3)
                .map(|d| if d == 0 { u } else { 0.0 } - (w1 * v1[d] + w2 * v2[d]))
                .collect();
            let speed = norm([vrel[0], vrel[1], vrel[2]]);
            let c = 0.5 * 2.1 * 1000.0 * speed * B * l;
            let fb = 1000.0 * 9.8 * B * B * l;
            out.push(PointLoad {
                element_id: seg.element_id,
                xi,
                force_n: [c * vrel[0], c * vrel[1], c * vrel[2] + fb],
            });
        }
    }
}

fn prism(material: Material) -> StructureSetup {
    let m = member(
        "prism",
        [0.4, 0.1, 0.0],
        [0.4, 0.1, H],
        (B, B),
        material,
        (Support::Fixed, Support::Free),
        4,
    );
    let mut s = setup(vec![m], vec![]);
    s.gravity_m_s2 = [0.0, 0.0, -9.8];
    s
}

/// Table 2 material: 1000 steps at dt = 5e-4 s run without error, the prism stays elastic (base moment
/// ~1 N m << M_0 = 186.9 N m) and its tip deflection stays bounded by twice the static deflection under
/// the peak load (a dynamic load factor of at most 2 for a suddenly applied load).
#[test]
fn seed_table2_prism_stable_under_stepwise_drag_at_dt_5e_4() {
    let mut s = Structure::new(prism(Material::seed_table2())).unwrap();
    let mut loads = Vec::new();
    let mut max_tip: f64 = 0.0;
    let mut max_base_moment: f64 = 0.0;
    for _ in 0..1000 {
        let t1 = s.time_s() + 5e-4;
        surge_loads(&s, t1, &mut loads);
        let stats = s.step(5e-4, &loads).unwrap();
        assert_eq!(stats.plastic_hinges, 0);
        max_tip = max_tip.max(norm(s.displacement_at(0, 1.0).unwrap()));
        let base = s.elements().next().unwrap().end_section_forces[0];
        max_base_moment = max_base_moment.max((base[3].powi(2) + base[4].powi(2)).sqrt());
    }
    // static tip deflection under the final load: drag q over 0.12 m from the base, w = q a^3 (4L - a) / (24 EI)
    let mat = Material::seed_table2();
    let (ei, _) = bending_constants(&mat, B, B);
    let q = 0.5 * 2.1 * 1000.0 * 1.5f64.powi(2) * B;
    let a: f64 = 0.12;
    let w_static = q * a.powi(3) * (4.0 * H - a) / (24.0 * ei);
    eprintln!(
        "seed prism: max tip displacement {max_tip:.3e} m (static {w_static:.3e} m), max base moment {max_base_moment:.3} N m"
    );
    assert!(max_tip < 2.0 * w_static && max_tip > 0.5 * w_static);
}

/// Case-6-like: yield stress lowered to 1e4 Pa (M_p = 0.31 N m) and critical curvatures of 1 /m: the
/// prism yields at its base, fractures there after the surge arrives, and the broken piece
/// (rho_s / rho_w = 0.491) floats up and is carried downstream, stable at dt = 5e-4 s to t = 0.5 s.
#[test]
fn seed_case6_prism_fractures_at_base_and_floats_away() {
    case6(false);
}

/// The same with contact on against the tank (floor and four walls of the reconstructed 0.8 x 0.2 m tank,
/// paper.md): the prism stands on the floor (that initial overlap is exempt), breaks, and its spheres
/// never penetrate a wall by more than the stated tolerance.
#[test]
fn seed_case6_prism_fractures_with_tank_contact() {
    case6(true);
}

fn case6(contact: bool) {
    let mut mat = Material::seed_table2();
    mat.yield_stress_pa = Some(1e4);
    mat.fracture = Some(FractureCriticalValues {
        curvature_x_per_m: Some(1.0),
        curvature_y_per_m: Some(1.0),
        ..Default::default()
    });
    let mut setup = prism(mat);
    setup.params.fracture = true;
    if contact {
        setup.params.contact.enabled = true;
        let plane = |p: [f64; 3], n: [f64; 3]| ContactWall::Plane {
            point_m: p,
            normal: n,
        };
        setup.walls = vec![
            plane([0.0; 3], [0.0, 0.0, 1.0]),
            plane([0.0; 3], [1.0, 0.0, 0.0]),
            plane([0.8, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            plane([0.0; 3], [0.0, 1.0, 0.0]),
            plane([0.0, 0.2, 0.0], [0.0, -1.0, 0.0]),
        ];
    }
    let tol = setup.params.contact.penetration_tolerance_over_radius * B / 2.0;
    let mut s = Structure::new(setup).unwrap();
    let mut max_pen: f64 = 0.0;
    let ids = s.member_element_ids(0).unwrap();
    let mut loads = Vec::new();
    let mut fracture = None;
    let mut hinge_seen = false;
    for _ in 0..1000 {
        let t1 = s.time_s() + 5e-4;
        surge_loads(&s, t1, &mut loads);
        let stats = s.step(5e-4, &loads).unwrap();
        hinge_seen |= stats.plastic_hinges > 0;
        max_pen = max_pen.max(s.max_contact_penetration_m());
        for e in s.take_events() {
            let StructureEvent::Fracture(f) = e;
            fracture.get_or_insert(f);
        }
    }
    let f = fracture.expect("the prism must break");
    let (x, v, _) = s.centre_of_mass(&ids).unwrap();
    eprintln!(
        "case 6 (contact {contact}): fracture at t = {:.4} s, z = {:.4} m, element {}; at 0.5 s centre {x:?}, \
         velocity {v:?}, max penetration {max_pen:.2e} m",
        f.time_s, f.position_m[2], f.element_id
    );
    assert!(max_pen <= tol);
    assert!(hinge_seen);
    assert!(
        f.position_m[2].abs() < 1e-9 && f.element_id == ids[0],
        "breaks at the base"
    );
    assert!(f.time_s > 0.15 && f.time_s < 0.3);
    assert!(x[0] > 0.45, "carried downstream");
    assert!(v[0] > 0.0);
}
