//! Numerical parameters of the ASI-Gauss solver, with the source of every default.
//!
//! All structs deserialize with `#[serde(default, deny_unknown_fields)]`, so a case file names only what
//! it changes, and a misspelt key is refused.

use serde::Deserialize;

/// Parameters of the ASI-Gauss beam solver (seed paper section 3; `structure-asigauss.md`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AsiGaussParams {
    /// Newmark beta. Default 4/9: seed paper below eq. (16), after Lynn & Isobe (2007).
    pub newmark_beta: f64,
    /// Newmark delta (gamma in most texts). Default 5/6: seed paper below eq. (16).
    pub newmark_delta: f64,
    /// ASI-Gauss members (two elements each) per structural member when the member does not say.
    /// Default 4: `structure-asigauss.md` §2.4 lesson 2 — loads between member ends (drag at sub-member
    /// centroids, eqs. (22)–(23)) break the cubic assumption of one member; 4 members keep the
    /// distributed-load deflection error below 1 % (table §2.4: 1.0076 for a cantilever).
    pub asi_members_per_member: usize,
    /// Rayleigh damping (none by default).
    pub damping: RayleighDamping,
    /// Plastic hinges (yield function in section forces) on or off. Default on: seed paper section 3.
    /// Members whose material has no yield stress stay elastic either way.
    pub plasticity: bool,
    /// Include the torsional moment in the yield function (`structure-asigauss.md` §2.5, bracketed
    /// term). Default true.
    pub yield_includes_torsion: bool,
    /// Geometric nonlinearity (updated Lagrangian, co-rotated element frames, `structure-asigauss.md`
    /// §2.6). Default on: needed for large deflections and for broken pieces that move.
    pub geometric_nonlinearity: bool,
    /// Fracture by the strain criterion eq. (17) on or off. Default off: switched on by the case
    /// (architecture: "fracture ... switched on by the case"). Only members whose material gives
    /// critical values can fracture.
    pub fracture: bool,
    /// Evaluate the axial term of eq. (17) with the tensile part of eps_zz only. Default false (the seed's
    /// eq. (17) squares eps_zz, so crushing counts too; `structure-asigauss.md` §4.1 suggests the option).
    pub fracture_axial_tension_only: bool,
    /// Particle-based contact (`structure-asigauss.md` §4.3).
    pub contact: ContactParams,
    /// Member end points closer than this are merged into one joint node, m. Default 1e-6 m
    /// (round-off of case coordinates; far below any member size).
    pub joint_merge_tolerance_m: f64,
    /// A step whose largest translational increment exceeds this is a divergence error, m.
    /// Default 1.0 m per step (at the seed's dt = 5e-4 s that is 2000 m/s: never physical).
    pub divergence_limit_m: f64,
    /// A step whose largest nodal rotation increment exceeds this is refused with
    /// [`crate::StructureError::RotationIncrement`] (state unchanged), rad. The one-step Newmark update
    /// moves nodes along the tangent of a rotation, so a member rotating by d theta per step is
    /// stretched by ~ d theta^2 / 2 and gains spurious strain energy. Default 0.05 rad: on a free steel
    /// bar spinning at 80 rad/s the energy never grew up to 0.037 rad per step and grew by 12 % at
    /// 0.070 rad (tests/stability.rs `free_spinning_bar_rotation_increment_limit`).
    pub rotation_increment_limit_rad: f64,
    /// Check the energy balance after every step and stop with [`crate::StructureError::EnergyGrowth`]
    /// when it is violated (see `energy_growth_limit`). Default on (the health check of
    /// `structure-asigauss.md` §3.3, "monitor ... energy balance"); costs one pass over nodes and
    /// elements per step (measured in `docs/asigauss.md`, "Cost of optional features").
    pub energy_check: bool,
    /// Energy-balance stop: the step fails when
    /// E(t) - E(0) - W_ext(t) > limit * (E(0) + sum |dW_ext|), with E = kinetic + elastic strain +
    /// contact penalty energy and W_ext the work of the loads (self-weight, prescribed and coupling loads;
    /// contact forces are internal to E). Newmark (4/9, 5/6), plasticity, fracture (released forces) and
    /// the contact dashpots only remove energy, so the left side stays <= 0 except for the penalty's
    /// activation lag: a contact detected at penetration delta_0 <= v_n dt starts with the energy
    /// 1/2 k_n delta_0^2 <= KE_impact (dt / dt_c)^2 (dt_c = delta_max / v_d, [`crate::integration::time_step`]), i.e. up
    /// to the impact energy per impact at the contact step limit (measured 0.98 at dt = dt_c, theory
    /// 0.98: tests/stability.rs `contact_drop_time_step_stress_quarter_to_eight_times_contact_limit`),
    /// removed again by the restitution dashpot within the contact. Default 1.0; a single-step excess
    /// above it is not yet a stop (see `energy_growth_steps`), an instability passes it within a few
    /// steps of exponential growth (measured: the trapezoidal rule on a bar spinning 1.6 rad per step
    /// is stopped at step 15, `free_spinning_bar_rotation_increment_limit`).
    pub energy_growth_limit: f64,
    /// Excesses below this are round-off, never a stop, J (a structure without loads has a zero energy
    /// scale). Default 1e-9 J: 1e-5 of the strain energy of the seed prism under a 1 N tip load
    /// (1.1e-4 J).
    pub energy_growth_floor_j: f64,
    /// The energy stop fires only after the excess has been above the limit and growing for this many
    /// consecutive steps. Default 3: an unstable mode grows every step, whereas the start-up overshoot of
    /// Newmark with delta > 1/2 (Hilber & Hughes 1978, "Collocation, dissipation and 'overshoot' for time
    /// integration schemes in structural dynamics", EESD 6) is a transient of the first step after a load
    /// applied at t = 0 (a_0 = M^-1 F on small nodal masses at dt >> 2 / omega_max) that decays from the
    /// next step on (measured: tests/stability.rs
    /// `stiff_short_cantilever_tip_impulse_stable_from_quarter_to_four_times_explicit_limit`, 0.42 of the
    /// work at dt = 5e-4 s and 72x at dt = 5e-3 s in step 1, then decaying to the static solution).
    pub energy_growth_steps: usize,
}

