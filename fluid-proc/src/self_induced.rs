//! The velocity a member's own point reactions (paper eq. (24)) have induced in the fluid: a
//! linear companion of the projection step (docs/coupling.md, "The reaction-induced velocity").
//!
//! The flow with the reactions is u = u_0 + δu, u_0 the flow without them, and the particles of
//! the disturbed flow sit δx away from where they would be without them. Linearised about the
//! current particle configuration, (δv, δx) obey the step of [`crate::Fluid::step`] with the
//! reaction as their only source:
//!
//! ```text
//! δv* = δvⁿ + Δt f/m                                  (predictor, paper eq. (3): the reaction only)
//! K δp = −(ρ0/Δt) ⟨∇·(δv* + (α_d/Δt) δxⁿ)⟩            (paper eq. (5): the same K)
//! δp_i = −ρ0 g·δx_i on the Dirichlet particles        (the free surface, displaced by δx)
//! δvⁿ⁺¹ = δv* − Δt ⟨∇δp⟩/ρ0,  δxⁿ⁺¹ = δxⁿ + Δt δvⁿ⁺¹   (corrector, paper eq. (4); position update)
//! ```
//!
//! The second term of the source is the density-relaxation term α_d (ρ0 − ρ̂)/Δt² linearised:
//! the summation density of particles displaced by δx changes by δρ̂ = −ρ0 ⟨∇·δx⟩ (the
//! derivative of Σ m W_ij), applied where the step applies the term. The surface condition is
//! p = 0 on the displaced surface: the flow without the reactions has its surface at x − δx, so
//! at x its pressure is the hydrostatic ρ0 g·δx higher, and the difference is −ρ0 g·δx (a
//! surface raised by the reaction is a positive δp, the pile-up ahead of a member; this is what
//! makes the induced field carry gravity waves). Gravity and the hydrostatic image pressure are
//! the same with and without the reactions and drop out; the walls mirror δv* and δx like v*
//! (impermeable) and δp evenly.
//!
//! δv and δx live on the particles and move with them, so the disturbance is carried by the
//! actual (disturbed) flow: a parcel slowed by the reaction stays longer in it and collects more.
//!
//! Assumptions (where it fails): the response is linear in the reaction at the configuration of
//! the disturbed flow (the terms dropped are second order: δu·∇δu, the base flow's gradients
//! over δx, the free-surface detection's own change), the viscous term's share of δu is left
//! out (ν∇²δu, of order ν Δt/d² ≈ 1e-5 per step in water), and the wall safety net and the
//! collisions act on u only.

use rayon::prelude::*;

use crate::error::FluidError;
use crate::fluid::Fluid;
use crate::linalg3::{Sym3, norm2};
use crate::neighbours::lists::NeighbourLists;
use crate::operators::OpContext;
use crate::operators::collision::colliding_pair;
use crate::operators::corrector::field_gradient;
use crate::operators::divergence_term;
use crate::params::IsphParams;
use crate::particles::{ParticleKind, Particles};
use crate::ppe::assemble::PpeSystem;
use crate::ppe::solve::{PpeOperator, PpeSolver};

/// The induced field: the velocity δv, displacement δx and pressure δp of all the point
/// reactions, aligned with the particles (reordered with them).
#[derive(Debug, Clone, Default)]
pub(crate) struct InducedField {
    /// δv, m/s.
    pub v: Vec<[f64; 3]>,
    /// δx, m.
    pub x: Vec<[f64; 3]>,
    /// δp of the last step (the initial guess of the next solve), Pa.
    pub p: Vec<f64>,
}

impl InducedField {
    /// A zero field for `n` particles.
    pub fn zeros(n: usize) -> Self {
        InducedField {
            v: vec![[0.0; 3]; n],
            x: vec![[0.0; 3]; n],
            p: vec![0.0; n],
        }
    }
}

impl Fluid {
    /// Keeps the reaction-induced field from now on (module `self_induced`; docs/coupling.md,
    /// "The reaction-induced velocity"): every step then also advances the linear response to
    /// the point reactions (one more solve with the step's PPE matrix), and [`Fluid::sample`]
    /// reports it at each point (`PointSample::induced_velocity_m_s`). One field for all
    /// reactions. Starts from zero (no reaction has acted yet); idempotent.
    pub fn enable_induced_field(&mut self) {
        if self.parts.induced.is_none() {
            self.parts.induced = Some(InducedField::zeros(self.parts.len()));
        }
    }

    /// Whether [`Fluid::enable_induced_field`] was called.
    pub fn has_induced_field(&self) -> bool {
        self.parts.induced.is_some()
    }
}

