//! Undisturbed-velocity sampling (`coupling.sampled_velocity = "undisturbed"`): the velocity the
//! fluid would have at a sub-member's sampling point without the reactions of the sub-member's
//! own member (paper eq. (24) puts them into the fluid; the drag law eq. (19) wants the
//! undisturbed approach velocity, as C_D is defined with it).
//!
//! Model (derivation, assumptions and limits in docs/coupling.md): the linearised, inviscid,
//! quasi-steady response of a stream of speed U along ê to a body-force density f (the reactions
//! spread by the fluid's kernel), ρU ∂u'/∂s = −∇p' + f with ∇·u' = 0. Integrating along the
//! streamline from upstream gives the streamwise disturbance at x
//!
//! ```text
//! ρ U u'(x)·ê = −p'(x) + ∫_{−∞}^{0} ê·f(x + sê) ds,      ∇²p' = ∇·f,
//! ```
//!
//! (linearised Bernoulli plus the force met on the way; the far-field limit is Landau &
//! Lifshitz's source of strength F/(ρU) that a dragging body looks like, Fluid Mechanics §21;
//! the same linear actuator analysis as Martínez-Tossas & Meneveau 2019 and Meyer Forsting et
//! al. 2019 for actuator lines). For a reaction R spread as R W(x − c), p'(x) = R·r̂ M(r)/(4πr²)
//! with r = x − c and M(r) the kernel mass within r (Gauss's law). Free-slip tank walls are
//! Neumann planes for p' (same-sign mirror images), the free surface at the member is a
//! Dirichlet plane (p' = 0, opposite-sign images). Because the drag is quadratic in the
//! velocity and the disturbance is linear in the drag over U, the correction is a fixed point,
//! solved per member by iteration; the reactions sent to the fluid stay exactly −drag.

mod images;
mod kernel;

pub use images::{Image, Mirror, images};
pub use kernel::SpreadKernel;

use super::hydrodynamics::V3;

/// One wet sub-member as the correction sees it.
#[derive(Debug, Clone)]
pub struct Source {
    /// Its sampling point, m.
    pub sample: V3,
    /// Unit direction of the sampled relative velocity (the stream the linearisation is about).
    pub stream: V3,
    /// Where its reaction enters the fluid (the points of `reaction_points.rs`, equal shares), m.
    pub reaction_points: Vec<V3>,
    /// Its centroid (where the mirror images of its reaction are taken), m.
    pub centroid: V3,
}

/// The linear map from the drags of a member's wet sub-members to the streamwise disturbance
/// at their sampling points: ρ U_i δ_i = Σ_k G_ik · drag_k, δ_i the speed the member's own
/// reactions took from sample i (positive: slowed).
#[derive(Debug, Clone, Default)]
pub struct ResponseMatrix {
    n: usize,
    g: Vec<V3>,
}

impl ResponseMatrix {
    /// Builds G for the sources of one member; the real reactions at their points (with the
    /// force met along the upstream ray), the images at the centroids.
    pub fn build(kernel: &SpreadKernel, sources: &[Source], images: &[Image]) -> ResponseMatrix {
        let n = sources.len();
        let mut g = vec![V3::zeros(); n * n];
        for (i, si) in sources.iter().enumerate() {
            for (k, sk) in sources.iter().enumerate() {
                let share = 1.0 / sk.reaction_points.len() as f64;
                // The reaction on the fluid is −drag: ρUδ = −ρU u'·e = −g·R = g·drag.
                let mut acc = V3::zeros();
                for c in &sk.reaction_points {
                    acc += kernel.response(&si.sample, c, &si.stream, true) * share;
                }
                for img in images {
                    let c = img.point(&sk.centroid);
                    // g·(T R) = (T g)·R for a reflection T.
                    acc +=
                        img.vector(&kernel.response(&si.sample, &c, &si.stream, false)) * img.sign;
                }
                g[i * n + k] = acc;
            }
        }
        ResponseMatrix { n, g }
    }

