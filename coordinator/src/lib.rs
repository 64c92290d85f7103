//! # coordinator
//!
//! Runs a coupled case: reads and checks the case file, starts the participants (the fluid and
//! the structure are separate processes that speak the `protocol` crate over iceoryx2), steps the
//! serial staggered scheme with the unresolved coupling model of the paper (section 4) in
//! [`coupling`], and writes the outputs ([`output`]).
//!
//! The binary `coordinator` is a thin command line over [`run_command`] and [`check_command`].
#![warn(missing_docs)]

pub mod bench;
pub mod case_file;
pub mod compare;
pub mod coupling;
pub mod launch;
pub mod output;
pub mod progress;
pub mod run;
pub mod sweep;
pub mod validate;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use case_file::{CaseError, LoadedCase};
use launch::ParticipantSpec;

/// Exit code for a completed run or a valid case.
pub const EXIT_OK: u8 = 0;
/// Exit code for a run that failed after it started.
pub const EXIT_FAILED: u8 = 1;
/// Exit code for invalid input: nothing was started and nothing was written.
pub const EXIT_INVALID: u8 = 2;
/// Exit code for a run interrupted by Ctrl-C or SIGTERM.
pub const EXIT_INTERRUPTED: u8 = 130;

/// Loads, overrides and checks a case, including each participant's own `--check`.
pub fn prepare(
    path: &Path,
    overrides: &[String],
) -> Result<(LoadedCase, Vec<ParticipantSpec>), Vec<CaseError>> {
    let text = case_file::read_text(path)?;
    let loaded = check_case(path, &text, overrides)?;
    let specs = launch::participants(&loaded)?;
    let errors: Vec<CaseError> = specs
        .iter()
        .flat_map(|s| launch::check_with_solver(s, &loaded))
        .collect();
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok((loaded, specs))
}

/// The coordinator's own checks of the case text of the file at `path`: TOML syntax, overrides,
/// the schema (types, unknown and missing keys, non-finite numbers), values, sizes and counts
/// (`validate`) and the reference data. Everything `coordinator check` does before it asks the
/// solvers (`--check`); in-process and without side effects.
pub fn check_case(
    path: &Path,
    text: &str,
    overrides: &[String],
) -> Result<LoadedCase, Vec<CaseError>> {
    let mut loaded = case_file::parse(path, text, overrides)?;
    if let Ok(abs) = loaded.dir.canonicalize() {
        loaded.dir = abs;
    }
    let file = loaded.path.display().to_string();
    let errors = validate::validate(&loaded.case, &file);
    if !errors.is_empty() {
        return Err(loaded.generated.remap(errors));
    }
    let errors = case_file::generate::overlap::check(&loaded.case, &loaded.generated, &file);
    if !errors.is_empty() {
        return Err(errors);
    }
    let errors = check_references(&loaded);
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(loaded)
}

