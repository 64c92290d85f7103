//! Cell-list neighbour search: particles are sorted by cell (counting sort) so that each cell
//! is a contiguous index range, and CSR neighbour lists (self included) with their wall images
//! are built in parallel into per-block buffers that are reused from step to step.

pub(crate) mod grid;
pub(crate) mod lists;
pub(crate) mod periodic;
pub(crate) mod verlet;

use rayon::prelude::*;

use crate::particles::{Particles, ReorderScratch};
use grid::Grid;

/// Cell-sorted index: particles of cell c are `cell_start[c]..cell_start[c+1]`.
#[derive(Debug, Default)]
pub(crate) struct CellList {
    pub cell_start: Vec<u32>,
    cell_of: Vec<u32>,
    next: Vec<u32>,
    perm: Vec<u32>,
    scratch: ReorderScratch,
}

impl CellList {
    /// Sorts the particles by cell (reordering every array) and rebuilds `cell_start`.
    pub fn rebuild(&mut self, grid: &Grid, parts: &mut Particles) {
        if !self.sort_order(grid, &parts.x) {
            parts.permute(&self.perm, &mut self.scratch);
        }
        self.fill_cell_ids(grid);
    }

    /// Rebuilds `cell_start` and the cell ids for particles that are already in the cell order
    /// of positions `x` (those of their last sort, `crate::checkpoint`): the stable counting
    /// sort of [`CellList::rebuild`] is then the identity and this is its result. Returns false,
    /// leaving the cells invalid, if the particles are not in that order.
    pub fn rebuild_sorted(&mut self, grid: &Grid, x: &[[f64; 3]]) -> bool {
        let sorted = self.sort_order(grid, x);
        self.fill_cell_ids(grid);
        sorted
    }

    /// The counting sort by the cells of `x`: `cell_of`, `cell_start` and `perm` (new index k
    /// holds old particle `perm[k]`). Returns whether `perm` is the identity.
    fn sort_order(&mut self, grid: &Grid, x: &[[f64; 3]]) -> bool {
        let n = x.len();
        self.cell_of.resize(n, 0);
        self.cell_of
            .par_iter_mut()
            .zip(x.par_iter())
            .for_each(|(c, x)| *c = grid.cell_of(*x) as u32);
        let nc = grid.n_cells();
        self.cell_start.clear();
        self.cell_start.resize(nc + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..nc {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        // Stable counting sort: keeps the previous order inside a cell.
        self.perm.resize(n, 0);
        self.next.clear();
        self.next.extend_from_slice(&self.cell_start[..nc]);
        for (i, c) in self.cell_of.iter().enumerate() {
            let k = &mut self.next[*c as usize];
            self.perm[*k as usize] = i as u32;
            *k += 1;
        }
        self.perm.iter().enumerate().all(|(k, &p)| k as u32 == p)
    }

    /// Cell ids in the new order (after [`CellList::sort_order`]).
    fn fill_cell_ids(&mut self, grid: &Grid) {
        for c in 0..grid.n_cells() {
            let (a, b) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
            self.cell_of[a..b].fill(c as u32);
        }
    }

    /// Cell of every particle (valid after `rebuild`).
    pub fn cell_ids(&self) -> &[u32] {
        &self.cell_of
    }

    /// Cell of particle `i` (valid after `rebuild`).
    #[inline(always)]
    pub fn cell(&self, i: usize) -> usize {
        self.cell_of[i] as usize
    }

    /// Visits the particle index ranges of the cells around `x` that can hold a point closer
    /// than `radius` (≤ the cell edge): of the 27 cells around x's cell, as up to 9 contiguous
    /// runs along x, the runs whose y–z distance from x is below `radius` (a run off both the
    /// y and the z face of x's cell is skipped when x is far enough from that edge), each
    /// trimmed to the cells whose box is within `radius` of x (a run's end cell is left out
    /// when x is farther than √(radius² − ρ²) from the face to it, ρ the run's y–z distance).
    /// At uniform positions this tests about 20.6 of the 27 cells (24.4 without the
    /// trimming). The clamped boundary cells keep this exact: a particle clamped into a cell
    /// lies beyond that cell's face as seen from x.
    #[inline(always)]
    pub fn for_each_run_within(
        &self,
        grid: &Grid,
        x: [f64; 3],
        radius: f64,
        mut f: impl FnMut(usize, usize),
    ) {
        let c = grid.coords(x);
        let [(x0, x1), (y0, y1), (z0, z1)] = grid.block(c);
        // Distance from x to the face between its cell and the neighbour run, per axis
        // (0 for its own row); never negative.
        let gap = |k: usize, n: usize| -> f64 {
            let lo = grid.origin[k] + c[k] as f64 * grid.cell[k];
            if n < c[k] {
                (x[k] - lo).max(0.0)
            } else if n > c[k] {
                (lo + grid.cell[k] - x[k]).max(0.0)
            } else {
                0.0
            }
        };
        let r2 = radius * radius;
        let (gx0, gx1) = (gap(0, x0), gap(0, x1));
        for z in z0..=z1 {
            let gz = gap(2, z);
            for y in y0..=y1 {
                let gy = gap(1, y);
                let rho2 = gy * gy + gz * gz;
                if rho2 >= r2 {
                    continue;
                }
                // x0 == c[0] (or x1 == c[0]) at the grid's ends: gap 0, always kept.
                let xa = if gx0 * gx0 + rho2 < r2 { x0 } else { c[0] };
                let xb = if gx1 * gx1 + rho2 < r2 { x1 } else { c[0] };
                let a = self.cell_start[grid.index([xa, y, z])] as usize;
                let b = self.cell_start[grid.index([xb, y, z]) + 1] as usize;
                if a < b {
                    f(a, b);
                }
            }
        }
    }

    /// Visits the particle index ranges of the 27 cells around `c` (9 contiguous runs along x).
    #[inline(always)]
    pub fn for_each_run(&self, grid: &Grid, c: [usize; 3], mut f: impl FnMut(usize, usize)) {
        let [(x0, x1), (y0, y1), (z0, z1)] = grid.block(c);
        for z in z0..=z1 {
            for y in y0..=y1 {
                let a = self.cell_start[grid.index([x0, y, z])] as usize;
                let b = self.cell_start[grid.index([x1, y, z]) + 1] as usize;
                if a < b {
                    f(a, b);
                }
            }
        }
    }
}
