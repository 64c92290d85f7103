//! Typed iceoryx2 channels: zero-copy slices with a [`StepHeader`], control messages as bytes,
//! and the event services that wake the receivers.
//!
//! Every service is created by the coordinator before it starts the participants and opened by
//! the participants; both sides pass through the same `*_service` function here, so their
//! quality-of-service settings always match. The run is lock-step, so a subscriber never holds
//! more than a couple of samples: small buffers keep the preallocated shared memory small
//! (see cosim-iceoryx2.md §3.8 for the formula).

use std::fmt::Debug;
use std::marker::PhantomData;
use std::time::{Duration, Instant};

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::event::PortFactory as EventFactory;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;
use serde::{Deserialize, Serialize};

use crate::ProtocolError;
use crate::control;
use crate::naming::RunId;
use crate::wire::StepHeader;

/// The iceoryx2 service flavour used everywhere (inter-process, single-threaded ports).
pub type Ipc = ipc::Service;

/// Event id with which iceoryx2 wakes a listener when a dead notifier's node is cleaned up.
pub const EVENT_PEER_DEAD: usize = 250;
/// Event id with which iceoryx2 wakes a listener when a notifier is dropped in an orderly way.
pub const EVENT_PEER_LEFT: usize = 249;
/// Largest event id in use.
const EVENT_ID_MAX: usize = 255;

/// What a data-plane record must be: a fixed-layout, copyable, shareable type.
pub trait Record: Debug + ZeroCopySend + Copy + 'static {}
impl<T: Debug + ZeroCopySend + Copy + 'static> Record for T {}

/// Samples a subscriber may queue; the lock-step protocol needs at most two.
const BUFFER: usize = 4;

/// Whether this side creates the service (coordinator) or opens it (participant).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Create the service; fails if it already exists (a run id collision is loud).
    Create,
    /// Open the service, retrying until it exists or the deadline passes.
    Open {
        /// When to give up.
        deadline: Instant,
    },
}

/// The run's services as one side sees them: the node its ports live on, the run, and whether
/// this side creates the services or opens them. Every channel is `cosim/<run>/<channel>`.
#[derive(Clone, Copy)]
pub struct Services<'a> {
    /// The node the ports are made on.
    pub node: &'a Node<Ipc>,
    /// The run.
    pub run: &'a RunId,
    /// Create or open.
    pub side: Side,
}

fn setup_err(what: &str, e: impl Debug) -> ProtocolError {
    ProtocolError::Setup(format!("{what}: {e:?}"))
}

/// Retries `attempt` until it succeeds or the deadline passes (the owner may not be up yet).
fn open_with_retry<T, E: Debug>(
    what: &str,
    deadline: Instant,
    mut attempt: impl FnMut() -> Result<T, E>,
) -> Result<T, ProtocolError> {
    loop {
        match attempt() {
            Ok(v) => return Ok(v),
            Err(e) if Instant::now() >= deadline => return Err(setup_err(what, e)),
            Err(_) => std::thread::sleep(Duration::from_millis(5)),
        }
    }
}

/// The user header of a pub/sub service: it may carry the slice length for a check.
pub trait Header: Debug + ZeroCopySend + Copy + Default + 'static {
    /// The item count the header announces, if it carries one.
    fn item_count(&self) -> Option<u64>;
    /// Records the item count (no-op for headers without one).
    fn set_item_count(&mut self, n: u64);
}

impl Header for StepHeader {
    fn item_count(&self) -> Option<u64> {
        Some(self.n_items)
    }
    fn set_item_count(&mut self, n: u64) {
        self.n_items = n;
    }
}

impl Header for () {
    fn item_count(&self) -> Option<u64> {
        None
    }
    fn set_item_count(&mut self, _n: u64) {}
}

/// Quality of service of a pub/sub service.
#[derive(Clone, Copy)]
enum Qos {
    /// Data plane: a lock-step run never queues more than a couple of samples.
    Data,
    /// Control plane: a few messages may queue (hello and ready at start-up); never drop one.
    Control,
}

