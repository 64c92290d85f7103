//! Resolved reference body (fluid-isph.md §6; docs/isph.md §6 and §6.5): a fixed box of solid
//! particles (`BodyBoundary::Particles`) or with mirror-image walls on its faces
//! (`BodyBoundary::Walls`), fluid force by the two estimators of each. Every check runs for
//! both treatments; where their bounds differ, the doc comment says why.

mod common;

use common::{G, block, scene};
use fluid_proc::{BodyBoundary, Fluid, IsphParams, ResolvedBody};

fn body(name: &str, min_m: [f64; 3], max_m: [f64; 3], boundary: BodyBoundary) -> ResolvedBody {
    ResolvedBody {
        name: name.into(),
        min_m,
        max_m,
        boundary,
    }
}

/// A 0.1 × 0.1 × 0.06 m box fully submerged in a hydrostatic tank (water 0.25 m deep) feels
/// the buoyancy ρ g V upwards within 3 % and no horizontal force (brief tolerance: 3 % on the
/// primary estimator; the horizontal force is compared with 1 % of ρ g V). The secondary pair
/// estimator's uncorrected kernel gradient reads the lattice factor of the moment matrix
/// (Wendland C2, 2.4 d: −1.5 % measured, docs/isph.md §6); it is checked to 3 % too. A walled
/// body (docs/isph.md §6.5) reads the same: images' pair form 5.7929 N (−1.5 %, the same
/// lattice factor), face integral 5.8798 N (−4e-5). (Before
/// the body got gravity in its v* (PMS), the v* jump at every wetted face was a pressure source
/// and the pair estimator read +10.5 %.)
#[test]
fn submerged_box_buoyancy_equals_rho_g_v() {
    submerged_box_buoyancy_equals_rho_g_v_with(BodyBoundary::Particles);
}

#[test]
fn submerged_box_buoyancy_equals_rho_g_v_walls() {
    submerged_box_buoyancy_equals_rho_g_v_with(BodyBoundary::Walls);
}

fn submerged_box_buoyancy_equals_rho_g_v_with(boundary: BodyBoundary) {
    let d = 0.01;
    let mut setup = scene(
        d,
        [0.3, 0.2, 0.3],
        block([0.0; 3], [0.3, 0.2, 0.25]),
        IsphParams::default(),
    );
    setup
        .resolved_bodies
        .push(body("box", [0.1, 0.05, 0.08], [0.2, 0.15, 0.14], boundary));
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
            0.03,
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
    // Solid particles never move, and a fully wetted body has no free-surface particle.
    let v = f.particles();
    if boundary == BodyBoundary::Walls {
        // The water stays at rest around the walled box: without the images through its convex
        // edges (`convex_edge_support`), it flowed into the edges at 0.5 m/s (docs/isph.md §3).
        let vmax = v
            .velocities_m_s
            .iter()
            .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt())
            .fold(0.0, f64::max);
        assert!(vmax < 1e-3, "the water moves at {vmax} m/s");
    }
    for i in 0..v.id.len() {
        if v.kind[i] != fluid_proc::ParticleKind::Fluid {
            assert!(!v.free_surface[i]);
            assert_eq!(v.velocities_m_s[i], [0.0; 3]);
        }
    }
}

/// A dry body reads zero force. A dam-break column (0.1 m wide, 0.2 m high, d = 10 mm) in a
/// 0.5 m long tank, with two resolved boxes the water cannot reach within the 40 steps
/// (0.02 s; the front moves about 0.01 m): a prism standing on the floor at x = 0.35–0.4 m
/// (floor images under it) and a box hanging in the air above the column. Air exerts no force,
/// so both estimators must read zero up to the PPE solve's round-off (bound 1e-6 of the prism's
/// ρ g V = 1.47 N). Before the fixes of docs/isph.md §6 this test read 1.10 N (and the dry
/// prism of `cases/paper_prism_resolved` 0.197 N): the solid particles were all PPE unknowns,
/// so the PPE gave the dry body the hydrostatic pressure of a water column standing on the
/// floor (floor images), spread harmonically up to the pinned top particle.
#[test]
fn dry_resolved_bodies_read_zero_force() {
    dry_resolved_bodies_read_zero_force_with(BodyBoundary::Particles);
}

