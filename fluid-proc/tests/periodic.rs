//! Periodic sides (docs/isph.md, "Periodic sides"), coarse (d = 10 mm): a hydrostatic layer
//! periodic in x and y, and a uniform stream through a box periodic in x. The CI tests run 0.5 s;
//! the 5 s runs of the issue are ignored (`cargo test --release -p fluid-proc --test periodic
//! -- --ignored --nocapture`).

mod common;

use common::{G, block, scene};
use fluid_proc::{Fluid, IsphParams};

/// A layer of depth H = 0.1 m over a floor, 0.12 × 0.12 m in plan, periodic in x and y (no
/// side walls at all), at rest. Returns the rms and max pressure error against ρ g (z_s − z)
/// over the particles below the surface layer, as fractions of ρ g H (z_s: the surface layer,
/// where the free-surface condition p = 0 sits, d/2 below the physical surface as in the
/// closed tank of `hydrostatic.rs`), and max |v|.
fn periodic_layer(seconds: f64) -> (f64, f64, f64) {
    let d = 0.01;
    let h = 0.1;
    let mut setup = scene(
        d,
        [0.12, 0.12, 0.2],
        block([0.0; 3], [0.12, 0.12, h]),
        IsphParams::default(),
    );
    setup.tank.periodic = [true, true, false];
    let mut f = Fluid::new(setup).unwrap();
    let n = f.n_fluid_particles();
    let dt = 5e-4;
    let steps = (seconds / dt).round() as usize;
    for _ in 0..steps {
        f.step(dt).unwrap();
    }
    assert_eq!(f.n_fluid_particles(), n);
    let view = f.particles();
    let fs: Vec<f64> = view
        .positions_m
        .iter()
        .zip(view.free_surface)
        .filter(|(_, s)| **s)
        .map(|(x, _)| x[2])
        .collect();
    assert!(!fs.is_empty());
    let z_s = fs.iter().sum::<f64>() / fs.len() as f64;
    let rgh = 1000.0 * G * h;
    let (mut sq, mut max, mut count) = (0.0, 0.0f64, 0);
    for ((x, p), s) in view
        .positions_m
        .iter()
        .zip(view.pressure_pa)
        .zip(view.free_surface)
    {
        assert!(
            (0.0..0.12).contains(&x[0]) && (0.0..0.12).contains(&x[1]),
            "{x:?}"
        );
        if *s {
            continue;
        }
        let e = (p - 1000.0 * G * (z_s - x[2])) / rgh;
        sq += e * e;
        max = max.max(e.abs());
        count += 1;
    }
    let rms = (sq / count as f64).sqrt();
    let vmax = view
        .velocities_m_s
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .fold(0.0, f64::max);
    println!(
        "periodic layer after {seconds} s: pressure error rms {:.4} %, max {:.4} % of rho g H; \
         z_s = {z_s:.5} m; max |v| = {vmax:.3e} m/s",
        100.0 * rms,
        100.0 * max
    );
    (rms, max, vmax)
}

/// The layer after 0.5 s (1 s in debug took 15 min on the shared 2 cores; 5 s is the ignored test below): rms pressure error below 1 % of ρ g H, at rest.
#[test]
fn periodic_hydrostatic_layer_half_second() {
    let (rms, _, vmax) = periodic_layer(0.5);
    assert!(rms < 0.01, "rms {rms}");
    assert!(vmax < 1e-2 * (G * 0.1f64).sqrt(), "max |v| {vmax}");
}

/// The 5 s.
#[test]
#[ignore = "5 s of simulated time (cargo test --release -p fluid-proc --test periodic -- --ignored)"]
fn periodic_hydrostatic_layer_five_seconds() {
    let (rms, _, vmax) = periodic_layer(5.0);
    assert!(rms < 0.01, "rms {rms}");
    assert!(vmax < 1e-2 * (G * 0.1f64).sqrt(), "max |v| {vmax}");
}

/// A uniform stream U = 0.5 m/s in x through a 0.12 × 0.06 × 0.2 m box periodic in x, free-slip
/// floor and side walls (the default slip ratio 1), water 0.1 m deep. Returns the largest
/// relative deviation of the mean x velocity from U over the run and the largest mean |v_z|.
fn periodic_stream(seconds: f64) -> (f64, f64) {
    let d = 0.01;
    let u = 0.5;
    let mut water = block([0.0; 3], [0.12, 0.06, 0.1]);
    water.initial_velocity_m_s = [u, 0.0, 0.0];
    let mut setup = scene(d, [0.12, 0.06, 0.2], water, IsphParams::default());
    setup.tank.periodic = [true, false, false];
    let mut f = Fluid::new(setup).unwrap();
    let n = f.n_fluid_particles();
    let dt = 5e-4;
    let steps = (seconds / dt).round() as usize;
    let (mut worst, mut worst_vz) = (0.0f64, 0.0f64);
    for s in 0..steps {
        f.step(dt).unwrap();
        if s % 20 == 19 {
            let view = f.particles();
            let m = n as f64;
            let vx = view.velocities_m_s.iter().map(|v| v[0]).sum::<f64>() / m;
            let vz = view.velocities_m_s.iter().map(|v| v[2]).sum::<f64>() / m;
            worst = worst.max((vx - u).abs() / u);
            worst_vz = worst_vz.max(vz.abs());
        }
    }
    assert_eq!(f.n_fluid_particles(), n);
    let view = f.particles();
    assert!(view.positions_m.iter().all(|x| (0.0..0.12).contains(&x[0])));
    println!(
        "periodic stream after {seconds} s: mean v_x within {:.4} % of U, mean |v_z| ≤ {worst_vz:.3e} m/s",
        100.0 * worst
    );
    (worst, worst_vz)
}

/// The stream for 0.5 s (2 periods): the mean velocity stays within 1 % of U.
#[test]
fn periodic_uniform_stream_half_second() {
    let (dev, _) = periodic_stream(0.5);
    assert!(dev < 0.01, "mean velocity deviation {dev}");
}

/// The 5 s (21 periods).
#[test]
#[ignore = "5 s of simulated time (cargo test --release -p fluid-proc --test periodic -- --ignored)"]
fn periodic_uniform_stream_five_seconds() {
    let (dev, _) = periodic_stream(5.0);
    assert!(dev < 0.01, "mean velocity deviation {dev}");
}
