//! Finding the participant executables, letting each check the case, and starting them.

use std::io::{Read, Write};
use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use protocol::Role;

use crate::case_file::{CaseError, LoadedCase};

/// Built-in solvers, found next to the coordinator's own executable.
const BUILT_IN: [(&str, Role); 4] = [
    ("fluid-proc", Role::Fluid),
    ("prescribed-flow", Role::Fluid),
    ("structure-proc", Role::Structure),
    ("rigid-structure", Role::Structure),
];

/// A participant to start.
#[derive(Debug, Clone)]
pub struct ParticipantSpec {
    /// Its role.
    pub role: Role,
    /// The solver as named in the case.
    pub solver: String,
    /// The executable.
    pub executable: PathBuf,
    /// Extra arguments.
    pub args: Vec<String>,
}

/// The participants a case needs (a scene without members has no structure process, one
/// without a `[fluid]` section no fluid process), with their executables resolved.
pub fn participants(loaded: &LoadedCase) -> Result<Vec<ParticipantSpec>, Vec<CaseError>> {
    let case = &loaded.case;
    let mut specs = Vec::new();
    let mut errors = Vec::new();
    let file = loaded.path.display().to_string();
    let mut wanted = Vec::new();
    if let Some(f) = &case.fluid {
        wanted.push((
            Role::Fluid,
            f.solver.clone(),
            f.args.clone(),
            "fluid.solver",
        ));
    }
    if case.has_structure() {
        let s = case.structure_section();
        wanted.push((Role::Structure, s.solver, s.args, "structure.solver"));
    }
    for (role, solver, args, key) in wanted {
        match resolve(&solver, role, &loaded.dir) {
            Ok(executable) => specs.push(ParticipantSpec {
                role,
                solver,
                executable,
                args,
            }),
            Err(reason) => errors.push(CaseError {
                file: file.clone(),
                key: key.into(),
                reason,
            }),
        }
    }
    if errors.is_empty() {
        Ok(specs)
    } else {
        Err(errors)
    }
}

/// A built-in name, or a path (relative paths are relative to the case folder).
fn resolve(solver: &str, role: Role, case_dir: &Path) -> Result<PathBuf, String> {
    let path = if let Some((name, builtin_role)) = BUILT_IN.iter().find(|(n, _)| *n == solver) {
        if *builtin_role != role {
            return Err(format!(
                "`{name}` is a {builtin_role} solver, not a {role} solver"
            ));
        }
        let here = std::env::current_exe()
            .map_err(|e| format!("cannot locate the coordinator executable: {e}"))?;
        here.with_file_name(name)
    } else if solver.contains('/') {
        let p = PathBuf::from(solver);
        if p.is_absolute() { p } else { case_dir.join(p) }
    } else {
        let names: Vec<&str> = BUILT_IN
            .iter()
            .filter(|(_, r)| *r == role)
            .map(|(n, _)| *n)
            .collect();
        return Err(format!(
            "unknown solver `{solver}`: use a built-in {role} solver ({}) or a path to an executable",
            names.join(", ")
        ));
    };
    match std::fs::metadata(&path) {
        Ok(m) if m.is_file() && m.permissions().mode() & 0o111 != 0 => Ok(path),
        Ok(_) => Err(format!("{} is not an executable file", path.display())),
        Err(_) => Err(format!(
            "executable not found: {} (build the workspace with `cargo build --release`)",
            path.display()
        )),
    }
}

