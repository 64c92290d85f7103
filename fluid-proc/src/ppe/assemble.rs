//! Assembly of K p = r, K = −A, for paper eq. (5) discretised with the Laplacian of eq. (9)
//! (fluid-isph.md §2.5):
//!
//! ```text
//! a_ij = 2 V F_ij  (+ 2 V F(|x_i − x_j'|) per admitted wall image of j)
//! K_ii = Σ_{j≠i} a_ij,   K_ij = −a_ij for unknown j (Dirichlet j: p_j = 0)
//! b_i  = (ρ0/Δt) ⟨∇·v*⟩_i + α_d (ρ0 − ρ̂_i)/Δt²  (images: v*' = R(v* − Δt g) + Δt g, R mirror)
//! r_i  = −b_i + Σ_images a_ij' ρ0 g·(x_j' − x_j)     (hydrostatic image pressure, §4.3)
//! ```
//!
//! The matrix lives on the full neighbour pattern (self included, so the diagonal is a regular
//! CSR entry): Dirichlet rows are identity rows with r_i = 0, and entries of unknown rows in
//! Dirichlet columns are zero, so K stays symmetric (V constant) and positive definite when
//! every blob has a Dirichlet particle (guard: [`super::guard`]). ρ̂ is normalised so the
//! initial lattice gives ρ0 exactly: this is the ρ0_ref of fluid-isph.md §2.3.

use rayon::prelude::*;

use crate::linalg3::norm2;
use crate::neighbours::lists::NeighbourLists;
use crate::operators::lanes::{self, LANES};
use crate::operators::{OpContext, divergence_term};
use crate::particles::{ParticleKind, Particles};
use crate::simd;

/// Storage type of the matrix values: f32 halves the memory traffic of the bandwidth-bound
/// matrix–vector product (values 4 B + column 4 B per entry instead of 12 B); the relative
/// rounding of 6e-8 per entry is far below the discretisation error, and the CG vectors stay f64.
pub(crate) type MatVal = f32;

/// Matrix values (aligned with `NeighbourLists::col`), right-hand side and diagonal.
#[derive(Debug, Default)]
pub(crate) struct PpeSystem {
    pub val: Vec<MatVal>,
    pub rhs: Vec<f64>,
    pub diag: Vec<f64>,
}

/// Inputs of one assembly.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AssemblyInput {
    pub dt: f64,
    /// α_d for this dt.
    pub alpha: f64,
    /// Δt g, m/s.
    pub gdt: [f64; 3],
    /// λ_min at or below which the density-relaxation term is left out.
    pub relax_min_lambda: f64,
}

