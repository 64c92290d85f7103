//! Aggregation multigrid preconditioner on the neighbour-search cell grid.
//!
//! Level-1 aggregates are the cells of the cell list (edge r_e, about (r_e/d)³ ≈ 14 particles);
//! each coarser level merges 2×2×2 cells. Interactions reach at most r_e, so every coarse
//! operator is a 27-point stencil on its grid. Prolongation P is piecewise constant (plain
//! aggregation), coarse operators are Galerkin (Pᵀ K P: exact sums of the fine entries),
//! smoothing is damped Jacobi, and the coarsest level (≤ `COARSEST` cells) is solved exactly
//! by an envelope Cholesky factorisation ([`super::envelope`]). Dirichlet (free-surface) rows
//! are left out of the aggregates (their P rows are zero).
//!
//! Only *active* cells are stored: those holding at least one unknown (level 1) or an active
//! child (coarser levels). The grid spans the tank and its splash room, of which the water
//! fills a small part (a dam break at d = 10 mm: about 1 100 of 22 000 cells), and every
//! inactive cell would be an identity row with zero right-hand side and zero correction, so
//! leaving them out changes no number and removes most of the coarse-level work. Each level
//! keeps, per active cell, its 27 stencil values and the compact indices of the neighbours
//! they couple to, the compact index of its parent, and its children (CSR).
//!
//! Two cycles are offered (both symmetric positive definite, as CG requires):
//! - multiplicative: fine pre-smoothing, coarse correction, fine post-smoothing (two fine
//!   matrix–vector products per application), coarse levels likewise;
//! - additive: z = ω D⁻¹ r + P M₁ Pᵀ r with M₁ the multiplicative cycle of the coarse levels:
//!   no fine product at all, at the price of more CG iterations.

use std::sync::Mutex;

use rayon::prelude::*;
use serde::Deserialize;

use super::envelope::EnvelopeCholesky;
use super::solve::{PpeOperator, map_rows_sum};

/// Largest coarsest level solved directly.
const COARSEST: usize = 256;
/// Below this many cells a coarse-level loop runs sequentially.
const PAR_MIN: usize = 4096;
/// "No cell" in the compact index arrays.
const NONE: u32 = u32::MAX;
/// The centre of the 27-point stencil.
const CENTRE: usize = 13;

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

/// One coarse level, active cells only (compact indices, ascending grid index).
#[derive(Debug, Default)]
struct Level {
    /// Grid of this level (cells).
    dims: [usize; 3],
    /// Grid index of each active cell.
    cells: Vec<u32>,
    /// 27-point stencil per active cell; index s = (dx+1) + 3(dy+1) + 9(dz+1).
    a: Vec<[f64; 27]>,
    /// Compact index of the neighbour each stencil entry couples to ([`NONE`]: no coupling).
    nbr: Vec<[u32; 27]>,
    inv_diag: Vec<f64>,
    /// Compact index of each cell's parent on the next coarser level.
    parent: Vec<u32>,
    /// Children on the next finer level (levels ≥ 2; CSR over this level's cells).
    child_start: Vec<u32>,
    children: Vec<u32>,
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
    /// Level-1 (compact) cell of each fine row, or [`NONE`] for Dirichlet rows.
    agg: Vec<u32>,
    fine_inv_diag: Vec<f64>,
    levels: Vec<Level>,
    /// Grid-index difference + `lut_off` → stencil index (u8::MAX if not a neighbour).
    lut: Vec<u8>,
    lut_off: usize,
    lut_dims: [usize; 3],
    cell_start: Vec<u32>,
    /// Grid index → compact index, scratch of the setup (sized to the finest grid).
    compact_of: Vec<u32>,
    /// Cholesky factor of the coarsest level (envelope storage).
    coarsest: EnvelopeCholesky,
    omega: f64,
    sweeps: usize,
    cycle: MultigridCycle,
    work: Mutex<Work>,
    /// Periodic sides (docs/isph.md, "Periodic sides"): the cells tile the periodic axes and a
    /// coupling across the seam joins the cells at the two ends, whose grid-index difference is
    /// not one of the 27 of the look-up table; the stencil index is then taken from the
    /// wrapped coordinate differences ([`wrapped`]). Set by the caller before `setup`.
    pub periodic: bool,
}

