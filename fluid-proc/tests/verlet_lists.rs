//! Verlet neighbour lists (`neighbour_skin_over_d`): reusing the pairs while particles move
//! less than half the skin gives the results of a search every step.

mod common;

use fluid_proc::{Fluid, IsphParams};

/// Runs the d = 20 mm dam break for `steps` and returns positions and pressures by id and how
/// many steps searched the pairs.
fn run(skin: f64, steps: usize) -> (Vec<(u64, [f64; 3], f64)>, usize) {
    let params = IsphParams {
        neighbour_skin_over_d: skin,
        // The tolerances below are set for this residual (not the default's).
        ppe_tolerance: 1e-6,
        ..IsphParams::default()
    };
    let mut f = Fluid::new(common::dam_break(0.02, params)).unwrap();
    let mut searches = 0;
    for s in 0..steps {
        let st = f.step(5e-4).unwrap_or_else(|e| panic!("step {s}: {e}"));
        searches += st.neighbour_search as usize;
    }
    let v = f.particles();
    let mut out: Vec<_> = (0..v.id.len())
        .map(|i| (v.id[i], v.positions_m[i], v.pressure_pa[i]))
        .collect();
    out.sort_by_key(|p| p.0);
    (out, searches)
}

/// 100 steps (t = 0.05 s, the column's collapse under way, max speed about 1 m/s): with a
/// 0.3 d skin the lists are searched only a fraction of the steps, and positions and
/// pressures equal the every-step search's to round-off amplified by the PPE: the sums run
/// in another order (the particles are not re-sorted between builds, and the multigrid's
/// cells are larger), and the CG stops at a relative residual of 1e-6, so the pressures of the
/// two runs may differ by up to about 1e-5 of the largest pressure (the preconditioner test in
/// dam_break_short.rs); positions must agree to 1e-6 d and pressures to 1e-5 of the largest
/// pressure. Measured: 7 searches in 100 steps, |Δx| ≤ 3.4e-10 m, |Δp| ≤ 1.2e-3 Pa of 1473 Pa.
#[test]
fn verlet_skin_reproduces_every_step_search_d20mm() {
    let steps = 100;
    let (a, sa) = run(0.0, steps);
    let (b, sb) = run(0.3, steps);
    assert_eq!(sa, steps);
    let pmax = a.iter().map(|p| p.2.abs()).fold(0.0, f64::max);
    let (mut dx, mut dp): (f64, f64) = (0.0, 0.0);
    for (pa, pb) in a.iter().zip(&b) {
        assert_eq!(pa.0, pb.0);
        for k in 0..3 {
            dx = dx.max((pa.1[k] - pb.1[k]).abs());
        }
        dp = dp.max((pa.2 - pb.2).abs());
    }
    println!(
        "skin 0.3 d: {sb} searches in {steps} steps; max |dx| = {dx:.3e} m, max |dp| = {dp:.3e} Pa (p_max {pmax:.1})"
    );
    assert!(sb > 1 && sb < steps / 2, "{sb} searches");
    assert!(dx < 1e-6 * 0.02, "position difference {dx}");
    assert!(dp < 1e-5 * pmax, "pressure difference {dp}");
}
