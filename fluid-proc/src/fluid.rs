//! The solver object: construction from a [`FluidSetup`] and the projection step
//! (paper eqs. (3)–(5); step order of fluid-isph.md §2.7).

use std::time::Instant;

use rayon::prelude::*;

pub use crate::body_force::BodyForce;
use crate::body_force::{self, FaceQuadrature};
use crate::error::{FluidError, invalid};
use crate::free_surface::marrone2010::{self, FreeSurfaceCounts, MarroneParams};
use crate::kernel::Kernel;
use crate::linalg3::{Sym3, axpy, norm2};
use crate::neighbours::CellList;
use crate::neighbours::grid::Grid;
use crate::neighbours::lists::NeighbourLists;
use crate::neighbours::periodic::Periodic;
use crate::neighbours::verlet::VerletState;
use crate::operators::OpContext;
use crate::operators::collision;
#[cfg(test)]
use crate::operators::corrector::pressure_gradient;
use crate::operators::corrector::{self, CorrectorInput};
use crate::operators::density_moment;
use crate::operators::predictor::{self, PredictorInput};
use crate::params::{IsphParams, PpeInitialGuess, PreconditionerKind};
use crate::particles::{ParticleKind, ParticleView, Particles};
use crate::ppe::assemble::{AssemblyInput, PpeSystem};
use crate::ppe::guard::BlobGuard;
use crate::ppe::solve::{PpeOperator, PpeSolver};
use crate::probes::ProbeWork;
use crate::self_induced;
use crate::setup::FluidSetup;
use crate::stats::{PhaseTimes, StepStats};
use crate::walls::Walls;

#[derive(Debug, Default)]
struct Workspace {
    moment: Vec<Sym3>,
    /// Viscous Laplacian of the velocity (with the density pass).
    lap_v: Vec<[f64; 3]>,
    vstar: Vec<[f64; 3]>,
    dirichlet: Vec<bool>,
    ppe: PpeSystem,
    solver: PpeSolver,
    guard: BlobGuard,
    pms: Vec<[f64; 3]>,
    pair: Vec<[f64; 3]>,
    /// Collision impulse received by each solid particle in this step, kg m/s.
    contact: Vec<[f64; 3]>,
    vscratch: Vec<[f64; 3]>,
    /// Work arrays of the reaction-induced fields.
    induced: self_induced::Scratch,
}

/// Room beyond an open tank face, in tank extents, before a particle counts as having left the
/// domain. The run-up jet of a dam break on the far wall of the paper's tank rises to about twice
/// the tank height (measured: particles at z = 1.0 m above the 0.5 m tank at t = 0.42–0.49 s,
/// d = 10 mm, with and without the resolved prism; after the resolved-body fixes of
/// docs/isph.md §6 the resolved run's highest particle is at 0.989 m), so one extent stopped
/// or nearly stopped those runs; two let such a splash fall back. The cell grid covers the same
/// room (memory of empty cells only).
const SPLASH_ROOM: f64 = 2.0;

/// The ISPH fluid.
#[derive(Debug)]
pub struct Fluid {
    pub(crate) d: f64,
    pub(crate) rho0: f64,
    nu: f64,
    pub(crate) gravity: [f64; 3],
    pub(crate) params: IsphParams,
    pub(crate) kernel: Kernel,
    pub(crate) volume: f64,
    mass: f64,
    lattice_sum: f64,
    /// λ_min of the top layer of a flat free surface for this kernel and d
    /// (`marrone2010::flat_surface_lambda`).
    lambda_flat: f64,
    pub(crate) re: f64,
    pub(crate) grid: Grid,
    pub(crate) walls: Walls,
    pub(crate) cells: CellList,
    pub(crate) nb: NeighbourLists,
    pub(crate) verlet: VerletState,
    pub(crate) parts: Particles,
    ws: Workspace,
    pub(crate) body_names: Vec<String>,
    pub(crate) body_forces: Vec<BodyForce>,
    /// The face quadratures of the walled bodies (`boundary = "walls"`).
    quadratures: Vec<FaceQuadrature>,
    pub(crate) time: f64,
    pub(crate) step: u64,
    pub(crate) tank_min: [f64; 3],
    pub(crate) tank_max: [f64; 3],
    tank_closed: [bool; 6],
    pub(crate) initial_volume: f64,
    pub(crate) probe_work: std::sync::Mutex<ProbeWork>,
    pub(crate) sample_bounds: crate::sampling::SampleBounds,
}

