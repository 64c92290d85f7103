//! Control-plane messages (handshake, per-window reports, errors, shutdown), encoded with
//! serde + bincode 2 ([`crate::codec`]).
//!
//! bincode is not self-describing: variants and fields are only ever appended, never
//! reordered or removed, and every message starts with the protocol major version
//! ([`Envelope::protocol_major`]) so that a peer of another major version is refused with a clear
//! message instead of a decoding error.

use serde::{Deserialize, Serialize};

use crate::{PROTOCOL_MAJOR, PROTOCOL_MINOR, ProtocolError};

/// The two solver roles of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Role {
    /// The fluid: samples velocity and λ_min at points, takes point reactions.
    Fluid,
    /// The structure: reports element segments, takes point loads.
    Structure,
}

impl Role {
    /// Lower-case name used in service names and messages.
    pub fn name(self) -> &'static str {
        match self {
            Role::Fluid => "fluid",
            Role::Structure => "structure",
        }
    }

    /// Event id a participant of this role notifies the coordinator with.
    pub fn event_code(self) -> u64 {
        match self {
            Role::Fluid => 1,
            Role::Structure => 2,
        }
    }

    /// Event id of this role's heartbeat on the coordinator's bell (protocol minor 2):
    /// [`HEARTBEAT_EVENT_BASE`] + [`Role::event_code`].
    pub fn heartbeat_code(self) -> u64 {
        HEARTBEAT_EVENT_BASE + self.event_code()
    }

    /// The role whose heartbeat carries event id `id`, if any.
    pub fn of_heartbeat(id: u64) -> Option<Role> {
        [Role::Fluid, Role::Structure]
            .into_iter()
            .find(|r| r.heartbeat_code() == id)
    }
}

/// Heartbeat event ids are this plus the role's event code (protocol minor 2). A coordinator
/// of minor < 2 takes a heartbeat for an ordinary wake-up and ignores it.
pub const HEARTBEAT_EVENT_BASE: u64 = 16;

/// How often a participant of protocol minor ≥ 2 rings its heartbeat, from the moment its
/// channels are open until it exits, whatever its solver is doing.
pub const HEARTBEAT_INTERVAL: std::time::Duration = std::time::Duration::from_millis(500);

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A participant's first message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hello {
    /// Role the participant plays.
    pub role: Role,
    /// Minor protocol version the participant implements.
    pub protocol_minor: u32,
    /// Solver name, e.g. `fluid-proc (ISPH)`.
    pub solver: String,
    /// Solver version.
    pub version: String,
    /// Process id.
    pub pid: u32,
}

/// The coordinator's answer to [`Hello`]: everything the participant needs to set up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Welcome {
    /// The run id.
    pub run_id: String,
    /// The validated case, overrides applied, as TOML text (parse with [`crate::case::Case`]).
    pub case_toml: String,
    /// Folder of the case file, for resolving relative paths in it.
    pub case_dir: String,
    /// Window length, s.
    pub dt_s: f64,
    /// Number of windows in the run.
    pub n_steps: u64,
    /// A snapshot is wanted after every `snapshot_every` windows (and at t = 0); 0 = never.
    pub snapshot_every: u64,
    /// How long a participant waits for the coordinator before it gives up, s.
    pub idle_timeout_s: f64,
    /// Whether the run has a coupling partner (false: fluid-only or structure-only scene).
    pub coupled: bool,
}

/// Whether a snapshot is taken once `completed` windows are done: at the start, every
/// `every` windows and at the end (`every` = 0: never). Both sides of the protocol use this rule.
pub fn snapshot_due(completed: u64, every: u64, n_steps: u64) -> bool {
    every > 0 && (completed.is_multiple_of(every) || completed == n_steps)
}

/// A participant's answer to [`Welcome`] once it has set itself up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ready {
    /// Names of the probe columns this participant reports every window, in order.
    pub probe_names: Vec<String>,
    /// Probe values at t = 0, same order.
    pub initial_probes: Vec<f64>,
    /// Counts for the summary, e.g. `("particles", 128000)`.
    pub counts: Vec<(String, u64)>,
}

/// How a fluid spreads the point reactions it receives (paper eq. (24)): the radial profile of
/// its kernel. Sent by a fluid once, right before [`Ready`] (protocol minor 1), so that the
/// coupling can estimate the disturbance the reactions make at the sampling points
/// (`coupling.sampled_velocity = "undisturbed"`, docs/coupling.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReactionKernel {
    /// Support radius r_e, m.
    pub radius_m: f64,
    /// W(r) at r_j = r_e · j/(n − 1), j = 0..n, at any positive scale (normalised by the
    /// receiver); at least 8 values.
    pub profile: Vec<f64>,
}

