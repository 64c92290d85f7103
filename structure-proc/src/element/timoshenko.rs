//! The linear Timoshenko beam element with one integration point at s (`structure-asigauss.md` §2.1):
//! strain-displacement matrix B(s), stiffness l B^T D B, internal force l B^T sigma, the string
//! geometric stiffness (§2.6 step 2), and the rotation of element matrices to global axes.
//!
//! Local DOF order: [u_x1, u_y1, u_z1, th_x1, th_y1, th_z1, u_x2, ..., th_z2] with z' the element axis.
//! Generalized strains e = (eps_zz, gamma_xz, gamma_yz, chi_x, chi_y, chi_z); section forces
//! sigma = (N, Q_x, Q_y, M_x, M_y, M_z).

use nalgebra::{Matrix3, SMatrix, SVector};

/// 6 x 12 strain-displacement matrix.
pub type BMatrix = SMatrix<f64, 6, 12>;
/// 12 x 12 element matrix.
pub type Mat12 = SMatrix<f64, 12, 12>;
/// 12-vector of element nodal quantities.
pub type Vec12 = SVector<f64, 12>;
/// 6 x 6 section stiffness.
pub type Mat6 = SMatrix<f64, 6, 6>;

/// B(s) of `structure-asigauss.md` §2.1 (table "B(s) (6x12)"), N1 = (1 - s)/2, N2 = (1 + s)/2.
pub fn b_matrix(s: f64, l: f64) -> BMatrix {
    let n1 = 0.5 * (1.0 - s);
    let n2 = 0.5 * (1.0 + s);
    let il = 1.0 / l;
    let mut b = BMatrix::zeros();
    // eps_zz
    b[(0, 2)] = -il;
    b[(0, 8)] = il;
    // gamma_xz = (u_x2 - u_x1)/l - (N1 th_y1 + N2 th_y2)
    b[(1, 0)] = -il;
    b[(1, 6)] = il;
    b[(1, 4)] = -n1;
    b[(1, 10)] = -n2;
    // gamma_yz = (u_y2 - u_y1)/l + (N1 th_x1 + N2 th_x2)
    b[(2, 1)] = -il;
    b[(2, 7)] = il;
    b[(2, 3)] = n1;
    b[(2, 9)] = n2;
    // chi_x, chi_y, chi_z
    b[(3, 3)] = -il;
    b[(3, 9)] = il;
    b[(4, 4)] = -il;
    b[(4, 10)] = il;
    b[(5, 5)] = -il;
    b[(5, 11)] = il;
    b
}

/// Nonzeros of the rows of B(s): (column, value), at most four per row (same content as [`b_matrix`]).
fn b_rows(s: f64, l: f64) -> [[(usize, f64); 4]; 6] {
    let n1 = 0.5 * (1.0 - s);
    let n2 = 0.5 * (1.0 + s);
    let il = 1.0 / l;
    [
        [(2, -il), (8, il), (0, 0.0), (0, 0.0)],
        [(0, -il), (6, il), (4, -n1), (10, -n2)],
        [(1, -il), (7, il), (3, n1), (9, n2)],
        [(3, -il), (9, il), (0, 0.0), (0, 0.0)],
        [(4, -il), (10, il), (0, 0.0), (0, 0.0)],
        [(5, -il), (11, il), (0, 0.0), (0, 0.0)],
    ]
}

/// Local stiffness K_e = l B(s)^T D B(s) (one-point rule, weight 2, Jacobian l/2; §2.1), plus the string
/// geometric stiffness (N/l) [[1,-1],[-1,1]] on each transverse translation pair (§2.6 step 2) when
/// `axial_force` is given. Computed from the nonzeros of B (at most 4 per row) and of D.
pub fn local_stiffness(s: f64, l: f64, d: &Mat6, axial_force: Option<f64>) -> Mat12 {
    let rows = b_rows(s, l);
    let mut k = Mat12::zeros();
    for i in 0..6 {
        for j in 0..6 {
            let dij = d[(i, j)] * l;
            if dij == 0.0 {
                continue;
            }
            for &(a, ba) in &rows[i] {
                if ba == 0.0 {
                    continue;
                }
                for &(b, bb) in &rows[j] {
                    k[(a, b)] += ba * dij * bb;
                }
            }
        }
    }
    if let Some(n) = axial_force {
        let g = n / l;
        for dof in [0usize, 1] {
            k[(dof, dof)] += g;
            k[(dof + 6, dof + 6)] += g;
            k[(dof, dof + 6)] -= g;
            k[(dof + 6, dof)] -= g;
        }
    }
    k
}

