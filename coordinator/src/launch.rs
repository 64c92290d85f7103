//! Finding the participant executables, letting each check the case, and starting them.

use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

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
/// line `key `…`: reason` per problem and exits 2 if the case is not valid for it.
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
    if let Some(mut stdin) = child.stdin.take() {
        // A solver that exits early closes the pipe; its exit status tells the rest.
        let _ = stdin.write_all(loaded.merged_toml.as_bytes());
    }
    let out = match child.wait_with_output() {
        Ok(o) => o,
        Err(e) => return fail(format!("{} --check: {e}", spec.solver)),
    };
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => Vec::new(),
        Some(2) => stderr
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
        _ => fail(format!(
            "{} --check failed ({}): {}",
            spec.solver,
            out.status,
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
) -> Result<Child, String> {
    let file = std::fs::File::create(log)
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
