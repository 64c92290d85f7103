//! The window loop: one pass of the serial staggered scheme per window, with the outputs.

use std::time::{Duration, Instant};

use protocol::Role;
use protocol::channel::Inbox;
use protocol::channel::Record;
use protocol::control::{Done, ReactionSpreading, Up};
use protocol::naming::RunId;
use protocol::wire::StepHeader;

use super::peers::{Fleet, Stop};
use super::{Ledger, RunOptions};
use crate::case_file::LoadedCase;
use crate::coupling::hydrodynamics::V3;
use crate::coupling::{CouplingModel, MemberTotals};
use crate::output::summary::EventRecord;
use crate::output::{CouplingRow, Outputs};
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

fn take_done(fleet: &mut Fleet, role: Role, step: u64) -> Option<Done> {
    fleet.take(role, |m| match m {
        Up::Done(d) if d.step == step => Some(d.clone()),
        _ => None,
    })
}

/// Runs every window of the case.
pub(super) fn step_all(
    loaded: &LoadedCase,
    options: &RunOptions,
    run: &RunId,
    fleet: &mut Fleet,
    ledger: &mut Ledger,
    started: Started,
    drag_source: &mut String,
) -> Result<(), Stop> {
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
    let member_names: Vec<String> = case.members.iter().map(|m| m.name.clone()).collect();
    let mut out = Outputs::create(&options.out_dir, member_names, started.probe_names)
        .map_err(Stop::coordinator)?;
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
    out.probe_row(0.0, &started.initial_probes)
        .and_then(|()| out.flush())
        .map_err(Stop::coordinator)?;
    let every = started.snapshot_every;
    let due = |completed: u64| protocol::control::snapshot_due(completed, every, n_steps);
    let mut buffers = Buffers::default();
    let images = Images::of(loaded);
    if due(0) {
        let t = Instant::now();
        snapshots(fleet, run, 0, &mut out, &mut buffers, timeout)?;
        images
            .draw(0, &out.dir, &buffers)
            .map_err(Stop::coordinator)?;
        ledger.timings.output += t.elapsed().as_secs_f64();
    }
    let mut progress = Progress::new(n_steps, options.quiet);
    let mut totals = vec![MemberTotals::default(); case.members.len()];
    let mut epoch = 0_u64;
    let mut max_subs = 0_usize;
    let faults = protocol::fault::requested();
    for n in 0..n_steps {
        let t_n = n as f64 * dt;
        let window_start = Instant::now();
        let header = StepHeader {
            run_tag: run.tag(),
            step: n,
            time_s: t_n,
            dt_s: dt,
            topology_epoch: epoch,
            n_items: 0,
        };
        // 1: segments at t_n
        if has_structure {
            let label = fleet.label(Role::Structure);
            let h = fleet.wait("its element segments", &[Role::Structure], timeout, |f| {
                let s = f.structure.as_ref().expect("structure present");
                receive_step(
                    &s.link.segments,
                    &mut buffers.segments,
                    run,
                    n,
                    label.clone(),
                )
            })?;
            if h.topology_epoch != epoch {
                ledger.events.push(EventRecord {
                    kind: "topology".into(),
                    source: "structure".into(),
                    step: n,
                    time_s: t_n,
                    member: String::new(),
                    position_m: [0.0; 3],
                    detail: format!(
                        "epoch {epoch} -> {}, {} elements",
                        h.topology_epoch,
                        buffers.segments.len()
                    ),
                });
                epoch = h.topology_epoch;
            }
            let _ = ledger
                .counts
                .insert("elements".into(), buffers.segments.len() as u64);
        }
        // 2-5: coupling model and fluid samples
        totals.iter_mut().for_each(|t| *t = MemberTotals::default());
        buffers.loads.clear();
        buffers.reactions.clear();
        let mut coupling_w = 0.0;
        if coupled {
            let c0 = Instant::now();
            model
                .plan(&buffers.segments, &mut buffers.points)
                .map_err(|e| Stop {
                    who: fleet.label(Role::Structure),
                    reason: e.to_string(),
                    interrupted: false,
                })?;
            coupling_w += c0.elapsed().as_secs_f64();
            max_subs = max_subs.max(buffers.points.len());
            if !buffers.points.is_empty() {
                let f = fleet.fluid.as_ref().expect("fluid present");
                f.link
                    .points
                    .send(header, &buffers.points)
                    .and_then(|()| f.link.common.bell.ring())
                    .map_err(|e| Stop::coordinator(format!("sending sample points: {e}")))?;
                let label = fleet.label(Role::Fluid);
                let _ = fleet.wait("its samples", &[Role::Fluid], timeout, |f| {
                    let fl = f.fluid.as_ref().expect("fluid present");
                    receive_step(
                        &fl.link.samples,
                        &mut buffers.samples,
                        run,
                        n,
                        label.clone(),
                    )
                })?;
                if buffers.samples.len() != buffers.points.len() {
                    return Err(Stop {
                        who: fleet.label(Role::Fluid),
                        reason: format!(
                            "answered {} samples for {} points",
                            buffers.samples.len(),
                            buffers.points.len()
                        ),
                        interrupted: false,
                    });
                }
            }
            let c1 = Instant::now();
            model
                .evaluate(
                    &buffers.samples,
                    &mut buffers.loads,
                    &mut buffers.reactions,
                    &mut totals,
                )
                .map_err(|e| Stop {
                    who: fleet.label(Role::Fluid),
                    reason: e.to_string(),
                    interrupted: false,
                })?;
            coupling_w += c1.elapsed().as_secs_f64();
            ledger.timings.coupling += coupling_w;
            note_estimate_fallbacks(&model, n, ledger);
        }
        if protocol::fault::armed(&faults, protocol::fault::FaultKind::LoadNan, n)
            && let Some(l) = buffers.loads.first_mut()
        {
            l.force_n[0] = f64::NAN;
        }
        // 6: loads and reactions; both solvers advance at the same time
        if let Some(s) = &fleet.structure {
            s.link
                .loads
                .send(header, &buffers.loads)
                .and_then(|()| s.link.common.bell.ring())
                .map_err(|e| Stop::coordinator(format!("sending loads: {e}")))?;
        }
        if let Some(f) = &fleet.fluid {
            f.link
                .reactions
                .send(header, &buffers.reactions)
                .and_then(|()| f.link.common.bell.ring())
                .map_err(|e| Stop::coordinator(format!("sending reactions: {e}")))?;
        }
        // 8: reports and probes
        let deadline = Instant::now() + timeout;
        let remaining = || deadline.saturating_duration_since(Instant::now());
        let mut probes = Vec::new();
        let mut advance = [0.0_f64; 2];
        let mut fluid_sample_s = 0.0;
        for (slot, role) in [(0, Role::Fluid), (1, Role::Structure)] {
            let present = match role {
                Role::Fluid => has_fluid,
                Role::Structure => has_structure,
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
        momentum(ledger, &totals, &buffers.reactions);
        // outputs
        let o0 = Instant::now();
        let io = |e: String| Stop::coordinator(e);
        if coupled {
            out.force_rows(t_n, &totals).map_err(io)?;
            out.coupling_row(&coupling_row(t_n, &buffers, &totals, ledger))
                .map_err(io)?;
        }
        let t_next = (n + 1) as f64 * dt;
        out.probe_row(t_next, &probes).map_err(io)?;
        out.flush().map_err(io)?;
        if due(n + 1) {
            snapshots(fleet, run, n + 1, &mut out, &mut buffers, timeout)?;
            images.draw(n + 1, &out.dir, &buffers).map_err(io)?;
        }
        let output_s = o0.elapsed().as_secs_f64();
        ledger.timings.output += output_s;
        // exchange: what the window cost beyond the coupling model, the outputs and the
        // solvers' critical path (sampling, then the slower of the two advances with their
        // reports)
        let window_s = window_start.elapsed().as_secs_f64();
        let critical = fluid_sample_s + advance[0].max(advance[1]);
        ledger.timings.exchange += (window_s - coupling_w - output_s - critical).max(0.0);
        ledger.steps = n + 1;
        progress.update(n + 1, t_next);
    }
    progress.finish();
    let _ = ledger
        .counts
        .insert("sub_members_max".into(), max_subs as u64);
    ledger.references = out.reference_comparisons();
    if case.output.plots {
        let t = Instant::now();
        out.plots().map_err(Stop::coordinator)?;
        ledger.timings.output += t.elapsed().as_secs_f64();
    }
    Ok(())
}

/// The side-view images the case asks for (`output.images_at_s`).
struct Images {
    /// Windows completed at each image time.
    steps: Vec<u64>,
    dt: f64,
    x_range: (f64, f64),
    z_range: (f64, f64),
    speed_scale: f64,
    particle_diameter_m: f64,
    title: String,
}

impl Images {
    fn of(loaded: &LoadedCase) -> Images {
        let case = &loaded.case;
        let dt = case.run.dt_s;
        let (lo, hi) = (case.tank.min_m, case.tank.max_m);
        // colour scale: a dam-break front runs at 2 √(g H) (Ritter), H the tallest water
        let g = case
            .physics
            .gravity_m_s2
            .iter()
            .map(|c| c * c)
            .sum::<f64>()
            .sqrt();
        let h = case
            .fluid
            .iter()
            .flat_map(|f| &f.water)
            .map(|w| w.max_m[2] - lo[2])
            .fold(0.0, f64::max);
        Images {
            steps: case
                .output
                .images_at_s
                .iter()
                .map(|t| (t / dt).round() as u64)
                .collect(),
            dt,
            x_range: (lo[0], hi[0]),
            z_range: (lo[2], hi[2]),
            speed_scale: (2.0 * (g * h).sqrt()).max(0.1),
            particle_diameter_m: case.fluid.as_ref().map_or(0.005, |f| f.particle_diameter_m),
            title: case.title.clone(),
        }
    }

    /// Draws `plots/snapshot_<t>.png` if `completed` is an image time.
    fn draw(&self, completed: u64, dir: &std::path::Path, b: &Buffers) -> Result<(), String> {
        if !self.steps.contains(&completed) {
            return Ok(());
        }
        let t = completed as f64 * self.dt;
        let path = dir.join("plots").join(format!("snapshot_{t:.4}s.png"));
        crate::output::plots::side_view(
            &path,
            &crate::output::plots::SideView {
                title: format!("{}  t = {t:.3} s", self.title),
                x_range: self.x_range,
                z_range: self.z_range,
                speed_scale: self.speed_scale,
                particle_diameter_m: self.particle_diameter_m,
                particles: &b.particles,
                beams: &b.beams,
            },
        )
    }
}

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

fn coupling_row(time_s: f64, b: &Buffers, totals: &[MemberTotals], ledger: &Ledger) -> CouplingRow {
    CouplingRow {
        time_s,
        sub_members: b.points.len(),
        wet: totals.iter().map(|t| t.wet).sum(),
        drag: totals.iter().fold(V3::zeros(), |a, t| a + t.drag),
        reaction_sent: sum_reactions(&b.reactions),
        reaction_applied: applied_reaction(ledger).unwrap_or(V3::repeat(f64::NAN)),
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
