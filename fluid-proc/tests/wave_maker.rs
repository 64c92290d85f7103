//! Piston wave maker and wave gauge (docs/isph.md, "Piston wave maker"), coarse (d = 10 mm):
//! the gauge on a resting layer, the long wave a piston pushes into shallow water against the
//! shallow-water simple wave, and the setup's refusals. The solitary wave of the issue is an
//! ignored test (`cargo test --release -p fluid-proc --test wave_maker -- --ignored
//! --nocapture`; documented in docs/isph.md).

mod common;

use common::{G, block, scene};
use fluid_proc::{Fluid, FluidError, FluidSetup, IsphParams, SolitaryWave, TankFace, WaveMaker};

fn table(face: TankFace, time_s: Vec<f64>, displacement_m: Vec<f64>) -> WaveMaker {
    WaveMaker {
        face,
        time_s,
        displacement_m,
        solitary: None,
    }
}

/// A resting layer 0.1 m deep reads 0.1 m at every gauge, at lattice nodes and between them,
/// next to the walls and in the corner, to 0.15 % (the 2-D Wendland kernel of radius 4 d on
/// the lattice: ±0.12 % by direct summation over offsets of the gauge against the lattice).
#[test]
fn gauge_reads_a_resting_column_to_a_thousandth() {
    let d = 0.01;
    let setup = scene(
        d,
        [0.3, 0.04, 0.2],
        block([0.0; 3], [0.3, 0.04, 0.1]),
        IsphParams::default(),
    );
    let f = Fluid::new(setup).unwrap();
    for at in [
        [0.15, 0.02],
        [0.155, 0.02],
        [0.1537, 0.0251],
        [0.003, 0.02],
        [0.0, 0.0],
        [0.297, 0.039],
    ] {
        let level = f.water_level_m(at);
        assert!(
            (level / 0.1 - 1.0).abs() < 1.5e-3,
            "gauge at {at:?} reads {level} m for 0.1 m"
        );
    }
}

/// The long wave of a piston: shallow water h = 0.1 m in a flume 1.5 m × 0.04 m (free-slip
/// side walls: a 2-D flow), the x_min face pushed at U = 0.05 m/s after a 0.2 s ramp. Behind the
/// front the shallow-water simple wave (Riemann invariant u + 2√(g(h + η)) = 2√(g h)) gives the
/// water the piston's velocity and the level η = (U √(g h) + U²/4)/g = 5.12 mm. Measured on the
/// plateau (the gauge at 0.6 m, 1.0–1.3 s; the front passes at ≈ 0.7 s, the far wall's
/// reflection comes back after 2.4 s): the level within 5 % of η (0.26 mm, 1/40 of d; measured
/// +2.1 %, the front's dispersive ripples on the plateau included), and the mean velocity of
/// the water between 0.3 and 0.5 m within 5 % of U (measured +0.6 %); no particle behind the
/// piston.
#[test]
fn piston_pushes_the_long_wave_of_shallow_water_theory() {
    let d = 0.01;
    let h = 0.1;
    let u = 0.05;
    let mut setup = scene(
        d,
        [1.5, 0.04, 0.25],
        block([0.0; 3], [1.5, 0.04, h]),
        IsphParams::default(),
    );
    let times: Vec<f64> = (0..=14).map(|k| k as f64 * 0.1).collect();
    // X = U (t − 0.05) from 0.1 s on: the monotone cubic ramps the velocity up to U by 0.2 s.
    let x: Vec<f64> = times
        .iter()
        .map(|&t| if t < 0.05 { 0.0 } else { u * (t - 0.05) })
        .collect();
    setup.wave_makers = vec![table(TankFace::XMin, times, x)];
    let dt = 1e-3;
    setup.dt_s = dt;
    let mut f = Fluid::new(setup).unwrap();
    let (mut level, mut samples) = (0.0, 0);
    let mut mean_u = 0.0;
    for step in 1..=1300 {
        f.step(dt).unwrap();
        if step >= 1000 && step % 10 == 0 {
            level += f.water_level_m([0.6, 0.02]);
            samples += 1;
            let view = f.particles();
            let (mut s, mut n) = (0.0, 0);
            for (x, v) in view.positions_m.iter().zip(view.velocities_m_s) {
                if x[0] > 0.3 && x[0] < 0.5 {
                    s += v[0];
                    n += 1;
                }
            }
            mean_u += s / n as f64;
        }
    }
    let eta = level / samples as f64 - h;
    let mean_u = mean_u / samples as f64;
    let c0 = (G * h).sqrt();
    let want = (u * c0 + 0.25 * u * u) / G;
    println!("plateau: eta {eta} m (simple wave {want} m), u {mean_u} m/s (piston {u} m/s)");
    assert!(
        (eta / want - 1.0).abs() < 0.05,
        "eta {eta} m, simple wave {want} m"
    );
    assert!(
        (mean_u / u - 1.0).abs() < 0.05,
        "u {mean_u} m/s, piston {u} m/s"
    );
    let piston = u * (1.3 - 0.05);
    let behind = f
        .particles()
        .positions_m
        .iter()
        .filter(|x| x[0] < piston)
        .count();
    assert_eq!(behind, 0, "particles behind the piston at x = {piston} m");
}

