//! Martin & Moyce (1952) n² = 2 front in a thin slice of the paper's tank: the column is
//! 0.2 m × `width` × 0.4 m between free-slip side walls, so the flow is the two-dimensional one
//! of the full tank at a fraction of the particles (a resolution study of the front).
//!
//! `cargo run --release -p fluid-proc --example front_study -- d_m width_m [t_end_s] [params_json]`
//! e.g. `-- 0.005 0.02 0.357 '{"slip_ratio": 0.0}'`.
use fluid_proc::*;
#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let d: f64 = arg(1).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let w: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(0.04);
    let t_end: f64 = arg(3).and_then(|s| s.parse().ok()).unwrap_or(0.357);
    let params: IsphParams = arg(4)
        .map(|s| serde_json::from_str(&s).expect("params json"))
        .unwrap_or_default();
    let setup = common::scene(
        d,
        [0.8, w, 0.5],
        common::block([0.0; 3], [0.2, w, 0.4]),
        params,
    );
    let mut f = Fluid::new(setup).expect("setup");
    let (a, g, dt) = (0.2f64, common::G, 5e-4);
    let n = f.particles().id.len();
    let t0 = std::time::Instant::now();
    let steps = (t_end / dt).round() as usize;
    let mut done = 0;
    let mut front = Vec::new();
    let (mut step_s, mut probe_s) = (0.0, 0.0);
    for s in 0..steps {
        let ts = std::time::Instant::now();
        if let Err(e) = f.step(dt) {
            println!("stopped: {e}");
            break;
        }
        step_s += ts.elapsed().as_secs_f64();
        done += 1;
        // Both probes after every step, as the participant binary evaluates them.
        let tp = std::time::Instant::now();
        let xf = f.surge_front_x_m();
        let _ = f.column_height_m(2.0 * d);
        probe_s += tp.elapsed().as_secs_f64();
        if (s + 1) % 10 == 0 {
            let t = f.time_s();
            front.push((t * (2.0 * g / a).sqrt(), xf / a));
            if (s + 1) % 100 == 0 {
                // The toe: fluid particles within 4 d of the front.
                let v = f.particles();
                let (mut cnt, mut fs, mut zmax, mut vx) = (0, 0, 0.0f64, 0.0);
                for i in 0..v.id.len() {
                    let x = v.positions_m[i];
                    if v.kind[i] == ParticleKind::Fluid && x[0] > xf - 4.0 * d && x[0] < xf {
                        cnt += 1;
                        fs += v.free_surface[i] as usize;
                        zmax = zmax.max(x[2]);
                        vx += v.velocities_m_s[i][0];
                    }
                }
                println!(
                    "t = {t:.3} T = {:.3} Z = {:.3}  toe (4 d): {cnt} particles, {fs} free surface, top z = {:.4} m, mean u = {:.3} m/s",
                    t * (2.0 * g / a).sqrt(),
                    xf / a,
                    zmax,
                    vx / cnt.max(1) as f64
                );
            }
        }
    }
    // The criterion's lead bound (docs/isph.md §9), then the study's 0.2 and 0.4.
    let (emax, emean, lead) = common::front_error(&front, (0.8, 2.5), 0.3);
    let (e2, _, l2) = common::front_error(&front, (0.8, 2.5), 0.2);
    let (e0, _, _) = common::front_error(&front, (0.8, 2.5), 0.0);
    let (e4, _, l4) = common::front_error(&front, (0.8, 2.5), 0.4);
    println!(
        "probes: {:.2} ms per step ({:.2} % of the step time)",
        1e3 * probe_s / done.max(1) as f64,
        100.0 * probe_s / step_s
    );
    println!(
        "d = {d}: {n} particles, {:.0} s; front max error {:.2} % (mean {:.2} %) at lead {lead:.3} (lead <= 0.3); lead <= 0.2: {:.2} % at {l2:.3}; no lead {:.2} %; lead <= 0.4: {:.2} % at {l4:.3}",
        t0.elapsed().as_secs_f64(),
        100.0 * emax,
        100.0 * emean,
        100.0 * e2,
        100.0 * e0,
        100.0 * e4
    );
}
