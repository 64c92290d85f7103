//! The participants as the coordinator sees them: their processes, their channels, and waiting
//! for them with deadlines, liveness checks and Ctrl-C.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::process::{Child, ExitStatus};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use protocol::Role;
use protocol::channel::Doorbell;
use protocol::control::{Down, Up};
use protocol::link::{CoordinatorFluidLink, CoordinatorStructureLink};
use protocol::process::{process_stopped, signal_name};
use std::os::unix::process::ExitStatusExt;

use super::deadline::Pace;
use crate::launch::ParticipantSpec;

/// Longest single sleep in a wait, so liveness and Ctrl-C are noticed quickly.
const WAIT_SLICE: Duration = Duration::from_millis(100);
/// A pass through the wait loop that took longer than this (ten sleeps) means that the
/// coordinator itself was not running.
const OWN_STALL: Duration = Duration::from_secs(1);

/// Why the run stopped early.
#[derive(Debug, Clone)]
pub struct Stop {
    /// Who: a participant (`fluid participant fluid-proc`), `coordinator` or `user`.
    pub who: String,
    /// Why.
    pub reason: String,
    /// Whether the user interrupted the run.
    pub interrupted: bool,
}

impl Stop {
    /// A failure of the coordinator itself (I/O, coupling model …).
    pub fn coordinator(reason: impl Into<String>) -> Stop {
        Stop {
            who: "coordinator".into(),
            reason: reason.into(),
            interrupted: false,
        }
    }
}

/// One participant process.
pub struct Peer {
    /// Its role.
    pub role: Role,
    /// What was started.
    pub spec: ParticipantSpec,
    /// The process.
    pub child: Child,
    /// Its log file.
    pub log: PathBuf,
    /// Messages received and not yet consumed.
    pub queue: VecDeque<Up>,
    /// Exit status once it has ended.
    pub exit: Option<ExitStatus>,
    /// Name and version from its hello.
    pub reported: String,
    /// When the coordinator last heard from it (a message or a heartbeat).
    pub heard: Option<Instant>,
    /// Whether it sends heartbeats (one has arrived: protocol minor 2).
    pub beats: bool,
}

impl Peer {
    /// `fluid participant fluid-proc (pid 123)`.
    pub fn label(&self) -> String {
        format!(
            "{} participant {} (pid {})",
            self.role,
            self.spec.solver,
            self.child.id()
        )
    }

    /// Whether its process has ended (reaps it).
    pub fn poll_exit(&mut self) -> Option<ExitStatus> {
        if self.exit.is_none()
            && let Ok(Some(status)) = self.child.try_wait()
        {
            self.exit = Some(status);
        }
        self.exit
    }

    /// Sends SIGKILL and reaps.
    pub fn kill(&mut self) {
        if self.poll_exit().is_none() {
            let _ = self.child.kill();
            if let Ok(status) = self.child.wait() {
                self.exit = Some(status);
            }
        }
    }
}

/// Describes an exit status: `exited with status 1`, `was killed by signal 9 (SIGKILL)`.
pub fn describe_exit(status: &ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exited with status {code}"),
        (None, Some(sig)) => format!("was killed by signal {sig} ({})", signal_name(sig)),
        _ => "ended".into(),
    }
}

/// The fluid peer and its channels.
pub struct FluidPeer {
    /// Process.
    pub peer: Peer,
    /// Channels.
    pub link: CoordinatorFluidLink,
}

/// The structure peer and its channels.
pub struct StructurePeer {
    /// Process.
    pub peer: Peer,
    /// Channels.
    pub link: CoordinatorStructureLink,
}

/// All participants of the run and the coordinator's doorbell.
pub struct Fleet {
    /// The fluid, if the case has one.
    pub fluid: Option<FluidPeer>,
    /// The structure, if the case has one.
    pub structure: Option<StructurePeer>,
    /// Rung by every participant.
    pub doorbell: Doorbell,
    /// Set by the Ctrl-C handler.
    pub interrupted: Arc<AtomicBool>,
    /// The pace of the run, for the hang rule.
    pub pace: Pace,
}

impl Fleet {
    /// The peers, fluid first.
    pub fn peers_mut(&mut self) -> Vec<&mut Peer> {
        let mut v = Vec::new();
        if let Some(f) = &mut self.fluid {
            v.push(&mut f.peer);
        }
        if let Some(s) = &mut self.structure {
            v.push(&mut s.peer);
        }
        v
    }

