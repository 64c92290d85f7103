//! Small dense eigenanalyses of the current configuration, for verification: natural frequencies of
//! K phi = omega^2 M phi (lumped mass with rotational inertia) and the linearised buckling load factor
//! of K0 phi = -lambda K_G(N_ref) phi (string geometric stiffness, `structure-asigauss.md` §6.3–6.4).

use crate::element::corotational::linear_increment;
use crate::element::timoshenko::{Mat6, local_stiffness, to_global_matrix};
use crate::error::StructureError;
use crate::loads::{add_gravity, add_prescribed};
use crate::structure::Structure;
use nalgebra::{DMatrix, DVector};

/// Largest number of free DOFs the dense analyses accept.
pub const DENSE_DOF_LIMIT: usize = 3000;

impl Structure {
    fn free_dofs(&self, analysis: &str) -> Result<Vec<usize>, StructureError> {
        let free: Vec<usize> = (0..6 * self.model.nodes.len())
            .filter(|&i| !self.system.is_fixed(i))
            .collect();
        if free.len() > DENSE_DOF_LIMIT {
            return Err(StructureError::TooLarge {
                analysis: analysis.into(),
                dofs: free.len(),
                limit: DENSE_DOF_LIMIT,
            });
        }
        Ok(free)
    }

    /// Dense free-DOF matrix from per-element global 12 x 12 matrices.
    fn dense_from_elements(
        &self,
        free: &[usize],
        mats: &[crate::element::timoshenko::Mat12],
    ) -> DMatrix<f64> {
        let mut map = vec![usize::MAX; 6 * self.model.nodes.len()];
        for (k, &i) in free.iter().enumerate() {
            map[i] = k;
        }
        let mut out = DMatrix::zeros(free.len(), free.len());
        for (e, el) in self.model.elements.iter().enumerate() {
            for a in 0..12 {
                let ra = map[6 * el.nodes[a / 6] + a % 6];
                if ra == usize::MAX {
                    continue;
                }
                for b in 0..12 {
                    let cb = map[6 * el.nodes[b / 6] + b % 6];
                    if cb != usize::MAX {
                        out[(ra, cb)] += mats[e][(a, b)];
                    }
                }
            }
        }
        out
    }

    fn dense_mass(&self, free: &[usize]) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(free.len(), free.len());
        for (r, &i) in free.iter().enumerate() {
            for (c, &j) in free.iter().enumerate() {
                if i / 6 != j / 6 {
                    continue;
                }
                let k = i / 6;
                let (di, dj) = (i % 6, j % 6);
                out[(r, c)] = if di < 3 && dj < 3 {
                    if di == dj {
                        self.model.nodes[k].mass
                    } else {
                        0.0
                    }
                } else if di >= 3 && dj >= 3 {
                    self.rot_inertia[k][(di - 3, dj - 3)]
                } else {
                    0.0
                };
            }
        }
        out
    }

    /// The `count` lowest natural circular frequencies, rad/s, of the current configuration (tangent
    /// stiffness, lumped mass). Rigid-body modes of free pieces appear as (near-)zero values.
    pub fn natural_frequencies_rad_s(&self, count: usize) -> Result<Vec<f64>, StructureError> {
        let free = self.free_dofs("natural frequencies")?;
        let k = self.dense_from_elements(&free, &self.mats.tangent);
        let m = self.dense_mass(&free);
        let chol = m.cholesky().ok_or_else(|| StructureError::Mechanism {
            load_factor: 0.0,
            reason: "lumped mass matrix not positive definite".into(),
        })?;
        let linv = chol
            .l()
            .try_inverse()
            .expect("triangular factor of an SPD matrix is invertible");
        let a = &linv * k * linv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let mut ev: Vec<f64> = a
            .symmetric_eigenvalues()
            .iter()
            .map(|&l| l.max(0.0).sqrt())
            .collect();
        ev.sort_by(f64::total_cmp);
        ev.truncate(count);
        Ok(ev)
    }

    /// Linearised buckling load factor of the reference load (self-weight + prescribed loads at factor 1,
    /// histories ignored): axial forces from a linear elastic solve, then the smallest positive lambda of
    /// K0 phi = -lambda K_G phi.
    pub fn linear_buckling_load_factor(&self) -> Result<f64, StructureError> {
        let free = self.free_dofs("linear buckling")?;
        let ne = self.model.elements.len();
        let mut k0 = Vec::with_capacity(ne);
        for (e, el) in self.model.elements.iter().enumerate() {
            let st = &self.state.elems[e];
            let d = Mat6::from_diagonal(&nalgebra::SVector::<f64, 6>::from(
                self.model.members[el.member].section.elastic_d(),
            ));
            k0.push(to_global_matrix(
                &local_stiffness(st.s, st.length, &d, None),
                &st.frame,
            ));
        }
        let kd = self.dense_from_elements(&free, &k0);
        let mut f = vec![0.0; 6 * self.model.nodes.len()];
        add_gravity(&self.model, &self.gravity, &mut f);
        add_prescribed(&self.model, &self.prescribed, 0.0, Some(1.0), &mut f);
        let fv = DVector::from_iterator(free.len(), free.iter().map(|&i| f[i]));
        let chol = kd
            .clone()
            .cholesky()
            .ok_or_else(|| StructureError::Mechanism {
                load_factor: 0.0,
                reason: "elastic stiffness not positive definite (unsupported rigid-body mode)"
                    .into(),
            })?;
        let u_free = chol.solve(&fv);
        let mut u = vec![0.0; 6 * self.model.nodes.len()];
        for (k, &i) in free.iter().enumerate() {
            u[i] = u_free[k];
        }
        let zero = Mat6::zeros();
        let mut kg = Vec::with_capacity(ne);
        for (e, el) in self.model.elements.iter().enumerate() {
            let st = &self.state.elems[e];
            let mut du = [0.0; 12];
            for (slot, &n) in el.nodes.iter().enumerate() {
                du[6 * slot..6 * slot + 6].copy_from_slice(&u[6 * n..6 * n + 6]);
            }
            let eps = linear_increment(&du, &st.frame, st.length).axial;
            let axial = self.model.members[el.member].section.elastic_d()[0] * eps;
            kg.push(to_global_matrix(
                &local_stiffness(st.s, st.length, &zero, Some(axial)),
                &st.frame,
            ));
        }
        let g = self.dense_from_elements(&free, &kg);
        let linv = chol
            .l()
            .try_inverse()
            .expect("triangular factor of an SPD matrix is invertible");
        let a = &linv * (-g) * linv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let mu_max = a
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        if mu_max <= 0.0 {
            return Err(StructureError::Mechanism {
                load_factor: f64::INFINITY,
                reason: "the reference load puts no member in compression: no buckling".into(),
            });
        }
        Ok(1.0 / mu_max)
    }
}