/// Local internal nodal forces f_int = l B(s)^T sigma (§2.1).
pub fn local_internal_force(s: f64, l: f64, sigma: &[f64; 6]) -> Vec12 {
    let n1 = 0.5 * (1.0 - s);
    let n2 = 0.5 * (1.0 + s);
    let [n, qx, qy, mx, my, mz] = *sigma;
    let mut f = Vec12::zeros();
    f[0] = -qx;
    f[1] = -qy;
    f[2] = -n;
    f[3] = l * n1 * qy - mx;
    f[4] = -l * n1 * qx - my;
    f[5] = -mz;
    f[6] = qx;
    f[7] = qy;
    f[8] = n;
    f[9] = l * n2 * qy + mx;
    f[10] = -l * n2 * qx + my;
    f[11] = mz;
    f
}

/// Rotates a local element matrix to global axes: K_g = T^T K_l T with T = blockdiag(E^T, E^T, E^T, E^T),
/// where the columns of `frame` are e_x', e_y', e_z' in global components.
pub fn to_global_matrix(k_local: &Mat12, frame: &Matrix3<f64>) -> Mat12 {
    let mut out = Mat12::zeros();
    let et = frame.transpose();
    for a in 0..4 {
        for b in 0..4 {
            let blk: Matrix3<f64> = k_local.fixed_view::<3, 3>(3 * a, 3 * b).into_owned();
            if blk.iter().all(|&v| v == 0.0) {
                continue;
            }
            let g = frame * blk * et;
            out.fixed_view_mut::<3, 3>(3 * a, 3 * b).copy_from(&g);
        }
    }
    out
}

/// Rotates a local element vector to global axes.
pub fn to_global_vector(f_local: &Vec12, frame: &Matrix3<f64>) -> Vec12 {
    let mut out = Vec12::zeros();
    for a in 0..4 {
        let v = frame * f_local.fixed_rows::<3>(3 * a);
        out.fixed_rows_mut::<3>(3 * a).copy_from(&v);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diag(d: [f64; 6]) -> Mat6 {
        Mat6::from_diagonal(&SVector::<f64, 6>::from(d))
    }

    /// The sparse product equals the dense l B^T D B for a full D.
    #[test]
    fn sparse_stiffness_equals_dense_product() {
        let mut d = Mat6::zeros();
        for i in 0..6 {
            for j in 0..6 {
                d[(i, j)] = 1.0 / (1.0 + (i + 2 * j) as f64) + if i == j { 3.0 } else { 0.0 };
            }
        }
        let (s, l) = (0.3, 0.7);
        let b = b_matrix(s, l);
        let dense = b.transpose() * d * b * l;
        assert!((local_stiffness(s, l, &d, None) - dense).norm() < 1e-13 * dense.norm());
    }

    /// The element has exactly six zero-energy modes (the rigid-body modes): rank 12 - 6 = 6
    /// (`structure-asigauss.md` §2.1 "Rank check"), for any integration point s.
    #[test]
    fn stiffness_has_exactly_six_rigid_modes() {
        let d = diag([3.0, 1.0, 1.2, 2.0, 2.5, 0.7]);
        for s in [-1.0, -0.1547, 0.0, 0.6, 1.0] {
            let k = local_stiffness(s, 0.7, &d, None);
            let eig = k.symmetric_eigen();
            let mut ev: Vec<f64> = eig.eigenvalues.iter().map(|x| x.abs()).collect();
            ev.sort_by(f64::total_cmp);
            let max = ev[11];
            assert!(ev[5] < 1e-12 * max, "s={s}: {ev:?}");
            assert!(ev[6] > 1e-6 * max, "s={s}: {ev:?}");
        }
    }

    /// Rigid translations and rotations produce no strain (B u = 0), and f_int = l B^T sigma is
    /// self-equilibrated (zero resultant force and moment), checked against the closed form.
    #[test]
    fn rigid_modes_strain_free_and_internal_force_equilibrated() {
        let l = 1.3;
        let s = 0.3;
        let b = b_matrix(s, l);
        // Rigid rotation omega about an arbitrary axis; node 1 at origin, node 2 at (0, 0, l).
        let w = nalgebra::Vector3::new(0.2, -0.4, 0.7);
        let x2 = nalgebra::Vector3::new(0.0, 0.0, l);
        let u2 = w.cross(&x2);
        let mut u = Vec12::zeros();
        u.fixed_rows_mut::<3>(3).copy_from(&w);
        u.fixed_rows_mut::<3>(6).copy_from(&u2);
        u.fixed_rows_mut::<3>(9).copy_from(&w);
        assert!((b * u).norm() < 1e-15);
        let sigma = [1.0, 2.0, -3.0, 0.5, -0.25, 0.125];
        let f = local_internal_force(s, l, &sigma);
        let f_ref = b.transpose() * SVector::<f64, 6>::from(sigma) * l;
        assert!((f - f_ref).norm() < 1e-14);
        let force: nalgebra::Vector3<f64> = f.fixed_rows::<3>(0) + f.fixed_rows::<3>(6);
        let moment: nalgebra::Vector3<f64> = f.fixed_rows::<3>(3)
            + f.fixed_rows::<3>(9)
            + x2.cross(&f.fixed_rows::<3>(6).into_owned());
        assert!(force.norm() < 1e-14 && moment.norm() < 1e-14);
    }
}
