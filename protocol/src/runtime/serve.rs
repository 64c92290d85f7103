//! What both participant roles share: command line, handshake, waiting, failure reports.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use iceoryx2::prelude::*;

use super::heartbeat::Heartbeat;
use super::{CheckError, Participant, Setup, SolverError, StepReport, Window, read_case_for_check};
use crate::case::Case;
use crate::channel::{Ipc, Outbox, Record, Side};
use crate::checkpoint;
use crate::control::{
    CheckpointRequest, Checkpointed, Checkpointing, Done, Down, Failure, Hello, Ready, ResumeFrom,
    Role, Up, Welcome,
};
use crate::fault::FaultKind;
use crate::link::{FluidLink, ParticipantCommon, StructureLink, participant_node};
use crate::naming::RunId;
use crate::process::process_alive;
use crate::wire::StepHeader;
use crate::{PROTOCOL_MINOR, ProtocolError};

/// Longest single sleep in a wait, so liveness is checked often.
const WAIT_SLICE: Duration = Duration::from_millis(200);
/// How long a participant tries to open the coordinator's services.
const OPEN_TIMEOUT: Duration = Duration::from_secs(30);

/// Command line of every participant.
#[derive(Parser, Debug)]
#[command(
    about = "A participant of an unresolved FSI co-simulation (started by `coordinator run`)."
)]
struct Cli {
    /// Join the run with this id (the coordinator passes it).
    #[arg(
        long,
        value_name = "ID",
        conflicts_with = "check",
        required_unless_present = "check"
    )]
    run_id: Option<String>,
    /// Check that a case file is valid for this solver (`-` reads it from standard input), then
    /// exit: 0 if it is, 2 with one line per problem if not.
    #[arg(long, value_name = "CASE")]
    check: Option<PathBuf>,
}

/// How a participant process ends.
pub(crate) struct Exit {
    pub code: u8,
    pub message: String,
}

impl Exit {
    fn new(code: u8, message: impl Into<String>) -> Self {
        Exit {
            code,
            message: message.into(),
        }
    }

    fn report(self, who: &str) -> ExitCode {
        if !self.message.is_empty() {
            eprintln!("[{who}] {}", self.message);
        }
        ExitCode::from(self.code)
    }
}

/// Exit code: a solver or protocol failure.
pub(crate) const EXIT_FAILED: u8 = 1;
/// Exit code: invalid case or options.
pub(crate) const EXIT_INVALID: u8 = 2;
/// Exit code: the coordinator vanished or stopped answering.
pub(crate) const EXIT_ORPHANED: u8 = 3;

/// What the command line asked for.
enum Mode {
    Check(PathBuf),
    Join(RunId),
}

/// The whole life of a participant process: `--check` or joining a run; returns the exit code.
pub(crate) fn run_participant(
    name: &str,
    check: impl FnOnce(&Case, &std::path::Path) -> Vec<CheckError>,
    serve: impl FnOnce(RunId) -> Result<(), Exit>,
) -> ExitCode {
    let result = match parse_cli() {
        Ok(Mode::Check(path)) => check_mode(&path, check),
        Ok(Mode::Join(run)) => match serve(run.clone()) {
            Ok(()) => return ExitCode::SUCCESS,
            Err(exit) => {
                if exit.code == EXIT_ORPHANED {
                    // Our nodes are gone by now; if the coordinator died and we are the last
                    // of the run, nobody else will remove its files before the next run.
                    let _ = crate::naming::remove_orphaned_run(&run);
                }
                exit
            }
        },
        Err(exit) => exit,
    };
    result.report(name)
}

fn parse_cli() -> Result<Mode, Exit> {
    let cli = Cli::parse();
    match (cli.check, cli.run_id) {
        (Some(path), _) => Ok(Mode::Check(path)),
        (None, Some(id)) => RunId::parse(&id)
            .map(Mode::Join)
            .map_err(|e| Exit::new(EXIT_INVALID, e.to_string())),
        (None, None) => Err(Exit::new(
            EXIT_INVALID,
            "either --run-id or --check is required",
        )),
    }
}

/// `--check`: parses the case and runs the solver's own checks; one line per problem.
fn check_mode(
    path: &std::path::Path,
    check: impl FnOnce(&Case, &std::path::Path) -> Vec<CheckError>,
) -> Exit {
    let (case, dir) = match read_case_for_check(path) {
        Ok(v) => v,
        Err(e) => return Exit::new(EXIT_INVALID, e),
    };
    let problems = check(&case, &dir);
    if problems.is_empty() {
        return Exit::new(0, "");
    }
    let lines: Vec<String> = problems
        .iter()
        .map(|p| format!("key `{}`: {}", p.key, p.reason))
        .collect();
    Exit::new(EXIT_INVALID, lines.join("\n"))
}