/// Creates the service (coordinator) or opens it, retrying until the deadline (participant).
fn establish<F, E1: Debug, E2: Debug>(
    channel: &str,
    side: Side,
    create: impl FnOnce() -> Result<F, E1>,
    open: impl FnMut() -> Result<F, E2>,
) -> Result<F, ProtocolError> {
    match side {
        Side::Create => create().map_err(|e| setup_err(channel, e)),
        Side::Open { deadline } => open_with_retry(channel, deadline, open),
    }
}

/// Opens or creates the pub/sub service `cosim/<run>/<channel>` carrying `[T]` slices with a
/// user header `H`.
fn pubsub_service<T: Debug + ZeroCopySend + 'static, H: Header>(
    at: Services<'_>,
    channel: &str,
    qos: Qos,
) -> Result<PubSubFactory<Ipc, [T], H>, ProtocolError> {
    let name = at.run.service(channel)?;
    let (buffer, overflow) = match qos {
        Qos::Data => (BUFFER, true),
        Qos::Control => (16, false),
    };
    let build = || {
        at.node
            .service_builder(&name)
            .publish_subscribe::<[T]>()
            .user_header::<H>()
            .max_publishers(1)
            .max_subscribers(1)
            .subscriber_max_buffer_size(buffer)
            .subscriber_max_borrowed_samples(1)
            .enable_safe_overflow(overflow)
            .history_size(0)
    };
    establish(channel, at.side, || build().create(), || build().open())
}

/// Opens or creates an event service. Dead and dropped notifiers wake the listener.
fn event_service(at: Services<'_>, channel: &str) -> Result<EventFactory<Ipc>, ProtocolError> {
    let name = at.run.service(channel)?;
    let build = || {
        at.node
            .service_builder(&name)
            .event()
            .max_notifiers(4)
            .max_listeners(1)
            .event_id_max_value(EVENT_ID_MAX)
            .notifier_dead_event(EventId::new(EVENT_PEER_DEAD))
            .notifier_dropped_event(EventId::new(EVENT_PEER_LEFT))
            .disable_notifier_created_event()
    };
    establish(channel, at.side, || build().create(), || build().open())
}

/// Sending end of a channel of `[T]` slices with header `H`.
pub struct Outbox<T: Record, H: Header = StepHeader> {
    publisher: Publisher<Ipc, [T], H>,
    name: &'static str,
}

impl<T: Record> Outbox<T> {
    /// Creates the publisher on the data channel `cosim/<run>/<channel>`, sized for
    /// `initial_len` items; longer slices grow the shared segment (power-of-two steps), e.g. when
    /// fracture adds elements.
    pub fn new(
        at: Services<'_>,
        channel: &'static str,
        initial_len: usize,
    ) -> Result<Self, ProtocolError> {
        Self::with_qos(at, channel, initial_len, Qos::Data)
    }
}

impl<T: Record, H: Header> Outbox<T, H> {
    fn with_qos(
        at: Services<'_>,
        channel: &'static str,
        initial_len: usize,
        qos: Qos,
    ) -> Result<Self, ProtocolError> {
        let service = pubsub_service::<T, H>(at, channel, qos)?;
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(initial_len.max(1))
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .max_loaned_samples(1)
            .create()
            .map_err(|e| setup_err(channel, e))?;
        Ok(Outbox {
            publisher,
            name: channel,
        })
    }

    /// Publishes `items` with `header` (its item count is set here).
    pub fn send(&self, mut header: H, items: &[T]) -> Result<(), ProtocolError> {
        header.set_item_count(items.len() as u64);
        let mut sample = self
            .publisher
            .loan_slice_uninit(items.len())
            .map_err(|e| ProtocolError::Transport(format!("{}: loan: {e:?}", self.name)))?;
        *sample.user_header_mut() = header;
        let sample = sample.write_from_slice(items);
        let _ = sample
            .send()
            .map_err(|e| ProtocolError::Transport(format!("{}: send: {e:?}", self.name)))?;
        Ok(())
    }
}

/// Receiving end of a channel of `[T]` slices with header `H`.
pub struct Inbox<T: Record, H: Header = StepHeader> {
    subscriber: Subscriber<Ipc, [T], H>,
    name: &'static str,
}

