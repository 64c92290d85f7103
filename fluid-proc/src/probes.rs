//! Dam-break probes: the surge front and the residual column height, both measured on the
//! connected water body.
//!
//! The water body is the largest connected set of fluid particles, where two particles are
//! connected when they occupy the same or face/edge/corner-adjacent cells of a grid of edge d
//! (26-connectivity). Particles closer than d are therefore always connected, particles
//! farther apart than 2√3 d never; droplets and jets that broke off by more than that are
//! ignored. Each particle stands for a cube of edge d, so extents are measured to the
//! particle's outer face (centre + d/2): the initial column then reads exactly its width and
//! height.

use crate::fluid::Fluid;
use crate::particles::ParticleKind;

/// Reusable buffers of the probes. The labelling is kept for the step it was made at, so the
/// probes of one step share it; every pass is over the occupied cells only (O(N), not over the
/// whole grid, which at d = 5 mm has 5.3 M cells).
#[derive(Debug, Default)]
pub(crate) struct ProbeWork {
    dims: [usize; 3],
    origin: [f64; 3],
    /// Per cell: 1 if occupied during the build, else 0.
    cell: Vec<u8>,
    /// Per cell: component label (u32::MAX = none); valid for occupied cells.
    label: Vec<u32>,
    /// The occupied cells (each once), to reset and to visit.
    occupied: Vec<u32>,
    stack: Vec<u32>,
    sizes: Vec<u32>,
    /// Per particle: its cell.
    pcell: Vec<u32>,
    /// (step, main label) of the current labelling.
    valid_for: Option<(u64, Option<u32>)>,
}

impl Fluid {
    /// Labels the connected components; returns the main label (per-particle labels via cells).
    fn label_water(&self, w: &mut ProbeWork) -> Option<u32> {
        if let Some((step, main)) = w.valid_for
            && step == self.step_count()
            && w.pcell.len() == self.parts.len()
        {
            return main;
        }
        let d = self.d;
        let mut dims = [0usize; 3];
        let mut origin = [0.0; 3];
        for k in 0..3 {
            let ext = self.tank_max[k] - self.tank_min[k];
            // Room above/beyond open faces as in the neighbour grid.
            origin[k] = self.tank_min[k] - ext * 0.5;
            dims[k] = ((2.0 * ext) / d).ceil() as usize + 2;
        }
        let nc = dims[0] * dims[1] * dims[2];
        if w.dims != dims || w.cell.len() != nc {
            w.cell.clear();
            w.cell.resize(nc, 0);
            w.label.clear();
            w.label.resize(nc, u32::MAX);
            w.occupied.clear();
        }
        // Reset only what the last labelling touched.
        for &c in &w.occupied {
            w.cell[c as usize] = 0;
            w.label[c as usize] = u32::MAX;
        }
        w.occupied.clear();
        w.dims = dims;
        w.origin = origin;
        let p = &self.parts;
        w.pcell.clear();
        for i in 0..p.len() {
            if p.kind[i] != ParticleKind::Fluid {
                w.pcell.push(u32::MAX);
                continue;
            }
            let mut c = [0usize; 3];
            for k in 0..3 {
                let f = ((p.x[i][k] - origin[k]) / d).floor();
                c[k] = (f.max(0.0) as usize).min(dims[k] - 1);
            }
            let ci = c[0] + dims[0] * (c[1] + dims[1] * c[2]);
            if w.cell[ci] == 0 {
                w.cell[ci] = 1;
                w.occupied.push(ci as u32);
            }
            w.pcell.push(ci as u32);
        }
        w.sizes.clear();
        for o in 0..w.occupied.len() {
            let start = w.occupied[o] as usize;
            if w.label[start] != u32::MAX {
                continue;
            }
            let lab = w.sizes.len() as u32;
            w.sizes.push(0);
            w.label[start] = lab;
            w.stack.clear();
            w.stack.push(start as u32);
            while let Some(c) = w.stack.pop() {
                let c = c as usize;
                w.sizes[lab as usize] += 1;
                let (cx, cy, cz) = (
                    c % dims[0],
                    (c / dims[0]) % dims[1],
                    c / (dims[0] * dims[1]),
                );
                for dz in -1i64..=1 {
                    for dy in -1i64..=1 {
                        for dx in -1i64..=1 {
                            let (x, y, z) = (cx as i64 + dx, cy as i64 + dy, cz as i64 + dz);
                            if x < 0
                                || y < 0
                                || z < 0
                                || x >= dims[0] as i64
                                || y >= dims[1] as i64
                                || z >= dims[2] as i64
                            {
                                continue;
                            }
                            let q = x as usize + dims[0] * (y as usize + dims[1] * z as usize);
                            if w.cell[q] != 0 && w.label[q] == u32::MAX {
                                w.label[q] = lab;
                                w.stack.push(q as u32);
                            }
                        }
                    }
                }
            }
        }
        // Component size in particles (not cells) decides the main body.
        let mut counts = std::mem::take(&mut w.sizes);
        counts.iter_mut().for_each(|c| *c = 0);
        for &pc in &w.pcell {
            if pc != u32::MAX {
                counts[w.label[pc as usize] as usize] += 1;
            }
        }
        let main = counts
            .iter()
            .enumerate()
            .max_by_key(|(_, c)| **c)
            .map(|(l, _)| l as u32);
        w.sizes = counts;
        w.valid_for = Some((self.step_count(), main));
        main
    }

    /// Visits the fluid particles of the main water body.
    fn for_each_main_body(&self, mut f: impl FnMut(usize)) {
        let mut w = self.probe_work.lock().unwrap_or_else(|e| e.into_inner());
        let Some(main) = self.label_water(&mut w) else {
            return;
        };
        for i in 0..self.parts.len() {
            let pc = w.pcell[i];
            if pc != u32::MAX && w.label[pc as usize] == main {
                f(i);
            }
        }
    }

    /// Surge front: the largest x reached by the main water body (particle centre + d/2), m.
    pub fn surge_front_x_m(&self) -> f64 {
        let mut xf = f64::NEG_INFINITY;
        self.for_each_main_body(|i| xf = xf.max(self.parts.x[i][0]));
        xf + 0.5 * self.d
    }

    /// Residual column height at the back wall: the top of the main water body (particle
    /// centre plus d/2) over the strip tank_min_x ≤ x ≤ tank_min_x + `x_max_m`, measured from
    /// the tank floor, m. 0 when no particle of the body lies in the strip.
    pub fn column_height_m(&self, x_max_m: f64) -> f64 {
        let x_lim = self.tank_min[0] + x_max_m;
        let mut top = f64::NEG_INFINITY;
        self.for_each_main_body(|i| {
            if self.parts.x[i][0] <= x_lim {
                top = top.max(self.parts.x[i][2]);
            }
        });
        if top.is_finite() {
            top + 0.5 * self.d - self.tank_min[2]
        } else {
            0.0
        }
    }
}
