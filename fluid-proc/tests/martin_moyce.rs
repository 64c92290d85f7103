//! Martin & Moyce (1952) n² = 2 dam-break validation (the paper's column in its tank).
//! Long: ignored by default. Run with
//! `cargo test --release -p fluid-proc --test martin_moyce -- --ignored --nocapture`
//! Results are recorded in docs/isph.md.

mod common;

use common::{front_error, height_error, run_dam_break_timed};
use fluid_proc::IsphParams;

fn report(d: f64) -> (f64, f64, f64, f64) {
    // To τ = t √(g/a) = 2.5 (t = 0.357 s), the end of Martin & Moyce's table 6; the front is
    // compared over table 2's 0.8 ≤ T ≤ 2.5.
    let (front, height, (n, steps, wall, it_mean, it_max, cfl)) =
        run_dam_break_timed(d, 0.357, IsphParams::default());
    println!(
        "d = {d} m: {n} particles, {steps} steps in {wall:.1} s ({:.3e} particle-steps/s), \
         PPE iterations mean {it_mean:.1} max {it_max}, max CFL {cfl:.2}",
        (n * steps) as f64 / wall
    );
    let (emax, emean, lead) = front_error(&front, (0.8, 2.5), 0.2);
    let herr = height_error(&height);
    println!(
        "d = {d} m: front max error {:.2} % (mean {:.2} %) at lead ΔT = {lead:.3}; residual height max |Δη| = {herr:.3}",
        100.0 * emax,
        100.0 * emean
    );
    for (t, z) in front
        .iter()
        .filter(|(t, _)| (0.8..=2.5).contains(t))
        .step_by(4)
    {
        println!("  T = {t:.3}  Z = {z:.3}");
    }
    for (tau, eta) in height.iter().step_by(8) {
        println!("  tau = {tau:.3}  eta = {eta:.3}");
    }
    (emax, emean, lead, herr)
}

/// Brief: front within ±5 % of Z for 0.8 ≤ T ≤ 2.5 allowing a lead ΔT ≤ 0.2, at d = 10 mm.
#[test]
#[ignore]
fn martin_moyce_n2_front_d10mm() {
    let (emax, _, _, herr) = report(0.01);
    assert!(emax < 0.05, "front error {emax}");
    // Residual height: Martin & Moyce's table is read to two digits; 0.05 in η is 2 cm.
    assert!(herr < 0.05, "height error {herr}");
}

/// Same at d = 5 mm (128 000 particles; about 10 minutes on 2 cores).
#[test]
#[ignore]
fn martin_moyce_n2_front_d5mm() {
    let (emax, _, _, herr) = report(0.005);
    assert!(emax < 0.05, "front error {emax}");
    assert!(herr < 0.05, "height error {herr}");
}
