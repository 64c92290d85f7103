//! Coupled cases through the coordinator with both real solvers (`fluid-proc` and
//! `structure-proc`), at a coarse resolution (d = 20 mm, 2 000 particles; seconds). The paper's
//! resolutions are documented in docs/paper-reproduction.md.

use integration_tests::{Csv, Scratch, case, roles, run_case, run_ok, summary};

const COARSE: &str = "fluid.particle_diameter_m=0.02";

/// PAPER 5.1, UNRESOLVED (cases/paper_prism_unresolved) at d = 20 mm to t = 0.3 s.
///
/// The run completes with both solvers; the prism is dry until the surge arrives and then pushed
/// downstream; and momentum is booked exactly across the seam, every step: the reactions the
/// fluid reports applying equal minus the drag on the structure (coupling.csv, per step, and
/// summary.json's running maximum), to round-off (1e-9 of the largest drag).
#[test]
fn paper_prism_coupled_run_books_momentum_every_step() {
    let out = Scratch::new("coupled");
    run_ok(
        &case("paper_prism_unresolved"),
        out.path(),
        &[COARSE, "run.end_time_s=0.3", "output.vtk_interval_s=0.1"],
    );
    let s = summary(out.path());
    assert_eq!(s["status"], "completed");
    assert_eq!(roles(&s), ["fluid", "structure"]);
    let forces = Csv::read(&out.join("forces.csv"));
    let (t, fx) = (forces.numbers("time_s"), forces.numbers("fx_n"));
    // dry before the surge reaches the sampling point one width upstream (x = 0.35 m)
    assert!(
        t.iter()
            .zip(&fx)
            .filter(|(t, _)| **t < 0.08)
            .all(|(_, f)| *f == 0.0)
    );
    let peak = fx.iter().copied().fold(0.0, f64::max);
    assert!(
        peak > 1.0,
        "the surge pushes the prism downstream: peak {peak} N"
    );
    let coupling = Csv::read(&out.join("coupling.csv"));
    let max_drag = s["momentum"]["max_drag_n"].as_f64().unwrap();
    for c in ["x", "y", "z"] {
        let drag = coupling.numbers(&format!("drag_{c}_n"));
        let sent = coupling.numbers(&format!("reaction_sent_{c}_n"));
        let applied = coupling.numbers(&format!("reaction_applied_{c}_n"));
        for k in 0..drag.len() {
            assert!((sent[k] + drag[k]).abs() <= 1e-9 * max_drag, "step {k}");
            assert!(
                (applied[k] - sent[k]).abs() <= 1e-9 * max_drag,
                "step {k}: {} vs {}",
                applied[k],
                sent[k]
            );
        }
    }
    assert!(s["momentum"]["max_applied_imbalance_n"].as_f64().unwrap() <= 1e-9 * max_drag);
    assert!(
        out.join("vtk/fluid_000600.vtu").exists() && out.join("vtk/structure_000600.vtu").exists()
    );
}

