//! Finite rotations: exponential and logarithm of rotation vectors (Rodrigues' formula), used for the
//! nodal triads and the co-rotated element frames of the updated-Lagrangian step
//! (`structure-asigauss.md` §2.6 step 5).

use nalgebra::{Matrix3, Vector3};

/// Skew-symmetric matrix `[v]x` with `[v]x w = v x w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation matrix `exp([theta]x)` of a rotation vector (Rodrigues' formula; series near zero).
pub fn exp_map(theta: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = theta.norm_squared();
    let k = skew(theta);
    let (a, b) = if t2 < 1e-8 {
        // sin t / t and (1 - cos t) / t^2 by their Taylor series (error < 1e-17 here).
        (
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
        )
    } else {
        let t = t2.sqrt();
        (t.sin() / t, (1.0 - t.cos()) / t2)
    };
    Matrix3::identity() + k * a + k * k * b
}

/// Rotation vector of a rotation matrix (inverse of [`exp_map`] for angles below pi).
pub fn log_map(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let cos = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin = 0.5 * w.norm();
    let angle = sin.atan2(cos);
    if angle < 1e-6 {
        // theta / (2 sin theta) ~ 1/2 + theta^2 / 12
        return w * (0.5 + angle * angle / 12.0);
    }
    if std::f64::consts::PI - angle < 1e-6 {
        // Near pi: axis from the symmetric part R + I = 2 n n^T (+ O(pi - angle)).
        let s = (r + Matrix3::identity()) * 0.5;
        let mut k = 0;
        for i in 1..3 {
            if s[(i, i)] > s[(k, k)] {
                k = i;
            }
        }
        let mut n = s.column(k).into_owned();
        n /= n.norm();
        if n.dot(&w) < 0.0 {
            n = -n;
        }
        return n * angle;
    }
    w * (angle / (2.0 * sin))
}

/// Closest rotation matrix (re-orthonormalisation by Gram-Schmidt of the columns), against round-off
/// drift of triads updated over many steps.
pub fn orthonormalize(r: &Matrix3<f64>) -> Matrix3<f64> {
    let c0 = r.column(0).normalize();
    let c1 = (r.column(1) - c0 * c0.dot(&r.column(1))).normalize();
    let c2 = c0.cross(&c1);
    Matrix3::from_columns(&[c0, c1, c2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_log_round_trip_and_orthogonality() {
        for v in [
            Vector3::new(1e-9, -2e-9, 3e-10),
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(0.0, 3.1, 0.0),
            Vector3::new(1.0, 1.0, 1.0) * (std::f64::consts::PI / 3f64.sqrt() - 1e-8),
        ] {
            let r = exp_map(&v);
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
            let back = log_map(&r);
            assert!(
                (back - v).norm() < 1e-7 * (1.0 + v.norm()),
                "{v:?} -> {back:?}"
            );
        }
        // Rotation of e_x by pi/2 about z gives e_y.
        let r = exp_map(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
    }
}
