//! [`Structure`]: the ASI-Gauss beam model and its Newmark time step (seed eq. (14) with the corrected
//! increments of `structure-asigauss.md` §3.1; step order of §2.7 and §8 item 6: solve -> stress update ->
//! geometry update -> R -> hinge checks -> fracture checks -> node splitting -> contact detection for the
//! next step).

use crate::contact::ContactSystem;
use crate::element::asi_gauss::forces_at;
use crate::error::StructureError;
use crate::integration::kinematics::{UpdateScratch, advance};
use crate::integration::newmark::NewmarkCoefficients;
use crate::integration::time_step;
use crate::loads::{add_gravity, add_point_force, add_prescribed, member_point};
use crate::material::fracture::{fracture_end, fracture_index, split_element};
use crate::model::{Model, State, rotational_inertia_blocks};
use crate::params::AsiGaussParams;
use crate::setup::{PointLoad, PrescribedLoad, StructureSetup};
use crate::solve::assembly::{
    ElementMatrices, assemble_internal_force, compute_element_matrices, element_matvec_add,
};
use crate::solve::sparse_system::SparseSystem;
use crate::views::{ElementView, FractureEvent, Segment, SplitBalance, StepStats, StructureEvent};
use nalgebra::{Matrix3, Vector3};
use std::collections::{BTreeSet, HashMap};
use std::time::Instant;