/// What a fluid does with the reactions: spreads them with a kernel, or (a prescribed flow
/// that is not changed by them) applies none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReactionSpreading {
    /// The kernel, or `None` if the reactions do not act on the sampled flow.
    pub kernel: Option<ReactionKernel>,
}

/// Something that happened inside a solver during a window (for `summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverEvent {
    /// Event kind, e.g. `fracture`.
    pub kind: String,
    /// Simulated time, s.
    pub time_s: f64,
    /// Member name (for structural events), or empty.
    pub member: String,
    /// Where it happened, m.
    pub position_m: [f64; 3],
    /// Free-form detail.
    pub detail: String,
}

/// A participant's report at the end of window n.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Done {
    /// The window index n (the participant is now at t_n+1).
    pub step: u64,
    /// Wall time the solver spent advancing, s.
    pub advance_s: f64,
    /// Wall time the solver spent answering samples in this window, s (fluid only).
    pub sample_s: f64,
    /// Wall time spent after the advance on probes, the snapshot and the segments, s.
    pub report_s: f64,
    /// Named statistics of the window, e.g. `ppe_iterations`, `ppe_residual`.
    pub stats: Vec<(String, f64)>,
    /// Events of the window.
    pub events: Vec<SolverEvent>,
}

/// A failure report; the participant exits after sending it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// Window in which it happened (`None` during set-up).
    pub step: Option<u64>,
    /// Short class: `config`, `numerical`, `protocol`.
    pub kind: String,
    /// One line saying what and why.
    pub message: String,
}

/// Whether a participant can checkpoint (protocol minor 3): sent right before [`Ready`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Checkpointing {
    /// The solver can save its state and continue from it
    /// ([`crate::runtime::Participant::CHECKPOINTS`]).
    pub supported: bool,
}

/// The coordinator asks for a checkpoint after `step` windows (protocol minor 3): the
/// participant writes its state into `folder` (as [`crate::checkpoint::file_in`] names it) and
/// answers [`Checkpointed`]. Sent between windows, once the participant has reported window
/// `step − 1`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CheckpointRequest {
    /// Windows done.
    pub step: u64,
    /// The checkpoint's (partial) folder.
    pub folder: String,
}

/// A participant's state is on disk (answer to [`CheckpointRequest`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpointed {
    /// Windows done.
    pub step: u64,
    /// Size of the file written, bytes.
    pub bytes: u64,
    /// Wall time of the save and the write (fsync included), s.
    pub write_s: f64,
}

/// Start from a checkpoint instead of t = 0 (protocol minor 3): sent right before the
/// [`Welcome`] of a resumed run, only to participants that said minor ≥ 3 in their hello.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ResumeFrom {
    /// Windows done at the checkpoint.
    pub step: u64,
    /// The checkpoint's folder.
    pub folder: String,
}

/// Messages from a participant to the coordinator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Up {
    /// First message.
    Hello(Hello),
    /// Set-up done.
    Ready(Ready),
    /// Window done.
    Done(Done),
    /// Failure; the participant exits.
    Failure(Failure),
    /// A fluid's reaction kernel, sent before [`Ready`] (protocol minor 1; appended last so
    /// that the variants of minor 0 keep their encoding).
    ReactionSpreading(ReactionSpreading),
    /// Whether the participant can checkpoint, sent before [`Ready`] (protocol minor 3).
    Checkpointing(Checkpointing),
    /// A checkpoint file is written (protocol minor 3).
    Checkpointed(Checkpointed),
}

/// The shutdown reason of a run that reached its end time.
pub const SHUTDOWN_COMPLETED: &str = "completed";

/// Messages from the coordinator to a participant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Down {
    /// Answer to hello.
    Welcome(Welcome),
    /// Stop now and exit 0 (end of run) or non-zero is up to the reason.
    Shutdown {
        /// Why (`completed`, `interrupted`, `<peer> failed: …`).
        reason: String,
    },
    /// Write a checkpoint (protocol minor 3).
    Checkpoint(CheckpointRequest),
    /// Start from a checkpoint; comes before the welcome (protocol minor 3).
    Resume(ResumeFrom),
}

