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
pub mod process;
pub mod report;
pub mod spec;

use std::path::{Path, PathBuf};

use crate::{EXIT_FAILED, EXIT_INVALID, EXIT_OK, prepare};
use process::run_case;
use spec::{Metric, Outcome, Suite, SuiteKind, Sweep, relative, value_text};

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
    /// The lead of the probe over its reference at which a reference error was found, s
    /// (`None` for the other metrics).
    pub lead_s: Option<f64>,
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
    /// How the run ended.
    pub outcome: Outcome,
    /// The run's last error line (empty when it completed).
    pub message: String,
    /// Whether the outcome is one the sweep accepts (and a refusal or stop names the cause).
    pub outcome_accepted: bool,
    /// The sweep's pass criterion in words.
    pub criterion: String,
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

    /// Whether the point passes: an accepted outcome, and for a completed run the error within
    /// the bound.
    pub fn passes(&self) -> bool {
        self.outcome_accepted && (self.outcome != Outcome::Completes || self.error <= self.bound)
    }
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
    /// The sweep's metric for this mode.
    metric: &'a Metric,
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
                let metric = match (&sweep.quick_metric, o.quick) {
                    (Some(m), true) => m,
                    _ => &sweep.metric,
                };
                out.push(Planned {
                    sweep,
                    metric,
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

/// Runs of the benchmark so far: (case, overrides, environment) → the output folder and the
/// point measured there. Two sweeps of a suite that run the same case with the same settings
/// (two criteria on one long run) share the run.
type RunCache = Vec<(String, PathBuf, Point)>;

/// Runs one planned point (or reuses the run of an earlier point with the same settings).
fn measure(suite_file: &Path, p: &Planned<'_>, repeats: usize, cache: &mut RunCache) -> Point {
    let case = relative(suite_file, &p.sweep.case);
    let mut point = Point {
        sweep: p.sweep.name.clone(),
        line: p.line.clone(),
        value: p.value.clone(),
        wall_s: Vec::new(),
        error: f64::NAN,
        lead_s: None,
        bound: p.sweep.bound,
        particles: 0,
        elements: 0,
        steps: 0,
        ppe_mean: 0.0,
        ppe_max: 0.0,
        peak_rss_mib: 0.0,
        status: "ok".into(),
        outcome: Outcome::Completes,
        message: String::new(),
        outcome_accepted: false,
        criterion: p.sweep.criterion.clone(),
    };
    let key = format!("{}|{:?}|{:?}", case.display(), p.overrides, p.sweep.env);
    let cached = cache.iter().find(|(k, ..)| *k == key);
    let run_dir = match cached {
        Some((_, dir, done)) => {
            point.wall_s = done.wall_s.clone();
            point.peak_rss_mib = done.peak_rss_mib;
            point.outcome = done.outcome;
            point.message = done.message.clone();
            point.status = done.status.clone();
            dir.clone()
        }
        None => p.dir.join("run"),
    };
    for _ in 0..if cached.is_some() { 0 } else { repeats.max(1) } {
        match run_case(&case, &run_dir, &p.overrides, &p.sweep.env) {
            Ok(r) => {
                point.outcome = Outcome::of_exit(r.exit);
                point.message = r.message;
                if r.exit != 0 {
                    point.status = format!("exit {}", r.exit);
                    break;
                }
                point.wall_s.push(r.wall_s);
                point.peak_rss_mib = point.peak_rss_mib.max(r.peak_rss_mib);
            }
            Err(e) => {
                point.status = e;
                point.outcome = Outcome::Stops;
                break;
            }
        }
    }
    read_counts(&run_dir, &mut point);
    if cached.is_none() {
        cache.push((key, run_dir.clone(), point.clone()));
    }
    let names_cause = p
        .sweep
        .message
        .as_ref()
        .is_none_or(|m| point.message.contains(m.as_str()));
    point.outcome_accepted = p.sweep.accept.contains(&point.outcome)
        && (point.outcome == Outcome::Completes || names_cause);
    if point.outcome != Outcome::Completes {
        return point;
    }
    let second = match p.metric {
        Metric::AgainstCase { case, .. } => {
            Some((relative(suite_file, case), p.dir.join("against")))
        }
        Metric::RepeatIdentical => Some((case.clone(), p.dir.join("repeat"))),
        _ => None,
    };
    if let Some((case, dir)) = &second {
        match run_case(case, dir, &p.overrides, &p.sweep.env) {
            Ok(r) if r.exit == 0 => {}
            Ok(r) => {
                point.status = format!("the second run failed (exit {}): {}", r.exit, r.message);
                return point;
            }
            Err(e) => {
                point.status = e;
                return point;
            }
        }
    }
    match metric::evaluate(p.metric, &run_dir, second.as_ref().map(|s| s.1.as_path())) {
        Ok(e) => {
            point.error = e;
            point.lead_s = metric::lead(p.metric, &run_dir);
        }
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
    // With --only, the documented rows of the scenarios run are replaced and the others kept;
    // --max-values would leave a scenario's other rows out.
    if suite.kind == SuiteKind::Stability && o.docs && o.max_values.is_some() {
        eprintln!(
            "error: {}: --docs rewrites the stability rows of every scenario run: run it without --max-values",
            o.suite.display()
        );
        return EXIT_INVALID;
    }
    let planned = plan(&suite, o);
    // Every variant is checked before the first run starts.
    let mut invalid = false;
    for p in planned
        .iter()
        .filter(|p| !p.sweep.accept.contains(&Outcome::Refused))
    {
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
        if let Metric::AgainstCase { case, .. } = p.metric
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
    let mut cache = RunCache::new();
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
        let point = measure(o.suite, p, repeats, &mut cache);
        eprintln!(
            "  error {} (bound {:.3e}), wall {:.2} s, peak {:.0} MiB, {}",
            report::error_text(&point),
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
    let written = match suite.kind {
        SuiteKind::ErrorVsTime => write_sweeps(&suite, o, &points, &command),
        SuiteKind::Stability => write_stability(&suite, o, &points, &command),
    };
    if let Err(e) = written {
        eprintln!("error: {e}");
        return EXIT_FAILED;
    }
    let failed: Vec<&Point> = points.iter().filter(|p| !p.passes()).collect();
    for p in &failed {
        eprintln!(
            "{}: {} {} = {}: does not pass: {:?}, error {} (bound {:.3e}), {} {}",
            if o.quick { "error" } else { "note" },
            p.sweep,
            p.line,
            p.value,
            p.outcome,
            report::error_text(p),
            p.bound,
            p.status,
            p.message
        );
    }
    if o.quick && !failed.is_empty() {
        EXIT_FAILED
    } else {
        EXIT_OK
    }
}

/// Error-against-time suites: a table and a plot per sweep.
fn write_sweeps(
    suite: &Suite,
    o: &BenchOptions<'_>,
    points: &[Point],
    command: &str,
) -> Result<(), String> {
    for sweep in &suite.sweeps {
        let mine: Vec<&Point> = points.iter().filter(|p| p.sweep == sweep.name).collect();
        if mine.is_empty() {
            continue;
        }
        let table = report::table(sweep, &mine, command);
        println!("## {}\n\n{table}", sweep.title);
        let png = o.out.join(format!("{}.png", sweep.name));
        if let Err(e) = report::plot(&png, sweep, &mine) {
            eprintln!("warning: {e}");
        }
        if o.docs {
            let doc = relative(o.suite, &suite.doc);
            markdown::replace_section(
                &doc,
                &format!("bench:{}", sweep.name),
                &sweep.title,
                &table,
            )?;
            let images = relative(o.suite, &suite.images);
            std::fs::create_dir_all(&images)
                .and_then(|()| std::fs::copy(&png, images.join(format!("{}.png", sweep.name))))
                .map_err(|e| format!("copying {} to {}: {e}", png.display(), images.display()))?;
        }
    }
    Ok(())
}

/// Stability suites: one table of every scenario.
fn write_stability(
    suite: &Suite,
    o: &BenchOptions<'_>,
    points: &[Point],
    command: &str,
) -> Result<(), String> {
    let table = report::stability_table(suite, points, command);
    println!("## {}\n\n{table}", suite.title);
    if o.docs {
        let doc = relative(o.suite, &suite.doc);
        // With --only, the scenarios run replace their rows and the others keep theirs.
        let body = match markdown::read_section(&doc, "bench:stability") {
            Some(existing) if !o.only.is_empty() => {
                report::merged_stability_table(suite, &existing, o.only, points, command)
            }
            _ => table,
        };
        markdown::replace_section(&doc, "bench:stability", &suite.title, &body)?;
    }
    Ok(())
}