/// Runs `<solver> --check -` with the merged case on standard input; the solver prints one
/// line `key `…`: reason` per problem and exits 2 if the case is not valid for it (a key of a
/// generated member is moved to its generator's, [`crate::case_file::Generated::remap`]). A solver that
/// has not answered within `run.handshake_timeout_s` is stopped and the check fails.
pub fn check_with_solver(spec: &ParticipantSpec, loaded: &LoadedCase) -> Vec<CaseError> {
    let file = loaded.path.display().to_string();
    let fail = |reason: String| {
        vec![CaseError {
            file: file.clone(),
            key: String::new(),
            reason,
        }]
    };
    let mut child = match Command::new(&spec.executable)
        .args(&spec.args)
        .args(["--check", "-"])
        .current_dir(&loaded.dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => return fail(format!("cannot run {}: {e}", spec.executable.display())),
    };
    // The case goes in and the answer comes out on threads of their own, so that a solver that
    // neither reads nor exits cannot hold the check past its deadline.
    let stdin = child.stdin.take();
    let text = loaded.merged_toml.clone();
    let _writer = std::thread::spawn(move || {
        if let Some(mut stdin) = stdin {
            // A solver that exits early closes the pipe; its exit status tells the rest.
            let _ = stdin.write_all(text.as_bytes());
        }
    });
    let stderr = child.stderr.take();
    let reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(mut stderr) = stderr {
            let _ = stderr.read_to_end(&mut bytes);
        }
        bytes
    });
    let limit = loaded.case.run.handshake_timeout_s;
    let deadline = Instant::now() + Duration::from_secs_f64(limit.clamp(1.0, 1e6));
    let mut poll = Duration::from_millis(2);
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if Instant::now() < deadline => {
                std::thread::sleep(poll);
                poll = (poll * 2).min(Duration::from_millis(50));
            }
            Ok(None) => {
                let _ = child.kill();
                let _ = child.wait();
                return fail(format!(
                    "{} --check gave no answer within {limit} s (run.handshake_timeout_s)",
                    spec.solver
                ));
            }
            Err(e) => return fail(format!("{} --check: {e}", spec.solver)),
        }
    };
    let bytes = reader.join().unwrap_or_default();
    let stderr = String::from_utf8_lossy(&bytes);
    match status.code() {
        Some(0) => Vec::new(),
        // a generated member's problem at the generator's key that made it
        Some(2) => loaded.generated.remap(
            stderr
                .lines()
                .filter_map(|line| {
                    let line = line.trim();
                    let body = line.split_once("] ").map(|(_, b)| b).unwrap_or(line);
                    if body.is_empty() {
                        return None;
                    }
                    Some(
                        match body.strip_prefix("key `").and_then(|r| r.split_once("`: ")) {
                            Some((key, reason)) => CaseError {
                                file: file.clone(),
                                key: key.to_string(),
                                reason: format!("{reason} (checked by {})", spec.solver),
                            },
                            None => CaseError {
                                file: file.clone(),
                                key: String::new(),
                                reason: format!("{}: {body}", spec.solver),
                            },
                        },
                    )
                })
                .collect(),
        ),
        _ => fail(format!(
            "{} --check failed ({}): {}",
            spec.solver,
            status,
            stderr.trim()
        )),
    }
}

/// Starts a participant in its own process group (so a terminal's Ctrl-C reaches only the
/// coordinator, which then shuts the participants down in order), with its output in `log`.
pub fn spawn(
    spec: &ParticipantSpec,
    run_id: &str,
    case_dir: &Path,
    log: &Path,
    append: bool,
) -> Result<Child, String> {
    // A resumed run goes on in the logs of the run it resumes.
    let file = std::fs::OpenOptions::new()
        .create(true)
        .write(true)
        .append(append)
        .truncate(!append)
        .open(log)
        .map_err(|e| format!("cannot create the log {}: {e}", log.display()))?;
    let err_file = file
        .try_clone()
        .map_err(|e| format!("cannot share the log {}: {e}", log.display()))?;
    Command::new(&spec.executable)
        .args(&spec.args)
        .args(["--run-id", run_id])
        .current_dir(case_dir)
        .stdin(Stdio::null())
        .stdout(file)
        .stderr(err_file)
        .process_group(0)
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", spec.executable.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_solver_check_that_does_not_answer_is_stopped_at_the_deadline() {
        use protocol::case_fixture::{fluid, run_and_tank};
        let dir = std::env::temp_dir().join(format!("cosim-launch-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let exe = dir.join("silent-solver");
        std::fs::write(&exe, "#!/bin/sh\nexec sleep 30\n").unwrap();
        std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
        let text = run_and_tank("[1, 1, 1]").replace("[tank]", "handshake_timeout_s = 1\n[tank]")
            + &fluid(Some("[0.5, 1, 0.2]"));
        let loaded =
            crate::case_file::parse(&dir.join("case.toml"), &text, &[]).expect("a valid case");
        let spec = ParticipantSpec {
            role: Role::Fluid,
            solver: "silent-solver".into(),
            executable: exe,
            args: Vec::new(),
        };
        let start = Instant::now();
        let errors = check_with_solver(&spec, &loaded);
        let took = start.elapsed();
        let _ = std::fs::remove_dir_all(&dir);
        assert!(took < Duration::from_secs(10), "took {took:?}");
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(
            errors[0].reason.contains("no answer within 1 s"),
            "{}",
            errors[0]
        );
    }
}
