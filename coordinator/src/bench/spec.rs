//! The benchmark suite file (`cases/bench/*.toml`): sweeps of one case key, each drawn as one
//! plot of error against wall time with one line per solver option.
//!
//! Every error is measured against a reference that is not our code: an experiment attached to
//! the case (`[[output.reference]]`), a closed-form value written in the suite file with its
//! derivation, or (for the unresolved-vs-resolved comparison of the paper) a second simulation
//! of the same scene by another method.

use std::path::{Path, PathBuf};

use serde::Deserialize;

/// A suite file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// Title of the tables.
    pub title: String,
    /// The markdown file whose `<!-- bench:<name>:begin/end -->` sections receive the tables,
    /// relative to the suite file.
    pub doc: String,
    /// The folder for the plots, relative to the suite file.
    pub images: String,
    /// `error_vs_time` (default): a table and a log-log plot per sweep; `stability`: one table
    /// of every scenario (criterion, measured, pass) in the doc's section `bench:<title>`.
    #[serde(default)]
    pub kind: SuiteKind,
    /// The sweeps, in order.
    #[serde(rename = "sweep")]
    pub sweeps: Vec<Sweep>,
}

/// What a suite reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SuiteKind {
    /// Error against wall time.
    #[default]
    ErrorVsTime,
    /// Scenarios with pass criteria.
    Stability,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Exit 0: the run completed.
    Completes,
    /// Exit 2: the input was refused before anything started.
    Refused,
    /// Another non-zero exit: the run stopped with an error.
    Stops,
}

impl Outcome {
    /// The outcome of an exit code.
    pub fn of_exit(code: i32) -> Outcome {
        match code {
            0 => Outcome::Completes,
            2 => Outcome::Refused,
            _ => Outcome::Stops,
        }
    }
}

fn completes() -> Vec<Outcome> {
    vec![Outcome::Completes]
}

/// One sweep: one case run for every value of one key and every line.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Short name: the plot `images/<name>.png` and the markdown section `bench:<name>`.
    pub name: String,
    /// Plot and table title.
    pub title: String,
    /// The case file, relative to the suite file.
    pub case: String,
    /// The swept key (dotted path, as for `--set`).
    pub vary: String,
    /// Its values in the full mode.
    pub values: Vec<toml::Value>,
    /// Its values in the quick mode (CI); empty: the sweep is left out of the quick mode.
    #[serde(default)]
    pub quick_values: Vec<toml::Value>,
    /// Overrides of every run of the sweep.
    #[serde(default)]
    pub set: Vec<String>,
    /// Overrides added in the quick mode only (e.g. a shorter run).
    #[serde(default)]
    pub quick_set: Vec<String>,
    /// What the error is.
    pub metric: Metric,
    /// What the error is in the quick mode, where the run is shorter (default: `metric`).
    #[serde(default)]
    pub quick_metric: Option<Metric>,
    /// The largest acceptable error (checked in the quick mode, shown in the tables).
    pub bound: f64,
    /// The lines (solver options); none: one line "default".
    #[serde(default, rename = "line")]
    pub lines: Vec<Line>,
    /// The pass criterion in words (for the stability table).
    #[serde(default)]
    pub criterion: String,
    /// The outcomes that pass (default: the run completes with the error within the bound).
    #[serde(default = "completes")]
    pub accept: Vec<Outcome>,
    /// For a refused or stopped run: text its error line must contain to pass (it must name the
    /// cause).
    #[serde(default)]
    pub message: Option<String>,
    /// Environment of the runs, `NAME=VALUE` (e.g. the test-only fault switch `COSIM_FAULT`).
    #[serde(default)]
    pub env: Vec<String>,
}

/// One line of a sweep's plot: a set of overrides.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Line {
    /// Legend label.
    pub label: String,
    /// Overrides.
    #[serde(default)]
    pub set: Vec<String>,
    /// Whether the quick mode runs this line too (default: only the first line runs there).
    #[serde(default)]
    pub quick: bool,
}

