//! `coordinator sweep`: one case run once per value of one key, then gathered into one table and
//! overlay plots (the paper's width study, section 5.2, is `--vary member.prism.drag_width_m=…`).
//!
//! Every variant is checked before the first one starts (exit 2 on any invalid one); the runs go
//! one after the other into `DIR/<index>_<value>/`; `DIR/sweep.csv` gets one row per run and
//! member; `DIR/plots/` gets, per member, the x-force of every run on one plot, the same divided
//! by the swept value (with `--per-value`: force per unit width for a width sweep), and the mean
//! sampled x-velocity.

use std::path::{Path, PathBuf};

use crate::output::csv::{Cell, CsvFile};
use crate::output::plots::{Series, line_plot};
use crate::run::{RunOptions, Status, run};
use crate::{EXIT_FAILED, EXIT_INVALID, EXIT_OK, prepare};

/// Options of `coordinator sweep`.
pub struct SweepOptions<'a> {
    /// The case file.
    pub case: &'a Path,
    /// The output folder.
    pub out: &'a Path,
    /// `key=v1,v2,…`.
    pub vary: &'a str,
    /// Overrides applied to every run.
    pub overrides: &'a [String],
    /// Divide forces by the swept value in the second plot and the table.
    pub per_value: bool,
    /// No progress output.
    pub quiet: bool,
}

/// One member's history in one run.
struct History {
    time: Vec<f64>,
    fx: Vec<f64>,
    vx: Vec<f64>,
}

/// Reads `forces.csv` of a run: per member name, its (t, fx, mean vx) history.
fn read_forces(dir: &Path, members: &[String]) -> Result<Vec<History>, String> {
    let path = dir.join("forces.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let (Some(t), Some(m), Some(fx), Some(vx)) = (
        col("time_s"),
        col("member"),
        col("fx_n"),
        col("mean_vx_m_s"),
    ) else {
        return Err(format!("{}: unexpected header", path.display()));
    };
    let mut out: Vec<History> = members
        .iter()
        .map(|_| History {
            time: Vec::new(),
            fx: Vec::new(),
            vx: Vec::new(),
        })
        .collect();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let Some(k) = members.iter().position(|n| n == cells[m]) else {
            continue;
        };
        let num = |i: usize| cells[i].parse::<f64>().unwrap_or(f64::NAN);
        out[k].time.push(num(t));
        out[k].fx.push(num(fx));
        out[k].vx.push(num(vx));
    }
    Ok(out)
}

/// Runs the sweep; returns the exit code.
pub fn sweep(o: &SweepOptions<'_>) -> u8 {
    let Some((key, list)) = o.vary.split_once('=') else {
        eprintln!("error: --vary wants key=v1,v2,…, got `{}`", o.vary);
        return EXIT_INVALID;
    };
    let values: Vec<String> = list.split(',').map(|v| v.trim().to_string()).collect();
    let numbers: Vec<f64> = values
        .iter()
        .map(|v| v.parse().unwrap_or(f64::NAN))
        .collect();
    if values.is_empty() || values.iter().any(String::is_empty) {
        eprintln!("error: --vary {key}: empty value in `{list}`");
        return EXIT_INVALID;
    }
    if o.per_value && numbers.iter().any(|v| !v.is_finite() || *v == 0.0) {
        eprintln!("error: --per-value needs non-zero numeric values for {key}");
        return EXIT_INVALID;
    }
    // check every variant before anything runs
    let mut prepared = Vec::new();
    for v in &values {
        let mut set = o.overrides.to_vec();
        set.push(format!("{key}={v}"));
        match prepare(o.case, &set) {
            Ok(p) => prepared.push(p),
            Err(errors) => {
                for e in errors {
                    eprintln!("error: (with {key}={v}) {e}");
                }
                return EXIT_INVALID;
            }
        }
    }
    if o.out.join("sweep.csv").exists() {
        eprintln!(
            "error: --out {}: already holds a sweep; choose another folder",
            o.out.display()
        );
        return EXIT_INVALID;
    }
    if let Err(e) = std::fs::create_dir_all(o.out.join("plots")) {
        eprintln!("error: creating {}: {e}", o.out.display());
        return EXIT_FAILED;
    }
    let interrupted = crate::interrupt_flag();
    let mut dirs: Vec<PathBuf> = Vec::new();
    let mut statuses = Vec::new();
    for (i, ((loaded, specs), v)) in prepared.iter().zip(&values).enumerate() {
        let safe: String = v
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let dir = o.out.join(format!("{i:02}_{safe}"));
        eprintln!(
            "[sweep {}/{}] {key} = {v} -> {}",
            i + 1,
            values.len(),
            dir.display()
        );
        let result = run(
            loaded,
            specs,
            &RunOptions {
                out_dir: dir.clone(),
                quiet: o.quiet,
                interrupted: interrupted.clone(),
                resume: None,
            },
        );
        if let Some(m) = &result.message {
            eprintln!("[sweep {}/{}] {m}", i + 1, values.len());
        }
        statuses.push((result.status, result.summary.wall_time_s));
        dirs.push(dir);
        if result.status == Status::Interrupted {
            break;
        }
    }
    let members: Vec<String> = prepared[0]
        .0
        .case
        .members
        .iter()
        .map(|m| m.name.clone())
        .collect();
    match gather(o, key, &values, &numbers, &members, &dirs, &statuses) {
        Ok(()) => {}
        Err(e) => {
            eprintln!("error: gathering the sweep: {e}");
            return EXIT_FAILED;
        }
    }
    if statuses.iter().all(|(s, _)| *s == Status::Completed) && statuses.len() == values.len() {
        eprintln!(
            "sweep done: {} runs; table {}",
            values.len(),
            o.out.join("sweep.csv").display()
        );
        EXIT_OK
    } else {
        EXIT_FAILED
    }
}