impl<T: Record> Inbox<T> {
    /// Creates the subscriber on the data channel `cosim/<run>/<channel>`.
    pub fn new(at: Services<'_>, channel: &'static str) -> Result<Self, ProtocolError> {
        Self::with_qos(at, channel, Qos::Data)
    }
}

impl<T: Record, H: Header> Inbox<T, H> {
    fn with_qos(at: Services<'_>, channel: &'static str, qos: Qos) -> Result<Self, ProtocolError> {
        let service = pubsub_service::<T, H>(at, channel, qos)?;
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(|e| setup_err(channel, e))?;
        Ok(Inbox {
            subscriber,
            name: channel,
        })
    }

    /// Takes the oldest queued sample, copying its items into `out` (cleared first).
    ///
    /// Checks that the header's item count (if it has one) matches the slice; returns `None` if
    /// nothing is queued.
    pub fn receive_into(&self, out: &mut Vec<T>) -> Result<Option<H>, ProtocolError> {
        let Some(sample) = self
            .subscriber
            .receive()
            .map_err(|e| ProtocolError::Transport(format!("{}: receive: {e:?}", self.name)))?
        else {
            return Ok(None);
        };
        let header = *sample.user_header();
        let payload = sample.payload();
        if let Some(n) = header.item_count()
            && n != payload.len() as u64
        {
            return Err(ProtocolError::Mismatch(format!(
                "{}: header says {n} items, slice has {}",
                self.name,
                payload.len()
            )));
        }
        out.clear();
        out.extend_from_slice(payload);
        Ok(Some(header))
    }

    /// Channel name, for messages.
    pub fn name(&self) -> &'static str {
        self.name
    }
}

/// Sending end of a control channel: bincode messages as byte slices.
pub struct ControlOut<M> {
    bytes: Outbox<u8, ()>,
    _message: PhantomData<fn(M)>,
}

impl<M: Serialize> ControlOut<M> {
    /// Creates the publisher on `cosim/<run>/<channel>`.
    pub fn new(at: Services<'_>, channel: &'static str) -> Result<Self, ProtocolError> {
        Ok(ControlOut {
            bytes: Outbox::with_qos(at, channel, 4096, Qos::Control)?,
            _message: PhantomData,
        })
    }

    /// Encodes and sends one message.
    pub fn send(&self, message: &M) -> Result<(), ProtocolError> {
        self.bytes.send((), &control::encode(message)?)
    }
}

/// Receiving end of a control channel.
pub struct ControlIn<M> {
    bytes: Inbox<u8, ()>,
    buffer: std::cell::RefCell<Vec<u8>>,
    _message: PhantomData<fn() -> M>,
}

impl<M: for<'de> Deserialize<'de>> ControlIn<M> {
    /// Creates the subscriber on `cosim/<run>/<channel>`.
    pub fn new(at: Services<'_>, channel: &'static str) -> Result<Self, ProtocolError> {
        Ok(ControlIn {
            bytes: Inbox::with_qos(at, channel, Qos::Control)?,
            buffer: std::cell::RefCell::new(Vec::new()),
            _message: PhantomData,
        })
    }

    /// Takes and decodes the oldest queued message, if any.
    pub fn receive(&self) -> Result<Option<M>, ProtocolError> {
        let mut buffer = self.buffer.borrow_mut();
        match self.bytes.receive_into(&mut buffer)? {
            None => Ok(None),
            Some(()) => control::decode(&buffer).map(Some),
        }
    }
}

/// Wakes the other side (a notifier on an event service).
pub struct Bell {
    notifier: Notifier<Ipc>,
    code: usize,
}

impl Bell {
    /// Creates a notifier on `cosim/<run>/<channel>` that rings with event id `code`.
    pub fn new(at: Services<'_>, channel: &'static str, code: u64) -> Result<Self, ProtocolError> {
        let service = event_service(at, channel)?;
        let notifier = service
            .notifier_builder()
            .create()
            .map_err(|e| setup_err(channel, e))?;
        Ok(Bell {
            notifier,
            code: code as usize,
        })
    }