/// The per-role endpoint bundle.
pub(crate) trait Endpoint: Sized {
    type Record: Record;
    const ROLE: Role;
    fn open(node: &Node<Ipc>, run: &RunId, side: Side) -> Result<Self, ProtocolError>;
    fn common(&self) -> &ParticipantCommon<Self::Record>;
}

impl Endpoint for FluidLink {
    type Record = crate::wire::ParticleRecord;
    const ROLE: Role = Role::Fluid;
    fn open(node: &Node<Ipc>, run: &RunId, side: Side) -> Result<Self, ProtocolError> {
        FluidLink::open(node, run, side)
    }
    fn common(&self) -> &ParticipantCommon<Self::Record> {
        &self.common
    }
}

impl Endpoint for StructureLink {
    type Record = crate::wire::BeamRecord;
    const ROLE: Role = Role::Structure;
    fn open(node: &Node<Ipc>, run: &RunId, side: Side) -> Result<Self, ProtocolError> {
        StructureLink::open(node, run, side)
    }
    fn common(&self) -> &ParticipantCommon<Self::Record> {
        &self.common
    }
}

/// What a wait delivered.
pub(crate) enum Incoming<T> {
    Data(T),
    Shutdown(String),
    Checkpoint(CheckpointRequest),
}

/// An open connection to the coordinator (before and after the welcome).
pub(crate) struct Connection<L: Endpoint> {
    // Dropped first: the heartbeat thread stops before the channels close.
    _heartbeat: Heartbeat,
    pub run: RunId,
    pub link: L,
    coordinator_pid: Option<u32>,
    idle_timeout_s: f64,
    // Dropped last: ports (in `link`) must go before their node.
    node: Node<Ipc>,
}

impl<L: Endpoint> Connection<L> {
    /// Opens the run's services (created by the coordinator) and starts the heartbeat.
    fn open(run: RunId, who: &'static str) -> Result<Connection<L>, Exit> {
        let node = participant_node(&run, L::ROLE).map_err(setup_exit)?;
        let deadline = Instant::now() + OPEN_TIMEOUT;
        let link = L::open(&node, &run, Side::Open { deadline }).map_err(setup_exit)?;
        let faults = crate::fault::requested();
        let heartbeat = if crate::fault::armed_from(&faults, FaultKind::NoHeartbeat, u64::MAX) {
            Heartbeat::none()
        } else {
            Heartbeat::start(&run, L::ROLE, deadline, who)
        };
        Ok(Connection {
            _heartbeat: heartbeat,
            coordinator_pid: run.coordinator_pid(),
            run,
            link,
            idle_timeout_s: OPEN_TIMEOUT.as_secs_f64(),
            node,
        })
    }

    /// Sends a message to the coordinator and wakes it.
    pub fn send_up(&self, message: &Up) -> Result<(), Exit> {
        let common = self.link.common();
        common.up.send(message).map_err(transport_exit)?;
        common.bell.ring().map_err(transport_exit)
    }

    /// Wakes the coordinator (after data-plane sends).
    pub fn ring(&self) -> Result<(), Exit> {
        self.link.common().bell.ring().map_err(transport_exit)
    }

    /// Reports a failure to the coordinator and returns the exit for it.
    pub fn fail(&self, step: Option<u64>, error: &SolverError) -> Exit {
        let failure = Up::Failure(Failure {
            step,
            kind: error.kind.name().to_string(),
            message: error.message.clone(),
        });
        // The coordinator may already be gone; the exit code tells the rest.
        let _ = self.send_up(&failure);
        let code = if error.kind == super::ErrorKind::Config && step.is_none() {
            EXIT_INVALID
        } else {
            EXIT_FAILED
        };
        let at = step.map(|s| format!(" at step {s}")).unwrap_or_default();
        Exit::new(code, format!("{error}{at}"))
    }

