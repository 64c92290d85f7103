//! Throughput benchmark of the ISPH solver on the Martin & Moyce dam break (paper tank
//! 0.8 × 0.2 × 0.5 m, column 0.2 × 0.2 × 0.4 m) at d = 10 mm (16 000 particles) and
//! d = 5 mm (128 000 particles).
//!
//! Run: `cargo bench -p fluid-proc --bench isph_throughput`
//! Environment: `BENCH_STEPS_16K` (default 200), `BENCH_STEPS_128K` (default 100),
//! `BENCH_PRECONDITIONER` (`multigrid` | `jacobi`), `BENCH_ONLY` (`16k` | `128k`),
//! `BENCH_SKIN` (`neighbour_skin_over_d`, default 0), `BENCH_PPE_TOLERANCE` (default: the
//! solver's),
//! `BENCH_SCENE=tank` (water at rest,
//! 0.4 × 0.2 × 0.2 m in a 0.4 × 0.2 × 0.3 m tank: the same particle counts, no motion),
//! `BENCH_PARAMS` (an `IsphParams` JSON object, e.g. `'{"multigrid_smoothing_sweeps": 2}'`,
//! the base the variables above override).
//! Prints one row per size: particle-steps per second, the time split by phase, PPE
//! iterations per step and the peak resident memory of the process.

use std::time::Instant;

use fluid_proc::{
    BoxFaces, BoxWalls, Fluid, FluidSetup, IsphParams, MultigridCycle, PhaseTimes,
    PreconditionerKind, WaterBlock,
};

fn setup(d: f64, pre: PreconditionerKind) -> FluidSetup {
    let base = base_params();
    let tank = std::env::var("BENCH_SCENE").as_deref() == Ok("tank");
    let (tank_max, water_max) = if tank {
        ([0.4, 0.2, 0.3], [0.4, 0.2, 0.2])
    } else {
        ([0.8, 0.2, 0.5], [0.2, 0.2, 0.4])
    };
    FluidSetup {
        particle_diameter_m: d,
        dt_s: 5e-4,
        density_kg_m3: 1000.0,
        kinematic_viscosity_m2_s: 1e-6,
        gravity_m_s2: [0.0, 0.0, -9.8],
        tank: BoxWalls {
            min_m: [0.0; 3],
            max_m: tank_max,
            faces: BoxFaces::default(),
            periodic: [false; 3],
        },
        obstacles: vec![],
        polygons: vec![],
        water: vec![WaterBlock {
            min_m: [0.0; 3],
            max_m: water_max,
            initial_velocity_m_s: [0.0; 3],
        }],
        resolved_bodies: vec![],
        wave_makers: vec![],
        params: IsphParams {
            preconditioner: pre,
            multigrid_cycle: match std::env::var("BENCH_CYCLE").as_deref() {
                Ok("multiplicative") => MultigridCycle::Multiplicative,
                Ok("additive") => MultigridCycle::Additive,
                _ => base.multigrid_cycle,
            },
            neighbour_skin_over_d: std::env::var("BENCH_SKIN")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(base.neighbour_skin_over_d),
            ppe_tolerance: std::env::var("BENCH_PPE_TOLERANCE")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(base.ppe_tolerance),
            ..base
        },
    }
}

/// `BENCH_PARAMS` as `IsphParams` (defaults where unset).
fn base_params() -> IsphParams {
    match std::env::var("BENCH_PARAMS") {
        Ok(json) => serde_json::from_str(&json)
            .unwrap_or_else(|e| panic!("BENCH_PARAMS = {json}: not an IsphParams object: {e}")),
        Err(_) => IsphParams::default(),
    }
}

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).map(|v| v.parse::<f64>().ok()))
                .flatten()
        })
        .map(|kib| kib / 1024.0)
        .unwrap_or(f64::NAN)
}

fn main() {
    let pre = match std::env::var("BENCH_PRECONDITIONER").as_deref() {
        Ok("jacobi") => PreconditionerKind::Jacobi,
        _ => PreconditionerKind::Multigrid,
    };
    let steps = |k: &str, default: usize| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    let only = std::env::var("BENCH_ONLY").unwrap_or_default();
    let mut cases = Vec::new();
    if only != "128k" {
        cases.push((0.01, steps("BENCH_STEPS_16K", 200)));
    }
    if only != "16k" {
        cases.push((0.005, steps("BENCH_STEPS_128K", 100)));
    }
    println!(
        "threads = {}, preconditioner = {pre:?}, skin = {} d, cycle = {}",
        rayon::current_num_threads(),
        std::env::var("BENCH_SKIN").unwrap_or_else(|_| "0".into()),
        std::env::var("BENCH_CYCLE").unwrap_or_else(|_| "additive".into())
    );
    println!(
        "{:>9} {:>6} {:>12} {:>9} {:>8} {:>8} | {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} | {:>6} {:>5} | {:>8}",
        "particles",
        "steps",
        "p-steps/s",
        "s/step",
        "neigh_ms",
        "searches",
        "neigh%",
        "dens%",
        "fs%",
        "asm%",
        "solve%",
        "rest%",
        "it/st",
        "itmax",
        "peakMiB"
    );
    for (d, n) in cases {
        let mut f = Fluid::new(setup(d, pre)).expect("setup");
        let np = f.particles().id.len();
        let mut tot = PhaseTimes::default();
        let mut its = 0usize;
        let mut itmax = 0usize;
        let mut searches = 0usize;
        let t0 = Instant::now();
        for _ in 0..n {
            let st = f.step(5e-4).expect("step");
            searches += st.neighbour_search as usize;
            tot.add(&st.timings);
            its += st.ppe_iterations;
            itmax = itmax.max(st.ppe_iterations);
        }
        let wall = t0.elapsed().as_secs_f64();
        let pc = |x: f64| 100.0 * x / tot.total_s();
        println!(
            "{:>9} {:>6} {:>12.3e} {:>9.4} {:>8.2} {:>8} | {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1} | {:>6.1} {:>5} | {:>8.0}",
            np,
            n,
            (np * n) as f64 / wall,
            wall / n as f64,
            1e3 * tot.neighbours_s / n as f64,
            searches,
            pc(tot.neighbours_s),
            pc(tot.density_s),
            pc(tot.free_surface_s),
            pc(tot.ppe_assembly_s),
            pc(tot.ppe_solve_s),
            pc(tot.rest_s),
            its as f64 / n as f64,
            itmax,
            peak_rss_mib()
        );
    }
}
