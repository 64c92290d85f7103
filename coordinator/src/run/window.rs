//! The window loop: one pass of the serial staggered scheme per window, with the outputs.

use std::time::{Duration, Instant};

use protocol::Role;
use protocol::channel::Inbox;
use protocol::channel::Record;
use protocol::control::{Done, ReactionSpreading, Up};
use protocol::naming::RunId;
use protocol::wire::StepHeader;

use super::deadline::WindowKind;
use super::images::Images;
use super::peers::{Fleet, Stop};
use super::{Ledger, RunOptions};
use crate::case_file::LoadedCase;
use crate::coupling::hydrodynamics::V3;
use crate::coupling::{CouplingModel, MemberTotals};
use crate::output::summary::EventRecord;
use crate::output::{CouplingRow, MemberOutputs, Outputs};
use crate::progress::Progress;

/// What the handshake established.
pub(super) struct Started {
    /// Probe columns, fluid's first.
    pub probe_names: Vec<String>,
    /// Their values at t = 0.
    pub initial_probes: Vec<f64>,
    /// A snapshot every this many windows (0 = never).
    pub snapshot_every: u64,
    /// How the fluid spreads the reactions (`None`: no fluid, or one of protocol minor 0
    /// that does not say).
    pub reaction_spreading: Option<ReactionSpreading>,
}

/// Receives the next sample of `inbox` if it is there, checking that it belongs to this run and
/// to window `step`; a sample of another window is a protocol error of `who`.
fn receive_step<T: Record>(
    inbox: &Inbox<T>,
    out: &mut Vec<T>,
    run: &RunId,
    step: u64,
    who: String,
) -> Result<Option<StepHeader>, Stop> {
    let header = inbox.receive_into(out).map_err(|e| Stop {
        who: who.clone(),
        reason: format!("sent unreadable data on {}: {e}", inbox.name()),
        interrupted: false,
    })?;
    match header {
        Some(h) if h.run_tag != run.tag() || h.step != step => Err(Stop {
            who,
            reason: format!(
                "sent {} for step {} (run tag {:#x}) when step {step} of run tag {:#x} was due",
                inbox.name(),
                h.step,
                h.run_tag,
                run.tag()
            ),
            interrupted: false,
        }),
        other => Ok(other),
    }
}

/// The step report of `role` for window `step`, if it has come.
fn take_done(fleet: &mut Fleet, role: Role, step: u64) -> Option<Done> {
    fleet.take(role, |m| match m {
        Up::Done(d) if d.step == step => Some(d.clone()),
        _ => None,
    })
}

/// Runs every window of the case: the serial staggered scheme, one window after the other.
pub(super) fn step_all(
    loaded: &LoadedCase,
    options: &RunOptions,
    run: &RunId,
    fleet: &mut Fleet,
    ledger: &mut Ledger,
    started: Started,
    drag_source: &mut String,
) -> Result<(), Stop> {
    let mut s = Scheme::open(loaded, options, run, fleet, ledger, started, drag_source)?;
    let first = options.resume.as_ref().map_or(0, |r| r.state.step);
    for n in first..s.n_steps {
        let kind = if protocol::control::snapshot_due(n + 1, s.snapshot_every, s.n_steps) {
            WindowKind::Snapshot
        } else {
            WindowKind::Plain
        };
        fleet.pace.begin(n, kind);
        let mut w = s.begin(n);
        s.receive_segments(fleet, ledger, &w)?; // 1
        s.clear_window();
        if s.coupled {
            s.plan_points(fleet, &mut w)?; // 2
            s.sample_fluid(fleet, &w)?; // 3-4
            s.evaluate_loads(fleet, ledger, &mut w)?; // 5
        }
        s.inject_load_fault(n);
        s.send_loads_and_reactions(fleet, &w)?; // 6, then 7 in the solvers
        let reports = s.collect_reports(fleet, ledger, &w)?; // 8
        momentum(ledger, &s.totals, &s.buffers.reactions);
        let output_s = s.write_outputs(fleet, ledger, &w, &reports.probes)?; // 8
        s.close_window(ledger, &w, &reports, output_s);
        fleet.pace.end();
        if s.checkpoint_every > 0 && (n + 1).is_multiple_of(s.checkpoint_every) && n + 1 < s.n_steps
        {
            s.checkpoint(loaded, options, fleet, ledger, n + 1)?;
        }
    }
    s.finish(loaded, ledger)
}

