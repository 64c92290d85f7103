//! Forces on the resolved bodies, per step (docs/isph.md §6 and §6.5).
//!
//! A body of solid particles (`boundary = "particles"`, the paper's PMS reference) is loaded
//! through its particles: the primary estimator −Σ_{i∈S} V ⟨∇p⟩_i and the pair estimator, each
//! plus the momentum the particle-collision model moves between the water and the body.
//!
//! A walled body (`boundary = "walls"`) has no particles: its faces are mirror-image walls like
//! the tank's, and the water presses on them. Its primary estimator is the pair force between
//! the water and its mirror images ([`image_pair_forces`]), its secondary the face integral
//! F = −∮ p n dA of the water's pressure ([`FaceQuadrature`]); each plus the momentum of the
//! wall safety net (a water particle closer than d/2 to a face is put back and loses its inward
//! velocity: that velocity change is a force on the body). The primary is the one that closes
//! the momentum balance of the impulsive stream better (docs/isph.md §6.5), the criterion that
//! also chose the solid particles' primary.

use rayon::prelude::*;

use crate::fluid::Fluid;
use crate::linalg3::{axpy, dot, norm2, sub};
use crate::neighbours::lists::NeighbourLists;
use crate::operators::OpContext;
use crate::particles::{ParticleKind, Particles};
use crate::walls::{MAX_NEAR, Walls};

/// Per-body force of the last step (docs/isph.md §6): the pressure force by two estimators,
/// each plus the contact force (the momentum the collision model, or for a walled body the
/// wall safety net, takes out of the water next to the body).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyForce {
    /// Body name.
    pub name: String,
    /// Primary estimator plus [`BodyForce::contact_n`], N: for solid particles
    /// F_PMS = −Σ_{i∈S} V ⟨∇p⟩_i (consistent with the fluid update), for a walled body the
    /// normal part of the pair form Σ V² (p_i + p_j') ∇W between the water and the mirror
    /// images across the body's faces. Channels `<name>_fx_n`, `<name>_fy_n`, `<name>_fz_n`.
    pub primary_n: [f64; 3],
    /// Second estimator plus [`BodyForce::contact_n`], N: for solid particles the pair form
    /// F_pair = −Σ_{i∈S} Σ_{j∈fluid} V² (p_i + p_j) ∇W_ij, for a walled body the face integral
    /// −∮ p n dA of the water's pressure. Channels `<name>_fx_pair_n`, `<name>_fy_pair_n`,
    /// `<name>_fz_pair_n`.
    pub secondary_n: [f64; 3],
    /// Contact part alone, N: −Σ m Δv/Δt of the collision impulses between water and the
    /// body's particles, or of the safety net's corrections at a walled body's faces.
    /// Channels `<name>_fx_contact_n`, ...
    pub contact_n: [f64; 3],
}

impl BodyForce {
    /// A body's force before the first step (zero).
    pub(crate) fn zero(name: &str) -> BodyForce {
        BodyForce {
            name: name.to_string(),
            primary_n: [0.0; 3],
            secondary_n: [0.0; 3],
            contact_n: [0.0; 3],
        }
    }

    /// The nine probe channels (name, value) of this body.
    pub fn channels(&self) -> [(String, f64); 9] {
        let n = &self.name;
        [
            (format!("{n}_fx_n"), self.primary_n[0]),
            (format!("{n}_fy_n"), self.primary_n[1]),
            (format!("{n}_fz_n"), self.primary_n[2]),
            (format!("{n}_fx_pair_n"), self.secondary_n[0]),
            (format!("{n}_fy_pair_n"), self.secondary_n[1]),
            (format!("{n}_fz_pair_n"), self.secondary_n[2]),
            (format!("{n}_fx_contact_n"), self.contact_n[0]),
            (format!("{n}_fy_contact_n"), self.contact_n[1]),
            (format!("{n}_fz_contact_n"), self.contact_n[2]),
        ]
    }
}

/// Particles per chunk of the bodies' parallel sums: each chunk is summed in index order and
/// the chunks' sums in chunk order ([`ordered_sum`]), so a body's force does not depend on how
/// rayon splits the work (a parallel fold/reduce's grouping follows the work stealing, and the
/// last digits of the force changed from run to run).
pub(crate) const SUM_CHUNK: usize = 4096;

