//! Checkpoint and restart: [`Structure::save_state`] writes everything the next step reads,
//! [`Structure::restore`] builds the structure from its setup (as [`Structure::new`]) and puts that
//! state back, so that stepping the restored structure gives the same numbers, bit for bit, as
//! stepping the one that was saved.
//!
//! The payload is encoded with `protocol::codec` (the one module of the workspace that names the
//! binary encoding; it is not self-describing, so the payload types are decoded by the same types
//! only: fields are appended, never reordered). The runtime frames, checksums and writes it
//! (`protocol::checkpoint`); this module only produces and consumes the bytes.
//!
//! # Saved
//!
//! | what | why |
//! |---|---|
//! | the nodes and elements of the model ([`NodeInfo`], [`ElementInfo`]), the members' `fractured` flags, the id counters | fracture changes the topology: it adds nodes, moves an element to a new node, may fix a support node left without elements, and marks elements and members fractured |
//! | the state ([`State`]: node positions and triads, element axes, lengths, section forces, total strains, plastic hinges and integration points) | the plastic state is held there (perfect plasticity in section forces: the hinge end and the force point on the yield surface; no back stress) |
//! | velocities, accelerations, the previous step's external forces `f_prev` | Newmark's update and the load work |
//! | time, step count, topology epoch | |
//! | the node pairs coupled by contacts so far | they stay in the sparsity pattern |
//! | the energy-balance bookkeeping (external and absolute work, reference energy, previous excess, growth count) | history |
//! | the events not yet taken | a window reports them |
//! | the contact state ([`ContactState`]: active contacts, exemptions, neighbour list) | see there |
//!
//! # Rebuilt on restore (same functions of the same inputs, hence the same bits)
//!
//! * the members' sections, yield surfaces, fracture values and element lists, the parameters,
//!   gravity, prescribed loads, walls and the contact step limit: from the setup ([`Structure::new`];
//!   fracture does not change them);
//! * the node masses: recomputed from the element halves, as every split does, and checked against
//!   the saved ones;
//! * the element matrices (tangent, internal force, elastic), the internal force vector R and the
//!   rotational inertia blocks: every step ends by computing them from the model and the state
//!   (`refresh_element_matrices`), and so does restore;
//! * the sparsity pattern and its symbolic factorisation: from the nodes, the elements, the
//!   contact pairs and the fixities, as a step rebuilds them after a fracture or a new contact
//!   pair (the analysis is deterministic; only the diagnostic `StepStats::symbolic_factorization`
//!   of the first step after restore says `true`);
//! * the element id lookup: from the elements.
//!
//! # Not saved: scratch, fully written before it is read
//!
//! `next` (a copy of the state made before every update), `f_ext` and `f_contact` (zeroed and
//! refilled at the start of every step), `rhs`, `du`, `work` (written in full by every step), the
//! update scratch of [`crate::integration::kinematics::UpdateScratch`] (cleared or resized and
//! filled per element before use), and the contact spheres and search lists
//! ([`ContactState`]). They are sized to the restored node count.
//!
//! # Checks on restore
//!
//! The payload must be a structure state of this format, for the same members (names, sections,
//! materials), with the same elements (ids, members, halves, partners, initial lengths, bit for
//! bit) and the same initial nodes (ids and reference positions), and every array must have the
//! length its node or element count asks for; every index must be in range. Anything else (another
//! case, a truncated or corrupt payload) is a [`StructureError::Checkpoint`] naming what does not
//! fit, never a panic.

use std::borrow::Cow;
use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use crate::contact::ContactState;
use crate::error::StructureError;
use crate::model::{ElementInfo, Model, NodeInfo, State};
use crate::setup::StructureSetup;
use crate::structure::Structure;
use crate::views::StructureEvent;

/// First field of every payload: what it is.
const TAG: &str = "structure-proc ASI-Gauss state";
/// Payload format; bumped when a field is added.
const FORMAT: u32 = 1;

