//! Checkpoints, the coordinator's side (docs/protocol.md, "Checkpoints"): what it keeps of its
//! own state, taking a checkpoint between two windows, and finding and checking the one a
//! resumed run starts from.
//!
//! A checkpoint after n windows is taken once window n − 1's outputs are written: each
//! participant writes its file into the partial folder ([`protocol::checkpoint`]), then the
//! coordinator writes its own (the case, its ledger, the coupling model's memory and the output
//! cursors) and seals the folder. The participants' states are at t_n, the outputs hold rows up
//! to t_n: a resumed run starts window n from there, as the uninterrupted run did.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use protocol::Role;
use protocol::checkpoint::{self, Expect, FileHeader};
use protocol::control::{CheckpointRequest, Down, Up};
use serde::{Deserialize, Serialize};

use super::Ledger;
use super::peers::{Fleet, Stop};
use crate::coupling::CouplingState;
use crate::output::resume::OutputCursor;
use crate::output::summary::{EventRecord, Momentum, StatSummary, Timings};

/// What the coordinator writes into `coordinator.ckpt`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CoordinatorState {
    /// The case file the run was started from.
    pub case_path: String,
    /// The merged case text the run used (overrides applied): a resumed run runs exactly it.
    pub merged_toml: String,
    /// The `--set` overrides as given.
    pub overrides: Vec<String>,
    /// What the member generators made (`merged_toml` holds their members as `[[member]]`).
    pub generated: Vec<crate::case_file::GeneratorRecord>,
    /// Windows done.
    pub step: u64,
    /// The probe columns, fluid's first.
    pub probe_names: Vec<String>,
    /// The coordinator's bookkeeping.
    pub ledger: LedgerState,
    /// The coupling model's memory.
    pub coupling: CouplingState,
    /// The structure's topology epoch last seen.
    pub epoch: u64,
    /// Most sample points in one window so far.
    pub max_subs: u64,
    /// How far the outputs were written.
    pub outputs: OutputCursor,
    /// Wall time of the run up to the checkpoint (earlier parts of a resumed run included), s.
    pub wall_s: f64,
}

/// The part of [`Ledger`] a resumed run goes on from.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LedgerState {
    /// Timing split, s.
    pub timings: Timings,
    /// Counts.
    pub counts: BTreeMap<String, u64>,
    /// Statistics of the reports.
    pub stats: BTreeMap<String, StatSummary>,
    /// Events.
    pub events: Vec<EventRecord>,
    /// Momentum bookkeeping.
    pub momentum: Momentum,
    /// Warnings.
    pub warnings: Vec<String>,
}

impl LedgerState {
    /// The bookkeeping of `ledger`.
    pub(crate) fn of(ledger: &Ledger) -> LedgerState {
        LedgerState {
            timings: ledger.timings.clone(),
            counts: ledger.counts.clone(),
            stats: ledger.stats.clone(),
            events: ledger.events.clone(),
            momentum: ledger.momentum.clone(),
            warnings: ledger.warnings.clone(),
        }
    }

    /// Puts it back into `ledger`, at `step` windows done.
    pub(crate) fn restore(&self, ledger: &mut Ledger, step: u64) {
        ledger.steps = step;
        ledger.timings = self.timings.clone();
        ledger.counts = self.counts.clone();
        ledger.stats = self.stats.clone();
        ledger.events = self.events.clone();
        ledger.momentum = self.momentum.clone();
        ledger.warnings = self.warnings.clone();
    }
}

/// The writer recorded in the coordinator's checkpoint files.
fn writer() -> String {
    format!("coordinator {}", env!("CARGO_PKG_VERSION"))
}

/// Takes the checkpoint after `state.step` windows: the participants' files, then the
/// coordinator's, then the seal and the pruning to the newest `keep`. Returns the bytes written.
pub(super) fn take(
    fleet: &mut Fleet,
    out_dir: &Path,
    state: &CoordinatorState,
    keep: u64,
    timeout: Duration,
) -> Result<u64, Stop> {
    let step = state.step;
    let io = |e: String| Stop::coordinator(format!("checkpoint after {step} windows: {e}"));
    let partial = checkpoint::partial_folder(out_dir, step);
    if partial.exists() {
        std::fs::remove_dir_all(&partial)
            .map_err(|e| io(format!("{}: cannot remove: {e}", partial.display())))?;
    }
    std::fs::create_dir_all(&partial)
        .map_err(|e| io(format!("{}: cannot create: {e}", partial.display())))?;
    let roles: Vec<Role> = fleet.peers_mut().iter().map(|p| p.role).collect();
    for &role in &roles {
        fleet.send(
            role,
            &Down::Checkpoint(CheckpointRequest {
                step,
                folder: partial.display().to_string(),
            }),
        )?;
    }
    let mut bytes = 0;
    for &role in &roles {
        let done = fleet.wait("its checkpoint", &[role], timeout, |f| {
            Ok(f.take(role, |m| match m {
                Up::Checkpointed(c) if c.step == step => Some(c.clone()),
                _ => None,
            }))
        })?;
        bytes += done.bytes;
    }
    let payload = protocol::codec::to_bytes(state).map_err(io)?;
    let header = FileHeader {
        what: "coordinator".into(),
        writer: writer(),
        step,
        case_digest: checkpoint::case_digest(&state.merged_toml),
    };
    bytes += checkpoint::write_file(
        &checkpoint::file_in(&partial, "coordinator"),
        &header,
        &payload,
    )
    .map_err(io)?;
    checkpoint::seal(out_dir, step).map_err(io)?;
    checkpoint::prune(out_dir, keep as usize).map_err(io)?;
    Ok(bytes)
}