    /// Waits until `poll` yields something, checking the coordinator's liveness and the idle
    /// deadline between sleeps in the kernel (no spinning).
    fn wait<T>(
        &self,
        what: &str,
        mut poll: impl FnMut(&Self) -> Result<Option<T>, ProtocolError>,
    ) -> Result<T, Exit> {
        let deadline = Instant::now() + Duration::from_secs_f64(self.idle_timeout_s.max(1.0));
        loop {
            if let Some(value) = poll(self).map_err(|e| self.protocol_exit(e))? {
                return Ok(value);
            }
            if let Some(pid) = self.coordinator_pid
                && !process_alive(pid)
            {
                // Free what the dead coordinator held, so nothing of the run outlives us.
                let _ = self.node.try_cleanup_dead_nodes();
                return Err(Exit::new(
                    EXIT_ORPHANED,
                    format!("the coordinator (pid {pid}) is gone while waiting for {what}"),
                ));
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(Exit::new(
                    EXIT_ORPHANED,
                    format!(
                        "no word from the coordinator for {:.0} s while waiting for {what}",
                        self.idle_timeout_s
                    ),
                ));
            }
            let wake = self
                .link
                .common()
                .doorbell
                .wait(WAIT_SLICE.min(deadline - now))
                .map_err(transport_exit)?;
            if wake.peer_dead {
                let _ = self.node.try_cleanup_dead_nodes();
            }
        }
    }

    /// Waits for data; a shutdown message wins.
    pub fn wait_for_work<T>(
        &self,
        what: &str,
        mut poll: impl FnMut(&Self) -> Result<Option<T>, ProtocolError>,
    ) -> Result<Incoming<T>, Exit> {
        self.wait(what, |s| {
            match s.link.common().down.receive()? {
                Some(Down::Shutdown { reason }) => return Ok(Some(Incoming::Shutdown(reason))),
                Some(Down::Checkpoint(r)) => return Ok(Some(Incoming::Checkpoint(r))),
                Some(Down::Welcome(_)) => {
                    return Err(ProtocolError::Mismatch("a second welcome".into()));
                }
                Some(Down::Resume(_)) => {
                    return Err(ProtocolError::Mismatch("a resume after the welcome".into()));
                }
                None => {}
            }
            poll(s).map(|v| v.map(Incoming::Data))
        })
    }

    /// Checks a data header against the expected window.
    pub fn check_header(
        &self,
        channel: &str,
        header: &crate::wire::StepHeader,
        step: u64,
    ) -> Result<(), Exit> {
        if header.run_tag != self.run.tag() || header.step != step {
            return Err(self.protocol_exit(ProtocolError::Mismatch(format!(
                "{channel}: expected run tag {:#x} step {step}, got tag {:#x} step {}",
                self.run.tag(),
                header.run_tag,
                header.step
            ))));
        }
        Ok(())
    }

    fn protocol_exit(&self, e: ProtocolError) -> Exit {
        self.fail(None, &SolverError::protocol(e.to_string()))
    }
}

/// A joined run: the connection plus what the welcome said.
pub(crate) struct Session<L: Endpoint> {
    pub conn: Connection<L>,
    pub setup: Setup,
    pub welcome: Welcome,
    /// The checkpoint a resumed run starts from.
    pub resume: Option<ResumeFrom>,
}

impl<L: Endpoint> Session<L> {
    /// Opens the run's services, says hello and waits for the welcome.
    pub fn connect(run: RunId, solver: &'static str, version: &str) -> Result<Session<L>, Exit> {
        let mut conn = Connection::<L>::open(run, solver)?;
        conn.send_up(&Up::Hello(Hello {
            role: L::ROLE,
            protocol_minor: PROTOCOL_MINOR,
            solver: solver.to_string(),
            version: version.to_string(),
            pid: std::process::id(),
        }))?;
        // A resumed run's coordinator says where from, right before the welcome.
        let mut resume = None;
        let welcome = loop {
            match conn.wait("the welcome", |c| c.link.common().down.receive())? {
                Down::Welcome(w) => break w,
                Down::Resume(r) if resume.is_none() => resume = Some(r),
                Down::Shutdown { reason } => {
                    return Err(Exit::new(0, format!("shut down before start: {reason}")));
                }
                other => {
                    return Err(conn.protocol_exit(ProtocolError::Mismatch(format!(
                        "expected the welcome, got {other:?}"
                    ))));
                }
            }
        };
        conn.idle_timeout_s = welcome.idle_timeout_s;
        let case = Case::parse(&welcome.case_toml).map_err(|e| {
            conn.fail(
                None,
                &SolverError::config(format!("case from the coordinator: {e}")),
            )
        })?;
        let setup = Setup {
            case,
            case_dir: PathBuf::from(&welcome.case_dir),
            run_id: welcome.run_id.clone(),
            dt_s: welcome.dt_s,
            n_steps: welcome.n_steps,
            coupled: welcome.coupled,
            resume_step: resume.as_ref().map_or(0, |r| r.step),
        };
        Ok(Session {
            conn,
            setup,
            welcome,
            resume,
        })
    }