/// What the window loop carries from one window to the next.
struct Scheme<'a> {
    run: &'a RunId,
    n_steps: u64,
    dt: f64,
    timeout: Duration,
    has_fluid: bool,
    has_structure: bool,
    coupled: bool,
    model: CouplingModel,
    out: Outputs,
    buffers: Buffers,
    images: Images,
    progress: Progress,
    /// Drag and buoyancy per member in the current window.
    totals: Vec<MemberTotals>,
    /// The structure's topology epoch last seen.
    epoch: u64,
    /// Most sample points in one window.
    max_subs: usize,
    /// Faults injected for the tests (`protocol::fault`).
    faults: Vec<(protocol::fault::FaultKind, u64)>,
    /// A snapshot every this many windows (0 = never).
    snapshot_every: u64,
    /// A checkpoint every this many windows (0 = never).
    checkpoint_every: u64,
    /// Wall clock of this part of the run, and the wall time of the parts before it (a
    /// resumed run), s.
    wall: (Instant, f64),
}

/// One window: its index, clock and header.
struct Window {
    n: u64,
    t_n: f64,
    start: Instant,
    header: StepHeader,
    /// Seconds the coupling model took in this window.
    coupling_s: f64,
}

/// What the participants reported at the end of a window.
struct Reports {
    /// Probe values at t_n+1, fluid's first.
    probes: Vec<f64>,
    /// Advance plus report seconds of the fluid (0) and the structure (1).
    advance: [f64; 2],
    /// Seconds the fluid spent sampling.
    fluid_sample_s: f64,
}