fn refused(setup: &FluidSetup) -> String {
    match setup.check() {
        Err(e @ FluidError::InvalidSetup { .. }) => e.to_string(),
        other => panic!("not refused: {other:?}"),
    }
}

/// Each bad wave maker is refused with its key and the reason.
#[test]
fn bad_wave_makers_are_refused_by_key() {
    let base = scene(
        0.01,
        [1.0, 0.1, 0.3],
        block([0.0; 3], [1.0, 0.1, 0.1]),
        IsphParams::default(),
    );
    let with = |w: WaveMaker| {
        let mut s = base.clone();
        s.wave_makers = vec![w];
        refused(&s)
    };
    let e = with(table(
        TankFace::XMin,
        vec![0.0, 1.0, 0.5],
        vec![0.0, 0.1, 0.2],
    ));
    assert!(
        e.contains("wave_makers[0].time_s[2]") && e.contains("increasing"),
        "{e}"
    );
    let e = with(table(TankFace::XMin, vec![0.0, 1.0], vec![0.0]));
    assert!(e.contains("wave_makers[0].displacement_m"), "{e}");
    let e = with(table(TankFace::XMin, vec![0.0, 1.0], vec![0.0, -0.1]));
    assert!(e.contains("displacement_m[1]") && e.contains(">= 0"), "{e}");
    let e = with(table(TankFace::XMin, vec![0.0, 1.0], vec![0.1, 0.2]));
    assert!(
        e.contains("displacement_m[0]") && e.contains("starts"),
        "{e}"
    );
    let e = with(table(TankFace::XMax, vec![0.0, 1.0], vec![0.0, 0.99]));
    assert!(e.contains("opposite face"), "{e}");
    let e = with(table(TankFace::YMin, vec![], vec![]));
    assert!(e.contains("needs a table"), "{e}");
    let e = with(WaveMaker {
        solitary: Some(SolitaryWave {
            height_m: 0.08,
            depth_m: 0.1,
            start_s: 0.0,
        }),
        ..table(TankFace::XMin, vec![], vec![])
    });
    assert!(e.contains("solitary.height_m") && e.contains("0.6"), "{e}");
    let e = with(WaveMaker {
        solitary: Some(SolitaryWave {
            height_m: 0.02,
            depth_m: 0.1,
            start_s: 0.0,
        }),
        ..table(TankFace::XMin, vec![0.0, 1.0], vec![0.0, 0.1])
    });
    assert!(e.contains("not both"), "{e}");
    let mut periodic = base.clone();
    periodic.tank.periodic = [true, false, false];
    periodic.wave_makers = vec![table(TankFace::XMin, vec![0.0, 1.0], vec![0.0, 0.1])];
    let e = refused(&periodic);
    assert!(
        e.contains("wave_makers[0].face") && e.contains("periodic"),
        "{e}"
    );
    let mut twice = base.clone();
    twice.wave_makers = vec![
        table(TankFace::XMin, vec![0.0, 1.0], vec![0.0, 0.1]),
        table(TankFace::XMin, vec![0.0, 1.0], vec![0.0, 0.1]),
    ];
    let e = refused(&twice);
    assert!(
        e.contains("wave_makers[1].face") && e.contains("already"),
        "{e}"
    );
}

