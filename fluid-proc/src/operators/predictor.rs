//! Predictor of paper eq. (3): v* = vⁿ + Δt (ν∇²vⁿ + g + f/m), with the Morris-form viscous
//! Laplacian 2ν Σ V (v_j − v_i) F_ij (paper eq. (9) applied to v; fluid-isph.md §2.4; wall images
//! carry slip-ratio velocities, §4.3 item 6) summed in the density pass
//! ([`super::density_moment::compute`]), and the point-reaction force f of eq. (24).
//! Solid (resolved-body) particles are held at rest: v* = Δt g (PMS, fluid-isph.md §6.1).

use rayon::prelude::*;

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

/// Writes v* into `vstar`. `lap_v` is the viscous Laplacian ⟨∇²v⟩_i of the fluid particles
/// (summed with the density, [`super::density_moment::compute`]: the same pairs and kernel
/// factor); it is used only with a viscosity.
pub(crate) fn predict(
    inp: &PredictorInput,
    parts: &Particles,
    lap_v: &[[f64; 3]],
    vstar: &mut [[f64; 3]],
) {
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
            for d in 0..3 {
                a[d] += nu * lap_v[i][d];
            }
        }
        *vs = [
            vi[0] + inp.dt * a[0],
            vi[1] + inp.dt * a[1],
            vi[2] + inp.dt * a[2],
        ];
    });
}
