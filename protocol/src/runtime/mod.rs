//! The participant runtime: a solver implements [`Participant`] and [`FluidSolver`] or
//! [`StructureSolver`] and calls [`run_fluid`] / [`run_structure`] from `main`; the runtime does
//! the rest.
//!
//! What a solver gets for free: the command line (`--run-id ID` to join a run, `--check CASE` to
//! validate a case without starting anything), the handshake, blocking waits with deadlines (no
//! spinning), checks of every message header, liveness of the coordinator (a participant whose
//! coordinator died exits instead of hanging), a heartbeat that lets the coordinator tell a long
//! window from a stopped process (`heartbeat`), failure reports that reach the coordinator, and
//! a clean shutdown that leaves no shared memory behind.
//!
//! Exit codes of a participant: 0 normal shutdown, 1 solver or protocol failure, 2 invalid case
//! or options, 3 the coordinator vanished or stopped answering.

mod fluid;
mod heartbeat;
mod serve;
mod structure;

use std::path::{Path, PathBuf};

pub use fluid::{FluidSolver, run_fluid};
pub use structure::{StructureSolver, run_structure};

use crate::case::Case;
use crate::control::SolverEvent;

/// What every solver implements, whatever its role; a fluid adds [`FluidSolver`], a structure
/// [`StructureSolver`].
pub trait Participant: Sized {
    /// Solver name for the handshake, e.g. `fluid-proc (ISPH)`.
    const NAME: &'static str;
    /// Solver version.
    const VERSION: &'static str;

    /// Checks a case for this solver without side effects (`--check`): options, and whatever the
    /// solver can tell before starting (e.g. a time step above its stability limit).
    fn check(case: &Case, case_dir: &Path) -> Vec<CheckError>;

    /// Builds the initial state at t = 0.
    fn start(setup: &Setup) -> Result<Self, SolverError>;

    /// Probe column names, in the order [`Participant::probes`] fills them.
    fn probe_names(&self) -> Vec<String>;

    /// Probe values at the current time.
    fn probes(&self, out: &mut Vec<f64>);

    /// Counts for the run summary, e.g. `("particles", n)` or `("elements", n)`.
    fn counts(&self) -> Vec<(String, u64)>;

    /// Whether the solver can write its state into a checkpoint ([`Participant::save`]) and
    /// continue from one ([`Participant::restore`]). A participant says so at the handshake;
    /// the coordinator refuses checkpointing up front when one cannot.
    const CHECKPOINTS: bool = false;

    /// Appends the solver's full state after the windows done so far to `out`: everything the
    /// next window reads (state, histories, the lists the next step reuses), so that
    /// [`Participant::restore`] continues bit for bit as if the run had not stopped. Called
    /// between windows. The runtime frames, checksums and writes the bytes
    /// ([`crate::checkpoint`]); encode with [`crate::codec`].
    fn save(&self, out: &mut Vec<u8>) -> Result<(), SolverError> {
        let _ = out;
        Err(SolverError::config(format!(
            "{} cannot checkpoint",
            Self::NAME
        )))
    }

    /// Builds the solver from the case (as [`Participant::start`]) and a state written by
    /// [`Participant::save`] after `setup.resume_step` windows, instead of the state at t = 0.
    fn restore(setup: &Setup, state: &[u8]) -> Result<Self, SolverError> {
        let _ = (setup, state);
        Err(SolverError::config(format!(
            "{} cannot restart from a checkpoint",
            Self::NAME
        )))
    }
}

/// What a solver is told when the run starts.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The validated case (overrides applied).
    pub case: Case,
    /// Folder of the case file.
    pub case_dir: PathBuf,
    /// The run id.
    pub run_id: String,
    /// Window length, s.
    pub dt_s: f64,
    /// Number of windows.
    pub n_steps: u64,
    /// Whether another solver is coupled to this one.
    pub coupled: bool,
    /// Windows already done: 0 for a new run, the checkpoint's window count for a resumed one
    /// (then the solver is built with [`Participant::restore`]).
    pub resume_step: u64,
}

/// The window a solver is asked to advance through: t_n -> t_n + dt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Window index n.
    pub step: u64,
    /// t_n, s.
    pub time_s: f64,
    /// Window length, s.
    pub dt_s: f64,
}

/// A solver's report on a window.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepReport {
    /// Named statistics (e.g. `ppe_iterations`), summarised by the coordinator.
    pub stats: Vec<(String, f64)>,
    /// Events (e.g. fracture).
    pub events: Vec<SolverEvent>,
}

/// Class of a solver failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The case or the options are unusable.
    Config,
    /// The numerics failed (NaN, divergence, non-convergence, particles leaving the domain).
    Numerical,
    /// A message did not fit the protocol.
    Protocol,
    /// Reading or writing a file failed (a checkpoint).
    Io,
}

impl ErrorKind {
    fn name(self) -> &'static str {
        match self {
            ErrorKind::Config => "config",
            ErrorKind::Numerical => "numerical",
            ErrorKind::Protocol => "protocol",
            ErrorKind::Io => "io",
        }
    }
}

/// A solver failure: one line saying what went wrong and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverError {
    /// Class.
    pub kind: ErrorKind,
    /// Message, naming the quantity and the value.
    pub message: String,
}

impl SolverError {
    /// A configuration error.
    pub fn config(message: impl Into<String>) -> Self {
        SolverError {
            kind: ErrorKind::Config,
            message: message.into(),
        }
    }

    /// A numerical failure.
    pub fn numerical(message: impl Into<String>) -> Self {
        SolverError {
            kind: ErrorKind::Numerical,
            message: message.into(),
        }
    }

    /// A file could not be read or written.
    pub fn io(message: impl Into<String>) -> Self {
        SolverError {
            kind: ErrorKind::Io,
            message: message.into(),
        }
    }

    /// A protocol violation.
    pub fn protocol(message: impl Into<String>) -> Self {
        SolverError {
            kind: ErrorKind::Protocol,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} error: {}", self.kind.name(), self.message)
    }
}

impl std::error::Error for SolverError {}

/// One problem found by a solver's `check` (the key is a dotted path in the case).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CheckError {
    /// Dotted key path, e.g. `fluid.options.ppe_tolerance`.
    pub key: String,
    /// What is wrong with it.
    pub reason: String,
}

impl CheckError {
    /// Builds a check error.
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        CheckError {
            key: key.into(),
            reason: reason.into(),
        }
    }
}

/// Parses a solver's `[…options]` table into its typed options, naming the key on error.
pub fn parse_options<T: for<'de> serde::Deserialize<'de>>(
    table: &toml::Table,
    prefix: &str,
) -> Result<T, CheckError> {
    serde_path_to_error::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
        let path = e.path().to_string();
        let key = if path == "." || path.is_empty() {
            prefix.to_string()
        } else {
            format!("{prefix}.{path}")
        };
        CheckError::new(key, e.into_inner().to_string().trim().to_string())
    })
}

/// Reads a case for `--check`: a path, or `-` for standard input.
fn read_case_for_check(arg: &Path) -> Result<(Case, PathBuf), String> {
    let (text, dir) = if arg == Path::new("-") {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)
            .map_err(|e| format!("reading the case from standard input: {e}"))?;
        (text, PathBuf::from("."))
    } else {
        let text = std::fs::read_to_string(arg)
            .map_err(|e| format!("{}: cannot read: {e}", arg.display()))?;
        let dir = arg
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        (text, dir)
    };
    let case = Case::parse(&text).map_err(|e| e.to_string())?;
    Ok((case, dir))
}