    /// Rings (never blocks).
    pub fn ring(&self) -> Result<(), ProtocolError> {
        let _ = self
            .notifier
            .notify_with_custom_event_id(EventId::new(self.code))
            .map_err(|e| ProtocolError::Transport(format!("notify: {e:?}")))?;
        Ok(())
    }
}

/// What woke a [`Doorbell`] wait.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Wake {
    /// At least one ordinary notification arrived.
    pub rung: bool,
    /// A notifier's node died and was cleaned up.
    pub peer_dead: bool,
    /// A notifier was dropped (its owner is shutting down).
    pub peer_left: bool,
    /// The roles whose heartbeat arrived (protocol minor 2).
    pub heartbeats: Vec<crate::control::Role>,
}

/// Listening end of an event service: blocks in the kernel until rung or timed out.
pub struct Doorbell {
    listener: Listener<Ipc>,
}

impl Doorbell {
    /// Creates the listener on `cosim/<run>/<channel>`.
    pub fn new(at: Services<'_>, channel: &'static str) -> Result<Self, ProtocolError> {
        let service = event_service(at, channel)?;
        let listener = service
            .listener_builder()
            .create()
            .map_err(|e| setup_err(channel, e))?;
        Ok(Doorbell { listener })
    }

    /// Waits at most `timeout` for notifications and consumes all that are pending.
    ///
    /// A signal that arrives during the wait (Ctrl-C, SIGTERM) ends it early like a timeout: the
    /// caller's loop then sees its interrupt flag and shuts down in order. Treating it as a
    /// transport failure made an interrupted run exit 1 instead of 130.
    pub fn wait(&self, timeout: Duration) -> Result<Wake, ProtocolError> {
        let mut wake = Wake::default();
        let result = self.listener.timed_wait(
            |activation| match activation.id.as_value() {
                EVENT_PEER_DEAD => wake.peer_dead = true,
                EVENT_PEER_LEFT => wake.peer_left = true,
                id => match control::Role::of_heartbeat(id as u64) {
                    Some(role) if !wake.heartbeats.contains(&role) => wake.heartbeats.push(role),
                    Some(_) => {}
                    None => wake.rung = true,
                },
            },
            timeout,
        );
        match result {
            Ok(_) | Err(ListenerWaitError::InterruptSignal) => Ok(wake),
            Err(e) => Err(ProtocolError::Transport(format!("wait: {e:?}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::{coordinator_doorbell, coordinator_node};
    use crate::naming::RunId;

    extern "C" fn ignore(_: libc::c_int) {}

    /// A signal delivered while the doorbell sleeps in the kernel ends the wait without an
    /// error, so the caller can check its interrupt flag (the CI saw Ctrl-C reported as a
    /// transport failure, exit 1 instead of 130).
    #[test]
    fn a_signal_during_the_wait_is_a_wakeup_not_an_error() {
        let run = RunId::generate();
        let node = coordinator_node(&run).unwrap();
        let bell = coordinator_doorbell(&node, &run).unwrap();
        // SAFETY: installs a handler that does nothing, without SA_RESTART, so the signal
        // interrupts the blocking wait with EINTR.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = ignore as *const () as usize;
            libc::sigemptyset(&mut action.sa_mask);
            action.sa_flags = 0;
            assert_eq!(
                libc::sigaction(libc::SIGUSR1, &action, std::ptr::null_mut()),
                0
            );
        }
        // SAFETY: pthread_self has no preconditions.
        let me = unsafe { libc::pthread_self() } as usize;
        let poker = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(100));
            // SAFETY: the waiting thread is alive until this thread is joined.
            unsafe { libc::pthread_kill(me as libc::pthread_t, libc::SIGUSR1) };
        });
        let start = Instant::now();
        let wake = bell.wait(Duration::from_secs(5));
        poker.join().unwrap();
        let wake = wake.expect("a signal must not fail the wait");
        assert!(!wake.rung && !wake.peer_dead && !wake.peer_left);
        assert!(
            start.elapsed() < Duration::from_secs(4),
            "the signal did not end the wait early ({:?})",
            start.elapsed()
        );
    }
}
