//! Martin & Moyce (1952) n² = 2 dam-break validation (the paper's column in its tank).
//! Long: ignored by default. Run with
//! `cargo test --release -p fluid-proc --test martin_moyce -- --ignored --nocapture`
//! Results are recorded in docs/isph.md §9.
//!
//! Criterion (docs/isph.md §9): over table 2's 0.8 ≤ T ≤ 2.5 the simulated front Z may lead the
//! experiment by any ΔT in [0, [`MAX_LEAD`]] (the best one is taken and printed), and its largest
//! relative error is at most [`MAX_FRONT_ERROR`], at d = 10 mm and at d = 5 mm. The lead bound
//! is 0.3 because the simulated front converges to a lead of about 0.28 (0.234, 0.274, 0.282 at
//! d = 10, 5, 2.5 mm; docs/isph.md §9.1): the experiment's slow start, from its finite gate
//! opening, which a column released at rest does not have. With that lead the front converges
//! (2.3 %, 2.0 %, 1.75 %), so the error bound is 3 %.

mod common;

use common::{front_error, height_error, run_dam_break_timed};
use fluid_proc::IsphParams;

/// Largest lead ΔT of the simulated front over Martin & Moyce's (docs/isph.md §9.1).
const MAX_LEAD: f64 = 0.3;
/// Largest relative front error over 0.8 ≤ T ≤ 2.5 at the best lead in [0, `MAX_LEAD`].
const MAX_FRONT_ERROR: f64 = 0.03;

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
    let (emax, emean, lead) = front_error(&front, (0.8, 2.5), MAX_LEAD);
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

/// Front within 3 % of Z for 0.8 ≤ T ≤ 2.5 at the best lead ΔT ≤ 0.3 (module doc), at
/// d = 10 mm (16 000 particles; about a minute). Measured: 1.99 % at lead 0.237, height 0.027.
#[test]
#[ignore]
fn martin_moyce_n2_front_d10mm() {
    let (emax, _, lead, herr) = report(0.01);
    assert!(
        emax <= MAX_FRONT_ERROR,
        "front error {emax} at lead {lead} (best in [0, {MAX_LEAD}])"
    );
    // Residual height: Martin & Moyce's table is read to two digits; 0.05 in η is 2 cm.
    assert!(herr < 0.05, "height error {herr}");
}

/// Same at d = 5 mm (128 000 particles; 10–20 minutes on 2 cores). Measured: 1.99 % at lead
/// 0.274, height 0.016.
#[test]
#[ignore]
fn martin_moyce_n2_front_d5mm() {
    let (emax, _, lead, herr) = report(0.005);
    assert!(
        emax <= MAX_FRONT_ERROR,
        "front error {emax} at lead {lead} (best in [0, {MAX_LEAD}])"
    );
    assert!(herr < 0.05, "height error {herr}");
}