/// What goes on the wire: the protocol major version first, then the message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Envelope<M> {
    /// Must equal [`PROTOCOL_MAJOR`].
    pub protocol_major: u32,
    /// Sender's minor version.
    pub protocol_minor: u32,
    /// The message.
    pub message: M,
}

/// Encodes a message with the current protocol version.
pub fn encode<M: Serialize>(message: &M) -> Result<Vec<u8>, ProtocolError> {
    let envelope = Envelope {
        protocol_major: PROTOCOL_MAJOR,
        protocol_minor: PROTOCOL_MINOR,
        message,
    };
    crate::codec::to_bytes(&envelope).map_err(|e| ProtocolError::Encoding(format!("encode: {e}")))
}

/// Decodes a message, refusing another protocol major version.
pub fn decode<M: for<'de> Deserialize<'de>>(bytes: &[u8]) -> Result<M, ProtocolError> {
    // The major version is the first field: read it alone first, so that a peer of another
    // major version gets a version message rather than a garbled decoding error.
    let (major, _): (u32, usize) = crate::codec::from_bytes_prefix(bytes)
        .map_err(|e| ProtocolError::Encoding(format!("decode version: {e}")))?;
    if major != PROTOCOL_MAJOR {
        return Err(ProtocolError::Version {
            ours: PROTOCOL_MAJOR,
            theirs: major,
        });
    }
    let (envelope, _): (Envelope<M>, usize) = crate::codec::from_bytes_prefix(bytes)
        .map_err(|e| ProtocolError::Encoding(format!("decode: {e}")))?;
    Ok(envelope.message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip_through_bincode() {
        let msgs = vec![
            Up::Hello(Hello {
                role: Role::Fluid,
                protocol_minor: 0,
                solver: "x".into(),
                version: "1".into(),
                pid: 7,
            }),
            Up::Done(Done {
                step: 3,
                advance_s: 0.5,
                sample_s: 0.1,
                report_s: 0.01,
                stats: vec![("ppe_iterations".into(), 42.0)],
                events: vec![SolverEvent {
                    kind: "fracture".into(),
                    time_s: 0.175,
                    member: "prism".into(),
                    position_m: [0.4, 0.1, 0.0],
                    detail: String::new(),
                }],
            }),
            Up::Failure(Failure {
                step: Some(9),
                kind: "numerical".into(),
                message: "NaN".into(),
            }),
            Up::ReactionSpreading(ReactionSpreading {
                kernel: Some(ReactionKernel {
                    radius_m: 0.024,
                    profile: vec![1.0, 0.5, 0.0],
                }),
            }),
            Up::ReactionSpreading(ReactionSpreading { kernel: None }),
            Up::Checkpointing(Checkpointing { supported: true }),
            Up::Checkpointed(Checkpointed {
                step: 40,
                bytes: 1 << 20,
                write_s: 0.25,
            }),
        ];
        for m in msgs {
            let bytes = encode(&m).unwrap();
            assert_eq!(decode::<Up>(&bytes).unwrap(), m);
        }
    }

    #[test]
    fn another_major_version_is_refused_by_name() {
        let envelope = Envelope {
            protocol_major: PROTOCOL_MAJOR + 1,
            protocol_minor: 0,
            message: Down::Shutdown { reason: "x".into() },
        };
        let bytes = crate::codec::to_bytes(&envelope).unwrap();
        match decode::<Down>(&bytes) {
            Err(ProtocolError::Version { ours, theirs }) => {
                assert_eq!((ours, theirs), (PROTOCOL_MAJOR, PROTOCOL_MAJOR + 1))
            }
            other => panic!("expected a version error, got {other:?}"),
        }
    }

    #[test]
    fn down_messages_round_trip_through_bincode() {
        let msgs = vec![
            Down::Shutdown {
                reason: "completed".into(),
            },
            Down::Checkpoint(CheckpointRequest {
                step: 40,
                folder: "out/checkpoints/.step_000000040.partial".into(),
            }),
            Down::Resume(ResumeFrom {
                step: 40,
                folder: "out/checkpoints/step_000000040".into(),
            }),
        ];
        for m in msgs {
            let bytes = encode(&m).unwrap();
            assert_eq!(decode::<Down>(&bytes).unwrap(), m);
        }
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        assert!(decode::<Up>(&[0xff, 0xff, 0xff]).is_err());
        assert!(decode::<Up>(&[]).is_err());
    }
}
