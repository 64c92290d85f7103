//! CSR neighbour lists (self included) and wall-image lists, built in parallel.

use rayon::prelude::*;

use super::CellList;
use super::grid::Grid;
use crate::linalg3::{dot, norm2, sub};
use crate::operators::lanes::{LANES, batched_len};
use crate::particles::{ParticleKind, Particles};
use crate::simd;
use crate::walls::Walls;

/// Rows per parallel block.
const BLOCK: usize = 512;

/// One wall image of neighbour `col[slot]` seen from the row's particle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ImageEntry {
    /// Global index into `NeighbourLists::col` of the real neighbour j whose image this is.
    pub slot: u32,
    /// Reflection mask over the row particle's `NearPlanes`.
    pub mask: u8,
    /// x_i − x_j' (image position relative to the row particle, reversed), m.
    pub rel: [f64; 3],
    /// g · (x_j' − x_j), m²/s²: the hydrostatic image pressure is p_j + ρ0 · gshift
    /// (fluid-isph.md §4.3 item 3); zero for the image of a solid particle (clamped body).
    pub gshift: f64,
}

#[derive(Debug, Default)]
struct BlockBuf {
    col: Vec<u32>,
    img: Vec<ImageEntry>,
    counts: Vec<u32>,
    img_counts: Vec<u32>,
    self_local: Vec<u32>,
}

/// Neighbour and image lists of the current step.
#[derive(Debug, Default)]
pub(crate) struct NeighbourLists {
    /// Row pointers (n + 1).
    pub row_ptr: Vec<u32>,
    /// Neighbour indices, self included, within r_e and not blocked by a thin wall.
    pub col: Vec<u32>,
    /// Position of i itself in its row (global index into `col`).
    pub self_slot: Vec<u32>,
    /// Image row pointers (n + 1).
    pub img_ptr: Vec<u32>,
    /// Image entries.
    pub img: Vec<ImageEntry>,
    /// Verlet candidates (pairs within r_e + skin at the last search; CSR), when a skin is
    /// used ([`super::verlet`]).
    cand_ptr: Vec<u32>,
    cand_col: Vec<u32>,
    blocks: Vec<BlockBuf>,
    cols: PositionColumns,
}

/// Raw pointer that may cross threads; every use writes disjoint ranges.
#[derive(Clone, Copy)]
struct SyncPtr<T>(*mut T);
unsafe impl<T> Send for SyncPtr<T> {}
unsafe impl<T> Sync for SyncPtr<T> {}
impl<T> SyncPtr<T> {
    /// # Safety
    /// The caller guarantees `start..start+len` is in bounds and written by no one else.
    unsafe fn slice<'a>(self, start: usize, len: usize) -> &'a mut [T] {
        unsafe { std::slice::from_raw_parts_mut(self.0.add(start), len) }
    }
}

/// Appends the entries `j` of `cand` with `keep(j)`, without a branch on the test: every
/// candidate is written into the spare capacity (no zero fill first) and the length advances by
/// the test's outcome (about one candidate in five is kept, at random, which a branch would
/// mispredict).
#[inline(always)]
fn keep_within(out: &mut Vec<u32>, cand: &[u32], keep: impl Fn(u32) -> bool) {
    out.reserve(cand.len());
    let spare = &mut out.spare_capacity_mut()[..cand.len()];
    let mut kept = 0;
    for &j in cand {
        spare[kept].write(j);
        kept += keep(j) as usize;
    }
    // SAFETY: the first `kept` spare slots were written above.
    unsafe { out.set_len(out.len() + kept) };
}

/// For each mask of the lanes within the radius (bit l: lane l), the kept lanes in order (the
/// rest padded, never read) and how many there are. Statics, so that the look-up is a load (as
/// a `const` the table was folded into branches on the mask bits).
static KEPT_LANES: [[u32; LANES]; 1 << LANES] = compaction().0;
static KEPT_COUNT: [u8; 1 << LANES] = compaction().1;

const fn compaction() -> ([[u32; LANES]; 1 << LANES], [u8; 1 << LANES]) {
    let mut lanes = [[0u32; LANES]; 1 << LANES];
    let mut count = [0u8; 1 << LANES];
    let mut m = 0;
    while m < 1 << LANES {
        let mut l = 0;
        while l < LANES {
            if m & (1 << l) != 0 {
                lanes[m][count[m] as usize] = l as u32;
                count[m] += 1;
            }
            l += 1;
        }
        m += 1;
    }
    (lanes, count)
}

/// Particle positions as three coordinate columns (cell order), for the distance test of the
/// cell search in lanes.
#[derive(Debug, Default)]
struct PositionColumns([Vec<f64>; 3]);

