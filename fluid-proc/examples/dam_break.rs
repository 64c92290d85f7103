//! Martin & Moyce (1952) n² = 2 dam break in the paper's tank (0.8 × 0.2 × 0.5 m, column
//! 0.2 × 0.2 × 0.4 m), with the default parameters; prints the front, the column height and
//! the PPE statistics, and the front error against the experiment.
//!
//! `cargo run --release -p fluid-proc --example dam_break -- [d_m] [t_end_s] [jacobi|multigrid]`
use fluid_proc::*;
#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let d: f64 = arg(1).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let t_end: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(0.36);
    let preconditioner = match arg(3).as_deref() {
        Some("jacobi") => PreconditionerKind::Jacobi,
        _ => PreconditionerKind::Multigrid,
    };
    let params = IsphParams {
        preconditioner,
        ..Default::default()
    };
    let mut f = Fluid::new(common::dam_break(d, params)).expect("setup");
    let (a, g, dt) = (0.2f64, common::G, 5e-4);
    println!("particles: {}", f.particles().id.len());
    let t0 = std::time::Instant::now();
    let steps = (t_end / dt).round() as usize;
    let (mut its, mut front) = (0usize, Vec::new());
    for s in 0..steps {
        let st = match f.step(dt) {
            Ok(st) => st,
            Err(e) => {
                println!("error: {e}");
                return;
            }
        };
        its += st.ppe_iterations;
        if (s + 1) % 10 == 0 {
            front.push((st.time_s * (2.0 * g / a).sqrt(), f.surge_front_x_m() / a));
        }
        if (s + 1) % 40 == 0 {
            println!(
                "t = {:.3} s  T = {:.3}  Z = {:.3}  eta = {:.3}  PPE it = {:3}  fs = {:5}  vmax = {:.2} m/s  step {:.3} s",
                st.time_s,
                st.time_s * (2.0 * g / a).sqrt(),
                f.surge_front_x_m() / a,
                f.column_height_m(2.0 * d) / (2.0 * a),
                st.ppe_iterations,
                st.n_free_surface,
                st.max_speed_m_s,
                st.timings.total_s()
            );
        }
    }
    let (emax, emean, lead) = common::front_error(&front, (0.8, 2.5), 0.2);
    println!(
        "front error vs Martin & Moyce (0.8 <= T <= 2.5): max {:.2} %, mean {:.2} %, lead {lead:.3}",
        100.0 * emax,
        100.0 * emean
    );
    println!(
        "wall {:.1} s, mean PPE iterations {:.1}",
        t0.elapsed().as_secs_f64(),
        its as f64 / steps as f64
    );
}