fn gather(
    o: &SweepOptions<'_>,
    key: &str,
    values: &[String],
    numbers: &[f64],
    members: &[String],
    dirs: &[PathBuf],
    statuses: &[(Status, f64)],
) -> Result<(), String> {
    let header: Vec<String> = [
        "value",
        "status",
        "wall_time_s",
        "member",
        "peak_fx_n",
        "time_of_peak_s",
        "mean_fx_n",
        "peak_fx_per_value",
        "peak_mean_vx_m_s",
        "run_dir",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let table_path = o.out.join("sweep.csv");
    let mut table = CsvFile::create(&table_path, &header).map_err(|e| e.to_string())?;
    let mut per_member: Vec<Vec<(String, History, f64)>> =
        members.iter().map(|_| Vec::new()).collect();
    for (i, dir) in dirs.iter().enumerate() {
        let (status, wall) = statuses[i];
        let status = match status {
            Status::Completed => "completed",
            Status::Failed => "failed",
            Status::Interrupted => "interrupted",
        };
        let histories = read_forces(dir, members)?;
        for (k, h) in histories.into_iter().enumerate() {
            let (peak_i, peak) =
                h.fx.iter()
                    .copied()
                    .enumerate()
                    .fold(
                        (0, f64::NEG_INFINITY),
                        |a, (j, f)| if f > a.1 { (j, f) } else { a },
                    );
            let mean = h.fx.iter().sum::<f64>() / h.fx.len().max(1) as f64;
            let vmax = h.vx.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let per = if numbers[i].is_finite() && numbers[i] != 0.0 {
                peak / numbers[i]
            } else {
                f64::NAN
            };
            let rel = dir.strip_prefix(o.out).unwrap_or(dir).display().to_string();
            table
                .row(&[
                    Cell::Text(&values[i]),
                    Cell::Text(status),
                    Cell::Num(wall),
                    Cell::Text(&members[k]),
                    Cell::Num(peak),
                    Cell::Num(h.time.get(peak_i).copied().unwrap_or(f64::NAN)),
                    Cell::Num(mean),
                    Cell::Num(per),
                    Cell::Num(vmax),
                    Cell::Text(&rel),
                ])
                .map_err(|e| e.to_string())?;
            per_member[k].push((values[i].clone(), h, numbers[i]));
        }
    }
    table.flush().map_err(|e| e.to_string())?;
    for (k, runs) in per_member.iter().enumerate() {
        let name = &members[k];
        let safe: String = name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let pts = |f: &dyn Fn(&History, usize, f64) -> f64| -> Vec<Vec<(f64, f64)>> {
            runs.iter()
                .map(|(_, h, v)| {
                    (0..h.time.len())
                        .map(|j| (h.time[j], f(h, j, *v)))
                        .collect()
                })
                .collect()
        };
        let plot = |file: &str, title: &str, y: &str, data: &[Vec<(f64, f64)>]| {
            let series: Vec<Series<'_>> = runs
                .iter()
                .zip(data)
                .map(|((v, _, _), p)| Series {
                    label: format!("{key} = {v}"),
                    points: p,
                    markers: false,
                })
                .collect();
            line_plot(
                &o.out.join("plots").join(file),
                title,
                "time (s)",
                y,
                &series,
            )
        };
        plot(
            &format!("sweep_{safe}_fx.png"),
            &format!("{name}: x-force"),
            "x-force on the member (N)",
            &pts(&|h, j, _| h.fx[j]),
        )?;
        if o.per_value {
            plot(
                &format!("sweep_{safe}_fx_per_value.png"),
                &format!("{name}: x-force / {key}"),
                &format!("x-force / {key} (N per unit of {key})"),
                &pts(&|h, j, v| h.fx[j] / v),
            )?;
        }
        plot(
            &format!("sweep_{safe}_mean_vx.png"),
            &format!("{name}: mean sampled x-velocity"),
            "mean sampled x-velocity (m/s)",
            &pts(&|h, j, _| h.vx[j]),
        )?;
    }
    Ok(())
}
