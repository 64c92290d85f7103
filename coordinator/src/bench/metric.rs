//! The error of one benchmark run, read from its outputs (`summary.json`, `probes.csv`,
//! `forces.csv`).

use std::path::Path;

use super::spec::Metric;
use crate::compare::{SeriesSpec, metrics, smooth};

fn series(
    dir: &Path,
    file: &str,
    column: &str,
    member: Option<&str>,
) -> Result<Vec<(f64, f64)>, String> {
    let s = SeriesSpec {
        label: column.to_string(),
        file: dir.join(file),
        column: column.to_string(),
        member: member.map(str::to_string),
    };
    let points = s.read()?;
    if points.is_empty() {
        return Err(format!("{}: no rows for `{column}`", s.file.display()));
    }
    Ok(points)
}

fn mean_over(points: &[(f64, f64)], from_s: f64, to_s: f64) -> Result<f64, String> {
    let inside: Vec<f64> = points
        .iter()
        .filter(|(t, _)| *t >= from_s && *t <= to_s)
        .map(|p| p.1)
        .collect();
    if inside.is_empty() {
        return Err(format!("no samples between {from_s} s and {to_s} s"));
    }
    Ok(inside.iter().sum::<f64>() / inside.len() as f64)
}

fn relative(value: f64, expected: f64) -> f64 {
    (value - expected).abs() / expected.abs()
}

/// The period of an oscillation: the mean spacing of the upward crossings of its mean, with the
/// crossing times interpolated linearly between samples; at least two full periods needed.
pub fn period(points: &[(f64, f64)]) -> Result<f64, String> {
    let mean = points.iter().map(|p| p.1).sum::<f64>() / points.len().max(1) as f64;
    let crossings: Vec<f64> = points
        .windows(2)
        .filter(|w| w[0].1 < mean && w[1].1 >= mean)
        .map(|w| w[0].0 + (mean - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
        .collect();
    if crossings.len() < 3 {
        return Err(format!(
            "{} upward crossings of the mean: need at least 3 (two periods)",
            crossings.len()
        ));
    }
    Ok((crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64)
}

/// The error of the run in `dir`; `against` is the output folder of the other case's run for
/// [`Metric::AgainstCase`].
pub fn evaluate(metric: &Metric, dir: &Path, against: Option<&Path>) -> Result<f64, String> {
    match metric {
        Metric::Reference { probe } => {
            let path = dir.join("summary.json");
            let text =
                std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let summary: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
            summary["references"]
                .as_array()
                .and_then(|refs| refs.iter().find(|r| r["probe"] == probe.as_str()))
                .and_then(|r| r["max_relative_error"].as_f64())
                .ok_or_else(|| format!("{}: no reference comparison for `{probe}`", path.display()))
        }
        Metric::ProbeMean {
            probe,
            expected,
            from_s,
            to_s,
        } => {
            let points = series(dir, "probes.csv", probe, None)?;
            let m = mean_over(&points, *from_s, to_s.unwrap_or(f64::INFINITY))?;
            Ok(relative(m, *expected))
        }
        Metric::ProbePeriod {
            probe,
            expected_s,
            from_s,
        } => {
            let points: Vec<(f64, f64)> = series(dir, "probes.csv", probe, None)?
                .into_iter()
                .filter(|p| p.0 >= *from_s)
                .collect();
            Ok(relative(period(&points)?, *expected_s))
        }
        Metric::MemberForceMean {
            member,
            column,
            expected,
            from_s,
        } => {
            let points = series(dir, "forces.csv", column, Some(member))?;
            Ok(relative(
                mean_over(&points, *from_s, f64::INFINITY)?,
                *expected,
            ))
        }
        Metric::AgainstCase {
            member,
            column,
            probe,
            smooth_s,
            ..
        } => {
            let other_dir = against.ok_or("the other case was not run")?;
            let own = smooth(&series(dir, "forces.csv", column, Some(member))?, *smooth_s);
            let other = smooth(&series(other_dir, "probes.csv", probe, None)?, *smooth_s);
            let m = metrics(&["other".into(), "own".into()], &[other, own]);
            Ok(m[1].rms_difference_over_reference_peak)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled sine of period 0.4 s: the measured period is 0.4 s to the interpolation error.
    #[test]
    fn period_of_a_sampled_sine() {
        let points: Vec<(f64, f64)> = (0..2000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                (t, 0.3 + (2.0 * std::f64::consts::PI * t / 0.4).sin())
            })
            .collect();
        let p = period(&points).unwrap();
        assert!((p - 0.4).abs() < 1e-5, "{p}");
        assert!(period(&points[..300]).is_err());
    }
}
