//! One coupled run: start the participants, shake hands, step the serial staggered scheme of
//! `architecture.md`, write the outputs, shut down, leave nothing behind.
//!
//! ```text
//! window n: t_n -> t_n+1
//!  1 S -> C  element segments at t_n
//!  2 C       sub-members and upstream points           (coupling::CouplingModel::plan)
//!  3 C -> F  sample points
//!  4 F -> C  velocity and λ_min at each point (state t_n)
//!  5 C       drag + buoyancy per sub-member            (coupling::CouplingModel::evaluate)
//!  6 C -> S  point loads          C -> F  point reactions
//!  7 S and F advance t_n -> t_n+1 at the same time
//!  8 S, F -> C done(n), probes, snapshots -> C writes outputs, starts n+1 or shuts down
//! ```

mod checkpoint;
mod deadline;
mod images;
mod peers;
mod window;

pub use checkpoint::{CoordinatorState, Resume, find as find_checkpoint};

use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use protocol::Role;
use protocol::control::{Down, ResumeFrom, SHUTDOWN_COMPLETED, Up, Welcome};
use protocol::link::{
    CoordinatorFluidLink, CoordinatorStructureLink, coordinator_doorbell, coordinator_node,
};
use protocol::naming::{RunId, leftover_files, remove_run_files, sweep_stale_runs};

use crate::case_file::LoadedCase;
use crate::launch::{ParticipantSpec, spawn};
use crate::output::summary::{
    FailureRecord, Momentum, ParticipantRecord, StatSummary, Summary, Timings, case_to_json,
};
use peers::{Fleet, FluidPeer, Peer, Stop, StructurePeer, describe_exit};

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Reached the end time.
    Completed,
    /// A participant or the coordinator failed.
    Failed,
    /// Ctrl-C or SIGTERM.
    Interrupted,
}

impl Status {
    fn name(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Failed => "failed",
            Status::Interrupted => "interrupted",
        }
    }
}

/// The result of a run, for `main`.
pub struct RunResult {
    /// How it ended.
    pub status: Status,
    /// The one-line failure message, if any.
    pub message: Option<String>,
    /// The summary written.
    pub summary: Summary,
}

/// Options of `coordinator run`.
pub struct RunOptions {
    /// The output folder (validated and empty or new).
    pub out_dir: PathBuf,
    /// No progress output.
    pub quiet: bool,
    /// Set by the Ctrl-C handler.
    pub interrupted: Arc<AtomicBool>,
    /// The checkpoint to go on from (`coordinator resume`), or `None` for a new run.
    pub resume: Option<Resume>,
}

/// Mutable bookkeeping of a run.
pub(crate) struct Ledger {
    pub steps: u64,
    pub timings: Timings,
    pub counts: BTreeMap<String, u64>,
    pub stats: BTreeMap<String, StatSummary>,
    pub events: Vec<crate::output::summary::EventRecord>,
    pub momentum: Momentum,
    pub warnings: Vec<String>,
    pub failure: Option<FailureRecord>,
    pub references: Vec<crate::output::reference::Comparison>,
}

