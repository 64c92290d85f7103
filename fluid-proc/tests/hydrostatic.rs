//! Hydrostatic tank (fluid-isph.md §8.1, the brief's acceptance numbers), coarse: 2000
//! particles, 1 s of simulated time.

mod common;

use common::{G, block, scene};
use fluid_proc::{Fluid, IsphParams, ParticleKind};

/// Water at rest, 0.2 × 0.1 m in plan, H = 0.1 m at d = 10 mm, in a 0.2 × 0.1 × 0.15 m tank.
/// After 1 s: (a) below two influence radii from the surface the pressure deviates from
/// ρ g (z_top − z) by less than 2 % of ρ g H (z_top: the top particle layer, where the
/// free-surface Dirichlet condition p = 0 sits; fluid-isph.md §2.5 explains the d/2 offset to
/// the physical surface); (b) no wall-adjacent particle is flagged free surface, the whole top
/// layer is; (c) volume drift < 0.1 %; (d) max |v| < 1e-3 √(gH). All four are the brief's
/// tolerances.
#[test]
fn hydrostatic_tank_at_rest_after_one_second() {
    let d = 0.01;
    let h = 0.1;
    let setup = scene(
        d,
        [0.2, 0.1, 0.15],
        block([0.0; 3], [0.2, 0.1, h]),
        IsphParams::default(),
    );
    let mut f = Fluid::new(setup).unwrap();
    let v0 = f.initial_volume_m3();
    let dt = 5e-4;
    let mut last = None;
    for _ in 0..2000 {
        last = Some(f.step(dt).unwrap());
    }
    let st = last.unwrap();
    assert!((f.time_s() - 1.0).abs() < 1e-9);
    let re = f.influence_radius_m();
    let view = f.particles();
    let z_top = view
        .positions_m
        .iter()
        .map(|x| x[2])
        .fold(f64::NEG_INFINITY, f64::max);
    let rgh = 1000.0 * G * h;
    let mut max_err: f64 = 0.0;
    for (x, p) in view.positions_m.iter().zip(view.pressure_pa) {
        if z_top - x[2] > 2.0 * re {
            max_err = max_err.max((p - 1000.0 * G * (z_top - x[2])).abs());
        }
    }
    println!(
        "pressure error {max_err:.3e} Pa ({:.4} % of rho g H)",
        100.0 * max_err / rgh
    );
    assert!(max_err < 0.02 * rgh, "pressure error {max_err} Pa");
    for (i, x) in view.positions_m.iter().enumerate() {
        let top_layer = z_top - x[2] < 0.5 * d;
        assert_eq!(
            view.free_surface[i], top_layer,
            "free-surface flag of the particle at {x:?}"
        );
    }
    let drift = (f.volume_m3() - v0).abs() / v0;
    println!("volume drift {drift:.3e}");
    assert!(drift < 1e-3, "volume drift {drift}");
    let vmax = view
        .velocities_m_s
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .fold(0.0, f64::max);
    println!(
        "max |v| = {vmax:.3e} m/s (limit {:.3e})",
        1e-3 * (G * h).sqrt()
    );
    assert!(vmax < 1e-3 * (G * h).sqrt(), "max |v| = {vmax}");
    assert_eq!(st.max_speed_m_s, vmax);
    assert!(view.kind.iter().all(|k| *k == ParticleKind::Fluid));
    // Probe: the Shepard pressure at mid-depth matches hydrostatics (same 2 % band).
    let p_mid = f.pressure_at([0.1, 0.05, 0.05]);
    assert!(
        (p_mid - 1000.0 * G * (z_top - 0.05)).abs() < 0.02 * rgh,
        "{p_mid}"
    );
}

