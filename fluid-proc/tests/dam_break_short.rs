//! Short coarse dam break (the paper's Martin & Moyce column at d = 20 mm, 2000 particles,
//! 0.15 s): the solver stays stable, conserves the fluid, and front and residual column follow
//! the experiment loosely. The full validation is `tests/martin_moyce.rs` (ignored, long).

mod common;

use common::{front_error, height_error, run_dam_break};
use fluid_proc::{Fluid, IsphParams, MultigridCycle, PreconditionerKind};

/// Front within 3 % of Martin & Moyce over 0.8 ≤ T ≤ 1.5 at the best lead ΔT ≤ 0.3, and column
/// height within 0.05 of their table 6 (read to two digits; 0.05 is 2 cm). The lead bound and
/// the 3 % are those of the validation criterion (`tests/martin_moyce.rs`, docs/isph.md §9: the
/// experiment's slow start from its finite gate opening gives a converged lead of about 0.28),
/// applied to a coarser run and the early part of the surge so that it runs in CI. The best
/// lead here is 0.111, inside 0.2 as well, so the bound 0.3 does not loosen this check; the 3 %
/// against the measured 1.43 % fails a front about 1.5 % of Z further off. Measured: 1.43 % at
/// lead 0.111 and 0.015 (docs/isph.md §7).
#[test]
fn martin_moyce_coarse_d20mm_short() {
    // T = 1.5 is t = 0.15 s.
    let (front, height) = run_dam_break(0.02, 0.15, IsphParams::default());
    let (emax, _, lead) = front_error(&front, (0.8, 1.5), 0.3);
    let herr = height_error(&height);
    println!(
        "d = 20 mm: front error {:.2} % at lead {lead:.3}, height error {herr:.3}",
        100.0 * emax
    );
    assert!(emax <= 0.03, "front error {emax} at lead {lead}");
    assert!(herr < 0.05, "height error {herr}");
    // The front only advances.
    for w in front.windows(2) {
        assert!(w[1].1 >= w[0].1 - 0.05, "front went back: {w:?}");
    }
}

/// The three preconditioners solve the same PPE: after one dam-break step the pressures agree
/// to 1e-4 of the largest pressure (the CG tolerance is 1e-6 relative residual; the condition
/// number of K amplifies it to about 1e-5 in the solution).
#[test]
fn preconditioners_give_the_same_pressure() {
    let mut results = Vec::new();
    for (pre, cycle) in [
        (PreconditionerKind::Jacobi, MultigridCycle::Additive),
        (PreconditionerKind::Multigrid, MultigridCycle::Additive),
        (
            PreconditionerKind::Multigrid,
            MultigridCycle::Multiplicative,
        ),
    ] {
        let params = IsphParams {
            preconditioner: pre,
            multigrid_cycle: cycle,
            // The bound below is set for this residual (not the default's).
            ppe_tolerance: 1e-6,
            ..Default::default()
        };
        let mut f = Fluid::new(common::dam_break(0.02, params)).unwrap();
        let st = f.step(5e-4).unwrap();
        let v = f.particles();
        let mut p: Vec<(u64, f64)> =
            v.id.iter()
                .copied()
                .zip(v.pressure_pa.iter().copied())
                .collect();
        p.sort_by_key(|x| x.0);
        results.push((st.ppe_iterations, p));
    }
    let pmax = results[0].1.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
    assert!(pmax > 1000.0);
    for (it, r) in &results[1..] {
        for (a, b) in results[0].1.iter().zip(r) {
            assert!((a.1 - b.1).abs() < 1e-4 * pmax, "{} vs {}", a.1, b.1);
        }
        // Multigrid needs fewer iterations than Jacobi (at 2000 particles the gap is small;
        // at 128 000 it is 25 against 136, docs/isph.md).
        assert!(*it < results[0].0, "{it} vs {}", results[0].0);
    }
}
