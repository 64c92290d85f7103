//! Updated-Lagrangian strain increments of one element with co-rotated element axes
//! (`structure-asigauss.md` §2.6 steps 3–5).
//!
//! The element frame follows the chord (e_z' = (x2 - x1)/|x2 - x1|) and the mean twist of the two nodal
//! triads. The deformational nodal rotations are the nodal rotation increments with the frame's rigid
//! rotation removed, theta_d,i = log(R_i,inc E_inc^T), expressed in the new element axes. The
//! axial increment is the actual length change (§2.6 step 3), so a rigid motion of any size gives exactly
//! zero strain. To first order the increments equal B(s) du of §2.1 (the chord rotation removes the
//! transverse translations: gamma_xz = -(N1 theta_d,y1 + N2 theta_d,y2), etc.), so the tangent
//! l B^T D B is consistent with them.

use crate::element::rotation::log_map;
use nalgebra::{Matrix3, Vector3};

/// New element axes and length, and what the generalized strain increment of a step is made of.
#[derive(Debug, Clone, Copy, Default)]
pub struct FrameUpdate {
    /// Columns e_x', e_y', e_z' (global components).
    pub frame: Matrix3<f64>,
    /// Current length, m.
    pub length: f64,
    /// Length at the start of the step, m.
    pub old_length: f64,
    /// Axial strain increment.
    pub axial: f64,
    /// Translational parts of the shear-strain increments (d u_x / l, d u_y / l; zero in the co-rotated
    /// frame, where the chord carries no transverse displacement).
    pub shear_base: [f64; 2],
    /// Nodal rotation increments in element axes (deformational ones in the co-rotational update).
    pub rot: [Vector3<f64>; 2],
}

impl FrameUpdate {
    /// (d eps_zz, d gamma_xz, d gamma_yz, d chi_x, d chi_y, d chi_z) with the integration point at `s`
    /// (only the shear strains depend on s, §2.1).
    pub fn dstrain(&self, s: f64) -> [f64; 6] {
        let n1 = 0.5 * (1.0 - s);
        let n2 = 0.5 * (1.0 + s);
        let [t1, t2] = self.rot;
        let l = self.old_length;
        [
            self.axial,
            self.shear_base[0] - (n1 * t1.y + n2 * t2.y),
            self.shear_base[1] + (n1 * t1.x + n2 * t2.x),
            (t2.x - t1.x) / l,
            (t2.y - t1.y) / l,
            (t2.z - t1.z) / l,
        ]
    }
}

/// Builds an orthonormal frame with e_z' = `axis` and e_x' the projection of `x_ref` normal to it.
/// Returns `None` when `x_ref` is (nearly) parallel to the axis.
pub fn frame_from_axis(axis: &Vector3<f64>, x_ref: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let ez = axis.normalize();
    let ex = x_ref - ez * ez.dot(x_ref);
    let n = ex.norm();
    if n < 1e-9 * x_ref.norm().max(f64::MIN_POSITIVE) {
        return None;
    }
    let ex = ex / n;
    let ey = ez.cross(&ex);
    Some(Matrix3::from_columns(&[ex, ey, ez]))
}

/// Co-rotational increment (geometric nonlinearity on).
///
/// `x1`, `x2`: new node positions; `old_frame`, `old_length`: at the start of the step; `r1_inc`,
/// `r2_inc`: nodal rotation increments of the step.
pub fn corotational_increment(
    x1: &Vector3<f64>,
    x2: &Vector3<f64>,
    old_frame: &Matrix3<f64>,
    old_length: f64,
    r1_inc: &Matrix3<f64>,
    r2_inc: &Matrix3<f64>,
) -> FrameUpdate {
    let chord = x2 - x1;
    let length = chord.norm();
    let ez = chord / length;
    let ex_old = old_frame.column(0).into_owned();
    let ex_cand = (r1_inc * ex_old + r2_inc * ex_old) * 0.5;
    let frame = frame_from_axis(&ez, &ex_cand).unwrap_or_else(|| {
        // Degenerate twist average: rotate the old frame by the smallest rotation taking the old axis to
        // the new one.
        let ez_old = old_frame.column(2).into_owned();
        let w = ez_old.cross(&ez);
        let ang = w.norm().atan2(ez_old.dot(&ez));
        let rot = if w.norm() > 0.0 {
            crate::element::rotation::exp_map(&(w.normalize() * ang))
        } else {
            Matrix3::identity()
        };
        rot * old_frame
    });
    let e_inc = frame * old_frame.transpose();
    let td1 = frame.transpose() * log_map(&(r1_inc * e_inc.transpose()));
    let td2 = frame.transpose() * log_map(&(r2_inc * e_inc.transpose()));
    FrameUpdate {
        frame,
        length,
        old_length,
        axial: (length - old_length) / old_length,
        shear_base: [0.0, 0.0],
        rot: [td1, td2],
    }
}

