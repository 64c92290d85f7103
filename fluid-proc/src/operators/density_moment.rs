//! Summation density (paper eq. 7 with φ = ρ, fluid-isph.md §2.3) and the moment matrix
//! m_i = Σ_j V_j (x_j − x_i) ⊗ ∇W_ij (paper eq. 10) with its smallest eigenvalue λ_i, walls
//! included through their images (fluid-isph.md §3.5: without them wall particles would be
//! flagged free surface).

use rayon::prelude::*;

use super::OpContext;
use crate::linalg3::{Sym3, add_outer, min_eigenvalue, norm2};
use crate::neighbours::lists::NeighbourLists;
use crate::particles::Particles;

/// Σ_j V W_ij on a perfect cubic lattice of spacing d (self included): the reference
/// ρ0_ref/ρ0 of fluid-isph.md §2.3 (1.00081 for the cubic spline with h = 1.2 d).
pub(crate) fn lattice_shepard_sum(ctx: &OpContext<'_>, d: f64) -> f64 {
    let re = ctx.kernel.support();
    let m = (re / d).ceil() as i64 + 1;
    let mut s = 0.0;
    for i in -m..=m {
        for j in -m..=m {
            for k in -m..=m {
                let r = ((i * i + j * j + k * k) as f64).sqrt() * d;
                if r < re {
                    s += ctx.volume * ctx.kernel.w(r);
                }
            }
        }
    }
    s
}

/// Fills ρ̂ (normalised by the lattice sum so that an undisturbed lattice gives exactly ρ0),
/// the moment matrices and λ_min for every particle.
pub(crate) fn compute(
    ctx: &OpContext<'_>,
    nb: &NeighbourLists,
    parts: &mut Particles,
    moment: &mut [Sym3],
    lattice_sum: f64,
) {
    let x = &parts.x;
    let k = ctx.kernel;
    let v = ctx.volume;
    let scale = ctx.rho0 / lattice_sum;
    parts
        .rho_hat
        .par_iter_mut()
        .zip(parts.lambda.par_iter_mut())
        .zip(moment.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((rho, lam), m))| {
            let xi = x[i];
            let mut s = 0.0;
            let mut mm: Sym3 = [0.0; 6];
            for &j in &nb.col[nb.row(i)] {
                let xj = x[j as usize];
                let rel = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                let r = norm2(rel).sqrt();
                s += v * k.w(r);
                if r > 0.0 {
                    // (x_j − x_i) ⊗ ∇W_ij = −g(r) rel ⊗ rel.
                    add_outer(&mut mm, rel, -v * k.grad_factor(r));
                }
            }
            for e in &nb.img[nb.img_row(i)] {
                let r = norm2(e.rel).sqrt();
                s += v * k.w(r);
                if r > 0.0 {
                    add_outer(&mut mm, e.rel, -v * k.grad_factor(r));
                }
            }
            *rho = s * scale;
            *m = mm;
            *lam = min_eigenvalue(&mm);
        });
}
