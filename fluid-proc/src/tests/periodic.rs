//! Periodic sides on a perfect lattice (docs/isph.md, "Periodic sides"): the pairs across the
//! seam and the kernel sums there.

use super::fixture::{find, water_in_tank};
use super::*;
use crate::setup::BoxFaces;

/// A unit lattice filling [0, 12)² × [0, 12) in a tank periodic in x and y, open in z (no
/// walls at all), no gravity.
fn periodic_block(params: IsphParams) -> Fluid {
    let mut setup = FluidSetup {
        gravity_m_s2: [0.0; 3],
        params,
        ..water_in_tank(1.0, 1e-3, [12.0, 12.0, 17.0], [12.0, 12.0, 12.0])
    };
    setup.tank.min_m = [0.0, 0.0, -5.0];
    setup.tank.faces = BoxFaces {
        x_min: false,
        x_max: false,
        y_min: false,
        y_max: false,
        z_min: false,
        z_max: false,
    };
    setup.tank.periodic = [true, true, false];
    let mut f = Fluid::new(setup).unwrap();
    f.update_diagnostics();
    f
}

/// The particle at x = 0.5 sees the one at x = 11.5 (same y, z) across the seam, as a
/// translation image at x_i − x_j' = (1, 0, 0); with and without a Verlet skin.
#[test]
fn a_pair_across_the_seam_is_found_with_its_shifted_displacement() {
    for skin in [0.0, 0.3] {
        let f = periodic_block(IsphParams {
            neighbour_skin_over_d: skin,
            ..Default::default()
        });
        let i = find(&f, [0.5, 6.5, 6.5]);
        let j = find(&f, [11.5, 6.5, 6.5]);
        let row = f.nb.row(i);
        let k = f.nb.col[row.clone()]
            .iter()
            .position(|&c| c as usize == j)
            .expect("the pair across the seam is in the row");
        let imgs: Vec<_> = f.nb.img[f.nb.img_row(i)]
            .iter()
            .filter(|e| e.slot as usize == row.start + k)
            .collect();
        assert_eq!(imgs.len(), 1, "one translation image");
        assert_eq!(imgs[0].mask, 0);
        assert_eq!(imgs[0].gshift, 0.0);
        let r = imgs[0].rel;
        assert!(
            (r[0] - 1.0).abs() < 1e-12 && r[1].abs() < 1e-12 && r[2].abs() < 1e-12,
            "{r:?}"
        );
        // The corner: (0.5, 0.5) sees (11.5, 11.5) at (1, 1, 0).
        let c = find(&f, [0.5, 0.5, 6.5]);
        let o = find(&f, [11.5, 11.5, 6.5]);
        let row = f.nb.row(c);
        let k = f.nb.col[row.clone()]
            .iter()
            .position(|&q| q as usize == o)
            .unwrap();
        let e = f.nb.img[f.nb.img_row(c)]
            .iter()
            .find(|e| e.slot as usize == row.start + k)
            .unwrap();
        assert!((e.rel[0] - 1.0).abs() < 1e-12 && (e.rel[1] - 1.0).abs() < 1e-12);
    }
}

/// Every particle of a column through the seam (x = 0.5, and the corner x = y = 0.5) has the
/// kernel sum (ρ̂), neighbour count and moment matrix of the particle in the middle of the
/// block at its height: 1e-12 relative.
#[test]
fn kernel_sums_at_the_seam_equal_those_in_the_middle() {
    let f = periodic_block(IsphParams::default());
    for z in [6.5, 11.5] {
        let mid = find(&f, [6.5, 6.5, z]);
        let count = |i: usize| f.nb.row(i).len() + f.nb.img_row(i).len();
        for at in [
            [0.5, 6.5, z],
            [11.5, 6.5, z],
            [0.5, 0.5, z],
            [11.5, 11.5, z],
            [6.5, 0.5, z],
        ] {
            let i = find(&f, at);
            let (a, b) = (f.parts.rho_hat[i], f.parts.rho_hat[mid]);
            assert!(
                (a - b).abs() <= 1e-12 * b,
                "rho_hat at {at:?}: {a} against {b}"
            );
            // Neighbours within r_e: the direct ones plus the translation images equal the
            // middle particle's direct ones (which has no images).
            let direct_near = |i: usize| {
                f.nb.col[f.nb.row(i)]
                    .iter()
                    .filter(|&&j| {
                        crate::linalg3::norm2(crate::linalg3::sub(
                            f.parts.x[i],
                            f.parts.x[j as usize],
                        )) < f.re * f.re
                    })
                    .count()
            };
            assert_eq!(
                direct_near(i) + f.nb.img_row(i).len(),
                count(mid),
                "neighbours at {at:?}"
            );
            for e in 0..6 {
                let (a, b) = (f.ws.moment[i][e], f.ws.moment[mid][e]);
                assert!(
                    (a - b).abs() <= 1e-12,
                    "moment {e} at {at:?}: {a} against {b}"
                );
            }
            assert!((f.parts.lambda[i] - f.parts.lambda[mid]).abs() <= 1e-12);
        }
    }
}
