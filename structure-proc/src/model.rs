//! The discrete model: nodes, elements and members built from a [`StructureSetup`], and the mutable
//! state (node positions and triads, element axes and section forces).
//!
//! Every structural member is divided into `asi_members` ASI-Gauss members of two elements each
//! (seed paper section 3: "one beam member = two linear Timoshenko elements"). Member end points that
//! coincide (within `joint_merge_tolerance_m`) share one joint node. Node and element ids are u64
//! counters that are never reused; new nodes created by fracture get fresh ids.

use crate::element::asi_gauss::{HingeEnd, Role, integration_point};
use crate::element::corotational::frame_from_axis;
use crate::element::section::SectionProps;
use crate::error::{StructureError, setup_error};
use crate::material::plasticity::YieldSurface;
use crate::setup::{FractureCriticalValues, StructureSetup};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Static data of a node (static but for fracture, which adds nodes and may fix a support node
/// left without elements; saved in checkpoints, [`crate::checkpoint`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NodeInfo {
    /// Stable id.
    pub id: u64,
    /// Initial (reference) position, m.
    pub x0: Vector3<f64>,
    /// Fixity per global DOF.
    pub fixed: [bool; 6],
    /// Lumped translational mass, kg (sum of element halves, `structure-asigauss.md` §3.4).
    pub mass: f64,
}

/// Static data of an element (static but for fracture, which moves one node index to a new node
/// and sets `fractured`; saved in checkpoints).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ElementInfo {
    /// Stable id.
    pub id: u64,
    /// Original member index.
    pub member: usize,
    /// Half of its ASI-Gauss member.
    pub role: Role,
    /// Node indices (into the node vectors).
    pub nodes: [usize; 2],
    /// Element index of the other half of its ASI-Gauss member.
    pub partner: usize,
    /// Initial length, m (masses are based on it, so they never change with stretching).
    pub l0: f64,
    /// This element fractured (its forces were released and it was split from a node).
    pub fractured: bool,
}

/// Per-member data.
#[derive(Debug, Clone)]
pub struct MemberData {
    /// Name from the setup.
    pub name: String,
    /// Section and material constants.
    pub section: SectionProps,
    /// Yield surface (None: elastic member).
    pub yield_surface: Option<YieldSurface>,
    /// Fracture critical values (None: never fractures).
    pub fracture: Option<FractureCriticalValues>,
    /// Element indices in order from the start to the end of the member.
    pub elements: Vec<usize>,
    /// At least one of its elements fractured.
    pub fractured: bool,
}

/// Mutable state of a node.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct NodeState {
    /// Current position, m.
    pub pos: Vector3<f64>,
    /// Current triad (rotation from the reference configuration).
    pub triad: Matrix3<f64>,
}

/// Mutable state of an element (with the plastic state: hinge and integration point).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct ElementState {
    /// Current axes (columns e_x', e_y', e_z').
    pub frame: Matrix3<f64>,
    /// Current length, m.
    pub length: f64,
    /// Section forces at the stress-evaluation point r = -s (N, Q_x, Q_y, M_x, M_y, M_z).
    pub sigma: [f64; 6],
    /// Total generalized strains (eps_zz, gamma_xz, gamma_yz, chi_x, chi_y, chi_z) for eq. (17).
    pub strain: [f64; 6],
    /// Plastic hinge, if any.
    pub hinge: Option<HingeEnd>,
    /// Integration point s.
    pub s: f64,
}

/// Mutable state of the whole model.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct State {
    /// Node states, indexed like [`Model::nodes`].
    pub nodes: Vec<NodeState>,
    /// Element states, indexed like [`Model::elements`].
    pub elems: Vec<ElementState>,
}

/// The discrete model.
#[derive(Debug, Clone)]
pub struct Model {
    /// Nodes.
    pub nodes: Vec<NodeInfo>,
    /// Elements.
    pub elements: Vec<ElementInfo>,
    /// Members.
    pub members: Vec<MemberData>,
    /// Next node id to hand out.
    pub next_node_id: u64,
    /// Next element id to hand out.
    pub next_element_id: u64,
}

