//! TEMPORARY diagnostic (deleted before the report).
use fluid_proc::*;
use std::collections::HashMap;
#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let d: f64 = arg(1).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let t_end: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(0.5);
    let body: bool = arg(3).map(|s| s == "body").unwrap_or(true);
    let kick: f64 = arg(4).and_then(|s| s.parse().ok()).unwrap_or(4.0);
    let mut setup = common::dam_break(d, IsphParams::default());
    if body {
        setup.resolved_bodies.push(ResolvedBody {
            name: "prism".into(),
            min_m: [0.375, 0.075, 0.0],
            max_m: [0.425, 0.125, 0.3],
        });
    }
    let mut f = Fluid::new(setup).expect("setup");
    let dt = 5e-4;
    let steps = (t_end / dt).round() as usize;
    let mut prev: HashMap<u64, [f64; 3]> = HashMap::new();
    let mut zmax_all: f64 = 0.0;
    for s in 0..steps {
        let st = match f.step(dt) {
            Ok(st) => st,
            Err(e) => {
                println!("error: {e}");
                return;
            }
        };
        let v = f.particles();
        let mut zmax = 0.0f64;
        let mut kicks = 0;
        for i in 0..v.id.len() {
            if v.kind[i] != ParticleKind::Fluid {
                continue;
            }
            zmax = zmax.max(v.positions_m[i][2]);
            if let Some(pv) = prev.get(&v.id[i]) {
                let dv = [
                    v.velocities_m_s[i][0] - pv[0],
                    v.velocities_m_s[i][1] - pv[1],
                    v.velocities_m_s[i][2] - pv[2],
                ];
                let m = (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]).sqrt();
                if m > kick && kicks < 3 {
                    kicks += 1;
                    let xi = v.positions_m[i];
                    println!(
                        "KICK step {} t={:.4} id {} x={:.4?} v={:.2?} dv={:.2?} p={:.0} lam={:.3} fs={}",
                        s + 1,
                        st.time_s,
                        v.id[i],
                        xi,
                        v.velocities_m_s[i],
                        dv,
                        v.pressure_pa[i],
                        v.lambda_min[i],
                        v.free_surface[i]
                    );
                    for j in 0..v.id.len() {
                        let xj = v.positions_m[j];
                        let r = ((xi[0] - xj[0]).powi(2)
                            + (xi[1] - xj[1]).powi(2)
                            + (xi[2] - xj[2]).powi(2))
                        .sqrt();
                        if r < 1.2 * d && j != i {
                            println!(
                                "    nb id {} r/d={:.2} rel={:.4?} kind={:?} p={:.0} fs={} v={:.2?} lam={:.2}",
                                v.id[j],
                                r / d,
                                [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]],
                                v.kind[j],
                                v.pressure_pa[j],
                                v.free_surface[j],
                                v.velocities_m_s[j],
                                v.lambda_min[j]
                            );
                        }
                    }
                }
            }
        }
        prev.clear();
        for i in 0..v.id.len() {
            prev.insert(v.id[i], v.velocities_m_s[i]);
        }
        zmax_all = zmax_all.max(zmax);
        if (s + 1) % 20 == 0 {
            let bf = f.resolved_body_forces();
            let (a, b) = bf
                .first()
                .map(|b| (b.primary_n, b.secondary_n))
                .unwrap_or(([0.0; 3], [0.0; 3]));
            println!(
                "t={:.4} F={:.3?} Fpair={:.3?} zmax={:.3} vmax={:.2} coll={} corr={} it={}",
                st.time_s,
                a,
                b,
                zmax,
                st.max_speed_m_s,
                st.n_collisions,
                st.n_wall_corrections,
                st.ppe_iterations
            );
        }
    }
    println!("zmax overall {zmax_all}");
}