impl PositionColumns {
    fn fill(&mut self, x: &[[f64; 3]]) {
        for (d, col) in self.0.iter_mut().enumerate() {
            col.clear();
            col.extend(x.iter().map(|p| p[d]));
        }
    }
}

/// Appends the indices k in a..b of the points closer to `xi` than √`r2`, in order. The
/// distances are tested `LANES` at a time on the coordinate columns (vector instructions;
/// the same arithmetic as `norm2(sub(xi, x[k]))`, so the same pairs), and each batch's kept
/// indices are written at once from [`KEPT_LANES`] into the spare capacity, the length
/// advancing by their count: no branch on the test (about one candidate in five is kept, at
/// random, which a branch would mispredict).
#[inline(always)]
fn keep_run_within(
    out: &mut Vec<u32>,
    cols: &PositionColumns,
    a: usize,
    b: usize,
    xi: [f64; 3],
    r2: f64,
) {
    let n = b - a;
    out.reserve(n);
    let spare = &mut out.spare_capacity_mut()[..n];
    let [xs, ys, zs] = &cols.0;
    let (xs, ys, zs) = (&xs[a..b], &ys[a..b], &zs[a..b]);
    let (bx, _) = xs.as_chunks::<LANES>();
    let (by, _) = ys.as_chunks::<LANES>();
    let (bz, _) = zs.as_chunks::<LANES>();
    let mut kept = 0;
    for (c, ((px, py), pz)) in bx.iter().zip(by).zip(bz).enumerate() {
        let mut mask = 0;
        for l in 0..LANES {
            let (dx, dy, dz) = (xi[0] - px[l], xi[1] - py[l], xi[2] - pz[l]);
            mask |= ((dx * dx + dy * dy + dz * dz < r2) as usize) << l;
        }
        let first = (a + c * LANES) as u32;
        // kept ≤ c · LANES, so the batch's LANES slots are within the spare n.
        for (slot, lane) in spare[kept..kept + LANES].iter_mut().zip(&KEPT_LANES[mask]) {
            slot.write(first + lane);
        }
        kept += KEPT_COUNT[mask] as usize;
    }
    for k in batched_len(n)..n {
        spare[kept].write((a + k) as u32);
        kept += (norm2(sub(xi, [xs[k], ys[k], zs[k]])) < r2) as usize;
    }
    // SAFETY: the first `kept` spare slots were written above.
    unsafe { out.set_len(out.len() + kept) };
}

/// The wall images of neighbour j (at `xj`, its position or its shifted copy across a
/// periodic seam) seen from the particle at `xi`, appended to `img` with `slot` (row-local).
///
/// A resolved body is clamped to the walls it touches: they carry its weight mechanically, not
/// through a pressure, so the mirror continuation of a solid particle's pressure has no
/// hydrostatic step (a fluid image has one, fluid-isph.md §4.3). With the step a dry prism
/// standing on the floor read the floor's support as force.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn push_images(
    img: &mut Vec<ImageEntry>,
    walls: &Walls,
    parts: &Particles,
    gravity: [f64; 3],
    slot: u32,
    xi: [f64; 3],
    ni: &crate::walls::NearPlanes,
    xj: [f64; 3],
    j: usize,
) {
    let weightless = parts.kind[j] != ParticleKind::Fluid;
    let moving = walls.has_moving_faces();
    walls.for_each_image(xi, ni, xj, &parts.near[j], |mask, rel, im| {
        // Across an accelerating wall (a piston) the continuation is ρ0 (g − a_w)
        // (`Walls::image_acceleration`).
        let g = if moving {
            sub(gravity, walls.image_acceleration(ni, mask))
        } else {
            gravity
        };
        img.push(ImageEntry {
            slot,
            mask,
            rel,
            gshift: if weightless { 0.0 } else { dot(g, sub(im, xj)) },
        });
    });
}

