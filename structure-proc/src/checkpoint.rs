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
mod tests;