/// The crest of a gauge's record: a parabola through the highest sample and its neighbours,
/// (time, elevation).
fn crest(t: &[f64], eta: &[f64]) -> (f64, f64) {
    let i = (1..eta.len() - 1)
        .max_by(|&a, &b| eta[a].total_cmp(&eta[b]))
        .unwrap();
    let (y0, y1, y2) = (eta[i - 1], eta[i], eta[i + 1]);
    let h = t[i] - t[i - 1];
    let s = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
    (t[i] + s * h, y1 - 0.25 * (y0 - y2) * s)
}

/// The solitary wave (cases/solitary_wave in-process): H/h = 0.2 in h = 0.2 m, d =
/// h/20, Goring's paddle, 3.5 s. Against the first-order solitary wave η = H sech²(k(x − ct)):
/// the celerity, a least-squares line of crest arrival against x over the gauges at 7.5, 10,
/// 12.5 and 15 h (as `docs/scripts/solitary_wave.py --from-m 1.5`), within 2 % of
/// c = √(g(h + H)); the crest at 10 h within 5 % of H; the shape there, the RMS over the crest
/// ± 2 h against H sech² (centred on the measured crest), within 5 % of H. Measured
/// (docs/isph.md §3.3): −1.8 %, −0.2 %, 2.0 %: the celerity is within its bound by little
/// (over 7.5–12.5 h alone it reads −2.0 %). About 8 minutes on 2 cores.
#[test]
#[ignore]
fn solitary_wave_from_goring_paddle() {
    let (d, h, height) = (0.01, 0.2, 0.04);
    let mut setup = scene(
        d,
        [5.0, 0.04, 0.35],
        block([0.0; 3], [5.0, 0.04, h]),
        IsphParams::default(),
    );
    setup.wave_makers = vec![WaveMaker {
        solitary: Some(SolitaryWave {
            height_m: height,
            depth_m: h,
            start_s: 0.0,
        }),
        ..table(TankFace::XMin, vec![], vec![])
    }];
    let dt = 1e-3;
    setup.dt_s = dt;
    let mut f = Fluid::new(setup).unwrap();
    let gauges = [1.5, 2.0, 2.5, 3.0];
    let (mut t, mut eta) = (Vec::new(), vec![Vec::new(); gauges.len()]);
    for _ in 0..3500 {
        f.step(dt).unwrap();
        t.push(f.time_s());
        for (e, x) in eta.iter_mut().zip(gauges) {
            e.push(f.water_level_m([x, 0.02]) - h);
        }
    }
    let c = (G * (h + height)).sqrt();
    let k = (3.0 * height / (4.0 * h * h * h)).sqrt();
    let crests: Vec<(f64, f64)> = eta.iter().map(|e| crest(&t, e)).collect();
    let n = gauges.len() as f64;
    let (mx, mt) = (
        gauges.iter().sum::<f64>() / n,
        crests.iter().map(|c| c.0).sum::<f64>() / n,
    );
    let slope = gauges
        .iter()
        .zip(&crests)
        .map(|(x, c)| (x - mx) * (c.0 - mt))
        .sum::<f64>()
        / gauges.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    let celerity = 1.0 / slope;
    let (tc, top) = crests[1];
    let window: Vec<f64> = t
        .iter()
        .zip(&eta[1])
        .filter(|(ti, _)| (c * (**ti - tc)).abs() <= 2.0 * h)
        .map(|(ti, e)| e - height / (k * c * (ti - tc)).cosh().powi(2))
        .collect();
    let rms = (window.iter().map(|r| r * r).sum::<f64>() / window.len() as f64).sqrt();
    println!(
        "celerity {celerity} m/s (theory {c}), crest at 10 h {top} m (H {height}), shape RMS {} H",
        rms / height
    );
    assert!(
        (celerity / c - 1.0).abs() < 0.02,
        "celerity {celerity} m/s, theory {c} m/s"
    );
    assert!(
        (top / height - 1.0).abs() < 0.05,
        "crest {top} m, H {height} m"
    );
    assert!(rms < 0.05 * height, "shape RMS {} H", rms / height);
}
