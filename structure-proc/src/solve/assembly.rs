//! Element tangent stiffness and internal forces of the current state, computed element-parallel
//! (rayon) into reused buffers, and their global assembly (`structure-asigauss.md` §2.6 steps 1 and 6:
//! K_t = sum T^T (K_e(D or D_ep, s) + K_G) T, R = sum T^T l B(s)^T sigma).

use crate::element::timoshenko::{
    Mat6, Mat12, Vec12, local_internal_force, local_stiffness, to_global_matrix, to_global_vector,
};
use crate::material::plasticity::elasto_plastic_d;
use crate::model::{Model, State};
use rayon::prelude::*;

/// Per-element matrices in global axes, reused between steps.
#[derive(Debug, Default)]
pub struct ElementMatrices {
    /// Tangent stiffness (material + geometric).
    pub tangent: Vec<Mat12>,
    /// Internal nodal forces.
    pub internal: Vec<Vec12>,
    /// Elastic material stiffness (for stiffness-proportional Rayleigh damping); empty when not needed.
    pub elastic: Vec<Mat12>,
}

/// Section stiffness of an element in its current plastic state: D, or D_ep at a hinge (§2.5).
fn section_stiffness(model: &Model, state: &State, e: usize) -> Mat6 {
    let member = &model.members[model.elements[e].member];
    let d = member.section.elastic_d();
    let st = &state.elems[e];
    match (st.hinge, member.yield_surface.as_ref()) {
        (Some(_), Some(ys)) => elasto_plastic_d(&d, &ys.gradient(&st.sigma)),
        _ => Mat6::from_diagonal(&nalgebra::SVector::<f64, 6>::from(d)),
    }
}

/// Computes tangent stiffness and internal forces of every element (and the elastic stiffness if
/// `with_elastic`). `geometric`: include the string geometric stiffness of the axial force.
pub fn compute_element_matrices(
    model: &Model,
    state: &State,
    geometric: bool,
    with_elastic: bool,
    out: &mut ElementMatrices,
) {
    let ne = model.elements.len();
    out.tangent.resize(ne, Mat12::zeros());
    out.internal.resize(ne, Vec12::zeros());
    out.tangent
        .par_iter_mut()
        .zip(out.internal.par_iter_mut())
        .enumerate()
        .for_each(|(e, (k, f))| {
            let st = &state.elems[e];
            let d = section_stiffness(model, state, e);
            let axial = if geometric { Some(st.sigma[0]) } else { None };
            let kl = local_stiffness(st.s, st.length, &d, axial);
            *k = to_global_matrix(&kl, &st.frame);
            let fl = local_internal_force(st.s, st.length, &st.sigma);
            *f = to_global_vector(&fl, &st.frame);
        });
    if with_elastic {
        out.elastic.resize(ne, Mat12::zeros());
        out.elastic.par_iter_mut().enumerate().for_each(|(e, k)| {
            let st = &state.elems[e];
            let member = &model.members[model.elements[e].member];
            let d = Mat6::from_diagonal(&nalgebra::SVector::<f64, 6>::from(
                member.section.elastic_d(),
            ));
            *k = to_global_matrix(&local_stiffness(st.s, st.length, &d, None), &st.frame);
        });
    } else {
        out.elastic.clear();
    }
}

/// Internal force vector R (6 per node) from the element forces.
pub fn assemble_internal_force(model: &Model, mats: &ElementMatrices, r: &mut [f64]) {
    r.iter_mut().for_each(|v| *v = 0.0);
    for (e, el) in model.elements.iter().enumerate() {
        let f = &mats.internal[e];
        for (slot, &n) in el.nodes.iter().enumerate() {
            for d in 0..6 {
                r[6 * n + d] += f[6 * slot + d];
            }
        }
    }
}

/// y += K_e x over all elements for the chosen element matrices (used for C x with C = a1 K0).
pub fn element_matvec_add(model: &Model, mats: &[Mat12], scale: f64, x: &[f64], y: &mut [f64]) {
    for (e, el) in model.elements.iter().enumerate() {
        let mut xe = Vec12::zeros();
        for (slot, &n) in el.nodes.iter().enumerate() {
            for d in 0..6 {
                xe[6 * slot + d] = x[6 * n + d];
            }
        }
        let ye = mats[e] * xe;
        for (slot, &n) in el.nodes.iter().enumerate() {
            for d in 0..6 {
                y[6 * n + d] += scale * ye[6 * slot + d];
            }
        }
    }
}