/// The per-body sums of `chunks`, added in order.
pub(crate) fn ordered_sum(chunks: Vec<Vec<[f64; 3]>>, n_bodies: usize) -> Vec<[f64; 3]> {
    chunks
        .into_iter()
        .fold(vec![[0.0; 3]; n_bodies], |mut total, chunk| {
            for (t, c) in total.iter_mut().zip(chunk) {
                *t = axpy(*t, 1.0, c);
            }
            total
        })
}

/// The pressure parts of one body's force (without contact), N.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PressureForce {
    pub primary: [f64; 3],
    pub secondary: [f64; 3],
}

/// The two estimators of the bodies of solid particles, summed over each body's particles
/// (`pms` = −V ⟨∇p⟩_i and `pair` from the corrector, docs/isph.md §6); walled bodies read zero.
pub(crate) fn particle_body_forces(
    kind: &[ParticleKind],
    pms: &[[f64; 3]],
    pair: &[[f64; 3]],
    n_bodies: usize,
) -> Vec<PressureForce> {
    let mut out = vec![PressureForce::default(); n_bodies];
    for (i, k) in kind.iter().enumerate() {
        if let ParticleKind::Solid(b) = *k {
            let f = &mut out[b as usize];
            f.primary = axpy(f.primary, 1.0, pms[i]);
            f.secondary = axpy(f.secondary, 1.0, pair[i]);
        }
    }
    out
}

/// The contact impulse of each body of solid particles in this step (the collision model's
/// `contact`, kg m/s).
pub(crate) fn particle_body_contacts(
    kind: &[ParticleKind],
    contact: &[[f64; 3]],
    n_bodies: usize,
) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; n_bodies];
    for (i, k) in kind.iter().enumerate() {
        if let ParticleKind::Solid(b) = *k {
            out[b as usize] = axpy(out[b as usize], 1.0, contact[i]);
        }
    }
    out
}

/// Primary estimator of the walled bodies: the force of the water on the mirror images
/// across each body's faces in the antisymmetric pair form of the solid-particle estimator,
/// Σ_{i∈fluid} Σ_{j'} V² (p_i + p_j') ∇W(x_i − x_j'), with the hydrostatic image pressure
/// p_j' = p_j + ρ0 g·(x_j' − x_j) (docs/isph.md §3), projected on the normal of the body's
/// face: a free-slip wall takes normal pressure only, and the tangential part of an image term
/// is the continuation of the tangential pressure gradient along the face, not a load. An
/// image across a tank face and a body face (a corner) gives the body its normal part across
/// the body's face.
pub(crate) fn image_pair_forces(
    ctx: &OpContext<'_>,
    nb: &NeighbourLists,
    parts: &Particles,
    n_bodies: usize,
) -> Vec<[f64; 3]> {
    let walls: &Walls = ctx.walls;
    let k = ctx.kernel;
    let v2 = ctx.volume * ctx.volume;
    let len = parts.len();
    let chunks: Vec<Vec<[f64; 3]>> = (0..len.div_ceil(SUM_CHUNK))
        .into_par_iter()
        .map(|chunk| {
            let mut acc = vec![[0.0; 3]; n_bodies];
            for i in chunk * SUM_CHUNK..len.min((chunk + 1) * SUM_CHUNK) {
                let near = &parts.near[i];
                if parts.kind[i] != ParticleKind::Fluid || near.is_empty() {
                    continue;
                }
                // The body faces among the particle's near walls: (bit, body, normal).
                let mut body_faces = [(0u8, 0u16, [0.0; 3]); MAX_NEAR];
                let mut n_body_faces = 0;
                for b in 0..near.n {
                    let fi = near.ids[b as usize] as usize;
                    if let Some(body) = walls.face_body(fi) {
                        body_faces[n_body_faces] = (1 << b, body, walls.faces[fi].normal);
                        n_body_faces += 1;
                    }
                }
                if n_body_faces == 0 {
                    continue;
                }
                for e in &nb.img[nb.img_row(i)] {
                    let faces = &body_faces[..n_body_faces];
                    if !faces.iter().any(|(bit, _, _)| e.mask & bit != 0) {
                        continue;
                    }
                    let j = nb.col[e.slot as usize] as usize;
                    let pj = parts.p[j] + ctx.rho0 * e.gshift;
                    let c = v2 * (parts.p[i] + pj) * k.grad_factor(norm2(e.rel).sqrt());
                    // Force on the body: towards the image, c · rel (grad_factor < 0), its
                    // part along the normal of each body face of the product (one face, or
                    // two or three orthogonal ones of a convex edge or corner).
                    for &(bit, body, n) in faces {
                        if e.mask & bit != 0 {
                            let fn_ = c * dot(e.rel, n);
                            let a = &mut acc[body as usize];
                            *a = axpy(*a, fn_, n);
                        }
                    }
                }
            }
            acc
        })
        .collect();
    ordered_sum(chunks, n_bodies)
}

