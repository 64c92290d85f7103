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
            "| {} | {} | {} | {} | {} | {:.2} | {} | {:.3e} | {} | {:.1} / {:.0} | {:.0} | {} |\n",
            p.line,
            p.value,
            p.particles,
            p.elements,
            p.steps,
            p.wall_median_s(),
            p.wall_s.len(),
            p.error,
            if p.passes() { "yes" } else { "**no**" },
            p.ppe_mean,
            p.ppe_max,
            p.peak_rss_mib,
            p.status
        ));
    }
    t
}

/// The table of a stability suite: one row per scenario run (sweep × line × value).
pub fn stability_table(suite: &Suite, points: &[Point], command: &str) -> String {
    let mut t = format!("Measured by `{command}` on {}.\n\n", cpu());
    t.push_str("| scenario | setting | criterion | outcome | measured | bound | wall s | pass |\n|---|---|---|---|---|---|---|---|\n");
    for p in points {
        let Some(sweep) = suite.sweeps.iter().find(|s| s.name == p.sweep) else {
            continue;
        };
        let measured = match p.outcome {
            Outcome::Completes if p.error.is_finite() => format!("{:.3e}", p.error),
            Outcome::Completes => p.status.clone(),
            _ => format!("`{}`", p.message.replace('|', "/")),
        };
        let setting = if p.line == "default" {
            format!("{} = {}", sweep.vary, p.value)
        } else {
            format!("{}, {} = {}", p.line, sweep.vary, p.value)
        };
        t.push_str(&format!(
            "| {} | {setting} | {} | {:?} | {} | {:.3e} | {:.1} | {} |\n",
            sweep.title,
            p.criterion.replace('|', "\\|"),
            p.outcome,
            measured,
            p.bound,
            p.wall_median_s(),
            if p.passes() { "yes" } else { "**no**" }
        ));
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
