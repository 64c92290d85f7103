//! Point reactions of paper eq. (24): each force f (the reaction −f_D of a sub-member, N) at a
//! centroid c is spread over the fluid particles k within r_e of c with weights
//! V_k W(c − x_k) / Σ_j V_j W(c − x_j), so the spread sums to f (fluid-isph.md §5.4: no walls
//! or images in this normalisation). The forces act as body forces in the next predictor.
//!
//! A centroid can have no fluid particle within r_e, or only a few, while its sub-member already
//! feels the full drag: the drag comes from the sampling point one member width upstream, which
//! the surge reaches first (and a thin splash may wet the sampling point but not the centroid).
//! The paper does not say what eq. (24) does then. Dropping the reaction would break Newton's
//! third law across the seam, and spreading it over the two or three particles of a toe that has
//! just reached the centroid throws them back (at d = 5 mm in the paper's case 5.1, at 4–7 m/s:
//! docs/isph.md). With `reaction_full_support` > 0 (opt-in: default 0, the literal eq. (24), because
//! the share handed to the sampling point slows the fluid that is sampled; params docs), the
//! centroid keeps the share Σ_j V_j W / `reaction_full_support` of the force
//! (all of it at full support, where this is eq. (24) as written) and the rest is spread in the same
//! way around the fallback point (the sampling point), where the fluid that produced the drag is;
//! no particle then takes more than a fully supported kernel would give it. If the fallback point
//! has no fluid, everything goes to the centroid; only if neither has fluid (which the drag model
//! excludes: no fluid means λ = 0 and no drag) is the force reported as unapplied.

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
    /// Indices of reactions spread wholly or partly around their fallback point (no or only
    /// partial fluid support within r_e of the centroid).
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
        let full = self.params.reaction_full_support;
        for (ci, ((c0, c1), f)) in centroids.iter().zip(fallbacks).zip(forces).enumerate() {
            let finite = c0.iter().chain(c1).chain(f.iter()).all(|v| v.is_finite());
            if !finite {
                return Err(FluidError::NonFinite {
                    step: self.step_count(),
                    quantity: "point reaction input",
                    particle_id: ci as u64,
                });
            }
            let w0 = self.reaction_support(*c0, re2);
            let w1 = if w0 < full || w0 <= 0.0 {
                self.reaction_support(*c1, re2)
            } else {
                0.0
            };
            // Share spread at the centroid: all of it at full support (eq. (24) as written),
            // Σ/full where the support is partial and the sampling point has fluid to take the
            // rest, all of it if the sampling point has none (Newton's third law first). With
            // full = 0 only a centroid without any support hands its force to the sampling point.
            let share = match (w0 > 0.0, w1 > 0.0) {
                (false, false) => {
                    sum.without_support.push(ci);
                    for k in 0..3 {
                        sum.unapplied_n[k] += f[k];
                    }
                    continue;
                }
                (true, false) => 1.0,
                (false, true) => 0.0,
                (true, true) if full > 0.0 => (w0 / full).min(1.0),
                (true, true) => 1.0,
            };
            let mut applied = [0.0; 3];
            if share > 0.0 {
                self.spread_reaction(*c0, re2, f, share / w0, &mut applied);
            }
            if share < 1.0 {
                sum.at_fallback.push(ci);
                self.spread_reaction(*c1, re2, f, (1.0 - share) / w1, &mut applied);
            }
            for k in 0..3 {
                sum.total_applied_n[k] += applied[k];
            }
            sum.n_applied += 1;
        }
        Ok(sum)
    }

    /// The body forces the pending point reactions put on each particle (in the current
    /// particle order, as [`Fluid::particles`]), N.
    pub fn pending_reaction_forces_n(&self) -> &[[f64; 3]] {
        &self.parts.body_force
    }

    /// Σ_j V_j W(c − x_j) over the reaction targets of `c`.
    fn reaction_support(&self, c: [f64; 3], re2: f64) -> f64 {
        let mut total_w = 0.0;
        self.for_each_reaction_target(c, re2, |_, w| total_w += w);
        total_w
    }

    /// Adds `scale` · V_k W(c − x_k) · `f` to the body force of every reaction target k of `c`
    /// (eq. (24) with `scale` = share / Σ_j V_j W), accumulating the applied sum.
    fn spread_reaction(
        &mut self,
        c: [f64; 3],
        re2: f64,
        f: &[f64; 3],
        scale: f64,
        applied: &mut [f64; 3],
    ) {
        let mut targets = std::mem::take(&mut self.parts.body_force);
        self.for_each_reaction_target(c, re2, |j, w| {
            for k in 0..3 {
                let fk = f[k] * w * scale;
                targets[j][k] += fk;
                applied[k] += fk;
            }
        });
        self.parts.body_force = targets;
    }

    /// Fluid particles within r_e of `c` (not behind a thin wall), with weight V W.
    fn for_each_reaction_target(&self, c: [f64; 3], re2: f64, mut f: impl FnMut(usize, f64)) {
        if self.grid.periodic.any {
            // Across the seam: the minimum-image distances (sampling.rs).
            let per = &self.grid.periodic;
            let mut c = c;
            per.wrap(&mut c);
            let cell = self.grid.cell_of(c);
            let check_block = self.walls.cell_has_blockers(cell);
            let xs = &self.parts.x;
            self.for_each_run_periodic(c, |a, b| {
                for j in a..b {
                    if self.parts.kind[j] != ParticleKind::Fluid {
                        continue;
                    }
                    let rel = per.min_image(sub(c, xs[j]));
                    let r2 = norm2(rel);
                    if r2 >= re2 || (check_block && self.walls.blocked(cell, c, sub(c, rel))) {
                        continue;
                    }
                    f(j, self.volume * self.kernel.w(r2.sqrt()));
                }
            });
            return;
        }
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
