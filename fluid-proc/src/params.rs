//! Numerical parameters of the ISPH scheme ([`IsphParams`]), with the source of every default.

use serde::Deserialize;

use crate::error::{FluidError, invalid};
pub use crate::free_surface::marrone2010::SurfaceNormal;
pub use crate::ppe::multigrid::MultigridCycle;

/// Smoothing kernel. Both variants have compact support equal to the influence radius
/// r_e = `influence_radius_over_d` · d (paper Table 1: r_e = 2.4 d).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Quintic B-spline (Morris 1997), support 3h, so h = r_e/3 = 0.8 d. Compact (λ_min one d
    /// above a flat surface 0.14) but its λ_min reacts strongly to disorder, and dam-break runs
    /// with it blew up in our tests (`docs/isph.md`).
    QuinticSpline,
    /// Wendland C2 (Wendland 1995), support 2h, h = r_e/2 = 1.2 d: the default. Free of the
    /// pairing instability (Dehnen & Aly 2012, MNRAS 425:1068), stable in our dam-break runs,
    /// and its λ_min falls below 0.2 one d above a flat free surface (0.19; cubic spline 0.21),
    /// see `docs/isph.md` ("Kernel").
    #[default]
    WendlandC2,
    /// Cubic B-spline (Monaghan & Lattanzio 1985), support 2h, so h = r_e/2 = 1.2 d: the
    /// kernel fluid-isph.md §2.2 infers for the seed; its lattice numbers are the unit tests'
    /// reference.
    CubicSpline,
}

/// Preconditioner of the conjugate-gradient PPE solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PreconditionerKind {
    /// Diagonal (Jacobi) scaling. Cheap, perfectly parallel; iterations grow like N^(1/3) for a
    /// cold start (fluid-isph.md §2.5).
    Jacobi,
    /// Two-grid-per-level aggregation multigrid V-cycle on the cell grid (see `ppe::multigrid`):
    /// aggregates are the neighbour-search cells, coarser levels merge 2×2×2 cells, Galerkin
    /// coarse operators, damped-Jacobi smoothing. Iterations nearly independent of N.
    #[default]
    Multigrid,
}

/// Initial guess of the PPE's conjugate-gradient solve (warm start).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PpeInitialGuess {
    /// The previous step's pressure p^n (fluid-isph.md §2.5: warm start).
    Previous,
    /// Linear extrapolation in time, 2 p^n − p^(n−1): the pressure changes smoothly between
    /// steps, so the guess is one order closer (a standard warm start for time-dependent
    /// systems; measured in docs/isph-performance.md §8.3).
    #[default]
    Extrapolated,
}