impl<'a> Scheme<'a> {
    /// Before window 0: the coupling model, the output files, the initial probes and snapshot.
    fn open(
        loaded: &LoadedCase,
        options: &RunOptions,
        run: &'a RunId,
        fleet: &mut Fleet,
        ledger: &mut Ledger,
        started: Started,
        drag_source: &mut String,
    ) -> Result<Scheme<'a>, Stop> {
        let case = &loaded.case;
        let n_steps = case.n_steps();
        let dt = case.run.dt_s;
        let timeout = Duration::from_secs_f64(case.run.step_timeout_s);
        let has_fluid = fleet.fluid.is_some();
        let has_structure = fleet.structure.is_some();
        let coupled = has_fluid && has_structure;
        let d = case.fluid.as_ref().map_or(1.0, |f| f.particle_diameter_m);
        let mut model = CouplingModel::new(case, d);
        if coupled {
            model
                .use_reaction_spreading(started.reaction_spreading.as_ref())
                .map_err(|reason| Stop {
                    who: fleet.label(Role::Fluid),
                    reason,
                    interrupted: false,
                })?;
        }
        *drag_source = model.drag_coefficient_source().to_string();
        let members = MemberOutputs::of(case);
        let resume = options.resume.as_ref().map(|r| &r.state);
        let mut out = match resume {
            None => Outputs::create(&options.out_dir, members, started.probe_names),
            Some(r) => {
                model.restore(&r.coupling);
                Outputs::resume(&options.out_dir, members, started.probe_names, &r.outputs)
            }
        }
        .map_err(Stop::coordinator)?;
        out.describe_probes(&case.probes);
        for r in &case.output.references {
            // checked before the run started (`prepare`)
            if let Ok(points) = crate::output::reference::load(&loaded.dir, r) {
                out.add_reference(
                    &r.probe,
                    &r.label,
                    points,
                    crate::output::reference::Window::of(r),
                );
            }
        }
        let mut buffers = Buffers::default();
        let images = Images::of(loaded);
        let every = started.snapshot_every;
        // A resumed run has the first row and snapshot from the run it resumes.
        if resume.is_none() {
            out.probe_row(0.0, &started.initial_probes)
                .and_then(|()| out.flush())
                .map_err(Stop::coordinator)?;
        }
        if resume.is_none() && protocol::control::snapshot_due(0, every, n_steps) {
            let t = Instant::now();
            snapshots(fleet, run, 0, &mut out, &mut buffers, timeout)?;
            images
                .draw(0, &out.dir, &buffers.particles, &buffers.beams)
                .map_err(Stop::coordinator)?;
            ledger.timings.output += t.elapsed().as_secs_f64();
        }
        let first = resume.map_or(0, |r| r.step);
        let progress = Progress::new(n_steps, first, options.quiet);
        let totals = vec![MemberTotals::default(); case.members.len()];
        let faults = protocol::fault::requested();
        Ok(Scheme {
            run,
            n_steps,
            dt,
            timeout,
            has_fluid,
            has_structure,
            coupled,
            model,
            out,
            buffers,
            images,
            progress,
            totals,
            epoch: resume.map_or(0, |r| r.epoch),
            max_subs: resume.map_or(0, |r| r.max_subs as usize),
            faults,
            snapshot_every: every,
            checkpoint_every: case.output.checkpoint_every(dt),
            wall: (Instant::now(), resume.map_or(0.0, |r| r.wall_s)),
        })
    }

    /// Between windows `step − 1` and `step`: the checkpoint after `step` windows
    /// (`super::checkpoint`); its cost goes to `timings_s.checkpoint` and the size of the last
    /// one to `counts.checkpoint_bytes`.
    fn checkpoint(
        &mut self,
        loaded: &LoadedCase,
        options: &RunOptions,
        fleet: &mut Fleet,
        ledger: &mut Ledger,
        step: u64,
    ) -> Result<(), Stop> {
        let t = Instant::now();
        let outputs = self.out.cursor().map_err(Stop::coordinator)?;
        let probe_names = self.out.probe_names().to_vec();
        let state = super::CoordinatorState {
            // Absolute (the folder is canonical), so a resume works from any folder.
            case_path: loaded
                .path
                .file_name()
                .map_or_else(|| loaded.path.clone(), |f| loaded.dir.join(f))
                .display()
                .to_string(),
            merged_toml: loaded.merged_toml.clone(),
            overrides: loaded.overrides.clone(),
            generated: loaded.generated.records.clone(),
            step,
            probe_names,
            ledger: super::checkpoint::LedgerState::of(ledger),
            coupling: self.model.state(),
            epoch: self.epoch,
            max_subs: self.max_subs as u64,
            outputs,
            wall_s: self.wall.1 + self.wall.0.elapsed().as_secs_f64(),
        };
        let keep = loaded.case.output.checkpoint_keep;
        let bytes = super::checkpoint::take(fleet, &options.out_dir, &state, keep, self.timeout)?;
        ledger.timings.checkpoint += t.elapsed().as_secs_f64();
        let _ = ledger.counts.insert("checkpoint_bytes".into(), bytes);
        Ok(())
    }

    /// Start of window n: its clock and the header of what the coordinator sends in it.
    fn begin(&self, n: u64) -> Window {
        let t_n = n as f64 * self.dt;
        let start = Instant::now();
        let header = StepHeader {
            run_tag: self.run.tag(),
            step: n,
            time_s: t_n,
            dt_s: self.dt,
            topology_epoch: self.epoch,
            n_items: 0,
        };
        Window {
            n,
            t_n,
            start,
            header,
            coupling_s: 0.0,
        }
    }

    /// Step 1, S -> C: the structure reports its element segments at t_n.
    fn receive_segments(
        &mut self,
        fleet: &mut Fleet,
        ledger: &mut Ledger,
        w: &Window,
    ) -> Result<(), Stop> {
        if !self.has_structure {
            return Ok(());
        }
        let n = w.n;
        let label = fleet.label(Role::Structure);
        let h = fleet.wait(
            "its element segments",
            &[Role::Structure],
            self.timeout,
            |f| {
                let s = f.structure.as_ref().expect("structure present");
                receive_step(
                    &s.link.segments,
                    &mut self.buffers.segments,
                    self.run,
                    n,
                    label.clone(),
                )
            },
        )?;
        if h.topology_epoch != self.epoch {
            ledger.events.push(EventRecord {
                kind: "topology".into(),
                source: "structure".into(),
                step: n,
                time_s: w.t_n,
                member: String::new(),
                position_m: [0.0; 3],
                detail: format!(
                    "epoch {} -> {}, {} elements",
                    self.epoch,
                    h.topology_epoch,
                    self.buffers.segments.len()
                ),
            });
            self.epoch = h.topology_epoch;
        }
        let _ = ledger
            .counts
            .insert("elements".into(), self.buffers.segments.len() as u64);
        Ok(())
    }

    /// Clears the window's member totals, loads and reactions.
    fn clear_window(&mut self) {
        self.totals
            .iter_mut()
            .for_each(|t| *t = MemberTotals::default());
        self.buffers.loads.clear();
        self.buffers.reactions.clear();
    }

    /// Step 2, C: the coupling model plans sub-members and their upstream sample points.
    fn plan_points(&mut self, fleet: &mut Fleet, w: &mut Window) -> Result<(), Stop> {
        let c0 = Instant::now();
        self.model
            .plan(&self.buffers.segments, &mut self.buffers.points)
            .map_err(|e| Stop {
                who: fleet.label(Role::Structure),
                reason: e.to_string(),
                interrupted: false,
            })?;
        w.coupling_s += c0.elapsed().as_secs_f64();
        self.max_subs = self.max_subs.max(self.buffers.points.len());
        Ok(())
    }

    /// Steps 3-4, C -> F -> C: the fluid samples velocity and λ_min at the points (state t_n).
    fn sample_fluid(&mut self, fleet: &mut Fleet, w: &Window) -> Result<(), Stop> {
        if self.buffers.points.is_empty() {
            return Ok(());
        }
        let n = w.n;
        let f = fleet.fluid.as_ref().expect("fluid present");
        f.link
            .points
            .send(w.header, &self.buffers.points)
            .and_then(|()| f.link.common.bell.ring())
            .map_err(|e| Stop::coordinator(format!("sending sample points: {e}")))?;
        let label = fleet.label(Role::Fluid);
        let _ = fleet.wait("its samples", &[Role::Fluid], self.timeout, |f| {
            let fl = f.fluid.as_ref().expect("fluid present");
            receive_step(
                &fl.link.samples,
                &mut self.buffers.samples,
                self.run,
                n,
                label.clone(),
            )
        })?;
        if self.buffers.samples.len() != self.buffers.points.len() {
            return Err(Stop {
                who: fleet.label(Role::Fluid),
                reason: format!(
                    "answered {} samples for {} points",
                    self.buffers.samples.len(),
                    self.buffers.points.len()
                ),
                interrupted: false,
            });
        }
        Ok(())
    }

    /// Step 5, C: the coupling model evaluates drag and buoyancy per sub-member, giving the
    /// loads and the reactions.
    fn evaluate_loads(
        &mut self,
        fleet: &mut Fleet,
        ledger: &mut Ledger,
        w: &mut Window,
    ) -> Result<(), Stop> {
        let c1 = Instant::now();
        let b = &mut self.buffers;
        self.model
            .evaluate(&b.samples, &mut b.loads, &mut b.reactions, &mut self.totals)
            .map_err(|e| Stop {
                who: fleet.label(Role::Fluid),
                reason: e.to_string(),
                interrupted: false,
            })?;
        w.coupling_s += c1.elapsed().as_secs_f64();
        ledger.timings.coupling += w.coupling_s;
        note_estimate_fallbacks(&self.model, w.n, ledger);
        Ok(())
    }

    /// Fault hook of the tests: a NaN in the first load of window n (`protocol::fault`).
    fn inject_load_fault(&mut self, n: u64) {
        if protocol::fault::armed(&self.faults, protocol::fault::FaultKind::LoadNan, n)
            && let Some(l) = self.buffers.loads.first_mut()
        {
            l.force_n[0] = f64::NAN;
        }
    }

    /// Step 6, C -> S loads and C -> F reactions; then both solvers advance t_n -> t_n+1 at
    /// the same time (step 7).
    fn send_loads_and_reactions(&self, fleet: &Fleet, w: &Window) -> Result<(), Stop> {
        if let Some(s) = &fleet.structure {
            s.link
                .loads
                .send(w.header, &self.buffers.loads)
                .and_then(|()| s.link.common.bell.ring())
                .map_err(|e| Stop::coordinator(format!("sending loads: {e}")))?;
        }
        if let Some(f) = &fleet.fluid {
            f.link
                .reactions
                .send(w.header, &self.buffers.reactions)
                .and_then(|()| f.link.common.bell.ring())
                .map_err(|e| Stop::coordinator(format!("sending reactions: {e}")))?;
        }
        Ok(())
    }

    /// Step 8, F, S -> C: each solver's step report and its probe values at t_n+1.
    fn collect_reports(
        &self,
        fleet: &mut Fleet,
        ledger: &mut Ledger,
        w: &Window,
    ) -> Result<Reports, Stop> {
        let n = w.n;
        let run = self.run;
        let deadline = Instant::now() + self.timeout;
        let remaining = || deadline.saturating_duration_since(Instant::now());
        let mut probes = Vec::new();
        let mut advance = [0.0_f64; 2];
        let mut fluid_sample_s = 0.0;
        for (slot, role) in [(0, Role::Fluid), (1, Role::Structure)] {
            let present = match role {
                Role::Fluid => self.has_fluid,
                Role::Structure => self.has_structure,
            };
            if !present {
                continue;
            }
            let done = fleet.wait("its step report", &[role], remaining(), |f| {
                Ok(take_done(f, role, n))
            })?;
            advance[slot] = done.advance_s + done.report_s;
            let (key, time) = match role {
                Role::Fluid => ("fluid", &mut ledger.timings.fluid),
                Role::Structure => ("structure", &mut ledger.timings.structure),
            };
            *time += done.advance_s + done.sample_s + done.report_s;
            if role == Role::Fluid {
                fluid_sample_s = done.sample_s;
            }
            record_report(ledger, key, n, &done);
            let label = fleet.label(role);
            let values = fleet.wait("its probe values", &[role], remaining(), |f| {
                let inbox = match role {
                    Role::Fluid => &f.fluid.as_ref().expect("fluid present").link.common.probes,
                    Role::Structure => {
                        &f.structure
                            .as_ref()
                            .expect("structure present")
                            .link
                            .common
                            .probes
                    }
                };
                let mut v = Vec::new();
                Ok(receive_step(inbox, &mut v, run, n + 1, label.clone())?.map(|_| v))
            })?;
            probes.extend(values);
        }
        Ok(Reports {
            probes,
            advance,
            fluid_sample_s,
        })
    }

    /// Step 8, C: forces, coupling and probe rows, and the snapshots due; returns their seconds.
    fn write_outputs(
        &mut self,
        fleet: &mut Fleet,
        ledger: &mut Ledger,
        w: &Window,
        probes: &[f64],
    ) -> Result<f64, Stop> {
        let n = w.n;
        let o0 = Instant::now();
        let io = |e: String| Stop::coordinator(e);
        if self.coupled {
            self.out.force_rows(w.t_n, &self.totals).map_err(io)?;
            self.out
                .coupling_row(&coupling_row(w.t_n, &self.buffers, &self.totals, ledger))
                .map_err(io)?;
        }
        let t_next = (n + 1) as f64 * self.dt;
        self.out.probe_row(t_next, probes).map_err(io)?;
        self.out.flush().map_err(io)?;
        if protocol::control::snapshot_due(n + 1, self.snapshot_every, self.n_steps) {
            snapshots(
                fleet,
                self.run,
                n + 1,
                &mut self.out,
                &mut self.buffers,
                self.timeout,
            )?;
            self.images
                .draw(
                    n + 1,
                    &self.out.dir,
                    &self.buffers.particles,
                    &self.buffers.beams,
                )
                .map_err(io)?;
        }
        let output_s = o0.elapsed().as_secs_f64();
        ledger.timings.output += output_s;
        Ok(output_s)
    }

    /// End of window n: the exchange time, the windows done, the progress.
    fn close_window(&mut self, ledger: &mut Ledger, w: &Window, r: &Reports, output_s: f64) {
        // exchange: what the window cost beyond the coupling model, the outputs and the
        // solvers' critical path (sampling, then the slower of the two advances with their
        // reports)
        let window_s = w.start.elapsed().as_secs_f64();
        let critical = r.fluid_sample_s + r.advance[0].max(r.advance[1]);
        ledger.timings.exchange += (window_s - w.coupling_s - output_s - critical).max(0.0);
        ledger.steps = w.n + 1;
        self.progress.update(w.n + 1, (w.n + 1) as f64 * self.dt);
    }

    /// After the last window: the counts, the reference comparisons and the plots.
    fn finish(self, loaded: &LoadedCase, ledger: &mut Ledger) -> Result<(), Stop> {
        self.progress.finish();
        let _ = ledger
            .counts
            .insert("sub_members_max".into(), self.max_subs as u64);
        ledger.references = self.out.reference_comparisons();
        if loaded.case.output.plots {
            let t = Instant::now();
            self.out.plots().map_err(Stop::coordinator)?;
            ledger.timings.output += t.elapsed().as_secs_f64();
        }
        Ok(())
    }
}