    /// ρ U_i δ_i for the given drags.
    pub fn apply(&self, drags: &[V3], out: &mut Vec<f64>) {
        out.clear();
        out.extend((0..self.n).map(|i| {
            (0..self.n)
                .map(|k| self.g[i * self.n + k].dot(&drags[k]))
                .sum::<f64>()
        }));
    }
}

/// Reflection orders of the image series: one mirror image per tank wall across the stream,
/// and four along gravity, where the floor (Neumann) and the free surface (Dirichlet) alternate
/// and the series converges (test `mirrors_make_the_wall_and_surface_conditions`: orders 4 and
/// 8 agree within 5 % in the worst place, next to the floor, and far better elsewhere).
const HORIZONTAL_ORDER: usize = 1;
const VERTICAL_ORDER: usize = 4;

/// Fixed-point iterations allowed per member before the estimate is declared divergent.
const MAX_ITERATIONS: usize = 200;
/// Iterations before the fixed point's steps are halved.
const UNDAMPED_ITERATIONS: usize = 20;

/// The undisturbed-velocity estimate of one run: the spreading kernel of the fluid, the tank's
/// free-slip walls and which axis is up.
#[derive(Debug, Clone)]
pub struct SelfInduction {
    kernel: SpreadKernel,
    density: f64,
    walls: Vec<Mirror>,
    /// The axis gravity acts along and +1/−1 for which way is up; `None` if gravity is not
    /// along an axis (then no free-surface mirror is used).
    up: Option<(usize, f64)>,
    images: Vec<Image>,
    sources: Vec<Source>,
    drags: Vec<V3>,
    rhs: Vec<f64>,
}

/// What the correction needs of one wet sub-member.
#[derive(Debug, Clone)]
pub struct WetSub {
    /// Member it belongs to.
    pub member: usize,
    /// Sampled relative velocity (fluid minus member), m/s.
    pub v_rel: V3,
    /// Its sampling point, m.
    pub sample: V3,
    /// Its centroid, m.
    pub centroid: V3,
    /// Where its reaction enters the fluid (equal shares), m.
    pub reaction_points: Vec<V3>,
    /// Top of its wet part along "up" (lowest point + wet length · |t·up|), m.
    pub wet_top_up: f64,
}

/// The estimate did not converge (a member's own disturbance as large as the flow).
#[derive(Debug, Clone, PartialEq)]
pub struct Divergent {
    /// Member index.
    pub member: usize,
}

impl SelfInduction {
    /// For a tank `[min, max]` with the given closed faces (x−, x+, y−, y+, z−, z+), density and
    /// gravity.
    pub fn new(
        kernel: SpreadKernel,
        density: f64,
        tank_min: [f64; 3],
        tank_max: [f64; 3],
        closed: [bool; 6],
        gravity: V3,
    ) -> SelfInduction {
        let mut walls = Vec::new();
        for k in 0..3 {
            if closed[2 * k] {
                walls.push(Mirror {
                    axis: k,
                    at: tank_min[k],
                    sign: 1.0,
                });
            }
            if closed[2 * k + 1] {
                walls.push(Mirror {
                    axis: k,
                    at: tank_max[k],
                    sign: 1.0,
                });
            }
        }
        let g = gravity.norm();
        let up = (0..3).find_map(|k| {
            let others = (0..3).filter(|&j| j != k).all(|j| gravity[j] == 0.0);
            (g > 0.0 && others).then(|| (k, -gravity[k].signum()))
        });
        SelfInduction {
            kernel,
            density,
            walls,
            up,
            images: Vec::new(),
            sources: Vec::new(),
            drags: Vec::new(),
            rhs: Vec::new(),
        }
    }

    /// The "up" coordinate of a point (0 if gravity is not along an axis).
    pub fn up_of(&self, p: &V3) -> f64 {
        self.up.map_or(0.0, |(k, s)| s * p[k])
    }

    /// |t·up| of a unit axis.
    pub fn verticality(&self, t: &V3) -> f64 {
        self.up.map_or(0.0, |(k, _)| t[k].abs())
    }

