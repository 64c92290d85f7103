//! Fluid-only cases through the coordinator: the real `fluid-proc` participant, no structure
//! process. Coarse resolutions (seconds); the fine validations are the fluid library's ignored
//! tests (docs/isph.md).

use integration_tests::{Csv, Scratch, case, run_ok, summary};

fn stat(s: &serde_json::Value, key: &str, field: &str) -> f64 {
    s["stats"][key][field]
        .as_f64()
        .unwrap_or_else(|| panic!("no stat {key}.{field}"))
}

/// HYDROSTATIC TANK (cases/hydrostatic_tank), coarsened to 0.2 × 0.1 m in plan, H = 0.1 m,
/// d = 10 mm (2 000 particles), 1 s.
///
/// Tolerances, those of the fluid issue: pressure at two depths (both more than 2 r_e below the
/// surface) within 2 % of ρ g H of ρ g (z_top − z), z_top = H − d/2 the top particle layer; the
/// free-surface particles are exactly the top layer (20 × 10 = 200: no wall particle flagged);
/// volume drift under 0.1 %; max |v| below 1e-3 √(g H).
#[test]
fn hydrostatic_tank_through_the_coordinator() {
    let out = Scratch::new("hydrostatic");
    let set = [
        "tank.max_m=[0.2, 0.1, 0.15]",
        "fluid.water.0.max_m=[0.2, 0.1, 0.1]",
        "probe.0.position_m=[0.1, 0.05, 0.02]",
        "probe.1.position_m=[0.1, 0.05, 0.04]",
        "probe.2.position_m=[0.1, 0.05, 0.04]",
        "output.vtk_interval_s=0.5",
    ];
    run_ok(&case("hydrostatic_tank"), out.path(), &set);
    let (rho, g, h, d) = (1000.0, 9.8, 0.1, 0.01);
    let z_top = h - d / 2.0;
    let probes = Csv::read(&out.join("probes.csv"));
    for (name, z) in [("p_z050_pa", 0.02), ("p_z100_pa", 0.04)] {
        let p = *probes.numbers(name).last().unwrap();
        let want = rho * g * (z_top - z);
        assert!(
            (p - want).abs() < 0.02 * rho * g * h,
            "{name}: {p} Pa vs {want} Pa"
        );
    }
    let s = summary(out.path());
    assert_eq!(s["steps"], 2000);
    assert_eq!(stat(&s, "fluid.free_surface_particles", "max"), 200.0);
    assert_eq!(stat(&s, "fluid.free_surface_particles", "last"), 200.0);
    let v0 = 0.2 * 0.1 * 0.1;
    let drift = (stat(&s, "fluid.volume_m3", "last") - v0).abs() / v0;
    assert!(drift < 1e-3, "volume drift {drift}");
    let vmax = stat(&s, "fluid.max_speed_m_s", "max");
    assert!(vmax < 1e-3 * (g * h).sqrt(), "max |v| {vmax}");
    assert!(s["ppe_iterations"]["mean"].as_f64().unwrap() > 0.0);
    assert!(out.join("vtk/fluid_002000.vtu").exists());
}

/// MARTIN & MOYCE DAM BREAK (cases/martin_moyce_dambreak), coarsened to d = 20 mm (2 000
/// particles), to t = 0.15 s (T = 1.5). The front moves out and the column falls; both follow
/// the experiment within 20 % in `summary.json` (a coarse sanity check), the front at the best
/// lead of the case's window, reported as `lead_s` within its bound ΔT ≤ 0.3 (0.0303 s), the
/// column with no time shift. The validation (3 % at the best lead ΔT ≤ 0.3, d = 10 and 5 mm,
/// docs/isph.md §9) is `fluid-proc/tests/martin_moyce.rs`.
#[test]
fn martin_moyce_dam_break_through_the_coordinator() {
    let out = Scratch::new("dambreak");
    let set = [
        "fluid.particle_diameter_m=0.02",
        "run.end_time_s=0.15",
        "output.vtk_interval_s=0.05",
    ];
    run_ok(&case("martin_moyce_dambreak"), out.path(), &set);
    let probes = Csv::read(&out.join("probes.csv"));
    let front = probes.numbers("front_x_m");
    let height = probes.numbers("column_height_m");
    assert!((front[0] - 0.2).abs() < 1e-9 && (height[0] - 0.4).abs() < 1e-9);
    assert!(*front.last().unwrap() > 0.3, "{front:?}");
    assert!(*height.last().unwrap() < 0.35);
    let s = summary(out.path());
    let refs = s["references"].as_array().unwrap();
    assert_eq!(refs.len(), 2);
    for r in refs {
        assert!(r["points_compared"].as_u64().unwrap() >= 3, "{r}");
        assert!(r["max_relative_error"].as_f64().unwrap() < 0.2, "{r}");
        let lead = r["lead_s"].as_f64().unwrap();
        if r["probe"] == "front_x_m" {
            assert!(lead > 0.0 && lead <= 0.0303046, "{r}");
        } else {
            assert_eq!(lead, 0.0, "{r}");
        }
    }
    assert!(out.join("plots/probe_front_x_m.png").exists());
}