/// Small-displacement increment (geometric nonlinearity off): fixed axes and length, d e = B(s) du_local.
pub fn linear_increment(du: &[f64; 12], frame: &Matrix3<f64>, length: f64) -> FrameUpdate {
    let et = frame.transpose();
    let mut ul = [0.0; 12];
    for a in 0..4 {
        let v = et * Vector3::new(du[3 * a], du[3 * a + 1], du[3 * a + 2]);
        ul[3 * a] = v.x;
        ul[3 * a + 1] = v.y;
        ul[3 * a + 2] = v.z;
    }
    let il = 1.0 / length;
    FrameUpdate {
        frame: *frame,
        length,
        old_length: length,
        axial: (ul[8] - ul[2]) * il,
        shear_base: [(ul[6] - ul[0]) * il, (ul[7] - ul[1]) * il],
        rot: [
            Vector3::new(ul[3], ul[4], ul[5]),
            Vector3::new(ul[9], ul[10], ul[11]),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::rotation::exp_map;

    fn setup() -> (Vector3<f64>, Vector3<f64>, Matrix3<f64>) {
        let x1 = Vector3::new(0.1, -0.2, 0.3);
        let x2 = Vector3::new(0.5, 0.4, 1.1);
        let f = frame_from_axis(&(x2 - x1), &Vector3::new(1.0, 0.0, 0.0)).unwrap();
        (x1, x2, f)
    }

    /// A finite rigid rotation (0.8 rad) plus translation produces zero strain (objectivity, §2.6).
    #[test]
    fn finite_rigid_motion_is_strain_free() {
        let (x1, x2, f) = setup();
        let l = (x2 - x1).norm();
        let r = exp_map(&Vector3::new(0.3, -0.5, 0.6));
        let t = Vector3::new(2.0, 1.0, -3.0);
        let up = corotational_increment(&(r * x1 + t), &(r * x2 + t), &f, l, &r, &r);
        let de = up.dstrain(0.3);
        assert!(de.iter().all(|e| e.abs() < 1e-14), "{de:?}");
        assert!((up.frame - r * f).norm() < 1e-14);
    }

    /// For a small deformation the co-rotational increment equals B(s) du of the linear element.
    #[test]
    fn small_increment_matches_linear_b_matrix() {
        let (x1, x2, f) = setup();
        let l = (x2 - x1).norm();
        let eps = 1e-7;
        let du: [f64; 12] = [
            0.3, -0.2, 0.5, 0.7, -0.1, 0.4, -0.6, 0.2, 0.1, -0.3, 0.8, 0.2,
        ]
        .map(|v| v * eps);
        let s = -0.4;
        let lin = linear_increment(&du, &f, l).dstrain(s);
        let d1 = Vector3::new(du[0], du[1], du[2]);
        let d2 = Vector3::new(du[6], du[7], du[8]);
        let r1 = exp_map(&Vector3::new(du[3], du[4], du[5]));
        let r2 = exp_map(&Vector3::new(du[9], du[10], du[11]));
        let co = corotational_increment(&(x1 + d1), &(x2 + d2), &f, l, &r1, &r2).dstrain(s);
        for k in 0..6 {
            assert!(
                (co[k] - lin[k]).abs() < 1e-5 * eps,
                "k={k}: {:?} vs {:?}",
                co,
                lin
            );
        }
    }
}
