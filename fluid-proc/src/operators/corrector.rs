//! Pressure gradient (paper eq. (8), or its renormalised form, fluid-isph.md §2.2), corrector
//! (paper eq. (4)) and the resolved-body force estimators (fluid-isph.md §6.3).

use rayon::prelude::*;

use super::OpContext;
use super::lanes;
use crate::linalg3::{Sym3, inverse, mul, norm2};
use crate::neighbours::lists::NeighbourLists;
use crate::particles::{ParticleKind, Particles};
use crate::simd;

/// ⟨∇p⟩_i = Σ_j V (p_j − p_i) ∇W_ij + Σ_images V (p_j' − p_i) ∇W(x_i − x_j'), with the
/// hydrostatic image pressure p_j' = p_j + ρ0 g·(x_j' − x_j) (fluid-isph.md §4.3 items 3–4).
/// With `corrected`, multiplied by m_i⁻¹ where λ_i > `lambda_min_for_correction`.
#[inline(always)]
pub(crate) fn pressure_gradient(
    i: usize,
    ctx: &OpContext<'_>,
    nb: &NeighbourLists,
    parts: &Particles,
    correction: Option<&Sym3>,
    min_reference: bool,
) -> [f64; 3] {
    field_gradient(
        i,
        ctx,
        nb,
        parts,
        &parts.p,
        ctx.rho0,
        correction,
        min_reference,
    )
}

/// The gradient of [`pressure_gradient`] for any pressure-like field `p` (aligned with the
/// particles): images carry p_j + `image_density` g·(x_j' − x_j), so `image_density` = ρ0 is the
/// pressure's hydrostatic continuation and 0 a field that the walls mirror evenly (the
/// reaction-induced pressure of [`crate::self_induced`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn field_gradient(
    i: usize,
    ctx: &OpContext<'_>,
    nb: &NeighbourLists,
    parts: &Particles,
    p: &[f64],
    image_density: f64,
    correction: Option<&Sym3>,
    min_reference: bool,
) -> [f64; 3] {
    let k = ctx.kernel;
    let vol = ctx.volume;
    let xi = parts.x[i];
    let mut pi = p[i];
    if min_reference {
        let re2 = k.support() * k.support();
        for &j in &nb.col[nb.row(i)] {
            // Neighbours within r_e only (the lists hold exactly those, also with a Verlet
            // skin, whose candidates are filtered to r_e every step; kept as a guard).
            let xj = parts.x[j as usize];
            if norm2([xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]]) < re2 {
                pi = pi.min(p[j as usize]);
            }
        }
        for e in &nb.img[nb.img_row(i)] {
            let j = nb.col[e.slot as usize] as usize;
            pi = pi.min(p[j] + image_density * e.gshift);
        }
    }
    let mut g = [0.0; 3];
    let mut cols = &nb.col[nb.row(i)];
    if k.is_wendland() {
        // LANES pairs at a time (docs/isph-performance.md §8.6).
        (g, cols) = lanes::wendland_gradient_sum(k, cols, &parts.x, xi, |j| vol * (p[j] - pi));
    }
    for &j in cols {
        let j = j as usize;
        if j == i {
            continue;
        }
        let xj = parts.x[j];
        let rel = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
        let f = vol * (p[j] - pi) * k.grad_factor(norm2(rel).sqrt());
        g[0] += f * rel[0];
        g[1] += f * rel[1];
        g[2] += f * rel[2];
    }
    for e in &nb.img[nb.img_row(i)] {
        let j = nb.col[e.slot as usize] as usize;
        let pj = p[j] + image_density * e.gshift;
        let f = vol * (pj - pi) * k.grad_factor(norm2(e.rel).sqrt());
        g[0] += f * e.rel[0];
        g[1] += f * e.rel[1];
        g[2] += f * e.rel[2];
    }
    match correction.and_then(|m| inverse(m, 1e-6)) {
        Some(mi) => mul(&mi, g),
        None => g,
    }
}

/// Antisymmetric pair-form force on solid particle i from its fluid neighbours,
/// −Σ_{j∈fluid} V² (p_i + p_j) ∇W_ij (fluid-isph.md §6.3, F_pair).
fn pair_force(i: usize, ctx: &OpContext<'_>, nb: &NeighbourLists, parts: &Particles) -> [f64; 3] {
    let k = ctx.kernel;
    let v2 = ctx.volume * ctx.volume;
    let xi = parts.x[i];
    let pi = parts.p[i];
    let mut f = [0.0; 3];
    for &j in &nb.col[nb.row(i)] {
        let j = j as usize;
        if parts.kind[j] != ParticleKind::Fluid {
            continue;
        }
        let xj = parts.x[j];
        let rel = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
        let c = -v2 * (pi + parts.p[j]) * k.grad_factor(norm2(rel).sqrt());
        f[0] += c * rel[0];
        f[1] += c * rel[1];
        f[2] += c * rel[2];
    }
    f
}

/// Settings of the corrector.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CorrectorInput {
    pub dt: f64,
    pub corrected_gradient: bool,
    /// Below this λ_i the renormalisation is skipped (m near-singular; fluid-isph.md §2.2).
    pub lambda_splash: f64,
    /// Use p̂_i = min_j p_j as the reference pressure (MPS form, Koshizuka & Oka 1996).
    pub min_reference: bool,
}

/// v^{n+1} = v* − Δt ∇p/ρ0 for fluid particles (eq. (4)). For solid particles it writes the two
/// force estimators into `pms` (−V ⟨∇p⟩_i, consistent with the fluid update) and `pair`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn correct(
    ctx: &OpContext<'_>,
    inp: &CorrectorInput,
    nb: &NeighbourLists,
    parts: &mut Particles,
    moment: &[Sym3],
    vstar: &[[f64; 3]],
    pms: &mut [[f64; 3]],
    pair: &mut [[f64; 3]],
) {
    let mut v = std::mem::take(&mut parts.v);
    {
        let view: &Particles = parts;
        v.par_iter_mut()
            .zip(pms.par_iter_mut().zip(pair.par_iter_mut()))
            .enumerate()
            .for_each(|(i, (vi, (fp, fq)))| {
                let corr = (inp.corrected_gradient && view.lambda[i] > inp.lambda_splash)
                    .then_some(&moment[i]);
                let g = simd::run(
                    #[inline(always)]
                    || pressure_gradient(i, ctx, nb, view, corr, inp.min_reference),
                );
                match view.kind[i] {
                    ParticleKind::Fluid => {
                        let s = inp.dt / ctx.rho0;
                        *vi = [
                            vstar[i][0] - s * g[0],
                            vstar[i][1] - s * g[1],
                            vstar[i][2] - s * g[2],
                        ];
                        *fp = [0.0; 3];
                        *fq = [0.0; 3];
                    }
                    ParticleKind::Solid(_) => {
                        *vi = [0.0; 3];
                        *fp = [-ctx.volume * g[0], -ctx.volume * g[1], -ctx.volume * g[2]];
                        *fq = pair_force(i, ctx, nb, view);
                    }
                }
            });
    }
    parts.v = v;
}
