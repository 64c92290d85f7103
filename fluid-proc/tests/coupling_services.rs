//! Coupling services: point sampling (fluid-isph.md §5), point reactions (paper eq. (24)),
//! probes, particle ids, and the reported failures.

mod common;

use common::{block, scene};
use fluid_proc::{Fluid, FluidError, IsphParams, PointSample};

fn at_rest(d: f64) -> Fluid {
    // 0.2 × 0.2 m tank, water 0.1 m deep; diagnostics on the initial lattice.
    let setup = scene(
        d,
        [0.2, 0.2, 0.2],
        block([0.0; 3], [0.2, 0.2, 0.1]),
        IsphParams::default(),
    );
    let mut f = Fluid::new(setup).unwrap();
    f.update_diagnostics();
    f
}

/// Brief: on a flat free surface at rest, λ at a point on the surface ≈ 0.5, one d below ≈
/// the interior value, one d above < 0.2. "On the surface" is the top particle layer, where
/// the free-surface condition sits (fluid-isph.md §5.3). Points are off the lattice columns
/// by (0.3 d, 0.2 d). Tolerances: ±0.03 around 0.5 (the λ(x) plateau between the top layer
/// and the physical surface, §5.3 table, is 0.47–0.50); "≈ interior" as within 5 % of λ at a
/// point 4 d deep.
#[test]
fn sampled_lambda_on_flat_free_surface() {
    let d = 0.01;
    let f = at_rest(d);
    let z_top = 0.1 - 0.5 * d;
    let (x, y) = (0.1 + 0.3 * d, 0.1 + 0.2 * d);
    let pts = [
        [x, y, z_top],
        [x, y, z_top - d],
        [x, y, z_top + d],
        [x, y, z_top - 4.0 * d],
        [x, y, z_top + 3.0 * d],
    ];
    let mut out = [PointSample::default(); 5];
    f.sample(&pts, &mut out);
    let interior = out[3].lambda_min;
    println!(
        "lambda: surface {:.3}, one d below {:.3}, one d above {:.3}, interior {interior:.3}",
        out[0].lambda_min, out[1].lambda_min, out[2].lambda_min
    );
    assert!(interior > 0.95, "{interior}");
    assert!(
        (out[0].lambda_min - 0.5).abs() < 0.03,
        "surface {}",
        out[0].lambda_min
    );
    assert!(
        (out[1].lambda_min - interior).abs() < 0.05 * interior,
        "one d below {} vs interior {interior}",
        out[1].lambda_min
    );
    assert!(out[2].lambda_min < 0.2, "one d above {}", out[2].lambda_min);
    // Outside every support: v = 0, λ = 0, no neighbours.
    assert_eq!(out[4], PointSample::default());
}

/// Near walls the images fill the support: λ at a point d/2 above the floor and d/2 from a
/// side wall is the interior value, and a uniform flow along the floor and that wall is
/// reproduced exactly by the Shepard interpolation (free-slip images carry the same tangential
/// velocity; round-off tolerance 1e-12).
#[test]
fn sampling_next_to_walls_sees_a_full_support() {
    let d = 0.01;
    let mut setup = scene(
        d,
        [0.6, 0.2, 0.2],
        block([0.2, 0.0, 0.0], [0.4, 0.2, 0.1]),
        IsphParams::default(),
    );
    setup.water[0].initial_velocity_m_s = [0.3, 0.0, 0.0];
    let mut f = Fluid::new(setup).unwrap();
    f.update_diagnostics();
    let pts = [[0.3 + 0.1 * d, 0.5 * d, 0.5 * d], [0.3, 0.1, 0.05]];
    let mut out = [PointSample::default(); 2];
    f.sample(&pts, &mut out);
    // λ(x) of a perfect lattice varies with the point's offset from the lattice sites by a few
    // per cent (fluid-isph.md §5.3: 0.983–0.994 for the cubic spline): tolerance 0.05.
    assert!(
        (out[0].lambda_min - out[1].lambda_min).abs() < 0.05,
        "{out:?}"
    );
    for o in &out {
        assert!((o.velocity_m_s[0] - 0.3).abs() < 1e-12, "{o:?}");
        assert!(o.velocity_m_s[1].abs() < 1e-12 && o.velocity_m_s[2].abs() < 1e-12);
    }
}

