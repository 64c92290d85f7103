//! Periodic sides (docs/isph.md, "Periodic sides"): along a periodic axis the tank has no walls
//! on its two faces, a particle leaving through one face comes back through the other
//! (positions mod the period L), and a particle near one face sees the particles near the other
//! at their shifted positions x_j ± L. Pairs across the seam are found by searching the cells
//! around the shifted positions x_i ± L of the particles within the search radius of a face;
//! their displacement is the minimum image of x_i − x_j, and the operators see them as
//! translation images (`neighbours::lists`), so that their hot loops are those of a closed
//! scene.

/// The periodic axes of the tank and its period along each.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Periodic {
    /// Periodic axes (z never).
    pub axes: [bool; 3],
    /// Whether some axis is periodic.
    pub any: bool,
    /// Lower face per axis, m.
    pub lo: [f64; 3],
    /// Period L per axis (tank extent), m; 0 on the other axes.
    pub len: [f64; 3],
}

impl Periodic {
    /// The tank [min, max] periodic along `axes`.
    pub fn new(axes: [bool; 3], min: [f64; 3], max: [f64; 3]) -> Periodic {
        let mut p = Periodic {
            axes,
            any: axes.iter().any(|a| *a),
            ..Default::default()
        };
        for k in 0..3 {
            if axes[k] {
                p.lo[k] = min[k];
                p.len[k] = max[k] - min[k];
            }
        }
        p
    }

    /// Brings `x` back into [lo, lo + L) along the periodic axes (a coordinate already there
    /// is left exactly as it is).
    #[inline]
    pub fn wrap(&self, x: &mut [f64; 3]) {
        for k in 0..3 {
            if self.axes[k] && (x[k] < self.lo[k] || x[k] >= self.lo[k] + self.len[k]) {
                let mut u = (x[k] - self.lo[k]).rem_euclid(self.len[k]);
                if u >= self.len[k] {
                    // Rounding of rem_euclid for a tiny negative offset.
                    u = 0.0;
                }
                x[k] = self.lo[k] + u;
            }
        }
    }

    /// The minimum image of a displacement: each periodic component brought into
    /// [−L/2, L/2] (exactly the displacement itself when it is already there).
    #[inline(always)]
    pub fn min_image(&self, mut d: [f64; 3]) -> [f64; 3] {
        for k in 0..3 {
            if self.axes[k] {
                let l = self.len[k];
                if d[k] > 0.5 * l {
                    d[k] -= l;
                } else if d[k] < -0.5 * l {
                    d[k] += l;
                }
            }
        }
        d
    }

    /// Calls `f(S)` for each non-zero shift S (sums of ±L along the periodic axes) for which
    /// x + S is within `radius` of the period box: the points where the particles seen across
    /// the seam from x stand (x near the low face looks beyond the high one, at x + L).
    #[inline]
    pub fn for_each_shift(&self, x: [f64; 3], radius: f64, mut f: impl FnMut([f64; 3])) {
        let mut opts = [[0.0f64; 2]; 3];
        let mut n = [1usize; 3];
        for k in 0..3 {
            if !self.axes[k] {
                continue;
            }
            if x[k] - self.lo[k] < radius {
                opts[k][n[k] - 1] = self.len[k];
                n[k] += 1;
            } else if self.lo[k] + self.len[k] - x[k] < radius {
                opts[k][n[k] - 1] = -self.len[k];
                n[k] += 1;
            }
        }
        for a in 0..n[0] {
            for b in 0..n[1] {
                for c in 0..n[2] {
                    if a + b + c == 0 {
                        continue;
                    }
                    let pick = |k: usize, i: usize| if i == 0 { 0.0 } else { opts[k][i - 1] };
                    f([pick(0, a), pick(1, b), pick(2, c)]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A particle that crossed a periodic face comes back at the other side, by exactly one
    /// period; the minimum image of a pair across the seam is its short displacement.
    #[test]
    fn a_particle_crossing_a_face_is_wrapped() {
        let p = Periodic::new([true, true, false], [0.0, -0.5, 0.0], [1.0, 0.5, 1.0]);
        let mut x = [1.0 + 0.003, -0.5 - 0.002, 0.7];
        p.wrap(&mut x);
        assert!((x[0] - 0.003).abs() < 1e-15, "{x:?}");
        assert!((x[1] - (0.5 - 0.002)).abs() < 1e-15, "{x:?}");
        assert_eq!(x[2], 0.7);
        let mut y = [0.25, 0.1, 2.0];
        p.wrap(&mut y);
        assert_eq!(y, [0.25, 0.1, 2.0], "inside: untouched");
        let d = p.min_image([0.99 - 0.01, -0.98, 0.3]);
        assert!((d[0] - (-0.02)).abs() < 1e-12 && (d[1] - 0.02).abs() < 1e-12 && d[2] == 0.3);
        let mut shifts = Vec::new();
        p.for_each_shift([0.01, 0.49, 0.5], 0.05, |s| shifts.push(s));
        assert_eq!(
            shifts,
            vec![[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [1.0, -1.0, 0.0]]
        );
    }
}