/// Runs a validated case with its resolved participants.
pub fn run(loaded: &LoadedCase, specs: &[ParticipantSpec], options: &RunOptions) -> RunResult {
    let started = Instant::now();
    let run_id = RunId::generate();
    let _ = sweep_stale_runs();
    let mut ledger = Ledger {
        steps: 0,
        timings: Timings::default(),
        counts: BTreeMap::new(),
        stats: BTreeMap::new(),
        events: Vec::new(),
        momentum: Momentum::default(),
        warnings: Vec::new(),
        failure: None,
        references: Vec::new(),
    };
    let resumed_from = options.resume.as_ref().map(|r| r.state.step);
    let wall_before = options.resume.as_ref().map_or(0.0, |r| r.state.wall_s);
    if let Some(r) = &options.resume {
        r.state.ledger.restore(&mut ledger, r.state.step);
    }
    let mut participants: Vec<ParticipantRecord> = Vec::new();
    let mut drag_source = String::new();
    let outcome = execute(
        loaded,
        specs,
        options,
        &run_id,
        &mut ledger,
        &mut participants,
        &mut drag_source,
    );
    // Every iceoryx2 object of the run is dropped by now: sweep what iceoryx2 keeps per prefix.
    let stuck = remove_run_files(&run_id);
    if !stuck.is_empty() || !leftover_files(&run_id).is_empty() {
        ledger.warnings.push(format!(
            "{} shared-memory files of the run could not be removed",
            stuck.len()
        ));
    }
    let dt = loaded.case.run.dt_s;
    let (status, message) = match outcome {
        Ok(()) => (Status::Completed, None),
        Err(stop) => {
            let step = ledger.steps;
            let time = step as f64 * dt;
            let status = if stop.interrupted {
                Status::Interrupted
            } else {
                Status::Failed
            };
            let line = format!(
                "{} {} at step {step} (t = {time:.5} s); outputs so far are in {}",
                stop.who,
                stop.reason,
                options.out_dir.display()
            );
            ledger.failure = Some(FailureRecord {
                who: stop.who,
                step: Some(step),
                time_s: Some(time),
                reason: stop.reason,
            });
            (status, Some(line))
        }
    };
    let summary = Summary {
        status: status.name().into(),
        title: loaded.case.title.clone(),
        run_id: run_id.to_string(),
        steps: ledger.steps,
        steps_planned: loaded.case.n_steps(),
        sim_time_s: ledger.steps as f64 * dt,
        wall_time_s: wall_before + started.elapsed().as_secs_f64(),
        resumed_from_step: resumed_from,
        timings_s: ledger.timings.clone(),
        counts: ledger.counts.clone(),
        ppe_iterations: ledger.stats.get("fluid.ppe_iterations").cloned(),
        stats: ledger.stats.clone(),
        events: ledger.events.clone(),
        momentum: ledger.momentum.clone(),
        participants,
        failure: ledger.failure.clone(),
        case_file: loaded.path.display().to_string(),
        overrides: loaded.overrides.clone(),
        case: case_to_json(&loaded.merged),
        generated_members: loaded.generated.records.clone(),
        drag_coefficient: drag_source,
        references: ledger.references.clone(),
        warnings: ledger.warnings.clone(),
    };
    let mut message = message;
    if let Err(e) = summary.write(&options.out_dir.join("summary.json")) {
        message = Some(format!(
            "{}; and summary.json could not be written: {e}",
            message.unwrap_or_default()
        ));
    }
    RunResult {
        status,
        message,
        summary,
    }
}