/// The experiment's pressure at one sensor of Kleefsman et al. 2005 (SPHERIC test 2), as
/// (t s, p Pa): the file's p/(ρ g H) against t √(g/H), H = 0.55 m, scaled as the case scales it.
fn kleefsman(sensor: &str) -> Vec<(f64, f64)> {
    let path = integration_tests::repo_root()
        .join("../shared/data")
        .join(format!("kleefsman_2005_pressure_{sensor}.csv"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('T'))
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (
                a.trim().parse::<f64>().unwrap() * 0.236782,
                b.trim().parse::<f64>().unwrap() * 5395.5,
            )
        })
        .collect()
}

/// First time a pressure series exceeds 2 kPa (the arrival of the water at the sensor), s.
fn arrival(series: impl Iterator<Item = (f64, f64)>) -> f64 {
    series
        .filter(|(_, p)| *p > 2000.0)
        .map(|(t, _)| t)
        .next()
        .expect("the water reaches the sensor")
}

/// Mean over 0.5 ≤ t ≤ 0.65 s (the run-up after the first impact) of a series read as linear
/// between its points, sampled every 1 ms (the experiment's digitised points are sparse), Pa.
fn run_up_mean(series: &[(f64, f64)]) -> f64 {
    let at = |t: f64| {
        let k = series
            .partition_point(|(tk, _)| *tk < t)
            .clamp(1, series.len() - 1);
        let ((t0, p0), (t1, p1)) = (series[k - 1], series[k]);
        p0 + (p1 - p0) * (t - t0) / (t1 - t0)
    };
    (0..=150).map(|k| at(0.5 + 1e-3 * k as f64)).sum::<f64>() / 151.0
}

/// SPHERIC TEST 2 (cases/kleefsman_box), the 3D dam break on a resolved box, coarsened to
/// d = 40 mm (10 000 water particles), Δt = 2 ms, to t = 0.66 s; the `face_pressure` probes P1
/// and P3 on the box against the experiment. Tolerances: arrival (first p > 2 kPa) within
/// 0.05 s of the experiment's at both sensors, the acceptance of the drag issue for P1
/// (measured +0.040 s at P1 and +0.021 s at P3 at this d; +0.020 and +0.036 s at d = 20 mm); P1's
/// run-up mean (0.5–0.65 s) within 15 % of the experiment's 5.37 kPa (measured −10.0 % here,
/// −3.1 % at d = 20 mm: the level converges, and 15 % leaves this coarse run a margin). The
/// first-impact peaks and P3's level need the fine runs of docs/paper-reproduction.md (P3 is
/// low at every d, a known gap documented there).
#[test]
fn kleefsman_box_pressure_arrives_and_runs_up_as_measured() {
    let out = Scratch::new("kleefsman");
    let set = [
        "fluid.particle_diameter_m=0.04",
        "run.dt_s=2e-3",
        "run.end_time_s=0.66",
        "output.vtk_interval_s=0",
    ];
    run_ok(&case("kleefsman_box"), out.path(), &set);
    let probes = Csv::read(&out.join("probes.csv"));
    let t = probes.numbers("time_s");
    for (column, sensor) in [("p1_pa", "p1_z0.021m"), ("p3_pa", "p3_z0.101m")] {
        let p = probes.numbers(column);
        let exp = kleefsman(sensor);
        let sim: Vec<(f64, f64)> = t.iter().copied().zip(p.iter().copied()).collect();
        let (sim_at, exp_at) = (arrival(sim.iter().copied()), arrival(exp.iter().copied()));
        println!("{column}: arrival {sim_at:.3} s, experiment {exp_at:.3} s");
        assert!(
            (sim_at - exp_at).abs() < 0.05,
            "{column}: the water arrives at {sim_at} s, in the experiment at {exp_at} s"
        );
        if column == "p1_pa" {
            let (sim, exp) = (run_up_mean(&sim), run_up_mean(&exp));
            println!("{column}: run-up mean {sim:.0} Pa, experiment {exp:.0} Pa");
            assert!(
                (sim - exp).abs() < 0.15 * exp,
                "{column}: run-up mean {sim} Pa against the experiment's {exp} Pa"
            );
        }
    }
}