#[test]
fn dry_resolved_bodies_read_zero_force_walls() {
    dry_resolved_bodies_read_zero_force_with(BodyBoundary::Walls);
}

fn dry_resolved_bodies_read_zero_force_with(boundary: BodyBoundary) {
    let d = 0.01;
    let mut setup = scene(
        d,
        [0.5, 0.1, 0.4],
        block([0.0; 3], [0.1, 0.1, 0.2]),
        IsphParams::default(),
    );
    setup.resolved_bodies.push(body(
        "standing",
        [0.35, 0.025, 0.0],
        [0.4, 0.075, 0.3],
        boundary,
    ));
    setup.resolved_bodies.push(body(
        "hanging",
        [0.0, 0.02, 0.3],
        [0.08, 0.08, 0.36],
        boundary,
    ));
    let mut f = Fluid::new(setup).unwrap();
    let scale = 1000.0 * G * 0.05 * 0.05 * 0.3;
    let mut worst: f64 = 0.0;
    for _ in 0..40 {
        f.step(5e-4).unwrap();
        for b in f.resolved_body_forces() {
            for k in 0..3 {
                worst = worst.max(b.primary_n[k].abs()).max(b.secondary_n[k].abs());
            }
        }
    }
    println!("largest dry-body force component: {worst:e} N");
    assert!(worst < 1e-6 * scale, "dry body force {worst} N");
}

/// One step of the stream run: time s, fluid x-momentum kg m/s, F_x primary, pair, contact N.
struct StreamSample {
    t: f64,
    momentum: f64,
    primary: f64,
    pair: f64,
    contact: f64,
}

/// Impulsively started uniform stream past a resolved square cylinder (D = 0.05 m, face-on,
/// spanning the channel from floor to lid, so the flow is quasi two-dimensional), no gravity,
/// channel 0.25 m wide (blockage D/W = 0.2), free-slip walls, open ends.
/// Returns one [`StreamSample`] per step (and the initial state) and the fluid mass.
fn square_cylinder_stream(
    d: f64,
    steps: usize,
    boundary: BodyBoundary,
) -> (Vec<StreamSample>, f64) {
    let u = 0.5;
    let mut setup = scene(
        d,
        [0.6, 0.25, 0.05],
        fluid_proc::WaterBlock {
            min_m: [0.0; 3],
            max_m: [0.6, 0.25, 0.05],
            initial_velocity_m_s: [u, 0.0, 0.0],
        },
        IsphParams::default(),
    );
    setup.gravity_m_s2 = [0.0; 3];
    setup.tank.faces.x_min = false;
    setup.tank.faces.x_max = false;
    setup.tank.faces.z_max = true;
    setup
        .resolved_bodies
        .push(body("cyl", [0.2, 0.1, 0.0], [0.25, 0.15, 0.05], boundary));
    let mut f = Fluid::new(setup).unwrap();
    let m = 1000.0 * d * d * d;
    let momentum = |f: &Fluid| {
        let v = f.particles();
        (0..v.id.len())
            .filter(|&i| v.kind[i] == fluid_proc::ParticleKind::Fluid)
            .map(|i| m * v.velocities_m_s[i][0])
            .sum::<f64>()
    };
    let mut out = vec![StreamSample {
        t: 0.0,
        momentum: momentum(&f),
        primary: 0.0,
        pair: 0.0,
        contact: 0.0,
    }];
    for _ in 0..steps {
        let st = f.step(5e-4).unwrap();
        let b = &f.resolved_body_forces()[0];
        out.push(StreamSample {
            t: st.time_s,
            momentum: momentum(&f),
            primary: b.primary_n[0],
            pair: b.secondary_n[0],
            contact: b.contact_n[0],
        });
    }
    (out, m * f.n_fluid_particles() as f64)
}

