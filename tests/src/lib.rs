//! Helpers for the integration tests: build and find the real binaries, scratch output folders,
//! CSV and summary readers, process inspection.
//!
//! The tests start the real `coordinator`, which starts the real participants; everything talks
//! over real iceoryx2 shared memory. Every run gets its own run id (hence its own service names
//! and shared-memory prefix), so the tests run in parallel.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The workspace root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ lives in the workspace")
        .to_path_buf()
}

/// The folder with the workspace binaries of the profile this test was built with. The
/// binaries are (re)built once per test process with the same cargo and profile, so a test run
/// never uses stale executables.
pub fn bin_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let exe = std::env::current_exe().expect("test executable path");
        // target/<profile>/deps/<test> -> target/<profile>
        let dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("test executable inside target/<profile>/deps")
            .to_path_buf();
        let profile = dir
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or("debug")
            .to_string();
        let target = dir.parent().expect("target folder").to_path_buf();
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(repo_root())
            .args(["build", "--bins", "--workspace", "--quiet"])
            .env("CARGO_TARGET_DIR", &target);
        if profile == "release" {
            let _ = cmd.arg("--release");
        } else if profile != "debug" {
            let _ = cmd.args(["--profile", &profile]);
        }
        let status = cmd.status().expect("running cargo build for the binaries");
        assert!(status.success(), "building the workspace binaries failed");
        dir
    })
}

/// A `coordinator` command.
pub fn coordinator() -> Command {
    Command::new(bin_dir().join("coordinator"))
}

/// A case file of the repository.
pub fn case(name: &str) -> PathBuf {
    repo_root().join("cases").join(name).join("case.toml")
}

/// A scratch folder under the system temp dir, removed on drop unless the test failed.
pub struct Scratch(PathBuf);

impl Scratch {
    /// A fresh, not yet existing path (the coordinator creates it).
    pub fn new(name: &str) -> Scratch {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let p =
            std::env::temp_dir().join(format!("cosim-it-{name}-{}-{nanos}", std::process::id()));
        Scratch(p)
    }

    /// The path.
    pub fn path(&self) -> &Path {
        &self.0
    }

    /// A path inside.
    pub fn join(&self, rel: &str) -> PathBuf {
        self.0.join(rel)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A CSV file: header and numeric rows (non-numeric cells read as NaN, their text kept).
pub struct Csv {
    /// Column names.
    pub header: Vec<String>,
    /// Rows as text cells.
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    /// Reads a CSV file written by the coordinator; panics with the line on a ragged row.
    pub fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path)
            .unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap_or_else(|| panic!("{} is empty", path.display()))
            .split(',')
            .map(str::to_string)
            .collect();
        let rows: Vec<Vec<String>> = lines
            .enumerate()
            .map(|(i, l)| {
                let cells: Vec<String> = l.split(',').map(str::to_string).collect();
                assert_eq!(
                    cells.len(),
                    header.len(),
                    "{} line {} has {} cells for {} columns: {l}",
                    path.display(),
                    i + 2,
                    cells.len(),
                    header.len()
                );
                cells
            })
            .collect();
        Csv { header, rows }
    }

    /// Index of a column.
    pub fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    /// A column as numbers.
    pub fn numbers(&self, name: &str) -> Vec<f64> {
        let c = self.col(name);
        self.rows
            .iter()
            .map(|r| r[c].parse().unwrap_or(f64::NAN))
            .collect()
    }

    /// A column as text.
    pub fn text(&self, name: &str) -> Vec<String> {
        let c = self.col(name);
        self.rows.iter().map(|r| r[c].clone()).collect()
    }
}

/// Runs `coordinator bench` on a suite of `cases/bench/` into `out` with extra arguments.
pub fn bench(suite: &str, out: &Path, args: &[&str]) -> std::process::Output {
    coordinator()
        .arg("bench")
        .arg(repo_root().join("cases/bench").join(suite))
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap()
}

/// Reads `summary.json`.
pub fn summary(out: &Path) -> serde_json::Value {
    let p = out.join("summary.json");
    let text =
        std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("reading {}: {e}", p.display()));
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// Child processes of a process (Linux `/proc/<pid>/task/<pid>/children`).
pub fn children_of(pid: u32) -> Vec<u32> {
    std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/children"))
        .unwrap_or_default()
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect()
}

/// The command line of a process.
pub fn cmdline(pid: u32) -> String {
    std::fs::read(format!("/proc/{pid}/cmdline"))
        .map(|b| String::from_utf8_lossy(&b).replace('\0', " "))
        .unwrap_or_default()
}

/// Whether a process exists and is not a zombie.
pub fn alive(pid: u32) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return false;
    };
    let state = stat
        .rfind(')')
        .and_then(|i| stat[i + 1..].trim_start().chars().next());
    !matches!(state, Some('Z') | Some('X') | None)
}

/// Waits until none of `pids` is alive or `timeout` has passed; returns whether they are gone.
pub fn wait_until_gone(pids: &[u32], timeout: std::time::Duration) -> bool {
    let t = std::time::Instant::now();
    while pids.iter().any(|&p| alive(p)) {
        if t.elapsed() >= timeout {
            return false;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    true
}

/// Files whose names start with `prefix` in shared memory or iceoryx2's folders.
fn files_with_prefix(prefix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for dir in [
        "/dev/shm",
        "/tmp/iceoryx2",
        "/tmp/iceoryx2/services",
        "/tmp/iceoryx2/nodes",
    ] {
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with(prefix) {
                    found.push(e.path());
                }
            }
        }
    }
    found
}

/// Files of a run (by its id) still in shared memory or iceoryx2's folders.
pub fn run_files(run_id: &str) -> Vec<PathBuf> {
    files_with_prefix(&format!("cosim_{run_id}_"))
}

/// Files of any run started by the coordinator with this pid.
pub fn files_of_coordinator(pid: u32) -> Vec<PathBuf> {
    files_with_prefix(&format!("cosim_{pid}x"))
}

/// Runs `coordinator run CASE --out OUT --quiet [--set …]` to the end.
pub fn run_case(case_path: &Path, out: &Path, set: &[&str]) -> std::process::Output {
    let mut cmd = coordinator();
    let _ = cmd
        .arg("run")
        .arg(case_path)
        .arg("--out")
        .arg(out)
        .arg("--quiet");
    for s in set {
        let _ = cmd.args(["--set", s]);
    }
    cmd.output().expect("coordinator runs")
}

/// [`run_case`] that must succeed: panics with the coordinator's stderr otherwise.
pub fn run_ok(case_path: &Path, out: &Path, set: &[&str]) -> std::process::Output {
    let o = run_case(case_path, out, set);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The roles of the participants a run started, in order (`summary.json`'s `participants`).
pub fn roles(summary: &serde_json::Value) -> Vec<&str> {
    summary["participants"]
        .as_array()
        .expect("summary.json lists the participants")
        .iter()
        .map(|p| p["role"].as_str().unwrap())
        .collect()
}

/// Sends a signal to a process.
pub fn signal(pid: u32, sig: i32) {
    // SAFETY: kill(2) with a pid we started and a valid signal number has no memory effects.
    let rc = unsafe { libc::kill(pid as i32, sig) };
    assert_eq!(rc, 0, "kill({pid}, {sig}) failed");
}
