//! Fault injection (`COSIM_FAULT`, protocol/src/fault.rs): a NaN injected into a fluid sample, a
//! point load or a particle velocity stops the run with one line naming the participant, the
//! quantity and the step; the outputs written so far stay readable and the summary says
//! "failed". Coarse coupled paper case (d = 20 mm). And a stopped solver in the README's main
//! job (the same case at its own d = 10 mm).

use std::process::Stdio;
use std::time::{Duration, Instant};

use integration_tests::{
    Csv, Scratch, alive, case, children_of, cmdline, coordinator, signal, summary,
};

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

/// The README's main job (cases/paper_prism_unresolved as it stands, d = 10 mm, its own
/// `run.step_timeout_s` = 600 s): SIGSTOP of the fluid after 30 windows ends the run with the
/// deadline error, naming it and saying it is stopped, within 10 s of the stop.
#[test]
fn a_stopped_solver_of_the_main_job_is_found_within_10_s() {
    let out = Scratch::new("main-stop");
    let mut child = coordinator()
        .arg("run")
        .arg(case("paper_prism_unresolved"))
        .arg("--out")
        .arg(out.path())
        .arg("--quiet")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while std::fs::read_to_string(out.join("forces.csv")).map_or(0, |t| t.lines().count()) < 30 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(started.elapsed() < Duration::from_secs(300), "no steps");
        std::thread::sleep(Duration::from_millis(20));
    }
    let fluid = children_of(child.id())
        .into_iter()
        .find(|p| cmdline(*p).contains("fluid-proc"))
        .expect("the fluid process");
    signal(fluid, libc::SIGSTOP);
    let stopped = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if stopped.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("the run did not end within 30 s of the stop");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let took = stopped.elapsed();
    let mut err = String::new();
    let _ = std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err);
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(took < Duration::from_secs(10), "{took:?}: {err}");
    assert!(
        err.contains("fluid participant fluid-proc")
            && err.contains("did not deliver")
            && err.contains("stopped"),
        "{err}"
    );
    assert!(!alive(fluid));
    assert_eq!(summary(out.path())["status"], "failed");
}
