//! The benchmark's outputs: the raw CSV, a markdown table per sweep, a log-log plot per sweep.

use std::path::Path;

use super::Point;
use super::spec::{Outcome, Suite, Sweep};
use crate::output::csv::{Cell, CsvFile};
use crate::output::plots::{Series, line_plot};

/// Writes every point so far (rewritten after each point, so an interrupted benchmark keeps
/// what it measured).
pub fn write_csv(path: &Path, points: &[Point]) -> Result<(), String> {
    let header: Vec<String> = [
        "sweep",
        "line",
        "value",
        "wall_median_s",
        "runs",
        "error",
        "lead_s",
        "bound",
        "particles",
        "elements",
        "steps",
        "ppe_mean",
        "ppe_max",
        "peak_rss_mib",
        "status",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let e = |x: std::io::Error| format!("{}: {x}", path.display());
    let mut csv = CsvFile::create(path, &header).map_err(e)?;
    for p in points {
        // Labels and statuses are free text: keep them CSV-safe.
        let clean = |s: &str| s.replace([',', '"', '\n'], ";");
        let (line, value, status) = (clean(&p.line), clean(&p.value), clean(&p.status));
        csv.row(&[
            Cell::Text(&p.sweep),
            Cell::Text(&line),
            Cell::Text(&value),
            Cell::Num(p.wall_median_s()),
            Cell::Num(p.wall_s.len() as f64),
            Cell::Num(p.error),
            Cell::Num(p.lead_s.unwrap_or(f64::NAN)),
            Cell::Num(p.bound),
            Cell::Num(p.particles as f64),
            Cell::Num(p.elements as f64),
            Cell::Num(p.steps as f64),
            Cell::Num(p.ppe_mean),
            Cell::Num(p.ppe_max),
            Cell::Num(p.peak_rss_mib),
            Cell::Text(&status),
        ])
        .map_err(e)?;
    }
    csv.flush().map_err(e)
}

/// The machine in words: cores and CPU model.
pub fn cpu() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_default();
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(0);
    format!("{cores} cores, {model}")
}

/// The error of a point as a table shows it, with the lead of the probe over its reference
/// beside a reference error (the lead at which it was found).
pub fn error_text(p: &Point) -> String {
    match p.lead_s {
        Some(lead) => format!("{:.3e} (lead {lead:.4} s)", p.error),
        None => format!("{:.3e}", p.error),
    }
}

/// The markdown table of one sweep.
pub fn table(sweep: &Sweep, points: &[&Point], command: &str) -> String {
    let mut t = format!(
        "Measured by `{command}` on {}. Wall time: median over the runs, process start to exit. Error bound: {:.3e}.\n\n",
        cpu(),
        sweep.bound
    );
    t.push_str(&format!(
        "| line | {} | particles | elements | steps | wall s (median) | runs | error | within bound | PPE it. mean / max | peak MiB | status |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        sweep.vary
    ));
    for p in points {
        t.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.2} | {} | {} | {} | {:.1} / {:.0} | {:.0} | {} |\n",
            p.line,
            p.value,
            p.particles,
            p.elements,
            p.steps,
            p.wall_median_s(),
            p.wall_s.len(),
            error_text(p),
            if p.passes() { "yes" } else { "**no**" },
            p.ppe_mean,
            p.ppe_max,
            p.peak_rss_mib,
            p.status
        ));
    }
    t
}

/// The rows of a stability table for the points run, each with the title of its scenario.
fn stability_rows(suite: &Suite, points: &[Point]) -> Vec<(String, String)> {
    let mut rows = Vec::new();
    for p in points {
        let Some(sweep) = suite.sweeps.iter().find(|s| s.name == p.sweep) else {
            continue;
        };
        let measured = match p.outcome {
            Outcome::Completes if p.error.is_finite() => error_text(p),
            Outcome::Completes => p.status.clone(),
            _ => format!("`{}`", p.message.replace('|', "/")),
        };
        let setting = if p.line == "default" {
            format!("{} = {}", sweep.vary, p.value)
        } else {
            format!("{}, {} = {}", p.line, sweep.vary, p.value)
        };
        let row = format!(
            "| {} | {setting} | {} | {:?} | {} | {:.3e} | {:.1} | {} |\n",
            sweep.title,
            p.criterion.replace('|', "\\|"),
            p.outcome,
            measured,
            p.bound,
            p.wall_median_s(),
            if p.passes() { "yes" } else { "**no**" }
        );
        rows.push((sweep.title.clone(), row));
    }
    rows
}

const STABILITY_HEADER: &str = "| scenario | setting | criterion | outcome | measured | bound | wall s | pass |\n|---|---|---|---|---|---|---|---|\n";

/// The table of a stability suite: one row per scenario run (sweep × line × value).
pub fn stability_table(suite: &Suite, points: &[Point], command: &str) -> String {
    let mut t = format!(
        "Measured by `{command}` on {}.\n\n{STABILITY_HEADER}",
        cpu()
    );
    for (_, row) in stability_rows(suite, points) {
        t.push_str(&row);
    }
    t
}

