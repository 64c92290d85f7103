//! Coupling services on the current state (fluid-isph.md §5): corrected-kernel (Shepard)
//! interpolation of velocity and pressure at arbitrary points, and λ_min of the moment matrix
//! centred on the point itself, m(x) = Σ_j V (x_j − x) ⊗ ∇_x W(x − x_j) (no self term), with
//! the wall images of the neighbours included so both are correct next to walls.
//!
//! Points that are clearly outside the fluid are answered without a neighbour search: a point
//! at least r_e outside the bounding box of all particles (fluid and solid, updated after every
//! position update) along some axis has no particle within r_e, so the search would return
//! v = 0, λ = 0 anyway; the shortcut gives exactly that answer and is counted
//! ([`crate::StepStats::n_samples_skipped`]). A tall member mostly above the water is the case
//! it is for: most of its sample points are above the box.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::fluid::Fluid;
use crate::linalg3::{Sym3, add_outer, min_eigenvalue, norm2, sub};
use crate::particles::ParticleKind;

/// Result of sampling one point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointSample {
    /// Shepard-interpolated velocity Σ V v_j W / Σ V W (images with slip-ratio velocities), m/s.
    pub velocity_m_s: [f64; 3],
    /// λ_min of the point-centred moment matrix (0 outside every particle's support).
    pub lambda_min: f64,
    /// Real particles within r_e of the point.
    pub n_neighbours: usize,
    /// The velocity the point reactions induced at the point: the Shepard interpolation of the
    /// reaction-induced field δv ([`Fluid::enable_induced_field`]; zero without it), m/s. The
    /// velocity without the reactions is `velocity_m_s − induced_velocity_m_s`.
    pub induced_velocity_m_s: [f64; 3],
}

/// Bounding box of the particles (fluid and solid) after the last position update, and the
/// number of sample points answered from it since the last step's statistics.
#[derive(Debug, Default)]
pub(crate) struct SampleBounds {
    min: [f64; 3],
    max: [f64; 3],
    skipped: AtomicUsize,
}

impl SampleBounds {
    /// Points skipped since the last call; resets the count.
    pub(crate) fn take_skipped(&self) -> usize {
        self.skipped.swap(0, Ordering::Relaxed)
    }

    /// Points skipped since the last step's statistics (a checkpoint saves them).
    pub(crate) fn pending_skipped(&self) -> usize {
        self.skipped.load(Ordering::Relaxed)
    }

    /// Sets the count of [`SampleBounds::pending_skipped`] (on restore).
    pub(crate) fn set_pending_skipped(&self, n: usize) {
        self.skipped.store(n, Ordering::Relaxed);
    }
}

impl Fluid {
    /// Recomputes the particles' bounding box (call after every position update).
    pub(crate) fn update_sample_bounds(&mut self) {
        let (min, max) = self
            .parts
            .x
            .par_iter()
            .fold(
                || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                |(mut lo, mut hi), x| {
                    for k in 0..3 {
                        lo[k] = lo[k].min(x[k]);
                        hi[k] = hi[k].max(x[k]);
                    }
                    (lo, hi)
                },
            )
            .reduce(
                || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                |(a, b), (c, d)| {
                    (
                        [a[0].min(c[0]), a[1].min(c[1]), a[2].min(c[2])],
                        [b[0].max(d[0]), b[1].max(d[1]), b[2].max(d[2])],
                    )
                },
            );
        self.sample_bounds.min = min;
        self.sample_bounds.max = max;
    }

    /// Whether `x` lies at least r_e outside the particles' bounding box along some axis, so
    /// that no particle is within r_e of it (the kernel support is open: r < r_e).
    fn clearly_outside(&self, x: [f64; 3]) -> bool {
        let b = &self.sample_bounds;
        // Not along a periodic axis: the particles across the seam are near.
        (0..3).any(|k| {
            !self.grid.periodic.axes[k]
                && (x[k] <= b.min[k] - self.re || x[k] >= b.max[k] + self.re)
        })
    }

