//! Uniform background grid of cells of edge ≥ r_e (the cell list of the neighbour search).

use super::periodic::Periodic;

/// Axis-aligned grid; points outside are clamped into the boundary cells, which keeps the
/// 27-cell search exact (clamping is monotone and non-expansive). Along a periodic axis the
/// grid spans the period exactly, with cells of edge period/⌊period/cell_min⌋ ≥ cell_min (the
/// other axes keep cell_min exactly), so that the cells tile it and a cell's neighbour across
/// the seam is the cell at the other end (the multigrid's stencils wrap so).
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    pub origin: [f64; 3],
    /// Cell edge per axis, m.
    pub cell: [f64; 3],
    inv_cell: [f64; 3],
    pub dims: [usize; 3],
    /// The periodic axes (none in a closed scene).
    pub periodic: Periodic,
}

impl Grid {
    /// Grid covering [min, max] with cells of edge ≥ `cell_min`; along a periodic axis of
    /// `periodic`, [min, max] must be the period and the cells tile it.
    pub fn new(min: [f64; 3], max: [f64; 3], cell_min: f64, periodic: Periodic) -> Grid {
        let mut dims = [1usize; 3];
        for k in 0..3 {
            dims[k] = (((max[k] - min[k]) / cell_min).floor() as usize).max(1);
        }
        // Use the exact cell size cell_min (cells may overhang max a little). At least 3 cells
        // per axis, so that the 27 neighbour offsets have distinct linear-index differences
        // (the multigrid stencil lookup relies on it).
        for k in 0..3 {
            while min[k] + dims[k] as f64 * cell_min < max[k] || dims[k] < 3 {
                dims[k] += 1;
            }
        }
        let mut cell = [cell_min; 3];
        for k in 0..3 {
            if periodic.axes[k] {
                dims[k] = (((max[k] - min[k]) / cell_min).floor() as usize).max(1);
                cell[k] = (max[k] - min[k]) / dims[k] as f64;
            }
        }
        Grid {
            origin: min,
            cell,
            inv_cell: cell.map(|c| 1.0 / c),
            dims,
            periodic,
        }
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Clamped integer cell coordinates of `x`.
    #[inline(always)]
    pub fn coords(&self, x: [f64; 3]) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let f = ((x[k] - self.origin[k]) * self.inv_cell[k]).floor();
            c[k] = if f <= 0.0 {
                0
            } else {
                (f as usize).min(self.dims[k] - 1)
            };
        }
        c
    }

    /// Linear index (x fastest).
    #[inline(always)]
    pub fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Linear index of the cell holding `x`.
    #[inline(always)]
    pub fn cell_of(&self, x: [f64; 3]) -> usize {
        self.index(self.coords(x))
    }

    /// Centre of the cell with coordinates `c`.
    pub fn centre(&self, c: [usize; 3]) -> [f64; 3] {
        [
            self.origin[0] + (c[0] as f64 + 0.5) * self.cell[0],
            self.origin[1] + (c[1] as f64 + 0.5) * self.cell[1],
            self.origin[2] + (c[2] as f64 + 0.5) * self.cell[2],
        ]
    }

    /// Inclusive coordinate ranges of the 3×3×3 block around `c`.
    #[inline(always)]
    pub fn block(&self, c: [usize; 3]) -> [(usize, usize); 3] {
        let mut r = [(0, 0); 3];
        for k in 0..3 {
            r[k] = (c[k].saturating_sub(1), (c[k] + 1).min(self.dims[k] - 1));
        }
        r
    }
}
