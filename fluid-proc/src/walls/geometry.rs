//! Wall faces (tank faces, obstacle faces, polygons): closest-point distance, reflection,
//! the solid-region predicate and the segment-blocking test (fluid-isph.md §4.2–§4.3).

use crate::linalg3::{axpy, dot, norm2, sub};

/// Who a face belongs to; it decides how images and the solid region are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FaceOwner {
    /// Tank face 0..6 in the order [x_min, x_max, y_min, y_max, z_min, z_max]; an infinite
    /// plane (the tank's outside is solid through a closed face).
    Tank(u8),
    /// Face of obstacle box `usize`.
    Obstacle(usize),
    /// Stand-alone polygon `usize`.
    Polygon(usize),
}

/// A planar wall face with its normal pointing into the fluid.
#[derive(Debug, Clone)]
pub(crate) struct WallFace {
    /// A point of the plane.
    pub point: [f64; 3],
    /// Unit normal into the fluid.
    pub normal: [f64; 3],
    /// Owner.
    pub owner: FaceOwner,
    /// Convex polygon vertices (empty for infinite tank planes).
    pub vertices: Vec<[f64; 3]>,
    /// For each polygon edge k (vertex k → k+1): in-plane unit normal pointing out of the
    /// polygon.
    pub edge_normals: Vec<[f64; 3]>,
    /// Velocity of the face along `normal`, m/s (0 but for a piston wave maker).
    pub speed: f64,
    /// Acceleration of the face along `normal` over the current step, m/s² (0 but for a
    /// piston wave maker).
    pub accel: f64,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalise(a: [f64; 3]) -> [f64; 3] {
    let n = norm2(a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

impl WallFace {
    /// Infinite plane through `point` with fluid-side normal `normal`.
    pub fn plane(point: [f64; 3], normal: [f64; 3], owner: FaceOwner) -> WallFace {
        WallFace {
            point,
            normal: normalise(normal),
            owner,
            vertices: Vec::new(),
            edge_normals: Vec::new(),
            speed: 0.0,
            accel: 0.0,
        }
    }

    /// Convex polygon (vertices in order) with fluid-side normal `normal`.
    pub fn polygon(vertices: Vec<[f64; 3]>, normal: [f64; 3], owner: FaceOwner) -> WallFace {
        let n = normalise(normal);
        let m = vertices.len();
        // Orientation-independent outward edge normals: pick the sign pointing away from
        // the centroid.
        let mut c = [0.0; 3];
        for v in &vertices {
            c = axpy(c, 1.0 / m as f64, *v);
        }
        let edge_normals = (0..m)
            .map(|k| {
                let a = vertices[k];
                let b = vertices[(k + 1) % m];
                let mut e = normalise(cross(sub(b, a), n));
                if dot(e, sub(c, a)) > 0.0 {
                    e = [-e[0], -e[1], -e[2]];
                }
                e
            })
            .collect();
        WallFace {
            point: vertices[0],
            normal: n,
            owner,
            vertices,
            edge_normals,
            speed: 0.0,
            accel: 0.0,
        }
    }

    /// Signed distance of `x` to the plane (positive on the fluid side).
    #[inline]
    pub fn signed_distance(&self, x: [f64; 3]) -> f64 {
        dot(sub(x, self.point), self.normal)
    }

    /// Whether the projection of `x` onto the plane lies inside the polygon (always true for
    /// an infinite plane). `slack` widens the polygon.
    #[inline]
    pub fn projects_inside(&self, x: [f64; 3], slack: f64) -> bool {
        self.vertices
            .iter()
            .zip(&self.edge_normals)
            .all(|(v, e)| dot(sub(x, *v), *e) <= slack)
    }

    /// Distance from `x` to the face (the polygon, or the plane when infinite).
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        let s = self.signed_distance(x);
        if self.vertices.is_empty() || self.projects_inside(x, 0.0) {
            return s.abs();
        }
        // Outside the polygon: nearest point on the boundary edges.
        let p = axpy(x, -s, self.normal);
        let m = self.vertices.len();
        let mut best = f64::INFINITY;
        for k in 0..m {
            let a = self.vertices[k];
            let b = self.vertices[(k + 1) % m];
            let ab = sub(b, a);
            let t = (dot(sub(p, a), ab) / norm2(ab)).clamp(0.0, 1.0);
            let q = axpy(a, t, ab);
            best = best.min(norm2(sub(p, q)));
        }
        (best + s * s).sqrt()
    }

    /// Mirror image of a point across the plane.
    #[inline(always)]
    pub fn reflect_point(&self, x: [f64; 3]) -> [f64; 3] {
        let s = self.signed_distance(x);
        axpy(x, -2.0 * s, self.normal)
    }

    /// Image velocity with slip ratio `slip` (fluid-isph.md §4.3 item 6) across a wall moving
    /// along its normal at `speed` U: v' − U n = −(v_n − U) n + (2s − 1) v_t, so the mean of v
    /// and v' across the face moves with the wall. s = 1 gives the mirror (free slip), s = 0
    /// reverses the velocity relative to the wall (no slip).
    #[inline(always)]
    pub fn image_velocity(&self, v: [f64; 3], slip: f64) -> [f64; 3] {
        let r = self.reflect_vector(v, slip);
        if self.speed == 0.0 {
            r
        } else {
            axpy(r, 2.0 * self.speed, self.normal)
        }
    }

    /// The image map of a fixed wall, v' = −v_n + (2s − 1) v_t: [`WallFace::image_velocity`]
    /// without the wall's own velocity, for perturbation fields (`crate::self_induced`) that
    /// the wall's motion does not drive.
    #[inline(always)]
    pub fn reflect_vector(&self, v: [f64; 3], slip: f64) -> [f64; 3] {
        let vn = dot(v, self.normal);
        let vt = axpy(v, -vn, self.normal);
        let k = 2.0 * slip - 1.0;
        [
            k * vt[0] - vn * self.normal[0],
            k * vt[1] - vn * self.normal[1],
            k * vt[2] - vn * self.normal[2],
        ]
    }

    /// Whether the segment a → b crosses the polygon (used to block interactions through a
    /// thin wall; only meaningful for finite faces).
    pub fn segment_crosses(&self, a: [f64; 3], b: [f64; 3]) -> bool {
        let sa = self.signed_distance(a);
        let sb = self.signed_distance(b);
        if (sa > 0.0) == (sb > 0.0) || sa == sb {
            return false;
        }
        let t = sa / (sa - sb);
        let p = axpy(a, t, sub(b, a));
        self.projects_inside(p, 0.0)
    }
}

/// Whether the open segment a → b passes through the interior of the box [min, max]
/// (slab method). Both end points are assumed outside or on the box.
pub(crate) fn segment_hits_box(a: [f64; 3], b: [f64; 3], min: [f64; 3], max: [f64; 3]) -> bool {
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for k in 0..3 {
        let dk = b[k] - a[k];
        if dk.abs() < 1e-300 {
            if a[k] <= min[k] || a[k] >= max[k] {
                return false;
            }
        } else {
            let inv = 1.0 / dk;
            let mut ta = (min[k] - a[k]) * inv;
            let mut tb = (max[k] - a[k]) * inv;
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 >= t1 {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_distance_reflection_and_crossing() {
        // Unit square in z = 0, fluid above.
        let f = WallFace::polygon(
            vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            [0., 0., 1.],
            FaceOwner::Polygon(0),
        );
        assert!((f.distance([0.5, 0.5, 0.3]) - 0.3).abs() < 1e-14);
        // Beyond the x = 1 edge by 0.4 and 0.3 above: distance 0.5.
        assert!((f.distance([1.4, 0.5, 0.3]) - 0.5).abs() < 1e-14);
        assert_eq!(f.reflect_point([0.2, 0.3, 0.25]), [0.2, 0.3, -0.25]);
        assert!(f.segment_crosses([0.5, 0.5, 0.1], [0.5, 0.5, -0.1]));
        assert!(!f.segment_crosses([1.5, 0.5, 0.1], [1.5, 0.5, -0.1]));
        // Free slip mirrors, no slip reverses.
        assert_eq!(f.image_velocity([1.0, 2.0, 3.0], 1.0), [1.0, 2.0, -3.0]);
        assert_eq!(f.image_velocity([1.0, 2.0, 3.0], 0.0), [-1.0, -2.0, -3.0]);
        // A wall moving at U = 0.5 along its normal: relative to it, the same maps; the mean
        // normal velocity across the face is the wall's, and water moving with the wall is
        // its own image.
        let mut moving = f.clone();
        moving.speed = 0.5;
        assert_eq!(
            moving.image_velocity([1.0, 2.0, 3.0], 1.0),
            [1.0, 2.0, -2.0]
        );
        assert_eq!(
            moving.image_velocity([1.0, 2.0, 3.0], 0.0),
            [-1.0, -2.0, -2.0]
        );
        assert_eq!(moving.image_velocity([0.0, 0.0, 0.5], 0.0), [0.0, 0.0, 0.5]);
        assert_eq!(
            moving.reflect_vector([1.0, 2.0, 3.0], 1.0),
            [1.0, 2.0, -3.0]
        );
    }

    #[test]
    fn slab_test() {
        let (mn, mx) = ([0., 0., 0.], [1., 1., 1.]);
        assert!(segment_hits_box([-1., 0.5, 0.5], [2., 0.5, 0.5], mn, mx));
        assert!(!segment_hits_box([-1., 1.5, 0.5], [2., 1.5, 0.5], mn, mx));
        assert!(!segment_hits_box([-1., 0.5, 0.5], [-0.1, 0.5, 0.5], mn, mx));
    }
}
