//! The participant's heartbeat (protocol minor 2): a thread that rings the coordinator's bell
//! with the role's heartbeat id every [`HEARTBEAT_INTERVAL`], from the moment the run's channels
//! are open until the participant exits, whatever the solver is doing.
//!
//! It tells the coordinator that the process is scheduled, so that a window of any length (a
//! 10⁷-particle step, a snapshot, a slow set-up) is never taken for a hang, while a stopped or
//! frozen process falls silent at once: SIGSTOP stops every thread. It says nothing about the
//! solver's progress: a solver caught in an endless loop keeps beating, and only
//! `run.step_timeout_s` ends that.
//!
//! The thread has its own iceoryx2 node (ports of the `ipc` service stay on the thread that made
//! them) and its own notifier on the coordinator's bell. If it cannot open the bell it ends
//! quietly, with a line in the participant's log; the coordinator then judges the participant
//! by the pace of the run, as one of protocol minor < 2.

use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::Instant;

use crate::Role;
use crate::control::HEARTBEAT_INTERVAL;
use crate::link::{heartbeat_bell, heartbeat_node};
use crate::naming::RunId;

/// A running heartbeat; dropping it stops the thread and waits for it.
pub(crate) struct Heartbeat {
    stop: Option<Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl Heartbeat {
    /// Starts beating for `role` in `run`; the bell is opened with retries until `deadline`.
    pub fn start(run: &RunId, role: Role, deadline: Instant, who: &'static str) -> Heartbeat {
        let (stop, stopped) = mpsc::channel::<()>();
        let run = run.clone();
        let thread = std::thread::Builder::new()
            .name("heartbeat".into())
            .spawn(move || {
                if let Err(e) = beat(&run, role, deadline, &stopped) {
                    eprintln!("[{who}] no heartbeat: {e}");
                }
            })
            .map_err(|e| eprintln!("[{who}] no heartbeat: cannot start its thread: {e}"))
            .ok();
        Heartbeat {
            stop: Some(stop),
            thread,
        }
    }

    /// No heartbeat (a test switch: the participant then looks like one of protocol minor < 2).
    pub fn none() -> Heartbeat {
        Heartbeat {
            stop: None,
            thread: None,
        }
    }
}

impl Drop for Heartbeat {
    fn drop(&mut self) {
        // Closing the channel wakes the thread at once.
        drop(self.stop.take());
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The thread: ring, sleep one interval (or until told to stop), again.
fn beat(
    run: &RunId,
    role: Role,
    deadline: Instant,
    stopped: &mpsc::Receiver<()>,
) -> Result<(), crate::ProtocolError> {
    let node = heartbeat_node(run, role)?;
    let bell = heartbeat_bell(&node, run, role, deadline)?;
    loop {
        // A failed ring (the coordinator is gone) is not ours to report: the main thread sees
        // the coordinator's death and ends the process.
        let _ = bell.ring();
        match stopped.recv_timeout(HEARTBEAT_INTERVAL) {
            Err(RecvTimeoutError::Timeout) => {}
            Ok(()) | Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    // The notifier goes before its node.
    drop(bell);
    drop(node);
    Ok(())
}