#[inline(always)]
fn stencil_index(d: [i64; 3]) -> usize {
    ((d[0] + 1) + 3 * (d[1] + 1) + 9 * (d[2] + 1)) as usize
}

/// A coordinate difference of two neighbouring cells on a grid of `n` cells along the axis,
/// brought into −1..=1 across a periodic seam (unchanged when it is already there: always
/// on a closed axis, so the stencils of a closed scene are those without periodic sides).
#[inline(always)]
fn wrapped(d: i64, n: usize) -> i64 {
    if d > 1 {
        d - n as i64
    } else if d < -1 {
        d + n as i64
    } else {
        d
    }
}

/// The stencil index of the coupling of cell `g` to cell `gj` on a grid of `dims`, across
/// the periodic seams too.
#[inline]
fn wrapped_stencil(g: usize, gj: usize, dims: [usize; 3]) -> usize {
    let (a, b) = (coords(g, dims), coords(gj, dims));
    stencil_index(std::array::from_fn(|k| {
        wrapped(b[k] as i64 - a[k] as i64, dims[k])
    }))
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
        self.cells.len()
    }

    /// y = A x.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        for_each_mut(y, |c, yc| {
            let mut s = 0.0;
            for (&v, &j) in self.a[c].iter().zip(&self.nbr[c]) {
                if j != NONE {
                    s += v * x[j as usize];
                }
            }
            *yc = s;
        });
    }

    /// Builds the next coarser level by 2×2×2 merging into `out` (buffers reused): its active
    /// cells, the parents of this level's cells, the children lists and the Galerkin sums.
    /// `map` is scratch of at least the coarse grid's size.
    fn coarsen_into(&mut self, out: &mut Level, map: &mut [u32]) {
        let dims = self.dims;
        let pd = [
            dims[0].div_ceil(2),
            dims[1].div_ceil(2),
            dims[2].div_ceil(2),
        ];
        let parent_grid = |g: u32| {
            let [x, y, z] = coords(g as usize, dims);
            x / 2 + pd[0] * (y / 2 + pd[1] * (z / 2))
        };
        out.dims = pd;
        let map = &mut map[..pd[0] * pd[1] * pd[2]];
        map.fill(NONE);
        for &g in &self.cells {
            map[parent_grid(g)] = 0;
        }
        out.cells.clear();
        for (pg, m) in map.iter_mut().enumerate() {
            if *m != NONE {
                *m = out.cells.len() as u32;
                out.cells.push(pg as u32);
            }
        }
        let np = out.cells.len();
        self.parent.clear();
        self.parent
            .extend(self.cells.iter().map(|&g| map[parent_grid(g)]));
        // Children CSR (counting sort; children stay in ascending grid order).
        out.child_start.clear();
        out.child_start.resize(np + 1, 0);
        for &p in &self.parent {
            out.child_start[p as usize + 1] += 1;
        }
        for p in 0..np {
            out.child_start[p + 1] += out.child_start[p];
        }
        out.children.clear();
        out.children.resize(self.n(), 0);
        // `map` is free again: it holds the fill positions.
        let fill = &mut map[..np];
        fill.copy_from_slice(&out.child_start[..np]);
        for (c, &p) in self.parent.iter().enumerate() {
            out.children[fill[p as usize] as usize] = c as u32;
            fill[p as usize] += 1;
        }
        out.a.clear();
        out.a.resize(np, [0.0; 27]);
        out.nbr.clear();
        out.nbr.resize(np, [NONE; 27]);
        let (a, nbr, parent) = (&self.a, &self.nbr, &self.parent);
        let (pcells, cs, ch) = (&out.cells, &out.child_start, &out.children);
        let work = |p: usize, (ap, np_): (&mut [f64; 27], &mut [u32; 27])| {
            let pc = coords(pcells[p] as usize, pd);
            for &c in &ch[cs[p] as usize..cs[p + 1] as usize] {
                let c = c as usize;
                for (&v, &j) in a[c].iter().zip(&nbr[c]) {
                    if j == NONE {
                        continue;
                    }
                    let q = parent[j as usize];
                    let qc = coords(pcells[q as usize] as usize, pd);
                    let s = stencil_index([
                        wrapped(qc[0] as i64 - pc[0] as i64, pd[0]),
                        wrapped(qc[1] as i64 - pc[1] as i64, pd[1]),
                        wrapped(qc[2] as i64 - pc[2] as i64, pd[2]),
                    ]);
                    ap[s] += v;
                    np_[s] = q;
                }
            }
        };
        if np >= PAR_MIN {
            out.a
                .par_iter_mut()
                .zip(out.nbr.par_iter_mut())
                .enumerate()
                .for_each(|(p, x)| work(p, x));
        } else {
            out.a
                .iter_mut()
                .zip(out.nbr.iter_mut())
                .enumerate()
                .for_each(|(p, x)| work(p, x));
        }
        out.finish();
    }

    /// Identity rows for cells without a positive diagonal, and the inverse diagonal.
    fn finish(&mut self) {
        for (c, (row, nb)) in self.a.iter_mut().zip(self.nbr.iter_mut()).enumerate() {
            if row[CENTRE] <= 0.0 || nb[CENTRE] == NONE {
                *row = [0.0; 27];
                *nb = [NONE; 27];
                row[CENTRE] = 1.0;
                nb[CENTRE] = c as u32;
            }
        }
        self.inv_diag.clear();
        self.inv_diag
            .extend(self.a.iter().map(|row| 1.0 / row[CENTRE]));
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
        let nc = dims[0] * dims[1] * dims[2];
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
        // Level 1: the cells holding an unknown, then the sums of the fine entries by
        // (cell, neighbour cell), one task per cell.
        self.compact_of.clear();
        self.compact_of.resize(nc, NONE);
        {
            let l1 = &mut self.levels[0];
            l1.dims = dims;
            l1.cells.clear();
            for g in 0..nc {
                let (a, b) = (cell_start[g] as usize, cell_start[g + 1] as usize);
                if (a..b).any(|i| !dirichlet[i]) {
                    self.compact_of[g] = l1.cells.len() as u32;
                    l1.cells.push(g as u32);
                }
            }
        }
        self.agg.resize(n, 0);
        {
            let compact_of = &self.compact_of;
            self.agg.par_iter_mut().enumerate().for_each(|(i, a)| {
                *a = if dirichlet[i] {
                    NONE
                } else {
                    compact_of[cell_of[i] as usize]
                }
            });
        }
        let (row_ptr, col, val) = op.parts();
        {
            let agg = &self.agg;
            let compact_of = &self.compact_of;
            let lut = &self.lut;
            let off = self.lut_off as i64;
            let start = &self.cell_start;
            let periodic = self.periodic;
            let l1 = &mut self.levels[0];
            let m = l1.n();
            l1.a.clear();
            l1.a.resize(m, [0.0; 27]);
            l1.nbr.clear();
            l1.nbr.resize(m, [NONE; 27]);
            let cells = &l1.cells;
            l1.a.par_iter_mut()
                .zip(l1.nbr.par_iter_mut())
                .enumerate()
                .for_each(|(c, (ac, nc_))| {
                    let g = cells[c] as usize;
                    for i in start[g] as usize..start[g + 1] as usize {
                        if agg[i] == NONE {
                            continue;
                        }
                        // A row is sorted by column and a cell is a contiguous index range,
                        // so the row's entries come in runs of one neighbour cell each: each
                        // run is summed in a register, in the order of the entries (bitwise
                        // the sum entry by entry into `ac[s]`, whose store-to-load chain
                        // through memory bounded the loop before).
                        let (mut k, b) = (row_ptr[i] as usize, row_ptr[i + 1] as usize);
                        while k < b {
                            let gj = cell_of[col[k] as usize] as usize;
                            let end = start[gj + 1];
                            let s = if periodic {
                                wrapped_stencil(g, gj, dims)
                            } else {
                                lut[(gj as i64 - g as i64 + off) as usize] as usize
                            };
                            let mut run = ac[s];
                            let mut kept = false;
                            while k < b && col[k] < end {
                                let keep = agg[col[k] as usize] != NONE;
                                run += if keep { val[k] as f64 } else { 0.0 };
                                kept |= keep;
                                k += 1;
                            }
                            ac[s] = run;
                            if kept {
                                nc_[s] = compact_of[gj];
                            }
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
            lo[nl - 1].coarsen_into(&mut hi[0], &mut self.compact_of);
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
        let entries = |c: usize| {
            l.a[c]
                .iter()
                .zip(&l.nbr[c])
                .filter(|(_, j)| **j != NONE)
                .map(|(&v, &j)| (j as usize, v))
        };
        self.coarsest.factor(l.n(), entries);
    }

    fn coarsest_solve(&self, r: &[f64], e: &mut [f64], t: &mut [f64]) {
        let l = self.levels.last().expect("at least one level");
        if !self.coarsest.is_factored() {
            // Fallback: damped-Jacobi sweeps from zero (a symmetric polynomial in D⁻¹A).
            e.fill(0.0);
            l.smooth(r, e, t, self.omega, 20);
            return;
        }
        self.coarsest.solve(r, e);
    }

    /// Sums the fine vector `v` (Dirichlet rows excluded) into the level-1 cells: `out[c]`.
    fn restrict_fine(&self, v: impl Fn(usize) -> f64 + Sync, out: &mut [f64]) {
        let start = &self.cell_start;
        let agg = &self.agg;
        let cells = &self.levels[0].cells;
        out.par_iter_mut().enumerate().for_each(|(c, o)| {
            let g = cells[c] as usize;
            let (a, b) = (start[g] as usize, start[g + 1] as usize);
            *o = (a..b).filter(|&i| agg[i] != NONE).map(&v).sum();
        });
    }

    /// z = M r; returns rᵀz, summed in the last pass over z per row chunk of
    /// [`super::solve::CHUNK`] rows (`partial`, one slot per chunk) and the chunks in order
    /// (deterministic).
    pub fn vcycle(
        &self,
        op: &PpeOperator<'_>,
        r: &[f64],
        z: &mut [f64],
        partial: &mut [f64],
    ) -> f64 {
        let mut guard = self.work.lock().unwrap_or_else(|e| e.into_inner());
        let w = &mut *guard;
        let omega = self.omega;
        let inv = &self.fine_inv_diag;
        let additive = self.cycle == MultigridCycle::Additive;
        let rest = &mut w.r[1..];
        match self.cycle {
            MultigridCycle::Additive => {
                // The fine Jacobi term ω D⁻¹ r does not feed the coarse correction here: it is
                // formed in the prolongation pass below (one pass over the rows fewer).
                self.restrict_fine(|i| r[i], &mut rest[0]);
            }
            MultigridCycle::Multiplicative => {
                z.par_iter_mut()
                    .zip(r.par_iter().zip(inv.par_iter()))
                    .for_each(|(z, (r, d))| *z = omega * d * r);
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
        self.cycle_level(0, w);
        let e1 = &w.e[1];
        let agg = &self.agg;
        // Prolongation (additive: z = ω D⁻¹ r + P e, the last pass, with rᵀz).
        let rz = map_rows_sum(z, partial, |i, zi| {
            if additive {
                *zi = omega * inv[i] * r[i];
            }
            let a = agg[i];
            if a != NONE {
                *zi += e1[a as usize];
            }
            r[i] * *zi
        });
        if additive {
            return rz;
        }
        let t0 = &mut w.t[0];
        let mut rz = rz;
        for _ in 0..self.sweeps {
            op.apply_slices(t0, z);
            let t0: &[f64] = t0;
            rz = map_rows_sum(z, partial, |i, zi| {
                *zi += omega * inv[i] * (r[i] - t0[i]);
                r[i] * *zi
            });
        }
        rz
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
        let coarse = &self.levels[li + 1];
        {
            let (lo, hi) = w.r.split_at_mut(s + 1);
            let (rs, rp) = (&lo[s], &mut hi[0]);
            let t = &w.t[s];
            let (cs, ch) = (&coarse.child_start, &coarse.children);
            for_each_mut(&mut rp[..coarse.n()], |p, o| {
                *o = ch[cs[p] as usize..cs[p + 1] as usize]
                    .iter()
                    .map(|&c| rs[c as usize] - t[c as usize])
                    .sum();
            });
        }
        self.cycle_level(li + 1, w);
        {
            let (lo, hi) = w.e.split_at_mut(s + 1);
            let (e, ep) = (&mut lo[s][..n], &hi[0]);
            let parent = &lvl.parent;
            for_each_mut(e, |c, ec| *ec += ep[parent[c] as usize]);
            let (r, t) = (&w.r[s][..n], &mut w.t[s][..n]);
            lvl.smooth(r, e, t, omega, self.sweeps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test system: CSR matrix, its diagonal, the particles' cells and Dirichlet rows.
    struct System {
        row_ptr: Vec<u32>,
        col: Vec<u32>,
        val: Vec<MatValT>,
        diag: Vec<f64>,
        cell_of: Vec<u32>,
        cell_start: Vec<u32>,
        dims: [usize; 3],
        dirichlet: Vec<bool>,
    }

    impl System {
        fn op(&self) -> PpeOperator<'_> {
            PpeOperator::new(&self.row_ptr, &self.col, &self.val)
        }

        fn multigrid(&self, sweeps: usize, cycle: MultigridCycle) -> Multigrid {
            let mut mg = Multigrid::default();
            mg.setup(
                &self.op(),
                &self.diag,
                &self.cell_of,
                &self.cell_start,
                self.dims,
                &self.dirichlet,
                0.6,
                sweeps,
                cycle,
            );
            mg
        }
    }

    /// A symmetric, diagonally dominant matrix on a 12³ cell grid of which only some cells
    /// hold particles (one or two each), the others empty as in a tank mostly above the
    /// water; particle 0 is a Dirichlet row.
    fn sparse_grid_system() -> System {
        let dims = [12, 12, 12];
        let nc = dims[0] * dims[1] * dims[2];
        let mut cell_of = Vec::new();
        let mut cell_start = vec![0u32; nc + 1];
        for g in 0..nc {
            let [x, y, z] = coords(g, dims);
            let count = if (x + 2 * y + 3 * z) % 3 == 0 {
                0
            } else {
                1 + g % 2
            };
            cell_of.extend(std::iter::repeat_n(g as u32, count));
            cell_start[g + 1] = cell_of.len() as u32;
        }
        let n = cell_of.len();
        let dirichlet: Vec<bool> = (0..n).map(|i| i == 0).collect();
        let near = |i: usize, j: usize| {
            let (a, b) = (
                coords(cell_of[i] as usize, dims),
                coords(cell_of[j] as usize, dims),
            );
            (0..3).all(|k| a[k].abs_diff(b[k]) <= 1)
        };
        let (mut row_ptr, mut col, mut val, mut diag) = (vec![0u32], vec![], vec![], vec![]);
        for i in 0..n {
            let (mut d, mut slot) = (0.5, 0);
            for j in 0..n {
                if !near(i, j) {
                    continue;
                }
                let v = if i == j || dirichlet[i] || dirichlet[j] {
                    0.0
                } else {
                    -(0.5 + 0.1 * ((i + j) % 5) as MatValT)
                };
                if i == j {
                    slot = col.len();
                }
                d -= v as f64;
                col.push(j as u32);
                val.push(v);
            }
            if dirichlet[i] {
                d = 1.0;
            }
            val[slot] = d as MatValT;
            diag.push(d);
            row_ptr.push(col.len() as u32);
        }
        System {
            row_ptr,
            col,
            val,
            diag,
            cell_of,
            cell_start,
            dims,
            dirichlet,
        }
    }

    type MatValT = super::super::assemble::MatVal;

    /// Dense form of a level's stencil rows.
    fn dense_level(l: &Level) -> Vec<Vec<f64>> {
        let m = l.n();
        let mut a = vec![vec![0.0; m]; m];
        for c in 0..m {
            for (&v, &j) in l.a[c].iter().zip(&l.nbr[c]) {
                if j != NONE {
                    a[c][j as usize] += v;
                }
            }
        }
        a
    }

    fn galerkin(a: &[Vec<f64>], agg: &[u32], m: usize) -> Vec<Vec<f64>> {
        let mut c = vec![vec![0.0; m]; m];
        for (i, row) in a.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if agg[i] != NONE && agg[j] != NONE {
                    c[agg[i] as usize][agg[j] as usize] += v;
                }
            }
        }
        c
    }

    fn assert_close(a: &[Vec<f64>], b: &[Vec<f64>], what: &str) {
        for (i, (ra, rb)) in a.iter().zip(b).enumerate() {
            for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
                // Sums of a few hundred f32-valued entries in another order: 1e-9 relative.
                assert!(
                    (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
                    "{what}: entry ({i}, {j}) = {x}, Galerkin product gives {y}"
                );
            }
        }
    }

    /// Every coarse operator is the Galerkin product Pᵀ A P of the level below (plain
    /// aggregation), also where a coarse cell has empty children: an empty cell must add
    /// nothing (an earlier version added its identity row to the parent's diagonal).
    #[test]
    fn coarse_operators_are_galerkin_products_with_empty_cells() {
        let sys = sparse_grid_system();
        let n = sys.diag.len();
        let mg = sys.multigrid(1, MultigridCycle::Additive);
        assert!(mg.levels.len() >= 2, "the test needs a coarse level");
        let mut fine = vec![vec![0.0; n]; n];
        for i in 0..n {
            for k in sys.row_ptr[i] as usize..sys.row_ptr[i + 1] as usize {
                fine[i][sys.col[k] as usize] += sys.val[k] as f64;
            }
        }
        let mut below = fine;
        let mut agg = mg.agg.clone();
        for (li, lvl) in mg.levels.iter().enumerate() {
            let expected = galerkin(&below, &agg, lvl.n());
            let got = dense_level(lvl);
            assert_close(&got, &expected, &format!("level {}", li + 1));
            agg = lvl.parent.clone();
            below = got;
        }
    }

    /// The preconditioner is symmetric (CG needs an SPD M): ⟨M x, y⟩ = ⟨x, M y⟩.
    #[test]
    fn vcycle_is_symmetric_for_both_cycles() {
        let sys = sparse_grid_system();
        let n = sys.diag.len();
        let op = sys.op();
        for cycle in [MultigridCycle::Additive, MultigridCycle::Multiplicative] {
            let mg = sys.multigrid(2, cycle);
            let x: Vec<f64> = (0..n).map(|i| ((i * 37 % 11) as f64 - 5.0) / 3.0).collect();
            let y: Vec<f64> = (0..n).map(|i| ((i * 17 % 13) as f64 - 6.0) / 5.0).collect();
            let (mut mx, mut my) = (vec![0.0; n], vec![0.0; n]);
            let mut partial = vec![0.0; n.div_ceil(crate::ppe::solve::CHUNK)];
            let xmx = mg.vcycle(&op, &x, &mut mx, &mut partial);
            mg.vcycle(&op, &y, &mut my, &mut partial);
            let a: f64 = mx.iter().zip(&y).map(|(p, q)| p * q).sum();
            let b: f64 = x.iter().zip(&my).map(|(p, q)| p * q).sum();
            // The returned rᵀz is xᵀ M x.
            let xmx_direct: f64 = mx.iter().zip(&x).map(|(p, q)| p * q).sum();
            assert!(
                (xmx - xmx_direct).abs() <= 1e-12 * xmx_direct.abs(),
                "{cycle:?}"
            );
            // Round-off of a few thousand products: 1e-10 relative.
            assert!(
                (a - b).abs() <= 1e-10 * a.abs().max(b.abs()),
                "{cycle:?}: <Mx, y> = {a}, <x, My> = {b}"
            );
        }
    }
}
