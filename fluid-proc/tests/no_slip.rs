//! Slip ratio (fluid-isph.md §4.3 items 5–6): no-slip walls act in the viscous term only, the
//! divergence of v* mirrors the normal velocity whatever the slip ratio.
//!
//! Reference for the no-slip case: the start-up of body-force-driven flow in a rectangular
//! duct, the classical double sine-series solution of ∂u/∂t = g + ν∇²u with u = 0 on the walls
//! (e.g. White, *Viscous Fluid Flow*, §3-3; the two-plate Stokes series extended to two
//! directions):
//!
//! ```text
//! u(x, y, t) = Σ_{m,n odd} 16 g / (π² m n ν k²) (1 − exp(−ν k² t)) sin(mπx/a) sin(nπy/b),
//! k² = (mπ/a)² + (nπ/b)².
//! ```
//!
//! The scene realises it without periodic boundaries: a water column between four vertical
//! walls, open at the top and the bottom, falls under gravity. Its ends are free surfaces
//! (p = 0), the flow is parallel and divergence-free, so the middle of the column is the duct
//! problem; it is compared at mid-height, more than √(νt) + 2 r_e from either end.

mod common;

use common::{G, front_error, run_dam_break};
use fluid_proc::{BoxFaces, BoxWalls, Fluid, FluidSetup, IsphParams, WaterBlock};

/// Duct widths and column height, m; particle diameter d = 10 mm.
const A: f64 = 0.1;
const B: f64 = 0.2;
const H: f64 = 0.3;
const D: f64 = 0.01;
/// ν = 0.01 m²/s develops the duct flow in a short run: ν k₁₁² = 12.3 1/s, so the slowest
/// mode is 71 % developed at t = 0.1 s (100 steps of 1 ms; the viscous limit
/// 0.125 h²/ν is 1.8 ms).
const NU: f64 = 0.01;
const DT: f64 = 1e-3;

/// A duct of widths `s` A × `s` B at ν = s² NU: the same flow in units of the duct, with `s`
/// times the particles across (a refinement study at fixed d).
#[derive(Clone, Copy)]
struct Duct {
    s: f64,
}

impl Duct {
    fn a(self) -> f64 {
        self.s * A
    }
    fn b(self) -> f64 {
        self.s * B
    }
    fn nu(self) -> f64 {
        self.s * self.s * NU
    }
    fn dt(self) -> f64 {
        // The viscous limit 0.125 h²/ν scales with 1/s².
        DT / (self.s * self.s).ceil()
    }
}

fn falling_column(duct: Duct, slip_ratio: f64) -> FluidSetup {
    FluidSetup {
        particle_diameter_m: D,
        dt_s: duct.dt(),
        density_kg_m3: 1000.0,
        kinematic_viscosity_m2_s: duct.nu(),
        gravity_m_s2: [0.0, 0.0, -G],
        tank: BoxWalls {
            min_m: [0.0; 3],
            max_m: [duct.a(), duct.b(), H],
            faces: BoxFaces {
                z_min: false,
                z_max: false,
                ..BoxFaces::default()
            },
            periodic: [false; 3],
        },
        obstacles: vec![],
        polygons: vec![],
        water: vec![WaterBlock {
            min_m: [0.0; 3],
            max_m: [duct.a(), duct.b(), H],
            initial_velocity_m_s: [0.0; 3],
        }],
        resolved_bodies: vec![],
        wave_makers: vec![],
        params: IsphParams {
            slip_ratio,
            ..IsphParams::default()
        },
    }
}

/// Duct start-up velocity (magnitude, along g) at (x, y) and time t for viscosity `nu`, the
/// series above to m, n ≤ 199 (truncation below 1e-6 of the centre value).
fn duct_series(x: f64, y: f64, t: f64, nu: f64, a: f64, b: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut u = 0.0;
    for m in (1..200).step_by(2) {
        for n in (1..200).step_by(2) {
            let (mf, nf) = (m as f64, n as f64);
            let k2 = (mf * pi / a).powi(2) + (nf * pi / b).powi(2);
            u += 16.0 * G / (pi * pi * mf * nf * nu * k2)
                * (1.0 - (-nu * k2 * t).exp())
                * (mf * pi * x / a).sin()
                * (nf * pi * y / b).sin();
        }
    }
    u
}

