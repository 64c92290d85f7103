//! Small symmetric 3×3 algebra for moment matrices (paper eq. (10)): closed-form eigenvalues
//! (trigonometric method, Smith 1961, Commun. ACM 4:168) and inverse.

/// Symmetric 3×3 matrix stored as [xx, yy, zz, xy, xz, yz].
pub type Sym3 = [f64; 6];

/// Adds s · a ⊗ a to `m`.
#[inline(always)]
pub fn add_outer(m: &mut Sym3, a: [f64; 3], s: f64) {
    m[0] += s * a[0] * a[0];
    m[1] += s * a[1] * a[1];
    m[2] += s * a[2] * a[2];
    m[3] += s * a[0] * a[1];
    m[4] += s * a[0] * a[2];
    m[5] += s * a[1] * a[2];
}

/// Smallest eigenvalue of a symmetric 3×3 matrix (Smith 1961).
pub fn min_eigenvalue(m: &Sym3) -> f64 {
    let [a00, a11, a22, a01, a02, a12] = *m;
    let p1 = a01 * a01 + a02 * a02 + a12 * a12;
    let q = (a00 + a11 + a22) / 3.0;
    let (b00, b11, b22) = (a00 - q, a11 - q, a22 - q);
    let p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p <= 1e-300 || p <= 1e-14 * q.abs() {
        return q;
    }
    let inv_p = 1.0 / p;
    let (c00, c11, c22) = (b00 * inv_p, b11 * inv_p, b22 * inv_p);
    let (c01, c02, c12) = (a01 * inv_p, a02 * inv_p, a12 * inv_p);
    let det = c00 * (c11 * c22 - c12 * c12) - c01 * (c01 * c22 - c12 * c02)
        + c02 * (c01 * c12 - c11 * c02);
    let r = (0.5 * det).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos()
}

/// Unit eigenvector of the symmetric matrix `m` for its eigenvalue `lambda` (the largest cross
/// product of two rows of m − λI), or `None` when the eigenvalue is degenerate.
pub fn eigenvector(m: &Sym3, lambda: f64) -> Option<[f64; 3]> {
    let r0 = [m[0] - lambda, m[3], m[4]];
    let r1 = [m[3], m[1] - lambda, m[5]];
    let r2 = [m[4], m[5], m[2] - lambda];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let cands = [cross(r0, r1), cross(r0, r2), cross(r1, r2)];
    let best = cands
        .iter()
        .copied()
        .max_by(|a, b| norm2(*a).total_cmp(&norm2(*b)))?;
    let n = norm2(best).sqrt();
    let scale = (m[0].abs() + m[1].abs() + m[2].abs()).max(1e-300);
    if n.is_nan() || n <= 1e-6 * scale * scale {
        return None;
    }
    Some([best[0] / n, best[1] / n, best[2] / n])
}

/// Determinant.
#[inline]
pub fn det(m: &Sym3) -> f64 {
    let [a, b, c, d, e, f] = *m;
    a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e)
}

/// m · v.
#[inline(always)]
pub fn mul(m: &Sym3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[3] * v[1] + m[4] * v[2],
        m[3] * v[0] + m[1] * v[1] + m[5] * v[2],
        m[4] * v[0] + m[5] * v[1] + m[2] * v[2],
    ]
}

/// Inverse, or `None` when |det| is below `min_det`.
pub fn inverse(m: &Sym3, min_det: f64) -> Option<Sym3> {
    let [a, b, c, d, e, f] = *m;
    let dt = det(m);
    if dt.is_nan() || dt.abs() <= min_det {
        return None;
    }
    let inv = 1.0 / dt;
    Some([
        (b * c - f * f) * inv,
        (a * c - e * e) * inv,
        (a * b - d * d) * inv,
        (e * f - d * c) * inv,
        (d * f - b * e) * inv,
        (d * e - a * f) * inv,
    ])
}

/// Small 3-vector helpers.
#[inline(always)]
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// a + s b.
#[inline(always)]
pub fn axpy(a: [f64; 3], s: f64, b: [f64; 3]) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
/// a · b.
#[inline(always)]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// |a|².
#[inline(always)]
pub fn norm2(a: [f64; 3]) -> f64 {
    dot(a, a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// Reference: nalgebra's iterative symmetric eigen-solver (not our code), on random and
    /// degenerate matrices. Tolerance 1e-10 relative to the spectral scale.
    #[test]
    fn smith_min_eigenvalue_matches_nalgebra() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut cases: Vec<Sym3> = (0..500)
            .map(|_| [rnd(), rnd(), rnd(), rnd(), rnd(), rnd()])
            .collect();
        cases.push([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        cases.push([0.4908, 0.7798, 0.7798, 0.0, 0.0, 0.0]);
        cases.push([2.0, 2.0, 1.0, 1.0, 0.0, 0.0]);
        for m in cases {
            let a = Matrix3::new(m[0], m[3], m[4], m[3], m[1], m[5], m[4], m[5], m[2]);
            let ev = a.symmetric_eigenvalues();
            let reference = ev.min();
            let scale = ev.abs().max().max(1.0);
            let got = min_eigenvalue(&m);
            assert!(
                (got - reference).abs() < 1e-10 * scale,
                "{m:?}: {got} vs {reference}"
            );
            let se = a.symmetric_eigen();
            let (k, _) = se
                .eigenvalues
                .iter()
                .enumerate()
                .min_by(|x, y| x.1.total_cmp(y.1))
                .unwrap();
            let gap = se
                .eigenvalues
                .iter()
                .enumerate()
                .filter(|(q, _)| *q != k)
                .map(|(_, e)| (e - reference).abs())
                .fold(f64::INFINITY, f64::min);
            if gap > 1e-3 * scale {
                let e = eigenvector(&m, got).unwrap();
                let r = se.eigenvectors.column(k);
                let c = (e[0] * r[0] + e[1] * r[1] + e[2] * r[2]).abs();
                assert!((c - 1.0).abs() < 1e-6, "{m:?}: eigenvector {e:?} vs {r:?}");
            }
            if let Some(inv) = inverse(&m, 1e-12) {
                let ai = a.try_inverse().unwrap();
                let v = [0.3, -0.2, 0.9];
                let x = mul(&inv, v);
                let y = ai * nalgebra::Vector3::new(v[0], v[1], v[2]);
                for k in 0..3 {
                    assert!((x[k] - y[k]).abs() < 1e-8 * y.norm().max(1.0));
                }
            }
        }
    }
}
