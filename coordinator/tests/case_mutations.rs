//! Every key of every case under `cases/`, mutated (wrong type, NaN, ±inf, negative, zero,
//! 1e30, a huge integer, deleted, an unknown key beside it), through the checks `coordinator
//! check` runs in-process ([`coordinator::check_case`]): each mutation is accepted or refused
//! with a line that names the mutated key, never panics and takes well under a second. Two runs
//! of the real binary pin the exit status 2 and the line format.

mod mutations;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use mutations::{Kind, Mutation};

/// The longest one check may take (debug build, a loaded CI machine).
const SLOWEST: Duration = Duration::from_millis(500);

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("coordinator/ lives in the workspace")
        .to_path_buf()
}

/// Files read as TOML, with their paths.
type Files = Vec<(PathBuf, toml::Table)>;

/// Every `*.toml` under `cases/`, split into case files and benchmark suites (`[[sweep]]`).
fn case_files() -> (Files, Files) {
    fn visit(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .expect("cases/ is readable")
            .map(|e| e.expect("directory entry").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                visit(&p, out);
            } else if p.extension().is_some_and(|e| e == "toml") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    visit(&repo_root().join("cases"), &mut files);
    let (mut cases, mut suites) = (Vec::new(), Vec::new());
    for path in files {
        let text = std::fs::read_to_string(&path).expect("case file is readable");
        let table: toml::Table = toml::from_str(&text).expect("case file is TOML");
        if table.contains_key("sweep") {
            suites.push((path, table));
        } else {
            cases.push((path, table));
        }
    }
    (cases, suites)
}

/// What one check gave: `Ok` or the error lines; `Err` for a panic.
type Outcome = Result<Result<(), Vec<String>>, String>;

fn check(path: &Path, text: &str, overrides: &[String]) -> (Outcome, Duration) {
    let start = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| {
        coordinator::check_case(path, text, overrides)
    }));
    let took = start.elapsed();
    let outcome = match result {
        Ok(Ok(_)) => Ok(Ok(())),
        Ok(Err(errors)) => Ok(Err(errors.iter().map(ToString::to_string).collect())),
        Err(payload) => Err(payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panic".into())),
    };
    (outcome, took)
}

/// The problem with one mutation's outcome, if any.
fn judge(m: &Mutation, outcome: &Outcome, took: Duration) -> Option<String> {
    if took > SLOWEST {
        return Some(format!("took {:.2} s", took.as_secs_f64()));
    }
    let lines = match outcome {
        Err(panic) => return Some(format!("panicked: {panic}")),
        Ok(Ok(())) => {
            let must_refuse = matches!(m.kind, Kind::Nan | Kind::Inf | Kind::NegInf)
                || (m.kind == Kind::UnknownKey && !m.path.in_solver_options());
            return must_refuse.then(|| "accepted".to_string());
        }
        Ok(Err(lines)) => lines,
    };
    if lines.is_empty() {
        return Some("refused with no error line".into());
    }
    let names = m.names();
    let named = lines.iter().any(|l| {
        names
            .iter()
            .any(|k| l.contains(&format!("key `{k}`")) || l.contains(k))
    });
    (!named).then(|| format!("refused without naming `{}`: {lines:?}", m.path))
}

