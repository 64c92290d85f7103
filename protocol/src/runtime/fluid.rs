//! The fluid participant's loop.
//!
//! Per window n the fluid receives either sample points (answered from the state at t_n) or the
//! point reactions, which also mean "advance to t_n+1". A fluid-only run gets no points.

use std::process::ExitCode;
use std::time::Instant;

use super::serve::{Exit, Incoming, Publisher, Session, note_shutdown, run_participant};
use super::{Participant, SolverError, StepReport, Window};
use crate::control::{ReactionKernel, ReactionSpreading, Up};
use crate::link::FluidLink;
use crate::wire::{ParticleRecord, PointReaction, Sample, SamplePoint, StepHeader};

/// What a fluid solver implements, besides [`Participant`], to take part in a run.
pub trait FluidSolver: Participant {
    /// The kernel with which [`FluidSolver::advance`] spreads each point reaction (paper
    /// eq. (24)), or `None` if the reactions do not change the flow that is sampled (a
    /// prescribed flow). The coupling's undisturbed-velocity estimate is built from it.
    fn reaction_kernel(&self) -> Option<ReactionKernel>;

    /// Velocity and λ_min at `points`, from the current state (t_n); `out` gets one per point.
    fn sample(&mut self, points: &[SamplePoint], out: &mut Vec<Sample>) -> Result<(), SolverError>;

    /// Applies the point reactions (paper eq. (24)) and advances t_n -> t_n+1.
    fn advance(
        &mut self,
        window: &Window,
        reactions: &[PointReaction],
    ) -> Result<StepReport, SolverError>;

    /// The current particles, for VTU output.
    fn snapshot(&self, out: &mut Vec<ParticleRecord>);
}

/// Runs a fluid participant: call it from `main` and return its exit code.
pub fn run_fluid<S: FluidSolver>() -> ExitCode {
    run_participant(S::NAME, S::check, serve::<S>)
}

fn serve<S: FluidSolver>(run: crate::naming::RunId) -> Result<(), Exit> {
    let (session, mut solver) = Session::<FluidLink>::join::<S>(run)?;
    let conn = &session.conn;
    let mut out = Publisher::new(&session, &solver);
    out.initial_snapshot(|r| solver.snapshot(r))?;
    conn.send_up(&Up::ReactionSpreading(ReactionSpreading {
        kernel: solver.reaction_kernel(),
    }))?;
    out.ready(&solver)?;

    enum Work {
        Points(StepHeader),
        Reactions(StepHeader),
    }
    let faults = crate::fault::requested();
    let mut points = Vec::new();
    let mut samples = Vec::new();
    let mut reactions = Vec::new();
    let mut sample_s = 0.0;
    loop {
        let work = conn.wait_for_work("points or reactions", |c| {
            if let Some(h) = c.link.points.receive_into(&mut points)? {
                return Ok(Some(Work::Points(h)));
            }
            Ok(c.link
                .reactions
                .receive_into(&mut reactions)?
                .map(Work::Reactions))
        })?;
        match work {
            Incoming::Shutdown(reason) => {
                note_shutdown(S::NAME, &reason);
                return Ok(());
            }
            Incoming::Checkpoint(request) => out.checkpoint(&solver, &request)?,
            Incoming::Data(Work::Points(h)) => {
                let step = out.step;
                conn.check_header("fluid/points", &h, step)?;
                let started = Instant::now();
                samples.clear();
                solver
                    .sample(&points, &mut samples)
                    .map_err(|e| conn.fail(Some(step), &e))?;
                if samples.len() != points.len() {
                    return Err(conn.fail(
                        Some(step),
                        &SolverError::protocol(format!(
                            "the solver answered {} samples for {} points",
                            samples.len(),
                            points.len()
                        )),
                    ));
                }
                if crate::fault::armed(&faults, crate::fault::FaultKind::SampleNan, step)
                    && let Some(s) = samples.first_mut()
                {
                    s.velocity_m_s[0] = f64::NAN;
                }
                sample_s += started.elapsed().as_secs_f64();
                out.send(&conn.link.samples, &samples, Some(step))?;
                conn.ring()?;
            }
            Incoming::Data(Work::Reactions(h)) => {
                let advanced =
                    out.advance("fluid/reactions", &h, |w| solver.advance(w, &reactions))?;
                out.publish(&solver, |r| solver.snapshot(r))?;
                out.done(advanced, sample_s)?;
                sample_s = 0.0;
            }
        }
    }
}
