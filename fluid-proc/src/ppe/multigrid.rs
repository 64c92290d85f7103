//! Aggregation multigrid preconditioner on the neighbour-search cell grid.
//!
//! Level-1 aggregates are the cells of the cell list (edge r_e, about (r_e/d)³ ≈ 14 particles);
//! each coarser level merges 2×2×2 cells. Interactions reach at most r_e, so every coarse
//! operator is a 27-point stencil on its grid and is stored as a dense stencil array.
//! Prolongation P is piecewise constant (plain aggregation), coarse operators are Galerkin
//! (Pᵀ K P: exact sums of the fine entries), smoothing is damped Jacobi, and the coarsest level
//! (≤ `COARSEST` cells) is solved by a dense Cholesky factorisation. Dirichlet (free-surface)
//! rows are left out of the aggregates (their P rows are zero).
//!
//! Two cycles are offered (both symmetric positive definite, as CG requires):
//! - multiplicative: fine pre-smoothing, coarse correction, fine post-smoothing (two fine
//!   matrix–vector products per application), coarse levels likewise;
//! - additive: z = ω D⁻¹ r + P M₁ Pᵀ r with M₁ the multiplicative cycle of the coarse levels:
//!   no fine product at all, at the price of more CG iterations.

use std::sync::Mutex;

use rayon::prelude::*;
use serde::Deserialize;

use super::solve::PpeOperator;

/// Largest coarsest level solved directly.
const COARSEST: usize = 256;
/// Below this many cells a coarse-level loop runs sequentially.
const PAR_MIN: usize = 4096;

/// Which multigrid cycle the preconditioner applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MultigridCycle {
    /// V-cycle with fine-level pre- and post-smoothing.
    Multiplicative,
    /// Fine Jacobi plus the coarse V-cycle, added (no fine matrix–vector product).
    #[default]
    Additive,
}

#[derive(Debug, Default)]
struct Level {
    dims: [usize; 3],
    /// 27-point stencil per cell; index s = (dx+1) + 3(dy+1) + 9(dz+1).
    a: Vec<[f64; 27]>,
    inv_diag: Vec<f64>,
}

#[derive(Debug, Default)]
struct Work {
    /// Per level (fine = 0): right-hand side, correction, scratch.
    r: Vec<Vec<f64>>,
    e: Vec<Vec<f64>>,
    t: Vec<Vec<f64>>,
}

/// Multigrid hierarchy, rebuilt every step from the assembled matrix.
#[derive(Debug, Default)]
pub(crate) struct Multigrid {
    /// Cell of each fine row, or u32::MAX for Dirichlet rows.
    agg: Vec<u32>,
    fine_inv_diag: Vec<f64>,
    levels: Vec<Level>,
    /// Cell-index difference + `lut_off` → stencil index (u8::MAX if not a neighbour).
    lut: Vec<u8>,
    lut_off: usize,
    lut_dims: [usize; 3],
    cell_start: Vec<u32>,
    /// Dense Cholesky factor (lower, row-major) of the coarsest level; empty if it failed.
    chol: Vec<f64>,
    dense: Vec<f64>,
    omega: f64,
    sweeps: usize,
    cycle: MultigridCycle,
    work: Mutex<Work>,
}

#[inline(always)]
fn stencil_index(d: [i64; 3]) -> usize {
    ((d[0] + 1) + 3 * (d[1] + 1) + 9 * (d[2] + 1)) as usize
}

#[inline(always)]
fn stencil_offset(s: usize) -> [i64; 3] {
    [
        (s % 3) as i64 - 1,
        ((s / 3) % 3) as i64 - 1,
        (s / 9) as i64 - 1,
    ]
}

#[inline(always)]
fn coords(c: usize, dims: [usize; 3]) -> [usize; 3] {
    [
        c % dims[0],
        (c / dims[0]) % dims[1],
        c / (dims[0] * dims[1]),
    ]
}

fn for_each_mut<T: Send>(v: &mut [T], f: impl Fn(usize, &mut T) + Sync) {
    if v.len() >= PAR_MIN {
        v.par_iter_mut().enumerate().for_each(|(i, x)| f(i, x));
    } else {
        v.iter_mut().enumerate().for_each(|(i, x)| f(i, x));
    }
}