fn execute(
    loaded: &LoadedCase,
    specs: &[ParticipantSpec],
    options: &RunOptions,
    run_id: &RunId,
    ledger: &mut Ledger,
    participants: &mut Vec<ParticipantRecord>,
    drag_source: &mut String,
) -> Result<(), Stop> {
    let t0 = Instant::now();
    let logs = options.out_dir.join("logs");
    std::fs::create_dir_all(&logs)
        .map_err(|e| Stop::coordinator(format!("creating {}: {e}", logs.display())))?;
    let node = coordinator_node(run_id).map_err(|e| Stop::coordinator(e.to_string()))?;
    let doorbell =
        coordinator_doorbell(&node, run_id).map_err(|e| Stop::coordinator(e.to_string()))?;
    let capacity = 1024;
    let mut fleet = Fleet {
        fluid: None,
        structure: None,
        doorbell,
        interrupted: options.interrupted.clone(),
        pace: deadline::Pace::new(deadline::HangRule::of(&loaded.case.run)),
    };
    // Services first, then the processes that open them.
    let append = options.resume.is_some();
    for spec in specs {
        let log = logs.join(format!("{}.log", spec.role));
        match spec.role {
            Role::Fluid => {
                let link = CoordinatorFluidLink::create(&node, run_id, capacity)
                    .map_err(|e| Stop::coordinator(e.to_string()))?;
                let peer = start_peer(spec, run_id, &loaded.dir, log, append)?;
                fleet.fluid = Some(FluidPeer { peer, link });
            }
            Role::Structure => {
                let link = CoordinatorStructureLink::create(&node, run_id, capacity)
                    .map_err(|e| Stop::coordinator(e.to_string()))?;
                let peer = start_peer(spec, run_id, &loaded.dir, log, append)?;
                fleet.structure = Some(StructurePeer { peer, link });
            }
        }
    }
    let result = handshake(loaded, options, run_id, &mut fleet, ledger).and_then(|started| {
        ledger.timings.startup += t0.elapsed().as_secs_f64();
        window::step_all(
            loaded,
            options,
            run_id,
            &mut fleet,
            ledger,
            started,
            drag_source,
        )
    });
    let reason = match &result {
        Ok(()) => SHUTDOWN_COMPLETED.to_string(),
        Err(stop) => format!("{} {}", stop.who, stop.reason),
    };
    let grace = if result.is_ok() {
        Duration::from_secs(30)
    } else {
        Duration::from_secs(2)
    };
    fleet.shut_down(&reason, grace);
    // Free what a killed participant left in shared memory.
    let _ = node.try_cleanup_dead_nodes();
    for peer in fleet.peers_mut() {
        let exit = peer.exit.map(|s| describe_exit(&s)).unwrap_or_default();
        if result.is_ok() && !peer.exit.is_some_and(|s| s.success()) {
            ledger
                .warnings
                .push(format!("{} {exit} after the shutdown", peer.label()));
        }
        participants.push(ParticipantRecord {
            role: peer.role.to_string(),
            solver: peer.spec.solver.clone(),
            executable: peer.spec.executable.display().to_string(),
            reported: peer.reported.clone(),
            pid: peer.child.id(),
            log: relative(&peer.log, &options.out_dir),
            exit,
        });
    }
    drop(fleet);
    drop(node);
    result
}

fn start_peer(
    spec: &ParticipantSpec,
    run_id: &RunId,
    case_dir: &Path,
    log: PathBuf,
    append: bool,
) -> Result<Peer, Stop> {
    let child = spawn(spec, run_id.as_str(), case_dir, &log, append).map_err(|e| Stop {
        who: format!("{} participant {}", spec.role, spec.solver),
        reason: e,
        interrupted: false,
    })?;
    Ok(Peer {
        role: spec.role,
        spec: spec.clone(),
        child,
        log,
        queue: VecDeque::new(),
        exit: None,
        reported: String::new(),
        heard: None,
        beats: false,
    })
}

fn relative(path: &Path, base: &Path) -> String {
    path.strip_prefix(base)
        .unwrap_or(path)
        .display()
        .to_string()
}