/// Numerics of the ISPH scheme. Every default names its source.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IsphParams {
    /// Influence radius over particle diameter, r_e/d. Paper Table 1: 2.4.
    pub influence_radius_over_d: f64,
    /// Smoothing kernel (see [`KernelKind`]). Not stated in the paper; default Wendland C2.
    pub kernel: KernelKind,
    /// Density-relaxation coefficient α_d of paper eq. (5) at the reference time step
    /// `density_relaxation_reference_dt_s`. Paper Table 1: 5e-3.
    pub density_relaxation: f64,
    /// Time step at which `density_relaxation` applies. When a step uses another dt, α_d is
    /// scaled ∝ dt so that the relaxation time τ = dt/α_d stays 0.1 s (fluid-isph.md §2.1).
    /// Paper Table 1: 5e-4 s.
    pub density_relaxation_reference_dt_s: f64,
    /// The density-relaxation term is applied only where λ_min exceeds this: below it the
    /// kernel support is truncated (free surface, thin sheets) and ρ̂ < ρ0 does not mean
    /// expansion. Default: `lambda_inner` of the paper, 0.9 (measured need: `docs/isph.md`).
    pub density_relaxation_min_lambda: f64,
    /// Relative residual ‖b − K p‖/‖b‖ at which the PPE solve stops. fluid-isph.md §1 and §7.2
    /// recommend 1e-6; the default 1e-4 gives the same Martin & Moyce front to the printed digit,
    /// passes the hydrostatic and resolved-body accuracy tests, and needs about 40 % fewer
    /// iterations (docs/isph-performance.md §8.2–8.3). 1e-3 saves another 27 % of the iterations
    /// with the same fronts and forces, but fails the jittered-start tank test (63 % largest
    /// pressure deviation against 25 % allowed; that measure is noisy, docs/isph-performance.md
    /// §8.5), so it is opt-in.
    pub ppe_tolerance: f64,
    /// Iteration cap of the PPE solve; reaching it is a reported failure. 1000 (about 6× the
    /// measured cold-start Jacobi count at 128 000 particles, fluid-isph.md §2.5).
    pub ppe_max_iterations: usize,
    /// Initial guess of the PPE solve (see [`PpeInitialGuess`]). Default `extrapolated`
    /// (docs/isph-performance.md §8.3).
    pub ppe_initial_guess: PpeInitialGuess,
    /// PPE preconditioner (see [`PreconditionerKind`]).
    pub preconditioner: PreconditionerKind,
    /// λ_min at or below which a particle is on the free surface without a scan (splash).
    /// Paper eq. (11): 0.2.
    pub lambda_splash: f64,
    /// λ_min above which a particle is interior without a scan. Paper eq. (11): 0.9.
    pub lambda_inner: f64,
    /// Length h of Marrone's scan region (umbrella) over d. Marrone et al. 2010 use the
    /// smoothing length; fluid-isph.md §3.3 takes h = r_e/2 = 1.2 d for the seed kernel, which
    /// we keep for either kernel so the scan does not depend on the kernel choice.
    pub scan_length_over_d: f64,
    /// Outward normal of the stage-2 scan (see [`SurfaceNormal`]). Default: Marrone et al.
    /// 2010's kernel-gradient normal; the seed's ∇λ normal (eqs. (12)–(13)) is available but lost
    /// the direction in the thin dam-break front in our runs (`docs/isph.md`).
    pub surface_normal: SurfaceNormal,
    /// Flag a stage-2 candidate as free surface also when the umbrella along the λ_min
    /// eigen-direction of m_i is empty (an addition to Marrone et al. 2010: their normal tilts
    /// toward an edge of the free surface, whose particles then fill the umbrella of face
    /// particles next to it; measured in `docs/isph.md`).
    pub scan_eigen_direction: bool,
    /// Stage-2 scan: splash particles (λ_j ≤ `lambda_splash`, free surface by stage 1 of
    /// Marrone et al. 2010) do not cover a candidate's umbrella (an addition to Marrone et al.
    /// 2010: a detached droplet above a surface particle made it a PPE unknown with a one-sided
    /// support, whose negative pressure then threw it off the water; the sloshing tank blew up
    /// at the side-wall corners, `docs/isph.md` §2.7). Default true; false is Marrone's scan.
    pub scan_ignores_splash: bool,
    /// A particle whose λ_min is below that of the top layer of a flat free surface (computed
    /// for the kernel: 0.4926 Wendland C2, 0.4908 cubic spline, fluid-isph.md §3.1) is free
    /// surface without the stage-2 scan (an addition to Marrone et al. 2010: in a rough
    /// surface the umbrella of such a particle can be filled by its own surface neighbours; as a
    /// PPE unknown with that support the projection amplifies its normal velocity by 1.17 per
    /// step, which threw the jittered tank's surface particles to 2 m/s,
    /// `free_surface::marrone2010::flat_surface_lambda`). Default true; false is Marrone's rule.
    pub surface_below_flat_lambda: bool,
    /// Wall slip ratio s: 1 = free slip, 0 = no slip (fluid-isph.md §4.3 item 6).
    /// Paper Table 1: 1.0.
    pub slip_ratio: f64,
    /// Whether the viscous term ν∇²v of eq. (3) is evaluated (the paper includes it;
    /// ν = 1e-6 m²/s makes it negligible at d = 5 mm, so a case may skip it).
    pub viscous: bool,
    /// Use the renormalised gradient m_i⁻¹ Σ V (p_j − p_i)∇W_ij instead of paper eq. (8)
    /// (fluid-isph.md §2.2). Default true (`docs/isph.md` §2.2: with eq. (8) the still water
    /// column is unstable; the renormalised gradient keeps it at rest); false is the paper's
    /// eq. (8).
    pub corrected_gradient: bool,
    /// The renormalisation of `corrected_gradient` is applied only where λ_i exceeds this;
    /// below, m_i is too ill-conditioned and m_i⁻¹ would amplify noise (fluid-isph.md §2.2
    /// skips it below λ = 0.2).
    pub corrected_gradient_min_lambda: f64,
    /// Replace p_i in eq. (8) by p̂_i = min over i and its neighbours (the MPS gradient of
    /// Koshizuka & Oka 1996): all pressure forces then repel, which keeps particles from
    /// clustering. Not in the paper.
    pub gradient_min_reference: bool,
    /// Set negative pressures to zero after the solve (an MPS custom used by polymps,
    /// fluid-isph.md §2.5; not in the paper).
    pub clamp_negative_pressure: bool,
    /// Collision distance over d of the particle collision model (see
    /// `operators::collision`; polymps uses 0.85). 0 disables it. Not in the paper: without it
    /// particles sliding in the dam-break toe clump (pairs closer than 0.05 d measured) and the
    /// run blows up (`docs/isph.md`).
    pub collision_distance_over_d: f64,
    /// Restitution coefficient of the collision model. polymps: 0.2.
    pub collision_restitution: f64,
    /// Largest admissible CFL number v_max·dt/d; a step above it is refused. 1.0: no particle
    /// may travel more than one diameter per step (the neighbour lists and the collision model
    /// assume less). fluid-isph.md §2.6 recommends 0.24–0.3 for accuracy; the seed case runs
    /// at about 0.4, and the run-up jet after the dam-break impact briefly reaches 0.5 at
    /// d = 5 mm (measured, docs/isph.md).
    pub max_cfl: f64,
    /// Kernel sum Σ_j V_j W(c − x_j) below which a point's support counts as partial, so that a
    /// point reaction of eq. (24) is only partly spread at its centroid: the share
    /// Σ/`reaction_full_support` stays there
    /// and the rest goes to the sub-member's sampling point, where the fluid that produced the
    /// drag is (`crate::reactions`). Without it, a centroid reached by a thin toe while its
    /// sampling point one width upstream is already deep in the flow hands a whole sub-member's
    /// drag to two or three particles: at d = 5 mm in the paper's 5.1 case they were thrown
    /// back at 4–7 m/s and the run stopped on the CFL limit at step 343 (docs/isph.md). The
    /// paper is silent on partial support. Default 0: its literal eq. (24) (everything at the
    /// centroid whenever any particle is within r_e of it; only a centroid without any support
    /// hands its force to the sampling point). 0.9 (below the interior lattice sum, 0.98–1.0,
    /// so a submerged centroid keeps eq. (24) exactly) lets the d = 5 mm paper case run through,
    /// but the share it hands to the sampling point slows the very fluid that is sampled: at
    /// d = 10 mm it lowers the 5.1 peak from 16.0 to 11.2 N (docs/paper-reproduction.md), so it
    /// is not the default until that self-influence is resolved.
    pub reaction_full_support: f64,
    /// Keep the reaction-induced field (`Fluid::enable_induced_field`, docs/coupling.md "The
    /// reaction-induced velocity") even where the drag law does not use it, so that
    /// `forces.csv` reports `induced_v*` in any `coupling.sampled_velocity` mode (a
    /// diagnostic; it costs one more PPE solve per step). Default false: the field is kept only
    /// under `sampled_velocity = "induced"`.
    pub induced_field: bool,
    /// Safety-net distance over d: a particle closer than this to a wall after the position
    /// update is put back at this distance and its inward normal velocity removed
    /// (fluid-isph.md §4.3 item 8 suggests 0.25–0.5 d). Default 0.5: a particle stands for a
    /// cube of edge d, whose centre cannot come closer to a wall than d/2 (the resting lattice
    /// distance); free-surface particles (p = 0) get no pressure push from a wall, and closer
    /// particles overlap their own images (measured effect on the dam-break front:
    /// `docs/isph.md`).
    pub wall_min_distance_over_d: f64,
    /// The full kernel support at an obstacle's (or walled body's) convex edges and corners,
    /// the "Z_q only" rule of fluid-isph.md §4.3 item 1:
    /// - images across two or three faces of one obstacle: a particle diagonally off a convex
    ///   edge (corner) sees its neighbours reflected through the edge (corner), which fills the
    ///   solid quadrant (octant) behind both faces; the admission rules of the single images
    ///   still hold (every face near both particles, both T x_i and T x_j in solid), so the PPE
    ///   stays symmetric and no region is filled twice;
    /// - a pair whose segment cuts the box near an edge interacts unless the two lie beyond
    ///   opposite faces (a thin obstacle still separates the water on its two sides).
    ///
    /// Without them a particle off a convex edge misses part of its support and reads the edge
    /// as a free surface (p = 0): still water around a walled box flowed at 0.5 m/s into
    /// such gaps (docs/isph.md §3). Default true; false is the earlier single-image edge.
    pub convex_edge_support: bool,
    /// Disordered start (the stability suite's "particles jittered by 0.2 d"): every fluid
    /// particle's initial position is displaced by a uniform random vector in the cube
    /// ±`initial_jitter_over_d`·d per axis, then kept at least `wall_min_distance_over_d`·d
    /// from every wall (`crate::initial_jitter`). The reference density stays the perfect
    /// lattice's (ρ̂ normalised by the lattice kernel sum, fluid-isph.md §2.3), so the
    /// disorder is a perturbation of the rest state, not a new rest state. Range [0, 0.5]
    /// (0.5 d lets neighbours touch). Default 0: the lattice, as in the paper.
    pub initial_jitter_over_d: f64,
    /// Seed of the jitter's ChaCha8 generator (platform-independent, so a run is reproducible
    /// everywhere). Default 2026 (any fixed value; changing it gives another disorder).
    pub initial_jitter_seed: u64,
    /// Verlet skin over d (`neighbours::verlet`): the pair lists hold every pair within
    /// r_e + skin and are reused until a particle has moved more than skin/2; the cells of the
    /// search have edge r_e + skin. 0 rebuilds every step (lists of radius r_e, the original
    /// behaviour). Default 0: in the dam break a skin does not pay (searches stay frequent at
    /// 3 m/s and the larger cells coarsen the multigrid); water at rest gains (16 000-particle
    /// tank: neighbour phase 19 → 9 ms per step at 0.1 d), docs/isph-performance.md §8.1.
    pub neighbour_skin_over_d: f64,
    /// Laplacian regularisation η²/h² of F_ij = −W'(r) r/(r² + η²). Morris 1997: 0.01.
    pub laplacian_eta2_over_h2: f64,
    /// Damping ω of the Jacobi smoother of the multigrid preconditioner. 0.6: between the
    /// usual 2/3 for 7-point stencils and the smaller values wide particle stencils need
    /// (measured, `docs/isph.md`).
    pub multigrid_smoother_damping: f64,
    /// Multigrid cycle (see [`MultigridCycle`]). Default additive (fewest fine products per
    /// step; measured in `docs/isph.md`).
    pub multigrid_cycle: MultigridCycle,
    /// Pre- and post-smoothing sweeps per level of the multigrid V-cycle. 1 (measured,
    /// `docs/isph.md`).
    pub multigrid_smoothing_sweeps: usize,
}