impl Level {
    fn n(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// y = A x.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let dims = self.dims;
        for_each_mut(y, |c, yc| {
            let [cx, cy, cz] = coords(c, dims);
            let a = &self.a[c];
            let mut s = 0.0;
            for (k, &v) in a.iter().enumerate() {
                if v == 0.0 {
                    continue;
                }
                let d = stencil_offset(k);
                let (xx, yy, zz) = (cx as i64 + d[0], cy as i64 + d[1], cz as i64 + d[2]);
                if xx < 0
                    || yy < 0
                    || zz < 0
                    || xx >= dims[0] as i64
                    || yy >= dims[1] as i64
                    || zz >= dims[2] as i64
                {
                    continue;
                }
                s += v * x[xx as usize + dims[0] * (yy as usize + dims[1] * zz as usize)];
            }
            *yc = s;
        });
    }

    /// Galerkin coarsening by 2×2×2 merging into `out` (buffers reused).
    fn coarsen_into(&self, out: &mut Level) {
        let dims = self.dims;
        let pd = [
            dims[0].div_ceil(2),
            dims[1].div_ceil(2),
            dims[2].div_ceil(2),
        ];
        out.dims = pd;
        out.a.clear();
        out.a.resize(pd[0] * pd[1] * pd[2], [0.0; 27]);
        for_each_mut(&mut out.a, |p, ap| {
            let [px, py, pz] = coords(p, pd);
            for cz in 2 * pz..(2 * pz + 2).min(dims[2]) {
                for cy in 2 * py..(2 * py + 2).min(dims[1]) {
                    for cx in 2 * px..(2 * px + 2).min(dims[0]) {
                        let ac = &self.a[cx + dims[0] * (cy + dims[1] * cz)];
                        for (s, &v) in ac.iter().enumerate() {
                            if v == 0.0 {
                                continue;
                            }
                            let d = stencil_offset(s);
                            let q = [
                                (cx as i64 + d[0]).div_euclid(2) - px as i64,
                                (cy as i64 + d[1]).div_euclid(2) - py as i64,
                                (cz as i64 + d[2]).div_euclid(2) - pz as i64,
                            ];
                            ap[stencil_index(q)] += v;
                        }
                    }
                }
            }
        });
        out.finish();
    }

    /// Identity rows for empty aggregates and the inverse diagonal.
    fn finish(&mut self) {
        let centre = stencil_index([0, 0, 0]);
        for_each_mut(&mut self.a, |_, row| {
            if row[centre] <= 0.0 {
                *row = [0.0; 27];
                row[centre] = 1.0;
            }
        });
        self.inv_diag.resize(self.a.len(), 0.0);
        let a = &self.a;
        for_each_mut(&mut self.inv_diag, |c, d| *d = 1.0 / a[c][centre]);
    }

    /// `sweeps` damped-Jacobi sweeps on e (from its current value).
    fn smooth(&self, r: &[f64], e: &mut [f64], t: &mut [f64], omega: f64, sweeps: usize) {
        for _ in 0..sweeps {
            self.apply(e, t);
            let inv = &self.inv_diag;
            let t: &[f64] = t;
            for_each_mut(e, |c, ec| *ec += omega * inv[c] * (r[c] - t[c]));
        }
    }
}

