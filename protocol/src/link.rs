//! The set of channels between the coordinator and each participant, seen from either side.
//!
//! | channel (`cosim/<run>/…`) | payload | direction |
//! |---|---|---|
//! | `<role>/ctl/up`, `<role>/ctl/down` | bincode [`Up`] / [`Down`] | participant → C / C → participant |
//! | `<role>/bell` | event | C wakes the participant |
//! | `coordinator/bell` | event (id = role code; heartbeat: 16 + role code) | participants wake C |
//! | `structure/segments` | [`ElementSegment`] | structure → C, once per window (state t_n) |
//! | `fluid/points` | [`SamplePoint`] | C → fluid |
//! | `fluid/samples` | [`Sample`] | fluid → C, same order as the points |
//! | `structure/loads` | [`PointLoad`] | C → structure |
//! | `fluid/reactions` | [`PointReaction`] | C → fluid (also the fluid's "advance" signal) |
//! | `<role>/probes` | `f64` | participant → C, after each window |
//! | `fluid/snapshot`, `structure/snapshot` | [`ParticleRecord`] / [`BeamRecord`] | participant → C, at the output interval |

use iceoryx2::prelude::*;

use crate::ProtocolError;
use crate::channel::{
    Bell, ControlIn, ControlOut, Doorbell, Inbox, Ipc, Outbox, Record, Services, Side,
};
use crate::control::{Down, Role, Up};
use crate::naming::RunId;
use crate::wire::{
    BeamRecord, ElementSegment, ParticleRecord, PointLoad, PointReaction, Sample, SamplePoint,
};

/// Channel names of one role, fixed at compile time.
struct Names {
    ctl_up: &'static str,
    ctl_down: &'static str,
    bell: &'static str,
    probes: &'static str,
    snapshot: &'static str,
}

const FLUID: Names = Names {
    ctl_up: "fluid/ctl/up",
    ctl_down: "fluid/ctl/down",
    bell: "fluid/bell",
    probes: "fluid/probes",
    snapshot: "fluid/snapshot",
};
const STRUCTURE: Names = Names {
    ctl_up: "structure/ctl/up",
    ctl_down: "structure/ctl/down",
    bell: "structure/bell",
    probes: "structure/probes",
    snapshot: "structure/snapshot",
};
const COORDINATOR_BELL: &str = "coordinator/bell";
const POINTS: &str = "fluid/points";
const SAMPLES: &str = "fluid/samples";
const REACTIONS: &str = "fluid/reactions";
const SEGMENTS: &str = "structure/segments";
const LOADS: &str = "structure/loads";

fn names(role: Role) -> &'static Names {
    match role {
        Role::Fluid => &FLUID,
        Role::Structure => &STRUCTURE,
    }
}

/// Creates the coordinator's node for a run.
pub fn coordinator_node(run: &RunId) -> Result<Node<Ipc>, ProtocolError> {
    node(run, "coordinator")
}

/// Creates a participant's node for a run.
pub fn participant_node(run: &RunId, role: Role) -> Result<Node<Ipc>, ProtocolError> {
    node(run, role.name())
}

/// Creates the node of a participant's heartbeat thread (protocol minor 2).
pub fn heartbeat_node(run: &RunId, role: Role) -> Result<Node<Ipc>, ProtocolError> {
    node(run, &format!("{role}-heartbeat"))
}

fn node(run: &RunId, who: &str) -> Result<Node<Ipc>, ProtocolError> {
    let config = run.iceoryx_config()?;
    let name = NodeName::new(&format!("{who}/{run}"))
        .map_err(|e| ProtocolError::Setup(format!("node name: {e:?}")))?;
    let node = NodeBuilder::new()
        .config(&config)
        .name(&name)
        // Signals are handled by our own code (the coordinator forwards Ctrl-C as a shutdown).
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .map_err(|e| ProtocolError::Setup(format!("node: {e:?}")))?;
    // iceoryx2 opens the prefix's node counter to every user and the node's folder to the
    // group; nothing of a run is anyone else's business.
    let _ = crate::naming::restrict_run_files(run);
    Ok(node)
}

/// The coordinator's doorbell, rung by every participant.
pub fn coordinator_doorbell(node: &Node<Ipc>, run: &RunId) -> Result<Doorbell, ProtocolError> {
    let at = Services {
        node,
        run,
        side: Side::Create,
    };
    Doorbell::new(at, COORDINATOR_BELL)
}

/// The notifier a participant's heartbeat thread rings the coordinator's bell with (event id
/// [`Role::heartbeat_code`]); opens the bell, retrying until `deadline`.
pub fn heartbeat_bell(
    node: &Node<Ipc>,
    run: &RunId,
    role: Role,
    deadline: std::time::Instant,
) -> Result<Bell, ProtocolError> {
    let at = Services {
        node,
        run,
        side: Side::Open { deadline },
    };
    Bell::new(at, COORDINATOR_BELL, role.heartbeat_code())
}

/// What the coordinator holds for one participant, independent of its role.
pub struct CoordinatorCommon<S: Record> {
    /// Control messages to the participant.
    pub down: ControlOut<Down>,
    /// Control messages from the participant.
    pub up: ControlIn<Up>,
    /// Wakes the participant.
    pub bell: Bell,
    /// Probe values after each window.
    pub probes: Inbox<f64>,
    /// Snapshots at the output interval.
    pub snapshot: Inbox<S>,
}