impl Default for IsphParams {
    fn default() -> Self {
        IsphParams {
            influence_radius_over_d: 2.4,
            kernel: KernelKind::WendlandC2,
            density_relaxation: 5.0e-3,
            density_relaxation_reference_dt_s: 5.0e-4,
            density_relaxation_min_lambda: 0.9,
            ppe_tolerance: 1.0e-4,
            ppe_max_iterations: 1000,
            ppe_initial_guess: PpeInitialGuess::Extrapolated,
            preconditioner: PreconditionerKind::Multigrid,
            lambda_splash: 0.2,
            lambda_inner: 0.9,
            scan_length_over_d: 1.2,
            surface_normal: SurfaceNormal::KernelGradient,
            scan_eigen_direction: true,
            scan_ignores_splash: true,
            surface_below_flat_lambda: true,
            slip_ratio: 1.0,
            viscous: true,
            corrected_gradient: true,
            corrected_gradient_min_lambda: 0.2,
            clamp_negative_pressure: false,
            gradient_min_reference: false,
            collision_distance_over_d: 0.85,
            collision_restitution: 0.2,
            max_cfl: 1.0,
            reaction_full_support: 0.0,
            induced_field: false,
            wall_min_distance_over_d: 0.5,
            convex_edge_support: true,
            initial_jitter_over_d: 0.0,
            initial_jitter_seed: 2026,
            neighbour_skin_over_d: 0.0,
            laplacian_eta2_over_h2: 0.01,
            multigrid_smoother_damping: 0.6,
            multigrid_smoothing_sweeps: 1,
            multigrid_cycle: MultigridCycle::Additive,
        }
    }
}

