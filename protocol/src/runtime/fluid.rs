//! The fluid participant's loop.
//!
//! Per window n the fluid receives either sample points (answered from the state at t_n) or the
//! point reactions, which also mean "advance to t_n+1". A fluid-only run gets no points.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use super::serve::{Exit, Incoming, Session, note_shutdown, run_participant};
use super::{CheckError, Setup, SolverError, StepReport, Window};
use crate::case::Case;
use crate::control::{Done, ReactionKernel, ReactionSpreading, Ready, Up};
use crate::link::FluidLink;
use crate::wire::{ParticleRecord, PointReaction, Sample, SamplePoint, StepHeader};

/// What a fluid solver implements to take part in a run.
pub trait FluidSolver: Sized {
    /// Solver name for the handshake, e.g. `fluid-proc (ISPH)`.
    const NAME: &'static str;
    /// Solver version.
    const VERSION: &'static str;

    /// Checks a case for this solver without side effects (`--check`): options, and whatever the
    /// solver can tell before starting (e.g. a time step above its stability limit).
    fn check(case: &Case, case_dir: &Path) -> Vec<CheckError>;

    /// Builds the initial state at t = 0.
    fn start(setup: &Setup) -> Result<Self, SolverError>;

    /// Probe column names, in the order [`FluidSolver::probes`] fills them.
    fn probe_names(&self) -> Vec<String>;

    /// Probe values at the current time.
    fn probes(&self, out: &mut Vec<f64>);

    /// Counts for the run summary, e.g. `("particles", n)`.
    fn counts(&self) -> Vec<(String, u64)>;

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
    let session = Session::<FluidLink>::connect(run, S::NAME, S::VERSION)?;
    let conn = &session.conn;
    let mut solver = S::start(&session.setup).map_err(|e| conn.fail(None, &e))?;
    let tag = conn.run.tag();
    let dt = session.setup.dt_s;
    let header = |step: u64| StepHeader {
        run_tag: tag,
        step,
        time_s: step as f64 * dt,
        dt_s: dt,
        topology_epoch: 0,
        n_items: 0,
    };

    let mut records = Vec::new();
    let mut probes = Vec::new();
    solver.probes(&mut probes);
    if session.snapshot_due(0) {
        solver.snapshot(&mut records);
        conn.link
            .common
            .snapshot
            .send(header(0), &records)
            .map_err(|e| conn.fail(None, &SolverError::protocol(e.to_string())))?;
    }
    conn.send_up(&Up::ReactionSpreading(ReactionSpreading {
        kernel: solver.reaction_kernel(),
    }))?;
    conn.send_up(&Up::Ready(Ready {
        probe_names: solver.probe_names(),
        initial_probes: probes.clone(),
        counts: solver.counts(),
    }))?;

    enum Work {
        Points(StepHeader),
        Reactions(StepHeader),
    }
    let faults = crate::fault::requested();
    let mut points = Vec::new();
    let mut samples = Vec::new();
    let mut reactions = Vec::new();
    let mut sample_s = 0.0;
    let mut step = 0_u64;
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
            Incoming::Data(Work::Points(h)) => {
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
                conn.link
                    .samples
                    .send(header(step), &samples)
                    .map_err(|e| conn.fail(Some(step), &SolverError::protocol(e.to_string())))?;
                conn.ring()?;
            }
            Incoming::Data(Work::Reactions(h)) => {
                conn.check_header("fluid/reactions", &h, step)?;
                let window = Window {
                    step,
                    time_s: h.time_s,
                    dt_s: h.dt_s,
                };
                let started = Instant::now();
                let report = solver
                    .advance(&window, &reactions)
                    .map_err(|e| conn.fail(Some(step), &e))?;
                let advance_s = started.elapsed().as_secs_f64();
                let reporting = Instant::now();
                step += 1;
                solver.probes(&mut probes);
                let to_wire = |e: crate::ProtocolError| {
                    conn.fail(Some(step), &SolverError::protocol(e.to_string()))
                };
                conn.link
                    .common
                    .probes
                    .send(header(step), &probes)
                    .map_err(to_wire)?;
                if session.snapshot_due(step) {
                    solver.snapshot(&mut records);
                    conn.link
                        .common
                        .snapshot
                        .send(header(step), &records)
                        .map_err(to_wire)?;
                }
                conn.send_up(&Up::Done(Done {
                    step: step - 1,
                    advance_s,
                    sample_s,
                    report_s: reporting.elapsed().as_secs_f64(),
                    stats: report.stats,
                    events: report.events,
                }))?;
                sample_s = 0.0;
            }
        }
    }
}