impl Multigrid {
    /// Rebuilds the hierarchy for the fine operator `op`.
    ///
    /// `cell_of[i]` is the cell of particle i on a grid of `dims` cells and `cell_start` the
    /// cell-list offsets (particles sorted by cell); `dirichlet[i]` marks identity rows.
    #[allow(clippy::too_many_arguments)]
    pub fn setup(
        &mut self,
        op: &PpeOperator<'_>,
        diag: &[f64],
        cell_of: &[u32],
        cell_start: &[u32],
        dims: [usize; 3],
        dirichlet: &[bool],
        omega: f64,
        sweeps: usize,
        cycle: MultigridCycle,
    ) {
        self.omega = omega;
        self.sweeps = sweeps;
        self.cycle = cycle;
        let n = diag.len();
        self.agg.resize(n, 0);
        self.agg
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, a)| *a = if dirichlet[i] { u32::MAX } else { cell_of[i] });
        self.fine_inv_diag.resize(n, 0.0);
        self.fine_inv_diag
            .par_iter_mut()
            .zip(diag.par_iter())
            .for_each(|(o, d)| *o = 1.0 / d);
        if self.lut_dims != dims || self.lut.is_empty() {
            let off = 1 + dims[0] + dims[0] * dims[1];
            self.lut = vec![u8::MAX; 2 * off + 1];
            for s in 0..27 {
                let d = stencil_offset(s);
                let diff = d[0] + dims[0] as i64 * (d[1] + dims[1] as i64 * d[2]);
                self.lut[(diff + off as i64) as usize] = s as u8;
            }
            self.lut_off = off;
            self.lut_dims = dims;
        }
        self.cell_start.clear();
        self.cell_start.extend_from_slice(cell_start);
        if self.levels.is_empty() {
            self.levels.push(Level::default());
        }
        // Level 1: sum fine entries by (cell, neighbour cell); one task per cell.
        let (sym, val) = op.mat.parts();
        let row_ptr = sym.row_ptr();
        let col = sym.col_idx();
        let nc = dims[0] * dims[1] * dims[2];
        {
            let agg = &self.agg;
            let lut = &self.lut;
            let off = self.lut_off as i64;
            let start = &self.cell_start;
            let l1 = &mut self.levels[0];
            l1.dims = dims;
            l1.a.clear();
            l1.a.resize(nc, [0.0; 27]);
            l1.a.par_iter_mut().enumerate().for_each(|(c, ac)| {
                for i in start[c] as usize..start[c + 1] as usize {
                    if agg[i] == u32::MAX {
                        continue;
                    }
                    for k in row_ptr[i] as usize..row_ptr[i + 1] as usize {
                        let aj = agg[col[k] as usize];
                        if aj == u32::MAX {
                            continue;
                        }
                        let s = lut[(aj as i64 - c as i64 + off) as usize];
                        ac[s as usize] += val[k] as f64;
                    }
                }
            });
            l1.finish();
        }
        let mut nl = 1;
        while self.levels[nl - 1].n() > COARSEST {
            if self.levels.len() == nl {
                self.levels.push(Level::default());
            }
            let (lo, hi) = self.levels.split_at_mut(nl);
            lo[nl - 1].coarsen_into(&mut hi[0]);
            nl += 1;
            if self.levels[nl - 1].n() == self.levels[nl - 2].n() {
                break;
            }
        }
        self.levels.truncate(nl);
        self.factor_coarsest();
        let mut w = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let nlv = self.levels.len() + 1;
        w.r.resize_with(nlv, Vec::new);
        w.e.resize_with(nlv, Vec::new);
        w.t.resize_with(nlv, Vec::new);
        for l in 0..nlv {
            let m = if l == 0 { n } else { self.levels[l - 1].n() };
            w.r[l].resize(m, 0.0);
            w.e[l].resize(m, 0.0);
            w.t[l].resize(m, 0.0);
        }
    }

    fn factor_coarsest(&mut self) {
        let l = self.levels.last().expect("at least one level");
        let m = l.n();
        self.dense.clear();
        self.dense.resize(m * m, 0.0);
        let a = &mut self.dense;
        for c in 0..m {
            let [cx, cy, cz] = coords(c, l.dims);
            for (s, &v) in l.a[c].iter().enumerate() {
                if v == 0.0 {
                    continue;
                }
                let d = stencil_offset(s);
                let q = [cx as i64 + d[0], cy as i64 + d[1], cz as i64 + d[2]];
                if q.iter().zip(l.dims).any(|(&x, n)| x < 0 || x >= n as i64) {
                    continue;
                }
                let dq = q[0] as usize + l.dims[0] * (q[1] as usize + l.dims[1] * q[2] as usize);
                a[c * m + dq] += v;
            }
        }
        // In-place Cholesky A = L Lᵀ (lower triangle, row-major).
        for j in 0..m {
            let mut s = a[j * m + j];
            for k in 0..j {
                s -= a[j * m + k] * a[j * m + k];
            }
            if s.is_nan() || s <= 0.0 {
                self.chol.clear();
                return;
            }
            let ljj = s.sqrt();
            a[j * m + j] = ljj;
            for i in j + 1..m {
                let mut t = a[i * m + j];
                for k in 0..j {
                    t -= a[i * m + k] * a[j * m + k];
                }
                a[i * m + j] = t / ljj;
            }
        }
        std::mem::swap(&mut self.chol, &mut self.dense);
    }

    fn coarsest_solve(&self, r: &[f64], e: &mut [f64], t: &mut [f64]) {
        let l = self.levels.last().expect("at least one level");
        let m = l.n();
        if self.chol.is_empty() {
            // Fallback: damped-Jacobi sweeps from zero (a symmetric polynomial in D⁻¹A).
            e.fill(0.0);
            l.smooth(r, e, t, self.omega, 20);
            return;
        }
        let a = &self.chol;
        for i in 0..m {
            let mut s = r[i];
            for k in 0..i {
                s -= a[i * m + k] * e[k];
            }
            e[i] = s / a[i * m + i];
        }
        for i in (0..m).rev() {
            let mut s = e[i];
            for k in i + 1..m {
                s -= a[k * m + i] * e[k];
            }
            e[i] = s / a[i * m + i];
        }
    }

    /// Sums the fine vector `v` (Dirichlet rows excluded) into cells: `out[c]`.
    fn restrict_fine(&self, v: impl Fn(usize) -> f64 + Sync, out: &mut [f64]) {
        let start = &self.cell_start;
        let agg = &self.agg;
        out.par_iter_mut().enumerate().for_each(|(c, o)| {
            let (a, b) = (start[c] as usize, start[c + 1] as usize);
            *o = (a..b).filter(|&i| agg[i] != u32::MAX).map(&v).sum();
        });
    }

    /// z = M r.
    pub fn vcycle(&self, op: &PpeOperator<'_>, r: &[f64], z: &mut [f64]) {
        let mut guard = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let w = &mut *guard;
        let omega = self.omega;
        let inv = &self.fine_inv_diag;
        z.par_iter_mut()
            .zip(r.par_iter().zip(inv.par_iter()))
            .for_each(|(z, (r, d))| *z = omega * d * r);
        let (r0, rest) = w.r.split_at_mut(1);
        match self.cycle {
            MultigridCycle::Additive => {
                self.restrict_fine(|i| r[i], &mut rest[0]);
            }
            MultigridCycle::Multiplicative => {
                let t0 = &mut w.t[0];
                for _ in 1..self.sweeps {
                    op.apply_slices(t0, z);
                    z.par_iter_mut()
                        .zip(r.par_iter().zip(t0.par_iter().zip(inv.par_iter())))
                        .for_each(|(z, (r, (t, d)))| *z += omega * d * (r - t));
                }
                op.apply_slices(t0, z);
                let t0: &[f64] = t0;
                self.restrict_fine(|i| r[i] - t0[i], &mut rest[0]);
            }
        }
        let _ = r0;
        self.cycle_level(0, w);
        let e1 = &w.e[1];
        let agg = &self.agg;
        z.par_iter_mut().zip(agg.par_iter()).for_each(|(z, &a)| {
            if a != u32::MAX {
                *z += e1[a as usize];
            }
        });
        if self.cycle == MultigridCycle::Multiplicative {
            let t0 = &mut w.t[0];
            for _ in 0..self.sweeps {
                op.apply_slices(t0, z);
                z.par_iter_mut()
                    .zip(r.par_iter().zip(t0.par_iter().zip(inv.par_iter())))
                    .for_each(|(z, (r, (t, d)))| *z += omega * d * (r - t));
            }
        }
    }

    /// Approximately solves A_li e = r on `levels[li]` (work index li + 1), multiplicative.
    fn cycle_level(&self, li: usize, w: &mut Work) {
        let s = li + 1;
        let lvl = &self.levels[li];
        let n = lvl.n();
        if li + 1 == self.levels.len() {
            let (r, e, t) = (&w.r[s], &mut w.e[s], &mut w.t[s]);
            self.coarsest_solve(&r[..n], &mut e[..n], &mut t[..n]);
            return;
        }
        let omega = self.omega;
        {
            let (r, e, t) = (&w.r[s][..n], &mut w.e[s][..n], &mut w.t[s][..n]);
            let inv = &lvl.inv_diag;
            for_each_mut(e, |c, ec| *ec = omega * inv[c] * r[c]);
            lvl.smooth(r, e, t, omega, self.sweeps - 1);
            lvl.apply(e, t);
        }
        let pd = self.levels[li + 1].dims;
        let dims = lvl.dims;
        {
            let (lo, hi) = w.r.split_at_mut(s + 1);
            let (rs, rp) = (&lo[s], &mut hi[0]);
            let t = &w.t[s];
            for_each_mut(&mut rp[..pd[0] * pd[1] * pd[2]], |p, o| {
                let [px, py, pz] = coords(p, pd);
                let mut acc = 0.0;
                for cz in 2 * pz..(2 * pz + 2).min(dims[2]) {
                    for cy in 2 * py..(2 * py + 2).min(dims[1]) {
                        for cx in 2 * px..(2 * px + 2).min(dims[0]) {
                            let c = cx + dims[0] * (cy + dims[1] * cz);
                            acc += rs[c] - t[c];
                        }
                    }
                }
                *o = acc;
            });
        }
        self.cycle_level(li + 1, w);
        {
            let (lo, hi) = w.e.split_at_mut(s + 1);
            let (e, ep) = (&mut lo[s][..n], &hi[0]);
            for_each_mut(e, |c, ec| {
                let [cx, cy, cz] = coords(c, dims);
                *ec += ep[cx / 2 + pd[0] * (cy / 2 + pd[1] * (cz / 2))];
            });
            let (r, t) = (&w.r[s][..n], &mut w.t[s][..n]);
            lvl.smooth(r, e, t, omega, self.sweeps);
        }
    }
}