/// What a member must have in common with the one the state was saved for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct MemberRecord {
    name: String,
    /// Elastic section stiffness D (6) and mass per length, as bits.
    section_bits: [u64; 7],
    /// Yield capacities as bits (`None`: elastic member).
    yield_bits: Option<[u64; 6]>,
    /// Whether the member can fracture.
    breakable: bool,
    /// At least one of its elements fractured (the only part that changes).
    fractured: bool,
}

impl MemberRecord {
    fn of(model: &Model) -> Vec<MemberRecord> {
        model
            .members
            .iter()
            .map(|m| {
                let d = m.section.elastic_d();
                MemberRecord {
                    name: m.name.clone(),
                    section_bits: std::array::from_fn(|k| {
                        if k < 6 {
                            d[k]
                        } else {
                            m.section.mass_per_length()
                        }
                        .to_bits()
                    }),
                    yield_bits: m.yield_surface.map(|y| y.capacities.map(f64::to_bits)),
                    breakable: m.fracture.is_some(),
                    fractured: m.fractured,
                }
            })
            .collect()
    }
}

/// The payload. Borrowed when saved, owned when restored; the field order is the format.
#[derive(Serialize, Deserialize)]
struct Payload<'a> {
    tag: Cow<'a, str>,
    format: u32,
    members: Vec<MemberRecord>,
    nodes: Cow<'a, [NodeInfo]>,
    elements: Cow<'a, [ElementInfo]>,
    next_node_id: u64,
    next_element_id: u64,
    state: Cow<'a, State>,
    v: Cow<'a, [f64]>,
    a: Cow<'a, [f64]>,
    f_prev: Cow<'a, [f64]>,
    time_s: f64,
    step: u64,
    epoch: u64,
    contact_pairs: Cow<'a, BTreeSet<(usize, usize)>>,
    external_work_j: f64,
    absolute_work_j: f64,
    initial_energy_j: f64,
    previous_excess_j: f64,
    energy_growth_count: u64,
    events: Cow<'a, [StructureEvent]>,
    contact: Option<ContactState>,
}

fn refused(reason: impl Into<String>) -> StructureError {
    StructureError::Checkpoint {
        reason: reason.into(),
    }
}

/// Refuses unless `ok`, with the reason built lazily.
fn ensure(ok: bool, reason: impl FnOnce() -> String) -> Result<(), StructureError> {
    if ok { Ok(()) } else { Err(refused(reason())) }
}

fn all_finite(name: &str, v: &[f64]) -> Result<(), StructureError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(k) => Err(refused(format!("{name}[{k}] is not finite"))),
    }
}

impl Structure {
    /// Appends the state after the steps taken so far to `out` (see the module documentation for
    /// what is in it). Restored with [`Structure::restore`] into a structure built from the same
    /// setup, the next steps give the same results bit for bit.
    pub fn save_state(&self, out: &mut Vec<u8>) -> Result<(), StructureError> {
        let payload = Payload {
            tag: Cow::Borrowed(TAG),
            format: FORMAT,
            members: MemberRecord::of(&self.model),
            nodes: Cow::Borrowed(&self.model.nodes),
            elements: Cow::Borrowed(&self.model.elements),
            next_node_id: self.model.next_node_id,
            next_element_id: self.model.next_element_id,
            state: Cow::Borrowed(&self.state),
            v: Cow::Borrowed(&self.v),
            a: Cow::Borrowed(&self.a),
            f_prev: Cow::Borrowed(&self.f_prev),
            time_s: self.time_s,
            step: self.step,
            epoch: self.epoch,
            contact_pairs: Cow::Borrowed(&self.contact_pairs),
            external_work_j: self.external_work_j,
            absolute_work_j: self.absolute_work_j,
            initial_energy_j: self.initial_energy_j,
            previous_excess_j: self.previous_excess_j,
            energy_growth_count: self.energy_growth_count as u64,
            events: Cow::Borrowed(&self.events),
            contact: self.contact.as_ref().map(|c| c.save_state()),
        };
        protocol::codec::append_bytes(&payload, out)
            .map_err(|e| refused(format!("cannot encode the state: {e}")))
    }

