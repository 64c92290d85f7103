//! `summary.json`: what happened in a run, written at the end (also when the run failed).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// Wall-time split of the run, s.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Timings {
    /// Fluid solver time (advance, sampling, and probes/snapshots after the advance), as the
    /// fluid reported it.
    pub fluid: f64,
    /// Structure solver time (advance, and probes/snapshots/segments), as the structure
    /// reported it.
    pub structure: f64,
    /// The coupling model in the coordinator (sub-members, drag, buoyancy, loads).
    pub coupling: f64,
    /// Messaging and waiting beyond the solvers' critical path: each window's wall time minus
    /// coupling, output, the fluid's sampling and the slower of the two solvers' advances
    /// (which run at the same time).
    pub exchange: f64,
    /// Writing CSV, VTU and plots.
    pub output: f64,
    /// Start-up: launching the participants and the handshake.
    pub startup: f64,
    /// Writing checkpoints (participants' saves and the coordinator's file), s.
    pub checkpoint: f64,
}

/// Summary of one named statistic over the windows.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct StatSummary {
    /// Mean over the windows that reported it.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
    /// Last value.
    pub last: f64,
    /// Number of windows that reported it.
    pub windows: u64,
}

impl StatSummary {
    /// Adds one window's value.
    pub fn add(&mut self, v: f64) {
        self.windows += 1;
        self.mean += (v - self.mean) / self.windows as f64;
        self.max = if self.windows == 1 {
            v
        } else {
            self.max.max(v)
        };
        self.last = v;
    }
}

/// One event of the run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EventRecord {
    /// Kind (e.g. `fracture`).
    pub kind: String,
    /// Who reported it.
    pub source: String,
    /// Window index.
    pub step: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Member name, if any.
    pub member: String,
    /// Position, m.
    pub position_m: [f64; 3],
    /// Detail.
    pub detail: String,
}

/// Why a run failed.
#[derive(Debug, Clone, Serialize)]
pub struct FailureRecord {
    /// Who: `fluid (fluid-proc)`, `structure (…)`, `coordinator`, `user`.
    pub who: String,
    /// Window index, if the run had started stepping.
    pub step: Option<u64>,
    /// Simulated time of that window, s.
    pub time_s: Option<f64>,
    /// Why.
    pub reason: String,
}

/// A participant as it introduced itself.
#[derive(Debug, Clone, Serialize)]
pub struct ParticipantRecord {
    /// Role.
    pub role: String,
    /// Solver as named in the case.
    pub solver: String,
    /// Executable.
    pub executable: String,
    /// Name and version from the handshake.
    pub reported: String,
    /// Process id.
    pub pid: u32,
    /// Its log file (relative to the output folder).
    pub log: String,
    /// Exit status.
    pub exit: String,
}

/// Momentum bookkeeping across the seam (paper eq. (24)).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Momentum {
    /// Largest |Σ reactions sent to the fluid + Σ drag on the structure| over the windows, N.
    pub max_sent_imbalance_n: f64,
    /// Largest |Σ reactions the fluid reports applying − Σ reactions sent|, N (when reported).
    pub max_applied_imbalance_n: Option<f64>,
    /// Largest |Σ drag| of a window, N (the scale of the two above).
    pub max_drag_n: f64,
}

/// The whole summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// `completed`, `failed` or `interrupted`.
    pub status: String,
    /// Case title.
    pub title: String,
    /// Run id.
    pub run_id: String,
    /// Completed windows.
    pub steps: u64,
    /// Windows the case asked for.
    pub steps_planned: u64,
    /// Simulated time reached, s.
    pub sim_time_s: f64,
    /// Wall time of the whole run, s.
    pub wall_time_s: f64,
    /// The window count of the checkpoint this run was resumed from (`coordinator resume`;
    /// `wall_time_s` then includes the earlier parts), or null.
    pub resumed_from_step: Option<u64>,
    /// Wall-time split.
    pub timings_s: Timings,
    /// Counts (particles, elements, sub-members …).
    pub counts: BTreeMap<String, u64>,
    /// PPE iterations per step, if the fluid reports `ppe_iterations`.
    pub ppe_iterations: Option<StatSummary>,
    /// All statistics the participants reported, by `<role>.<name>`.
    pub stats: BTreeMap<String, StatSummary>,
    /// Events, in order.
    pub events: Vec<EventRecord>,
    /// Momentum bookkeeping.
    pub momentum: Momentum,
    /// The participants.
    pub participants: Vec<ParticipantRecord>,
    /// Why the run failed (absent when completed).
    pub failure: Option<FailureRecord>,
    /// The case file.
    pub case_file: String,
    /// `--set` overrides as given.
    pub overrides: Vec<String>,
    /// The exact case used (overrides applied, member generators expanded: every generated
    /// member is a `member` entry).
    pub case: serde_json::Value,
    /// What each `[[member_array]]` and `[[frame]]` made: kind, name, key and member names.
    pub generated_members: Vec<crate::case_file::GeneratorRecord>,
    /// Where C_D(α) came from.
    pub drag_coefficient: String,
    /// Probes compared with reference data (`[[output.reference]]`).
    pub references: Vec<super::reference::Comparison>,
    /// Warnings collected during the run.
    pub warnings: Vec<String>,
}

impl Summary {
    /// Writes the summary atomically (temporary file, then rename), so a reader never sees half
    /// a file.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, text + "\n")?;
        std::fs::rename(&tmp, path)
    }
}

/// Converts the merged case table to JSON for the summary.
pub fn case_to_json(table: &toml::Table) -> serde_json::Value {
    serde_json::to_value(table).unwrap_or(serde_json::Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stat_summary_tracks_mean_max_last() {
        let mut s = StatSummary::default();
        for v in [3.0, 9.0, 6.0] {
            s.add(v);
        }
        assert_eq!((s.mean, s.max, s.last, s.windows), (6.0, 9.0, 6.0, 3));
    }
}
