//! Predictor of paper eq. (3): v* = vⁿ + Δt (ν∇²vⁿ + g + f/m), with the Morris-form viscous
//! Laplacian 2ν Σ V (v_j − v_i) F_ij (paper eq. 9 applied to v; fluid-isph.md §2.4), wall images
//! carrying slip-ratio velocities (§4.3 item 6), and the point-reaction force f of eq. (24).
//! Solid (resolved-body) particles are held at rest: v* = Δt g (PMS, fluid-isph.md §6.1).

use rayon::prelude::*;

use super::OpContext;
use crate::linalg3::norm2;
use crate::neighbours::lists::NeighbourLists;
use crate::particles::{ParticleKind, Particles};

/// Inputs of the predictor besides the particles.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PredictorInput {
    pub dt: f64,
    pub gravity: [f64; 3],
    /// ν, or `None` to skip the viscous term.
    pub viscosity: Option<f64>,
    /// Particle mass ρ0 V.
    pub mass: f64,
}

/// Writes v* into `vstar`.
pub(crate) fn predict(
    ctx: &OpContext<'_>,
    inp: &PredictorInput,
    nb: &NeighbourLists,
    parts: &Particles,
    vstar: &mut [[f64; 3]],
) {
    let k = ctx.kernel;
    let vol = ctx.volume;
    vstar.par_iter_mut().enumerate().for_each(|(i, vs)| {
        if parts.kind[i] != ParticleKind::Fluid {
            // PMS (Koshizuka, Nobe & Oka 1998; fluid-isph.md §6.1): the body is fluid of the
            // same density during the step, held at rest (uⁿ = 0), so v* = Δt g; its force is
            // then Σ m (ũ − v*)/Δt = −Σ V ⟨∇p⟩ (gravity subtracted). In still water ũ = v*
            // and the pressure inside the body is the hydrostatic continuation of the fluid's.
            // (v* = 0 made the body weightless: the v* jump at every wetted face became a PPE
            // source and the pair estimator read +10 % in still water.)
            *vs = [
                inp.dt * inp.gravity[0],
                inp.dt * inp.gravity[1],
                inp.dt * inp.gravity[2],
            ];
            return;
        }
        let vi = parts.v[i];
        let f = parts.body_force[i];
        let mut a = [
            inp.gravity[0] + f[0] / inp.mass,
            inp.gravity[1] + f[1] / inp.mass,
            inp.gravity[2] + f[2] / inp.mass,
        ];
        if let Some(nu) = inp.viscosity {
            let xi = parts.x[i];
            let mut lap = [0.0; 3];
            for &j in &nb.col[nb.row(i)] {
                let j = j as usize;
                if j == i {
                    continue;
                }
                let xj = parts.x[j];
                let r = norm2([xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]]).sqrt();
                let c = 2.0 * vol * k.laplacian_factor(r);
                let vj = parts.v[j];
                for d in 0..3 {
                    lap[d] += c * (vj[d] - vi[d]);
                }
            }
            let near = &parts.near[i];
            for e in &nb.img[nb.img_row(i)] {
                let j = nb.col[e.slot as usize] as usize;
                let vj = ctx.walls.transform_velocity(near, e.mask, parts.v[j]);
                let c = 2.0 * vol * k.laplacian_factor(norm2(e.rel).sqrt());
                for d in 0..3 {
                    lap[d] += c * (vj[d] - vi[d]);
                }
            }
            for d in 0..3 {
                a[d] += nu * lap[d];
            }
        }
        *vs = [
            vi[0] + inp.dt * a[0],
            vi[1] + inp.dt * a[1],
            vi[2] + inp.dt * a[2],
        ];
    });
}