    /// The mirrors for one member: the tank walls, plus the free surface at the member's
    /// highest wet point where the member pierces it (some sub-member, wet or dry, not fully
    /// wet by eq. (20)). A fully submerged member gets no surface mirror: its depth below the
    /// surface is not known here, so the estimate is that of deep water (larger than with the
    /// mirror).
    fn member_images(&mut self, wet: &[WetSub], pierces_surface: bool) {
        let mut mirrors = self.walls.clone();
        let mut orders = [HORIZONTAL_ORDER; 3];
        if let Some((k, s)) = self.up {
            orders[k] = VERTICAL_ORDER;
            if pierces_surface {
                let top = wet.iter().map(|w| w.wet_top_up).fold(f64::MIN, f64::max);
                // The open top face is replaced by the free surface; a closed lid above it
                // stays out (the water does not reach it where a sub-member is dry).
                mirrors.retain(|m| !(m.axis == k && m.at * s > top));
                mirrors.push(Mirror {
                    axis: k,
                    at: s * top,
                    sign: -1.0,
                });
            }
        }
        self.images = images(&mirrors, orders);
    }

    /// The response matrix of one member's wet sub-members (all of the same member), with the
    /// streams taken along their sampled relative velocities.
    fn member_response(&mut self, wet: &[WetSub], pierces_surface: bool) -> ResponseMatrix {
        self.member_images(wet, pierces_surface);
        self.sources.clear();
        self.sources.extend(wet.iter().map(|w| {
            let speed = w.v_rel.norm();
            Source {
                sample: w.sample,
                stream: if speed > 0.0 {
                    w.v_rel / speed
                } else {
                    V3::zeros()
                },
                reaction_points: w.reaction_points.clone(),
                centroid: w.centroid,
            }
        }));
        ResponseMatrix::build(&self.kernel, &self.sources, &self.images)
    }

    /// δ of ρ (U_s + δ) δ = rhs for a sampled speed U_s: the root that vanishes with rhs
    /// (δ ≥ −U_s/2), the linearisation about the true stream U_s + δ.
    fn root(&self, sampled_speed: f64, rhs: f64) -> f64 {
        let (u, q) = (sampled_speed, rhs / self.density);
        if u == 0.0 {
            0.0
        } else {
            0.5 * (-u + (u * u + 4.0 * q).max(0.0).sqrt())
        }
    }

    /// The speed δ_i that the given drags of one member's wet sub-members (their reactions −drag
    /// in the fluid) take from each sampling point, by the linear estimate: what the paper's
    /// sampled velocity lacks (`forces.csv` `self_slowing_m_s`). Positive: slowed.
    pub fn slowing(
        &mut self,
        wet: &[WetSub],
        pierces_surface: bool,
        drags: &[V3],
        out: &mut Vec<f64>,
    ) {
        out.clear();
        if wet.is_empty() {
            return;
        }
        let g = self.member_response(wet, pierces_surface);
        g.apply(drags, &mut self.rhs);
        out.extend(
            wet.iter()
                .zip(&self.rhs)
                .map(|(w, q)| self.root(w.v_rel.norm(), *q)),
        );
    }