/// Default x' reference for a member axis: global X, or global Y when the axis is within ~25 degrees of X.
pub fn default_orientation(axis: &Vector3<f64>) -> Vector3<f64> {
    if axis.normalize().x.abs() > 0.9 {
        Vector3::y()
    } else {
        Vector3::x()
    }
}

impl Model {
    /// Builds nodes, elements and members; returns the model, its initial state and initial velocities
    /// (6 per node).
    pub fn build(setup: &StructureSetup) -> Result<(Model, State, Vec<f64>), StructureError> {
        let p = &setup.params;
        let mut nodes: Vec<NodeInfo> = Vec::new();
        let mut node_states: Vec<NodeState> = Vec::new();
        let mut velocities: Vec<[f64; 3]> = Vec::new();
        let mut elements = Vec::new();
        let mut elem_states = Vec::new();
        let mut members = Vec::new();
        let tol = p.joint_merge_tolerance_m;

        let joint = |x: Vector3<f64>,
                     nodes: &mut Vec<NodeInfo>,
                     states: &mut Vec<NodeState>,
                     vel: &mut Vec<[f64; 3]>,
                     mergeable: bool|
         -> usize {
            if let Some(k) = nodes
                .iter()
                .position(|n| mergeable && (n.x0 - x).norm() <= tol)
            {
                return k;
            }
            let id = nodes.len() as u64;
            nodes.push(NodeInfo {
                id,
                x0: x,
                fixed: [false; 6],
                mass: 0.0,
            });
            states.push(NodeState {
                pos: x,
                triad: Matrix3::identity(),
            });
            vel.push([0.0; 3]);
            nodes.len() - 1
        };
        // Joint nodes first (so that interior nodes never merge with joints).
        let mut joints = Vec::with_capacity(setup.members.len());
        for (mi, m) in setup.members.iter().enumerate() {
            let a = joint(
                Vector3::from(m.start_m),
                &mut nodes,
                &mut node_states,
                &mut velocities,
                true,
            );
            let b = joint(
                Vector3::from(m.end_m),
                &mut nodes,
                &mut node_states,
                &mut velocities,
                true,
            );
            if a == b {
                return Err(setup_error(
                    format!("members[{mi}] ({}).end_m", m.name),
                    format!("{:?}", m.end_m),
                    "merges with start_m (member shorter than joint_merge_tolerance_m)",
                ));
            }
            joints.push((a, b));
        }
        for (mi, m) in setup.members.iter().enumerate() {
            let (a, b) = joints[mi];
            let x_start = Vector3::from(m.start_m);
            let x_end = Vector3::from(m.end_m);
            let axis = x_end - x_start;
            let length = axis.norm();
            let x_ref = m
                .orientation
                .map(Vector3::from)
                .unwrap_or_else(|| default_orientation(&axis));
            let frame = frame_from_axis(&axis, &x_ref).ok_or_else(|| {
                setup_error(
                    format!("members[{mi}] ({}).orientation", m.name),
                    format!("{x_ref:?}"),
                    "is parallel to the member axis",
                )
            })?;
            let section = SectionProps::new(&m.section, &m.material);
            let n_asi = m.asi_members.unwrap_or(p.asi_members_per_member);
            let n_el = 2 * n_asi;
            let l_el = length / n_el as f64;
            // Node chain start .. end
            let mut chain = Vec::with_capacity(n_el + 1);
            chain.push(a);
            for k in 1..n_el {
                let x = x_start + axis * (k as f64 / n_el as f64);
                chain.push(joint(
                    x,
                    &mut nodes,
                    &mut node_states,
                    &mut velocities,
                    false,
                ));
            }
            chain.push(b);
            for &n in &chain {
                velocities[n] = m.initial_velocity_m_s;
            }
            for (k, f) in [(a, m.support_start.flags()), (b, m.support_end.flags())] {
                for (fixed, flag) in nodes[k].fixed.iter_mut().zip(f) {
                    *fixed |= flag;
                }
            }
            let first = elements.len();
            let mut list = Vec::with_capacity(n_el);
            for k in 0..n_el {
                let role = if k % 2 == 0 {
                    Role::First
                } else {
                    Role::Second
                };
                let idx = first + k;
                let partner = if k % 2 == 0 { idx + 1 } else { idx - 1 };
                elements.push(ElementInfo {
                    id: idx as u64,
                    member: mi,
                    role,
                    nodes: [chain[k], chain[k + 1]],
                    partner,
                    l0: l_el,
                    fractured: false,
                });
                elem_states.push(ElementState {
                    frame,
                    length: l_el,
                    sigma: [0.0; 6],
                    strain: [0.0; 6],
                    hinge: None,
                    s: integration_point(role, None, false),
                });
                list.push(idx);
            }
            let yield_surface = if p.plasticity {
                section.capacities.map(|capacities| YieldSurface {
                    capacities,
                    include_torsion: p.yield_includes_torsion,
                })
            } else {
                None
            };
            members.push(MemberData {
                name: m.name.clone(),
                section,
                yield_surface,
                fracture: if p.fracture {
                    m.material.fracture.clone()
                } else {
                    None
                },
                elements: list,
                fractured: false,
            });
        }
        let mut model = Model {
            next_node_id: nodes.len() as u64,
            next_element_id: elements.len() as u64,
            nodes,
            elements,
            members,
        };
        model.recompute_masses();
        let mut v = vec![0.0; 6 * model.nodes.len()];
        for (k, vel) in velocities.iter().enumerate() {
            for d in 0..3 {
                if !model.nodes[k].fixed[d] {
                    v[6 * k + d] = vel[d];
                }
            }
        }
        Ok((
            model,
            State {
                nodes: node_states,
                elems: elem_states,
            },
            v,
        ))
    }