/// The error of one run.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Metric {
    /// The largest relative error of a probe against its `[[output.reference]]` data, as the
    /// run's `summary.json` reports it (with the case's lead and window).
    Reference {
        /// The probe.
        probe: String,
    },
    /// |mean of a probe over [from_s, to_s] − expected| / |expected|.
    ProbeMean {
        /// The probe (a `probes.csv` column).
        probe: String,
        /// The closed-form value.
        expected: f64,
        /// Start of the averaging window, s.
        from_s: f64,
        /// End of the averaging window, s (default: the end of the run).
        #[serde(default)]
        to_s: Option<f64>,
    },
    /// |period of a probe's oscillation − expected| / expected, the period from the mean
    /// spacing of the upward crossings of its mean over [from_s, end].
    ProbePeriod {
        /// The probe.
        probe: String,
        /// The closed-form period, s.
        expected_s: f64,
        /// Start of the window, s.
        from_s: f64,
    },
    /// |mean of a member's `forces.csv` column over [from_s, end] − expected| / |expected|.
    MemberForceMean {
        /// The member.
        member: String,
        /// The column (e.g. `fx_n`).
        column: String,
        /// The closed-form value, N.
        expected: f64,
        /// Start of the averaging window, s.
        from_s: f64,
    },
    /// RMS difference between a member's force history and a probe of another case run with
    /// the same overrides (both smoothed alike), over the other run's peak: the paper's 5.1
    /// comparison of unresolved and resolved force.
    AgainstCase {
        /// The member of this run (`forces.csv`).
        member: String,
        /// Its column.
        column: String,
        /// The other case, relative to the suite file.
        case: String,
        /// The probe of the other run (`probes.csv`).
        probe: String,
        /// Centred moving-average window applied to both, s.
        smooth_s: f64,
    },
    /// A statistic of the run's `summary.json` (`stats.<name>.<field>`, field `mean`, `max` or
    /// `last`): |value − expected| / |expected|, or |value| when nothing is expected.
    Stat {
        /// The statistic, e.g. `fluid.volume_m3`.
        name: String,
        /// `mean`, `max` or `last`.
        field: String,
        /// The reference value.
        #[serde(default)]
        expected: Option<f64>,
    },
    /// The largest |value| of a member's `forces.csv` column (0 expected: a dry member).
    MaxAbsForce {
        /// The member.
        member: String,
        /// The column.
        column: String,
    },
    /// (max − min of a probe over the `late` window) / (max − min over the `early` window):
    /// at most 1 when an oscillation does not grow (a floating piece's heave).
    ProbeRangeRatio {
        /// The probe.
        probe: String,
        /// The first window [from, to], s.
        early_s: [f64; 2],
        /// The second window [from, to], s.
        late_s: [f64; 2],
    },
    /// max − min of a probe over the whole run (a drift, in the probe's unit).
    ProbeRange {
        /// The probe.
        probe: String,
    },
    /// The case run twice: the largest relative difference of any number in `forces.csv`,
    /// `probes.csv` and `coupling.csv` between the two runs (0: bit-identical).
    RepeatIdentical,
    /// No error measured: only the outcome counts.
    Outcome,
}

impl Suite {
    /// Reads and checks a suite file; an error names the file and the problem.
    pub fn load(path: &Path) -> Result<Suite, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let suite: Suite = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        for (i, s) in suite.sweeps.iter().enumerate() {
            let key = format!("{}: sweep[{i}] `{}`", path.display(), s.name);
            if s.values.is_empty() {
                return Err(format!("{key}: `values` is empty"));
            }
            if !(s.bound.is_finite() && s.bound >= 0.0) {
                return Err(format!("{key}: `bound` must be >= 0, got {}", s.bound));
            }
            if s.accept.is_empty() {
                return Err(format!("{key}: `accept` is empty"));
            }
            if let Some(bad) = s.env.iter().find(|e| !e.contains('=')) {
                return Err(format!("{key}: `env` entry `{bad}` is not NAME=VALUE"));
            }
            if s.name.is_empty()
                || !s
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_')
            {
                return Err(format!("{key}: `name` must be letters, digits and `_`"));
            }
            if suite.sweeps[..i].iter().any(|o| o.name == s.name) {
                return Err(format!("{key}: the name is used twice"));
            }
        }
        Ok(suite)
    }
}

impl Sweep {
    /// The lines, with the implicit "default" line when none is given.
    pub fn lines(&self) -> Vec<Line> {
        if self.lines.is_empty() {
            vec![Line {
                label: "default".into(),
                set: Vec::new(),
                quick: true,
            }]
        } else {
            self.lines.clone()
        }
    }
}

/// A TOML value as `--set` text (strings without quotes are not valid TOML values, so they keep
/// theirs).
pub fn value_text(v: &toml::Value) -> String {
    v.to_string()
}

/// A path of the suite file's folder.
pub fn relative(suite_file: &Path, p: &str) -> PathBuf {
    suite_file.parent().unwrap_or(Path::new(".")).join(p)
}