    /// Builds the structure from `setup` (as [`Structure::new`]) and replaces its state by `state`,
    /// a payload of [`Structure::save_state`] written for the same setup. A payload of another
    /// case, of another format, truncated or corrupt is refused with
    /// [`StructureError::Checkpoint`].
    pub fn restore(setup: StructureSetup, state: &[u8]) -> Result<Structure, StructureError> {
        let mut s = Structure::new(setup)?;
        let ((tag, format), _) = protocol::codec::from_bytes_prefix::<(String, u32)>(state)
            .map_err(|e| {
                refused(format!(
                    "not a structure state ({} bytes): {e}",
                    state.len()
                ))
            })?;
        ensure(tag == TAG, || {
            format!(
                "not a structure state ({} bytes; it starts with {:?}, not {TAG:?})",
                state.len(),
                tag.chars().take(40).collect::<String>()
            )
        })?;
        ensure(format == FORMAT, || {
            format!("state format {format}, this build reads format {FORMAT}")
        })?;
        let p: Payload<'static> = protocol::codec::from_bytes(state).map_err(|e| {
            refused(format!(
                "the structure state ({} bytes) cannot be decoded: {e}",
                state.len()
            ))
        })?;
        s.check_payload(&p)?;
        s.install(p)?;
        Ok(s)
    }

    /// Checks that a decoded payload fits the structure just built from the setup.
    fn check_payload(&self, p: &Payload<'_>) -> Result<(), StructureError> {
        let m0 = &self.model;
        let built = MemberRecord::of(m0);
        ensure(p.members.len() == built.len(), || {
            format!(
                "the state has {} members, the case {}",
                p.members.len(),
                built.len()
            )
        })?;
        for (k, (saved, case)) in p.members.iter().zip(&built).enumerate() {
            let (saved_static, case_static) = (
                MemberRecord {
                    fractured: false,
                    ..saved.clone()
                },
                MemberRecord {
                    fractured: false,
                    ..case.clone()
                },
            );
            ensure(saved_static == case_static, || {
                format!(
                    "member {k} `{}` of the state is not member {k} `{}` of the case \
                     (name, section, material)",
                    saved.name, case.name
                )
            })?;
        }
        let (nn, ne, nn0) = (p.nodes.len(), p.elements.len(), m0.nodes.len());
        ensure(ne == m0.elements.len(), || {
            format!(
                "the state has {ne} elements, the case {}",
                m0.elements.len()
            )
        })?;
        ensure(nn >= nn0, || {
            format!("the state has {nn} nodes, fewer than the case's {nn0}")
        })?;
        for (k, n) in p.nodes.iter().enumerate() {
            ensure(n.id == k as u64, || format!("node {k} has id {}", n.id))?;
            if let Some(n0) = m0.nodes.get(k) {
                ensure(n.x0.map(f64::to_bits) == n0.x0.map(f64::to_bits), || {
                    format!(
                        "node {k} of the state starts at {:?}, the case's at {:?}",
                        n.x0.as_slice(),
                        n0.x0.as_slice()
                    )
                })?;
            }
        }
        for (k, (el, el0)) in p.elements.iter().zip(&m0.elements).enumerate() {
            ensure(
                el.id == el0.id
                    && el.member == el0.member
                    && el.role == el0.role
                    && el.partner == el0.partner
                    && el.l0.to_bits() == el0.l0.to_bits(),
                || format!("element {k} (id {}) of the state is not the case's", el.id),
            )?;
            ensure(
                el.nodes.iter().all(|&n| n < nn) && el.nodes[0] != el.nodes[1],
                || format!("element {k} has nodes {:?} of {nn}", el.nodes),
            )?;
            ensure(!el.fractured || p.members[el.member].fractured, || {
                format!("element {k} is fractured but its member is not")
            })?;
        }
        ensure(
            p.next_node_id == nn as u64 && p.next_element_id == m0.next_element_id,
            || {
                format!(
                    "id counters {} / {} for {nn} nodes / {} element ids",
                    p.next_node_id, p.next_element_id, m0.next_element_id
                )
            },
        )?;
        ensure(
            p.state.nodes.len() == nn && p.state.elems.len() == ne,
            || {
                format!(
                    "the state holds {} node and {} element states for {nn} nodes and {ne} elements",
                    p.state.nodes.len(),
                    p.state.elems.len()
                )
            },
        )?;
        for (name, v) in [("v", &p.v), ("a", &p.a), ("f_prev", &p.f_prev)] {
            ensure(v.len() == 6 * nn, || {
                format!("{name} has {} values for {nn} nodes (6 each)", v.len())
            })?;
            all_finite(name, v)?;
        }
        for (k, st) in p.state.elems.iter().enumerate() {
            let member = &m0.members[m0.elements[k].member];
            ensure(st.hinge.is_none() || member.yield_surface.is_some(), || {
                format!("element {k} has a plastic hinge but its member is elastic")
            })?;
        }
        if let Some(&(a, b)) = p.contact_pairs.iter().find(|&&(a, b)| a > b || b >= nn) {
            return Err(refused(format!(
                "contact node pair ({a}, {b}) out of {nn} nodes"
            )));
        }
        all_finite("time", &[p.time_s])?;
        ensure(p.contact.is_some() == self.contact.is_some(), || {
            format!(
                "the state was saved with contact {}, the case has it {}",
                if p.contact.is_some() { "on" } else { "off" },
                if self.contact.is_some() { "on" } else { "off" }
            )
        })?;
        Ok(())
    }

    /// Puts a checked payload in place and rebuilds what is derived from it.
    fn install(&mut self, p: Payload<'static>) -> Result<(), StructureError> {
        for (m, r) in self.model.members.iter_mut().zip(&p.members) {
            m.fractured = r.fractured;
        }
        self.model.nodes = p.nodes.into_owned();
        self.model.elements = p.elements.into_owned();
        self.model.next_node_id = p.next_node_id;
        let masses: Vec<u64> = self.model.nodes.iter().map(|n| n.mass.to_bits()).collect();
        self.model.recompute_masses();
        if let Some(k) =
            (0..masses.len()).find(|&k| self.model.nodes[k].mass.to_bits() != masses[k])
        {
            return Err(refused(format!(
                "node {k} has mass {} kg, its elements give {} kg",
                f64::from_bits(masses[k]),
                self.model.nodes[k].mass
            )));
        }
        if let (Some(c), Some(saved)) = (self.contact.as_mut(), p.contact) {
            c.restore_state(&self.model, saved).map_err(refused)?;
        }
        self.state = p.state.into_owned();
        self.next = self.state.clone();
        self.v = p.v.into_owned();
        self.a = p.a.into_owned();
        self.f_prev = p.f_prev.into_owned();
        self.time_s = p.time_s;
        self.step = p.step;
        self.epoch = p.epoch;
        self.contact_pairs = p.contact_pairs.into_owned();
        self.external_work_j = p.external_work_j;
        self.absolute_work_j = p.absolute_work_j;
        self.initial_energy_j = p.initial_energy_j;
        self.previous_excess_j = p.previous_excess_j;
        self.energy_growth_count = usize::try_from(p.energy_growth_count)
            .map_err(|_| refused("energy growth count out of range"))?;
        self.events = p.events.into_owned();
        let n = 6 * self.model.nodes.len();
        for buf in [
            &mut self.r_int,
            &mut self.f_ext,
            &mut self.rhs,
            &mut self.du,
            &mut self.work,
        ] {
            buf.clear();
            buf.resize(n, 0.0);
        }
        if self.contact.is_some() {
            self.f_contact.clear();
            self.f_contact.resize(n, 0.0);
        }
        self.element_index = self
            .model
            .elements
            .iter()
            .enumerate()
            .map(|(k, e)| (e.id, k))
            .collect();
        self.refresh_element_matrices();
        self.rebuild_pattern();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::{
        ContactWall, FractureCriticalValues, Material, MemberDef, PointLoad, RectSection, Support,
    };

    const DT: f64 = 5e-4;

    /// A 0.3 m member of the seed's prism section (0.05 m square, 2 ASI-Gauss members) from
    /// `start` to `end`, fixed at its start, gravity on.
    fn post(start: [f64; 3], end: [f64; 3], material: Material) -> StructureSetup {
        let mut s = StructureSetup {
            gravity_m_s2: [0.0, 0.0, -9.8],
            ..Default::default()
        };
        s.members.push(MemberDef {
            name: "prism".into(),
            start_m: start,
            end_m: end,
            section: RectSection {
                width_m: 0.05,
                depth_m: 0.05,
                shear_correction: None,
            },
            orientation: None,
            material,
            support_start: Support::Fixed,
            support_end: Support::Free,
            asi_members: Some(2),
            initial_velocity_m_s: [0.0; 3],
        });
        s
    }

    /// The seed's prism standing on the floor.
    fn prism(material: Material) -> StructureSetup {
        post([0.4, 0.1, 0.0], [0.4, 0.1, 0.3], material)
    }

    /// Table 2 material with M_p = 3.1 N m and critical curvatures of 2 /m (as the fracture tests).
    fn breakable() -> Material {
        let mut m = Material::seed_table2();
        m.yield_stress_pa = Some(1e5);
        m.fracture = Some(FractureCriticalValues {
            curvature_x_per_m: Some(2.0),
            curvature_y_per_m: Some(2.0),
            ..Default::default()
        });
        m
    }

    /// (a) elastic, with Rayleigh damping (the elastic element matrices and the damping terms).
    fn elastic() -> StructureSetup {
        let mut m = Material::seed_table2();
        m.yield_stress_pa = None;
        let mut s = prism(m);
        s.params.damping.mass_coefficient_per_s = 0.5;
        s.params.damping.stiffness_coefficient_s = 1e-4;
        s
    }

    /// (b) yields: a plastic hinge forms at the base, no fracture.
    fn plastic() -> StructureSetup {
        prism(breakable())
    }

    /// (c) fractures at the base.
    fn breaking() -> StructureSetup {
        let mut s = prism(breakable());
        s.params.fracture = true;
        s
    }

    /// (d) a horizontal cantilever 2 mm above the floor (contact on, the floor a wall), pushed
    /// down at its tip: the tip touches the floor, the member breaks at its support, the split
    /// leaves exemptions, and the piece lands.
    fn breaking_on_floor() -> StructureSetup {
        let z = 0.025 + 0.002;
        let mut s = post([0.0, 0.0, z], [0.3, 0.0, z], breakable());
        s.params.fracture = true;
        s.params.contact.enabled = true;
        s.walls = vec![ContactWall::Plane {
            point_m: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
        }];
        s
    }

    /// (d) two free members crossing 3 cm apart, one moving down at 1.5 m/s: member-member
    /// contact.
    fn crossing() -> StructureSetup {
        let mut s = StructureSetup::default();
        let mut a = MemberDef::free_seed([-0.3, 0.0, 0.0], [0.3, 0.0, 0.0], (0.05, 0.05), 2);
        a.name = "a".into();
        let mut b = MemberDef::free_seed([0.0, -0.3, 0.08], [0.0, 0.3, 0.08], (0.05, 0.05), 2);
        b.name = "b".into();
        b.initial_velocity_m_s = [0.0, 0.0, -1.5];
        s.members = vec![a, b];
        s.params.contact.enabled = true;
        // a floor that member a's spheres overlap from the start: exempt until they leave it
        s.walls = vec![ContactWall::Plane {
            point_m: [0.0, 0.0, -0.02],
            normal: [0.0, 0.0, 1.0],
        }];
        s
    }

    /// A case: the setup and the coupling's load, a tip load `peak` N along `dir`, ramped over
    /// 0.05 s.
    #[derive(Clone, Copy)]
    struct Case {
        build: fn() -> StructureSetup,
        peak: f64,
        dir: [f64; 3],
    }

    /// One window with the point loads the coupling would pass for the window starting now (as
    /// the participant advances: `step_subdivided`): the tip load and a small load along the
    /// member.
    fn window(s: &mut Structure, c: Case) {
        let ids = s.member_element_ids(0).unwrap();
        let f = c.peak * (s.time_s() / 0.05).min(1.0);
        let loads = [
            PointLoad {
                element_id: *ids.last().unwrap(),
                xi: 1.0,
                force_n: c.dir.map(|d| d * f),
            },
            PointLoad {
                element_id: ids[1],
                xi: -0.3,
                force_n: [0.0, -0.1 * f, 0.05 * f],
            },
        ];
        s.step_subdivided(DT, &loads, 6).unwrap();
    }

    fn bits(out: &mut Vec<u64>, v: &[f64]) {
        out.extend(v.iter().map(|x| x.to_bits()));
    }

    /// Every number the next step reads or a window reports, as bits: the saved state and the
    /// caches rebuilt on restore (R, element matrices, rotational inertia, pattern size), the
    /// segments and the energies.
    fn fingerprint(s: &Structure) -> Vec<u64> {
        let mut out = vec![s.time_s.to_bits(), s.step, s.epoch];
        for (n, st) in s.model.nodes.iter().zip(&s.state.nodes) {
            out.push(n.id);
            bits(&mut out, n.x0.as_slice());
            out.extend(n.fixed.map(u64::from));
            out.push(n.mass.to_bits());
            bits(&mut out, st.pos.as_slice());
            bits(&mut out, st.triad.as_slice());
        }
        for (el, st) in s.model.elements.iter().zip(&s.state.elems) {
            out.extend([el.id, el.nodes[0] as u64, el.nodes[1] as u64]);
            out.push(u64::from(el.fractured));
            bits(&mut out, st.frame.as_slice());
            bits(&mut out, &st.sigma);
            bits(&mut out, &st.strain);
            bits(&mut out, &[st.length, st.s]);
            out.push(st.hinge.map_or(0, |h| h as u64 + 1));
        }
        out.extend(s.model.members.iter().map(|m| u64::from(m.fractured)));
        for v in [&s.v, &s.a, &s.f_prev, &s.r_int] {
            bits(&mut out, v);
        }
        for k in s.mats.tangent.iter().chain(&s.mats.elastic) {
            bits(&mut out, k.as_slice());
        }
        for f in &s.mats.internal {
            bits(&mut out, f.as_slice());
        }
        for j in &s.rot_inertia {
            bits(&mut out, j.as_slice());
        }
        out.extend(
            s.contact_pairs
                .iter()
                .flat_map(|&(a, b)| [a as u64, b as u64]),
        );
        out.extend([s.system.nnz() as u64, s.system.n_dofs() as u64]);
        bits(
            &mut out,
            &[
                s.external_work_j,
                s.absolute_work_j,
                s.initial_energy_j,
                s.previous_excess_j,
            ],
        );
        out.push(s.energy_growth_count as u64);
        for g in s.segments() {
            out.push(g.element_id);
            for p in g.end_positions_m.iter().chain(&g.end_velocities_m_s) {
                bits(&mut out, p);
            }
            bits(&mut out, &g.axis_x);
            out.push(u64::from(g.member_fractured));
        }
        let e = s.energies();
        bits(&mut out, &[e.kinetic_j, e.strain_j, e.contact_j]);
        out
    }

    fn payload(s: &Structure) -> Vec<u8> {
        let mut out = Vec::new();
        s.save_state(&mut out).unwrap();
        out
    }

    /// Everything compared between two structures: the fingerprint, the payload (with the
    /// contact state and the events), the events and the topology epoch.
    fn assert_same(x: &Structure, y: &Structure, what: &str) {
        assert_eq!(x.topology_epoch(), y.topology_epoch(), "{what}: epoch");
        let (fx, fy) = (fingerprint(x), fingerprint(y));
        assert_eq!(fx.len(), fy.len(), "{what}: fingerprint length");
        if let Some(k) = (0..fx.len()).find(|&k| fx[k] != fy[k]) {
            panic!("{what}: fingerprints differ at {k} of {}", fx.len());
        }
        assert!(payload(x) == payload(y), "{what}: payloads differ");
        let ev = |s: &Structure| protocol::codec::to_bytes(&s.events).unwrap();
        assert!(ev(x) == ev(y), "{what}: events differ");
        assert_eq!(x.events, y.events, "{what}: events differ");
        let cs = |s: &Structure| s.contact.as_ref().map(|c| c.save_state());
        assert!(cs(x) == cs(y), "{what}: contact states differ");
    }

    /// What a structure looked like at a checkpoint.
    struct AtCheckpoint {
        windows: usize,
        hinges: usize,
        epoch: u64,
        contacts: usize,
        events: usize,
    }

    /// Steps `n` windows, saving after each of `ks` windows and restoring into a new structure
    /// that is stepped alongside (the events are never taken, so the saved ones are compared too);
    /// at the end, and right after each restore, the restored structures must equal the one that
    /// ran through, bit for bit. Returns what was seen at the checkpoints, and the end state.
    fn restart(c: Case, ks: &[usize], n: usize) -> (Vec<AtCheckpoint>, Structure) {
        let mut run = Structure::new((c.build)()).unwrap();
        let mut restored: Vec<Structure> = Vec::new();
        let mut seen = Vec::new();
        for w in 0..n {
            if ks.contains(&w) {
                let r = Structure::restore((c.build)(), &payload(&run)).unwrap();
                assert_same(&run, &r, &format!("right after restoring at {w}"));
                seen.push(AtCheckpoint {
                    windows: w,
                    hinges: run.plastic_hinge_count(),
                    epoch: run.epoch,
                    contacts: run.contact.as_ref().map_or(0, |c| c.contacts.len()),
                    events: run.events.len(),
                });
                restored.push(r);
            }
            window(&mut run, c);
            for r in restored.iter_mut() {
                window(r, c);
            }
        }
        for (r, at) in restored.iter().zip(&seen) {
            assert_same(&run, r, &format!("restored at {}, after {n}", at.windows));
            let segments = |s: &Structure| -> Vec<crate::views::Segment> { s.segments().collect() };
            assert_eq!(segments(&run), segments(r));
        }
        (seen, run)
    }

    const ELASTIC: Case = Case {
        build: elastic,
        peak: 2.0,
        dir: [1.0, 0.2, 0.0],
    };
    const PLASTIC: Case = Case {
        build: plastic,
        peak: 40.0,
        dir: [1.0, 0.2, 0.0],
    };
    const BREAKING: Case = Case {
        build: breaking,
        peak: 40.0,
        dir: [1.0, 0.2, 0.0],
    };
    const ON_FLOOR: Case = Case {
        build: breaking_on_floor,
        peak: 40.0,
        dir: [0.0, 1.0, -0.3],
    };
    const CROSSING: Case = Case {
        build: crossing,
        peak: 0.0,
        dir: [0.0; 3],
    };

    /// Before the bitwise restart tests: two runs from [`Structure::new`] are bit identical
    /// (element loops on rayon write one output per element; no parallel reductions).
    #[test]
    fn two_runs_from_new_are_bit_identical() {
        for c in [BREAKING, ON_FLOOR, CROSSING] {
            let run = || {
                let mut s = Structure::new((c.build)()).unwrap();
                for _ in 0..100 {
                    window(&mut s, c);
                }
                (fingerprint(&s), payload(&s))
            };
            assert!(run() == run());
        }
    }

    /// (a) elastic, with Rayleigh damping.
    #[test]
    fn restart_elastic_bit_for_bit() {
        let (at, end) = restart(ELASTIC, &[10], 25);
        assert_eq!((at[0].hinges, end.plastic_hinge_count()), (0, 0));
    }

    /// (b) after a plastic hinge formed at the base (and a second one forms after the restart).
    #[test]
    fn restart_with_plastic_hinges_bit_for_bit() {
        let (at, end) = restart(PLASTIC, &[40], 95);
        assert!(
            at[0].hinges > 0,
            "a hinge must have formed before the checkpoint"
        );
        assert!(end.plastic_hinge_count() > at[0].hinges);
        assert_eq!(end.epoch, 0);
    }

    /// (c) one checkpoint before the fracture (it happens after the restart) and one after it,
    /// with its event not yet taken.
    #[test]
    fn restart_before_and_after_fracture_bit_for_bit() {
        let (at, end) = restart(BREAKING, &[80, 95], 105);
        assert_eq!((at[0].epoch, at[0].events), (0, 0), "{}", at[0].windows);
        assert!(at[0].hinges > 0);
        assert_eq!((at[1].epoch, at[1].events), (1, 1), "{}", at[1].windows);
        assert_eq!(end.epoch, 1);
        assert!(end.node_count() > Structure::new(breaking()).unwrap().node_count());
    }

    /// (d) contact with the floor before and after the member breaks from its support.
    #[test]
    fn restart_in_contact_before_and_after_fracture_bit_for_bit() {
        let (at, end) = restart(ON_FLOOR, &[60, 100], 112);
        assert!(at[0].contacts > 0 && at[0].epoch == 0);
        assert!(at[1].contacts > 0 && at[1].epoch == 1);
        assert_eq!(end.epoch, 1);
    }

    /// (d) member-member contact (and a wall exemption held from the start).
    #[test]
    fn restart_in_member_contact_bit_for_bit() {
        // at 45 in contact; at 55 apart for a moment, with the coupled node pairs of the first
        // touch still in the sparsity pattern
        let (at, end) = restart(CROSSING, &[45, 55], 70);
        assert!(at[0].contacts > 0 && at[1].contacts == 0);
        let c = end.contact.as_ref().unwrap().save_state();
        assert!(!c.exempt_walls.is_empty());
        assert!(!end.contact_pairs.is_empty());
    }

    fn refusal(build: fn() -> StructureSetup, state: &[u8]) -> String {
        match Structure::restore(build(), state) {
            Err(e @ StructureError::Checkpoint { .. }) => e.to_string(),
            Err(e) => panic!("refused for another reason: {e}"),
            Ok(_) => panic!("a state that does not fit was accepted"),
        }
    }

    /// A state of another case (other members, material, contact) is refused naming what does
    /// not fit.
    #[test]
    fn state_of_another_case_is_refused() {
        let mut s = Structure::new(breaking()).unwrap();
        for _ in 0..95 {
            window(&mut s, BREAKING);
        }
        let state = payload(&s);
        let longer = || {
            let mut s = breaking();
            s.members[0].end_m[2] = 0.35;
            s
        };
        let finer = || {
            let mut s = breaking();
            s.members[0].asi_members = Some(4);
            s
        };
        let wider = || {
            let mut s = breaking();
            s.members[0].section.width_m = 0.06;
            s
        };
        let renamed = || {
            let mut s = breaking();
            s.members[0].name = "post".into();
            s
        };
        let with_contact = || {
            let mut s = breaking();
            s.params.contact.enabled = true;
            s
        };
        for (build, what) in [
            (elastic as fn() -> StructureSetup, "member 0"),
            (crossing, "the case 2"),
            (longer, "node 1"),
            (finer, "the case 8"),
            (wider, "member 0"),
            (renamed, "`post`"),
            (with_contact, "contact off"),
        ] {
            let e = refusal(build, &state);
            eprintln!("{e}");
            assert!(e.contains(what), "{e}");
        }
        // a state with a fracture does fit the case (the nodes it added are checked, not refused)
        assert!(Structure::restore(breaking(), &state).is_ok());
    }

    /// Truncated, lengthened, garbage and empty payloads are refused; corrupted bytes never
    /// panic.
    #[test]
    fn truncated_or_garbage_state_is_refused() {
        let mut s = Structure::new(breaking_on_floor()).unwrap();
        for _ in 0..100 {
            window(&mut s, ON_FLOOR);
        }
        let state = payload(&s);
        eprintln!(
            "payload {} bytes for {} elements, {} nodes",
            state.len(),
            s.element_count(),
            s.node_count()
        );
        let n = state.len();
        for len in (0..n).step_by(n / 40).chain([1, n / 2, n - 8, n - 1]) {
            let e = refusal(breaking_on_floor, &state[..len]);
            if len == n - 1 {
                eprintln!("{e}");
            }
        }
        let mut longer = state.clone();
        longer.push(0);
        eprintln!("{}", refusal(breaking_on_floor, &longer));
        let garbage: Vec<u8> = (0..n).map(|k| (k * 7919 % 251) as u8).collect();
        eprintln!("{}", refusal(breaking_on_floor, &garbage));
        for k in (0..n).step_by(n / 60) {
            let mut bad = state.clone();
            bad[k] ^= 0xA5;
            // either refused or a state that fits; never a panic
            let _ = Structure::restore(breaking_on_floor(), &bad);
        }
    }
}
