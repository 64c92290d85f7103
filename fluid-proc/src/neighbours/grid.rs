//! Uniform background grid of cells of edge ≥ r_e (the cell list of the neighbour search).

/// Axis-aligned grid; points outside are clamped into the boundary cells, which keeps the
/// 27-cell search exact (clamping is monotone and non-expansive).
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    pub origin: [f64; 3],
    pub cell: f64,
    inv_cell: f64,
    pub dims: [usize; 3],
}

impl Grid {
    /// Grid covering [min, max] with cells of edge ≥ `cell_min`.
    pub fn new(min: [f64; 3], max: [f64; 3], cell_min: f64) -> Grid {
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
        Grid {
            origin: min,
            cell: cell_min,
            inv_cell: 1.0 / cell_min,
            dims,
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
            let f = ((x[k] - self.origin[k]) * self.inv_cell).floor();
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
            self.origin[0] + (c[0] as f64 + 0.5) * self.cell,
            self.origin[1] + (c[1] as f64 + 0.5) * self.cell,
            self.origin[2] + (c[2] as f64 + 0.5) * self.cell,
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