/// Hello → Welcome → Ready with every participant; returns the probe columns (fluid's first,
/// then the structure's) with their initial values, and the snapshot interval.
fn handshake(
    loaded: &LoadedCase,
    options: &RunOptions,
    run_id: &RunId,
    fleet: &mut Fleet,
    ledger: &mut Ledger,
) -> Result<window::Started, Stop> {
    let case = &loaded.case;
    let timeout = Duration::from_secs_f64(case.run.handshake_timeout_s);
    let roles: Vec<Role> = fleet.peers_mut().iter().map(|p| p.role).collect();
    let mut minors = Vec::new();
    for role in &roles {
        let hello = fleet.wait("its hello", &[*role], timeout, |f| {
            Ok(f.take(*role, |m| match m {
                Up::Hello(h) => Some(h.clone()),
                _ => None,
            }))
        })?;
        let peer = fleet
            .peers_mut()
            .into_iter()
            .find(|p| p.role == *role)
            .expect("peer of a listed role");
        if hello.role != *role {
            return Err(Stop {
                who: peer.label(),
                reason: format!("introduced itself as a {} solver", hello.role),
                interrupted: false,
            });
        }
        peer.reported = format!("{} {}", hello.solver, hello.version);
        minors.push((*role, hello.protocol_minor));
    }
    let n_steps = case.n_steps();
    let snapshot_every = case
        .output
        .snapshot_every(case.run.end_time_s, case.run.dt_s);
    let coupled = case.has_fluid() && case.has_structure();
    let checkpoints = case.output.checkpoint_every(case.run.dt_s) > 0;
    let minor_of = |role: Role| minors.iter().find(|m| m.0 == role).map_or(0, |m| m.1);
    for role in &roles {
        let minor = minor_of(*role);
        if (checkpoints || options.resume.is_some()) && minor < 3 {
            return Err(Stop {
                who: fleet.label(*role),
                reason: format!(
                    "speaks protocol minor {minor}, which has no checkpoints (3 or later is \
                     needed to {})",
                    if options.resume.is_some() {
                        "resume a run"
                    } else {
                        "checkpoint"
                    }
                ),
                interrupted: false,
            });
        }
        if let Some(r) = &options.resume {
            fleet.send(
                *role,
                &Down::Resume(ResumeFrom {
                    step: r.state.step,
                    folder: r.folder.display().to_string(),
                }),
            )?;
        }
        let welcome = Down::Welcome(Welcome {
            run_id: run_id.to_string(),
            case_toml: loaded.merged_toml.clone(),
            case_dir: loaded.dir.display().to_string(),
            dt_s: case.run.dt_s,
            n_steps,
            snapshot_every,
            idle_timeout_s: 2.0 * case.run.step_timeout_s + case.run.handshake_timeout_s,
            coupled,
        });
        fleet.send(*role, &welcome)?;
    }
    let mut names = Vec::new();
    let mut initial = Vec::new();
    let mut reaction_spreading = None;
    for &(role, minor) in &minors {
        if role == Role::Fluid && minor >= 1 {
            // Protocol minor 1: the fluid declares its reaction kernel before it is ready.
            let spreading = fleet.wait("its reaction kernel", &[role], timeout, |f| {
                Ok(f.take(role, |m| match m {
                    Up::ReactionSpreading(r) => Some(r.clone()),
                    _ => None,
                }))
            })?;
            reaction_spreading = Some(spreading);
        }
    }
    for role in &roles {
        if minor_of(*role) >= 3 {
            // Protocol minor 3: whether it can checkpoint, right before its ready message.
            let can = fleet.wait("its checkpoint support", &[*role], timeout, |f| {
                Ok(f.take(*role, |m| match m {
                    Up::Checkpointing(c) => Some(c.supported),
                    _ => None,
                }))
            })?;
            if (checkpoints || options.resume.is_some()) && !can {
                return Err(Stop {
                    who: fleet.label(*role),
                    reason: "cannot checkpoint, so checkpoints (output.checkpoint_every_s) and \
                             resuming are refused with it"
                        .into(),
                    interrupted: false,
                });
            }
        }
        let ready = fleet.wait("its ready message", &[*role], timeout, |f| {
            Ok(f.take(*role, |m| match m {
                Up::Ready(r) => Some(r.clone()),
                _ => None,
            }))
        })?;
        let label = fleet
            .peers_mut()
            .into_iter()
            .find(|p| p.role == *role)
            .map(|p| p.label())
            .unwrap_or_default();
        if ready.probe_names.len() != ready.initial_probes.len() {
            return Err(Stop {
                who: label,
                reason: format!(
                    "announced {} probes but sent {} initial values",
                    ready.probe_names.len(),
                    ready.initial_probes.len()
                ),
                interrupted: false,
            });
        }
        for (k, v) in ready.counts {
            let _ = ledger.counts.insert(k, v);
        }
        names.extend(ready.probe_names);
        initial.extend(ready.initial_probes);
    }
    if let Some(r) = &options.resume
        && names != r.state.probe_names
    {
        return Err(Stop::coordinator(format!(
            "the participants report the probes [{}], the checkpoint has [{}]",
            names.join(", "),
            r.state.probe_names.join(", ")
        )));
    }
    let mut seen = std::collections::HashSet::new();
    if let Some(dup) = names
        .iter()
        .find(|n| !seen.insert(n.as_str()) || *n == "time_s")
    {
        return Err(Stop::coordinator(format!(
            "two probe columns are named `{dup}` (rename a probe or a resolved body)"
        )));
    }
    Ok(window::Started {
        probe_names: names,
        initial_probes: initial,
        snapshot_every,
        reaction_spreading,
    })
}