/// The window's records: sent, received and snapshot.
#[derive(Default)]
struct Buffers {
    segments: Vec<protocol::wire::ElementSegment>,
    points: Vec<protocol::wire::SamplePoint>,
    samples: Vec<protocol::wire::Sample>,
    loads: Vec<protocol::wire::PointLoad>,
    reactions: Vec<protocol::wire::PointReaction>,
    particles: Vec<protocol::wire::ParticleRecord>,
    beams: Vec<protocol::wire::BeamRecord>,
}

/// Reads the snapshot of every participant for `completed` windows and writes the VTU files.
fn snapshots(
    fleet: &mut Fleet,
    run: &RunId,
    completed: u64,
    out: &mut Outputs,
    buffers: &mut Buffers,
    timeout: Duration,
) -> Result<(), Stop> {
    let dt_time = |h: &StepHeader| h.step as f64 * h.dt_s;
    if fleet.fluid.is_some() {
        let label = fleet.label(Role::Fluid);
        let h = fleet.wait("its snapshot", &[Role::Fluid], timeout, |f| {
            let inbox = &f
                .fluid
                .as_ref()
                .expect("fluid present")
                .link
                .common
                .snapshot;
            receive_step(inbox, &mut buffers.particles, run, completed, label.clone())
        })?;
        out.fluid_snapshot(completed, dt_time(&h), &buffers.particles)
            .map_err(Stop::coordinator)?;
    }
    if fleet.structure.is_some() {
        let label = fleet.label(Role::Structure);
        let h = fleet.wait("its snapshot", &[Role::Structure], timeout, |f| {
            let inbox = &f
                .structure
                .as_ref()
                .expect("structure present")
                .link
                .common
                .snapshot;
            receive_step(inbox, &mut buffers.beams, run, completed, label.clone())
        })?;
        out.structure_snapshot(completed, dt_time(&h), &buffers.beams)
            .map_err(Stop::coordinator)?;
    }
    Ok(())
}

