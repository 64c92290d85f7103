//! Particle storage (structure of arrays) and its read-only view.

use serde::{Deserialize, Serialize};

use crate::self_induced::InducedField;
use crate::walls::NearPlanes;

/// What a particle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParticleKind {
    /// Water.
    Fluid,
    /// A particle of resolved body `index` (fixed; PMS reference, fluid-isph.md §6).
    Solid(u16),
}

/// Per-particle state, one array per field; all arrays have the same length and are reordered
/// together (by cell) every step for locality. `id` is stable across reorders.
#[derive(Debug, Clone, Default)]
pub(crate) struct Particles {
    pub x: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub p: Vec<f64>,
    /// Pressure of the step before the last, Pa (for the extrapolated PPE initial guess).
    pub p_prev: Vec<f64>,
    pub lambda: Vec<f64>,
    pub free_surface: Vec<bool>,
    pub id: Vec<u64>,
    pub kind: Vec<ParticleKind>,
    /// Force from point reactions (eq. (24)) for the next predictor, N.
    pub body_force: Vec<[f64; 3]>,
    /// Summation density ρ̂ of the last step, kg/m³ (normalised so the lattice gives ρ0).
    pub rho_hat: Vec<f64>,
    /// Walls within r_e (valid for the current positions).
    pub near: Vec<NearPlanes>,
    /// The reaction-induced field of [`crate::self_induced`] (one for all reactions), when kept.
    pub induced: Option<InducedField>,
}

/// Scratch buffers for the reorder (kept to avoid per-step allocation).
#[derive(Debug, Default)]
pub(crate) struct ReorderScratch {
    v3: Vec<[f64; 3]>,
    f: Vec<f64>,
    b: Vec<bool>,
    u: Vec<u64>,
    k: Vec<ParticleKind>,
}

fn permute<T: Copy + Send + Sync>(data: &mut Vec<T>, scratch: &mut Vec<T>, perm: &[u32]) {
    use rayon::prelude::*;
    scratch.clear();
    scratch.extend_from_slice(data);
    data.par_iter_mut()
        .zip(perm.par_iter())
        .for_each(|(d, &p)| *d = scratch[p as usize]);
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Applies `perm` (new index k holds old particle `perm[k]`) to every array.
    pub fn permute(&mut self, perm: &[u32], s: &mut ReorderScratch) {
        permute(&mut self.x, &mut s.v3, perm);
        permute(&mut self.v, &mut s.v3, perm);
        permute(&mut self.body_force, &mut s.v3, perm);
        permute(&mut self.p, &mut s.f, perm);
        permute(&mut self.p_prev, &mut s.f, perm);
        permute(&mut self.lambda, &mut s.f, perm);
        permute(&mut self.rho_hat, &mut s.f, perm);
        permute(&mut self.free_surface, &mut s.b, perm);
        permute(&mut self.id, &mut s.u, perm);
        permute(&mut self.kind, &mut s.k, perm);
        if let Some(field) = &mut self.induced {
            permute(&mut field.v, &mut s.v3, perm);
            permute(&mut field.x, &mut s.v3, perm);
            permute(&mut field.p, &mut s.f, perm);
        }
        // `near` is recomputed after every reorder.
    }
}

/// Read-only snapshot of the particles (no copies). All slices have the same length and the
/// same (cell-sorted, changing) order; use `id` to follow a particle.
#[derive(Debug, Clone, Copy)]
pub struct ParticleView<'a> {
    /// Positions, m.
    pub positions_m: &'a [[f64; 3]],
    /// Velocities, m/s.
    pub velocities_m_s: &'a [[f64; 3]],
    /// Pressure of the last solve, Pa.
    pub pressure_pa: &'a [f64],
    /// λ_min of the moment matrix (paper eq. (10)) of the last step.
    pub lambda_min: &'a [f64],
    /// Free-surface flag of the last step (Marrone et al. 2010).
    pub free_surface: &'a [bool],
    /// Stable particle ids.
    pub id: &'a [u64],
    /// Fluid or solid.
    pub kind: &'a [ParticleKind],
    /// Summation density ρ̂ of the last step, kg/m³.
    pub density_kg_m3: &'a [f64],
}
