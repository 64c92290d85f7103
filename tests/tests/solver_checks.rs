//! The solvers' own `--check` on every mutation of every case that the coordinator's checks
//! accept (the mutations of `coordinator/tests/case_mutations.rs`): what `coordinator check`
//! asks each participant after its own checks. Each answer is "valid", or "invalid" with lines
//! that name the key; never a crash, and always well under a second. An unknown key among a
//! solver's options is refused.

#[path = "../../coordinator/tests/mutations/mod.rs"]
mod mutations;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use coordinator::case_file::LoadedCase;
use coordinator::launch::{ParticipantSpec, check_with_solver};
use integration_tests::{bin_dir, repo_root};
use mutations::{Mutation, Seg};
use protocol::Role;

/// The longest one solver check may take (debug build, a loaded CI machine).
const SLOWEST: Duration = Duration::from_millis(1000);

/// The case files under `cases/` (benchmark suites, which hold `[[sweep]]`, left out).
fn cases() -> Vec<(PathBuf, String, toml::Table)> {
    let mut out = Vec::new();
    let mut dirs = vec![repo_root().join("cases")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("cases/ is readable") {
            let p = entry.expect("directory entry").path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&p).expect("case reads");
                let table: toml::Table = toml::from_str(&text).expect("case is TOML");
                if !table.contains_key("sweep") {
                    out.push((p, text, table));
                }
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// The built-in participants of a loaded case, as `coordinator check` would start them (a
/// solver given as a path is left out).
fn participants(loaded: &LoadedCase) -> Vec<ParticipantSpec> {
    let case = &loaded.case;
    let mut wanted = Vec::new();
    if let Some(f) = &case.fluid {
        wanted.push((Role::Fluid, f.solver.clone(), f.args.clone()));
    }
    if case.has_structure() {
        let s = case.structure_section();
        wanted.push((Role::Structure, s.solver, s.args));
    }
    wanted
        .into_iter()
        .filter(|(_, solver, _)| !solver.contains('/'))
        .map(|(role, solver, args)| ParticipantSpec {
            role,
            executable: bin_dir().join(&solver),
            solver,
            args,
        })
        .collect()
}

/// The problem with one solver answer, if any.
fn judge(m: &Mutation, spec: &ParticipantSpec, lines: &[String], took: Duration) -> Option<String> {
    if took > SLOWEST {
        return Some(format!("took {:.2} s", took.as_secs_f64()));
    }
    if lines.is_empty() {
        // The coordinator passes solver options on unread: an unknown one is the solver's to
        // refuse.
        let owner = match m.path.0.first() {
            Some(Seg::Key(k)) if k == "fluid" => Some(Role::Fluid),
            Some(Seg::Key(k)) if k == "structure" => Some(Role::Structure),
            _ => None,
        };
        let unknown_option = m.kind == mutations::Kind::UnknownKey
            && m.path.in_solver_options()
            && owner == Some(spec.role);
        return unknown_option.then(|| "accepted an unknown option".into());
    }
    if let Some(crash) = lines.iter().find(|l| l.contains("--check failed")) {
        return Some(format!("crashed: {crash}"));
    }
    // A solver names keys in its own terms (`params.contact.spheres_across` for
    // `structure.options.contact.spheres_across`): the key's last name must appear. A time step
    // refused against a stability limit names the limit, whatever input moved it (gravity,
    // viscosity, water height, contact stiffness). A deleted `solver` brings in the default
    // solver, whose refusal says that it checked.
    if lines
        .iter()
        .any(|l| l.contains("stability limit") || l.contains("step limit"))
    {
        return None;
    }
    if m.kind == mutations::Kind::Deleted
        && m.path.0.last() == Some(&Seg::Key("solver".into()))
        && lines.iter().any(|l| l.contains("(checked by "))
    {
        return None;
    }
    let leaf = m.path.0.iter().rev().find_map(|s| match s {
        Seg::Key(k) => Some(k.clone()),
        Seg::Index(_) => None,
    });
    let mut names = m.names();
    names.extend(leaf);
    let named = lines.iter().any(|l| names.iter().any(|k| l.contains(k)));
    (!named).then(|| format!("refused without naming `{}`: {lines:?}", m.path))
}

#[test]
fn solver_checks_answer_every_accepted_mutation_quickly_and_by_key() {
    let bins = bin_dir();
    let cases = cases();
    let mut jobs: Vec<(usize, Mutation, String)> = Vec::new();
    for (i, (path, text, table)) in cases.iter().enumerate() {
        assert!(
            coordinator::check_case(path, text, &[]).is_ok(),
            "{} must be valid",
            path.display()
        );
        for m in mutations::all(table) {
            let mutated = toml::to_string(&m.apply(table)).expect("re-encoding a mutation");
            if coordinator::check_case(path, &mutated, &[]).is_ok() {
                jobs.push((i, m, mutated));
            }
        }
    }
    let next = AtomicUsize::new(0);
    let problems = Mutex::new(Vec::new());
    let checks = AtomicUsize::new(0);
    let start = Instant::now();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some((i, m, text)) = jobs.get(k) else {
                        break;
                    };
                    let path: &Path = &cases[*i].0;
                    let loaded =
                        coordinator::check_case(path, text, &[]).expect("accepted a moment ago");
                    for spec in participants(&loaded) {
                        let t0 = Instant::now();
                        let errors = check_with_solver(&spec, &loaded);
                        let took = t0.elapsed();
                        let _ = checks.fetch_add(1, Ordering::Relaxed);
                        let lines: Vec<String> = errors.iter().map(ToString::to_string).collect();
                        if let Some(problem) = judge(m, &spec, &lines, took) {
                            problems.lock().expect("lock").push(format!(
                                "{}: {:?} of `{}` ({}): {problem}",
                                path.strip_prefix(repo_root()).unwrap_or(path).display(),
                                m.kind,
                                m.path,
                                spec.solver
                            ));
                        }
                    }
                }
            });
        }
    });
    eprintln!(
        "{} solver checks of {} accepted mutations in {:.1} s on {threads} threads ({})",
        checks.load(Ordering::Relaxed),
        jobs.len(),
        start.elapsed().as_secs_f64(),
        bins.display()
    );
    let problems = problems.into_inner().expect("lock");
    assert!(
        problems.is_empty(),
        "{} solver answers went wrong:\n{}",
        problems.len(),
        problems.join("\n")
    );
}