    /// Lumped translational masses from the element halves, rho A l0 / 2 (`structure-asigauss.md` §3.4).
    pub fn recompute_masses(&mut self) {
        for n in self.nodes.iter_mut() {
            n.mass = 0.0;
        }
        for e in &self.elements {
            let half = 0.5 * self.members[e.member].section.mass_per_length() * e.l0;
            self.nodes[e.nodes[0]].mass += half;
            self.nodes[e.nodes[1]].mass += half;
        }
    }

    /// Lumped rotational inertia of one element half in its own axes:
    /// diag(rho I_x, rho I_y, rho (I_x + I_y)) l0 / 2 (`structure-asigauss.md` §3.4; never zero).
    pub fn half_rotational_inertia(&self, e: usize) -> [f64; 3] {
        let el = &self.elements[e];
        let s = &self.members[el.member].section;
        let h = 0.5 * s.density_kg_m3 * el.l0;
        [h * s.i_x_m4, h * s.i_y_m4, h * (s.i_x_m4 + s.i_y_m4)]
    }

    /// Fixity flags of all DOFs.
    pub fn fixed_dofs(&self) -> Vec<bool> {
        self.nodes.iter().flat_map(|n| n.fixed).collect()
    }

    /// Element node pairs, for the sparsity pattern.
    pub fn element_pairs(&self) -> Vec<[usize; 2]> {
        self.elements.iter().map(|e| e.nodes).collect()
    }

    /// Number of elements attached to each node.
    pub fn node_valence(&self) -> Vec<usize> {
        let mut v = vec![0; self.nodes.len()];
        for e in &self.elements {
            v[e.nodes[0]] += 1;
            v[e.nodes[1]] += 1;
        }
        v
    }
}

/// Lumped rotational inertia blocks J_n = sum_e E_e diag(..) E_e^T in global axes (rotate with the
/// elements), written into `out` (one per node).
pub fn rotational_inertia_blocks(model: &Model, state: &State, out: &mut Vec<Matrix3<f64>>) {
    out.clear();
    out.resize(model.nodes.len(), Matrix3::zeros());
    for (e, el) in model.elements.iter().enumerate() {
        let j = model.half_rotational_inertia(e);
        let f = &state.elems[e].frame;
        let block = f * Matrix3::from_diagonal(&Vector3::from(j)) * f.transpose();
        out[el.nodes[0]] += block;
        out[el.nodes[1]] += block;
    }
}
