//! # protocol: the wire contract of the unresolved FSI co-simulation
//!
//! Three processes take part in a run: the **coordinator** (case, coupling model, outputs), a
//! **fluid** (samples velocity and λ_min at points, takes point reactions) and a **structure**
//! (reports element segments, takes point loads). They exchange data every window over iceoryx2
//! shared memory. This crate is everything they share and nothing else (no physics):
//!
//! - [`wire`]: the `#[repr(C)]` zero-copy records of the data plane, with versioned type names;
//! - [`control`]: handshake, reports, errors and shutdown, serde + bincode 2 (only there);
//! - [`case`]: the case-file schema the participants receive in the welcome;
//! - [`naming`]: run ids, per-run service names and iceoryx2 configuration, leftover sweeping;
//! - [`channel`], [`link`]: typed channels and the channel set of each role, for both sides;
//! - [`runtime`]: the participant runtime — implement [`runtime::Participant`] and
//!   [`runtime::FluidSolver`] or [`runtime::StructureSolver`] and call [`runtime::run_fluid`] /
//!   [`runtime::run_structure`].
//!
//! The message layouts, the step order and a minimal participant are in `docs/protocol.md`.
#![warn(missing_docs)]

pub mod case;
#[cfg(any(test, feature = "test-fixtures"))]
pub mod case_fixture;
pub mod channel;
pub mod checkpoint;
pub mod codec;
pub mod control;
pub mod fault;
pub mod link;
pub mod naming;
pub mod process;
pub mod runtime;
pub mod wire;

pub use control::Role;

/// Major protocol version: part of every type name (`/v2`) and checked in every control message.
/// - 1: the first layout.
/// - 2: [`wire::Sample`] gained `induced_velocity_m_s` (`coupling.sampled_velocity =
///   "induced"`); the minor versions below carry on unchanged.
pub const PROTOCOL_MAJOR: u32 = 2;
/// Minor protocol version: additions within a major version.
/// - 0: the first version.
/// - 1: a fluid sends [`control::Up::ReactionSpreading`] before its `Ready`; a coordinator
///   reads it from fluids that said minor ≥ 1 in their hello (a fluid of minor 0 does not
///   declare its kernel, so the undisturbed-velocity estimate is refused with it).
/// - 2: a participant rings the coordinator's bell with its heartbeat id
///   ([`control::Role::heartbeat_code`]) every [`control::HEARTBEAT_INTERVAL`] while it lives;
///   a coordinator holds a participant it has heard beat to "no heartbeat for
///   `run.hang_floor_s`" rather than to the pace of the run (docs/protocol.md, "Deadlines").
///   Nothing else changes: a coordinator of minor < 2 takes a heartbeat for a wake-up, and a
///   participant of minor < 2 is judged by the pace of the run.
/// - 3: checkpoints. A participant sends [`control::Up::Checkpointing`] right before its
///   `Ready`, answers [`control::Down::Checkpoint`] between windows with
///   [`control::Up::Checkpointed`], and takes a [`control::Down::Resume`] before its welcome.
///   A coordinator asks for none of this from a participant of minor < 3 (it refuses to
///   checkpoint or resume a run with one, before the first window).
pub const PROTOCOL_MINOR: u32 = 3;

/// Errors of the transport and the protocol.
#[derive(Debug, Clone, PartialEq)]
pub enum ProtocolError {
    /// Creating a node, service or port failed.
    Setup(String),
    /// A control message could not be encoded or decoded.
    Encoding(String),
    /// The peer speaks another major protocol version.
    Version {
        /// Our major version.
        ours: u32,
        /// Theirs.
        theirs: u32,
    },
    /// Sending or receiving failed.
    Transport(String),
    /// A message did not match what was expected (step, run, item count, epoch).
    Mismatch(String),
    /// A case file could not be read.
    Case(String),
}

impl std::fmt::Display for ProtocolError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProtocolError::Setup(m) => write!(f, "set-up failed: {m}"),
            ProtocolError::Encoding(m) => write!(f, "control message: {m}"),
            ProtocolError::Version { ours, theirs } => write!(
                f,
                "protocol version mismatch: we speak v{ours}, the peer speaks v{theirs}"
            ),
            ProtocolError::Transport(m) => write!(f, "transport: {m}"),
            ProtocolError::Mismatch(m) => write!(f, "protocol mismatch: {m}"),
            ProtocolError::Case(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ProtocolError {}