    /// Visits the particle index ranges of the cells around `x` and, with a periodic axis,
    /// around its shifted points x + S near the other side ([`crate::neighbours::periodic::Periodic::for_each_shift`],
    /// within a cell edge r_e + skin of a face: a particle wrapped since the cells were sorted
    /// is still in the cell at the other end). The cell sets are disjoint (a period holds at
    /// least four cells), so each particle is visited once; its displacement from `x` is the
    /// minimum image.
    pub(crate) fn for_each_run_periodic(&self, x: [f64; 3], mut f: impl FnMut(usize, usize)) {
        self.cells
            .for_each_run(&self.grid, self.grid.coords(x), &mut f);
        let reach = self.re + self.verlet.skin;
        self.grid.periodic.for_each_shift(x, reach, |s| {
            let xs = [x[0] + s[0], x[1] + s[1], x[2] + s[2]];
            self.cells
                .for_each_run(&self.grid, self.grid.coords(xs), &mut f);
        });
    }

    /// [`Fluid::for_each_support`] with periodic axes: `x` wrapped into the period, the
    /// neighbours at their minimum-image displacement, the wall images of their shifted
    /// positions.
    fn for_each_support_periodic(
        &self,
        mut x: [f64; 3],
        mut f: impl FnMut(usize, [f64; 3], Option<u8>),
    ) {
        let per = &self.grid.periodic;
        per.wrap(&mut x);
        let re2 = self.re * self.re;
        let cell = self.grid.cell_of(x);
        let check_block = self.walls.cell_has_blockers(cell);
        let near = self.walls.near_planes(cell, x);
        let xs = &self.parts.x;
        self.for_each_run_periodic(x, |a, b| {
            for j in a..b {
                let rel = per.min_image(sub(x, xs[j]));
                let xj = sub(x, rel);
                if norm2(rel) >= re2 || (check_block && self.walls.blocked(cell, x, xj)) {
                    continue;
                }
                f(j, rel, None);
                if !near.is_empty() {
                    self.walls
                        .for_each_image(x, &near, xj, &self.parts.near[j], |m, r, _| {
                            f(j, r, Some(m))
                        });
                }
            }
        });
    }

    /// Visits the real particles (not blocked by thin walls) and their wall images within r_e
    /// of `x`: `f(j, rel, image_mask)` with rel = x − x_j (or x − x_j' for an image).
    fn for_each_support(&self, x: [f64; 3], mut f: impl FnMut(usize, [f64; 3], Option<u8>)) {
        if self.grid.periodic.any {
            return self.for_each_support_periodic(x, f);
        }
        let re2 = self.re * self.re;
        let cell = self.grid.cell_of(x);
        let check_block = self.walls.cell_has_blockers(cell);
        let near = self.walls.near_planes(cell, x);
        let xs = &self.parts.x;
        self.cells
            .for_each_run(&self.grid, self.grid.coords(x), |a, b| {
                for j in a..b {
                    let rel = sub(x, xs[j]);
                    if norm2(rel) >= re2 || (check_block && self.walls.blocked(cell, x, xs[j])) {
                        continue;
                    }
                    f(j, rel, None);
                    if !near.is_empty() {
                        self.walls.for_each_image(
                            x,
                            &near,
                            xs[j],
                            &self.parts.near[j],
                            |m, r, _| f(j, r, Some(m)),
                        );
                    }
                }
            });
    }

