//! Reference data for probes (`[[output.reference]]`): read, scaled, drawn and compared.

use std::path::Path;

use protocol::case::Reference;
use serde::Serialize;

/// Reads a reference CSV: `#` comment lines, one header line, then two numeric columns per line;
/// returns (time in s, value in probe units) after scaling.
pub fn load(case_dir: &Path, r: &Reference) -> Result<Vec<(f64, f64)>, String> {
    let path = case_dir.join(&r.file);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut rows = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let _header = rows.next();
    let mut points = Vec::new();
    for (n, line) in rows {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let parse = |c: Option<&&str>| {
            c.and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
        };
        match (cells.len(), parse(cells.first()), parse(cells.get(1))) {
            (2, Some(x), Some(y)) => {
                points.push((x * r.time_scale_s, y * r.value_scale + r.value_offset));
            }
            _ => {
                return Err(format!(
                    "{} line {}: expected two numbers, got `{line}`",
                    path.display(),
                    n + 1
                ));
            }
        }
    }
    if points.is_empty() {
        return Err(format!("{}: no data rows", path.display()));
    }
    Ok(points)
}

/// How a probe compares with its reference over the times both cover.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The probe.
    pub probe: String,
    /// The reference label.
    pub label: String,
    /// Reference points inside the simulated time range and the comparison window.
    pub points_compared: usize,
    /// Largest |probe − reference|, probe units.
    pub max_abs_error: f64,
    /// Largest |probe − reference| / |reference|.
    pub max_relative_error: f64,
    /// Mean |probe − reference| / |reference|.
    pub mean_relative_error: f64,
    /// The lead of the probe chosen for the comparison (the one with the smallest largest
    /// relative error in [0, `max_lead_s`]), s.
    pub lead_s: f64,
}

/// Linear interpolation of a time series (sorted by time) at `t`; `None` outside it.
fn interpolate(series: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = series.partition_point(|p| p.0 < t);
    if k == 0 {
        return (series.first()?.0 == t).then(|| series[0].1);
    }
    let (a, b) = (series[k - 1], *series.get(k)?);
    Some(a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0))
}

/// How the comparison is made: the window of reference times and the largest lead.
#[derive(Debug, Clone, Copy)]
pub struct Window {
    /// Reference points before this time are skipped, s.
    pub from_s: f64,
    /// Reference points after this time are skipped, s.
    pub to_s: f64,
    /// Largest lead of the probe over the reference, s.
    pub max_lead_s: f64,
}

impl Window {
    /// The window of a case's `[[output.reference]]`.
    pub fn of(r: &Reference) -> Window {
        Window {
            from_s: r.compare_from_s.unwrap_or(f64::NEG_INFINITY),
            to_s: r.compare_to_s.unwrap_or(f64::INFINITY),
            max_lead_s: r.max_lead_s,
        }
    }
}

/// Leads tried between 0 and `max_lead_s` (resolution `max_lead_s / LEAD_STEPS`).
const LEAD_STEPS: usize = 200;

/// Compares a probe history with reference points: the probe at `t − lead` against the
/// reference at `t`, for the lead in [0, `max_lead_s`] that gives the smallest largest relative
/// error (for no lead allowed, the plain comparison).
pub fn compare(
    probe: &str,
    label: &str,
    history: &[(f64, f64)],
    reference: &[(f64, f64)],
    window: Window,
) -> Comparison {
    let steps = if window.max_lead_s > 0.0 {
        LEAD_STEPS
    } else {
        0
    };
    let mut best: Option<Comparison> = None;
    for k in 0..=steps {
        let lead = window.max_lead_s * k as f64 / LEAD_STEPS as f64;
        let mut c = Comparison {
            probe: probe.to_string(),
            label: label.to_string(),
            points_compared: 0,
            max_abs_error: 0.0,
            max_relative_error: 0.0,
            mean_relative_error: 0.0,
            lead_s: lead,
        };
        let mut relative_sum = 0.0;
        let mut relative_count = 0usize;
        for (t, y) in reference {
            if *t < window.from_s || *t > window.to_s {
                continue;
            }
            if let Some(v) = interpolate(history, *t - lead) {
                let e = (v - y).abs();
                c.points_compared += 1;
                c.max_abs_error = c.max_abs_error.max(e);
                if *y != 0.0 {
                    c.max_relative_error = c.max_relative_error.max(e / y.abs());
                    relative_sum += e / y.abs();
                    relative_count += 1;
                }
            }
        }
        c.mean_relative_error = relative_sum / relative_count.max(1) as f64;
        let better = best.as_ref().is_none_or(|b| {
            c.points_compared >= b.points_compared && c.max_relative_error < b.max_relative_error
        });
        if better {
            best = Some(c);
        }
    }
    best.expect("at least one lead is tried")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_reference_and_comparison() {
        let dir = std::env::temp_dir().join(format!("cosim-ref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("r.csv"), "# comment\nT,Z\n0,1\n1,2\n").unwrap();
        let r = Reference {
            probe: "front".into(),
            file: "r.csv".into(),
            label: "exp".into(),
            time_scale_s: 0.5,
            value_scale: 0.2,
            value_offset: 0.0,
            max_lead_s: 0.0,
            compare_from_s: None,
            compare_to_s: None,
        };
        let pts = load(&dir, &r).unwrap();
        assert_eq!(pts, vec![(0.0, 0.2), (0.5, 0.4)]);
        let history = vec![(0.0, 0.2), (0.25, 0.33), (0.5, 0.44)];
        let c = compare("front", "exp", &history, &pts, Window::of(&r));
        assert_eq!(c.points_compared, 2);
        assert!((c.max_abs_error - 0.04).abs() < 1e-12);
        assert!((c.max_relative_error - 0.1).abs() < 1e-12);
        assert_eq!(c.lead_s, 0.0);
        std::fs::write(dir.join("bad.csv"), "T,Z\n0,x\n").unwrap();
        let bad = Reference {
            file: "bad.csv".into(),
            ..r
        };
        assert!(load(&dir, &bad).unwrap_err().contains("line 2"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A probe that runs exactly 0.1 s ahead of its reference is matched at lead 0.1 s with
    /// zero error; the window drops points outside it.
    #[test]
    fn best_lead_and_window() {
        let reference: Vec<(f64, f64)> = (0..=10)
            .map(|i| (0.1 * i as f64, 1.0 + 0.1 * i as f64))
            .collect();
        // probe(t) = reference(t + 0.1): leads by 0.1 s.
        let history: Vec<(f64, f64)> = (0..=200)
            .map(|i| (0.005 * i as f64, 1.1 + 0.005 * i as f64))
            .collect();
        let w = Window {
            from_s: 0.2,
            to_s: 0.9,
            max_lead_s: 0.2,
        };
        let c = compare("p", "r", &history, &reference, w);
        assert!((c.lead_s - 0.1).abs() < 1e-12, "{c:?}");
        assert!(c.max_relative_error < 1e-12, "{c:?}");
        assert_eq!(c.points_compared, 8);
        let plain = compare(
            "p",
            "r",
            &history,
            &reference,
            Window {
                max_lead_s: 0.0,
                ..w
            },
        );
        assert!(plain.max_relative_error > 0.05, "{plain:?}");
    }
}