impl Fluid {
    /// Builds the particles, walls and neighbour structures; validates every value and the
    /// nominal time step against the body-force and viscous limits (fluid-isph.md §2.6).
    pub fn new(setup: FluidSetup) -> Result<Fluid, FluidError> {
        setup.validate()?;
        let prm = setup.params.clone();
        let d = setup.particle_diameter_m;
        let re = prm.influence_radius_over_d * d;
        let kernel = Kernel::new(prm.kernel, re, prm.laplacian_eta2_over_h2);
        let volume = d * d * d;
        let rho0 = setup.density_kg_m3;
        let t = &setup.tank;
        // Grid: the tank plus r_e; an open face gets room for splashes of SPLASH_ROOM tank
        // extents beyond it (a particle beyond that is an error: it left the domain).
        // A periodic axis spans the period exactly: no margin, no splash room (its particles
        // are wrapped into it after every position update).
        let closed = t.closed_faces();
        let periodic = Periodic::new(t.periodic, t.min_m, t.max_m);
        let mut gmin = [0.0; 3];
        let mut gmax = [0.0; 3];
        for k in 0..3 {
            let ext = t.max_m[k] - t.min_m[k];
            let room = SPLASH_ROOM * ext;
            if periodic.axes[k] {
                (gmin[k], gmax[k]) = (t.min_m[k], t.max_m[k]);
                continue;
            }
            gmin[k] = t.min_m[k] - re - if closed[2 * k] { 0.0 } else { room };
            gmax[k] = t.max_m[k] + re + if closed[2 * k + 1] { 0.0 } else { room };
        }
        // Cells of edge r_e + skin (the Verlet lists' radius, neighbours::verlet).
        let skin = prm.neighbour_skin_over_d * d;
        let grid = Grid::new(gmin, gmax, re + skin, periodic);
        let walls = Walls::new(&setup, &grid);
        let mut generated = setup.generate_particles()?;
        // Disordered start (params.initial_jitter_over_d; ρ0_ref stays the lattice's).
        crate::initial_jitter::apply(
            &mut generated,
            d,
            prm.initial_jitter_over_d,
            prm.initial_jitter_seed,
            &walls,
        )?;
        // A jittered particle beyond a periodic face starts at the other side.
        if periodic.any {
            for p in &mut generated {
                periodic.wrap(&mut p.x);
            }
        }
        let n = generated.len();
        let mut parts = Particles {
            x: generated.iter().map(|p| p.x).collect(),
            v: generated.iter().map(|p| p.v).collect(),
            p: vec![0.0; n],
            p_prev: vec![0.0; n],
            lambda: vec![0.0; n],
            free_surface: vec![false; n],
            id: (0..n as u64).collect(),
            kind: generated
                .iter()
                .map(|p| match p.body {
                    None => ParticleKind::Fluid,
                    Some(b) => ParticleKind::Solid(b),
                })
                .collect(),
            body_force: vec![[0.0; 3]; n],
            rho_hat: vec![rho0; n],
            near: vec![Default::default(); n],
            induced: None,
        };
        let mut cells = CellList::default();
        cells.rebuild(&grid, &mut parts);
        let verlet = VerletState::new(skin, &parts.x);
        let ctx_lattice = OpContext {
            kernel: &kernel,
            walls: &walls,
            volume,
            rho0,
        };
        let lattice_sum = density_moment::lattice_shepard_sum(&ctx_lattice, d);
        let lambda_flat = marrone2010::flat_surface_lambda(&kernel, d, volume);
        let body_names: Vec<String> = setup
            .resolved_bodies
            .iter()
            .map(|b| b.name.clone())
            .collect();
        let quadratures = body_force::face_quadratures(&walls, body_names.len(), d);
        let mut fluid = Fluid {
            d,
            rho0,
            nu: setup.kinematic_viscosity_m2_s,
            gravity: setup.gravity_m_s2,
            params: prm,
            kernel,
            volume,
            mass: rho0 * volume,
            lattice_sum,
            lambda_flat,
            re,
            grid,
            walls,
            cells,
            nb: NeighbourLists::default(),
            verlet,
            parts,
            ws: Workspace::default(),
            body_forces: body_names.iter().map(|n| BodyForce::zero(n)).collect(),
            quadratures,
            body_names,
            time: 0.0,
            step: 0,
            tank_min: t.min_m,
            tank_max: t.max_m,
            tank_closed: closed,
            initial_volume: 0.0,
            probe_work: Default::default(),
            sample_bounds: Default::default(),
        };
        fluid.update_sample_bounds();
        fluid.check_dt(setup.dt_s, 0)?;
        fluid.update_near_planes();
        fluid.initial_volume = fluid.n_fluid() as f64 * volume;
        Ok(fluid)
    }