/// Midpoint quadrature of a walled body's faces that meet water (the faces of `Walls`, so a
/// face lying on the tank floor is left out as it is there): tiles of about d × d.
#[derive(Debug, Clone, Default)]
pub(crate) struct FaceQuadrature {
    /// The body.
    pub body: usize,
    /// Tile centres, a millionth of d off the face into the water (so that the face is among
    /// the point's near walls and its mirror images complete the support, which also carries
    /// the pressure of a neighbour hydrostatically to the face).
    pub points: Vec<[f64; 3]>,
    /// −A n per tile (area times the normal into the body), m²: the force is Σ p × this.
    pub weights: Vec<[f64; 3]>,
}

/// The quadratures of every walled body of `walls`.
pub(crate) fn face_quadratures(walls: &Walls, n_bodies: usize, d: f64) -> Vec<FaceQuadrature> {
    let mut out: Vec<FaceQuadrature> = Vec::new();
    for body in 0..n_bodies {
        let mut q = FaceQuadrature {
            body,
            ..Default::default()
        };
        for (fi, f) in walls.faces.iter().enumerate() {
            if walls.face_body(fi) != Some(body as u16) {
                continue;
            }
            // Rectangles: vertices v0, v0 + e1, v0 + e1 + e2, v0 + e2 (`Walls::new`).
            let v0 = f.vertices[0];
            let e1 = sub(f.vertices[1], v0);
            let e2 = sub(f.vertices[3], v0);
            let (l1, l2) = (norm2(e1).sqrt(), norm2(e2).sqrt());
            let n1 = (l1 / d).round().max(1.0) as usize;
            let n2 = (l2 / d).round().max(1.0) as usize;
            let area = l1 * l2 / (n1 * n2) as f64;
            let off = 1e-6 * d;
            for a in 0..n1 {
                for b in 0..n2 {
                    let (u, w) = ((a as f64 + 0.5) / n1 as f64, (b as f64 + 0.5) / n2 as f64);
                    let mut p = [0.0; 3];
                    for c in 0..3 {
                        p[c] = v0[c] + u * e1[c] + w * e2[c] + off * f.normal[c];
                    }
                    q.points.push(p);
                    q.weights.push([
                        -area * f.normal[0],
                        -area * f.normal[1],
                        -area * f.normal[2],
                    ]);
                }
            }
        }
        if !q.points.is_empty() {
            out.push(q);
        }
    }
    out
}

impl Fluid {
    /// Second estimator of a walled body: F = −∮ p n dA, p the water's pressure at each tile
    /// ([`Fluid::water_pressure_at`], the `face_pressure` probe's reading), N.
    pub(crate) fn face_integral(&self, q: &FaceQuadrature) -> [f64; 3] {
        // In tile order (`ordered_sum`'s reason).
        q.points
            .par_iter()
            .zip(q.weights.par_iter())
            .map(|(x, w)| {
                let p = self.water_pressure_at(*x);
                [p * w[0], p * w[1], p * w[2]]
            })
            .collect::<Vec<_>>()
            .into_iter()
            .fold([0.0; 3], |a, b| axpy(a, 1.0, b))
    }
}
