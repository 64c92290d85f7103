//! Point reactions of paper eq. (24): each force f (the reaction −f_D of a sub-member, N) at a
//! centroid c is spread over the fluid particles k within r_e of c with weights
//! V_k W(c − x_k) / Σ_j V_j W(c − x_j), so the spread sums to f (fluid-isph.md §5.4: no walls
//! or images in this normalisation). The forces act as body forces in the next predictor.
//!
//! A centroid can have no fluid particle within r_e while its sub-member still feels drag: the
//! drag comes from the sampling point one member width upstream, which the surge reaches first
//! (and a thin splash may wet the sampling point but not the centroid). The paper does not say
//! what eq. (24) does then; dropping the reaction would break Newton's third law across the seam,
//! so the force is spread in the same way around the fallback point (the sampling point), where
//! the fluid that produced the drag is. Only if that point has no fluid either (which the drag
//! model excludes: no fluid there means λ = 0 and no drag) is the force reported as unapplied.

use crate::error::FluidError;
use crate::fluid::Fluid;
use crate::linalg3::{norm2, sub};
use crate::particles::ParticleKind;

/// What [`Fluid::set_point_reactions`] applied.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReactionSummary {
    /// Sum of the forces actually spread onto particles, N (equals the input sum over the
    /// centroids with support, to round-off).
    pub total_applied_n: [f64; 3],
    /// Centroids whose force was spread.
    pub n_applied: usize,
    /// Indices of reactions spread around their fallback point (no fluid within r_e of the
    /// centroid).
    pub at_fallback: Vec<usize>,
    /// Indices of reactions with no fluid particle within r_e of the centroid nor of the
    /// fallback point: nothing applied.
    pub without_support: Vec<usize>,
    /// Sum of the forces that were not applied, N.
    pub unapplied_n: [f64; 3],
}

impl Fluid {
    /// Eq. (24): replaces the pending point reactions. `forces[i]` is the force on the fluid at
    /// `centroids[i]` (i.e. −f_D of that sub-member), N; `fallbacks[i]` is where it is spread if
    /// no fluid particle lies within r_e of the centroid (see the module docs).
    pub fn set_point_reactions(
        &mut self,
        centroids: &[[f64; 3]],
        fallbacks: &[[f64; 3]],
        forces: &[[f64; 3]],
    ) -> Result<ReactionSummary, FluidError> {
        for (what, len) in [("forces", forces.len()), ("fallbacks", fallbacks.len())] {
            if len != centroids.len() {
                return Err(FluidError::LengthMismatch {
                    what,
                    expected: centroids.len(),
                    got: len,
                });
            }
        }
        for f in self.parts.body_force.iter_mut() {
            *f = [0.0; 3];
        }
        let mut sum = ReactionSummary::default();
        let re2 = self.re * self.re;
        for (ci, ((c0, c1), f)) in centroids.iter().zip(fallbacks).zip(forces).enumerate() {
            let finite = c0.iter().chain(c1).chain(f.iter()).all(|v| v.is_finite());
            if !finite {
                return Err(FluidError::NonFinite {
                    step: self.step_count(),
                    quantity: "point reaction input",
                    particle_id: ci as u64,
                });
            }
            let support = |c: [f64; 3]| {
                let mut total_w = 0.0;
                self.for_each_reaction_target(c, re2, |_, w| total_w += w);
                total_w
            };
            let (c, total_w) = match support(*c0) {
                w if w > 0.0 => (c0, w),
                _ => {
                    let w = support(*c1);
                    if w <= 0.0 {
                        sum.without_support.push(ci);
                        for k in 0..3 {
                            sum.unapplied_n[k] += f[k];
                        }
                        continue;
                    }
                    sum.at_fallback.push(ci);
                    (c1, w)
                }
            };
            let inv = 1.0 / total_w;
            let mut applied = [0.0; 3];
            let mut targets = std::mem::take(&mut self.parts.body_force);
            self.for_each_reaction_target(*c, re2, |j, w| {
                for k in 0..3 {
                    let fk = f[k] * w * inv;
                    targets[j][k] += fk;
                    applied[k] += fk;
                }
            });
            self.parts.body_force = targets;
            for k in 0..3 {
                sum.total_applied_n[k] += applied[k];
            }
            sum.n_applied += 1;
        }
        Ok(sum)
    }

    /// Fluid particles within r_e of `c` (not behind a thin wall), with weight V W.
    fn for_each_reaction_target(&self, c: [f64; 3], re2: f64, mut f: impl FnMut(usize, f64)) {
        let cell = self.grid.cell_of(c);
        let check_block = self.walls.cell_has_blockers(cell);
        let xs = &self.parts.x;
        self.cells
            .for_each_run(&self.grid, self.grid.coords(c), |a, b| {
                for j in a..b {
                    if self.parts.kind[j] != ParticleKind::Fluid {
                        continue;
                    }
                    let r2 = norm2(sub(c, xs[j]));
                    if r2 >= re2 || (check_block && self.walls.blocked(cell, c, xs[j])) {
                        continue;
                    }
                    f(j, self.volume * self.kernel.w(r2.sqrt()));
                }
            });
    }
}
