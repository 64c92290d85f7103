//! Checkpoint and restart across processes: the paper's 5.1 case (cases/paper_prism_unresolved,
//! d = 10 mm, to t = 0.3 s) killed with SIGKILL at a random window — the coordinator in one
//! test, the fluid participant in the other — and resumed with `coordinator resume` gives
//! `forces.csv` and `probes.csv` equal byte for byte to those of a run that was never stopped
//! (and that took no checkpoints). The solvers are deterministic at a fixed thread count, so
//! any difference is a state the checkpoint missed.

use std::path::Path;
use std::process::{Child, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use integration_tests::{Scratch, alive, case, children_of, cmdline, coordinator, run_ok, signal};

/// The settings of every run here: d = 10 mm, 600 windows.
const SET: [&str; 2] = ["run.end_time_s=0.3", "output.vtk_interval_s=0.1"];
/// A checkpoint every 50 windows.
const EVERY: &str = "0.025";
/// Windows in a run.
const WINDOWS: usize = 600;

/// The uninterrupted run's `forces.csv` and `probes.csv` (no checkpoints), run once for the
/// tests of this file.
fn reference() -> &'static (Vec<u8>, Vec<u8>) {
    static REFERENCE: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let out = Scratch::new("ckpt-reference");
        run_ok(&case("paper_prism_unresolved"), out.path(), &SET);
        let forces = std::fs::read(out.join("forces.csv")).unwrap();
        let probes = std::fs::read(out.join("probes.csv")).unwrap();
        (forces, probes)
    })
}

/// Starts the run with checkpoints.
fn start(out: &Path) -> Child {
    let mut cmd = coordinator();
    let _ = cmd
        .arg("run")
        .arg(case("paper_prism_unresolved"))
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(["--checkpoint-every-s", EVERY])
        .stderr(Stdio::piped());
    for s in SET {
        let _ = cmd.args(["--set", s]);
    }
    cmd.spawn().unwrap()
}

/// A window between the second checkpoint and the last tenth of the run, drawn from the clock
/// (printed, so a failure can be rerun at the same window).
fn random_window() -> usize {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos() as usize);
    let w = 110 + nanos % (WINDOWS * 9 / 10 - 110);
    eprintln!("killing at window {w}");
    w
}

/// Waits until `probes.csv` has `rows` data rows.
fn wait_for_rows(child: &mut Child, out: &Path, rows: usize) {
    let t = Instant::now();
    while std::fs::read_to_string(out.join("probes.csv")).map_or(0, |s| s.lines().count())
        < rows + 1
    {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(t.elapsed() < Duration::from_secs(600), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// `coordinator resume OUT [args]`: (exit code, stderr).
fn resume(out: &Path, args: &[&str]) -> (Option<i32>, String) {
    let o = coordinator()
        .arg("resume")
        .arg(out)
        .arg("--quiet")
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn assert_same_outputs(out: &Path, forces: &[u8], probes: &[u8]) {
    let f = std::fs::read(out.join("forces.csv")).unwrap();
    let p = std::fs::read(out.join("probes.csv")).unwrap();
    assert_eq!(p.len(), probes.len(), "probes.csv lengths differ");
    assert!(p == probes, "probes.csv differs from the uninterrupted run");
    assert!(f == forces, "forces.csv differs from the uninterrupted run");
    let text = String::from_utf8_lossy(&p);
    assert_eq!(
        text.lines().count(),
        WINDOWS + 2,
        "header, t = 0 and one row a window"
    );
    let s = integration_tests::summary(out);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["steps"], WINDOWS as u64);
    assert!(s["resumed_from_step"].as_u64().is_some());
}

/// The coordinator killed outright; the newest checkpoint damaged (refused by name) and the run
/// resumed from the one before with --from-previous; then equal outputs.
#[test]
fn a_run_whose_coordinator_was_killed_resumes_to_the_same_outputs() {
    let (forces, probes) = reference();
    let out = Scratch::new("ckpt-coordinator");
    let mut child = start(out.path());
    let kill_at = random_window();
    wait_for_rows(&mut child, out.path(), kill_at);
    let participants = children_of(child.id());
    signal(child.id(), libc::SIGKILL);
    let _ = child.wait();
    assert!(integration_tests::wait_until_gone(
        &participants,
        Duration::from_secs(60)
    ));
    assert!(!out.join("summary.json").exists());
    let checkpoints = protocol::checkpoint::complete(out.path()).unwrap();
    // The newest two are kept (a third lives only between its seal and the pruning).
    assert!(checkpoints.len() >= 2, "{checkpoints:?}");
    // A flipped byte in the newest checkpoint's fluid state: refused, naming the file.
    let newest = protocol::checkpoint::file_in(&checkpoints[checkpoints.len() - 1].1, "fluid");
    let mut bytes = std::fs::read(&newest).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x01;
    std::fs::write(&newest, &bytes).unwrap();
    let (code, err) = resume(out.path(), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&newest.display().to_string()) && err.contains("corrupt"),
        "{err}"
    );
    let (code, err) = resume(out.path(), &["--from-previous"]);
    assert_eq!(code, Some(0), "{err}");
    assert_same_outputs(out.path(), forces, probes);
}

/// The fluid participant killed outright: the run fails, naming it; resumed, equal outputs.
#[test]
fn a_run_whose_fluid_was_killed_resumes_to_the_same_outputs() {
    let (forces, probes) = reference();
    let out = Scratch::new("ckpt-fluid");
    let mut child = start(out.path());
    let kill_at = random_window();
    wait_for_rows(&mut child, out.path(), kill_at);
    let fluid = children_of(child.id())
        .into_iter()
        .find(|p| cmdline(*p).contains("fluid-proc"))
        .expect("the fluid process");
    signal(fluid, libc::SIGKILL);
    let status = child.wait().unwrap();
    let mut err = String::new();
    let _ = std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err);
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains("fluid participant"), "{err}");
    assert!(!alive(fluid));
    let (code, err) = resume(out.path(), &[]);
    assert_eq!(code, Some(0), "{err}");
    assert_same_outputs(out.path(), forces, probes);
    // A finished run resumed again redoes the windows after its last checkpoint: the outputs
    // stay the same.
    let (code, err) = resume(out.path(), &[]);
    assert_eq!(code, Some(0), "{err}");
    assert_same_outputs(out.path(), forces, probes);
}

/// A participant that cannot checkpoint (the reference participants) makes a run with
/// checkpoints stop before its first window, naming it; `resume` of a folder without
/// checkpoints is refused with exit 2.
#[test]
fn checkpoints_are_refused_up_front_by_a_solver_that_cannot_take_them() {
    let out = Scratch::new("ckpt-refused");
    let o = coordinator()
        .arg("run")
        .arg(case("uniform_flow_fixed_member"))
        .arg("--out")
        .arg(out.path())
        .arg("--quiet")
        .args(["--checkpoint-every-s", "0.002"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("participant prescribed-flow") && err.contains("cannot checkpoint"),
        "{err}"
    );
    assert_eq!(integration_tests::summary(out.path())["steps"], 0);
    let (code, err) = resume(out.path(), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no complete checkpoint"), "{err}");
}
