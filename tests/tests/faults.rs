//! Fault injection (`COSIM_FAULT`, protocol/src/fault.rs): a NaN injected into a fluid sample, a
//! point load or a particle velocity stops the run with one line naming the participant, the
//! quantity and the step; the outputs written so far stay readable and the summary says
//! "failed". Coarse coupled paper case (d = 20 mm).

use integration_tests::{Csv, Scratch, case, coordinator, summary};

fn run_with_fault(fault: &str, end_time: &str) -> (String, Scratch) {
    let out = Scratch::new("fault");
    let o = coordinator()
        .arg("run")
        .arg(case("paper_prism_unresolved"))
        .arg("--out")
        .arg(out.path())
        .args(["--quiet", "--set", "fluid.particle_diameter_m=0.02"])
        .args([
            "--set",
            &format!("run.end_time_s={end_time}"),
            "--set",
            "output.vtk_interval_s=0",
        ])
        .env("COSIM_FAULT", fault)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{fault}: {err}");
    assert_eq!(
        err.trim().lines().count(),
        1,
        "{fault}: one line expected: {err}"
    );
    assert_eq!(summary(out.path())["status"], "failed");
    let _ = Csv::read(&out.join("forces.csv"));
    let _ = Csv::read(&out.join("probes.csv"));
    (err, out)
}

#[test]
fn nan_in_a_fluid_sample_is_caught_by_the_coupling_model() {
    let (err, _out) = run_with_fault("sample_nan@120", "0.2");
    assert!(err.contains("fluid participant fluid-proc"), "{err}");
    assert!(
        err.contains("sample 0") && err.contains("non-finite"),
        "{err}"
    );
    assert!(err.contains("at step 120"), "{err}");
}

#[test]
fn nan_in_a_point_load_is_refused_by_the_structure() {
    let (err, out) = run_with_fault("load_nan@400", "0.25");
    assert!(
        err.contains("structure participant structure-proc"),
        "{err}"
    );
    assert!(
        err.to_lowercase().contains("force") || err.contains("load"),
        "{err}"
    );
    assert!(err.contains("at step 400"), "{err}");
    assert_eq!(summary(out.path())["steps"], 400);
}

#[test]
fn nan_in_a_particle_velocity_is_caught_by_the_fluid() {
    let (err, _out) = run_with_fault("velocity_nan@60", "0.1");
    assert!(err.contains("fluid participant fluid-proc"), "{err}");
    assert!(err.contains("velocity"), "{err}");
    assert!(err.contains("at step 60"), "{err}");
}