    fn n_fluid(&self) -> usize {
        self.parts
            .kind
            .iter()
            .filter(|k| **k == ParticleKind::Fluid)
            .count()
    }

    pub(crate) fn update_near_planes(&mut self) {
        let walls = &self.walls;
        let cells = &self.cells;
        let x = &self.parts.x;
        self.parts
            .near
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, nr)| *nr = walls.near_planes(cells.cell(i), x[i]));
    }

    /// Largest fluid speed, m/s.
    fn max_speed(&self) -> f64 {
        self.parts
            .v
            .par_iter()
            .zip(self.parts.kind.par_iter())
            .filter(|(_, k)| **k == ParticleKind::Fluid)
            .map(|(v, _)| norm2(*v))
            .reduce(|| 0.0, f64::max)
            .sqrt()
    }

    /// Stability limits of fluid-isph.md §2.6 with h the kernel's smoothing length:
    /// body force dt ≤ 0.25 √(h/|g|), viscous dt ≤ 0.125 h²/ν, CFL max|v| dt/d ≤ `max_cfl`.
    fn check_dt(&self, dt: f64, step: u64) -> Result<(), FluidError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid("dt_s", dt, "must be finite and > 0"));
        }
        let within = |limit: &'static str, max_dt_s: f64| {
            if dt > max_dt_s {
                Err(FluidError::UnstableTimeStep {
                    step,
                    limit,
                    dt_s: dt,
                    max_dt_s,
                })
            } else {
                Ok(())
            }
        };
        let h = self.kernel.h();
        let g = norm2(self.gravity).sqrt();
        if g > 0.0 {
            within("gravity", 0.25 * (h / g).sqrt())?;
        }
        if self.params.viscous && self.nu > 0.0 {
            within("viscous", 0.125 * h * h / self.nu)?;
        }
        let vmax = self.max_speed();
        if vmax > 0.0 {
            within("cfl", self.params.max_cfl * self.d / vmax)?;
        }
        Ok(())
    }

    /// Advances one step t_n → t_n+1 of the governing equations, continuity ∇·v = 0 (paper
    /// eq. (1)) and momentum Dv/Dt = −∇p/ρ + ν∇²v + g (paper eq. (2)), by the projection of paper
    /// eqs. (3)–(5). Point reactions set since the last step act in its predictor and are then
    /// cleared.
    pub fn step(&mut self, dt: f64) -> Result<StepStats, FluidError> {
        let step = self.step + 1;
        self.check_finite(step)?;
        self.check_dt(dt, step)?;
        let mut times = PhaseTimes::default();
        let n = self.parts.len();
        let prm = self.params.clone();
        // The pistons' velocity and acceleration over this step (their faces are at X(t)).
        if self.walls.has_moving_faces() {
            self.walls.prepare_step(self.time, dt);
        }
        let t0 = Instant::now();
        let reuse = self.verlet.take_reuse();
        self.search_neighbours(!reuse);
        times.neighbours_s += t0.elapsed().as_secs_f64();

        // the free-surface parameters, read before the work arrays are borrowed
        let mp = self.marrone_params();
        let ws = &mut self.ws;
        ws.moment.resize(n, [0.0; 6]);
        ws.lap_v.resize(n, [0.0; 3]);
        ws.vstar.resize(n, [0.0; 3]);
        ws.dirichlet.resize(n, false);
        ws.pms.resize(n, [0.0; 3]);
        ws.pair.resize(n, [0.0; 3]);
        ws.contact.resize(n, [0.0; 3]);

        let ctx = OpContext {
            kernel: &self.kernel,
            walls: &self.walls,
            volume: self.volume,
            rho0: self.rho0,
        };
        let t0 = Instant::now();
        let viscosity = (prm.viscous && self.nu > 0.0).then_some(self.nu);
        density_moment::compute(
            &ctx,
            &self.nb,
            &mut self.parts,
            &mut ws.moment,
            self.lattice_sum,
            &mut ws.lap_v,
            viscosity.is_some(),
        );
        times.density_s += t0.elapsed().as_secs_f64();

        let t0 = Instant::now();
        let fs = marrone2010::detect(&mp, &self.kernel, &self.nb, &mut self.parts, &ws.moment);
        {
            let parts = &self.parts;
            ws.dirichlet
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, dr)| *dr = parts.free_surface[i]);
        }
        let pinned = ws
            .guard
            .pin_unanchored(&self.nb, &mut ws.dirichlet, &self.parts.x);
        times.free_surface_s += t0.elapsed().as_secs_f64();

        let t0 = Instant::now();
        let pin = PredictorInput {
            dt,
            gravity: self.gravity,
            viscosity,
            mass: self.mass,
        };
        predictor::predict(&pin, &self.parts, &ws.lap_v, &mut ws.vstar);
        times.rest_s += t0.elapsed().as_secs_f64();

        let t0 = Instant::now();
        let ain = AssemblyInput {
            dt,
            alpha: prm.density_relaxation_for(dt),
            gdt: [
                dt * self.gravity[0],
                dt * self.gravity[1],
                dt * self.gravity[2],
            ],
            relax_min_lambda: prm.density_relaxation_min_lambda,
        };
        ws.ppe
            .assemble(&ctx, &ain, &self.nb, &self.parts, &ws.vstar, &ws.dirichlet);
        times.ppe_assembly_s += t0.elapsed().as_secs_f64();

        let t0 = Instant::now();
        {
            let dirichlet = &ws.dirichlet;
            let extrapolate = prm.ppe_initial_guess == PpeInitialGuess::Extrapolated;
            self.parts
                .p
                .par_iter_mut()
                .zip(self.parts.p_prev.par_iter_mut())
                .enumerate()
                .for_each(|(i, (p, prev))| {
                    let pn = *p;
                    *p = if dirichlet[i] {
                        0.0
                    } else if extrapolate {
                        2.0 * pn - *prev
                    } else {
                        pn
                    };
                    *prev = pn;
                });
        }
        let op = PpeOperator::new(&self.nb.row_ptr, &self.nb.col, &ws.ppe.val);
        if prm.preconditioner == PreconditionerKind::Multigrid {
            ws.solver.multigrid.periodic = self.grid.periodic.any;
            ws.solver.multigrid.setup(
                &op,
                &ws.ppe.diag,
                self.cells.cell_ids(),
                &self.cells.cell_start,
                self.grid.dims,
                &ws.dirichlet,
                prm.multigrid_smoother_damping,
                prm.multigrid_smoothing_sweeps,
                prm.multigrid_cycle,
            );
        }
        let report = ws.solver.solve(
            op,
            &ws.ppe.diag,
            &ws.ppe.rhs,
            &mut self.parts.p,
            prm.preconditioner,
            prm.ppe_tolerance,
            prm.ppe_max_iterations,
            step,
        )?;
        times.ppe_solve_s += t0.elapsed().as_secs_f64();

        let t0 = Instant::now();
        if prm.clamp_negative_pressure {
            self.parts.p.par_iter_mut().for_each(|p| *p = p.max(0.0));
        }
        if let Some(i) = self.parts.p.iter().position(|p| !p.is_finite()) {
            return Err(FluidError::NonFinite {
                step,
                quantity: "pressure",
                particle_id: self.parts.id[i],
            });
        }
        let cin = CorrectorInput {
            dt,
            corrected_gradient: prm.corrected_gradient,
            lambda_splash: prm.corrected_gradient_min_lambda,
            min_reference: prm.gradient_min_reference,
        };
        corrector::correct(
            &ctx,
            &cin,
            &self.nb,
            &mut self.parts,
            &ws.moment,
            &ws.vstar,
            &mut ws.pms,
            &mut ws.pair,
        );
        let collisions_on = prm.collision_distance_over_d > 0.0;
        let collisions = if collisions_on {
            collision::collide(
                &self.nb,
                &mut self.parts,
                prm.collision_distance_over_d * self.d,
                prm.collision_restitution,
                self.mass,
                &mut ws.vscratch,
                &mut ws.contact,
            )
        } else {
            ws.contact.fill([0.0; 3]);
            0
        };
        // The reaction-induced field (crate::self_induced), on the same K, multigrid and
        // collision pairs as the step's own.
        let t1 = Instant::now();
        if let Some(mut field) = self.parts.induced.take() {
            let inp = self_induced::StepInputs {
                ctx: &ctx,
                nb: &self.nb,
                parts: &self.parts,
                dt,
                mass: self.mass,
                rhs: self_induced::RhsInput {
                    dt,
                    alpha: ain.alpha,
                    relax_min_lambda: ain.relax_min_lambda,
                    gravity: self.gravity,
                },
                dirichlet: &ws.dirichlet,
                corrections: &|i| {
                    (prm.corrected_gradient
                        && self.parts.lambda[i] > prm.corrected_gradient_min_lambda)
                        .then_some(ws.moment[i])
                },
                ppe: &ws.ppe,
                params: &prm,
                step,
                collisions: collisions_on.then_some(self_induced::CollisionPairs {
                    old: &ws.vscratch,
                    distance: prm.collision_distance_over_d * self.d,
                    restitution: prm.collision_restitution,
                }),
            };
            let done = self_induced::advance(&mut field, &inp, &mut ws.solver, &mut ws.induced);
            self.parts.induced = Some(field);
            done?;
        }
        times.rest_s += t1.elapsed().as_secs_f64();
        // The bodies' pressure forces, on the state the pressure was solved for.
        let n_bodies = self.body_forces.len();
        let mut pressure =
            body_force::particle_body_forces(&self.parts.kind, &ws.pms, &ws.pair, n_bodies);
        let contact = body_force::particle_body_contacts(&self.parts.kind, &ws.contact, n_bodies);
        if !self.quadratures.is_empty() {
            let pair = body_force::image_pair_forces(&ctx, &self.nb, &self.parts, n_bodies);
            for q in &self.quadratures {
                pressure[q.body].primary = pair[q.body];
                pressure[q.body].secondary = self.face_integral(q);
            }
        }
        // Position update (symplectic: new velocity) and the wall safety net, against the
        // walls at t + Δt (the pistons moved on). A walled body receives what its faces'
        // safety net takes from the water.
        if self.walls.has_moving_faces() {
            self.walls.move_to(self.time + dt);
        }
        let walls = &self.walls;
        let periodic = self.grid.periodic;
        let mass = self.mass;
        // In fixed chunks, so that the bodies' sums do not depend on rayon's split
        // (`body_force::SUM_CHUNK`).
        let chunks: Vec<(usize, Vec<[f64; 3]>)> = self
            .parts
            .x
            .par_chunks_mut(body_force::SUM_CHUNK)
            .zip(self.parts.v.par_chunks_mut(body_force::SUM_CHUNK))
            .zip(self.parts.kind.par_chunks(body_force::SUM_CHUNK))
            .map(|((xs, vs), ks)| {
                let mut count = 0;
                let mut net = vec![[0.0; 3]; n_bodies];
                for ((x, v), k) in xs.iter_mut().zip(vs.iter_mut()).zip(ks) {
                    if *k != ParticleKind::Fluid {
                        continue;
                    }
                    for c in 0..3 {
                        x[c] += dt * v[c];
                    }
                    if periodic.any {
                        periodic.wrap(x);
                    }
                    let corr = walls.enforce_min_distance(x, v);
                    count += corr.acted as usize;
                    if let Some((b, dv)) = corr.body {
                        net[b as usize] = axpy(net[b as usize], -mass, dv);
                    }
                }
                (count, net)
            })
            .collect();
        let corrections: usize = chunks.iter().map(|(c, _)| c).sum();
        let net = body_force::ordered_sum(chunks.into_iter().map(|(_, n)| n).collect(), n_bodies);
        for (b, bf) in self.body_forces.iter_mut().enumerate() {
            let fc: [f64; 3] = std::array::from_fn(|k| (contact[b][k] + net[b][k]) / dt);
            let p = &pressure[b];
            bf.primary_n = std::array::from_fn(|k| p.primary[k] + fc[k]);
            bf.secondary_n = std::array::from_fn(|k| p.secondary[k] + fc[k]);
            bf.contact_n = fc;
        }
        self.parts
            .body_force
            .par_iter_mut()
            .for_each(|f| *f = [0.0; 3]);
        for i in 0..n {
            let (x, v) = (self.parts.x[i], self.parts.v[i]);
            if !(x.iter().chain(v.iter()).all(|c| c.is_finite())) {
                return Err(FluidError::NonFinite {
                    step,
                    quantity: "velocity or position",
                    particle_id: self.parts.id[i],
                });
            }
            if !self.in_domain(x) {
                return Err(FluidError::ParticleLeftDomain {
                    step,
                    particle_id: self.parts.id[i],
                    position_m: x,
                });
            }
        }
        times.rest_s += t0.elapsed().as_secs_f64();

        let t0 = Instant::now();
        if self
            .verlet
            .needs_rebuild_periodic(&self.parts.x, &self.grid.periodic)
        {
            self.cells.rebuild(&self.grid, &mut self.parts);
            self.verlet.sorted(&self.parts.x);
        }
        self.update_near_planes();
        times.neighbours_s += t0.elapsed().as_secs_f64();
        self.update_sample_bounds();

        self.time += dt;
        self.step = step;
        let vmax = self.max_speed();
        Ok(StepStats {
            step,
            time_s: self.time,
            dt_s: dt,
            ppe_iterations: report.iterations,
            ppe_relative_residual: report.relative_residual,
            n_unknowns: self.ws.dirichlet.iter().filter(|d| !**d).count(),
            n_free_surface: fs.free_surface,
            n_surface_candidates: fs.candidates,
            n_pinned_blobs: pinned,
            n_wall_corrections: corrections,
            n_collisions: collisions,
            max_speed_m_s: vmax,
            cfl: vmax * dt / self.d,
            n_samples_skipped: self.sample_bounds.take_skipped(),
            neighbour_search: !reuse,
            timings: times,
        })
    }

    /// Inside the tank (a closed face allows d of slack), or within the splash room beyond an
    /// open face ([`SPLASH_ROOM`]).
    fn in_domain(&self, x: [f64; 3]) -> bool {
        (0..3).all(|k| {
            if self.grid.periodic.axes[k] {
                // Wrapped after every position update.
                return true;
            }
            let room = SPLASH_ROOM * (self.tank_max[k] - self.tank_min[k]);
            let lo = self.tank_min[k]
                - if self.tank_closed[2 * k] {
                    self.d
                } else {
                    room
                };
            let hi = self.tank_max[k]
                + if self.tank_closed[2 * k + 1] {
                    self.d
                } else {
                    room
                };
            x[k] >= lo && x[k] <= hi
        })
    }

    /// Recomputes, on the current positions, the neighbour lists, ρ̂, the moment matrices,
    /// λ_min and the free-surface flags (the first part of a step, without advancing). Useful
    /// before the first step, whose diagnostics are otherwise not yet available.
    pub fn update_diagnostics(&mut self) -> FreeSurfaceCounts {
        let n = self.parts.len();
        self.ws.moment.resize(n, [0.0; 6]);
        if self.verlet.skin > 0.0 {
            // Fresh cells for a fresh search (the next step searches again).
            self.cells.rebuild(&self.grid, &mut self.parts);
            self.update_near_planes();
            self.verlet.sorted(&self.parts.x);
        }
        self.search_neighbours(true);
        let ctx = OpContext {
            kernel: &self.kernel,
            walls: &self.walls,
            volume: self.volume,
            rho0: self.rho0,
        };
        self.ws.lap_v.resize(n, [0.0; 3]);
        density_moment::compute(
            &ctx,
            &self.nb,
            &mut self.parts,
            &mut self.ws.moment,
            self.lattice_sum,
            &mut self.ws.lap_v,
            false,
        );
        let mp = self.marrone_params();
        marrone2010::detect(
            &mp,
            &self.kernel,
            &self.nb,
            &mut self.parts,
            &self.ws.moment,
        )
    }

    /// Builds the neighbour lists on the current cells; `search`: search the cells afresh
    /// rather than reuse the Verlet candidate lists.
    pub(crate) fn search_neighbours(&mut self, search: bool) {
        self.nb.build(
            &self.grid,
            &self.cells,
            &self.parts,
            &self.walls,
            self.re,
            self.verlet.skin,
            self.gravity,
            search,
        );
    }

    /// The parameters of the free-surface detection ([`marrone2010::detect`]) from the numerics.
    fn marrone_params(&self) -> MarroneParams {
        let p = &self.params;
        MarroneParams {
            lambda_splash: p.lambda_splash,
            lambda_inner: p.lambda_inner,
            scan_h: p.scan_length_over_d * self.d,
            volume: self.volume,
            normal: p.surface_normal,
            scan_eigen_direction: p.scan_eigen_direction,
            scan_ignores_splash: p.scan_ignores_splash,
            lambda_flat_surface: p.surface_below_flat_lambda.then_some(self.lambda_flat),
        }
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time
    }

    /// Steps completed.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Particle diameter d, m.
    pub fn particle_diameter_m(&self) -> f64 {
        self.d
    }

    /// Influence radius r_e, m.
    pub fn influence_radius_m(&self) -> f64 {
        self.re
    }

    /// The radial profile W(r_j), r_j = r_e · j/(n − 1), of the kernel with which point
    /// reactions are spread (paper eq. (24), `reactions.rs`), for the coupling's estimate of
    /// their disturbance (protocol `ReactionKernel`).
    pub fn reaction_kernel_profile(&self, n: usize) -> Vec<f64> {
        let last = n.max(2) - 1;
        (0..=last)
            .map(|j| self.kernel.w(self.re * j as f64 / last as f64))
            .collect()
    }

    /// The numerical parameters in use.
    pub fn params(&self) -> &IsphParams {
        &self.params
    }

    /// Read-only views of the particle arrays (cell-sorted order; `id` is stable).
    pub fn particles(&self) -> ParticleView<'_> {
        ParticleView {
            positions_m: &self.parts.x,
            velocities_m_s: &self.parts.v,
            pressure_pa: &self.parts.p,
            lambda_min: &self.parts.lambda,
            free_surface: &self.parts.free_surface,
            id: &self.parts.id,
            kind: &self.parts.kind,
            density_kg_m3: &self.parts.rho_hat,
        }
    }

    /// Number of fluid particles.
    pub fn n_fluid_particles(&self) -> usize {
        self.n_fluid()
    }

    /// Forces on the resolved bodies from the last step (zero before the first step).
    pub fn resolved_body_forces(&self) -> Vec<BodyForce> {
        self.body_forces.clone()
    }

    /// Names of the resolved bodies, in setup order.
    pub fn resolved_body_names(&self) -> &[String] {
        &self.body_names
    }

    /// Water volume from the summation density: Σ m/ρ̂_i over interior fluid particles plus
    /// V = d³ per free-surface particle (whose truncated kernel sum does not measure
    /// compression), m³. Initially N d³.
    pub fn volume_m3(&self) -> f64 {
        let p = &self.parts;
        // In fixed chunks added in order, so that the sum does not depend on rayon's split
        // (`body_force::SUM_CHUNK`).
        let chunks: Vec<f64> = p
            .kind
            .par_chunks(body_force::SUM_CHUNK)
            .enumerate()
            .map(|(c, kinds)| {
                let i0 = c * body_force::SUM_CHUNK;
                (i0..i0 + kinds.len())
                    .filter(|&i| p.kind[i] == ParticleKind::Fluid)
                    .map(|i| {
                        if p.free_surface[i] || self.step == 0 {
                            self.volume
                        } else {
                            self.mass / p.rho_hat[i]
                        }
                    })
                    .sum()
            })
            .collect();
        chunks.iter().sum()
    }

    /// Initial volume N_fluid d³, m³.
    pub fn initial_volume_m3(&self) -> f64 {
        self.initial_volume
    }
}

#[cfg(test)]
#[path = "tests/fixture.rs"]
mod fixture;

#[cfg(test)]
#[path = "tests/lattice.rs"]
mod lattice_tests;

#[cfg(test)]
#[path = "tests/walls.rs"]
mod wall_tests;

#[cfg(test)]
#[path = "tests/simd.rs"]
mod simd_tests;

#[cfg(test)]
#[path = "tests/periodic.rs"]
mod periodic_tests;

#[cfg(test)]
#[path = "tests/checkpoint.rs"]
mod checkpoint_tests;

#[cfg(test)]
#[path = "tests/self_induced.rs"]
mod self_induced_tests;
