//! The disordered start (`initial_jitter_over_d`, `initial_jitter_seed`): reproducible,
//! bounded by ±j d per axis, never closer than the wall safety distance to a wall; the
//! reference density stays the lattice's.

mod common;

use fluid_proc::{Fluid, FluidError, IsphParams};

fn positions(params: IsphParams) -> Vec<(u64, [f64; 3])> {
    let f = Fluid::new(common::dam_break(0.02, params)).unwrap();
    let v = f.particles();
    let mut out: Vec<_> =
        v.id.iter()
            .copied()
            .zip(v.positions_m.iter().copied())
            .collect();
    out.sort_by_key(|p| p.0);
    out
}

/// The dam-break column at d = 20 mm with j = 0.2: every particle within 0.2 d per axis of its
/// lattice site (exact bound of the uniform cube; the safety net only moves toward the
/// lattice), at least d/2 from the floor and the walls (the default safety distance),
/// identical for the same seed, different for another; the mean displacement per axis is
/// about j d/2 (uniform on ±j d: E|δ| = j d/2, within 10 % for 2000 × 3 samples).
#[test]
fn jittered_dam_break_column_is_reproducible_and_bounded() {
    let d = 0.02;
    let lattice = positions(IsphParams::default());
    let jit = |seed| IsphParams {
        initial_jitter_over_d: 0.2,
        initial_jitter_seed: seed,
        ..IsphParams::default()
    };
    let a = positions(jit(1));
    assert_eq!(a, positions(jit(1)));
    assert_ne!(a, positions(jit(2)));
    let mut sum = 0.0;
    let mut interior = 0;
    for ((ia, xa), (il, xl)) in a.iter().zip(&lattice) {
        assert_eq!(ia, il);
        for k in 0..3 {
            let dk = (xa[k] - xl[k]).abs();
            assert!(dk <= 0.2 * d + 1e-12, "{xa:?} from {xl:?}");
        }
        // Walls: x = 0, x = 0.8, y = 0, y = 0.2, floor z = 0 (default safety 0.5 d).
        let h = 0.5 * d - 1e-12;
        assert!(
            xa[0] >= h && xa[1] >= h && xa[1] <= 0.2 - h && xa[2] >= h,
            "{xa:?}"
        );
        // Mean displacement over the particles the safety net cannot touch.
        if (0..3).all(|k| xl[k] > d) && xl[1] < 0.2 - d {
            sum += (0..3).map(|k| (xa[k] - xl[k]).abs()).sum::<f64>() / 3.0;
            interior += 1;
        }
    }
    let mean = sum / interior as f64;
    assert!(
        (mean - 0.1 * d).abs() < 0.01 * d,
        "mean displacement {mean}"
    );
}

/// Out-of-range jitter is refused with the key named; j = 0 is the lattice exactly.
#[test]
fn jitter_range_is_checked_and_zero_is_the_lattice() {
    let bad = IsphParams {
        initial_jitter_over_d: 0.6,
        ..IsphParams::default()
    };
    match Fluid::new(common::dam_break(0.02, bad)) {
        Err(e @ FluidError::InvalidSetup { .. }) => {
            assert!(e.to_string().contains("initial_jitter_over_d"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    let zero = IsphParams {
        initial_jitter_over_d: 0.0,
        initial_jitter_seed: 99,
        ..IsphParams::default()
    };
    assert_eq!(positions(zero), positions(IsphParams::default()));
}
