//! Sloshing tank (briefs/slosh_case.toml): 0.4 × 0.2 × 0.3 m open tank, water 0.18 m deep plus a
//! 0.1 × 0.2 × 0.04 m hump at x = 0 that collapses into a gentle sloshing wave. Prints the
//! mechanical energy KE + PE of the water and the fastest particle.
//!
//! `cargo run --release -p fluid-proc --example slosh -- d_m t_end_s [params_json] [print_every_s]`
//! (params_json may be '' for the defaults). Optional traces: `SLOSH_WATCH=t0,t1,every,xc,yc`
//! prints the particles within 1.5 d of the vertical line (xc, yc) above z = 0.13 m,
//! `SLOSH_FAST=t0,t1,every,n` the n fastest particles, every `every` steps in [t0, t1].
//! docs/isph.md §2.7.
use fluid_proc::*;
#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let d: f64 = arg(1).and_then(|s| s.parse().ok()).unwrap_or(0.02);
    let t_end: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(6.0);
    let params: IsphParams = arg(3)
        .filter(|s| !s.is_empty())
        .map(|s| serde_json::from_str(&s).expect("params json"))
        .unwrap_or_default();
    let every_s: f64 = arg(4).and_then(|s| s.parse().ok()).unwrap_or(0.05);
    let mut setup = common::scene(
        d,
        [0.4, 0.2, 0.3],
        common::block([0.0; 3], [0.4, 0.2, 0.18]),
        params,
    );
    setup
        .water
        .push(common::block([0.0, 0.0, 0.18], [0.1, 0.2, 0.22]));
    let mut f = Fluid::new(setup).expect("setup");
    let dt = 5e-4;
    let g = common::G;
    let m = 1000.0 * d * d * d;
    let energy = |f: &Fluid| {
        let v = f.particles();
        let (mut ke, mut pe) = (0.0, 0.0);
        for i in 0..v.id.len() {
            if v.kind[i] != ParticleKind::Fluid {
                continue;
            }
            let u = v.velocities_m_s[i];
            ke += 0.5 * m * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            pe += m * g * v.positions_m[i][2];
        }
        (ke, pe)
    };
    let (ke0, pe0) = energy(&f);
    let e0 = ke0 + pe0;
    let steps = (t_end / dt).round() as usize;
    let every = ((every_s / dt).round() as usize).max(1);
    let mut emin = e0;
    let mut max_rise = 0.0f64;
    let (mut ncoll, mut nwall) = (0usize, 0usize);
    let t0 = std::time::Instant::now();
    println!(
        "# n = {}  E0 = {e0:.5} J (PE rel. to z = 0)",
        f.n_fluid_particles()
    );
    println!(
        "# t  KE  E-E0  E-min(E)  vol/vol0-1  vmax  [id x y z fs lambda p]  coll/step wall/step  ppe_it"
    );
    for s in 0..steps {
        let st = match f.step(dt) {
            Ok(st) => st,
            Err(e) => {
                println!("stopped at t = {:.4}: {e}", f.time_s());
                break;
            }
        };
        ncoll += st.n_collisions;
        nwall += st.n_wall_corrections;
        let (ke, pe) = energy(&f);
        let e = ke + pe;
        emin = emin.min(e);
        max_rise = max_rise.max(e - emin);
        if let Ok(w) = std::env::var("SLOSH_WATCH") {
            // "t0,t1,every_steps,xc,yc": particles within 1.5 d of the vertical line (xc, yc).
            let w: Vec<f64> = w.split(',').map(|v| v.parse().unwrap()).collect();
            let t = f.time_s();
            if t >= w[0] && t <= w[1] && (s + 1) % (w[2] as usize) == 0 {
                let v = f.particles();
                let mut rows: Vec<usize> = (0..v.id.len())
                    .filter(|&i| {
                        let x = v.positions_m[i];
                        (x[0] - w[3]).abs() < 1.5 * d
                            && (x[1] - w[4]).abs() < 1.5 * d
                            && x[2] > 0.13
                    })
                    .collect();
                rows.sort_by(|&a, &b| {
                    v.positions_m[a][2]
                        .partial_cmp(&v.positions_m[b][2])
                        .unwrap()
                });
                println!(
                    "watch t = {t:.4} collisions {} wall {}",
                    st.n_collisions, st.n_wall_corrections
                );
                for i in rows {
                    print_particle(&v, i);
                }
            }
        }
        if let Ok(w) = std::env::var("SLOSH_FAST") {
            // "t0,t1,every_steps,n": the n fastest particles.
            let w: Vec<f64> = w.split(',').map(|v| v.parse().unwrap()).collect();
            let t = f.time_s();
            if t >= w[0] && t <= w[1] && (s + 1) % (w[2] as usize) == 0 {
                let v = f.particles();
                let sp = |i: usize| {
                    let u = v.velocities_m_s[i];
                    (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
                };
                let mut rows: Vec<usize> = (0..v.id.len()).collect();
                rows.sort_by(|&a, &b| sp(b).partial_cmp(&sp(a)).unwrap());
                println!("fast t = {t:.4}");
                for &i in rows.iter().take(w[3] as usize) {
                    print_particle(&v, i);
                }
            }
        }
        if (s + 1) % every == 0 {
            let v = f.particles();
            let mut best = (0.0, 0);
            for i in 0..v.id.len() {
                let u = v.velocities_m_s[i];
                let sp = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                if sp > best.0 {
                    best = (sp, i);
                }
            }
            let i = best.1;
            let x = v.positions_m[i];
            println!(
                "{:.3} {:.5} {:+.5} {:+.5} {:+.2e} {:.3} [{} {:.3} {:.3} {:.3} {} {:.2} {:.0}] {:.1} {:.1} {}",
                f.time_s(),
                ke,
                e - e0,
                e - emin,
                f.volume_m3() / f.initial_volume_m3() - 1.0,
                best.0,
                v.id[i],
                x[0],
                x[1],
                x[2],
                v.free_surface[i] as u8,
                v.lambda_min[i],
                v.pressure_pa[i],
                ncoll as f64 / every as f64,
                nwall as f64 / every as f64,
                st.ppe_iterations
            );
            ncoll = 0;
            nwall = 0;
        }
    }
    println!(
        "# max rise of E above its running minimum: {max_rise:.5} J; wall {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}

/// One traced particle: id, position, velocity, free-surface flag, λ_min and pressure.
fn print_particle(v: &fluid_proc::ParticleView<'_>, i: usize) {
    let (x, u) = (v.positions_m[i], v.velocities_m_s[i]);
    println!(
        "  id {:4} x ({:.4} {:.4} {:.4}) v ({:+.3} {:+.3} {:+.3}) fs {} lam {:.2} p {:.0}",
        v.id[i],
        x[0],
        x[1],
        x[2],
        u[0],
        u[1],
        u[2],
        v.free_surface[i] as u8,
        v.lambda_min[i],
        v.pressure_pa[i]
    );
}
