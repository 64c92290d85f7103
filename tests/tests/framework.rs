//! The co-simulation framework end to end: the real coordinator, the real reference
//! participants, real iceoryx2 shared memory.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use integration_tests::{
    Csv, Scratch, alive, case, children_of, cmdline, coordinator, files_of_coordinator, roles,
    run_case, run_files, run_ok, signal, summary, wait_until_gone,
};

/// Analytic drag ½ C_D(0) ρ U² D h with C_D(0) = 2.10 (default table), ρ = 1000 kg/m³,
/// U = 1 m/s, D = 0.05 m, h = 0.2 m.
const DRAG_N: f64 = 0.5 * 2.10 * 1000.0 * 1.0 * 0.05 * 0.2;
/// Buoyancy ρ g D² h with g = 9.8 m/s².
const BUOYANCY_N: f64 = 1000.0 * 9.8 * 0.05 * 0.05 * 0.2;

/// UNIFORM FLOW ON A FIXED SQUARE MEMBER (issue acceptance case (a)).
///
/// ```text
///   λ = 0 above z = 0.2 m      |  |  member D = 0.05 m, 0.3 m tall, fixed at the floor
///  ~~~~~~~~~~~~~~~~~~~~~~~~~~~ |  | ~~~ flat free surface, sharp λ (1 below, 0 above)
///   U = 1 m/s  --->            |  |
/// ```
/// Tolerances: the issue allows 0.5 %; with a sharp surface and sub-members that tile the wet
/// height exactly the model is exact, so the check is at 0.5 % as asked (round-off in
/// practice). The fluid's summed reaction must equal minus the drag to round-off (1e-12 rel).
#[test]
fn uniform_flow_fixed_member_matches_closed_form() {
    let out = Scratch::new("uniform");
    run_ok(&case("uniform_flow_fixed_member"), out.path(), &[]);
    let forces = Csv::read(&out.join("forces.csv"));
    let expected_header = "time_s,member,drag_x_n,drag_y_n,drag_z_n,buoy_x_n,buoy_y_n,buoy_z_n,fx_n,fy_n,fz_n,mean_vx_m_s,mean_vy_m_s,mean_vz_m_s";
    assert!(
        forces.header.join(",").starts_with(expected_header),
        "{:?}",
        forces.header
    );
    assert_eq!(forces.rows.len(), 20, "one row per step for the one member");
    let fx = forces.numbers("fx_n");
    let buoy = forces.numbers("buoy_z_n");
    let drag = forces.numbers("drag_x_n");
    for k in 0..fx.len() {
        assert!(
            (drag[k] - DRAG_N).abs() <= 0.005 * DRAG_N,
            "drag {} vs {DRAG_N}",
            drag[k]
        );
        assert!(
            (buoy[k] - BUOYANCY_N).abs() <= 0.005 * BUOYANCY_N,
            "buoyancy {}",
            buoy[k]
        );
        assert!((fx[k] - DRAG_N).abs() <= 0.005 * DRAG_N);
    }
    // the fluid got minus the drag, window by window (probes row k+1 holds window k)
    let probes = Csv::read(&out.join("probes.csv"));
    let reaction = probes.numbers("reaction_sum_x_n");
    assert_eq!(reaction.len(), 21);
    for k in 0..20 {
        assert!(
            (reaction[k + 1] + drag[k]).abs() <= 1e-12 * DRAG_N,
            "{} vs {}",
            reaction[k + 1],
            drag[k]
        );
    }
    // the structure got drag + buoyancy through eqs. (22)-(23)
    let load_x = probes.numbers("post_load_x_n");
    let load_z = probes.numbers("post_load_z_n");
    assert!((load_x[20] - DRAG_N).abs() <= 1e-12 * DRAG_N);
    assert!((load_z[20] - BUOYANCY_N).abs() <= 1e-12 * BUOYANCY_N);
    let s = summary(out.path());
    assert_eq!(s["status"], "completed");
    assert_eq!(s["steps"], 20);
    for key in ["fluid", "structure", "coupling", "exchange"] {
        assert!(s["timings_s"][key].is_number(), "timings_s.{key} missing");
    }
    assert!(s["momentum"]["max_sent_imbalance_n"].as_f64().unwrap() <= 1e-12 * DRAG_N);
    assert!(out.join("vtk/fluid.pvd").exists() && out.join("vtk/structure.pvd").exists());
    assert!(out.join("vtk/structure_000020.vtu").exists());
    assert!(out.join("plots/forces_x.png").exists());
    assert!(
        run_files(s["run_id"].as_str().unwrap()).is_empty(),
        "shared memory left behind"
    );
}