/// A stability table where only the sweeps named in `only` were run: their rows replace the
/// rows of the same scenarios in `existing` (the body of the documented table), the other
/// scenarios keep their documented rows, in the suite's order; the first line names both
/// commands. Rows of scenarios that are no longer in the suite are dropped.
pub fn merged_stability_table(
    suite: &Suite,
    existing: &str,
    only: &[String],
    points: &[Point],
    command: &str,
) -> String {
    let old_rows: Vec<&str> = existing
        .lines()
        .filter(|l| l.starts_with("| ") && !STABILITY_HEADER.starts_with(*l))
        .collect();
    let first = existing.lines().next().unwrap_or("").trim_end();
    let first = first.strip_suffix('.').unwrap_or(first);
    let mut t = format!(
        "{first}; the rows of {} by `{command}` on {}.\n\n{STABILITY_HEADER}",
        only.iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", "),
        cpu()
    );
    let new_rows = stability_rows(suite, points);
    for sweep in &suite.sweeps {
        if only.contains(&sweep.name) {
            for (_, row) in new_rows.iter().filter(|(title, _)| *title == sweep.title) {
                t.push_str(row);
            }
        } else {
            let prefix = format!("| {} | ", sweep.title);
            for row in old_rows.iter().filter(|r| r.starts_with(&prefix)) {
                t.push_str(row);
                t.push('\n');
            }
        }
    }
    t
}

/// Error against wall time on log-log axes (log10 of both), one line per option, its points
/// joined in the order of the swept values.
pub fn plot(path: &Path, sweep: &Sweep, points: &[&Point]) -> Result<(), String> {
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for p in points {
        let (w, e) = (p.wall_median_s(), p.error);
        if !(w > 0.0 && e > 0.0) {
            continue;
        }
        let xy = (w.log10(), e.log10());
        match lines.iter_mut().find(|(l, _)| *l == p.line) {
            Some((_, v)) => v.push(xy),
            None => lines.push((p.line.clone(), vec![xy])),
        }
    }
    let series: Vec<Series<'_>> = lines
        .iter()
        .map(|(label, v)| Series {
            label: label.clone(),
            points: v,
            markers: v.len() == 1,
        })
        .collect();
    line_plot(
        path,
        &sweep.title,
        &format!("log10 wall time [s]  (one point per {})", sweep.vary),
        "log10 error",
        &series,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn suite() -> Suite {
        toml::from_str(
            r#"
title = "t"
kind = "stability"
doc = "d.md"
images = "img"
[[sweep]]
name = "a"
title = "scenario A"
case = "c.toml"
vary = "run.dt_s"
values = [1.0]
metric = { kind = "outcome" }
bound = 0.0
[[sweep]]
name = "b"
title = "scenario B"
case = "c.toml"
vary = "run.dt_s"
values = [1.0]
metric = { kind = "outcome" }
bound = 0.0
"#,
        )
        .unwrap()
    }

    fn point(sweep: &str) -> Point {
        Point {
            sweep: sweep.into(),
            line: "default".into(),
            value: "2".into(),
            wall_s: vec![1.0],
            error: 0.0,
            lead_s: None,
            bound: 0.0,
            particles: 0,
            elements: 0,
            steps: 1,
            ppe_mean: 0.0,
            ppe_max: 0.0,
            peak_rss_mib: 1.0,
            status: "ok".into(),
            outcome: Outcome::Completes,
            message: String::new(),
            outcome_accepted: true,
            criterion: "new".into(),
        }
    }

    /// A reference error is shown with its lead, any other error alone.
    #[test]
    fn the_lead_is_shown_beside_a_reference_error() {
        let mut p = point("a");
        p.error = 0.0202;
        assert_eq!(error_text(&p), "2.020e-2");
        p.lead_s = Some(0.02404);
        assert_eq!(error_text(&p), "2.020e-2 (lead 0.0240 s)");
    }

    /// Rerunning scenario B alone replaces B's row, keeps A's documented row and order, drops
    /// the row of a scenario no longer in the suite, and names both commands.
    #[test]
    fn merged_table_replaces_only_the_rows_run() {
        let existing = format!(
            "Measured by `full` on cpu.\n\n{STABILITY_HEADER}| scenario B | old B |\n| gone | x |\n| scenario A | old A |\n"
        );
        let t = merged_stability_table(&suite(), &existing, &["b".into()], &[point("b")], "part");
        let rows: Vec<&str> = t.lines().filter(|l| l.starts_with("| scenario ")).collect();
        assert_eq!(rows.len(), 3, "{t}"); // the header and two scenarios
        assert_eq!(rows[1], "| scenario A | old A |");
        assert!(
            rows[2].starts_with("| scenario B | run.dt_s = 2 | new |"),
            "{t}"
        );
        assert!(!t.contains("gone") && !t.contains("old B"), "{t}");
        assert!(
            t.starts_with("Measured by `full` on cpu; the rows of `b` by `part` on "),
            "{t}"
        );
    }
}
