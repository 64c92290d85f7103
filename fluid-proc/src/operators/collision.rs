//! Particle collision model of MPS practice (Lee, Park, Kim, Jeong & Koshizuka 2011; the
//! polymps settings quoted in fluid-isph.md §4.3 item 8: distance 0.85 d, restitution 0.2).
//! Not in the seed paper: a numerical safeguard. Pairs closer than the collision distance that
//! approach each other exchange normal momentum with restitution e,
//! Δv_i = (1 + e)/2 ((v_j − v_i)·n) n, n = (x_j − x_i)/r (equal masses; solids act as fixed,
//! infinitely heavy partners). Each particle sums its pair impulses from the same old
//! velocities, so momentum is conserved pair by pair.

use rayon::prelude::*;

use crate::linalg3::{dot, norm2, sub};
use crate::neighbours::lists::NeighbourLists;
use crate::particles::{ParticleKind, Particles};

/// A pair of which fluid particle i is one side that collides in this step: closer than the
/// collision distance (d2 its square) and approaching at the velocities `old`.
pub(crate) struct CollidingPair {
    /// Unit vector from i to j.
    pub n: [f64; 3],
    /// (v_j − v_i)·n at `old` (negative: approaching); v_j = 0 for a solid partner.
    pub vn: f64,
    /// i's share of the exchange: 1/2 against water, 1 against a fixed solid partner.
    pub share: f64,
    /// Whether j is water.
    pub fluid: bool,
}

/// Whether the fluid particle i and its neighbour j collide (module docs), and how.
#[inline]
pub(crate) fn colliding_pair(
    x: &[[f64; 3]],
    kind: &[ParticleKind],
    old: &[[f64; 3]],
    i: usize,
    j: usize,
    d2: f64,
) -> Option<CollidingPair> {
    if j == i {
        return None;
    }
    let rel = sub(x[j], x[i]);
    let r2 = norm2(rel);
    if r2 >= d2 || r2 == 0.0 {
        return None;
    }
    let r = r2.sqrt();
    let n = [rel[0] / r, rel[1] / r, rel[2] / r];
    let fluid = kind[j] == ParticleKind::Fluid;
    let vj = if fluid { old[j] } else { [0.0; 3] };
    let vn = dot(sub(vj, old[i]), n);
    (vn < 0.0).then_some(CollidingPair {
        n,
        vn,
        share: if fluid { 0.5 } else { 1.0 },
        fluid,
    })
}

/// Applies the collision impulses to `parts.v` (using `scratch` for the old velocities).
/// A solid particle's entry of `solid_impulse` receives the momentum its fluid partners lose to
/// it, −Σ m Δv_fluid (kg m/s; zero for fluid particles): the contact force on a resolved body
/// is this sum over its particles divided by Δt (without it the body's force misses the
/// momentum the model takes out of the fluid next to it). Returns the number of colliding
/// pairs seen from fluid particles.
pub(crate) fn collide(
    nb: &NeighbourLists,
    parts: &mut Particles,
    distance: f64,
    restitution: f64,
    mass: f64,
    scratch: &mut Vec<[f64; 3]>,
    solid_impulse: &mut [[f64; 3]],
) -> usize {
    scratch.clear();
    scratch.extend_from_slice(&parts.v);
    let old = &scratch[..];
    let x = &parts.x;
    let kind = &parts.kind;
    let d2 = distance * distance;
    parts
        .v
        .par_iter_mut()
        .zip(solid_impulse.par_iter_mut())
        .enumerate()
        .map(|(i, (vi, imp))| {
            *imp = [0.0; 3];
            if kind[i] != ParticleKind::Fluid {
                // The same pair impulses as seen from the fluid partner j (n from j to i).
                for &j in &nb.col[nb.row(i)] {
                    let j = j as usize;
                    if kind[j] != ParticleKind::Fluid {
                        continue;
                    }
                    let rel = sub(x[i], x[j]);
                    let r2 = norm2(rel);
                    if r2 >= d2 || r2 == 0.0 {
                        continue;
                    }
                    let r = r2.sqrt();
                    let n = [rel[0] / r, rel[1] / r, rel[2] / r];
                    let vn = -dot(old[j], n);
                    if vn < 0.0 {
                        let c = -mass * (1.0 + restitution) * vn;
                        imp[0] += c * n[0];
                        imp[1] += c * n[1];
                        imp[2] += c * n[2];
                    }
                }
                return 0;
            }
            let mut count = 0;
            let mut dv = [0.0; 3];
            for &j in &nb.col[nb.row(i)] {
                if let Some(pair) = colliding_pair(x, kind, old, i, j as usize, d2) {
                    let (n, c) = (pair.n, (1.0 + restitution) * pair.share * pair.vn);
                    dv[0] += c * n[0];
                    dv[1] += c * n[1];
                    dv[2] += c * n[2];
                    count += 1;
                }
            }
            vi[0] += dv[0];
            vi[1] += dv[1];
            vi[2] += dv[2];
            count
        })
        .sum()
}