/// Impulse balance of the whole fluid (not our code: Newton's third law) and the drag
/// coefficient of a square cylinder face-on in a uniform stream, started impulsively
/// (U = 0.5 m/s, D = 0.05 m, Re = UD/ν = 2.5e4, d = 10 mm, 300 steps = 0.15 s = 1.5 D/U).
///
/// - Without gravity and with free-slip walls parallel to the stream and open ends (p = 0),
///   only the body changes the fluid's x-momentum: P_x(t) − P_x(0) = −∫ F_x dt. The scheme's
///   difference-form gradient is not pairwise antisymmetric, so the balance closes to the
///   discretisation error only: bound 10 % of the momentum lost by t = 0.1 s for the primary
///   estimator (measured +2.7 %, docs/isph.md §6), 15 % for the pair estimator (measured
///   −10.7 %), whose uncorrected kernel gradient reads low by the lattice factor of the moment
///   matrix and which sees the solid particles' pressures only. Both include the contact force
///   of the collision model (a third of the impulse here); without it the balance missed 35 %.
///   A walled body (docs/isph.md §6.5): primary (the images' pair form) bound 10 % (measured
///   +3.7 %), the face integral 20 % (measured +14.9 %; it is a zeroth-order average of the
///   water within r_e of each tile, and which part of the start it over-reads was not
///   isolated); both include the safety net's momentum (44 % of the impulse here).
/// - C_D = F_x/(½ ρ U² D H) averaged over 0.05–0.15 s: a square face-on at high Re has
///   C_D ≈ 2.1 in an unbounded stream (Hoerner 1965, Fluid-Dynamic Drag, ch. 3), raised by
///   the blockage D/W = 0.2 to about 2.1/(1 − 0.2)² ≈ 3.3 (the usual (1 − B)⁻² correction) once
///   the wake has formed; early in the start the wake is still short and the drag lower. The
///   bound is an order of magnitude only: 1 ≤ C_D ≤ 6.
#[test]
fn square_cylinder_impulsive_stream_momentum_balance() {
    square_cylinder_impulsive_stream_momentum_balance_with(BodyBoundary::Particles);
}

#[test]
fn square_cylinder_impulsive_stream_momentum_balance_walls() {
    square_cylinder_impulsive_stream_momentum_balance_with(BodyBoundary::Walls);
}

fn square_cylinder_impulsive_stream_momentum_balance_with(boundary: BodyBoundary) {
    let dt = 5e-4;
    let (h, mass) = square_cylinder_stream(0.01, 300, boundary);
    let (mut ip, mut iq, mut ic) = (vec![0.0], vec![0.0], vec![0.0]);
    for w in h.windows(2) {
        ip.push(ip[ip.len() - 1] + w[1].primary * dt);
        iq.push(iq[iq.len() - 1] + w[1].pair * dt);
        ic.push(ic[ic.len() - 1] + w[1].contact * dt);
    }
    let k = 200; // t = 0.1 s
    let lost = h[0].momentum - h[k].momentum;
    let (ep, eq) = ((ip[k] - lost) / lost, (iq[k] - lost) / lost);
    println!(
        "momentum lost by the fluid to t = {:.3} s: {lost:.5} N s; impulse primary {:.5} ({:+.1} %), pair {:.5} ({:+.1} %), of which contact {:.5}",
        h[k].t,
        ip[k],
        100.0 * ep,
        iq[k],
        100.0 * eq,
        ic[k]
    );
    assert!(lost > 0.0);
    // (primary, second) bounds: see the doc comment.
    let (bp, bq) = match boundary {
        BodyBoundary::Particles => (0.10, 0.15),
        BodyBoundary::Walls => (0.10, 0.20),
    };
    assert!(ep.abs() < bp, "primary impulse off by {ep}");
    assert!(eq.abs() < bq, "second estimator's impulse off by {eq}");
    let (k0, k1) = (100, 300);
    let u = 0.5 * (h[k0].momentum + h[k1].momentum) / mass;
    let q = 0.5 * 1000.0 * u * u * 0.05 * 0.05;
    let t = (k1 - k0) as f64 * dt;
    let (cdp, cdq) = ((ip[k1] - ip[k0]) / t / q, (iq[k1] - iq[k0]) / t / q);
    let cdm = (h[k0].momentum - h[k1].momentum) / t / q;
    println!("C_D over 0.05-0.15 s: primary {cdp:.2}, pair {cdq:.2}, fluid momentum {cdm:.2}");
    for cd in [cdp, cdq, cdm] {
        assert!((1.0..=6.0).contains(&cd), "C_D = {cd}");
    }
}