/// `[[output.reference]]`: the probe must exist (declared, or a resolved body's force column)
/// and the file must read.
fn check_references(loaded: &LoadedCase) -> Vec<CaseError> {
    let case = &loaded.case;
    let mut known: Vec<String> = case.probes.iter().map(|p| p.name.clone()).collect();
    for body in case.fluid.iter().flat_map(|f| &f.resolved_bodies) {
        for c in ["fx", "fy", "fz"] {
            known.push(format!("{}_{c}_n", body.name));
            known.push(format!("{}_{c}_pair_n", body.name));
        }
    }
    let file = loaded.path.display().to_string();
    let mut errors = Vec::new();
    for (i, r) in case.output.references.iter().enumerate() {
        let key = format!("output.reference[{i}]");
        if !known.contains(&r.probe) {
            errors.push(CaseError {
                file: file.clone(),
                key: format!("{key}.probe"),
                reason: format!("no probe named `{}`", r.probe),
            });
        }
        if !(r.time_scale_s.is_finite() && r.time_scale_s > 0.0) {
            errors.push(CaseError {
                file: file.clone(),
                key: format!("{key}.time_scale_s"),
                reason: format!(
                    "must be a positive number of seconds, got {}",
                    r.time_scale_s
                ),
            });
        }
        if !(r.value_scale.is_finite() && r.value_scale != 0.0) {
            errors.push(CaseError {
                file: file.clone(),
                key: format!("{key}.value_scale"),
                reason: format!("must be a non-zero number, got {}", r.value_scale),
            });
        }
        if !(r.max_lead_s.is_finite() && r.max_lead_s >= 0.0) {
            errors.push(CaseError {
                file: file.clone(),
                key: format!("{key}.max_lead_s"),
                reason: format!("must be a finite time >= 0 s, got {}", r.max_lead_s),
            });
        }
        if let (Some(a), Some(b)) = (r.compare_from_s, r.compare_to_s)
            && a.partial_cmp(&b) != Some(std::cmp::Ordering::Less)
        {
            errors.push(CaseError {
                file: file.clone(),
                key: format!("{key}.compare_to_s"),
                reason: format!(
                    "must be later than {key}.compare_from_s = {} s, got {} s",
                    validate::limits::num(a),
                    validate::limits::num(b)
                ),
            });
        }
        if let Err(reason) = output::reference::load(&loaded.dir, r) {
            errors.push(CaseError {
                file: file.clone(),
                key: format!("{key}.file"),
                reason,
            });
        }
    }
    errors
}

fn print_errors(errors: &[CaseError]) {
    for e in errors {
        eprintln!("error: {e}");
    }
}

/// `coordinator check CASE`: exit 0 if the case is valid, 2 with one line per problem if not.
pub fn check_command(path: &Path, overrides: &[String]) -> u8 {
    match prepare(path, overrides) {
        Ok((loaded, specs)) => {
            for g in &loaded.generated.records {
                eprintln!(
                    "{} {}: {} member{}",
                    g.kind,
                    g.name,
                    g.members.len(),
                    if g.members.len() == 1 { "" } else { "s" }
                );
            }
            let roles: Vec<String> = specs
                .iter()
                .map(|s| format!("{} = {}", s.role, s.solver))
                .collect();
            eprintln!(
                "{}: valid ({} steps of {} s; {})",
                loaded.path.display(),
                loaded.case.n_steps(),
                loaded.case.run.dt_s,
                roles.join(", ")
            );
            EXIT_OK
        }
        Err(errors) => {
            print_errors(&errors);
            EXIT_INVALID
        }
    }
}

/// Output files a previous run leaves; `--overwrite` removes exactly these.
const OUTPUT_ENTRIES: [&str; 8] = [
    "summary.json",
    "checkpoints",
    "forces.csv",
    "probes.csv",
    "coupling.csv",
    "vtk",
    "plots",
    "logs",
];

/// Checks the output folder before anything is written: refuses a file, or a folder that holds
/// a previous run unless `overwrite` (which removes that run's files and nothing else).
fn prepare_out_dir(out: &Path, overwrite: bool) -> Result<(), String> {
    if out.exists() && !out.is_dir() {
        return Err(format!(
            "--out {}: exists and is not a folder",
            out.display()
        ));
    }
    let previous = OUTPUT_ENTRIES.iter().any(|e| out.join(e).exists());
    if previous && !overwrite {
        return Err(format!(
            "--out {}: already holds the outputs of a run; choose another folder or pass --overwrite",
            out.display()
        ));
    }
    Ok(())
}

fn clear_previous(out: &Path) -> Result<(), String> {
    for entry in OUTPUT_ENTRIES {
        let p = out.join(entry);
        let r = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else if p.exists() {
            std::fs::remove_file(&p)
        } else {
            Ok(())
        };
        r.map_err(|e| format!("removing {}: {e}", p.display()))?;
    }
    std::fs::create_dir_all(out).map_err(|e| format!("creating {}: {e}", out.display()))
}