/// Statistics and events of one participant's report.
fn record_report(ledger: &mut Ledger, role: &str, step: u64, done: &Done) {
    for (name, value) in &done.stats {
        ledger
            .stats
            .entry(format!("{role}.{name}"))
            .or_default()
            .add(*value);
    }
    for e in &done.events {
        ledger.events.push(EventRecord {
            kind: e.kind.clone(),
            source: role.to_string(),
            step,
            time_s: e.time_s,
            member: e.member.clone(),
            position_m: e.position_m,
            detail: e.detail.clone(),
        });
    }
}

/// The sum of the reactions sent to the fluid.
fn sum_reactions(reactions: &[protocol::wire::PointReaction]) -> V3 {
    reactions.iter().fold(V3::zeros(), |a, r| {
        a + V3::new(r.force_n[0], r.force_n[1], r.force_n[2])
    })
}

/// Momentum bookkeeping of the window: reactions sent against the drag, and against what the
/// fluid says it applied (`reaction_applied_{x,y,z}_n` in its report).
fn momentum(
    ledger: &mut Ledger,
    totals: &[MemberTotals],
    reactions: &[protocol::wire::PointReaction],
) {
    let drag = totals.iter().fold(V3::zeros(), |a, t| a + t.drag);
    let sent = sum_reactions(reactions);
    let m = &mut ledger.momentum;
    m.max_drag_n = m.max_drag_n.max(drag.norm());
    m.max_sent_imbalance_n = m.max_sent_imbalance_n.max((sent + drag).norm());
    if let Some(applied) = applied_reaction(ledger) {
        let gap = (applied - sent).norm();
        let m = &mut ledger.momentum;
        m.max_applied_imbalance_n = Some(m.max_applied_imbalance_n.unwrap_or(0.0).max(gap));
    }
}