#[test]
fn every_key_of_every_case_is_refused_by_name_or_accepted() {
    let (cases, _) = case_files();
    assert!(cases.len() >= 10, "found only {} case files", cases.len());
    let jobs: Vec<(usize, Mutation)> = cases
        .iter()
        .enumerate()
        .flat_map(|(i, (path, table))| {
            let text = toml::to_string(table).expect("re-encoding a case");
            let (outcome, _) = check(path, &text, &[]);
            assert_eq!(outcome, Ok(Ok(())), "{} must be valid", path.display());
            mutations::all(table).into_iter().map(move |m| (i, m))
        })
        .collect();
    let next = AtomicUsize::new(0);
    let problems = Mutex::new(Vec::new());
    let refused = AtomicUsize::new(0);
    let slowest = Mutex::new(Duration::ZERO);
    let start = Instant::now();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    // CASE_MUTATIONS_LIST_ACCEPTED=1 lists the accepted mutations (to audit what passes).
    let list_accepted = std::env::var_os("CASE_MUTATIONS_LIST_ACCEPTED").is_some();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some((i, m)) = jobs.get(k) else { break };
                    let (path, table) = &cases[*i];
                    let text = toml::to_string(&m.apply(table)).expect("re-encoding a mutation");
                    let (outcome, took) = check(path, &text, &[]);
                    if matches!(outcome, Ok(Err(_))) {
                        let _ = refused.fetch_add(1, Ordering::Relaxed);
                    }
                    {
                        let mut w = slowest.lock().expect("no panic holds the lock");
                        *w = (*w).max(took);
                    }
                    if list_accepted && outcome == Ok(Ok(())) {
                        eprintln!("accepted: {}: {:?} of `{}`", path.display(), m.kind, m.path);
                    }
                    if let Some(problem) = judge(m, &outcome, took) {
                        let line = format!(
                            "{}: {:?} of `{}`: {problem}",
                            path.strip_prefix(repo_root()).unwrap_or(path).display(),
                            m.kind,
                            m.path
                        );
                        problems.lock().expect("no panic holds the lock").push(line);
                    }
                }
            });
        }
    });
    let problems = problems.into_inner().expect("no panic holds the lock");
    eprintln!(
        "{} mutations of {} cases in {:.1} s on {threads} threads ({} refused, slowest check \
         {:.1} ms)",
        jobs.len(),
        cases.len(),
        start.elapsed().as_secs_f64(),
        refused.load(Ordering::Relaxed),
        slowest.into_inner().expect("lock").as_secs_f64() * 1e3
    );
    assert!(
        problems.is_empty(),
        "{} mutations went wrong:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// The suites under `cases/bench/` are not cases; each of their sweeps names a case and the
/// overrides of its lines, which must give valid cases at every swept value.
#[test]
fn every_benchmark_sweep_names_valid_cases() {
    let (_, suites) = case_files();
    for (suite, table) in suites {
        let dir = suite.parent().expect("suite folder");
        let sweeps = table["sweep"].as_array().expect("[[sweep]] is an array");
        for sweep in sweeps {
            let case = dir.join(sweep["case"].as_str().expect("sweep.case"));
            let text = std::fs::read_to_string(&case).expect("the sweep's case reads");
            let strings = |key: &str, of: &toml::Value| -> Vec<String> {
                of.get(key)
                    .and_then(toml::Value::as_array)
                    .map(|a| {
                        a.iter()
                            .filter_map(|v| v.as_str().map(String::from))
                            .collect()
                    })
                    .unwrap_or_default()
            };
            let vary = sweep["vary"].as_str().expect("sweep.vary");
            let values = sweep["values"].as_array().expect("sweep.values");
            let lines: Vec<Vec<String>> = match sweep.get("line").and_then(|l| l.as_array()) {
                Some(lines) => lines.iter().map(|l| strings("set", l)).collect(),
                None => vec![Vec::new()],
            };
            for value in values {
                for line in &lines {
                    let mut set = strings("set", sweep);
                    set.extend(line.iter().cloned());
                    set.push(format!("{vary}={value}"));
                    let (outcome, _) = check(&case, &text, &set);
                    assert_eq!(
                        outcome,
                        Ok(Ok(())),
                        "{}: sweep `{}` with {set:?}",
                        suite.display(),
                        sweep["name"]
                    );
                }
            }
        }
    }
}

/// The real binary: exit status 2 and ``error: <file>: key `<key>`: <reason>`` lines.
#[test]
fn coordinator_check_exits_2_naming_the_key() {
    let exe = env!("CARGO_BIN_EXE_coordinator");
    let case = repo_root().join("cases/hydrostatic_tank/case.toml");
    let out = Command::new(exe)
        .args(["check"])
        .arg(&case)
        .args(["--set", "probe.0.positon_m=[0, 0, 0]"])
        .output()
        .expect("running coordinator check");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let expected = format!(
        "error: {}: key `probe[0].positon_m`: unknown key for a `pressure` probe",
        case.display()
    );
    assert!(stderr.starts_with(&expected), "{stderr}");

    let dir = std::env::temp_dir().join(format!("cosim-mutation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let file = dir.join("case.toml");
    let text = std::fs::read_to_string(&case).expect("case reads");
    std::fs::write(&file, format!("{text}\n[run]\ndt_s = 1e-3\n")).expect("scratch case");
    let out = Command::new(exe)
        .arg("check")
        .arg(&file)
        .output()
        .expect("running coordinator check");
    let _ = std::fs::remove_dir_all(&dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let expected = format!("error: {}: key `run`: line ", file.display());
    assert!(stderr.starts_with(&expected), "{stderr}");
    assert!(stderr.contains("duplicate table `[run]`"), "{stderr}");
}