/// A flag that Ctrl-C and SIGTERM set (installed once per process).
pub fn interrupt_flag() -> Arc<AtomicBool> {
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    if let Err(e) =
        ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst))
    {
        eprintln!("warning: Ctrl-C will not stop the run cleanly: {e}");
    }
    interrupted
}

/// `coordinator run CASE --out DIR`: returns the process exit code.
pub fn run_command(
    path: &Path,
    out: &Path,
    overrides: &[String],
    overwrite: bool,
    quiet: bool,
) -> u8 {
    let (loaded, specs) = match prepare(path, overrides) {
        Ok(v) => v,
        Err(errors) => {
            print_errors(&errors);
            return EXIT_INVALID;
        }
    };
    if let Err(e) = prepare_out_dir(out, overwrite) {
        eprintln!("error: {e}");
        return EXIT_INVALID;
    }
    if let Err(e) = clear_previous(out) {
        eprintln!("error: {e}");
        return EXIT_FAILED;
    }
    execute_run(&loaded, &specs, out, quiet, None)
}

/// `coordinator resume OUT_DIR`: goes on with the run in `out` from its newest complete
/// checkpoint (with `from_previous`, the one before), with the case the run was started with;
/// returns the process exit code.
pub fn resume_command(out: &Path, from_previous: bool, quiet: bool) -> u8 {
    let resume = match run::find_checkpoint(out, from_previous) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_INVALID;
        }
    };
    let state = &resume.state;
    let case_path = PathBuf::from(&state.case_path);
    let prepared = check_case(&case_path, &state.merged_toml, &[]).and_then(|mut loaded| {
        loaded.overrides = state.overrides.clone();
        // The checkpoint's case is the expanded one; what the generators made is kept beside it.
        loaded.generated.records = state.generated.clone();
        let specs = launch::participants(&loaded)?;
        Ok((loaded, specs))
    });
    let (loaded, specs) = match prepared {
        Ok(v) => v,
        Err(errors) => {
            eprintln!(
                "error: the case of the checkpoint in {} is no longer valid here:",
                resume.folder.display()
            );
            print_errors(&errors);
            return EXIT_INVALID;
        }
    };
    if state.step >= loaded.case.n_steps() {
        eprintln!(
            "error: {}: the checkpoint is at the end of the run ({} windows); nothing to resume",
            resume.folder.display(),
            state.step
        );
        return EXIT_INVALID;
    }
    if !quiet {
        eprintln!(
            "resuming {} from {} (t = {} s)",
            loaded.path.display(),
            resume.folder.display(),
            state.step as f64 * loaded.case.run.dt_s
        );
    }
    execute_run(&loaded, &specs, out, quiet, Some(resume))
}

/// Runs `loaded` into `out` (new, or resumed from a checkpoint) and reports how it ended.
fn execute_run(
    loaded: &LoadedCase,
    specs: &[ParticipantSpec],
    out: &Path,
    quiet: bool,
    resume: Option<run::Resume>,
) -> u8 {
    let options = run::RunOptions {
        out_dir: PathBuf::from(out),
        quiet,
        interrupted: interrupt_flag(),
        resume,
    };
    let result = run::run(loaded, specs, &options);
    let s = &result.summary;
    match result.status {
        run::Status::Completed => {
            eprintln!(
                "completed {} steps ({:.4} s simulated) in {:.1} s; outputs in {}",
                s.steps,
                s.sim_time_s,
                s.wall_time_s,
                out.display()
            );
            for w in &s.warnings {
                eprintln!("warning: {w}");
            }
            if let Some(m) = &result.message {
                eprintln!("error: {m}");
                return EXIT_FAILED;
            }
            EXIT_OK
        }
        run::Status::Failed => {
            eprintln!("error: {}", result.message.unwrap_or_default());
            EXIT_FAILED
        }
        run::Status::Interrupted => {
            eprintln!("interrupted: {}", result.message.unwrap_or_default());
            EXIT_INTERRUPTED
        }
    }
}