/// The reaction the fluid reported applying in the last window, if it reports one.
fn applied_reaction(ledger: &Ledger) -> Option<V3> {
    let get = |c: &str| {
        ledger
            .stats
            .get(&format!("fluid.reaction_applied_{c}_n"))
            .map(|s| s.last)
    };
    Some(V3::new(get("x")?, get("y")?, get("z")?))
}

/// The `coupling.csv` row of the window.
fn coupling_row(time_s: f64, b: &Buffers, totals: &[MemberTotals], ledger: &Ledger) -> CouplingRow {
    CouplingRow {
        time_s,
        sub_members: b.points.len(),
        wet: totals.iter().map(|t| t.wet).sum(),
        drag: totals.iter().fold(V3::zeros(), |a, t| a + t.drag),
        reaction_sent: sum_reactions(&b.reactions),
        reaction_applied: applied_reaction(ledger).unwrap_or(V3::repeat(f64::NAN)),
        force: totals
            .iter()
            .fold(V3::zeros(), |a, t| a + t.drag + t.buoyancy),
    }
}

/// Where the undisturbed-velocity estimate had no fixed point the member's drag used its sampled
/// velocity: the count goes to `summary.json` `counts`, the first time to its warnings.
fn note_estimate_fallbacks(model: &CouplingModel, step: u64, ledger: &mut Ledger) {
    const KEY: &str = "coupling.estimate_fallbacks";
    let n = model.estimate_fallbacks();
    if n == 0 {
        return;
    }
    if !ledger.counts.contains_key(KEY) {
        ledger.warnings.push(format!(
            "from step {step} on, the undisturbed-velocity estimate had no fixed point for some \
             member in some windows (counts.{KEY} member-windows); there the drag used the \
             sampled velocity (docs/coupling.md, Limits)"
        ));
    }
    let _ = ledger.counts.insert(KEY.to_string(), n);
}
