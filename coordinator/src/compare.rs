//! `coordinator compare`: time series from the outputs of runs on one plot, with the numbers a
//! comparison needs (peak, time of peak, RMS difference), e.g. the paper's Fig. 4: the
//! unresolved force of `forces.csv` against the resolved force of `probes.csv`.
//!
//! A series is `label=FILE:COLUMN` (probes.csv and other one-row-per-time files) or
//! `label=FILE:COLUMN:MEMBER` (forces.csv, one row per time and member). Series may be smoothed
//! with the same centred moving average (ISPH pressure forces are noisy particle by particle;
//! fluid-isph.md §6.3 recommends filtering compared estimators identically). The first series
//! is the reference of the differences.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::output::plots::{Series, line_plot};

/// A parsed `label=FILE:COLUMN[:MEMBER]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesSpec {
    /// Legend label.
    pub label: String,
    /// The CSV file.
    pub file: PathBuf,
    /// The column.
    pub column: String,
    /// The member, for files with a `member` column.
    pub member: Option<String>,
}

impl SeriesSpec {
    /// Parses `label=FILE:COLUMN[:MEMBER]`.
    pub fn parse(text: &str) -> Result<SeriesSpec, String> {
        let (label, rest) = text
            .split_once('=')
            .ok_or_else(|| format!("`{text}`: expected label=FILE:COLUMN[:MEMBER]"))?;
        let mut parts = rest.split(':');
        let (Some(file), Some(column)) = (parts.next(), parts.next()) else {
            return Err(format!("`{text}`: expected label=FILE:COLUMN[:MEMBER]"));
        };
        let member = parts.next().map(str::to_string);
        if parts.next().is_some() || label.is_empty() || column.is_empty() {
            return Err(format!("`{text}`: expected label=FILE:COLUMN[:MEMBER]"));
        }
        Ok(SeriesSpec {
            label: label.to_string(),
            file: PathBuf::from(file),
            column: column.to_string(),
            member,
        })
    }

    /// Reads the (time, value) pairs.
    pub fn read(&self) -> Result<Vec<(f64, f64)>, String> {
        let text = std::fs::read_to_string(&self.file)
            .map_err(|e| format!("{}: {e}", self.file.display()))?;
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        let find = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or_else(|| format!("{}: no column `{name}`", self.file.display()))
        };
        let (t, v) = (find("time_s")?, find(&self.column)?);
        let m = match &self.member {
            Some(_) => Some(find("member")?),
            None => None,
        };
        let mut out = Vec::new();
        for line in lines {
            let cells: Vec<&str> = line.split(',').collect();
            if let (Some(m), Some(want)) = (m, &self.member)
                && cells.get(m) != Some(&want.as_str())
            {
                continue;
            }
            let num = |i: usize| cells.get(i).and_then(|c| c.parse::<f64>().ok());
            if let (Some(tt), Some(vv)) = (num(t), num(v)) {
                out.push((tt, vv));
            }
        }
        if out.is_empty() {
            return Err(format!("{}: no rows for {:?}", self.file.display(), self));
        }
        Ok(out)
    }
}

/// Centred moving average over a window of `width_s` (no change for width 0).
pub fn smooth(series: &[(f64, f64)], width_s: f64) -> Vec<(f64, f64)> {
    if width_s <= 0.0 {
        return series.to_vec();
    }
    let half = 0.5 * width_s;
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0);
    let mut out = Vec::with_capacity(series.len());
    for &(t, _) in series {
        while hi < series.len() && series[hi].0 <= t + half {
            sum += series[hi].1;
            hi += 1;
        }
        while series[lo].0 < t - half {
            sum -= series[lo].1;
            lo += 1;
        }
        out.push((t, sum / (hi - lo) as f64));
    }
    out
}

/// The numbers of one series, and its difference to the first series.
#[derive(Debug, Clone, Serialize)]
pub struct Metrics {
    /// Label.
    pub label: String,
    /// Largest value.
    pub peak: f64,
    /// Time of the largest value, s.
    pub time_of_peak_s: f64,
    /// (peak − reference peak) / reference peak.
    pub peak_difference: f64,
    /// Time of peak minus the reference's, s.
    pub peak_time_difference_s: f64,
    /// RMS of (series − reference) at the reference's times where both exist.
    pub rms_difference: f64,
    /// `rms_difference` over the reference's peak.
    pub rms_difference_over_reference_peak: f64,
}

fn peak(series: &[(f64, f64)]) -> (f64, f64) {
    series
        .iter()
        .fold((f64::NEG_INFINITY, f64::NAN), |a, &(t, v)| {
            if v > a.0 { (v, t) } else { a }
        })
}