/// Jittered start (stability suite: particles displaced by up to 0.2 d per axis,
/// `initial_jitter_over_d = 0.2`), the same tank, 0.5 s. What is checked is stability, not
/// rest: no NaN, no particle lost (`step` errors otherwise), every particle inside the tank,
/// the pressure below 2 r_e from the surface within 25 % of ρ g H of ρ g (z_s − z) (z_s the
/// mean height of the free-surface particles: the jittered surface has no single top layer),
/// and max |v| below √(gH) (the long-wave speed: a tank at rest whose particles move faster is
/// breaking up). Measured (docs/isph.md §2.6): the tank does NOT return to rest; the disorder
/// persists (ISPH without particle shifting has no mechanism that restores order) and drives a
/// noisy motion with max |v| 0.2–0.6 m/s over 1 s, mostly at the side walls, and a pressure
/// error of 14 % of ρ g H at 0.5 s. With a 0.05 d jitter max |v| stays near 1e-2 m/s.
#[test]
fn hydrostatic_tank_jittered_start_stays_bounded() {
    let d = 0.01;
    let h = 0.1;
    let params = IsphParams {
        initial_jitter_over_d: 0.2,
        ..IsphParams::default()
    };
    let setup = scene(d, [0.2, 0.1, 0.15], block([0.0; 3], [0.2, 0.1, h]), params);
    let mut f = Fluid::new(setup).unwrap();
    let n = f.particles().id.len();
    let dt = 5e-4;
    let mut vmax_run: f64 = 0.0;
    for s in 0..1000 {
        let st = f.step(dt).unwrap_or_else(|e| panic!("step {s}: {e}"));
        vmax_run = vmax_run.max(st.max_speed_m_s);
    }
    let re = f.influence_radius_m();
    let view = f.particles();
    assert_eq!(view.id.len(), n);
    let (zs, ns) = view
        .positions_m
        .iter()
        .zip(view.free_surface)
        .filter(|(_, fs)| **fs)
        .fold((0.0, 0usize), |(s, k), (x, _)| (s + x[2], k + 1));
    let z_s = zs / ns as f64;
    let rgh = 1000.0 * G * h;
    let mut max_err: f64 = 0.0;
    for (x, p) in view.positions_m.iter().zip(view.pressure_pa) {
        assert!(x.iter().all(|c| c.is_finite()) && p.is_finite());
        assert!(
            (0..3).all(|k| x[k] > 0.0 && x[k] < [0.2, 0.1, 0.15][k]),
            "{x:?}"
        );
        if z_s - x[2] > 2.0 * re {
            max_err = max_err.max((p - 1000.0 * G * (z_s - x[2])).abs());
        }
    }
    println!(
        "jittered tank at 0.5 s: pressure error {:.2} % of rho g H, max |v| over the run {vmax_run:.3e} m/s, surface at {z_s:.4} m ({ns} particles)",
        100.0 * max_err / rgh
    );
    assert!(max_err < 0.25 * rgh, "pressure error {max_err} Pa");
    assert!(vmax_run < (G * h).sqrt(), "max |v| = {vmax_run}");
}

/// The stability suite's `disordered_tank` row (cases/bench/stability.toml): the hydrostatic
/// tank of cases/hydrostatic_tank (0.4 × 0.2 × 0.3 m, water H = 0.2 m) at d = 20 mm, jittered
/// by 0.2 d (seed 2026), 5 s. Criterion of the suite: max |v| ≤ √(gH) = 1.4 m/s (the long-wave
/// speed: the water is allowed to stay in motion, not to break up). With Marrone's stage 2
/// alone (`surface_below_flat_lambda = false`) a surface particle at the wall y = 0.2 m was
/// taken as interior at t = 2.26 s and ran away to 1.99 m/s (docs of
/// `marrone2010::flat_surface_lambda`); with the flat-surface bound the diagnosing build
/// measured 0.95 m/s, and the suite row 1.29 m/s with the build of 2026-12-13 (PPE tolerance
/// 1e-4; the run is chaotic, so builds differ). About 3 min on 2 cores:
/// `cargo test --release -p fluid-proc --test hydrostatic -- --ignored --nocapture`
#[test]
#[ignore]
fn stability_suite_disordered_tank_d20mm_5s_below_long_wave_speed() {
    let d = 0.02;
    let h = 0.2;
    let params = IsphParams {
        initial_jitter_over_d: 0.2,
        ..IsphParams::default()
    };
    let setup = scene(d, [0.4, 0.2, 0.3], block([0.0; 3], [0.4, 0.2, h]), params);
    let mut f = Fluid::new(setup).unwrap();
    let mut vmax_run: f64 = 0.0;
    for s in 0..10_000 {
        let st = f.step(5e-4).unwrap_or_else(|e| panic!("step {s}: {e}"));
        vmax_run = vmax_run.max(st.max_speed_m_s);
    }
    println!("disordered tank, 5 s: max |v| over the run {vmax_run:.4} m/s");
    assert!(vmax_run < (G * h).sqrt(), "max |v| = {vmax_run}");
}