/// The linear shear profile and the ramped surface: still exact sums across the seam, and the
/// drag follows the analytic ∫ ½ C_D ρ u(z)² D dz of the profile to within the sub-member
/// quadrature (midpoint rule, 30 sub-members, error below 0.5 %).
#[test]
fn shear_profile_with_ramped_surface() {
    let out = Scratch::new("shear");
    let set = [
        "fluid.options.bottom_velocity_m_s=[0.0, 0.0, 0.0]",
        "fluid.options.velocity_m_s=[2.0, 0.0, 0.0]",
        "fluid.options.surface_ramp=true",
        "run.end_time_s=0.005",
    ];
    run_ok(&case("uniform_flow_fixed_member"), out.path(), &set);
    let forces = Csv::read(&out.join("forces.csv"));
    let drag = forces.numbers("drag_x_n")[0];
    // u(z) = 2 z / 0.2 below the surface; λ ramps from 1 at z = 0.195 to 0 at 0.205, and
    // eq. (20) wets a sub-member fully for λ > 0.9, partly above: the wet height ends at
    // z ≈ 0.2 − 0.004 + the partly wet sub-member. Reference: midpoint quadrature of
    // ½ C_D ρ u² D over the wet length computed here independently.
    let (cd, rho, d, dz) = (2.10, 1000.0, 0.05, 0.01);
    let mut expect = 0.0;
    for k in 0..30 {
        let z = (k as f64 + 0.5) * dz;
        let lambda = (0.5 + (0.2 - z) / 0.01_f64).clamp(0.0, 1.0);
        let wet = if lambda < 0.5 {
            0.0
        } else if lambda > 0.9 {
            dz
        } else {
            dz * (lambda - 0.5) / 0.4
        };
        let u = if lambda > 0.0 {
            2.0 * (z / 0.2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        expect += 0.5 * cd * rho * u * u * d * wet;
    }
    assert!((drag - expect).abs() <= 1e-9 * expect, "{drag} vs {expect}");
    let probes = Csv::read(&out.join("probes.csv"));
    let r = probes.numbers("reaction_sum_x_n")[1];
    assert!((r + drag).abs() <= 1e-12 * drag);
}

/// Starts a long run of the uniform-flow case in the background with extra `--set`s and an
/// optional `COSIM_FAULT`, and waits until it is stepping (forces.csv has rows); returns the
/// coordinator and the fluid and structure pids.
fn start_long_run(
    out: &Scratch,
    set: &[&str],
    fault: Option<&str>,
) -> (std::process::Child, u32, u32) {
    let mut cmd = coordinator();
    let _ = cmd
        .arg("run")
        .arg(case("uniform_flow_fixed_member"))
        .arg("--out")
        .arg(out.path())
        .args([
            "--quiet",
            "--set",
            "run.end_time_s=200",
            "--set",
            "output.vtk_interval_s=0",
        ])
        .stderr(Stdio::piped());
    for s in set {
        let _ = cmd.args(["--set", s]);
    }
    if let Some(f) = fault {
        let _ = cmd.env("COSIM_FAULT", f);
    }
    let mut child = cmd.spawn().expect("coordinator starts");
    let pid = child.id();
    let started = Instant::now();
    loop {
        let rows = std::fs::read_to_string(out.join("forces.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 50 {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "the run did not start stepping"
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kids = children_of(pid);
    let fluid = *kids
        .iter()
        .find(|p| cmdline(**p).contains("prescribed-flow"))
        .expect("fluid child");
    let structure = *kids
        .iter()
        .find(|p| cmdline(**p).contains("rigid-structure"))
        .expect("structure child");
    (child, fluid, structure)
}

/// The run id a participant was started with (`--run-id ID` on its command line).
fn run_id_of(participant: u32) -> protocol::naming::RunId {
    let line = cmdline(participant);
    let id = line
        .split_whitespace()
        .skip_while(|a| *a != "--run-id")
        .nth(1)
        .unwrap_or_else(|| panic!("no --run-id in `{line}`"));
    protocol::naming::RunId::parse(id).unwrap()
}

/// The files and folders of a run that someone other than their owner may read, write or
/// enter, with their modes.
fn open_to_others(run: &protocol::naming::RunId) -> Vec<String> {
    use std::os::unix::fs::PermissionsExt;
    protocol::naming::leftover_files(run)
        .into_iter()
        .filter_map(|p| {
            // (a file may go between the listing and the look)
            let mode = std::fs::symlink_metadata(&p).ok()?.permissions().mode() & 0o777;
            (mode & 0o077 != 0).then(|| format!("{:o} {}", mode, p.display()))
        })
        .collect()
}

/// Waits for the coordinator to exit within `limit`; returns its status and stderr.
fn finish(
    mut child: std::process::Child,
    limit: Duration,
) -> (std::process::ExitStatus, String, Duration) {
    let t = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            let _ = std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err);
            return (status, err, t.elapsed());
        }
        if t.elapsed() > limit {
            let _ = child.kill();
            panic!("the coordinator did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The guarantees after a failed run: the coordinator names who failed and at which step, the
/// other participant is gone, what was written parses, the summary says "failed", and no
/// shared memory of the run remains.
fn assert_clean_failure(out: &Scratch, coordinator_pid: u32, other: u32, stderr: &str, who: &str) {
    assert!(stderr.contains(who), "stderr does not name {who}: {stderr}");
    assert!(
        stderr.contains("at step "),
        "stderr does not name the step: {stderr}"
    );
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "expected one line: {stderr}"
    );
    assert!(
        wait_until_gone(&[other], Duration::from_secs(2)),
        "the other participant {other} is still running"
    );
    let forces = Csv::read(&out.join("forces.csv"));
    assert!(forces.rows.len() > 50);
    let _ = Csv::read(&out.join("probes.csv"));
    let s = summary(out.path());
    assert_eq!(s["status"], "failed");
    assert!(s["failure"]["reason"].is_string());
    assert!(
        files_of_coordinator(coordinator_pid).is_empty(),
        "shared memory left: {:?}",
        files_of_coordinator(coordinator_pid)
    );
}

/// Issue acceptance (b): SIGKILL of the fluid mid-run.
#[test]
fn fluid_killed_mid_run_stops_the_run_cleanly() {
    let out = Scratch::new("kill");
    let (child, fluid, structure) = start_long_run(&out, &[], None);
    let pid = child.id();
    signal(fluid, libc::SIGKILL);
    let (status, err, took) = finish(child, Duration::from_secs(5));
    assert!(
        !status.success() && status.code() == Some(1),
        "{status:?}: {err}"
    );
    assert!(took < Duration::from_secs(5));
    assert!(err.contains("SIGKILL"), "{err}");
    assert_clean_failure(
        &out,
        pid,
        structure,
        &err,
        "fluid participant prescribed-flow",
    );
}

/// Stops one participant of a long run (`fault` for both) with SIGSTOP and checks that the run
/// ends within 10 s with the deadline error, whose text contains every one of `words`, the
/// stopped participant killed and the other one gone (`assert_clean_failure`).
fn stop_is_found_within_10_s(name: &str, stop_fluid: bool, fault: Option<&str>, words: &[&str]) {
    let out = Scratch::new(name);
    let (child, fluid, structure) = start_long_run(&out, &[], fault);
    let pid = child.id();
    let (stopped, other, label) = if stop_fluid {
        (fluid, structure, "fluid participant prescribed-flow")
    } else {
        (structure, fluid, "structure participant rigid-structure")
    };
    signal(stopped, libc::SIGSTOP);
    let (status, err, took) = finish(child, Duration::from_secs(20));
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(took < Duration::from_secs(10), "{took:?}: {err}");
    assert!(words.iter().all(|w| err.contains(w)), "{err}");
    assert!(!alive(stopped), "the stopped participant was not killed");
    assert_clean_failure(&out, pid, other, &err, label);
}

/// Issue acceptance (c): SIGSTOP of the structure → deadline error, same guarantees. With the
/// default `run.step_timeout_s` (120 s): the silent heartbeat ends the run within
/// `run.hang_floor_s` (5 s) of the stop, well inside the 10 s asked for.
#[test]
fn stopped_participant_hits_the_deadline() {
    stop_is_found_within_10_s(
        "stop",
        false,
        None,
        &[
            "did not deliver",
            "stopped",
            "no heartbeat for 5.0 s (run.hang_floor_s)",
        ],
    );
}

/// A participant that sends no heartbeat (as one of protocol minor < 2; `no_heartbeat` fault)
/// is judged by the pace of the run: stopped, it is found once its window has run
/// `run.hang_floor_s`, ten times the slowest window here being far less.
#[test]
fn stopped_participant_without_heartbeat_hits_the_pace_deadline() {
    stop_is_found_within_10_s(
        "stop-nobeat",
        true,
        Some("no_heartbeat@0"),
        &["stopped", "no heartbeat from it", "run.hang_factor"],
    );
}

/// The fixed `run.step_timeout_s` stays the upper bound when the hang rule would wait longer.
#[test]
fn step_timeout_stays_the_upper_bound() {
    let out = Scratch::new("stop-timeout");
    let set = ["run.step_timeout_s=1", "run.hang_floor_s=60"];
    let (child, fluid, structure) = start_long_run(&out, &set, None);
    signal(structure, libc::SIGSTOP);
    let (status, err, took) = finish(child, Duration::from_secs(20));
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(took < Duration::from_secs(5), "{took:?}: {err}");
    assert!(
        err.contains("within 1.0 s (its process is stopped, e.g. by SIGSTOP) (run.step_timeout_s)"),
        "{err}"
    );
    assert!(!alive(structure) && !alive(fluid));
}

/// Runs the uniform-flow case to the end with `--set`s and `COSIM_FAULT`; returns its output
/// and how long it took.
fn run_with_fault(name: &str, set: &[&str], fault: &str) -> (std::process::Output, Duration) {
    let out = Scratch::new(name);
    let mut cmd = coordinator();
    let _ = cmd
        .arg("run")
        .arg(case("uniform_flow_fixed_member"))
        .arg("--out")
        .arg(out.path())
        .arg("--quiet")
        .env("COSIM_FAULT", fault);
    for s in set {
        let _ = cmd.args(["--set", s]);
    }
    let t = Instant::now();
    let o = cmd.output().expect("coordinator runs");
    (o, t.elapsed())
}

/// A tight hang rule (1 s floor, factor 2 over windows of a millisecond) and a window that
/// takes 2.5 s (`slow_window`): a participant whose heartbeat goes on is slow, not hung, and
/// the run completes; without heartbeats the same window is taken for a hang, which shows the
/// rule was armed.
#[test]
fn a_long_window_with_heartbeat_is_not_taken_for_a_hang() {
    let set = [
        "run.end_time_s=0.05",
        "run.hang_floor_s=1",
        "run.hang_factor=2",
        "run.hang_after_windows=3",
        "output.vtk_interval_s=0",
    ];
    let (o, took) = run_with_fault("slow-beat", &set, "slow_window@30");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        took >= Duration::from_millis(2500),
        "{took:?}: the fault did not act"
    );
    let (o, _) = run_with_fault("slow-nobeat", &set, "slow_window@30,no_heartbeat@0");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("run.hang_factor") && err.contains("at step 30"),
        "{err}"
    );
}

/// Snapshot windows are compared with snapshot windows only: without heartbeats, under a
/// tight rule, snapshots that take 1.5 s (`slow_snapshots`) against plain windows of a
/// millisecond do not stop the run, neither the first (bounded by the step timeout only) nor
/// the later ones (2 × the first).
#[test]
fn slow_snapshot_windows_are_not_taken_for_a_hang() {
    let set = [
        "run.end_time_s=0.04",
        "run.hang_floor_s=1",
        "run.hang_factor=2",
        "run.hang_after_windows=3",
        "output.vtk_interval_s=0.01",
    ];
    let (o, took) = run_with_fault("slow-snap", &set, "slow_snapshots@1,no_heartbeat@0");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        took >= Duration::from_secs(6),
        "{took:?}: the fault did not act on the 4 snapshot windows"
    );
}

/// Ctrl-C (SIGINT to the coordinator) ends the run cleanly with status "interrupted".
#[test]
fn interrupt_shuts_down_in_order() {
    let out = Scratch::new("sigint");
    let (child, fluid, structure) = start_long_run(&out, &[], None);
    let pid = child.id();
    signal(pid, libc::SIGINT);
    let (status, err, _) = finish(child, Duration::from_secs(5));
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(!alive(fluid) && !alive(structure));
    assert_eq!(summary(out.path())["status"], "interrupted");
    assert!(files_of_coordinator(pid).is_empty());
}

/// A killed coordinator: its participants notice and exit instead of hanging, the last one out
/// removes the run's files, and no file of the run is open to other users while it runs.
#[test]
fn killed_coordinator_does_not_leave_participants_hanging() {
    let out = Scratch::new("orphan");
    let (child, fluid, structure) = start_long_run(&out, &[], None);
    let pid = child.id();
    let run = run_id_of(fluid);
    assert!(
        protocol::naming::leftover_files(&run).len() > 10,
        "the run's files are not where they are looked for"
    );
    assert_eq!(open_to_others(&run), Vec::<String>::new(), "while running");
    signal(pid, libc::SIGKILL);
    let _ = finish(child, Duration::from_secs(2));
    assert!(
        wait_until_gone(&[fluid, structure], Duration::from_secs(5)),
        "participants outlived their coordinator"
    );
    assert_eq!(
        protocol::naming::leftover_files(&run),
        Vec::<std::path::PathBuf>::new(),
        "the participants left files of the run behind"
    );
}

/// A run whose every process is killed (SIGKILL) cleans up nothing: what it leaves (shared
/// memory, static files, node folders) is open to its owner only, and the next `coordinator
/// run` sweeps all of it.
#[test]
fn a_run_killed_outright_is_swept_by_the_next() {
    let out = Scratch::new("killed");
    let (child, fluid, structure) = start_long_run(&out, &[], None);
    let pid = child.id();
    let run = run_id_of(fluid);
    for p in [fluid, structure, pid] {
        signal(p, libc::SIGKILL);
    }
    let _ = finish(child, Duration::from_secs(2));
    let _ = wait_until_gone(&[fluid, structure], Duration::from_secs(2));
    // (another test's coordinator may sweep them at any moment: whatever is left is checked)
    assert_eq!(open_to_others(&run), Vec::<String>::new(), "after the kill");
    let out2 = Scratch::new("killed-next");
    let o = run_case(
        &case("uniform_flow_fixed_member"),
        out2.path(),
        &["run.end_time_s=0.002"],
    );
    assert!(o.status.success());
    assert_eq!(
        protocol::naming::leftover_files(&run),
        Vec::<std::path::PathBuf>::new()
    );
    assert!(
        files_of_coordinator(pid).is_empty(),
        "{:?}",
        files_of_coordinator(pid)
    );
}

/// Issue acceptance (e): two runs at once do not interfere (each sees its own exact numbers).
#[test]
fn two_runs_at_once_do_not_interfere() {
    let (a, b) = (Scratch::new("par-a"), Scratch::new("par-b"));
    let spawn = |out: &Scratch, u: f64| {
        coordinator()
            .arg("run")
            .arg(case("uniform_flow_fixed_member"))
            .arg("--out")
            .arg(out.path())
            .args(["--quiet", "--set", "run.end_time_s=0.5"])
            .args([
                "--set",
                &format!("fluid.options.velocity_m_s=[{u}, 0.0, 0.0]"),
            ])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (ca, cb) = (spawn(&a, 1.0), spawn(&b, 2.0));
    for (c, out, u) in [(ca, &a, 1.0), (cb, &b, 2.0)] {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let fx = Csv::read(&out.join("forces.csv")).numbers("fx_n");
        assert_eq!(fx.len(), 500);
        let want = DRAG_N * u * u;
        assert!(
            fx.iter().all(|f| (f - want).abs() <= 1e-12 * want),
            "run with U = {u}"
        );
    }
}

/// Issue acceptance (d): malformed cases exit 2 naming the key, with nothing written.
#[test]
fn malformed_cases_are_refused_before_anything_starts() {
    let base = std::fs::read_to_string(case("uniform_flow_fixed_member")).unwrap();
    let edits: Vec<(&str, &str, &str)> = vec![
        // (replace, with, key expected in the message)
        ("dt_s = 1.0e-3", "dt_s = -1.0e-3", "run.dt_s"),
        ("dt_s = 1.0e-3", "dt_s = 0.0", "run.dt_s"),
        ("dt_s = 1.0e-3", "dt_s = \"fast\"", "run.dt_s"),
        ("end_time_s = 0.02", "end_time = 0.02", "end_time"),
        (
            "particle_diameter_m = 0.01",
            "particle_diametr_m = 0.01",
            "particle_diametr_m",
        ),
        (
            "particle_diameter_m = 0.01",
            "particle_diameter_m = -0.01",
            "fluid.particle_diameter_m",
        ),
        (
            "end_m = [0.5, 0.25, 0.3]",
            "end_m = [0.5, 0.25, 0.9]",
            "member[0].end_m",
        ),
        (
            "width_m = 0.05",
            "width_m = 0.0",
            "member[0].section.width_m",
        ),
        (
            "solver = \"prescribed-flow\"",
            "solver = \"prescribed-flwo\"",
            "fluid.solver",
        ),
        (
            "solver = \"rigid-structure\"",
            "solver = \"./no/such/solver\"",
            "structure.solver",
        ),
        (
            "material = \"rigid\"",
            "material = \"steel\"",
            "member[0].material",
        ),
        (
            "surface_height_m = 0.2",
            "surface_height_m = 0.9",
            "fluid.options.surface_height_m",
        ),
        (
            "surface_height_m = 0.2",
            "surface_hieght_m = 0.2",
            "surface_hieght_m",
        ),
        (
            "max_m = [1.0, 0.5, 0.5]",
            "max_m = [1.0, 0.5]",
            "tank.max_m",
        ),
        ("[output]", "[outptu]", "outptu"),
    ];
    let dir = Scratch::new("malformed");
    std::fs::create_dir_all(dir.path()).unwrap();
    for (i, (from, to, key)) in edits.iter().enumerate() {
        assert!(base.contains(from), "edit {i}: `{from}` not in the case");
        let text = base.replacen(from, to, 1);
        let path = dir.join(&format!("case{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = dir.join(&format!("out{i}"));
        let o = run_case(&path, &out, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "edit {i} ({to}): {err}");
        assert!(
            err.contains(key),
            "edit {i} ({to}): message does not name `{key}`: {err}"
        );
        assert!(
            err.contains(&format!("case{i}.toml")),
            "edit {i}: message does not name the file: {err}"
        );
        assert!(
            !out.exists(),
            "edit {i}: output written for an invalid case"
        );
        // `check` says the same
        let c = coordinator().arg("check").arg(&path).output().unwrap();
        assert_eq!(c.status.code(), Some(2), "check, edit {i}");
    }
    // a bad override is refused the same way
    for (set, key) in [
        ("run.dt_s=0", "run.dt_s"),
        ("run.hang_factor=1", "run.hang_factor"),
        ("run.hang_floor_s=0.5", "run.hang_floor_s"),
        ("run.hang_after_windows=-1", "run.hang_after_windows"),
    ] {
        let out = dir.join("out-set");
        let o = run_case(&case("uniform_flow_fixed_member"), &out, &[set]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert!(err.contains(key), "{set}: {err}");
        assert!(!out.exists());
    }
}

/// An output folder that holds a previous run is not overwritten by accident.
#[test]
fn previous_outputs_are_protected() {
    let out = Scratch::new("protect");
    let o = run_case(
        &case("uniform_flow_fixed_member"),
        out.path(),
        &["run.end_time_s=0.002"],
    );
    assert!(o.status.success());
    let before = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let o = run_case(
        &case("uniform_flow_fixed_member"),
        out.path(),
        &["run.end_time_s=0.003"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        before
    );
    let o = Command::new(integration_tests::bin_dir().join("coordinator"))
        .args([
            "run",
            case("uniform_flow_fixed_member").to_str().unwrap(),
            "--quiet",
            "--overwrite",
            "--out",
        ])
        .arg(out.path())
        .args(["--set", "run.end_time_s=0.003"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(summary(out.path())["steps"], 3);
}

/// A scene without members starts no structure process and does no coupling work; the fluid
/// still steps and answers its probes (here the analytic hydrostatic pressure).
#[test]
fn fluid_only_scene_starts_no_structure() {
    let dir = Scratch::new("fluid-only");
    std::fs::create_dir_all(dir.path()).unwrap();
    let text = r#"
[run]
dt_s = 1.0e-3
end_time_s = 0.01
[tank]
min_m = [0.0, 0.0, 0.0]
max_m = [1.0, 0.5, 0.5]
[fluid]
solver = "prescribed-flow"
particle_diameter_m = 0.01
[fluid.options]
velocity_m_s = [0.5, 0.0, 0.0]
surface_height_m = 0.2
[[probe]]
name = "p_floor_pa"
kind = "pressure"
position_m = [0.5, 0.25, 0.0]
"#;
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    run_ok(&path, &out, &[]);
    let s = summary(&out);
    assert_eq!(roles(&s), ["fluid"]);
    assert_eq!(s["timings_s"]["coupling"], 0.0);
    assert_eq!(Csv::read(&out.join("forces.csv")).rows.len(), 0);
    let p = Csv::read(&out.join("probes.csv")).numbers("p_floor_pa");
    assert_eq!(p.len(), 11);
    assert!((p[10] - 1000.0 * 9.8 * 0.2).abs() < 1e-9);
}

/// `coordinator sweep`: one run per value, one table; with the reference participants the force
/// per unit width of a member in uniform flow is the same for every width (½ C_D ρ U² h).
#[test]
fn sweep_runs_every_value_and_gathers_one_table() {
    let out = Scratch::new("sweep");
    let o = coordinator()
        .arg("sweep")
        .arg(case("uniform_flow_fixed_member"))
        .arg("--out")
        .arg(out.path())
        .args([
            "--vary",
            "member.post.drag_width_m=0.005,0.02,0.05",
            "--per-value",
            "--quiet",
        ])
        .args(["--set", "run.end_time_s=0.003"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = Csv::read(&out.join("sweep.csv"));
    assert_eq!(table.rows.len(), 3);
    let per = table.numbers("peak_fx_per_value");
    let expect = 0.5 * 2.10 * 1000.0 * 0.2;
    assert!(
        per.iter().all(|p| (p - expect).abs() < 1e-9 * expect),
        "{per:?}"
    );
    assert!(out.join("plots/sweep_post_fx_per_value.png").exists());
    // a bad value is refused before anything runs
    let bad = Scratch::new("sweep-bad");
    let o = coordinator()
        .arg("sweep")
        .arg(case("uniform_flow_fixed_member"))
        .arg("--out")
        .arg(bad.path())
        .args(["--vary", "member.post.drag_width_m=0.01,-1", "--quiet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!bad.path().exists());
}