/// What one step of the field reads from the fluid step it follows (after that step's corrector
/// and collisions, before its position update).
pub(crate) struct StepInputs<'a> {
    pub ctx: &'a OpContext<'a>,
    pub nb: &'a NeighbourLists,
    pub parts: &'a Particles,
    pub dt: f64,
    /// Particle mass ρ0 V, kg.
    pub mass: f64,
    pub rhs: RhsInput,
    /// The step's Dirichlet set.
    pub dirichlet: &'a [bool],
    /// The corrector's renormalisation of particle i, where it renormalises.
    pub corrections: &'a (dyn Fn(usize) -> Option<Sym3> + Sync),
    /// The step's assembled PPE (K and its diagonal); the solver's multigrid is set up for it.
    pub ppe: &'a PpeSystem,
    /// Preconditioner, tolerance and iteration limit of the PPE solve.
    pub params: &'a IsphParams,
    pub step: u64,
    /// The collision model's pairs of the step (`None` with the model off).
    pub collisions: Option<CollisionPairs<'a>>,
}

/// The collision model's settings and the velocities it saw (which fix its pairs).
pub(crate) struct CollisionPairs<'a> {
    pub old: &'a [[f64; 3]],
    pub distance: f64,
    pub restitution: f64,
}

/// Work arrays kept between steps.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    vstar: Vec<[f64; 3]>,
    rhs: Vec<f64>,
}

/// Advances the field by one step (module docs): predictor, right-hand side, the solve with
/// the step's K, corrector, collisions, position update.
pub(crate) fn advance(
    field: &mut InducedField,
    inp: &StepInputs<'_>,
    solver: &mut PpeSolver,
    scratch: &mut Scratch,
) -> Result<(), FluidError> {
    let n = inp.parts.len();
    scratch.vstar.resize(n, [0.0; 3]);
    scratch.rhs.resize(n, 0.0);
    let force = &inp.parts.body_force;
    predict(
        inp.dt,
        inp.mass,
        inp.parts,
        field,
        force,
        &mut scratch.vstar,
    );
    let (ctx, nb, parts) = (inp.ctx, inp.nb, inp.parts);
    let any = rhs(
        ctx,
        &inp.rhs,
        nb,
        parts,
        &scratch.vstar,
        inp.dirichlet,
        field,
        &mut scratch.rhs,
    );
    if any {
        let op = PpeOperator::new(&nb.row_ptr, &nb.col, &inp.ppe.val);
        let prm = inp.params;
        solver.solve(
            op,
            &inp.ppe.diag,
            &scratch.rhs,
            &mut field.p,
            prm.preconditioner,
            prm.ppe_tolerance,
            prm.ppe_max_iterations,
            inp.step,
        )?;
    } else {
        field.p.fill(0.0);
    }
    correct(
        ctx,
        nb,
        parts,
        inp.corrections,
        inp.dt,
        &scratch.vstar,
        field,
    );
    if let Some(c) = &inp.collisions {
        collide(nb, parts, c, field, &mut scratch.vstar);
    }
    displace(inp.dt, parts, field);
    Ok(())
}

/// δv* = δvⁿ + Δt f/m for the water; 0 for solid particles (held at rest, as v* − Δt g).
fn predict(
    dt: f64,
    mass: f64,
    parts: &Particles,
    field: &InducedField,
    force: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        *o = if parts.kind[i] == ParticleKind::Fluid {
            let (v, f) = (field.v[i], force[i]);
            std::array::from_fn(|k| v[k] + dt * f[k] / mass)
        } else {
            [0.0; 3]
        };
    });
}

/// What the right-hand side needs besides the fields.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RhsInput {
    pub dt: f64,
    /// α_d for this dt.
    pub alpha: f64,
    /// λ_min at or below which the step leaves the density-relaxation term out.
    pub relax_min_lambda: f64,
    pub gravity: [f64; 3],
}

/// Sets the Dirichlet values δp_i = −ρ0 g·δx_i into `field.p` and writes the right-hand side of
/// K δp = r: on the unknown rows r_i = −(ρ0/Δt) ⟨∇·(δv* + (α_d/Δt) δx)⟩_i (the divergence of
/// [`crate::ppe::assemble`], images carrying the mirrored vectors) plus Σ a_ij δp_j over the
/// Dirichlet neighbours j (K has their columns zeroed); on the Dirichlet rows r_i = δp_i.
/// Returns whether any entry is non-zero.
#[allow(clippy::too_many_arguments)]
fn rhs(
    ctx: &OpContext<'_>,
    inp: &RhsInput,
    nb: &NeighbourLists,
    parts: &Particles,
    dvstar: &[[f64; 3]],
    dirichlet: &[bool],
    field: &mut InducedField,
    out: &mut [f64],
) -> bool {
    let k = ctx.kernel;
    let vol = ctx.volume;
    let g = inp.gravity;
    let rho0 = ctx.rho0;
    let dx = &field.x;
    field.p.par_iter_mut().enumerate().for_each(|(i, p)| {
        if dirichlet[i] {
            let x = dx[i];
            *p = -rho0 * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2]);
        }
    });
    let dp = &field.p;
    out.par_iter_mut().enumerate().for_each(|(i, r)| {
        if dirichlet[i] {
            *r = dp[i];
            return;
        }
        let relax = parts.lambda[i] > inp.relax_min_lambda && parts.kind[i] == ParticleKind::Fluid;
        let xi = parts.x[i];
        let (mut div_v, mut div_x, mut known) = (0.0, 0.0, 0.0);
        for &j in &nb.col[nb.row(i)] {
            let j = j as usize;
            if j == i {
                continue;
            }
            let xj = parts.x[j];
            let rel = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
            let (gf, lf) = k.grad_and_laplacian_factors(norm2(rel));
            div_v += divergence_term(vol, gf, dvstar[i], dvstar[j], rel);
            if relax {
                div_x += divergence_term(vol, gf, dx[i], dx[j], rel);
            }
            if dirichlet[j] {
                known += 2.0 * vol * lf * dp[j];
            }
        }
        let near = &parts.near[i];
        for e in &nb.img[nb.img_row(i)] {
            let j = nb.col[e.slot as usize] as usize;
            let (gf, lf) = k.grad_and_laplacian_factors(norm2(e.rel));
            // The walls' own motion drives the fluid, not this field: a fixed-wall mirror.
            let vj = ctx.walls.reflect_vector(near, e.mask, dvstar[j]);
            div_v += divergence_term(vol, gf, dvstar[i], vj, e.rel);
            if relax {
                let xj = ctx.walls.reflect_vector(near, e.mask, dx[j]);
                div_x += divergence_term(vol, gf, dx[i], xj, e.rel);
            }
            if dirichlet[j] {
                known += 2.0 * vol * lf * dp[j];
            }
        }
        *r = -rho0 / inp.dt * (div_v + inp.alpha / inp.dt * div_x) + known;
    });
    out.iter().any(|r| *r != 0.0)
}