    /// Moves arrived control messages into the queues; a failure report or a dead process stops
    /// the run, naming the participant.
    pub fn pump(&mut self) -> Result<(), Stop> {
        let mut inbound: Vec<(Role, Vec<Up>)> = Vec::new();
        if let Some(f) = &self.fluid {
            inbound.push((Role::Fluid, drain(&f.link.common.up, &f.peer)?));
        }
        if let Some(s) = &self.structure {
            inbound.push((Role::Structure, drain(&s.link.common.up, &s.peer)?));
        }
        let now = Instant::now();
        for (role, messages) in inbound {
            let peer = self.peer_mut(role);
            if !messages.is_empty() {
                peer.heard = Some(now);
            }
            for m in messages {
                if let Up::Failure(f) = &m {
                    let at = f
                        .step
                        .map(|s| format!(" (its step {s})"))
                        .unwrap_or_default();
                    return Err(Stop {
                        who: peer.label(),
                        reason: format!("reported a {} failure{at}: {}", f.kind, f.message),
                        interrupted: false,
                    });
                }
                peer.queue.push_back(m);
            }
        }
        for peer in self.peers_mut() {
            if let Some(status) = peer.poll_exit() {
                return Err(Stop {
                    who: peer.label(),
                    reason: describe_exit(&status),
                    interrupted: false,
                });
            }
        }
        Ok(())
    }

    /// The label of a role's participant, for messages.
    pub fn label(&mut self, role: Role) -> String {
        self.peer_mut(role).label()
    }

    fn peer_opt(&mut self, role: Role) -> Option<&mut Peer> {
        match role {
            Role::Fluid => self.fluid.as_mut().map(|f| &mut f.peer),
            Role::Structure => self.structure.as_mut().map(|s| &mut s.peer),
        }
    }

    fn peer_mut(&mut self, role: Role) -> &mut Peer {
        match role {
            Role::Fluid => &mut self.fluid.as_mut().expect("fluid peer present").peer,
            Role::Structure => {
                &mut self
                    .structure
                    .as_mut()
                    .expect("structure peer present")
                    .peer
            }
        }
    }

    /// Waits until `poll` yields a value. Sleeps in the kernel between checks; stops the run on a
    /// failure report, a dead participant, Ctrl-C, when `timeout` passes, or when a participant
    /// in `waiting_on` is taken for hung by the hang rule (`deadline`); a deadline names the
    /// participants in `waiting_on` and says if a process is stopped, e.g. by SIGSTOP.
    pub fn wait<T>(
        &mut self,
        what: &str,
        waiting_on: &[Role],
        timeout: Duration,
        mut poll: impl FnMut(&mut Fleet) -> Result<Option<T>, Stop>,
    ) -> Result<T, Stop> {
        let started = Instant::now();
        let mut deadline = started + timeout;
        // Silence counts from the start of the wait at the earliest: the coordinator may have
        // been busy with outputs while heartbeats queued up unread.
        let mut quiet_from = started;
        let mut tick = started;
        loop {
            self.pump()?;
            if let Some(v) = poll(self)? {
                return Ok(v);
            }
            if self.interrupted.load(Ordering::SeqCst) {
                return Err(Stop {
                    who: "user".into(),
                    reason: "interrupted (Ctrl-C or SIGTERM)".into(),
                    interrupted: true,
                });
            }
            let now = Instant::now();
            let gap = now - tick;
            if gap > OWN_STALL {
                // The coordinator itself did not run (Ctrl-Z, starved of CPU): that time counts
                // against nobody.
                deadline += gap;
                quiet_from = now;
                self.pace.forgive(gap);
            }
            tick = now;
            if now >= deadline {
                let (who, note) = self.describe(waiting_on);
                return Err(Stop {
                    who,
                    reason: format!(
                        "did not deliver {what} within {:.1} s{note} (run.step_timeout_s)",
                        timeout.as_secs_f64()
                    ),
                    interrupted: false,
                });
            }
            if let Some(why) = self.hung(waiting_on, now, quiet_from) {
                let (who, note) = self.describe(waiting_on);
                return Err(Stop {
                    who,
                    reason: format!(
                        "did not deliver {what} within {:.1} s{note}: {why}",
                        (now - started).as_secs_f64()
                    ),
                    interrupted: false,
                });
            }
            let wake = self
                .doorbell
                .wait(WAIT_SLICE.min(deadline - now))
                .map_err(|e| Stop::coordinator(format!("waiting: {e}")))?;
            let heard = Instant::now();
            for role in wake.heartbeats {
                if let Some(peer) = self.peer_opt(role) {
                    peer.beats = true;
                    peer.heard = Some(heard);
                }
            }
        }
    }