/// PAPER 6, WASH-AWAY (cases/paper_prism_washaway) at d = 20 mm: the weakened prism yields and
/// breaks at its base (a fracture event of member `prism` at z = 0), and the loose piece is
/// carried downstream: its centroid x rises after the fracture, by at least one prism width
/// (0.05 m) by t = 0.4 s.
#[test]
fn paper_washaway_breaks_at_the_base_and_the_piece_moves_downstream() {
    let out = Scratch::new("washaway");
    run_ok(
        &case("paper_prism_washaway"),
        out.path(),
        &[
            COARSE,
            "run.end_time_s=0.4",
            "output.vtk_interval_s=0.1",
            "output.images_at_s=[0.3]",
        ],
    );
    let s = summary(out.path());
    let fracture = s["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "fracture")
        .expect("a fracture event");
    assert_eq!(fracture["member"], "prism");
    assert!(
        fracture["position_m"][2].as_f64().unwrap().abs() < 1e-9,
        "{fracture}"
    );
    let t_break = fracture["time_s"].as_f64().unwrap();
    let probes = Csv::read(&out.join("probes.csv"));
    let t = probes.numbers("time_s");
    let x = probes.numbers("prism_centroid_x_m");
    let at = |time: f64| x[t.iter().position(|v| *v >= time).unwrap()];
    assert!(
        at(0.4) - at(t_break) > 0.05,
        "centroid {} -> {}",
        at(t_break),
        at(0.4)
    );
    assert!(out.join("plots/snapshot_0.3000s.png").exists());
}

/// PAPER 5.1, RESOLVED AGAINST UNRESOLVED at d = 10 mm (the prism 5 particles across), to
/// t = 0.3 s (the impact and the peak), both x-forces smoothed over 2 ms (`coordinator compare`).
///
/// The stated looser tolerance at this coarse resolution (the 15 % / 0.02 s / 20 % are
/// for d = 5 mm): the time of peak within 0.02 s, the RMS difference at most 20 % of the
/// resolved peak, the peaks within 50 % of the resolved one. Why 50 %: the resolved force is not
/// converged at d = 10 mm — it falls with refinement (smoothed peak 45 N at d = 20 mm, 28 N at
/// 10 mm over the full run, while the unresolved peak stays at 15–16 N; docs/paper-reproduction.md),
/// so the test guards the present agreement (measured: 43 % apart) rather than claiming the
/// paper's.
#[test]
fn paper_prism_resolved_and_unresolved_forces_agree_at_coarse_resolution() {
    let (res, unres) = (Scratch::new("resolved"), Scratch::new("unresolved"));
    let set = ["run.end_time_s=0.3", "output.vtk_interval_s=0.1"];
    for (name, out) in [
        ("paper_prism_resolved", &res),
        ("paper_prism_unresolved", &unres),
    ] {
        let o = run_case(&case(name), out.path(), &set);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = integration_tests::coordinator()
        .arg("compare")
        .arg("--series")
        .arg(format!(
            "resolved={}:prism_fx_n",
            res.join("probes.csv").display()
        ))
        .arg("--series")
        .arg(format!(
            "unresolved={}:fx_n:prism",
            unres.join("forces.csv").display()
        ))
        .args(["--smooth-s", "0.002", "--out"])
        .arg(res.join("fig4.png"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (resolved, unresolved) = (&m[0], &m[1]);
    let num = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    eprintln!("resolved {resolved}\nunresolved {unresolved}");
    assert!(
        num(resolved, "peak") > 5.0,
        "the surge loads the resolved prism"
    );
    assert!(
        num(unresolved, "peak_time_difference_s").abs() <= 0.02,
        "{unresolved}"
    );
    assert!(
        num(unresolved, "rms_difference_over_reference_peak") <= 0.20,
        "{unresolved}"
    );
    assert!(
        num(unresolved, "peak_difference").abs() <= 0.50,
        "{unresolved}"
    );
    assert!(res.join("fig4.png").exists());
}

/// PAPER 5.1, THE RESOLVED PRISM AS A WALLED BODY (`boundary = "walls"`, docs/isph.md §6.5) at
/// d = 10 mm to t = 0.3 s, across the real processes: its two estimators, the pair form of the
/// mirror images (primary) and the face integral −∮ p n dA (second), are independent
/// discretisations of the same pressure force and must agree: smoothed peaks (2 ms) within 10 %
/// and RMS difference within 10 % of the primary peak (measured at the introducing build: peak
/// −5.3 %, docs/paper-reproduction.md, "5.1 — the resolved reference"). The solid-particle
/// prism's two estimators, for comparison, differ by 21 % at this d. And the force is the
/// surge's: its peak lies between the solid-particle prism's 28 N and 1.5 times it.
#[test]
fn paper_prism_walled_body_estimators_agree() {
    let out = Scratch::new("walled");
    let set = [
        "run.end_time_s=0.3",
        "output.vtk_interval_s=0.1",
        "fluid.resolved_body.prism.boundary=walls",
    ];
    let o = run_case(&case("paper_prism_resolved"), out.path(), &set);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let probes = out.join("probes.csv");
    let o = integration_tests::coordinator()
        .arg("compare")
        .arg("--series")
        .arg(format!("primary={}:prism_fx_n", probes.display()))
        .arg("--series")
        .arg(format!(
            "face integral={}:prism_fx_pair_n",
            probes.display()
        ))
        .args(["--smooth-s", "0.002", "--out"])
        .arg(out.join("estimators.png"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (primary, face) = (&m[0], &m[1]);
    let num = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    eprintln!("primary {primary}\nface integral {face}");
    let peak = num(primary, "peak");
    assert!((28.0..=42.0).contains(&peak), "{primary}");
    assert!(num(face, "peak_difference").abs() <= 0.10, "{face}");
    assert!(
        num(face, "rms_difference_over_reference_peak") <= 0.10,
        "{face}"
    );
}