/// Eq. (24): the spread of each reaction sums to the input to round-off (relative 1e-12); a
/// centroid with no particle within r_e is spread around its fallback point instead (module
/// docs of `reactions`), and only a reaction with neither is reported and applies nothing.
#[test]
fn point_reactions_spread_sums_exactly_to_the_input() {
    let d = 0.01;
    let mut f = at_rest(d);
    let centroids = [
        [0.1, 0.1, 0.05],
        [0.03, 0.17, 0.02],
        [0.1, 0.1, 0.5],
        [0.1, 0.1, 0.6],
    ];
    let fallbacks = [[0.0; 3], [0.0; 3], [0.1, 0.1, 0.04], [0.1, 0.1, 0.7]];
    let forces = [
        [0.3, -0.2, 0.1],
        [-0.05, 0.02, 0.4],
        [1.0, 1.0, 1.0],
        [2.0, 0.0, 0.0],
    ];
    let s = f
        .set_point_reactions(&centroids, &fallbacks, &forces)
        .unwrap();
    assert_eq!(s.n_applied, 3);
    assert_eq!(s.at_fallback, vec![2]);
    assert_eq!(s.without_support, vec![3]);
    assert_eq!(s.unapplied_n, [2.0, 0.0, 0.0]);
    for (k, got) in s.total_applied_n.iter().enumerate() {
        let want = forces[0][k] + forces[1][k] + forces[2][k];
        assert!((got - want).abs() < 1e-12 * want.abs().max(1.0));
    }
    let e = f
        .set_point_reactions(&centroids, &fallbacks, &forces[..2])
        .unwrap_err();
    assert!(matches!(e, FluidError::LengthMismatch { .. }));
}

/// A centroid that only a thin layer of fluid reaches (one particle d above the top layer, its
/// kernel sum far below full support) while its sampling point is deep in the water: the
/// centroid keeps the share Σ/`reaction_full_support` and the sampling point takes the rest, so
/// the total is exact (1e-12) and no particle takes more than a fully supported centroid would
/// give it (module docs of `reactions`; `reaction_full_support = 0.9`); with the default 0 (the
/// paper's literal eq. (24)) the whole force lands on the few top-layer particles near the centroid: measured
/// 2.5 times the largest full-support share per particle (bound 2: a thin toe of the dam break
/// has even fewer particles in reach).
#[test]
fn point_reaction_at_a_thin_toe_is_shared_with_the_sampling_point() {
    let d = 0.01;
    let largest = |f: &Fluid| {
        f.pending_reaction_forces_n()
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    };
    let force = [[1.0, 0.0, 0.0]];
    let sharing = IsphParams {
        reaction_full_support: 0.9,
        ..IsphParams::default()
    };
    let mut f = Fluid::new(scene(
        d,
        [0.2, 0.2, 0.2],
        block([0.0; 3], [0.2, 0.2, 0.1]),
        sharing,
    ))
    .unwrap();
    f.update_diagnostics();
    // Fully submerged centroid: the reference of what one particle takes at full support.
    let s = f
        .set_point_reactions(&[[0.1, 0.1, 0.05]], &[[0.05, 0.1, 0.05]], &force)
        .unwrap();
    assert!(s.at_fallback.is_empty(), "{s:?}");
    let full = largest(&f);
    // Toe: the top layer is at z = 0.095; the centroid 1.5 d above it.
    let toe = [[0.1, 0.1, 0.095 + 1.5 * d]];
    let s = f
        .set_point_reactions(&toe, &[[0.05, 0.1, 0.05]], &force)
        .unwrap();
    assert_eq!(s.at_fallback, vec![0]);
    assert!((s.total_applied_n[0] - 1.0).abs() < 1e-12, "{s:?}");
    assert!(s.total_applied_n[1].abs() < 1e-12 && s.total_applied_n[2].abs() < 1e-12);
    let shared = largest(&f);
    assert!(shared <= full * (1.0 + 1e-9), "{shared} > {full}");
    // The paper's literal form: everything on the particles near the toe centroid.
    let literal = IsphParams {
        reaction_full_support: 0.0,
        ..IsphParams::default()
    };
    let setup = scene(
        d,
        [0.2, 0.2, 0.2],
        block([0.0; 3], [0.2, 0.2, 0.1]),
        literal,
    );
    let mut g = Fluid::new(setup).unwrap();
    g.update_diagnostics();
    let s = g
        .set_point_reactions(&toe, &[[0.05, 0.1, 0.05]], &force)
        .unwrap();
    assert!(s.at_fallback.is_empty());
    assert!((s.total_applied_n[0] - 1.0).abs() < 1e-12);
    let concentrated = largest(&g);
    println!(
        "largest particle force: full support {full:.4e} N, shared {shared:.4e} N, literal eq. (24) {concentrated:.4e} N"
    );
    assert!(concentrated > 2.0 * full, "{concentrated} vs {full}");
}

