//! Structure-only cases through the coordinator: the real `structure-proc` participant, no fluid
//! process.

use integration_tests::{Csv, Scratch, case, coordinator, summary};

/// CANTILEVER TIP LOAD (cases/cantilever_tip_load): seed-paper timber, 0.05 m square, L = 1 m,
/// P = 5 N at the tip, smooth ramp over 3 s, held 1 s.
///
/// Reference: Timoshenko w = P L³/(3EI) + P L/(k G A) = 4.0436e-2 m. Tolerance 1 % (the
/// structure issue's): the dynamic run with a slow ramp reproduces the static answer up to the
/// elastica's 0.16 % and a residual oscillation of under 0.1 %.
#[test]
fn cantilever_tip_load_through_the_coordinator() {
    let out = Scratch::new("cantilever");
    let o = coordinator()
        .arg("run")
        .arg(case("cantilever_tip_load"))
        .arg("--out")
        .arg(out.path())
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (e, nu, b, l, p) = (7.93e7_f64, 0.4, 0.05_f64, 1.0_f64, 5.0);
    let i = b.powi(4) / 12.0;
    let g = e / (2.0 * (1.0 + nu));
    let w = p * l.powi(3) / (3.0 * e * i) + p * l / (5.0 / 6.0 * g * b * b);
    let probes = Csv::read(&out.join("probes.csv"));
    let t = probes.numbers("time_s");
    let uz = probes.numbers("tip_uz_m");
    let hold: Vec<f64> = t.iter().zip(&uz).filter(|(t, _)| **t > 3.0).map(|(_, u)| *u).collect();
    let mean = hold.iter().sum::<f64>() / hold.len() as f64;
    assert!((mean + w).abs() <= 0.01 * w, "mean tip {mean} vs −{w}");
    let s = summary(out.path());
    assert_eq!(s["status"], "completed");
    let roles: Vec<&str> = s["participants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["role"].as_str().unwrap())
        .collect();
    assert_eq!(roles, ["structure"], "no fluid process for a structure-only case");
    assert!(out.join("vtk/structure.pvd").exists());
    assert!(!out.join("vtk/fluid.pvd").exists());
}
