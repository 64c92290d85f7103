//! Advancing the state by a displacement increment: node positions and triads, element axes, section
//! forces (elastic, elasto-plastic or unloading), and the plastic-hinge bookkeeping with the ASI-Gauss
//! integration-point shifts (`structure-asigauss.md` §2.5 "Hinge detection and bookkeeping", §2.6,
//! §2.7 "update sigma, geometry").

use crate::element::asi_gauss::{HingeEnd, forces_at, integration_point};
use crate::element::corotational::{FrameUpdate, corotational_increment, linear_increment};
use crate::element::rotation::{exp_map, orthonormalize};
use crate::material::plasticity::{plastic_increment, plastic_multiplier_numerator};
use crate::model::{ElementState, Model, State};
use crate::params::AsiGaussParams;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// Reusable buffers of [`advance`].
#[derive(Debug, Default)]
pub struct UpdateScratch {
    rot_inc: Vec<Matrix3<f64>>,
    owner: Vec<Option<usize>>,
    candidates: Vec<(f64, usize, HingeEnd)>,
    formed: Vec<usize>,
    /// Per element: its hinge unloaded in the last [`advance`].
    pub unloaded: Vec<bool>,
    updates: Vec<FrameUpdate>,
    s_inc: Vec<f64>,
}

/// What changed in the plastic state during one update.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HingeChanges {
    /// Hinges that formed.
    pub formed: usize,
    /// Hinges that unloaded (returned to elastic).
    pub unloaded: usize,
}

/// Advances `from` by the increment `du` (6 per node: translation and rotation vector, global axes) into
/// `to` (which must have the same sizes).
///
/// Hinges that unload in this increment (d lambda < 0, §2.5) are elastic for the whole increment: their
/// integration points (and their partners') return to the elastic ASI-Gauss positions before the
/// increment is applied (with the transfer of the stored forces), so the unloading increment sees the
/// elastic ASI-Gauss stiffness.
pub fn advance(
    model: &Model,
    params: &AsiGaussParams,
    from: &State,
    du: &[f64],
    to: &mut State,
    scratch: &mut UpdateScratch,
) -> HingeChanges {
    let nn = model.nodes.len();
    let ne = model.elements.len();
    scratch.rot_inc.clear();
    scratch.rot_inc.resize(nn, Matrix3::identity());
    for i in 0..nn {
        let d = &du[6 * i..6 * i + 6];
        let r = exp_map(&Vector3::new(d[3], d[4], d[5]));
        to.nodes[i].pos = from.nodes[i].pos + Vector3::new(d[0], d[1], d[2]);
        to.nodes[i].triad = orthonormalize(&(r * from.nodes[i].triad));
        scratch.rot_inc[i] = r;
    }
    // pass 1: element geometry and the unloading test with the integration point of the step start
    let rot_inc = &scratch.rot_inc;
    let geometric = params.geometric_nonlinearity;
    let nodes = &to.nodes;
    scratch.updates.resize(ne, FrameUpdate::default());
    scratch.unloaded.clear();
    scratch.unloaded.resize(ne, false);
    scratch
        .updates
        .par_iter_mut()
        .zip(scratch.unloaded.par_iter_mut())
        .enumerate()
        .for_each(|(e, (up, unloaded))| {
            let el = &model.elements[e];
            let old = &from.elems[e];
            let [a, b] = el.nodes;
            *up = if geometric {
                corotational_increment(
                    &nodes[a].pos,
                    &nodes[b].pos,
                    &old.frame,
                    old.length,
                    &rot_inc[a],
                    &rot_inc[b],
                )
            } else {
                let mut d12 = [0.0; 12];
                d12[..6].copy_from_slice(&du[6 * a..6 * a + 6]);
                d12[6..].copy_from_slice(&du[6 * b..6 * b + 6]);
                linear_increment(&d12, &old.frame, old.length)
            };
            let member = &model.members[el.member];
            if let (Some(_), Some(ys)) = (old.hinge, member.yield_surface.as_ref()) {
                let phi = ys.gradient(&old.sigma);
                *unloaded = plastic_multiplier_numerator(
                    &member.section.elastic_d(),
                    &phi,
                    &up.dstrain(old.s),
                ) < 0.0;
            }
        });
    // integration points of this increment
    scratch.s_inc.clear();
    let hinge_after = |e: usize| {
        if scratch.unloaded[e] {
            None
        } else {
            from.elems[e].hinge
        }
    };
    for (e, el) in model.elements.iter().enumerate() {
        scratch.s_inc.push(integration_point(
            el.role,
            hinge_after(e),
            hinge_after(el.partner).is_some(),
        ));
    }
    // pass 2: section forces (elastic, or elasto-plastic at a hinge with the return to the surface)
    let (updates, unloaded, s_inc) = (&scratch.updates, &scratch.unloaded, &scratch.s_inc);
    to.elems.par_iter_mut().enumerate().for_each(|(e, out)| {
        let el = &model.elements[e];
        let member = &model.members[el.member];
        let old = &from.elems[e];
        let up = &updates[e];
        let hinge = if unloaded[e] { None } else { old.hinge };
        let s = s_inc[e];
        let mut sigma = if s != old.s {
            forces_at(&old.sigma, -old.s, old.length, -s)
        } else {
            old.sigma
        };
        let de = up.dstrain(s);
        let d = member.section.elastic_d();
        match (hinge, member.yield_surface.as_ref()) {
            (Some(_), Some(ys)) => {
                let ds = plastic_increment(&d, &ys.gradient(&sigma), &de);
                for k in 0..6 {
                    sigma[k] += ds[k];
                }
                ys.return_to_surface(&mut sigma);
            }
            _ => {
                for k in 0..6 {
                    sigma[k] += d[k] * de[k];
                }
            }
        }
        let mut strain = old.strain;
        for k in 0..6 {
            strain[k] += de[k];
        }
        *out = ElementState {
            frame: up.frame,
            length: up.length,
            sigma,
            strain,
            hinge: if member.yield_surface.is_some() {
                hinge
            } else {
                None
            },
            s,
        };
    });
    let unloaded = scratch.unloaded.iter().filter(|&&u| u).count();
    let formed = update_hinges(model, to, scratch);
    HingeChanges { formed, unloaded }
}

