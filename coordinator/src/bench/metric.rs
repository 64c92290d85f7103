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

/// max − min of the samples in [from_s, to_s].
fn range_over(points: &[(f64, f64)], from_s: f64, to_s: f64) -> Result<f64, String> {
    let inside = points.iter().filter(|(t, _)| *t >= from_s && *t <= to_s);
    let (lo, hi, n) = inside.fold((f64::INFINITY, f64::NEG_INFINITY, 0usize), |a, p| {
        (a.0.min(p.1), a.1.max(p.1), a.2 + 1)
    });
    if n == 0 {
        return Err(format!("no samples between {from_s} s and {to_s} s"));
    }
    Ok(hi - lo)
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

fn summary(dir: &Path) -> Result<serde_json::Value, String> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The largest relative difference |a − b| / max(|a|, |b|) of the numbers of two CSV files of
/// the same shape (0 when identical; 1 when a cell is non-numeric in one only, or the shapes
/// differ).
pub fn csv_difference(a: &Path, b: &Path) -> Result<f64, String> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
    let (ta, tb) = (read(a)?, read(b)?);
    let (la, lb): (Vec<&str>, Vec<&str>) = (ta.lines().collect(), tb.lines().collect());
    if la.len() != lb.len() {
        return Ok(1.0);
    }
    let mut worst: f64 = 0.0;
    for (x, y) in la.iter().zip(&lb) {
        let (cx, cy): (Vec<&str>, Vec<&str>) = (x.split(',').collect(), y.split(',').collect());
        if cx.len() != cy.len() {
            return Ok(1.0);
        }
        for (u, v) in cx.iter().zip(&cy) {
            match (u.parse::<f64>(), v.parse::<f64>()) {
                (Ok(p), Ok(q)) if p != q => {
                    worst = worst.max((p - q).abs() / p.abs().max(q.abs()));
                }
                (Ok(_), Ok(_)) => {}
                _ if u != v => worst = worst.max(1.0),
                _ => {}
            }
        }
    }
    Ok(worst)
}

/// The lead of the probe over its reference chosen for a [`Metric::Reference`] error (the
/// `lead_s` of the run's `summary.json`, s); `None` for the other metrics or when the summary
/// has none.
pub fn lead(metric: &Metric, dir: &Path) -> Option<f64> {
    let Metric::Reference { probe } = metric else {
        return None;
    };
    summary(dir)
        .ok()?
        .get("references")?
        .as_array()?
        .iter()
        .find(|r| r["probe"] == probe.as_str())?
        .get("lead_s")?
        .as_f64()
}

/// The error of the run in `dir`; `second` is the output folder of the other case's run for
/// [`Metric::AgainstCase`], or of the repeated run for [`Metric::RepeatIdentical`].
pub fn evaluate(metric: &Metric, dir: &Path, second: Option<&Path>) -> Result<f64, String> {
    match metric {
        Metric::Reference { probe } => {
            let summary = summary(dir)?;
            summary["references"]
                .as_array()
                .and_then(|refs| refs.iter().find(|r| r["probe"] == probe.as_str()))
                .and_then(|r| r["max_relative_error"].as_f64())
                .ok_or_else(|| format!("{}: no reference comparison for `{probe}`", dir.display()))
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
            let other_dir = second.ok_or("the other case was not run")?;
            let own = smooth(&series(dir, "forces.csv", column, Some(member))?, *smooth_s);
            let other = smooth(&series(other_dir, "probes.csv", probe, None)?, *smooth_s);
            let m = metrics(&["other".into(), "own".into()], &[other, own]);
            Ok(m[1].rms_difference_over_reference_peak)
        }
        Metric::Stat {
            name,
            field,
            expected,
        } => {
            let summary = summary(dir)?;
            let v = summary["stats"][name.as_str()][field.as_str()]
                .as_f64()
                .ok_or_else(|| format!("{}: no statistic `{name}.{field}`", dir.display()))?;
            Ok(match expected {
                Some(e) => relative(v, *e),
                None => v.abs(),
            })
        }
        Metric::MaxAbsForce { member, column } => {
            Ok(series(dir, "forces.csv", column, Some(member))?
                .iter()
                .fold(0.0, |m: f64, p| m.max(p.1.abs())))
        }
        Metric::ProbeRangeRatio {
            probe,
            early_s,
            late_s,
        } => {
            let points = series(dir, "probes.csv", probe, None)?;
            let early = range_over(&points, early_s[0], early_s[1])?;
            let late = range_over(&points, late_s[0], late_s[1])?;
            if early <= 0.0 {
                return Err(format!("`{probe}` does not move in the early window"));
            }
            Ok(late / early)
        }
        Metric::ProbeRange { probe } => {
            range_over(&series(dir, "probes.csv", probe, None)?, 0.0, f64::INFINITY)
        }
        Metric::RepeatIdentical => {
            let other = second.ok_or("the repeated run is missing")?;
            let mut worst: f64 = 0.0;
            for f in ["forces.csv", "probes.csv", "coupling.csv"] {
                if dir.join(f).exists() || other.join(f).exists() {
                    worst = worst.max(csv_difference(&dir.join(f), &other.join(f))?);
                }
            }
            Ok(worst)
        }
        Metric::Outcome => Ok(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lead of a reference error is read from `summary.json` for the probe named, and only
    /// for the reference metric.
    #[test]
    fn lead_of_a_reference_error() {
        let dir = std::env::temp_dir().join(format!("cosim-lead-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("summary.json"),
            r#"{"references": [{"probe": "h", "max_relative_error": 0.1, "lead_s": 0.0},
                {"probe": "front_x_m", "max_relative_error": 0.02, "lead_s": 0.0238}]}"#,
        )
        .unwrap();
        let reference = |probe: &str| Metric::Reference {
            probe: probe.into(),
        };
        assert_eq!(lead(&reference("front_x_m"), &dir), Some(0.0238));
        assert_eq!(evaluate(&reference("front_x_m"), &dir, None), Ok(0.02));
        assert_eq!(lead(&reference("absent"), &dir), None);
        assert_eq!(lead(&Metric::Outcome, &dir), None);
        let _ = std::fs::remove_dir_all(&dir);
    }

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

    /// A decaying oscillation 0.01 e^{-t} sin(2πt): the windows [0, 1] s and [3, 4] s hold the
    /// same phases, so their ranges differ by exactly e^{-3} = 0.0498; an empty window is an error.
    #[test]
    fn range_of_a_decaying_oscillation() {
        let points: Vec<(f64, f64)> = (0..4001)
            .map(|i| {
                let t = i as f64 * 1e-3;
                (
                    t,
                    0.2 + 0.01 * (-t).exp() * (2.0 * std::f64::consts::PI * t).sin(),
                )
            })
            .collect();
        let early = range_over(&points, 0.0, 1.0).unwrap();
        let late = range_over(&points, 3.0, 4.0).unwrap();
        assert!(early > 0.01 && early < 0.02, "{early}");
        let ratio = late / early;
        assert!((ratio - (-3.0f64).exp()).abs() < 1e-3, "{ratio}");
        assert!(range_over(&points, 5.0, 6.0).is_err());
    }
}