/// The surge-front and column-height probes read the initial column exactly (particle faces:
/// centres ± d/2), and particle ids survive the per-step reordering.
#[test]
fn probes_on_the_initial_column_and_stable_ids() {
    let d = 0.02;
    let setup = common::dam_break(d, IsphParams::default());
    let mut f = Fluid::new(setup).unwrap();
    assert!((f.surge_front_x_m() - 0.2).abs() < 1e-12);
    assert!((f.column_height_m(2.0 * d) - 0.4).abs() < 1e-12);
    let id_pos: std::collections::HashMap<u64, [f64; 3]> = {
        let v = f.particles();
        v.id.iter()
            .copied()
            .zip(v.positions_m.iter().copied())
            .collect()
    };
    f.step(5e-4).unwrap();
    let v = f.particles();
    let mut ids: Vec<u64> = v.id.to_vec();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), v.id.len());
    for (id, x) in v.id.iter().zip(v.positions_m) {
        let x0 = id_pos[id];
        let moved =
            ((x[0] - x0[0]).powi(2) + (x[1] - x0[1]).powi(2) + (x[2] - x0[2]).powi(2)).sqrt();
        assert!(moved < 0.01 * d, "particle {id} jumped by {moved}");
    }
}

/// Bad input is refused with the key named; an unstable dt is refused; a PPE that cannot
/// converge in the allowed iterations is a reported failure, not a silent result.
#[test]
fn invalid_input_and_failures_are_reported() {
    let mut s = common::dam_break(0.02, IsphParams::default());
    s.particle_diameter_m = -1.0;
    let e = Fluid::new(s).unwrap_err().to_string();
    assert!(e.contains("particle_diameter_m"), "{e}");

    let mut s = common::dam_break(0.02, IsphParams::default());
    s.water[0].max_m[2] = 0.6;
    let e = Fluid::new(s).unwrap_err().to_string();
    assert!(e.contains("water[0]"), "{e}");

    let mut s = common::dam_break(0.02, IsphParams::default());
    s.dt_s = 0.05;
    let e = Fluid::new(s).unwrap_err();
    assert!(
        matches!(
            e,
            FluidError::UnstableTimeStep {
                limit: "gravity",
                ..
            }
        ),
        "{e}"
    );

    let params = IsphParams {
        ppe_max_iterations: 1,
        ppe_tolerance: 1e-12,
        ..Default::default()
    };
    let mut f = Fluid::new(common::dam_break(0.02, params)).unwrap();
    let e = f.step(5e-4).unwrap_err();
    assert!(
        matches!(e, FluidError::PpeNotConverged { step: 1, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("did not converge"));
}

/// Sample points clearly outside the fluid (at least r_e beyond the particles' bounding box)
/// are answered without a neighbour search: exactly v = 0, λ = 0, no neighbours, and counted
/// in the next step's `n_samples_skipped`; a point 1.5 d above a top-layer particle (inside r_e of
/// it, so the search runs) still sees the water below: the block's uniform velocity
/// (0.3, 0, 0) m/s to 1e-12 (Shepard interpolation of a uniform field) and 0 < λ < 0.2.
#[test]
fn points_beyond_the_fluid_box_skip_the_search() {
    let d = 0.01;
    let mut water = block([0.0; 3], [0.2, 0.2, 0.1]);
    water.initial_velocity_m_s = [0.3, 0.0, 0.0];
    let mut f = Fluid::new(scene(d, [0.2, 0.2, 0.2], water, IsphParams::default())).unwrap();
    let re = f.influence_radius_m();
    let z_top = 0.1 - 0.5 * d;
    let pts = [
        [0.105, 0.105, z_top + 1.5 * d],
        [0.1, 0.1, z_top + re + 1e-9],
        [0.1, 0.1, 0.19],
        [-re - 0.5 * d, 0.1, 0.05],
    ];
    let mut out = [PointSample {
        velocity_m_s: [9.0; 3],
        lambda_min: 9.0,
        n_neighbours: 9,
        induced_velocity_m_s: [9.0; 3],
    }; 4];
    f.sample(&pts, &mut out);
    let inside = out[0];
    assert!(inside.n_neighbours > 0);
    assert!(
        inside.lambda_min > 0.0 && inside.lambda_min < 0.2,
        "{inside:?}"
    );
    for (c, e) in inside.velocity_m_s.iter().zip([0.3, 0.0, 0.0]) {
        assert!((c - e).abs() < 1e-12, "{inside:?}");
    }
    for o in &out[1..] {
        assert_eq!(*o, PointSample::default());
    }
    let st = f.step(5e-4).unwrap();
    assert_eq!(st.n_samples_skipped, 3);
    let st = f.step(5e-4).unwrap();
    assert_eq!(st.n_samples_skipped, 0);
}
