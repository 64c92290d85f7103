//! `coordinator bench SUITE.toml`: run time against error. Every point of every sweep is run as
//! its own `coordinator run` process (so its peak memory is its own), several times; the wall
//! time is the median, the error comes from the outputs against a reference that is not our
//! code (see [`spec::Metric`]). Writes `DIR/bench.csv` (raw), `DIR/<sweep>.png` (log-log error
//! against wall time, one line per option) and, with `--docs`, the tables into the suite's
//! markdown file and the plots into its image folder.
//!
//! The quick mode (CI) runs only each sweep's `quick_values` and quick lines once, and fails
//! (exit 1) when an error exceeds its bound.

pub mod markdown;
pub mod metric;
pub mod report;
pub mod spec;

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::{EXIT_FAILED, EXIT_INVALID, EXIT_OK, prepare};
use spec::{Metric, Suite, Sweep, relative, value_text};

/// Options of `coordinator bench`.
pub struct BenchOptions<'a> {
    /// The suite file.
    pub suite: &'a Path,
    /// The output folder.
    pub out: &'a Path,
    /// Quick mode: quick values and lines, one run each, bounds enforced.
    pub quick: bool,
    /// Runs per point (the median wall time is reported).
    pub repeats: usize,
    /// Write the tables and plots into the suite's doc file and image folder.
    pub docs: bool,
    /// Run only the sweeps with these names (all when empty).
    pub only: &'a [String],
    /// Run only the first this many values of each sweep (values go from cheap to costly).
    pub max_values: Option<usize>,
}

/// One measured point.
#[derive(Debug, Clone)]
pub struct Point {
    /// The sweep's name.
    pub sweep: String,
    /// The line's label.
    pub line: String,
    /// The swept value (as `--set` text).
    pub value: String,
    /// Wall time of every run (process start to exit), s.
    pub wall_s: Vec<f64>,
    /// The error (NaN when the run failed).
    pub error: f64,
    /// The sweep's bound.
    pub bound: f64,
    /// Fluid particles (0 without fluid).
    pub particles: u64,
    /// Beam elements at the end (0 without structure).
    pub elements: u64,
    /// Steps run.
    pub steps: u64,
    /// Mean and largest PPE iterations (0 without fluid).
    pub ppe_mean: f64,
    /// Largest PPE iterations.
    pub ppe_max: f64,
    /// Largest resident memory of any process of the run, MiB.
    pub peak_rss_mib: f64,
    /// `ok`, or why the point has no error.
    pub status: String,
}

impl Point {
    /// The median wall time, s.
    pub fn wall_median_s(&self) -> f64 {
        let mut w = self.wall_s.clone();
        w.sort_by(f64::total_cmp);
        match w.len() {
            0 => f64::NAN,
            n if n % 2 == 1 => w[n / 2],
            n => 0.5 * (w[n / 2 - 1] + w[n / 2]),
        }
    }

    /// Whether the error is within the bound.
    pub fn passes(&self) -> bool {
        self.error <= self.bound
    }
}

/// What one `coordinator run` process gave.
struct RunResult {
    wall_s: f64,
    peak_rss_mib: f64,
    exit: i32,
}

/// Runs `coordinator run` in a child process and waits for it with `wait4`, which also returns
/// the largest resident set of the child and of every process it waited for (the participants).
fn run_case(case: &Path, out: &Path, overrides: &[String]) -> Result<RunResult, String> {
    let exe = std::env::current_exe().map_err(|e| format!("finding the coordinator: {e}"))?;
    let mut cmd = std::process::Command::new(exe);
    cmd.arg("run")
        .arg(case)
        .arg("--out")
        .arg(out)
        .arg("--overwrite")
        .arg("--quiet")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    for o in overrides {
        cmd.arg("--set").arg(o);
    }
    let started = Instant::now();
    let child = cmd
        .spawn()
        .map_err(|e| format!("starting coordinator run: {e}"))?;
    let pid = child.id() as libc::pid_t;
    let mut stderr = child.stderr;
    // Read stderr while the child runs so that a full pipe never blocks it.
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(s) = stderr.as_mut() {
            let _ = std::io::Read::read_to_string(s, &mut text);
        }
        text
    });
    let mut status: libc::c_int = 0;
    // SAFETY: an all-zero rusage is a valid value of this plain C struct.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `pid` is our own child, not yet waited for (the `Child` handle is never waited).
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall_s = started.elapsed().as_secs_f64();
    let text = reader.join().unwrap_or_default();
    if r != pid {
        return Err(format!(
            "waiting for coordinator run: {}",
            std::io::Error::last_os_error()
        ));
    }
    let exit = if libc::WIFEXITED(status) {
        libc::WEXITSTATUS(status)
    } else {
        -1
    };
    if exit != 0 {
        let last = text
            .lines()
            .rev()
            .find(|l| l.contains("error"))
            .unwrap_or("");
        eprintln!("  run in {} exited with {exit}: {last}", out.display());
    }
    Ok(RunResult {
        wall_s,
        // ru_maxrss is in KiB on Linux.
        peak_rss_mib: usage.ru_maxrss as f64 / 1024.0,
        exit,
    })
}