/// δvⁿ⁺¹ = δv* − Δt ⟨∇δp⟩/ρ0 for the water (the corrector's gradient, renormalised where the
/// corrector renormalises: `corrections[i]`), 0 for solid particles.
fn correct(
    ctx: &OpContext<'_>,
    nb: &NeighbourLists,
    parts: &Particles,
    corrections: &(dyn Fn(usize) -> Option<Sym3> + Sync),
    dt: f64,
    dvstar: &[[f64; 3]],
    field: &mut InducedField,
) {
    let p = &field.p;
    let s = dt / ctx.rho0;
    field.v.par_iter_mut().enumerate().for_each(|(i, v)| {
        if parts.kind[i] != ParticleKind::Fluid {
            *v = [0.0; 3];
            return;
        }
        let m = corrections(i);
        let g = field_gradient(i, ctx, nb, parts, p, 0.0, m.as_ref(), false);
        *v = std::array::from_fn(|k| dvstar[i][k] - s * g[k]);
    });
}

/// The collision model of [`crate::operators::collision`] linearised: the pairs that collided
/// in this step (closer than `distance` and approaching at the velocities `old` the model saw)
/// exchange the same share of their relative normal δv, Δδv_i = (1 + e) s ((δv_j − δv_i)·n) n
/// (s = 1/2, 1 against a solid partner, whose δv is 0). With the pair set held fixed the model
/// is linear in the velocity, so this is its exact derivative; without it the induced field
/// misses the momentum the collisions hand from the particles a reaction slows to their
/// neighbours (in a towing tank the disturbance ahead of the member then grows with the
/// distance travelled, docs/coupling.md).
fn collide(
    nb: &NeighbourLists,
    parts: &Particles,
    pairs: &CollisionPairs<'_>,
    field: &mut InducedField,
    scratch: &mut Vec<[f64; 3]>,
) {
    scratch.clear();
    scratch.extend_from_slice(&field.v);
    let dv_old = &scratch[..];
    let d2 = pairs.distance * pairs.distance;
    field.v.par_iter_mut().enumerate().for_each(|(i, dvi)| {
        if parts.kind[i] != ParticleKind::Fluid {
            return;
        }
        let mut acc = [0.0; 3];
        for &j in &nb.col[nb.row(i)] {
            let j = j as usize;
            let Some(pair) = colliding_pair(&parts.x, &parts.kind, pairs.old, i, j, d2) else {
                continue;
            };
            let dj = if pair.fluid { dv_old[j] } else { [0.0; 3] };
            let n = pair.n;
            let rel = [
                dj[0] - dv_old[i][0],
                dj[1] - dv_old[i][1],
                dj[2] - dv_old[i][2],
            ];
            let c = (1.0 + pairs.restitution)
                * pair.share
                * (rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2]);
            for k in 0..3 {
                acc[k] += c * n[k];
            }
        }
        for k in 0..3 {
            dvi[k] += acc[k];
        }
    });
}

/// δxⁿ⁺¹ = δxⁿ + Δt δvⁿ⁺¹ (the position update of the water; solid particles stay at 0).
fn displace(dt: f64, parts: &Particles, field: &mut InducedField) {
    field
        .x
        .par_iter_mut()
        .zip(field.v.par_iter())
        .enumerate()
        .for_each(|(i, (x, v))| {
            if parts.kind[i] == ParticleKind::Fluid {
                *x = std::array::from_fn(|k| x[k] + dt * v[k]);
            }
        });
}