    fn sample_one(&self, x: [f64; 3]) -> PointSample {
        if self.clearly_outside(x) {
            self.sample_bounds.skipped.fetch_add(1, Ordering::Relaxed);
            return PointSample::default();
        }
        let k = &self.kernel;
        let vol = self.volume;
        let mut x = x;
        self.grid.periodic.wrap(&mut x);
        let cell = self.grid.cell_of(x);
        let near = self.walls.near_planes(cell, x);
        let mut s = 0.0;
        let mut sv = [0.0; 3];
        let mut m: Sym3 = [0.0; 6];
        let mut count = 0;
        // The reaction-induced field (`crate::self_induced`), interpolated like the velocity.
        let induced = self.parts.induced.as_ref();
        let mut sdv = [0.0; 3];
        self.for_each_support(x, |j, rel, mask| {
            let r = norm2(rel).sqrt();
            let w = vol * k.w(r);
            let map = |v: [f64; 3]| match mask {
                None => v,
                Some(mk) => self.walls.transform_velocity(&near, mk, v),
            };
            if mask.is_none() {
                count += 1;
            }
            let v = map(self.parts.v[j]);
            let dv = induced.map(|f| map(f.v[j])).unwrap_or_default();
            s += w;
            for c in 0..3 {
                sv[c] += w * v[c];
                sdv[c] += w * dv[c];
            }
            if r > 0.0 {
                // (x_j − x) ⊗ ∇_x W(x − x_j) = −g(r) rel ⊗ rel.
                add_outer(&mut m, rel, -vol * k.grad_factor(r));
            }
        });
        if count == 0 || s <= 0.0 {
            return PointSample::default();
        }
        PointSample {
            velocity_m_s: [sv[0] / s, sv[1] / s, sv[2] / s],
            lambda_min: min_eigenvalue(&m),
            n_neighbours: count,
            induced_velocity_m_s: [sdv[0] / s, sdv[1] / s, sdv[2] / s],
        }
    }

    /// §5: samples velocity and λ_min at `points` on the current state into `out`
    /// (same length; extra entries of `out` are left alone). Points outside every particle's
    /// support get v = 0, λ = 0 (without a neighbour search when they are at least r_e
    /// outside the particles' bounding box; module doc).
    pub fn sample(&self, points: &[[f64; 3]], out: &mut [PointSample]) {
        out.par_iter_mut()
            .zip(points.par_iter())
            .for_each(|(o, p)| *o = self.sample_one(*p));
    }

    /// Shepard-interpolated pressure at `point` over every particle, water and solid (images
    /// carry the hydrostatic image pressure p_j + ρ0 g·(x_j' − x_j)), Pa; 0 outside the fluid.
    pub fn pressure_at(&self, point: [f64; 3]) -> f64 {
        self.shepard_pressure(point, false)
    }

    /// The pressure the water exerts at `point` on a resolved body's face (isph.md §6.4), Pa:
    /// the Shepard average of [`Fluid::pressure_at`] over the water particles (and their wall
    /// images) within r_e only. The solid particles are left out: inside a body their pressure
    /// is the PPE's continuation of the water's, pulled towards p = 0 by the Dirichlet particles
    /// of its dry faces, not a pressure the face feels. 0 when no water is within r_e.
    pub fn water_pressure_at(&self, point: [f64; 3]) -> f64 {
        self.shepard_pressure(point, true)
    }

    fn shepard_pressure(&self, point: [f64; 3], water_only: bool) -> f64 {
        let mut point = point;
        self.grid.periodic.wrap(&mut point);
        if self.clearly_outside(point) {
            return 0.0;
        }
        let k = &self.kernel;
        let kind = &self.parts.kind;
        let mut s = 0.0;
        let mut sp = 0.0;
        let moving = self.walls.has_moving_faces().then(|| {
            let mut x = point;
            self.grid.periodic.wrap(&mut x);
            self.walls.near_planes(self.grid.cell_of(x), x)
        });
        self.for_each_support(point, |j, rel, mask| {
            if water_only && kind[j] != ParticleKind::Fluid {
                return;
            }
            let w = k.w(norm2(rel).sqrt());
            let p = match mask {
                None => self.parts.p[j],
                Some(_) => {
                    // x_j' = point − rel; the unreflected x_j at its minimum image.
                    let img = sub(point, rel);
                    let per = &self.grid.periodic;
                    let xj = if per.any {
                        sub(point, per.min_image(sub(point, self.parts.x[j])))
                    } else {
                        self.parts.x[j]
                    };
                    let shift = sub(img, xj);
                    // Across a piston: ρ0 (g − a_w) (`Walls::image_acceleration`).
                    let g = match (&moving, mask) {
                        (Some(near), Some(m)) => {
                            sub(self.gravity, self.walls.image_acceleration(near, m))
                        }
                        _ => self.gravity,
                    };
                    self.parts.p[j]
                        + self.rho0 * (g[0] * shift[0] + g[1] * shift[1] + g[2] * shift[2])
                }
            };
            s += w;
            sp += w * p;
        });
        if s > 0.0 { sp / s } else { 0.0 }
    }
}
