//! Shared helpers of the integration tests: scene builders and the Martin & Moyce (1952)
//! comparison (data: `shared/data/martin_moyce_1952_*.csv`, read from
//! `CARGO_MANIFEST_DIR/../../shared/data`).
#![allow(dead_code)]

use fluid_proc::{BoxFaces, BoxWalls, FluidSetup, IsphParams, WaterBlock};

/// Gravity magnitude of the paper (Table 1), m/s².
pub const G: f64 = 9.8;

/// Water block helper.
pub fn block(min: [f64; 3], max: [f64; 3]) -> WaterBlock {
    WaterBlock {
        min_m: min,
        max_m: max,
        initial_velocity_m_s: [0.0; 3],
    }
}

/// Generic scene: tank [0, tank] with open top, one water block.
pub fn scene(d: f64, tank: [f64; 3], water: WaterBlock, params: IsphParams) -> FluidSetup {
    FluidSetup {
        particle_diameter_m: d,
        dt_s: 5e-4,
        density_kg_m3: 1000.0,
        kinematic_viscosity_m2_s: 1e-6,
        gravity_m_s2: [0.0, 0.0, -G],
        tank: BoxWalls {
            min_m: [0.0; 3],
            max_m: tank,
            faces: BoxFaces::default(),
            periodic: [false; 3],
        },
        obstacles: vec![],
        polygons: vec![],
        water: vec![water],
        resolved_bodies: vec![],
        wave_makers: vec![],
        params,
    }
}

/// The paper's dam break (fluid-isph.md, paper.md): tank 0.8 × 0.2 × 0.5 m, column
/// a = 0.2 m wide, 0.2 m deep, 2a = 0.4 m high (Martin & Moyce n² = 2), free-slip walls.
pub fn dam_break(d: f64, params: IsphParams) -> FluidSetup {
    scene(d, [0.8, 0.2, 0.5], block([0.0; 3], [0.2, 0.2, 0.4]), params)
}

/// Reads a two-column CSV with `#` comments and one header line.
pub fn read_csv(name: &str) -> Vec<(f64, f64)> {
    let path = format!("{}/../../shared/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .map(|l| {
            let mut it = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect()
}

/// Piecewise-linear interpolation in a table sorted by its first column (clamped).
pub fn interp(table: &[(f64, f64)], x: f64) -> f64 {
    if x <= table[0].0 {
        return table[0].1;
    }
    for w in table.windows(2) {
        if x <= w[1].0 {
            let t = (x - w[0].0) / (w[1].0 - w[0].0);
            return w[0].1 + t * (w[1].1 - w[0].1);
        }
    }
    table[table.len() - 1].1
}

/// Front comparison of a simulated history (T, Z) with Martin & Moyce table 2 over
/// `t_range`, allowing the simulation to lead by any ΔT in [0, max_lead] (the best one is
/// chosen, in steps of 0.001): returns (max relative error, mean relative error, ΔT).
pub fn front_error(sim: &[(f64, f64)], t_range: (f64, f64), max_lead: f64) -> (f64, f64, f64) {
    let exp = read_csv("martin_moyce_1952_surge_front_n2_table2.csv");
    let mut best = (f64::INFINITY, f64::INFINITY, 0.0);
    let nlead = ((max_lead / 1e-3).round() as usize).max(1);
    for k in 0..=nlead {
        let lead = max_lead * k as f64 / nlead as f64;
        let mut emax: f64 = 0.0;
        let mut esum = 0.0;
        let mut n = 0;
        for &(t, z) in sim {
            if t < t_range.0 || t > t_range.1 {
                continue;
            }
            let ze = interp(&exp, t + lead);
            let e = (z - ze).abs() / ze;
            emax = emax.max(e);
            esum += e;
            n += 1;
        }
        if emax < best.0 {
            best = (emax, esum / n.max(1) as f64, lead);
        }
    }
    best
}

/// Residual-height comparison with Martin & Moyce table 6 (τ = t √(g/a), η = h/(n² a)) over
/// the table's τ range: max |η_sim − η_exp|.
pub fn height_error(sim: &[(f64, f64)]) -> f64 {
    let exp = read_csv("martin_moyce_1952_residual_height_n2_table6.csv");
    let tmax = exp[exp.len() - 1].0;
    sim.iter()
        .filter(|(tau, _)| *tau <= tmax)
        .map(|&(tau, eta)| (eta - interp(&exp, tau)).abs())
        .fold(0.0, f64::max)
}

/// A sampled history of (time, value) pairs.
pub type History = Vec<(f64, f64)>;

/// Runs the dam break to the time `t_end_s` and returns the front history (T = t √(2g/a),
/// Z = x_f/a) and the residual-height history (τ = t √(g/a), η = h/(2a)).
pub fn run_dam_break(d: f64, t_end_s: f64, params: IsphParams) -> (History, History) {
    let (front, height, _) = run_dam_break_timed(d, t_end_s, params);
    (front, height)
}

/// Run statistics: (particles, steps, wall time s, mean PPE iterations, max PPE iterations,
/// max CFL).
pub type RunStats = (usize, usize, f64, f64, usize, f64);

/// As [`run_dam_break`], also returning the run statistics.
pub fn run_dam_break_timed(
    d: f64,
    t_end_s: f64,
    params: IsphParams,
) -> (History, History, RunStats) {
    let a = 0.2;
    let mut f = fluid_proc::Fluid::new(dam_break(d, params)).expect("setup");
    let dt = 5e-4;
    let steps = (t_end_s / dt).round() as usize;
    let mut front = Vec::new();
    let mut height = Vec::new();
    let n = f.particles().id.len();
    let (mut its, mut itmax, mut cfl) = (0usize, 0usize, 0.0f64);
    let t0 = std::time::Instant::now();
    for s in 0..steps {
        let st = f.step(dt).unwrap_or_else(|e| panic!("step {s}: {e}"));
        its += st.ppe_iterations;
        itmax = itmax.max(st.ppe_iterations);
        cfl = cfl.max(st.cfl);
        if (s + 1) % 10 == 0 {
            let t = st.time_s;
            front.push((t * (2.0 * G / a).sqrt(), f.surge_front_x_m() / a));
            // Height at the back wall: the strip of the first two particle layers.
            height.push((t * (G / a).sqrt(), f.column_height_m(2.0 * d) / (2.0 * a)));
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    (
        front,
        height,
        (n, steps, wall, its as f64 / steps as f64, itmax, cfl),
    )
}