impl Default for AsiGaussParams {
    fn default() -> Self {
        AsiGaussParams {
            newmark_beta: 4.0 / 9.0,
            newmark_delta: 5.0 / 6.0,
            asi_members_per_member: 4,
            damping: RayleighDamping::default(),
            plasticity: true,
            yield_includes_torsion: true,
            geometric_nonlinearity: true,
            fracture: false,
            fracture_axial_tension_only: false,
            contact: ContactParams::default(),
            joint_merge_tolerance_m: 1e-6,
            divergence_limit_m: 1.0,
            rotation_increment_limit_rad: 0.05,
            energy_check: true,
            energy_growth_limit: 1.0,
            energy_growth_floor_j: 1e-9,
            energy_growth_steps: 3,
        }
    }
}

/// Rayleigh damping C = a0 M + a1 K0 (K0: elastic stiffness of the current configuration).
///
/// `structure-asigauss.md` §3.4: default C = 0 (fluid drag damps; the Newmark scheme with delta = 5/6
/// already dissipates). Mass-proportional damping also damps rigid-body motion of broken pieces: use it
/// only for quasi-static relaxation runs.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RayleighDamping {
    /// a0, 1/s. Default 0.
    pub mass_coefficient_per_s: f64,
    /// a1, s. Default 0.
    pub stiffness_coefficient_s: f64,
}

impl Default for RayleighDamping {
    fn default() -> Self {
        RayleighDamping {
            mass_coefficient_per_s: 0.0,
            stiffness_coefficient_s: 0.0,
        }
    }
}