    /// Joins the run as solver `S` and builds its initial state: at t = 0, or from the
    /// checkpoint the coordinator named (its file checked: frame, checksums, role, window,
    /// case; errors name the file).
    pub fn join<S: Participant>(run: RunId) -> Result<(Session<L>, S), Exit> {
        let session = Session::<L>::connect(run, S::NAME, S::VERSION)?;
        let solver = match &session.resume {
            None => S::start(&session.setup),
            Some(from) => {
                let path = checkpoint::file_in(std::path::Path::new(&from.folder), L::ROLE.name());
                checkpoint::read_file(
                    &path,
                    checkpoint::Expect {
                        what: L::ROLE.name(),
                        step: Some(from.step),
                        case_digest: Some(checkpoint::case_digest(&session.welcome.case_toml)),
                    },
                )
                .map_err(SolverError::config)
                .and_then(|(_, state)| {
                    S::restore(&session.setup, &state).map_err(|e| {
                        SolverError::config(format!("{}: {}", path.display(), e.message))
                    })
                })
            }
        }
        .map_err(|e| session.conn.fail(None, &e))?;
        Ok((session, solver))
    }

    /// Whether a snapshot is due once `completed_windows` windows are done (0 = the start).
    pub fn snapshot_due(&self, completed_windows: u64) -> bool {
        crate::control::snapshot_due(
            completed_windows,
            self.welcome.snapshot_every,
            self.welcome.n_steps,
        )
    }
}

/// What a participant sends whatever its role: its data with their headers, the probes and
/// snapshots, `Ready`, and `Done` after each window.
pub(crate) struct Publisher<'s, L: Endpoint> {
    session: &'s Session<L>,
    /// Faults injected for the tests (`crate::fault`).
    faults: Vec<(FaultKind, u64)>,
    /// Windows done.
    pub step: u64,
    /// Topology epoch of the data sent (a fluid's stays 0).
    pub epoch: u64,
    probes: Vec<f64>,
    records: Vec<L::Record>,
}

/// A window the solver has just advanced through.
pub(crate) struct Advanced {
    report: StepReport,
    advance_s: f64,
    reporting: Instant,
}

impl<'s, L: Endpoint> Publisher<'s, L> {
    /// Starts publishing for `solver`, at t = 0 (its probes taken now).
    pub fn new(session: &'s Session<L>, solver: &impl Participant) -> Self {
        let mut probes = Vec::new();
        solver.probes(&mut probes);
        Publisher {
            session,
            faults: crate::fault::requested(),
            step: session.setup.resume_step,
            epoch: 0,
            probes,
            records: Vec::new(),
        }
    }

    /// The header of data sent after `step` windows.
    fn header(&self) -> StepHeader {
        let dt = self.session.setup.dt_s;
        StepHeader {
            run_tag: self.session.conn.run.tag(),
            step: self.step,
            time_s: self.step as f64 * dt,
            dt_s: dt,
            topology_epoch: self.epoch,
            n_items: 0,
        }
    }

    /// Sends `items` with the current header; a failure is reported at step `at`.
    pub fn send<T: Record>(
        &self,
        outbox: &Outbox<T>,
        items: &[T],
        at: Option<u64>,
    ) -> Result<(), Exit> {
        outbox.send(self.header(), items).map_err(|e| {
            self.session
                .conn
                .fail(at, &SolverError::protocol(e.to_string()))
        })
    }

    /// Sends the snapshot `fill` makes if one is due now; a failure is reported at step `at`.
    pub fn snapshot_if_due(
        &mut self,
        fill: impl FnOnce(&mut Vec<L::Record>),
        at: Option<u64>,
    ) -> Result<(), Exit> {
        if self.session.snapshot_due(self.step) {
            if let Some(window) = at
                && crate::fault::armed_from(&self.faults, FaultKind::SlowSnapshots, window)
            {
                std::thread::sleep(crate::fault::SLOW_SNAPSHOT);
            }
            fill(&mut self.records);
            self.send(&self.session.conn.link.common().snapshot, &self.records, at)?;
        }
        Ok(())
    }

    /// The snapshot at the start of the run (none for a resumed run: its coordinator has it).
    pub fn initial_snapshot(&mut self, fill: impl FnOnce(&mut Vec<L::Record>)) -> Result<(), Exit> {
        if self.session.resume.is_some() {
            return Ok(());
        }
        self.snapshot_if_due(fill, None)
    }