/// The counts of a run's `summary.json`.
fn read_counts(dir: &Path, p: &mut Point) {
    let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else {
        return;
    };
    let Ok(s) = serde_json::from_str::<serde_json::Value>(&text) else {
        return;
    };
    p.particles = s["counts"]["particles"].as_u64().unwrap_or(0);
    p.elements = s["counts"]["elements"].as_u64().unwrap_or(0);
    p.steps = s["steps"].as_u64().unwrap_or(0);
    p.ppe_mean = s["ppe_iterations"]["mean"].as_f64().unwrap_or(0.0);
    p.ppe_max = s["ppe_iterations"]["max"].as_f64().unwrap_or(0.0);
}

/// One planned point: the sweep, line and value with its overrides.
struct Planned<'a> {
    sweep: &'a Sweep,
    line: String,
    value: String,
    overrides: Vec<String>,
    dir: PathBuf,
}

fn plan<'a>(suite: &'a Suite, o: &BenchOptions<'_>) -> Vec<Planned<'a>> {
    let mut out = Vec::new();
    for sweep in &suite.sweeps {
        if !o.only.is_empty() && !o.only.contains(&sweep.name) {
            continue;
        }
        let values = if o.quick {
            &sweep.quick_values
        } else {
            &sweep.values
        };
        let values = &values[..values.len().min(o.max_values.unwrap_or(usize::MAX))];
        for (li, line) in sweep.lines().iter().enumerate() {
            if o.quick && !(li == 0 || line.quick) {
                continue;
            }
            for (vi, v) in values.iter().enumerate() {
                let value = value_text(v);
                let mut overrides = sweep.set.clone();
                if o.quick {
                    overrides.extend(sweep.quick_set.iter().cloned());
                }
                overrides.extend(line.set.iter().cloned());
                overrides.push(format!("{}={value}", sweep.vary));
                out.push(Planned {
                    sweep,
                    line: line.label.clone(),
                    value,
                    overrides,
                    dir: o.out.join(&sweep.name).join(format!("l{li}_v{vi}")),
                });
            }
        }
    }
    out
}

/// Runs one planned point.
fn measure(suite_file: &Path, p: &Planned<'_>, repeats: usize) -> Point {
    let case = relative(suite_file, &p.sweep.case);
    let mut point = Point {
        sweep: p.sweep.name.clone(),
        line: p.line.clone(),
        value: p.value.clone(),
        wall_s: Vec::new(),
        error: f64::NAN,
        bound: p.sweep.bound,
        particles: 0,
        elements: 0,
        steps: 0,
        ppe_mean: 0.0,
        ppe_max: 0.0,
        peak_rss_mib: 0.0,
        status: "ok".into(),
    };
    let run_dir = p.dir.join("run");
    for _ in 0..repeats.max(1) {
        match run_case(&case, &run_dir, &p.overrides) {
            Ok(r) if r.exit == 0 => {
                point.wall_s.push(r.wall_s);
                point.peak_rss_mib = point.peak_rss_mib.max(r.peak_rss_mib);
            }
            Ok(r) => {
                point.status = format!("run failed (exit {})", r.exit);
                break;
            }
            Err(e) => {
                point.status = e;
                break;
            }
        }
    }
    read_counts(&run_dir, &mut point);
    if point.status != "ok" {
        return point;
    }
    let against = match &p.sweep.metric {
        Metric::AgainstCase { case, .. } => {
            let dir = p.dir.join("against");
            match run_case(&relative(suite_file, case), &dir, &p.overrides) {
                Ok(r) if r.exit == 0 => Some(dir),
                Ok(r) => {
                    point.status = format!("the other case failed (exit {})", r.exit);
                    return point;
                }
                Err(e) => {
                    point.status = e;
                    return point;
                }
            }
        }
        _ => None,
    };
    match metric::evaluate(&p.sweep.metric, &run_dir, against.as_deref()) {
        Ok(e) => point.error = e,
        Err(e) => point.status = format!("no error: {e}"),
    }
    point
}