/// The face-pressure probe (`Fluid::water_pressure_at`, docs/isph.md §6.4) reads the water's
/// hydrostatic pressure on the face of a box that stands on the floor and pierces the surface
/// of still water (0.2 m deep, d = 10 mm, 100 steps of 0.5 ms after the release at rest). The
/// free surface p = 0 is the top layer of particles, whose centres lie d/2 below the water
/// block's top, so the hydrostatic pressure is ρ g (h − d/2 − z). Tolerance 1 % of ρ g h
/// (measured: within 4 Pa, 0.2 %, at every height; the hydrostatic step of a d/2 error in
/// the surface would be 2.5 %). Inside the body,
/// deeper than r_e below the face, it reads 0 (no water in the support), where the all-particle
/// Shepard average `pressure_at` reads the solid particles' continuation of the water's
/// pressure: the probe leaves the solid out.
#[test]
fn face_pressure_reads_the_water_on_the_face() {
    face_pressure_reads_the_water_on_the_face_with(BodyBoundary::Particles);
}

#[test]
fn face_pressure_reads_the_water_on_the_face_walls() {
    face_pressure_reads_the_water_on_the_face_with(BodyBoundary::Walls);
}

fn face_pressure_reads_the_water_on_the_face_with(boundary: BodyBoundary) {
    let d = 0.01;
    let h = 0.2;
    let mut setup = scene(
        d,
        [0.3, 0.2, 0.3],
        block([0.0; 3], [0.3, 0.2, h]),
        IsphParams::default(),
    );
    setup
        .resolved_bodies
        .push(body("post", [0.1, 0.05, 0.0], [0.2, 0.15, 0.26], boundary));
    let mut f = Fluid::new(setup).unwrap();
    for _ in 0..100 {
        f.step(5e-4).unwrap();
    }
    let rho_g = 1000.0 * G;
    for z in [0.03, 0.07, 0.1, 0.13, 0.17] {
        let face = f.water_pressure_at([0.2, 0.1, z]);
        let all = f.pressure_at([0.2, 0.1, z]);
        let exact = rho_g * (h - 0.5 * d - z);
        println!(
            "z = {z}: face {face:.1} Pa, all particles {all:.1} Pa, hydrostatic {exact:.1} Pa"
        );
        assert!(
            (face - exact).abs() < 0.01 * rho_g * h,
            "z = {z}: face pressure {face} Pa against rho g (h - d/2 - z) = {exact} Pa"
        );
    }
    let inside = [0.15, 0.1, 0.1];
    let (face, all) = (f.water_pressure_at(inside), f.pressure_at(inside));
    println!("inside the body: face {face} Pa, all particles {all} Pa");
    assert_eq!(face, 0.0, "no water within r_e of the body's centre");
    if boundary == BodyBoundary::Particles {
        assert!(
            all > 0.1 * rho_g * h,
            "the solid particles carry pressure: {all} Pa"
        );
    }
}