    /// Corrects the relative velocities of the wet sub-members of one member (`wet`, all of
    /// the same member): each is lengthened along itself by the disturbance δ that the
    /// member's own reactions cause at its sampling point, the fixed point of
    /// ρ (|v_s| + δ_i) δ_i = Σ_k G_ik · drag_k(v_s,k + δ_k ê_k), where `drag_of(j, v_rel)` is
    /// the drag of `wet[j]` at a relative velocity. Writes the corrected relative velocities
    /// and the δ_i.
    pub fn correct_member(
        &mut self,
        wet: &[WetSub],
        pierces_surface: bool,
        drag_of: impl Fn(usize, &V3) -> V3,
        corrected: &mut Vec<V3>,
        delta: &mut Vec<f64>,
    ) -> Result<(), Divergent> {
        corrected.clear();
        delta.clear();
        let n = wet.len();
        if n == 0 {
            return Ok(());
        }
        let g = self.member_response(wet, pierces_surface);
        delta.resize(n, 0.0);
        let scale = 1.0 + wet.iter().map(|w| w.v_rel.norm()).fold(0.0, f64::max);
        for iteration in 0..MAX_ITERATIONS {
            self.drags.clear();
            for (j, w) in wet.iter().enumerate() {
                let v = w.v_rel + self.sources[j].stream * delta[j];
                self.drags.push(drag_of(j, &v));
            }
            g.apply(&self.drags, &mut self.rhs);
            let mut change: f64 = 0.0;
            // Plain iteration first; halved steps after UNDAMPED_ITERATIONS, where members
            // whose sub-members disturb each other strongly make the plain map oscillate.
            let step = if iteration < UNDAMPED_ITERATIONS {
                1.0
            } else {
                0.5
            };
            for (j, w) in wet.iter().enumerate() {
                let next = self.root(w.v_rel.norm(), self.rhs[j]);
                change = change.max((next - delta[j]).abs());
                delta[j] += step * (next - delta[j]);
            }
            if change <= 1e-12 * scale {
                corrected.extend(
                    wet.iter()
                        .zip(&self.sources)
                        .zip(delta.iter())
                        .map(|((w, s), d)| w.v_rel + s.stream * *d),
                );
                return Ok(());
            }
        }
        Err(Divergent {
            member: wet[0].member,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PI: f64 = std::f64::consts::PI;

    /// Far upstream of a reaction −F ê the disturbance is Landau & Lifshitz's source of
    /// strength F/(ρU): ρUδ = F/(4π L²) at a distance L ahead (no force on the way).
    #[test]
    fn far_field_is_a_source() {
        let k = SpreadKernel::wendland_c2(0.024);
        let e = V3::x();
        let src = Source {
            sample: V3::new(-0.1, 0.0, 0.0),
            stream: e,
            reaction_points: vec![V3::zeros()],
            centroid: V3::zeros(),
        };
        let g = ResponseMatrix::build(&k, &[src], &[]);
        let mut out = Vec::new();
        g.apply(&[V3::new(2.0, 0.0, 0.0)], &mut out);
        let expect = 2.0 / (4.0 * PI * 0.01);
        assert!(
            (out[0] / expect - 1.0).abs() < 1e-12,
            "{} vs {expect}",
            out[0]
        );
        // Beside the source (not upstream) the streamwise part of a source flow vanishes.
        let side = Source {
            sample: V3::new(0.0, 0.1, 0.0),
            stream: e,
            reaction_points: vec![V3::zeros()],
            centroid: V3::zeros(),
        };
        ResponseMatrix::build(&k, &[side], &[]).apply(&[V3::new(2.0, 0.0, 0.0)], &mut out);
        assert!(out[0].abs() < 1e-15);
    }

    /// At the centre of a reaction the pressure part vanishes by symmetry and the disturbance is
    /// the force met on the way: half the chord integral of the kernel.
    #[test]
    fn at_the_reaction_the_upstream_half_of_the_force_has_acted() {
        let k = SpreadKernel::wendland_c2(0.024);
        let src = Source {
            sample: V3::zeros(),
            stream: V3::x(),
            reaction_points: vec![V3::zeros()],
            centroid: V3::zeros(),
        };
        let mut out = Vec::new();
        ResponseMatrix::build(&k, &[src], &[]).apply(&[V3::new(1.0, 0.0, 0.0)], &mut out);
        assert!((out[0] / k.ray(0.0, 0.0) - 1.0).abs() < 1e-12);
        // The half and the full chord by separate 12-point rules (ray_integrals_match_a_fine_sum).
        assert!((out[0] / (0.5 * k.ray(0.0, 1.0)) - 1.0).abs() < 3e-3);
    }

    /// A free-slip floor doubles the source seen along the floor; a free surface (p' = 0)
    /// cancels it on the surface plane.
    #[test]
    fn mirrors_make_the_wall_and_surface_conditions() {
        let k = SpreadKernel::wendland_c2(0.024);
        let at = |mirrors: &[Mirror], sample: V3, c: V3| {
            let imgs = images(mirrors, [2, 2, 4]);
            let src = Source {
                sample,
                stream: V3::x(),
                reaction_points: vec![c],
                centroid: c,
            };
            let mut out = Vec::new();
            ResponseMatrix::build(&k, &[src], &imgs).apply(&[V3::new(1.0, 0.0, 0.0)], &mut out);
            out[0]
        };
        let floor = Mirror {
            axis: 2,
            at: 0.0,
            sign: 1.0,
        };
        let free = at(&[], V3::new(-0.1, 0.0, 0.0), V3::zeros());
        let on_floor = at(&[floor], V3::new(-0.1, 0.0, 0.0), V3::zeros());
        assert!((on_floor / free - 2.0).abs() < 1e-12);
        let surface = Mirror {
            axis: 2,
            at: 0.05,
            sign: -1.0,
        };
        let on_surface = at(
            &[surface],
            V3::new(-0.1, 0.0, 0.05),
            V3::new(0.0, 0.0, 0.02),
        );
        assert!(on_surface.abs() < 1e-15, "{on_surface}");
        // Floor and surface together: the alternating series converges (order 4 vs 8 agree).
        let both = [floor, surface];
        let s4 = {
            let imgs = images(&both, [0, 0, 4]);
            let src = Source {
                sample: V3::new(-0.05, 0.0, 0.02),
                stream: V3::x(),
                reaction_points: vec![V3::new(0.0, 0.0, 0.02)],
                centroid: V3::new(0.0, 0.0, 0.02),
            };
            let mut out = Vec::new();
            ResponseMatrix::build(&k, std::slice::from_ref(&src), &imgs)
                .apply(&[V3::x()], &mut out);
            let imgs8 = images(&both, [0, 0, 8]);
            let mut out8 = Vec::new();
            ResponseMatrix::build(&k, &[src], &imgs8).apply(&[V3::x()], &mut out8);
            (out[0], out8[0])
        };
        assert!((s4.0 / s4.1 - 1.0).abs() < 0.05, "{s4:?}");
    }

    /// One sub-member in open water with a quadratic drag c|v|v: the fixed point of
    /// ρ (U + δ) δ = g c (U + δ)² is U + δ = U/(1 − g c/ρ), g the response at its sample.
    #[test]
    fn the_fixed_point_of_one_sub_member_is_closed_form() {
        let k = SpreadKernel::wendland_c2(0.024);
        let mut est = SelfInduction::new(
            k.clone(),
            1000.0,
            [-9.0; 3],
            [9.0; 3],
            [false; 6],
            V3::zeros(),
        );
        let wet = WetSub {
            member: 0,
            v_rel: V3::new(0.8, 0.0, 0.0),
            sample: V3::new(-0.02, 0.0, 0.0),
            centroid: V3::zeros(),
            reaction_points: vec![V3::zeros()],
            wet_top_up: 0.0,
        };
        let c = 0.5 * 1000.0 * 2.1 * 0.02 * 0.01;
        let (mut out, mut delta) = (Vec::new(), Vec::new());
        est.correct_member(
            std::slice::from_ref(&wet),
            false,
            |_, v| v * (c * v.norm()),
            &mut out,
            &mut delta,
        )
        .unwrap();
        let g = k.response(&wet.sample, &wet.centroid, &V3::x(), true).x;
        let expect = 0.8 / (1.0 - g * c / 1000.0);
        assert!(g > 0.0 && expect > 0.81, "g {g}");
        assert!(
            (out[0].x / expect - 1.0).abs() < 1e-10,
            "{} vs {expect}",
            out[0].x
        );
        assert_eq!(out[0].y, 0.0);
        // A drag as strong as the flow (g c/ρ ≥ 1) has no fixed point: an error, not a value.
        let strong = 1000.0 / g * 1.5;
        assert!(
            est.correct_member(
                std::slice::from_ref(&wet),
                false,
                |_, v| v * (strong * v.norm()),
                &mut out,
                &mut delta
            )
            .is_err()
        );
        // `slowing` with the drags of the fixed point gives back its δ: the paper mode's
        // diagnostic and the correction are one estimate.
        let v = V3::new(expect, 0.0, 0.0);
        let mut slow = Vec::new();
        est.slowing(&[wet], false, &[v * (c * v.norm())], &mut slow);
        assert!((slow[0] / (expect - 0.8) - 1.0).abs() < 1e-9, "{slow:?}");
    }
}