impl<S: Record> CoordinatorCommon<S> {
    fn create(node: &Node<Ipc>, run: &RunId, role: Role) -> Result<Self, ProtocolError> {
        let at = Services {
            node,
            run,
            side: Side::Create,
        };
        let n = names(role);
        Ok(CoordinatorCommon {
            down: ControlOut::new(at, n.ctl_down)?,
            up: ControlIn::new(at, n.ctl_up)?,
            bell: Bell::new(at, n.bell, 1)?,
            probes: Inbox::new(at, n.probes)?,
            snapshot: Inbox::new(at, n.snapshot)?,
        })
    }
}

/// The coordinator's side of the fluid's channels.
pub struct CoordinatorFluidLink {
    /// Role-independent channels.
    pub common: CoordinatorCommon<ParticleRecord>,
    /// Sample points to the fluid.
    pub points: Outbox<SamplePoint>,
    /// Samples from the fluid.
    pub samples: Inbox<Sample>,
    /// Point reactions to the fluid; sending them tells the fluid to advance.
    pub reactions: Outbox<PointReaction>,
}

impl CoordinatorFluidLink {
    /// Creates every fluid service of the run (before the fluid is started).
    pub fn create(node: &Node<Ipc>, run: &RunId, capacity: usize) -> Result<Self, ProtocolError> {
        let at = Services {
            node,
            run,
            side: Side::Create,
        };
        Ok(CoordinatorFluidLink {
            common: CoordinatorCommon::create(node, run, Role::Fluid)?,
            points: Outbox::new(at, POINTS, capacity)?,
            samples: Inbox::new(at, SAMPLES)?,
            reactions: Outbox::new(at, REACTIONS, capacity)?,
        })
    }
}

/// The coordinator's side of the structure's channels.
pub struct CoordinatorStructureLink {
    /// Role-independent channels.
    pub common: CoordinatorCommon<BeamRecord>,
    /// Element segments from the structure.
    pub segments: Inbox<ElementSegment>,
    /// Point loads to the structure; sending them tells the structure to advance.
    pub loads: Outbox<PointLoad>,
}

impl CoordinatorStructureLink {
    /// Creates every structure service of the run (before the structure is started).
    pub fn create(node: &Node<Ipc>, run: &RunId, capacity: usize) -> Result<Self, ProtocolError> {
        let at = Services {
            node,
            run,
            side: Side::Create,
        };
        Ok(CoordinatorStructureLink {
            common: CoordinatorCommon::create(node, run, Role::Structure)?,
            segments: Inbox::new(at, SEGMENTS)?,
            loads: Outbox::new(at, LOADS, capacity)?,
        })
    }
}

/// What a participant holds, independent of its role.
pub struct ParticipantCommon<S: Record> {
    /// Control messages to the coordinator.
    pub up: ControlOut<Up>,
    /// Control messages from the coordinator.
    pub down: ControlIn<Down>,
    /// Wakes the coordinator.
    pub bell: Bell,
    /// Woken by the coordinator.
    pub doorbell: Doorbell,
    /// Probe values after each window.
    pub probes: Outbox<f64>,
    /// Snapshots at the output interval.
    pub snapshot: Outbox<S>,
}

impl<S: Record> ParticipantCommon<S> {
    fn open(node: &Node<Ipc>, run: &RunId, role: Role, side: Side) -> Result<Self, ProtocolError> {
        let at = Services { node, run, side };
        let n = names(role);
        Ok(ParticipantCommon {
            up: ControlOut::new(at, n.ctl_up)?,
            down: ControlIn::new(at, n.ctl_down)?,
            bell: Bell::new(at, COORDINATOR_BELL, role.event_code())?,
            doorbell: Doorbell::new(at, n.bell)?,
            probes: Outbox::new(at, n.probes, 64)?,
            snapshot: Outbox::new(at, n.snapshot, 1024)?,
        })
    }
}

/// The fluid's side of its channels.
pub struct FluidLink {
    /// Role-independent channels.
    pub common: ParticipantCommon<ParticleRecord>,
    /// Sample points from the coordinator.
    pub points: Inbox<SamplePoint>,
    /// Samples to the coordinator.
    pub samples: Outbox<Sample>,
    /// Point reactions from the coordinator.
    pub reactions: Inbox<PointReaction>,
}

impl FluidLink {
    /// Opens the fluid's services (created by the coordinator), waiting until `side`'s deadline.
    pub fn open(node: &Node<Ipc>, run: &RunId, side: Side) -> Result<Self, ProtocolError> {
        let at = Services { node, run, side };
        Ok(FluidLink {
            common: ParticipantCommon::open(node, run, Role::Fluid, side)?,
            points: Inbox::new(at, POINTS)?,
            samples: Outbox::new(at, SAMPLES, 1024)?,
            reactions: Inbox::new(at, REACTIONS)?,
        })
    }
}

/// The structure's side of its channels.
pub struct StructureLink {
    /// Role-independent channels.
    pub common: ParticipantCommon<BeamRecord>,
    /// Element segments to the coordinator.
    pub segments: Outbox<ElementSegment>,
    /// Point loads from the coordinator.
    pub loads: Inbox<PointLoad>,
}

impl StructureLink {
    /// Opens the structure's services (created by the coordinator).
    pub fn open(node: &Node<Ipc>, run: &RunId, side: Side) -> Result<Self, ProtocolError> {
        let at = Services { node, run, side };
        Ok(StructureLink {
            common: ParticipantCommon::open(node, run, Role::Structure, side)?,
            segments: Outbox::new(at, SEGMENTS, 256)?,
            loads: Inbox::new(at, LOADS)?,
        })
    }
}