/// The checkpoint a resumed run starts from, every file of it checked.
pub struct Resume {
    /// Its folder.
    pub folder: PathBuf,
    /// The coordinator's state in it.
    pub state: CoordinatorState,
}

/// Finds the newest complete checkpoint of the run in `out_dir` (with `from_previous`, the one
/// before it) and checks every file of it (frame, checksums, window, case) before anything
/// starts; errors name the file.
pub fn find(out_dir: &Path, from_previous: bool) -> Result<Resume, String> {
    let all = checkpoint::complete(out_dir)?;
    let back = usize::from(from_previous);
    let Some((step, folder)) = all.len().checked_sub(1 + back).map(|k| all[k].clone()) else {
        return Err(if all.is_empty() {
            format!(
                "{}: no complete checkpoint (checkpoints/step_*); start runs with \
                 --checkpoint-every-s T (or output.checkpoint_every_s) to be able to resume them",
                out_dir.display()
            )
        } else {
            format!(
                "{}: --from-previous wants two complete checkpoints, there is one ({})",
                out_dir.display(),
                folder_label(&all[0].1)
            )
        });
    };
    let file = checkpoint::file_in(&folder, "coordinator");
    let (_, payload) = checkpoint::read_file(
        &file,
        Expect {
            what: "coordinator",
            step: Some(step),
            case_digest: None,
        },
    )?;
    let state: CoordinatorState = protocol::codec::from_bytes(&payload)
        .map_err(|e| format!("{}: corrupt state: {e}", file.display()))?;
    if state.step != step {
        return Err(format!(
            "{}: holds the state after {} windows in the folder of {step}",
            file.display(),
            state.step
        ));
    }
    let digest = checkpoint::case_digest(&state.merged_toml);
    let case = protocol::case::Case::parse(&state.merged_toml)
        .map_err(|e| format!("{}: its case does not parse: {e}", file.display()))?;
    let mut roles = Vec::new();
    if case.has_fluid() {
        roles.push(Role::Fluid);
    }
    if case.has_structure() {
        roles.push(Role::Structure);
    }
    for role in roles {
        checkpoint::read_file(
            &checkpoint::file_in(&folder, role.name()),
            Expect {
                what: role.name(),
                step: Some(step),
                case_digest: Some(digest),
            },
        )?;
    }
    Ok(Resume { folder, state })
}

fn folder_label(folder: &Path) -> String {
    folder
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::case_fixture::{fluid, run_and_tank};

    fn state(case: &str, step: u64) -> CoordinatorState {
        CoordinatorState {
            case_path: "case.toml".into(),
            merged_toml: case.into(),
            overrides: Vec::new(),
            generated: Vec::new(),
            step,
            probe_names: vec!["front_x_m".into()],
            ledger: LedgerState::default(),
            coupling: CouplingState::default(),
            epoch: 0,
            max_subs: 0,
            outputs: OutputCursor {
                forces_bytes: 0,
                probes_bytes: 0,
                coupling_bytes: 0,
                fluid_vtk: Vec::new(),
                structure_vtk: Vec::new(),
            },
            wall_s: 1.0,
        }
    }

    /// Writes a sealed checkpoint after `step` windows whose fluid file claims `fluid_case`.
    fn write(out: &Path, case: &str, fluid_case: &str, step: u64) {
        let partial = checkpoint::partial_folder(out, step);
        std::fs::create_dir_all(&partial).unwrap();
        let header = |what: &str, text: &str| FileHeader {
            what: what.into(),
            writer: "test".into(),
            step,
            case_digest: checkpoint::case_digest(text),
        };
        let payload = protocol::codec::to_bytes(&state(case, step)).unwrap();
        checkpoint::write_file(
            &checkpoint::file_in(&partial, "coordinator"),
            &header("coordinator", case),
            &payload,
        )
        .unwrap();
        checkpoint::write_file(
            &checkpoint::file_in(&partial, "fluid"),
            &header("fluid", fluid_case),
            b"state",
        )
        .unwrap();
        checkpoint::seal(out, step).unwrap();
    }

    /// The newest checkpoint is found and checked; one whose fluid file belongs to another case
    /// is refused naming that file, and --from-previous takes the one before; a folder without
    /// checkpoints says how to get them.
    #[test]
    fn the_checkpoint_to_resume_from_is_checked_file_by_file() {
        let out = std::env::temp_dir().join(format!("cosim-find-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).unwrap();
        let e = find(&out, false).err().unwrap();
        assert!(
            e.contains("no complete checkpoint") && e.contains("--checkpoint-every-s"),
            "{e}"
        );
        let case = run_and_tank("[1, 1, 1]") + &fluid(Some("[0.5, 1, 0.2]"));
        let other = case.replace("end_time_s = 0.1", "end_time_s = 0.2");
        write(&out, &case, &case, 20);
        let e = find(&out, true).err().unwrap();
        assert!(e.contains("wants two complete checkpoints"), "{e}");
        write(&out, &case, &other, 40);
        let e = find(&out, false).err().unwrap();
        let fluid_file = checkpoint::file_in(&out.join("checkpoints/step_000000040"), "fluid");
        assert!(
            e.contains(&fluid_file.display().to_string()) && e.contains("another case"),
            "{e}"
        );
        let found = find(&out, true).unwrap();
        assert_eq!(found.state.step, 20);
        assert_eq!(found.state.merged_toml, case);
        let _ = std::fs::remove_dir_all(&out);
    }
}