    /// Why a participant in `waiting_on` is taken for hung at `now`, if one is (the hang rule,
    /// `deadline`): silent for `run.hang_floor_s` with heartbeats, past the pace of the run
    /// without.
    fn hung(&mut self, waiting_on: &[Role], now: Instant, quiet_from: Instant) -> Option<String> {
        let rule = *self.pace.rule();
        let overdue = self.pace.overdue_at();
        for role in waiting_on {
            let peer = self.peer_mut(*role);
            if peer.beats {
                let since = peer.heard.map_or(quiet_from, |h| h.max(quiet_from));
                if now - since >= rule.floor {
                    return Some(format!(
                        "no heartbeat for {:.1} s (run.hang_floor_s)",
                        rule.floor.as_secs_f64()
                    ));
                }
            } else if let Some((at, why)) = overdue
                && now >= at
            {
                return Some(format!(
                    "no heartbeat from it, and the window ran past {:.1} s, the larger of \
                     run.hang_floor_s and run.hang_factor = {} × the slowest window like it \
                     ({:.3} s)",
                    why.limit.as_secs_f64(),
                    why.factor,
                    why.slowest.as_secs_f64()
                ));
            }
        }
        None
    }

    /// The labels of `roles`' participants, and a note if one of their processes is stopped.
    fn describe(&mut self, roles: &[Role]) -> (String, &'static str) {
        let mut who = Vec::new();
        let mut stopped = false;
        for role in roles {
            let peer = self.peer_mut(*role);
            stopped |= process_stopped(peer.child.id());
            who.push(peer.label());
        }
        let note = if stopped {
            " (its process is stopped, e.g. by SIGSTOP)"
        } else {
            ""
        };
        (who.join(" and "), note)
    }

    /// Takes the first queued message of a role that `select` accepts.
    pub fn take<T>(&mut self, role: Role, mut select: impl FnMut(&Up) -> Option<T>) -> Option<T> {
        let peer = self.peer_mut(role);
        let index = peer.queue.iter().position(|m| select(m).is_some())?;
        let m = peer.queue.remove(index)?;
        select(&m)
    }

    /// Sends a control message to a participant and wakes it.
    pub fn send(&self, role: Role, message: &Down) -> Result<(), Stop> {
        let common_send = match role {
            Role::Fluid => self
                .fluid
                .as_ref()
                .map(|f| (&f.link.common.down, &f.link.common.bell)),
            Role::Structure => self
                .structure
                .as_ref()
                .map(|s| (&s.link.common.down, &s.link.common.bell)),
        };
        let Some((down, bell)) = common_send else {
            return Ok(());
        };
        down.send(message)
            .and_then(|()| bell.ring())
            .map_err(|e| Stop::coordinator(format!("sending to the {role}: {e}")))
    }

    /// Tells every live participant to stop, waits up to `grace` for them to exit, then kills
    /// what is left (a stopped or hung process included).
    pub fn shut_down(&mut self, reason: &str, grace: Duration) {
        let message = Down::Shutdown {
            reason: reason.to_string(),
        };
        for role in [Role::Fluid, Role::Structure] {
            let alive = match role {
                Role::Fluid => self.fluid.as_mut().map(|f| f.peer.poll_exit().is_none()),
                Role::Structure => self
                    .structure
                    .as_mut()
                    .map(|s| s.peer.poll_exit().is_none()),
            };
            if alive == Some(true) {
                let _ = self.send(role, &message);
            }
        }
        // A stopped process cannot read its shutdown: no grace for it.
        for peer in self.peers_mut() {
            if process_stopped(peer.child.id()) {
                peer.kill();
            }
        }
        let deadline = Instant::now() + grace;
        while Instant::now() < deadline
            && self.peers_mut().iter_mut().any(|p| p.poll_exit().is_none())
        {
            std::thread::sleep(Duration::from_millis(10));
        }
        for peer in self.peers_mut() {
            peer.kill();
        }
    }
}

/// Reads every queued control message of one participant.
fn drain(up: &protocol::channel::ControlIn<Up>, peer: &Peer) -> Result<Vec<Up>, Stop> {
    let mut out = Vec::new();
    loop {
        match up.receive() {
            Ok(Some(m)) => out.push(m),
            Ok(None) => return Ok(out),
            Err(e) => {
                return Err(Stop {
                    who: peer.label(),
                    reason: format!("sent an unreadable control message: {e}"),
                    interrupted: false,
                });
            }
        }
    }
}