impl IsphParams {
    /// Checks ranges; returns the first offending key.
    pub fn validate(&self) -> Result<(), FluidError> {
        let p = self;
        let pos = |name: &str, v: f64| -> Result<(), FluidError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(name, v, "must be finite and > 0"))
            }
        };
        if !(p.influence_radius_over_d.is_finite()
            && (1.5..=4.0).contains(&p.influence_radius_over_d))
        {
            return Err(invalid(
                "influence_radius_over_d",
                p.influence_radius_over_d,
                "must lie in [1.5, 4] (paper: 2.4)",
            ));
        }
        if !(p.density_relaxation.is_finite() && (0.0..1.0).contains(&p.density_relaxation)) {
            return Err(invalid(
                "density_relaxation",
                p.density_relaxation,
                "must lie in [0, 1)",
            ));
        }
        pos(
            "density_relaxation_reference_dt_s",
            p.density_relaxation_reference_dt_s,
        )?;
        if !(p.ppe_tolerance.is_finite() && p.ppe_tolerance > 0.0 && p.ppe_tolerance < 1.0) {
            return Err(invalid(
                "ppe_tolerance",
                p.ppe_tolerance,
                "must lie in (0, 1)",
            ));
        }
        if p.ppe_max_iterations == 0 {
            return Err(invalid("ppe_max_iterations", 0, "must be at least 1"));
        }
        if !(p.lambda_splash.is_finite()
            && p.lambda_inner.is_finite()
            && 0.0 <= p.lambda_splash
            && p.lambda_splash < p.lambda_inner
            && p.lambda_inner <= 1.5)
        {
            return Err(invalid(
                "lambda_splash/lambda_inner",
                (p.lambda_splash, p.lambda_inner),
                "need 0 <= lambda_splash < lambda_inner <= 1.5",
            ));
        }
        for (name, v) in [
            (
                "density_relaxation_min_lambda",
                p.density_relaxation_min_lambda,
            ),
            (
                "corrected_gradient_min_lambda",
                p.corrected_gradient_min_lambda,
            ),
        ] {
            if !(v.is_finite() && (0.0..=1.5).contains(&v)) {
                return Err(invalid(name, v, "must lie in [0, 1.5]"));
            }
        }
        pos("scan_length_over_d", p.scan_length_over_d)?;
        if p.scan_length_over_d * 2.0 > p.influence_radius_over_d + 1e-12 {
            return Err(invalid(
                "scan_length_over_d",
                p.scan_length_over_d,
                "the scan region (2 h) must fit inside the influence radius",
            ));
        }
        if !(p.slip_ratio.is_finite() && (0.0..=1.0).contains(&p.slip_ratio)) {
            return Err(invalid("slip_ratio", p.slip_ratio, "must lie in [0, 1]"));
        }
        pos("max_cfl", p.max_cfl)?;
        if !(p.reaction_full_support.is_finite() && (0.0..=2.0).contains(&p.reaction_full_support))
        {
            return Err(invalid(
                "reaction_full_support",
                p.reaction_full_support,
                "must lie in [0, 2]",
            ));
        }
        if !(p.wall_min_distance_over_d.is_finite()
            && (0.0..=0.5).contains(&p.wall_min_distance_over_d))
        {
            return Err(invalid(
                "wall_min_distance_over_d",
                p.wall_min_distance_over_d,
                "must lie in [0, 0.5]",
            ));
        }
        if !(p.initial_jitter_over_d.is_finite() && (0.0..=0.5).contains(&p.initial_jitter_over_d))
        {
            return Err(invalid(
                "initial_jitter_over_d",
                p.initial_jitter_over_d,
                "must lie in [0, 0.5]",
            ));
        }
        if !(p.neighbour_skin_over_d.is_finite() && (0.0..=1.0).contains(&p.neighbour_skin_over_d))
        {
            return Err(invalid(
                "neighbour_skin_over_d",
                p.neighbour_skin_over_d,
                "must lie in [0, 1]",
            ));
        }
        pos("laplacian_eta2_over_h2", p.laplacian_eta2_over_h2)?;
        if !(p.collision_distance_over_d.is_finite()
            && (0.0..1.0).contains(&p.collision_distance_over_d))
        {
            return Err(invalid(
                "collision_distance_over_d",
                p.collision_distance_over_d,
                "must lie in [0, 1)",
            ));
        }
        if !(p.collision_restitution.is_finite() && (0.0..=1.0).contains(&p.collision_restitution))
        {
            return Err(invalid(
                "collision_restitution",
                p.collision_restitution,
                "must lie in [0, 1]",
            ));
        }
        if !(p.multigrid_smoother_damping > 0.0 && p.multigrid_smoother_damping <= 1.0) {
            return Err(invalid(
                "multigrid_smoother_damping",
                p.multigrid_smoother_damping,
                "must lie in (0, 1]",
            ));
        }
        if p.multigrid_smoothing_sweeps == 0 || p.multigrid_smoothing_sweeps > 8 {
            return Err(invalid(
                "multigrid_smoothing_sweeps",
                p.multigrid_smoothing_sweeps,
                "must lie in 1..=8",
            ));
        }
        Ok(())
    }

    /// α_d used for a step of length `dt_s`: scaled ∝ dt (fluid-isph.md §2.1, §2.6).
    pub fn density_relaxation_for(&self, dt_s: f64) -> f64 {
        self.density_relaxation * dt_s / self.density_relaxation_reference_dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_paper_table1_values_and_valid() {
        let p = IsphParams::default();
        assert_eq!(p.influence_radius_over_d, 2.4);
        assert_eq!(p.density_relaxation, 5e-3);
        assert_eq!(p.lambda_splash, 0.2);
        assert_eq!(p.lambda_inner, 0.9);
        assert_eq!(p.slip_ratio, 1.0);
        p.validate().unwrap();
    }

    #[test]
    fn unknown_key_is_refused_and_partial_keys_default() {
        let e = serde_json::from_str::<IsphParams>(r#"{"ppe_tolerence": 1e-6}"#);
        assert!(e.is_err());
        let p: IsphParams =
            serde_json::from_str(r#"{"ppe_tolerance": 1e-7, "kernel": "cubic_spline"}"#).unwrap();
        assert_eq!(p.ppe_tolerance, 1e-7);
        assert_eq!(p.kernel, KernelKind::CubicSpline);
        assert_eq!(p.lambda_inner, 0.9);
    }

    #[test]
    fn out_of_range_values_name_the_key() {
        let p = IsphParams {
            slip_ratio: 1.5,
            ..Default::default()
        };
        let msg = p.validate().unwrap_err().to_string();
        assert!(msg.contains("slip_ratio"), "{msg}");
        for j in [-0.1, 0.51, f64::NAN] {
            let p = IsphParams {
                initial_jitter_over_d: j,
                ..Default::default()
            };
            let msg = p.validate().unwrap_err().to_string();
            assert!(msg.contains("initial_jitter_over_d"), "{msg}");
        }
    }

    #[test]
    fn relaxation_scales_with_dt() {
        let p = IsphParams::default();
        assert!((p.density_relaxation_for(2.5e-4) - 2.5e-3).abs() < 1e-15);
    }
}
