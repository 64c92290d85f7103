//! Gently sloshing tank (docs/isph.md §2.7; the lead's `briefs/slosh_case.toml`): a 0.4 × 0.2 ×
//! 0.3 m open tank with free-slip walls, water 0.18 m deep plus a 0.1 × 0.2 × 0.04 m hump at
//! x = 0 that collapses into a sloshing wave (max |v| ≈ 0.2–0.4 m/s), d = 20 mm (1900
//! particles), Δt = 5e-4 s, default parameters.
//!
//! Before the stage-2 scan left splash particles out (`IsphParams::scan_ignores_splash`), the
//! mechanical energy of the water grew from t ≈ 3.8 s: surface particles at the side wall
//! y = 0.19 m hidden by a droplet above them became PPE unknowns, got −1.7 to −10 kPa and were
//! thrown off the water (1–3 m/s) toward the corner x = 0, y = 0.2 m; E − E0 reached
//! +0.055 J at 4.0 s, +0.12 J at 4.25 s, +0.62 J at 4.5 s, and a particle left the domain at
//! t = 4.62 s.
//!
//! `cargo test --release -p fluid-proc --test slosh -- --ignored --nocapture` (240 s on 2
//! shared cores). Measured with the fix: largest E − E0 = +0.082 J (t = 5.83 s), max |v|
//! 0.81 m/s (per step).

use fluid_proc::*;
mod common;

/// Mechanical energy KE + PE (PE from z = 0) of the fluid particles, J.
fn energy(f: &Fluid, m: f64) -> f64 {
    let v = f.particles();
    (0..v.id.len())
        .filter(|&i| v.kind[i] == ParticleKind::Fluid)
        .map(|i| {
            let u = v.velocities_m_s[i];
            0.5 * m * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
                + m * common::G * v.positions_m[i][2]
        })
        .sum()
}

/// Energy bound: the potential energy the hump releases in spreading over the tank, 0.8 kg
/// lowered from a mean height of 0.20 m to 0.185 m (the level rises by 0.04 · 0.1/0.4 =
/// 0.01 m): ΔPE = 0.8 · 9.8 · 0.015 = 0.118 J. Physically E never exceeds E0; ISPH's
/// projection is not exactly energy-conserving (its renormalised gradient is not the adjoint
/// of its divergence), and with the fix E − E0 still creeps by about 0.01 J/s (+0.074 J at
/// 5.5 s, +0.11 J at 9.25 s, sampled every 0.25 s, docs/isph.md §2.7). The bound asks that
/// the spurious energy stay below the energy of the wave itself; the runaway crossed it at
/// 4.25 s.
const TOL_J: f64 = 0.8 * common::G * 0.015;

/// Speed bound: Ritter's dam-break front speed 2√(g h0) for the h0 = 0.04 m hump, 1.25 m/s,
/// the fastest a collapsing hump of that height drives shallow water. The wave runs at
/// at most 0.81 m/s with the fix (per step, 6 s); the runaway particles ran at 1.2–4 m/s.
fn vmax_bound_m_s() -> f64 {
    2.0 * (common::G * 0.04f64).sqrt()
}

#[test]
#[ignore = "about 4 min on 2 cores: cargo test --release -p fluid-proc --test slosh -- --ignored"]
fn sloshing_tank_d20mm_energy_bounded_no_particle_lost() {
    let d = 0.02;
    let mut setup = common::scene(
        d,
        [0.4, 0.2, 0.3],
        common::block([0.0; 3], [0.4, 0.2, 0.18]),
        IsphParams::default(),
    );
    setup
        .water
        .push(common::block([0.0, 0.0, 0.18], [0.1, 0.2, 0.22]));
    let mut f = Fluid::new(setup).expect("setup");
    let m = 1000.0 * d * d * d;
    let e0 = energy(&f, m);
    let (dt, t_end): (f64, f64) = (5e-4, 6.0);
    let mut worst = (f64::NEG_INFINITY, 0.0);
    let mut vmax = 0.0f64;
    for s in 0..(t_end / dt).round() as usize {
        let st = f
            .step(dt)
            .unwrap_or_else(|e| panic!("step {} (t = {:.4} s): {e}", s + 1, f.time_s()));
        vmax = vmax.max(st.max_speed_m_s);
        let de = energy(&f, m) - e0;
        if de > worst.0 {
            worst = (de, f.time_s());
        }
        if (s + 1) % 1000 == 0 {
            println!(
                "t = {:.2} s: E − E0 = {de:+.4} J, max |v| = {:.3} m/s",
                f.time_s(),
                st.max_speed_m_s
            );
        }
    }
    println!(
        "largest E − E0 = {:+.4} J at t = {:.3} s (bound {TOL_J:.4} J); max |v| over the run {vmax:.3} m/s",
        worst.0, worst.1
    );
    assert!(
        worst.0 < TOL_J,
        "energy grew by {:.4} J (t = {:.3} s)",
        worst.0,
        worst.1
    );
    assert!(vmax < vmax_bound_m_s(), "max |v| = {vmax:.3} m/s");
}