impl PpeSystem {
    /// Assembles for the current neighbour lists, v*, ρ̂ and Dirichlet set.
    pub fn assemble(
        &mut self,
        ctx: &OpContext<'_>,
        inp: &AssemblyInput,
        nb: &NeighbourLists,
        parts: &Particles,
        vstar: &[[f64; 3]],
        dirichlet: &[bool],
    ) {
        let n = parts.len();
        self.val.resize(nb.col.len(), 0.0);
        self.rhs.resize(n, 0.0);
        self.diag.resize(n, 0.0);
        let k = ctx.kernel;
        let vol = ctx.volume;
        let rho0 = ctx.rho0;
        let walls = ctx.walls;
        // Rows are processed in parallel; each row writes only its own slice of `val`.
        let rows = RowSplit::new(&nb.row_ptr, &mut self.val);
        self.rhs
            .par_iter_mut()
            .zip(self.diag.par_iter_mut())
            .enumerate()
            .for_each(|(i, (ri, di))| {
                simd::run(
                    #[inline(always)]
                    || {
                        let range = nb.row(i);
                        // SAFETY: row ranges of distinct i are disjoint.
                        let val = unsafe { rows.row(range.start, range.len()) };
                        let cols = &nb.col[range.clone()];
                        let self_local = nb.self_slot[i] as usize - range.start;
                        if dirichlet[i] {
                            val.fill(0.0);
                            val[self_local] = 1.0;
                            *ri = 0.0;
                            *di = 1.0;
                            return;
                        }
                        let xi = parts.x[i];
                        let vi = vstar[i];
                        let mut div = 0.0;
                        let (mut val_rest, mut cols_rest) = (&mut val[..], cols);
                        if k.is_wendland() {
                            // LANES pairs at a time (docs/isph-performance.md §8.6); the self pair
                            // needs no test: its rel is 0, so its coefficient and divergence terms
                            // are 0.
                            let mut div4 = [0.0; LANES];
                            let tail = lanes::batched_len(cols.len());
                            let (head, rest) = val_rest.split_at_mut(tail);
                            for (vc, chunk) in head
                                .chunks_exact_mut(LANES)
                                .zip(cols[..tail].chunks_exact(LANES))
                            {
                                let p = lanes::gather::<true>(chunk, &parts.x, xi, vstar, vi);
                                let (_, g) = k.wendland_lanes(&p.r2);
                                for l in 0..LANES {
                                    let lf = k.laplacian_factor_from(g[l], p.r2[l]);
                                    vc[l] = (2.0 * vol * lf) as MatVal;
                                    div4[l] += vol
                                        * g[l]
                                        * (p.dv[0][l] * p.rel[0][l]
                                            + p.dv[1][l] * p.rel[1][l]
                                            + p.dv[2][l] * p.rel[2][l]);
                                }
                            }
                            div = lanes::total(&div4);
                            (val_rest, cols_rest) = (rest, &cols[tail..]);
                        }
                        for (c, &j) in val_rest.iter_mut().zip(cols_rest) {
                            let j = j as usize;
                            if j == i {
                                *c = 0.0;
                                continue;
                            }
                            let xj = parts.x[j];
                            let rel = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                            let (gf, lf) = k.grad_and_laplacian_factors(norm2(rel));
                            *c = (2.0 * vol * lf) as MatVal;
                            div += divergence_term(vol, gf, vi, vstar[j], rel);
                        }
                        let mut image_source = 0.0;
                        let near = &parts.near[i];
                        for e in &nb.img[nb.img_row(i)] {
                            let slot = e.slot as usize - range.start;
                            let j = cols[slot] as usize;
                            let (gf, lf) = k.grad_and_laplacian_factors(norm2(e.rel));
                            let c = 2.0 * vol * lf;
                            if j != i {
                                val[slot] = (val[slot] as f64 + c) as MatVal;
                            }
                            image_source += c * rho0 * e.gshift;
                            // The image fluid is the hydrostatic continuation of the real one (its
                            // pressure is p_j + ρ0 g·(x_j' − x_j)), so it falls with gravity like
                            // the real fluid: only the flow part v* − Δt g is mirrored. Mirroring
                            // all of v* would impose the wall's gravity load twice (once through
                            // the velocity jump, once through the image pressure). The map is the
                            // mirror (normal reversed) whatever the slip ratio: the divergence is
                            // about impermeability only (fluid-isph.md §4.3 item 5; the slip ratio
                            // is a viscous-term matter, item 6).
                            let vf = [
                                vstar[j][0] - inp.gdt[0],
                                vstar[j][1] - inp.gdt[1],
                                vstar[j][2] - inp.gdt[2],
                            ];
                            let m = walls.mirror_velocity(near, e.mask, vf);
                            let vj = [m[0] + inp.gdt[0], m[1] + inp.gdt[1], m[2] + inp.gdt[2]];
                            div += divergence_term(vol, gf, vi, vj, e.rel);
                        }
                        let mut kii = 0.0f64;
                        for (c, &j) in val.iter_mut().zip(cols) {
                            let j = j as usize;
                            kii += *c as f64;
                            *c = if dirichlet[j] { 0.0 } else { -*c };
                        }
                        val[self_local] = kii as MatVal;
                        // The density-invariance term needs a complete kernel support: where λ_i is
                        // at or below `relax_min_lambda` the summation density is truncated (thin
                        // sheets, the front), and the term would read that as expansion. Solid
                        // (resolved-body) particles never move, so their summation density measures
                        // the body's shape (a deficit next to every dry face), not a compression:
                        // they get no relaxation term.
                        let relax = if parts.lambda[i] > inp.relax_min_lambda
                            && parts.kind[i] == ParticleKind::Fluid
                        {
                            inp.alpha * (rho0 - parts.rho_hat[i]) / (inp.dt * inp.dt)
                        } else {
                            0.0
                        };
                        let b = rho0 / inp.dt * div + relax;
                        *ri = -b + image_source;
                        *di = kii;
                    },
                )
            });
    }
}

/// Hands out disjoint row slices of one value array to parallel tasks.
pub(crate) struct RowSplit<T> {
    ptr: *mut T,
    len: usize,
}
unsafe impl<T: Send> Send for RowSplit<T> {}
unsafe impl<T: Send> Sync for RowSplit<T> {}
impl<T> RowSplit<T> {
    pub fn new(_row_ptr: &[u32], data: &mut [T]) -> Self {
        RowSplit {
            ptr: data.as_mut_ptr(),
            len: data.len(),
        }
    }
    /// # Safety
    /// No two live slices may overlap.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn row(&self, start: usize, len: usize) -> &mut [T] {
        assert!(start + len <= self.len);
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), len) }
    }
}
