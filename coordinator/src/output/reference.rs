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
    /// Reference points inside the simulated time range.
    pub points_compared: usize,
    /// Largest |probe − reference|, probe units.
    pub max_abs_error: f64,
    /// Largest |probe − reference| / |reference|.
    pub max_relative_error: f64,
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

/// Compares a probe history with reference points (no time shift).
pub fn compare(
    probe: &str,
    label: &str,
    history: &[(f64, f64)],
    reference: &[(f64, f64)],
) -> Comparison {
    let mut c = Comparison {
        probe: probe.to_string(),
        label: label.to_string(),
        points_compared: 0,
        max_abs_error: 0.0,
        max_relative_error: 0.0,
    };
    for (t, y) in reference {
        if let Some(v) = interpolate(history, *t) {
            let e = (v - y).abs();
            c.points_compared += 1;
            c.max_abs_error = c.max_abs_error.max(e);
            if *y != 0.0 {
                c.max_relative_error = c.max_relative_error.max(e / y.abs());
            }
        }
    }
    c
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
        };
        let pts = load(&dir, &r).unwrap();
        assert_eq!(pts, vec![(0.0, 0.2), (0.5, 0.4)]);
        let history = vec![(0.0, 0.2), (0.25, 0.33), (0.5, 0.44)];
        let c = compare("front", "exp", &history, &pts);
        assert_eq!(c.points_compared, 2);
        assert!((c.max_abs_error - 0.04).abs() < 1e-12);
        assert!((c.max_relative_error - 0.1).abs() < 1e-12);
        std::fs::write(dir.join("bad.csv"), "T,Z\n0,x\n").unwrap();
        let bad = Reference {
            file: "bad.csv".into(),
            ..r
        };
        assert!(load(&dir, &bad).unwrap_err().contains("line 2"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