    /// Whether the solver can checkpoint (protocol minor 3), then `Ready` with the probes at the
    /// start (t = 0, or the checkpoint's time).
    pub fn ready<S: Participant>(&self, solver: &S) -> Result<(), Exit> {
        self.session
            .conn
            .send_up(&Up::Checkpointing(Checkpointing {
                supported: S::CHECKPOINTS,
            }))?;
        self.session.conn.send_up(&Up::Ready(Ready {
            probe_names: solver.probe_names(),
            initial_probes: self.probes.clone(),
            counts: solver.counts(),
        }))
    }

    /// Advances through the window that `h`, received on `channel`, asks for; counts it done.
    pub fn advance(
        &mut self,
        channel: &str,
        h: &StepHeader,
        advance: impl FnOnce(&Window) -> Result<StepReport, SolverError>,
    ) -> Result<Advanced, Exit> {
        let conn = &self.session.conn;
        conn.check_header(channel, h, self.step)?;
        let window = Window {
            step: self.step,
            time_s: h.time_s,
            dt_s: h.dt_s,
        };
        let started = Instant::now();
        let report = advance(&window).map_err(|e| conn.fail(Some(self.step), &e))?;
        if crate::fault::armed(&self.faults, FaultKind::SlowWindow, self.step) {
            std::thread::sleep(crate::fault::SLOW_WINDOW);
        }
        let advance_s = started.elapsed().as_secs_f64();
        let reporting = Instant::now();
        self.step += 1;
        Ok(Advanced {
            report,
            advance_s,
            reporting,
        })
    }

    /// After a window: the probes, and the snapshot `fill` makes when one is due.
    pub fn publish(
        &mut self,
        solver: &impl Participant,
        fill: impl FnOnce(&mut Vec<L::Record>),
    ) -> Result<(), Exit> {
        let at = Some(self.step);
        solver.probes(&mut self.probes);
        self.send(&self.session.conn.link.common().probes, &self.probes, at)?;
        self.snapshot_if_due(fill, at)
    }

    /// Writes the solver's checkpoint file the coordinator asked for and says so.
    pub fn checkpoint<S: Participant>(
        &self,
        solver: &S,
        request: &CheckpointRequest,
    ) -> Result<(), Exit> {
        let conn = &self.session.conn;
        if request.step != self.step {
            return Err(conn.protocol_exit(ProtocolError::Mismatch(format!(
                "a checkpoint after {} windows was asked for after {}",
                request.step, self.step
            ))));
        }
        let started = Instant::now();
        let mut state = Vec::new();
        solver
            .save(&mut state)
            .map_err(|e| conn.fail(Some(self.step), &e))?;
        let header = checkpoint::FileHeader {
            what: L::ROLE.name().to_string(),
            writer: format!("{} {}", S::NAME, S::VERSION),
            step: self.step,
            case_digest: checkpoint::case_digest(&self.session.welcome.case_toml),
        };
        let path = checkpoint::file_in(std::path::Path::new(&request.folder), L::ROLE.name());
        let bytes = checkpoint::write_file(&path, &header, &state)
            .map_err(|e| conn.fail(Some(self.step), &SolverError::io(e)))?;
        conn.send_up(&Up::Checkpointed(Checkpointed {
            step: self.step,
            bytes,
            write_s: started.elapsed().as_secs_f64(),
        }))
    }

    /// `Done` for the window `advanced` (`sample_s`: the time spent sampling in it).
    pub fn done(&self, advanced: Advanced, sample_s: f64) -> Result<(), Exit> {
        self.session.conn.send_up(&Up::Done(Done {
            step: self.step - 1,
            advance_s: advanced.advance_s,
            sample_s,
            report_s: advanced.reporting.elapsed().as_secs_f64(),
            stats: advanced.report.stats,
            events: advanced.report.events,
        }))
    }
}

/// Logs why the coordinator shut us down, unless the run simply completed.
pub(crate) fn note_shutdown(who: &str, reason: &str) {
    if reason != crate::control::SHUTDOWN_COMPLETED {
        eprintln!("[{who}] shut down by the coordinator: {reason}");
    }
}

fn setup_exit(e: ProtocolError) -> Exit {
    Exit::new(EXIT_ORPHANED, format!("cannot join the run: {e}"))
}

fn transport_exit(e: ProtocolError) -> Exit {
    Exit::new(EXIT_FAILED, format!("transport: {e}"))
}