/// Runs the falling column for `steps` and returns, for the particles in the middle slab
/// (|z − z_mid| < 2 d of the column's current mid-height), (x, y, −v_z), plus the time.
fn run_column(duct: Duct, slip_ratio: f64, t_end: f64) -> (Vec<(f64, f64, f64)>, f64) {
    let mut f = Fluid::new(falling_column(duct, slip_ratio)).unwrap();
    let steps = (t_end / duct.dt()).round() as usize;
    for s in 0..steps {
        let st = f
            .step(duct.dt())
            .unwrap_or_else(|e| panic!("step {s}: {e}"));
        assert!(st.max_speed_m_s.is_finite());
    }
    let v = f.particles();
    let (zlo, zhi) = v
        .positions_m
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x[2]), b.max(x[2]))
        });
    let zmid = 0.5 * (zlo + zhi);
    let out = v
        .positions_m
        .iter()
        .zip(v.velocities_m_s)
        .filter(|(x, _)| (x[2] - zmid).abs() < 2.0 * D)
        .map(|(x, u)| (x[0], x[1], -u[2]))
        .collect();
    (out, f.time_s())
}

/// ∇²(z²)/2 of the Morris Laplacian 2 Σ V F_ij (f_j − f_i) on the unit cubic lattice with the
/// default kernel (Wendland C2, h = 1.2 d, support 2.4 d, η² = 0.01 h²; Wendland 1995 with
/// σ = 21/(16π h³)), F = −W'(r) r/(r² + η²): the factor by which the discrete viscous term
/// scales ν on a lattice (1 for an exact Laplacian). Evaluated here from the kernel formula.
fn lattice_laplacian_factor() -> f64 {
    let h = 1.2;
    let sigma = 21.0 / (16.0 * std::f64::consts::PI * h * h * h);
    let eta2 = 0.01 * h * h;
    let mut s = 0.0;
    for i in -3i32..=3 {
        for j in -3i32..=3 {
            for k in -3i32..=3 {
                let r = ((i * i + j * j + k * k) as f64).sqrt();
                if r == 0.0 || r >= 2.4 {
                    continue;
                }
                let q = r / h;
                let dw = -5.0 * q * sigma * (1.0 - 0.5 * q).powi(3) / h;
                s += 2.0 * (-dw * r / (r * r + eta2)) * (k * k) as f64;
            }
        }
    }
    s / 2.0
}

/// No slip (s = 0): the mid-height velocity follows the duct series at t = 0.1 s within 4 % of
/// the series' centre value (measured 3.16 %). The discrete viscous term on the lattice is
/// 2.4 % weak (factor 0.9763 from [`lattice_laplacian_factor`]: Wendland C2 is not normalised
/// for the Laplacian), so the flow develops as with a 2.4 % smaller ν; against the series with
/// that effective ν the error must be within 3 % (measured 2.18 %: the resolution of the
/// profile, 10 particles across; it falls to 1.35 % at 20 across, the ignored test below).
/// A free-slip wall would give a plug flow 30 % faster at the centre and fail by far.
#[test]
fn duct_start_up_no_slip_matches_series_solution() {
    let (err, err_eff) = duct_errors(Duct { s: 1.0 });
    assert!(err < 0.04, "max error {err}");
    assert!(err_eff < 0.03, "max error {err_eff}");
}

