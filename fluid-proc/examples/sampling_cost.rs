//! Cost of `Fluid::sample` for the sample points of tall members (docs/isph.md §4): the
//! paper's dam break at d = 10 mm (16 000 particles) at t = 0, and 1000 points on a vertical
//! line from z = 0 to 1 m, once through the water column (x = 0.1 m, 58 % of the points more
//! than r_e above the water) and once downstream of it (x = 0.6 m, every point more than r_e
//! from the column). Prints the time per call and the points answered without a search.
//!
//! `cargo run --release -p fluid-proc --example sampling_cost`
use fluid_proc::*;
#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let mut f = Fluid::new(common::dam_break(0.01, IsphParams::default())).expect("setup");
    f.update_diagnostics();
    let n_pts = 1000;
    let reps = 200;
    println!("| member line | points | skipped per call | µs per call |");
    println!("|---|---|---|---|");
    for x in [0.1, 0.6] {
        let pts: Vec<[f64; 3]> = (0..n_pts)
            .map(|k| [x, 0.1, (k as f64 + 0.5) / n_pts as f64])
            .collect();
        let mut out = vec![PointSample::default(); n_pts];
        f.sample(&pts, &mut out);
        let _ = f.step(5e-4).expect("step"); // resets the skip count
        let t0 = std::time::Instant::now();
        for _ in 0..reps {
            f.sample(&pts, &mut out);
        }
        let us = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
        let st = f.step(5e-4).expect("step");
        println!(
            "| x = {x} m | {n_pts} | {} | {us:.0} |",
            st.n_samples_skipped / reps
        );
    }
}