fn interpolate(series: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = series.partition_point(|p| p.0 < t);
    if k < series.len() && series[k].0 == t {
        return Some(series[k].1);
    }
    let (a, b) = (series.get(k.checked_sub(1)?)?, series.get(k)?);
    Some(a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0))
}

/// Metrics of every series against the first.
pub fn metrics(labels: &[String], series: &[Vec<(f64, f64)>]) -> Vec<Metrics> {
    let (ref_peak, ref_time) = peak(&series[0]);
    labels
        .iter()
        .zip(series)
        .map(|(label, s)| {
            let (p, t) = peak(s);
            let diffs: Vec<f64> = series[0]
                .iter()
                .filter_map(|&(tr, vr)| interpolate(s, tr).map(|v| v - vr))
                .collect();
            let rms = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len().max(1) as f64).sqrt();
            Metrics {
                label: label.clone(),
                peak: p,
                time_of_peak_s: t,
                peak_difference: (p - ref_peak) / ref_peak,
                peak_time_difference_s: t - ref_time,
                rms_difference: rms,
                rms_difference_over_reference_peak: rms / ref_peak,
            }
        })
        .collect()
}

/// `coordinator compare`: writes the plot and prints the metrics as JSON; returns the exit code.
pub fn compare(specs: &[String], out: &Path, title: &str, y_label: &str, smooth_s: f64) -> u8 {
    let parsed: Result<Vec<SeriesSpec>, String> =
        specs.iter().map(|s| SeriesSpec::parse(s)).collect();
    let data = parsed.and_then(|specs| {
        let series: Result<Vec<Vec<(f64, f64)>>, String> = specs
            .iter()
            .map(|s| s.read().map(|d| smooth(&d, smooth_s)))
            .collect();
        series.map(|s| (specs, s))
    });
    let (specs, series) = match data {
        Ok(v) if !v.0.is_empty() => v,
        Ok(_) => {
            eprintln!("error: give at least one --series");
            return crate::EXIT_INVALID;
        }
        Err(e) => {
            eprintln!("error: {e}");
            return crate::EXIT_INVALID;
        }
    };
    let labels: Vec<String> = specs.iter().map(|s| s.label.clone()).collect();
    let lines: Vec<Series<'_>> = labels
        .iter()
        .zip(&series)
        .map(|(l, s)| Series {
            label: l.clone(),
            points: s,
            markers: false,
        })
        .collect();
    if let Err(e) = line_plot(out, title, "time (s)", y_label, &lines) {
        eprintln!("error: {e}");
        return crate::EXIT_FAILED;
    }
    let m = metrics(&labels, &series);
    match serde_json::to_string_pretty(&m) {
        Ok(text) => println!("{text}"),
        Err(e) => eprintln!("error: {e}"),
    }
    crate::EXIT_OK
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_specs_parse() {
        let s = SeriesSpec::parse("unresolved=out/u/forces.csv:fx_n:prism").unwrap();
        assert_eq!(s.member.as_deref(), Some("prism"));
        assert!(SeriesSpec::parse("out.csv:fx").is_err());
        assert!(SeriesSpec::parse("a=b").is_err());
    }

    /// A moving average keeps a linear series and averages a zig-zag to its mean.
    #[test]
    fn moving_average() {
        let lin: Vec<(f64, f64)> = (0..20).map(|k| (k as f64, 2.0 * k as f64)).collect();
        let s = smooth(&lin, 2.0);
        assert!((s[10].1 - 20.0).abs() < 1e-12);
        let zig: Vec<(f64, f64)> = (0..20)
            .map(|k| (k as f64, if k % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        let z = smooth(&zig, 3.0);
        assert!(z[10].1.abs() <= 1.0 / 3.0 + 1e-12);
    }

    #[test]
    fn metrics_against_the_first_series() {
        let a: Vec<(f64, f64)> = (0..11)
            .map(|k| (0.1 * k as f64, 5.0 - (k as f64 - 5.0).abs()))
            .collect();
        let b: Vec<(f64, f64)> = a.iter().map(|&(t, v)| (t + 0.1, 1.1 * v)).collect();
        let m = metrics(&["a".into(), "b".into()], &[a, b]);
        assert_eq!(m[0].rms_difference, 0.0);
        assert!((m[1].peak_difference - 0.1).abs() < 1e-12);
        assert!((m[1].peak_time_difference_s - 0.1).abs() < 1e-12);
    }
}