/// Refinement of the duct test: twice the particles across (duct 0.2 × 0.4 m at ν = 0.04
/// m²/s, 24 000 particles, 73 s). Measured: the error against the effective-ν series falls
/// from 2.18 % to 1.35 %, against the nominal one from 3.16 % to 2.43 % (toward the 2.4 %
/// lattice defect). Run with
/// `cargo test --release -p fluid-proc --test no_slip -- --ignored --nocapture`.
#[test]
#[ignore]
fn duct_start_up_no_slip_refined() {
    let (_, coarse) = duct_errors(Duct { s: 1.0 });
    let (err, err_eff) = duct_errors(Duct { s: 2.0 });
    assert!(err < 0.03, "max error {err}");
    // Convergence: at least a factor 1.4 per doubling (first order near the walls, where the
    // image no-slip condition sits d/2 from the first particle layer).
    assert!(err_eff < coarse / 1.4, "{err_eff} vs {coarse}");
}
/// Largest error of the mid-height velocity against the series at t = 0.1 s, relative to the
/// series' centre value: (nominal ν, lattice-effective ν).
fn duct_errors(duct: Duct) -> (f64, f64) {
    let (samples, t) = run_column(duct, 0.0, 0.1);
    let factor = lattice_laplacian_factor();
    assert!((factor - 0.9763).abs() < 1e-3, "{factor}");
    let (a, b, nu) = (duct.a(), duct.b(), duct.nu());
    let umax = duct_series(0.5 * a, 0.5 * b, t, nu, a, b);
    let (mut err, mut err_eff): (f64, f64) = (0.0, 0.0);
    for &(x, y, u) in &samples {
        err = err.max((u - duct_series(x, y, t, nu, a, b)).abs());
        err_eff = err_eff.max((u - duct_series(x, y, t, factor * nu, a, b)).abs());
    }
    println!(
        "duct x{}: t = {t:.3} s, series centre {umax:.4} m/s, max error {:.2} % (nominal nu), {:.2} % (nu x {factor:.4}) over {} particles",
        duct.s,
        100.0 * err / umax,
        100.0 * err_eff / umax,
        samples.len()
    );
    assert!(samples.len() >= 400, "{}", samples.len());
    (err / umax, err_eff / umax)
}

/// Free slip (s = 1): the same column falls as a rigid block, v_z = −g t to 1e-6 g t (round-off
/// of the CG solution; any shear from the walls would show at the 1e-2 level within 0.05 s).
#[test]
fn free_slip_column_falls_without_shear() {
    let (samples, t) = run_column(Duct { s: 1.0 }, 1.0, 0.05);
    let mut err: f64 = 0.0;
    for &(_, _, u) in &samples {
        err = err.max((u - G * t).abs());
    }
    println!("free slip: max |u − g t| = {err:.3e} m/s at t = {t:.3}");
    assert!(err < 1e-6 * G * t, "{err}");
}

/// The paper's dam break at d = 20 mm with no-slip walls runs to T = 1.5 (t = 0.15 s) without
/// the CFL stop; its front is not ahead of the free-slip front (floor friction can only slow
/// it; 0.02 of Z is one particle at d = 20 mm of noise) and stays within 3 % of Martin & Moyce
/// over 0.8 ≤ T ≤ 1.5 at the best lead ΔT ≤ 0.3 (the lead bound and error of the validation
/// criterion, docs/isph.md §9, on this coarse CI-speed run; measured 1.43 % at lead 0.111, as
/// free slip). Before the divergence fix the d = 5 mm slice ran away at step 258 and the
/// d = 20 mm front ran ahead of free slip (docs/isph.md §3.1).
#[test]
fn martin_moyce_no_slip_d20mm_short_runs_without_cfl_stop() {
    let (free, _) = run_dam_break(0.02, 0.15, IsphParams::default());
    let params = IsphParams {
        slip_ratio: 0.0,
        ..IsphParams::default()
    };
    let (front, _) = run_dam_break(0.02, 0.15, params);
    let (emax, _, lead) = front_error(&front, (0.8, 1.5), 0.3);
    let (zf, zn) = (free.last().unwrap().1, front.last().unwrap().1);
    println!(
        "no slip d = 20 mm: front error {:.2} % at lead {lead:.3}; Z at T = 1.5: {zn:.3} (free slip {zf:.3})",
        100.0 * emax
    );
    assert!(
        zn <= zf + 0.02,
        "no-slip front {zn} ahead of free slip {zf}"
    );
    assert!(emax <= 0.03, "front error {emax} at lead {lead}");
}