/// The structure solver (library API for the participant binary and the verification tests).
pub struct Structure {
    pub(crate) params: AsiGaussParams,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) prescribed: Vec<PrescribedLoad>,
    pub(crate) model: Model,
    pub(crate) state: State,
    /// Scratch copy of the state that the update writes into (overwritten before it is read).
    pub(crate) next: State,
    /// Velocities, 6 per node (translational m/s, angular rad/s), global axes.
    pub(crate) v: Vec<f64>,
    /// Accelerations, 6 per node.
    pub(crate) a: Vec<f64>,
    pub(crate) time_s: f64,
    pub(crate) step: u64,
    pub(crate) epoch: u64,
    pub(crate) system: SparseSystem,
    pub(crate) pattern_dirty: bool,
    /// Node pairs coupled by a contact so far (they stay in the sparsity pattern).
    pub(crate) contact_pairs: BTreeSet<(usize, usize)>,
    pub(crate) mats: ElementMatrices,
    /// Internal force R_t of the current state.
    pub(crate) r_int: Vec<f64>,
    pub(crate) f_ext: Vec<f64>,
    /// External forces of the previous step (the Newmark weight of the load work).
    pub(crate) f_prev: Vec<f64>,
    pub(crate) rhs: Vec<f64>,
    pub(crate) du: Vec<f64>,
    pub(crate) work: Vec<f64>,
    pub(crate) rot_inertia: Vec<Matrix3<f64>>,
    pub(crate) scratch: UpdateScratch,
    pub(crate) events: Vec<StructureEvent>,
    pub(crate) contact: Option<ContactSystem>,
    /// Contact forces of the current state (6 per node; empty without contact).
    pub(crate) f_contact: Vec<f64>,
    /// Contact step limit delta_max / v_d, s ([`crate::integration::time_step`]); `None` without contact.
    contact_dt_s: Option<f64>,
    pub(crate) external_work_j: f64,
    pub(crate) absolute_work_j: f64,
    /// Mechanical energy of the initial state (reference of the energy-balance check), J.
    pub(crate) initial_energy_j: f64,
    /// Energy-balance excess after the previous step, J.
    pub(crate) previous_excess_j: f64,
    /// Consecutive steps with a growing excess above the limit.
    pub(crate) energy_growth_count: usize,
    pub(crate) element_index: HashMap<u64, usize>,
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Structure {
    /// Builds the model from a validated setup and computes the initial acceleration
    /// a_0 = M^-1 (F(0) - R_0) (R_0 = 0: the initial configuration is stress-free).
    pub fn new(setup: StructureSetup) -> Result<Structure, StructureError> {
        setup.validate()?;
        let (model, state, v) = Model::build(&setup)?;
        let n = 6 * model.nodes.len();
        let system = SparseSystem::new(
            model.nodes.len(),
            &model.element_pairs(),
            &[],
            &model.fixed_dofs(),
        );
        let contact =
            setup.params.contact.enabled.then(|| {
                ContactSystem::new(&setup.params.contact, &setup.walls, &model, &state, &v)
            });
        let contact_dt_s = contact.as_ref().and_then(|_| {
            time_step::limits(&model, std::iter::empty(), Some(&setup.params.contact)).contact_dt_s
        });
        let f_contact = if contact.is_some() {
            vec![0.0; n]
        } else {
            Vec::new()
        };
        let element_index = model
            .elements
            .iter()
            .enumerate()
            .map(|(k, e)| (e.id, k))
            .collect();
        let mut s = Structure {
            params: setup.params.clone(),
            gravity: Vector3::from(setup.gravity_m_s2),
            prescribed: setup.prescribed_loads.clone(),
            next: state.clone(),
            state,
            model,
            a: vec![0.0; n],
            v,
            time_s: 0.0,
            step: 0,
            epoch: 0,
            system,
            pattern_dirty: false,
            contact_pairs: BTreeSet::new(),
            mats: ElementMatrices::default(),
            r_int: vec![0.0; n],
            f_ext: vec![0.0; n],
            f_prev: vec![0.0; n],
            rhs: vec![0.0; n],
            du: vec![0.0; n],
            work: vec![0.0; n],
            rot_inertia: Vec::new(),
            scratch: UpdateScratch::default(),
            events: Vec::new(),
            contact,
            f_contact,
            contact_dt_s,
            external_work_j: 0.0,
            absolute_work_j: 0.0,
            initial_energy_j: 0.0,
            previous_excess_j: 0.0,
            energy_growth_count: 0,
            element_index,
        };
        s.refresh_element_matrices();
        if let Some(c) = s.contact.as_mut() {
            c.detect(&s.model, &s.state, &s.v);
        }
        s.external_forces(0.0, &[])?;
        s.f_prev.copy_from_slice(&s.f_ext);
        s.initial_acceleration();
        s.initial_energy_j = s.energies().mechanical_j();
        Ok(s)
    }

    /// Element matrices, internal force R and rotational inertia of the current state.
    pub(crate) fn refresh_element_matrices(&mut self) {
        let with_elastic = self.params.damping.stiffness_coefficient_s > 0.0;
        compute_element_matrices(
            &self.model,
            &self.state,
            self.params.geometric_nonlinearity,
            with_elastic,
            &mut self.mats,
        );
        assemble_internal_force(&self.model, &self.mats, &mut self.r_int);
        rotational_inertia_blocks(&self.model, &self.state, &mut self.rot_inertia);
    }

    /// a = M^-1 (F - R) node by node (lumped masses; rotational blocks restricted to the free DOFs).
    fn initial_acceleration(&mut self) {
        for (k, node) in self.model.nodes.iter().enumerate() {
            for d in 0..3 {
                let i = 6 * k + d;
                self.a[i] = if node.fixed[d] || node.mass <= 0.0 {
                    0.0
                } else {
                    (self.f_ext[i] + self.contact_force(i) - self.r_int[i]) / node.mass
                };
            }
            let mut j = self.rot_inertia[k];
            let mut rhs = Vector3::zeros();
            for d in 0..3 {
                let i = 6 * k + 3 + d;
                rhs[d] = self.f_ext[i] + self.contact_force(i) - self.r_int[i];
                if node.fixed[3 + d] {
                    for c in 0..3 {
                        j[(d, c)] = 0.0;
                        j[(c, d)] = 0.0;
                    }
                    j[(d, d)] = 1.0;
                    rhs[d] = 0.0;
                }
            }
            let alpha = j
                .try_inverse()
                .map(|ji| ji * rhs)
                .unwrap_or_else(Vector3::zeros);
            for d in 0..3 {
                self.a[6 * k + 3 + d] = alpha[d];
            }
        }
    }

    /// Contact force on DOF `i` (0 without contact).
    fn contact_force(&self, i: usize) -> f64 {
        self.f_contact.get(i).copied().unwrap_or(0.0)
    }

    /// External forces at time `t_s` into `f_ext`: self-weight, prescribed loads and coupling point
    /// loads (eqs. (22)–(23)); the explicit contact forces of the current state go to `f_contact`.
    fn external_forces(&mut self, t_s: f64, loads: &[PointLoad]) -> Result<(), StructureError> {
        self.f_ext.iter_mut().for_each(|x| *x = 0.0);
        add_gravity(&self.model, &self.gravity, &mut self.f_ext);
        add_prescribed(&self.model, &self.prescribed, t_s, None, &mut self.f_ext);
        for l in loads {
            let e =
                *self
                    .element_index
                    .get(&l.element_id)
                    .ok_or(StructureError::UnknownElement {
                        element_id: l.element_id,
                        step: self.step,
                    })?;
            if !(l.xi.is_finite() && (-1.0..=1.0).contains(&l.xi)) {
                return Err(StructureError::InvalidArgument {
                    quantity: format!("point load xi (element {})", l.element_id),
                    value: l.xi.to_string(),
                    reason: "must be in [-1, 1]".into(),
                    step: self.step,
                });
            }
            if !l.force_n.iter().all(|f| f.is_finite()) {
                return Err(StructureError::InvalidArgument {
                    quantity: format!("point load force_n (element {})", l.element_id),
                    value: format!("{:?}", l.force_n),
                    reason: "must be finite".into(),
                    step: self.step,
                });
            }
            add_point_force(&self.model, e, l.xi, &l.force_n, &mut self.f_ext);
        }
        if let Some(c) = self.contact.as_ref() {
            self.f_contact.iter_mut().for_each(|x| *x = 0.0);
            c.add_forces(&self.model, &mut self.f_contact);
        }
        Ok(())
    }

    /// Rebuilds the sparsity pattern if the topology (fracture) or the contact couplings changed.
    pub(crate) fn ensure_pattern(&mut self) {
        if self.pattern_dirty {
            self.rebuild_pattern();
        }
    }

    pub(crate) fn rebuild_pattern(&mut self) {
        let pairs: Vec<(usize, usize)> = self.contact_pairs.iter().copied().collect();
        self.system = SparseSystem::new(
            self.model.nodes.len(),
            &self.model.element_pairs(),
            &pairs,
            &self.model.fixed_dofs(),
        );
        self.pattern_dirty = false;
    }

    /// Adds the lumped mass matrix times `factor` to K_eff (translation diagonal, rotational 3x3 blocks).
    fn add_mass_to_system(&mut self, factor: f64) {
        for (k, node) in self.model.nodes.iter().enumerate() {
            let mut block = [[0.0; 6]; 6];
            for (d, row) in block.iter_mut().enumerate().take(3) {
                row[d] = factor * node.mass;
            }
            let j = &self.rot_inertia[k];
            for r in 0..3 {
                for c in r..3 {
                    block[3 + r][3 + c] = factor * j[(r, c)];
                }
            }
            self.system.add_node_block(k, &block);
        }
    }

    /// y += M x.
    fn mass_matvec_add(&self, scale: f64, x: &[f64], y: &mut [f64]) {
        for (k, node) in self.model.nodes.iter().enumerate() {
            for d in 0..3 {
                y[6 * k + d] += scale * node.mass * x[6 * k + d];
            }
            let w = Vector3::new(x[6 * k + 3], x[6 * k + 4], x[6 * k + 5]);
            let jw = self.rot_inertia[k] * w;
            for d in 0..3 {
                y[6 * k + 3 + d] += scale * jw[d];
            }
        }
    }

    /// Advances t_n -> t_n+1 by `dt` with the coupling's point loads of this window (element id, xi,
    /// force), plus self-weight, prescribed loads and contact (seed eq. (14), §3.1 increments).
    pub fn step(&mut self, dt: f64, loads: &[PointLoad]) -> Result<StepStats, StructureError> {
        let t_start = Instant::now();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(StructureError::InvalidArgument {
                quantity: "dt".into(),
                value: dt.to_string(),
                reason: "time step must be finite and positive".into(),
                step: self.step,
            });
        }
        self.check_time_step(dt)?;
        let t1 = self.time_s + dt;
        self.external_forces(t1, loads)?;
        let nm = NewmarkCoefficients::new(self.params.newmark_beta, self.params.newmark_delta, dt);
        let a0 = self.params.damping.mass_coefficient_per_s;
        let a1 = self.params.damping.stiffness_coefficient_s;

        // --- assembly of K_eff = K_t + c0 M + c1 C (+ contact) and the rhs
        let t_asm = Instant::now();
        if let Some(c) = self.contact.as_ref() {
            let before = self.contact_pairs.len();
            c.coupled_node_pairs(&self.model, &mut self.contact_pairs);
            if self.contact_pairs.len() != before {
                self.pattern_dirty = true;
            }
        }
        self.ensure_pattern();
        self.system.clear();
        for e in 0..self.model.elements.len() {
            self.system.add_element(e, &self.mats.tangent[e], 1.0);
            if a1 > 0.0 {
                self.system
                    .add_element(e, &self.mats.elastic[e], nm.c1 * a1);
            }
        }
        self.add_mass_to_system(nm.c0 + nm.c1 * a0);
        if let Some(c) = self.contact.as_ref() {
            let sys = &mut self.system;
            c.for_each_matrix_entry(&self.model, nm.c1, |r, col, val| {
                if r <= col {
                    sys.add_entry(r, col, val);
                }
            });
        }
        self.system.set_fixed_diagonal();
        // rhs = F - R + M (c2 v + c3 a) + C (c4 v + c5 a)
        for i in 0..self.rhs.len() {
            self.rhs[i] = self.f_ext[i] - self.r_int[i];
            self.work[i] = nm.mass_rhs(self.v[i], self.a[i]);
        }
        for (r, f) in self.rhs.iter_mut().zip(&self.f_contact) {
            *r += f;
        }
        let mut rhs = std::mem::take(&mut self.rhs);
        let mut work = std::mem::take(&mut self.work);
        self.mass_matvec_add(1.0, &work, &mut rhs);
        if a0 > 0.0 || a1 > 0.0 || self.contact.is_some() {
            for (i, w) in work.iter_mut().enumerate() {
                *w = nm.damping_rhs(self.v[i], self.a[i]);
            }
            if a0 > 0.0 {
                self.mass_matvec_add(a0, &work, &mut rhs);
            }
            if a1 > 0.0 {
                element_matvec_add(&self.model, &self.mats.elastic, a1, &work, &mut rhs);
            }
            if let Some(c) = self.contact.as_ref() {
                c.damping_matvec_add(&self.model, &work, &mut rhs);
            }
        }
        for (i, r) in rhs.iter_mut().enumerate() {
            if self.system.is_fixed(i) {
                *r = 0.0;
            }
        }
        let assembly_s = t_asm.elapsed().as_secs_f64();

        // --- factorise (symbolic analysis reused) and solve
        let t_fac = Instant::now();
        let symbolic = match self.system.factorize() {
            Ok(sym) => sym,
            Err(reason) => {
                // keep the buffers in place: the structure stays usable (unchanged) after an error
                self.rhs = rhs;
                self.work = work;
                return Err(StructureError::Factorization {
                    step: self.step + 1,
                    reason,
                });
            }
        };
        let factorization_s = t_fac.elapsed().as_secs_f64();
        let t_sol = Instant::now();
        self.system.solve_in_place(&mut rhs);
        let solve_s = t_sol.elapsed().as_secs_f64();
        std::mem::swap(&mut self.du, &mut rhs);
        self.rhs = rhs;
        self.work = work;
        if !finite(&self.du) {
            return Err(StructureError::NonFinite {
                quantity: "displacement increment".into(),
                step: self.step + 1,
                time_s: self.time_s,
            });
        }
        let max_inc = (0..self.model.nodes.len())
            .map(|k| Vector3::new(self.du[6 * k], self.du[6 * k + 1], self.du[6 * k + 2]).norm())
            .fold(0.0, f64::max);
        if max_inc > self.params.divergence_limit_m {
            return Err(StructureError::Divergence {
                max_increment_m: max_inc,
                limit_m: self.params.divergence_limit_m,
                step: self.step + 1,
            });
        }
        let (max_rot, rot_node) = (0..self.model.nodes.len())
            .map(|k| {
                let r = Vector3::new(self.du[6 * k + 3], self.du[6 * k + 4], self.du[6 * k + 5]);
                (r.norm(), k)
            })
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        if max_rot > self.params.rotation_increment_limit_rad {
            return Err(StructureError::RotationIncrement {
                rotation_rad: max_rot,
                limit_rad: self.params.rotation_increment_limit_rad,
                node_id: self.model.nodes[rot_node].id,
                step: self.step + 1,
            });
        }

        // --- Newmark update (15')-(16'), state update, internal forces, hinges, fracture
        let t_upd = Instant::now();
        for i in 0..self.du.len() {
            let (a_new, v_new) = if self.system.is_fixed(i) {
                (0.0, 0.0)
            } else {
                (
                    nm.acceleration(self.du[i], self.v[i], self.a[i]),
                    nm.velocity(self.du[i], self.v[i], self.a[i]),
                )
            };
            self.a[i] = a_new;
            self.v[i] = v_new;
        }
        // work of the loads with the Newmark weights: the velocity update (16') applies the impulse
        // dt [(1 - delta) a_n + delta a_n+1], i.e. the load (1 - delta) F_n + delta F_n+1 over the step
        // (trapezoidal for delta = 1/2); with it a load that jumps inside a step is not under-counted
        let (w0, w1) = (1.0 - self.params.newmark_delta, self.params.newmark_delta);
        let mut w = 0.0;
        for i in 0..self.du.len() {
            w += (w0 * self.f_prev[i] + w1 * self.f_ext[i]) * self.du[i];
        }
        self.external_work_j += w;
        self.absolute_work_j += w.abs();
        self.f_prev.copy_from_slice(&self.f_ext);
        self.next.clone_from(&self.state);
        let changes = advance(
            &self.model,
            &self.params,
            &self.state,
            &self.du,
            &mut self.next,
            &mut self.scratch,
        );
        std::mem::swap(&mut self.state, &mut self.next);
        self.time_s = t1;
        self.step += 1;
        let fractures = self.fracture_checks();
        self.refresh_element_matrices();
        if !finite(&self.r_int) || !finite(&self.v) {
            return Err(StructureError::NonFinite {
                quantity: "internal force or velocity".into(),
                step: self.step,
                time_s: self.time_s,
            });
        }
        let update_s = t_upd.elapsed().as_secs_f64();

        // --- contact detection for the next step
        let t_con = Instant::now();
        let active = match self.contact.as_mut() {
            Some(c) => c.detect(&self.model, &self.state, &self.v),
            None => 0,
        };
        let contact_s = t_con.elapsed().as_secs_f64();
        self.check_penetration()?;
        if self.params.energy_check {
            self.check_energy_balance()?;
        }
        Ok(StepStats {
            step: self.step,
            time_s: self.time_s,
            wall_s: t_start.elapsed().as_secs_f64(),
            assembly_s,
            factorization_s,
            solve_s,
            update_s,
            contact_s,
            symbolic_factorization: symbolic,
            dofs: self.system.n_dofs(),
            nnz: self.system.nnz(),
            elements: self.model.elements.len(),
            plastic_hinges: self.plastic_hinge_count(),
            hinges_formed: changes.formed,
            hinges_unloaded: changes.unloaded,
            fractures,
            active_contacts: active,
            max_increment_m: max_inc,
            max_rotation_increment_rad: max_rot,
        })
    }

    /// Eq. (17) on every element that can fracture; splits and records the events. Returns the count.
    fn fracture_checks(&mut self) -> usize {
        let mut hits = Vec::new();
        for (e, el) in self.model.elements.iter().enumerate() {
            if el.fractured {
                continue;
            }
            let Some(cv) = self.model.members[el.member].fracture.as_ref() else {
                continue;
            };
            let (f, ratios) = fracture_index(
                &self.state.elems[e].strain,
                cv,
                self.params.fracture_axial_tension_only,
            );
            if f >= 1.0 {
                hits.push((e, f, ratios));
            }
        }
        for &(e, f, ratios) in &hits {
            let end = fracture_end(self.state.elems[e].hinge, self.model.elements[e].role);
            let node = self.model.elements[e].nodes[end.node_slot()];
            let others: Vec<usize> = (0..self.model.elements.len())
                .filter(|&k| k != e && self.model.elements[k].nodes.contains(&node))
                .collect();
            let position = self.state.nodes[node].pos;
            let before = self.totals();
            let split = split_element(
                &mut self.model,
                &mut self.state,
                &mut self.v,
                &mut self.a,
                e,
                end,
            );
            if let (Some(_), Some(c)) = (split, self.contact.as_mut()) {
                c.exempt_after_split(&self.model, &self.state, &self.v, e, &others);
            }
            let after = self.totals();
            let el = &self.model.elements[e];
            self.events.push(StructureEvent::Fracture(FractureEvent {
                time_s: self.time_s,
                step: self.step,
                member: el.member,
                member_name: self.model.members[el.member].name.clone(),
                element_id: el.id,
                node_id: self.model.nodes[node].id,
                new_node_id: split.map(|s| self.model.nodes[s.new_node].id),
                position_m: position.into(),
                ratios,
                criterion: f,
                balance: SplitBalance {
                    mass_kg: [before.0, after.0],
                    linear_momentum: [before.1, after.1],
                    angular_momentum: [before.2, after.2],
                },
            }));
        }
        if !hits.is_empty() {
            let n = 6 * self.model.nodes.len();
            for buf in [
                &mut self.r_int,
                &mut self.f_ext,
                &mut self.f_prev,
                &mut self.rhs,
                &mut self.du,
                &mut self.work,
            ] {
                buf.resize(n, 0.0);
            }
            if self.contact.is_some() {
                self.f_contact.resize(n, 0.0);
            }
            self.next = self.state.clone();
            self.pattern_dirty = true;
            self.epoch += 1;
        }
        hits.len()
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Topology epoch: bumps on every fracture (segments change).
    pub fn topology_epoch(&self) -> u64 {
        self.epoch
    }

    /// Takes the events recorded since the last call.
    pub fn take_events(&mut self) -> Vec<StructureEvent> {
        std::mem::take(&mut self.events)
    }

    /// Number of original members.
    pub fn member_count(&self) -> usize {
        self.model.members.len()
    }

    /// Number of live elements.
    pub fn element_count(&self) -> usize {
        self.model.elements.len()
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.model.nodes.len()
    }

    /// Number of elements with an active plastic hinge.
    pub(crate) fn plastic_hinge_count(&self) -> usize {
        self.state
            .elems
            .iter()
            .filter(|e| e.hinge.is_some())
            .count()
    }

    pub(crate) fn node_vec(v: &[f64], k: usize) -> [f64; 3] {
        [v[6 * k], v[6 * k + 1], v[6 * k + 2]]
    }

    /// Current element geometry for the coupling, one entry per live element.
    pub fn segments(&self) -> impl Iterator<Item = Segment> + '_ {
        self.model.elements.iter().enumerate().map(move |(e, el)| {
            let st = &self.state.elems[e];
            let sec = &self.model.members[el.member].section;
            let [a, b] = el.nodes;
            Segment {
                element_id: el.id,
                member: el.member,
                end_positions_m: [
                    self.state.nodes[a].pos.into(),
                    self.state.nodes[b].pos.into(),
                ],
                end_velocities_m_s: [Self::node_vec(&self.v, a), Self::node_vec(&self.v, b)],
                axis_x: st.frame.column(0).into_owned().into(),
                width_m: sec.width_m,
                depth_m: sec.depth_m,
                member_fractured: self.model.members[el.member].fractured,
            }
        })
    }

    /// Element snapshots for output.
    pub fn elements(&self) -> impl Iterator<Item = ElementView> + '_ {
        self.model.elements.iter().enumerate().map(move |(e, el)| {
            let st = &self.state.elems[e];
            let sec = &self.model.members[el.member].section;
            let [a, b] = el.nodes;
            ElementView {
                element_id: el.id,
                member: el.member,
                node_ids: [self.model.nodes[a].id, self.model.nodes[b].id],
                end_positions_m: [
                    self.state.nodes[a].pos.into(),
                    self.state.nodes[b].pos.into(),
                ],
                end_displacements_m: [
                    (self.state.nodes[a].pos - self.model.nodes[a].x0).into(),
                    (self.state.nodes[b].pos - self.model.nodes[b].x0).into(),
                ],
                axis_x: st.frame.column(0).into_owned().into(),
                width_m: sec.width_m,
                depth_m: sec.depth_m,
                section_forces: st.sigma,
                end_section_forces: [
                    forces_at(&st.sigma, -st.s, st.length, -1.0),
                    forces_at(&st.sigma, -st.s, st.length, 1.0),
                ],
                integration_point: st.s,
                plastic_hinge: st.hinge,
                fractured: el.fractured,
            }
        })
    }

    fn check_member_eta(&self, member: usize, eta: f64) -> Result<(), StructureError> {
        if member >= self.model.members.len() || !(eta.is_finite() && (0.0..=1.0).contains(&eta)) {
            return Err(StructureError::InvalidArgument {
                quantity: "member / eta".into(),
                value: format!("{member} / {eta}"),
                reason: format!(
                    "member must be < {} and eta in [0, 1]",
                    self.model.members.len()
                ),
                step: self.step,
            });
        }
        Ok(())
    }

    /// Current position of the point at `eta` in [0, 1] along the ORIGINAL member, m.
    pub fn position_at(&self, member: usize, eta: f64) -> Result<[f64; 3], StructureError> {
        self.check_member_eta(member, eta)?;
        let (e, xi) = member_point(&self.model, member, eta);
        let [a, b] = self.model.elements[e].nodes;
        let p = self.state.nodes[a].pos * (0.5 * (1.0 - xi))
            + self.state.nodes[b].pos * (0.5 * (1.0 + xi));
        Ok(p.into())
    }

    /// Displacement from the initial configuration of the point at `eta` along the ORIGINAL member, m.
    pub fn displacement_at(&self, member: usize, eta: f64) -> Result<[f64; 3], StructureError> {
        self.check_member_eta(member, eta)?;
        let (e, xi) = member_point(&self.model, member, eta);
        let [a, b] = self.model.elements[e].nodes;
        let (w1, w2) = (0.5 * (1.0 - xi), 0.5 * (1.0 + xi));
        let p = self.state.nodes[a].pos * w1 + self.state.nodes[b].pos * w2;
        let p0 = self.model.nodes[a].x0 * w1 + self.model.nodes[b].x0 * w2;
        Ok((p - p0).into())
    }

    /// Velocity of the point at `eta` along the ORIGINAL member, m/s.
    pub fn velocity_at(&self, member: usize, eta: f64) -> Result<[f64; 3], StructureError> {
        self.check_member_eta(member, eta)?;
        let (e, xi) = member_point(&self.model, member, eta);
        let [a, b] = self.model.elements[e].nodes;
        let (w1, w2) = (0.5 * (1.0 - xi), 0.5 * (1.0 + xi));
        Ok(std::array::from_fn(|d| {
            w1 * self.v[6 * a + d] + w2 * self.v[6 * b + d]
        }))
    }

    /// Contact step limit delta_max / v_d, s (`None` without contact).
    pub(crate) fn contact_dt_s(&self) -> Option<f64> {
        self.contact_dt_s
    }

    /// Largest contact penetration of the current state, m (0 without contact).
    pub fn max_contact_penetration_m(&self) -> f64 {
        self.contact.as_ref().map_or(0.0, |c| c.max_penetration_m())
    }

    /// Element ids of one original member, in order from its start to its end.
    pub fn member_element_ids(&self, member: usize) -> Result<Vec<u64>, StructureError> {
        self.check_member_eta(member, 0.0)?;
        Ok(self.model.members[member]
            .elements
            .iter()
            .map(|&e| self.model.elements[e].id)
            .collect())
    }
}
