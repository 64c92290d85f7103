//! The structure participant's loop.
//!
//! The structure publishes its element segments at t_n, then waits for the point loads of window
//! n, which also mean "advance to t_n+1"; after advancing it publishes the segments at t_n+1.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use super::serve::{Exit, Incoming, Session, note_shutdown, run_participant};
use super::{CheckError, Setup, SolverError, StepReport, Window};
use crate::case::Case;
use crate::control::{Done, Ready, Up};
use crate::link::StructureLink;
use crate::wire::{BeamRecord, ElementSegment, PointLoad, StepHeader};

/// What a structure solver implements to take part in a run.
pub trait StructureSolver: Sized {
    /// Solver name for the handshake, e.g. `structure-proc (ASI-Gauss)`.
    const NAME: &'static str;
    /// Solver version.
    const VERSION: &'static str;

    /// Checks a case for this solver without side effects (`--check`).
    fn check(case: &Case, case_dir: &Path) -> Vec<CheckError>;

    /// Builds the initial state at t = 0.
    fn start(setup: &Setup) -> Result<Self, SolverError>;

    /// Probe column names, in the order [`StructureSolver::probes`] fills them.
    fn probe_names(&self) -> Vec<String>;

    /// Probe values at the current time.
    fn probes(&self, out: &mut Vec<f64>);

    /// Counts for the run summary, e.g. `("elements", n)`.
    fn counts(&self) -> Vec<(String, u64)>;

    /// The current element segments (`out` is cleared first); returns the topology epoch.
    fn segments(&self, out: &mut Vec<ElementSegment>) -> u64;

    /// Applies the point loads of the window (paper eqs. (22)–(23)) and advances t_n -> t_n+1.
    fn advance(&mut self, window: &Window, loads: &[PointLoad]) -> Result<StepReport, SolverError>;

    /// The current elements, for VTU output.
    fn snapshot(&self, out: &mut Vec<BeamRecord>);
}

/// Runs a structure participant: call it from `main` and return its exit code.
pub fn run_structure<S: StructureSolver>() -> ExitCode {
    run_participant(S::NAME, S::check, serve::<S>)
}

fn serve<S: StructureSolver>(run: crate::naming::RunId) -> Result<(), Exit> {
    let session = Session::<StructureLink>::connect(run, S::NAME, S::VERSION)?;
    let conn = &session.conn;
    let mut solver = S::start(&session.setup).map_err(|e| conn.fail(None, &e))?;
    let tag = conn.run.tag();
    let dt = session.setup.dt_s;
    let header = |step: u64, epoch: u64| StepHeader {
        run_tag: tag,
        step,
        time_s: step as f64 * dt,
        dt_s: dt,
        topology_epoch: epoch,
        n_items: 0,
    };
    let wire = |step: Option<u64>| {
        move |e: crate::ProtocolError| conn.fail(step, &SolverError::protocol(e.to_string()))
    };

    let mut segments = Vec::new();
    let mut records = Vec::new();
    let mut probes = Vec::new();
    solver.probes(&mut probes);
    let epoch = solver.segments(&mut segments);
    conn.link
        .segments
        .send(header(0, epoch), &segments)
        .map_err(wire(None))?;
    if session.snapshot_due(0) {
        solver.snapshot(&mut records);
        conn.link
            .common
            .snapshot
            .send(header(0, epoch), &records)
            .map_err(wire(None))?;
    }
    conn.send_up(&Up::Ready(Ready {
        probe_names: solver.probe_names(),
        initial_probes: probes.clone(),
        counts: solver.counts(),
    }))?;

    let mut loads = Vec::new();
    let mut step = 0_u64;
    loop {
        let work = conn.wait_for_work("loads", |c| c.link.loads.receive_into(&mut loads))?;
        let h = match work {
            Incoming::Shutdown(reason) => {
                note_shutdown(S::NAME, &reason);
                return Ok(());
            }
            Incoming::Data(h) => h,
        };
        conn.check_header("structure/loads", &h, step)?;
        let window = Window {
            step,
            time_s: h.time_s,
            dt_s: h.dt_s,
        };
        let started = Instant::now();
        let report = solver
            .advance(&window, &loads)
            .map_err(|e| conn.fail(Some(step), &e))?;
        let advance_s = started.elapsed().as_secs_f64();
        let reporting = Instant::now();
        step += 1;
        solver.probes(&mut probes);
        let epoch = solver.segments(&mut segments);
        conn.link
            .common
            .probes
            .send(header(step, epoch), &probes)
            .map_err(wire(Some(step)))?;
        if session.snapshot_due(step) {
            solver.snapshot(&mut records);
            conn.link
                .common
                .snapshot
                .send(header(step, epoch), &records)
                .map_err(wire(Some(step)))?;
        }
        conn.link
            .segments
            .send(header(step, epoch), &segments)
            .map_err(wire(Some(step)))?;
        conn.send_up(&Up::Done(Done {
            step: step - 1,
            advance_s,
            sample_s: 0.0,
            report_s: reporting.elapsed().as_secs_f64(),
            stats: report.stats,
            events: report.events,
        }))?;
    }
}