/// Runs the benchmark; returns the exit code.
pub fn bench(o: &BenchOptions<'_>) -> u8 {
    let suite = match Suite::load(o.suite) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_INVALID;
        }
    };
    if let Some(unknown) = o
        .only
        .iter()
        .find(|n| !suite.sweeps.iter().any(|s| &s.name == *n))
    {
        eprintln!("error: {}: no sweep named `{unknown}`", o.suite.display());
        return EXIT_INVALID;
    }
    let planned = plan(&suite, o);
    // Every variant is checked before the first run starts.
    let mut invalid = false;
    for p in &planned {
        let case = relative(o.suite, &p.sweep.case);
        if let Err(errors) = prepare(&case, &p.overrides) {
            invalid = true;
            for e in errors {
                eprintln!(
                    "error: sweep `{}`, {} = {}: {e}",
                    p.sweep.name, p.sweep.vary, p.value
                );
            }
        }
        if let Metric::AgainstCase { case, .. } = &p.sweep.metric
            && let Err(errors) = prepare(&relative(o.suite, case), &p.overrides)
        {
            invalid = true;
            for e in errors {
                eprintln!("error: sweep `{}` (other case): {e}", p.sweep.name);
            }
        }
    }
    if invalid {
        return EXIT_INVALID;
    }
    if let Err(e) = std::fs::create_dir_all(o.out) {
        eprintln!("error: creating {}: {e}", o.out.display());
        return EXIT_INVALID;
    }
    let repeats = if o.quick { 1 } else { o.repeats.max(1) };
    let mut points = Vec::new();
    for (i, p) in planned.iter().enumerate() {
        eprintln!(
            "[{}/{}] {}: {} {} = {} ({} run{})",
            i + 1,
            planned.len(),
            p.sweep.name,
            p.line,
            p.sweep.vary,
            p.value,
            repeats,
            if repeats == 1 { "" } else { "s" }
        );
        let point = measure(o.suite, p, repeats);
        eprintln!(
            "  error {:.4e} (bound {:.3e}), wall {:.2} s, peak {:.0} MiB, {}",
            point.error,
            point.bound,
            point.wall_median_s(),
            point.peak_rss_mib,
            point.status
        );
        points.push(point);
        if let Err(e) = report::write_csv(&o.out.join("bench.csv"), &points) {
            eprintln!("error: {e}");
            return EXIT_FAILED;
        }
    }
    let command = format!(
        "coordinator bench {}{} --repeats {repeats}{}{}",
        o.suite.display(),
        if o.quick { " --quick" } else { "" },
        o.max_values
            .map(|k| format!(" --max-values {k}"))
            .unwrap_or_default(),
        o.only
            .iter()
            .map(|n| format!(" --only {n}"))
            .collect::<String>()
    );
    for sweep in suite.sweeps.iter() {
        let mine: Vec<&Point> = points.iter().filter(|p| p.sweep == sweep.name).collect();
        if mine.is_empty() {
            continue;
        }
        let table = report::table(sweep, &mine, &command);
        println!("## {}\n\n{table}", sweep.title);
        let png = o.out.join(format!("{}.png", sweep.name));
        if let Err(e) = report::plot(&png, sweep, &mine) {
            eprintln!("warning: {e}");
        }
        if o.docs {
            let doc = relative(o.suite, &suite.doc);
            if let Err(e) = markdown::replace_section(
                &doc,
                &format!("bench:{}", sweep.name),
                &sweep.title,
                &table,
            ) {
                eprintln!("error: {e}");
                return EXIT_FAILED;
            }
            let images = relative(o.suite, &suite.images);
            let copied = std::fs::create_dir_all(&images)
                .and_then(|()| std::fs::copy(&png, images.join(format!("{}.png", sweep.name))));
            if let Err(e) = copied {
                eprintln!(
                    "error: copying {} to {}: {e}",
                    png.display(),
                    images.display()
                );
                return EXIT_FAILED;
            }
        }
    }
    let failed: Vec<&Point> = points.iter().filter(|p| !p.passes()).collect();
    for p in &failed {
        eprintln!(
            "{}: {} {} = {}: error {:.4e} exceeds the bound {:.3e} ({})",
            if o.quick { "error" } else { "note" },
            p.sweep,
            p.line,
            p.value,
            p.error,
            p.bound,
            p.status
        );
    }
    if o.quick && !failed.is_empty() {
        EXIT_FAILED
    } else {
        EXIT_OK
    }
}