/// Penalty-sphere contact between members and between members and walls (`structure-asigauss.md` §4.3,
/// a DEM-like stand-in for the particle-based contact model of Omura et al. 2023, whose equations are
/// not public).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactParams {
    /// Contact on or off. Default off: switched on by the case (architecture).
    pub enabled: bool,
    /// Member–member contact. Default true (when `enabled`).
    pub member_member: bool,
    /// Member–wall contact. Default true (when `enabled`).
    pub member_wall: bool,
    /// Normal coefficient of restitution e in (0, 1]. Default 0.3: §4.3 "e ~ 0.1–0.5 for debris".
    pub restitution: f64,
    /// Coulomb friction coefficient mu. Default 0.3: §4.3 "mu ~ 0.3–0.5".
    pub friction_coefficient: f64,
    /// Velocity below which Coulomb friction is regularised as viscous, m/s. Default 1e-3 m/s.
    pub friction_regularization_velocity_m_s: f64,
    /// Allowed penetration at the design impact velocity, as a fraction of the sphere radius.
    /// Default 0.05: §4.3 "delta_max ~ 0.02–0.05 r_c".
    pub penetration_tolerance_over_radius: f64,
    /// Impact velocity the penalty stiffness is designed for, m/s: k_n = m_eff v^2 / delta_max^2 (§4.3).
    /// Default 2 m/s (dam-break surge velocities of the seed's case are 1–2 m/s).
    pub design_impact_velocity_m_s: f64,
    /// Spacing of the spheres along an element, in sphere radii. Default 0.5: §4.3
    /// "n_a = ceil(l / (0.5 r_c))"; the surface between two spheres dips by r (1 - sqrt(1 - 1/16)) = 0.03 r.
    pub sphere_spacing_over_radius: f64,
    /// Spheres across the smaller side of the section (1 = one inscribed sphere; 3 gives corners as in §4.3
    /// "3x3 grid"). Default 1.
    pub spheres_across: usize,
    /// Element pairs closer than this gap (in sphere radii) in the initial configuration or right after a
    /// split are exempt from contact until they are farther apart (own choice; the seed's contact model
    /// is not public). Default 0.5: without a gap, the spheres of members meeting at a frame joint that
    /// start exactly touching (or a hair apart) come into contact with each other as the frame deforms:
    /// measured 290 such contacts at the end of the 102-member benchmark frame run
    /// (`benches/feature_cost.rs`, row "exemption gap 0"), none with 0.5.
    pub exemption_gap_over_radius: f64,
    /// Largest accepted time step as a multiple of the contact step limit delta_max / v_d
    /// ([`crate::integration::time_step`]: the step in which a sphere at the design velocity penetrates the allowed
    /// depth before the contact is detected). A larger dt is refused with
    /// [`crate::StructureError::TimeStepTooLarge`]. Default 1.0: at dt_c the penalty's activation lag
    /// already adds up to the impact energy for one contact step and the penetration reaches 1.4
    /// delta_max; at 2x, 4x it adds 4x, 16x (measured, `docs/asigauss.md` "Stability stress tests"). The
    /// seed's dt = 5e-4 s with its 0.05 m members is 0.8 dt_c.
    pub max_dt_over_contact_limit: f64,
    /// A step that leaves a contact penetration above this fraction of the sphere radius stops with
    /// [`crate::StructureError::ContactPenetration`] (beyond half a sphere, two spheres can pass each
    /// other within a few more steps and a box wall may push through the far face). Default 0.5.
    pub max_penetration_over_radius: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            enabled: false,
            member_member: true,
            member_wall: true,
            restitution: 0.3,
            friction_coefficient: 0.3,
            friction_regularization_velocity_m_s: 1e-3,
            penetration_tolerance_over_radius: 0.05,
            design_impact_velocity_m_s: 2.0,
            sphere_spacing_over_radius: 0.5,
            spheres_across: 1,
            exemption_gap_over_radius: 0.5,
            max_dt_over_contact_limit: 1.0,
            max_penetration_over_radius: 0.5,
        }
    }
}

/// Parameters of the quasi-static Newton solve ([`crate::Structure::solve_static`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StaticSolveParams {
    /// Newton iterations per load level. Default 100 (the tangent lacks the moment terms of the exact
    /// co-rotational geometric stiffness, so convergence is linear for large rotations).
    pub max_iterations: usize,
    /// Convergence when |r| <= tol * max(|F|, 1 N) over the free DOFs. Default 1e-9.
    pub relative_tolerance: f64,
    /// ... or when the last Newton correction is below this fraction of the accumulated increment
    /// (largest component). Default 1e-10: the residual of stiff members stalls at round-off
    /// (E A eps_machine ~ 1e-7 N for a steel 0.1 m section), long before the displacements stop changing.
    pub correction_tolerance: f64,
}

impl Default for StaticSolveParams {
    fn default() -> Self {
        StaticSolveParams {
            max_iterations: 100,
            relative_tolerance: 1e-9,
            correction_tolerance: 1e-10,
        }
    }
}

/// Parameters of the plastic-collapse search ([`crate::Structure::find_collapse_load_factor`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CollapseSearchParams {
    /// First load-factor increment. Default 0.05.
    pub initial_increment: f64,
    /// The search stops when the increment that fails is below this. Default 1e-4 (collapse load
    /// bracketed to 0.01 % of the reference load).
    pub min_increment: f64,
    /// Give up above this load factor. Default 1000.
    pub max_load_factor: f64,
    /// Newton settings per load level.
    pub newton: StaticSolveParams,
}

impl Default for CollapseSearchParams {
    fn default() -> Self {
        CollapseSearchParams {
            initial_increment: 0.05,
            min_increment: 1e-4,
            max_load_factor: 1000.0,
            newton: StaticSolveParams {
                max_iterations: 60,
                ..StaticSolveParams::default()
            },
        }
    }
}