impl NeighbourLists {
    /// Range of row i in `col`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.row_ptr[i] as usize..self.row_ptr[i + 1] as usize
    }

    /// The Verlet candidates (CSR: row pointers, columns), for the checkpoint tests.
    #[cfg(test)]
    pub fn candidates(&self) -> (&[u32], &[u32]) {
        (&self.cand_ptr, &self.cand_col)
    }

    /// Range of row i in `img`.
    #[inline(always)]
    pub fn img_row(&self, i: usize) -> std::ops::Range<usize> {
        self.img_ptr[i] as usize..self.img_ptr[i + 1] as usize
    }

    /// Rebuilds the lists (pairs within `re`, self included, and their wall images) for the
    /// current positions. Without a skin (`skin == 0`) the pairs are searched in the cells,
    /// which must be up to date. With a skin ([`super::verlet`]) the pairs are taken from the
    /// Verlet candidates (pairs within re + skin), which are searched first when `search` is
    /// set (the cells must then be up to date) and otherwise reused: the particles have moved
    /// less than skin/2 since and have not been re-sorted.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        &mut self,
        grid: &Grid,
        cells: &CellList,
        parts: &Particles,
        walls: &Walls,
        re: f64,
        skin: f64,
        gravity: [f64; 3],
        search: bool,
    ) {
        let n = parts.len();
        if skin > 0.0 {
            if search || self.cand_ptr.len() != n + 1 {
                self.build_pass(grid, cells, parts, walls, re + skin, gravity, false, false);
                std::mem::swap(&mut self.cand_ptr, &mut self.row_ptr);
                std::mem::swap(&mut self.cand_col, &mut self.col);
            }
            self.build_pass(grid, cells, parts, walls, re, gravity, true, true);
        } else {
            self.build_pass(grid, cells, parts, walls, re, gravity, false, true);
        }
    }

    /// One pass: pairs within `radius` from the cell search or (`from_candidates`) from the
    /// Verlet candidates, and the wall images when `images` is set.
    #[allow(clippy::too_many_arguments)]
    fn build_pass(
        &mut self,
        grid: &Grid,
        cells: &CellList,
        parts: &Particles,
        walls: &Walls,
        radius: f64,
        gravity: [f64; 3],
        from_candidates: bool,
        images: bool,
    ) {
        let n = parts.len();
        let nb = n.div_ceil(BLOCK);
        self.blocks.resize_with(nb, BlockBuf::default);
        let re2 = radius * radius;
        let x = &parts.x;
        if !from_candidates {
            self.cols.fill(x);
        }
        let cols = &self.cols;
        let near = &parts.near;
        let (cand_ptr, cand_col) = (&self.cand_ptr, &self.cand_col);
        // Periodic sides (`super::periodic`): the paths below that handle them are taken per
        // row on this flag only, so a closed scene runs the loops it always ran.
        let per = grid.periodic;
        self.blocks.par_iter_mut().enumerate().for_each(|(b, buf)| {
            simd::run(
                #[inline(always)]
                || {
                    let (i0, i1) = (b * BLOCK, ((b + 1) * BLOCK).min(n));
                    buf.col.clear();
                    buf.img.clear();
                    buf.counts.clear();
                    buf.img_counts.clear();
                    buf.self_local.clear();
                    for i in i0..i1 {
                        let xi = x[i];
                        let cell = cells.cell(i);
                        let check_block = walls.cell_has_blockers(cell);
                        let start = buf.col.len();
                        let mut self_local = u32::MAX;
                        if from_candidates && per.any {
                            // The candidates across the seam at their minimum image.
                            let (r0, r1) = (cand_ptr[i] as usize, cand_ptr[i + 1] as usize);
                            keep_within(&mut buf.col, &cand_col[r0..r1], |j| {
                                norm2(per.min_image(sub(xi, x[j as usize]))) < re2
                            });
                        } else if from_candidates {
                            // Thin-wall blocking was tested when the candidates were searched.
                            let (r0, r1) = (cand_ptr[i] as usize, cand_ptr[i + 1] as usize);
                            keep_within(&mut buf.col, &cand_col[r0..r1], |j| {
                                norm2(sub(xi, x[j as usize])) < re2
                            });
                        } else if check_block {
                            cells.for_each_run_within(grid, xi, radius, |a, bnd| {
                                for (j, xj) in x[a..bnd].iter().enumerate() {
                                    let j = a + j;
                                    if norm2(sub(xi, *xj)) < re2
                                        && (j == i || !walls.blocked(cell, xi, *xj))
                                    {
                                        buf.col.push(j as u32);
                                    }
                                }
                            });
                        } else {
                            cells.for_each_run_within(grid, xi, radius, |a, bnd| {
                                keep_run_within(&mut buf.col, cols, a, bnd, xi, re2);
                            });
                        }
                        if per.any && !from_candidates {
                            // The pairs across the seam: the cells around the shifted points
                            // x_i + S (distinct from the direct ones: the period is at least
                            // four cells), then the row sorted again.
                            let mut shifted = false;
                            per.for_each_shift(xi, radius, |sh| {
                                shifted = true;
                                let xs = [xi[0] + sh[0], xi[1] + sh[1], xi[2] + sh[2]];
                                cells.for_each_run_within(grid, xs, radius, |a, bnd| {
                                    if check_block {
                                        for (j, xj) in x[a..bnd].iter().enumerate() {
                                            let xj_here = sub(*xj, sh);
                                            if norm2(sub(xs, *xj)) < re2
                                                && !walls.blocked(cell, xi, xj_here)
                                            {
                                                buf.col.push((a + j) as u32);
                                            }
                                        }
                                    } else {
                                        keep_run_within(&mut buf.col, cols, a, bnd, xs, re2);
                                    }
                                });
                            });
                            if shifted {
                                buf.col[start..].sort_unstable();
                            }
                        }
                        // Rows are increasing (cells in index order, runs contiguous; the
                        // candidates were searched so), and i is within its own radius.
                        if let Ok(k) = buf.col[start..].binary_search(&(i as u32)) {
                            self_local = k as u32;
                        }
                        buf.counts.push((buf.col.len() - start) as u32);
                        buf.self_local.push(self_local);
                        let img_start = buf.img.len();
                        let ni = &near[i];
                        if images && per.any {
                            for k in start..buf.col.len() {
                                let j = buf.col[k] as usize;
                                let rel = sub(xi, x[j]);
                                let short = per.min_image(rel);
                                let xj = if short == rel {
                                    x[j]
                                } else {
                                    // Across the seam: the real pair is far (it contributes 0
                                    // through the compact support); its shifted copy
                                    // x_j' = x_i − short is a translation image (mask 0, no
                                    // reflection, no hydrostatic step), and so are the wall
                                    // images of x_j' (the walls are invariant along a periodic
                                    // axis).
                                    buf.img.push(ImageEntry {
                                        slot: (k - start) as u32,
                                        mask: 0,
                                        rel: short,
                                        gshift: 0.0,
                                    });
                                    sub(xi, short)
                                };
                                if !ni.is_empty() {
                                    push_images(
                                        &mut buf.img,
                                        walls,
                                        parts,
                                        gravity,
                                        (k - start) as u32,
                                        xi,
                                        ni,
                                        xj,
                                        j,
                                    );
                                }
                            }
                        } else if images && !ni.is_empty() {
                            for k in start..buf.col.len() {
                                let j = buf.col[k] as usize;
                                push_images(
                                    &mut buf.img,
                                    walls,
                                    parts,
                                    gravity,
                                    (k - start) as u32,
                                    xi,
                                    ni,
                                    x[j],
                                    j,
                                );
                            }
                        }
                        buf.img_counts.push((buf.img.len() - img_start) as u32);
                    }
                },
            )
        });
        // Prefix sums.
        self.row_ptr.resize(n + 1, 0);
        self.img_ptr.resize(n + 1, 0);
        self.row_ptr[0] = 0;
        self.img_ptr[0] = 0;
        let mut i = 0;
        for buf in &self.blocks[..nb] {
            for (c, ic) in buf.counts.iter().zip(&buf.img_counts) {
                self.row_ptr[i + 1] = self.row_ptr[i] + c;
                self.img_ptr[i + 1] = self.img_ptr[i] + ic;
                i += 1;
            }
        }
        let nnz = self.row_ptr[n] as usize;
        let nimg = self.img_ptr[n] as usize;
        self.col.resize(nnz, 0);
        self.img.resize(
            nimg,
            ImageEntry {
                slot: 0,
                mask: 0,
                rel: [0.0; 3],
                gshift: 0.0,
            },
        );
        self.self_slot.resize(n, 0);
        let col_ptr = SyncPtr(self.col.as_mut_ptr());
        let img_ptr = SyncPtr(self.img.as_mut_ptr());
        let self_ptr = SyncPtr(self.self_slot.as_mut_ptr());
        let row_ptr = &self.row_ptr;
        let img_rows = &self.img_ptr;
        self.blocks[..nb]
            .par_iter()
            .enumerate()
            .for_each(|(b, buf)| {
                let i0 = b * BLOCK;
                let rows = buf.counts.len();
                let c0 = row_ptr[i0] as usize;
                let g0 = img_rows[i0] as usize;
                // SAFETY: block b owns rows i0..i0+rows, whose col/img/self ranges are disjoint
                // from every other block's (prefix sums above).
                let (cdst, idst, sdst) = unsafe {
                    (
                        col_ptr.slice(c0, buf.col.len()),
                        img_ptr.slice(g0, buf.img.len()),
                        self_ptr.slice(i0, rows),
                    )
                };
                cdst.copy_from_slice(&buf.col);
                let mut e = 0;
                for r in 0..rows {
                    let base = row_ptr[i0 + r];
                    sdst[r] = base + buf.self_local[r];
                    for _ in 0..buf.img_counts[r] {
                        let mut en = buf.img[e];
                        en.slot += base;
                        idst[e] = en;
                        e += 1;
                    }
                }
            });
    }
}