/// Hinge formation with single-element ownership per node, integration-point shifts with the transfer
/// of section forces, and the return of new hinges to the yield surface (`structure-asigauss.md` §2.3,
/// §2.5). Returns the number of hinges formed.
pub fn update_hinges(model: &Model, state: &mut State, scratch: &mut UpdateScratch) -> usize {
    scratch.owner.clear();
    scratch.owner.resize(model.nodes.len(), None);
    for (e, st) in state.elems.iter().enumerate() {
        if let Some(h) = st.hinge {
            scratch.owner[model.elements[e].nodes[h.node_slot()]] = Some(e);
        }
    }
    scratch.candidates.clear();
    for (e, st) in state.elems.iter().enumerate() {
        if st.hinge.is_some() {
            continue;
        }
        let el = &model.elements[e];
        let Some(ys) = model.members[el.member].yield_surface.as_ref() else {
            continue;
        };
        let r = -st.s;
        let f1 = ys.f(&forces_at(&st.sigma, r, st.length, -1.0));
        let f2 = ys.f(&forces_at(&st.sigma, r, st.length, 1.0));
        if f1 >= 0.0 {
            scratch.candidates.push((f1, e, HingeEnd::Node1));
        }
        if f2 >= 0.0 {
            scratch.candidates.push((f2, e, HingeEnd::Node2));
        }
    }
    // Largest yield-function value first: that section claims the node.
    scratch
        .candidates
        .sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
    scratch.formed.clear();
    for &(_, e, end) in &scratch.candidates {
        if state.elems[e].hinge.is_some() {
            continue;
        }
        let node = model.elements[e].nodes[end.node_slot()];
        if scratch.owner[node].is_none() {
            scratch.owner[node] = Some(e);
            state.elems[e].hinge = Some(end);
            scratch.formed.push(e);
        }
    }
    refresh_integration_points(model, state);
    for &e in &scratch.formed {
        let ys = model.members[model.elements[e].member]
            .yield_surface
            .as_ref()
            .expect("hinges form only with a yield surface");
        ys.return_to_surface(&mut state.elems[e].sigma);
    }
    scratch.formed.len()
}

/// Integration points of every element from the plastic state of its pair, with the transfer of the
/// stored section forces to the new stress-evaluation point r = -s (`structure-asigauss.md` §2.3: "Every
/// time s changes, transfer the stored section forces").
pub fn refresh_integration_points(model: &Model, state: &mut State) {
    for e in 0..state.elems.len() {
        let el = &model.elements[e];
        let partner_plastic = state.elems[el.partner].hinge.is_some();
        let st = &mut state.elems[e];
        let s_new = integration_point(el.role, st.hinge, partner_plastic);
        if s_new != st.s {
            st.sigma = forces_at(&st.sigma, -st.s, st.length, -s_new);
            st.s = s_new;
        }
    }
}
