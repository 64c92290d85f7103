//! Wave gauge (`water_level` probe): the height of the water surface above a point (x, y) of
//! the floor.
//!
//! The depth of the water column is the horizontal kernel average of the particle volumes,
//! D(x, y) = Σ_j V_j w(|(x, y) − (x_j, y_j)|), with w the two-dimensional Wendland C2 kernel
//! (Wendland 1995; ∫ w dA = 1) of radius R = 4 d. A column of n particles on the lattice then
//! reads n d to within the kernel's lattice error, ±0.12 % for R = 4 d by direct summation over
//! the gauge's offsets against the lattice (±1.5 % for the solver's own r_e = 2.4 d; test
//! `gauge_reads_a_resting_column_to_a_thousandth`). Near a side wall
//! the particles' mirror images across it (the reflection group of the side walls, so a channel
//! narrower than R is covered too) complete the kernel; across a periodic axis, the minimum
//! image. The level is the tank floor's z plus D. It assumes a flat floor under the gauge
//! (an obstacle beneath it reads as water missing) and counts spray above the point as water.

use rayon::prelude::*;

use crate::body_force::SUM_CHUNK;
use crate::fluid::Fluid;
use crate::particles::ParticleKind;

/// Kernel radius of the gauge over the particle diameter.
pub(crate) const GAUGE_RADIUS_OVER_D: f64 = 4.0;

/// Most images along one axis: a strip of width L ≥ 2 d (`FluidSetup::validate`) has at most
/// 2 (⌊R/L⌋ + 1) = 6 within R = 4 d of a point; 10 leaves room.
const MAX_IMAGES: usize = 10;

/// The coordinates along one horizontal axis at which particle coordinate `c` (and its wall
/// images) lie within `r` of the gauge's `g`: with walls at `lo` and `hi` (a strip), the
/// reflection group c + 2mL and 2 lo − c + 2mL (L = hi − lo); on a periodic axis of length
/// `period`, the minimum image.
fn axis_images(
    c: f64,
    g: f64,
    r: f64,
    walls: Option<(f64, f64)>,
    period: Option<f64>,
) -> ([f64; MAX_IMAGES], usize) {
    let mut out = ([0.0; MAX_IMAGES], 0);
    let mut push = |v: f64| {
        if (v - g).abs() < r && out.1 < MAX_IMAGES {
            out.0[out.1] = v;
            out.1 += 1;
        }
    };
    match (walls, period) {
        (_, Some(l)) => {
            let dc = c - g;
            push(g + dc - l * (dc / l).round());
        }
        (Some((lo, hi)), None) => {
            let l2 = 2.0 * (hi - lo);
            for base in [c, 2.0 * lo - c] {
                // base + m l2 within r of g: m from ceil((g − r − base)/l2) to floor(…).
                let m0 = ((g - r - base) / l2).ceil() as i64;
                let m1 = ((g + r - base) / l2).floor() as i64;
                for m in m0..=m1 {
                    push(base + m as f64 * l2);
                }
            }
        }
        (None, None) => push(c),
    }
    out
}

impl Fluid {
    /// The `water_level` probe at (x, y): the z of the water surface, m (module docs).
    pub fn water_level_m(&self, at: [f64; 2]) -> f64 {
        let r = GAUGE_RADIUS_OVER_D * self.d;
        let norm = 7.0 / (std::f64::consts::PI * r * r);
        // The side walls where they stand now (a piston moves its face).
        let (lo, hi) = self.walls.tank_bounds();
        let per = &self.grid.periodic;
        let strip = |k: usize| {
            if per.axes[k] {
                (None, Some(self.tank_max[k] - self.tank_min[k]))
            } else {
                (Some((lo[k], hi[k])), None)
            }
        };
        let (sx, sy) = (strip(0), strip(1));
        let weight = |x: &[f64; 3]| {
            let mut w = 0.0;
            let (xs, nx) = axis_images(x[0], at[0], r, sx.0, sx.1);
            if nx == 0 {
                return 0.0;
            }
            let (ys, ny) = axis_images(x[1], at[1], r, sy.0, sy.1);
            for &y in &ys[..ny] {
                for &xi in &xs[..nx] {
                    let q = ((xi - at[0]).powi(2) + (y - at[1]).powi(2)).sqrt() / r;
                    if q < 1.0 {
                        w += (1.0 - q).powi(4) * (1.0 + 4.0 * q);
                    }
                }
            }
            w
        };
        // In fixed chunks added in order, so that the level does not depend on rayon's split
        // (`body_force::SUM_CHUNK`, as `Fluid::volume_m3`): a rerun or a resumed run writes
        // the same probes.csv.
        let p = &self.parts;
        let chunks: Vec<f64> =
            p.x.par_chunks(SUM_CHUNK)
                .zip(p.kind.par_chunks(SUM_CHUNK))
                .map(|(xs, ks)| {
                    xs.iter()
                        .zip(ks)
                        .filter(|(_, k)| **k == ParticleKind::Fluid)
                        .map(|(x, _)| weight(x))
                        .sum::<f64>()
                })
                .collect();
        let sum: f64 = chunks.iter().sum();
        self.tank_min[2] + norm * self.volume * sum
    }
}

#[cfg(test)]
mod tests {
    use super::axis_images;

    fn sorted(c: f64, g: f64, r: f64, walls: Option<(f64, f64)>, period: Option<f64>) -> Vec<f64> {
        let (v, n) = axis_images(c, g, r, walls, period);
        let mut v = v[..n].to_vec();
        v.sort_by(f64::total_cmp);
        v
    }

    #[test]
    fn images_of_a_strip_and_a_period() {
        // Strip [0, 1], gauge at 0.5 with r = 0.3: a particle at 0.3 only.
        assert_eq!(sorted(0.3, 0.5, 0.3, Some((0.0, 1.0)), None), vec![0.3]);
        // Gauge at 0.1: the particle at 0.2 and its image across 0 at −0.2.
        assert_eq!(
            sorted(0.2, 0.1, 0.35, Some((0.0, 1.0)), None),
            vec![-0.2, 0.2]
        );
        // A strip narrower than r: every image within r of the gauge.
        let v = sorted(0.05, 0.05, 0.25, Some((0.0, 0.1)), None);
        let want = [-0.15, -0.05, 0.05, 0.15, 0.25];
        assert_eq!(v.len(), want.len(), "{v:?}");
        for (a, b) in v.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{v:?}");
        }
        // Periodic of length 1: the nearest copy, if within r.
        assert!((sorted(0.95, 0.05, 0.2, None, Some(1.0))[0] + 0.05).abs() < 1e-12);
        assert!(sorted(0.5, 0.05, 0.2, None, Some(1.0)).is_empty());
    }
}
