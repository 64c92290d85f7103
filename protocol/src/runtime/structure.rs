//! The structure participant's loop.
//!
//! The structure publishes its element segments at t_n, then waits for the point loads of window
//! n, which also mean "advance to t_n+1"; after advancing it publishes the segments at t_n+1.

use std::process::ExitCode;

use super::serve::{Exit, Incoming, Publisher, Session, note_shutdown, run_participant};
use super::{Participant, SolverError, StepReport, Window};
use crate::link::StructureLink;
use crate::wire::{BeamRecord, ElementSegment, PointLoad};

/// What a structure solver implements, besides [`Participant`], to take part in a run.
pub trait StructureSolver: Participant {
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
    let (session, mut solver) = Session::<StructureLink>::join::<S>(run)?;
    let conn = &session.conn;
    let mut out = Publisher::new(&session, &solver);
    let mut segments = Vec::new();
    out.epoch = solver.segments(&mut segments);
    out.send(&conn.link.segments, &segments, None)?;
    out.initial_snapshot(|r| solver.snapshot(r))?;
    out.ready(&solver)?;

    let mut loads = Vec::new();
    loop {
        let work = conn.wait_for_work("loads", |c| c.link.loads.receive_into(&mut loads))?;
        let h = match work {
            Incoming::Shutdown(reason) => {
                note_shutdown(S::NAME, &reason);
                return Ok(());
            }
            Incoming::Checkpoint(request) => {
                out.checkpoint(&solver, &request)?;
                continue;
            }
            Incoming::Data(h) => h,
        };
        let advanced = out.advance("structure/loads", &h, |w| solver.advance(w, &loads))?;
        out.epoch = solver.segments(&mut segments);
        out.publish(&solver, |r| solver.snapshot(r))?;
        out.send(&conn.link.segments, &segments, Some(out.step))?;
        out.done(advanced, 0.0)?;
    }
}
