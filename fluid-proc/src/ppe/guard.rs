//! Guard against a singular PPE (fluid-isph.md §2.5 "Guards"): a connected blob of unknowns
//! that touches no Dirichlet (free-surface) particle has only Neumann conditions, so K is
//! singular on it. Such blobs are found by union–find over the neighbour graph, and the
//! highest particle of each is pinned to p = 0 (a gauge choice, as for a closed, full tank).

use crate::linalg3::{norm2, sub};
use crate::neighbours::lists::NeighbourLists;

/// Reusable union–find buffers.
#[derive(Debug, Default)]
pub(crate) struct BlobGuard {
    parent: Vec<u32>,
    anchored: Vec<bool>,
    top: Vec<u32>,
}

impl BlobGuard {
    fn find(parent: &mut [u32], mut a: u32) -> u32 {
        while parent[a as usize] != a {
            let g = parent[parent[a as usize] as usize];
            parent[a as usize] = g;
            a = g;
        }
        a
    }

    /// Marks one particle per unanchored blob as Dirichlet; returns how many were pinned.
    /// Two particles are connected when they are closer than `re` (the interaction radius;
    /// a Verlet list also holds pairs up to r_e + skin).
    pub fn pin_unanchored(
        &mut self,
        nb: &NeighbourLists,
        dirichlet: &mut [bool],
        x: &[[f64; 3]],
        re: f64,
    ) -> usize {
        let n = dirichlet.len();
        let re2 = re * re;
        self.parent.clear();
        self.parent.extend(0..n as u32);
        for i in 0..n {
            if dirichlet[i] {
                continue;
            }
            for &j in &nb.col[nb.row(i)] {
                // Pairs of a Verlet list beyond r_e do not interact (zero matrix entries).
                if (j as usize) <= i
                    || dirichlet[j as usize]
                    || norm2(sub(x[i], x[j as usize])) >= re2
                {
                    continue;
                }
                let a = Self::find(&mut self.parent, i as u32);
                let b = Self::find(&mut self.parent, j);
                if a != b {
                    // Link the larger root under the smaller: deterministic.
                    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                    self.parent[hi as usize] = lo;
                }
            }
        }
        self.anchored.clear();
        self.anchored.resize(n, false);
        for i in 0..n {
            if !dirichlet[i] {
                continue;
            }
            for &j in &nb.col[nb.row(i)] {
                if !dirichlet[j as usize] && norm2(sub(x[i], x[j as usize])) < re2 {
                    let r = Self::find(&mut self.parent, j);
                    self.anchored[r as usize] = true;
                }
            }
        }
        self.top.clear();
        self.top.resize(n, u32::MAX);
        let mut pinned = 0;
        for i in 0..n {
            if dirichlet[i] {
                continue;
            }
            let r = Self::find(&mut self.parent, i as u32) as usize;
            if self.anchored[r] {
                continue;
            }
            let t = self.top[r];
            if t == u32::MAX || x[i][2] > x[t as usize][2] {
                self.top[r] = i as u32;
            }
        }
        for r in 0..n {
            let t = self.top[r];
            if t != u32::MAX {
                dirichlet[t as usize] = true;
                pinned += 1;
            }
        }
        pinned
    }
}
