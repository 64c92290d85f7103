//! Particle-based contact: penalty spheres along the members, member–member and member–wall
//! (`structure-asigauss.md` §4.3, a DEM-like formulation standing in for Omura et al. 2023's model,
//! whose equations are not public; seed paper section 3(2): "member shapes are represented by
//! particles").
//!
//! * Spheres: per element n_a = ceil(l0 / (spacing r)) positions xi_k = -1 + (2k + 1)/n_a along the axis,
//!   times a grid across the section (`spheres_across` along the smaller side), radius
//!   r = min(w, d) / (2 spheres_across). Sphere centre = N1 x1 + N2 x2 + E (o_x, o_y, 0).
//! * Normal law: F_n = k_n delta (elastic part, explicit at t), k_n = m_eff v_d^2 / delta_max^2
//!   (§4.3 "k_n >= m_eff v_imp^2 / delta_max^2"), damping c_n = 2 zeta sqrt(m_eff k_n),
//!   zeta = -ln e / sqrt(pi^2 + ln^2 e) (§4.3).
//! * Friction: regularised Coulomb, c_t = mu F_n / max(|v_t|, v_reg), as a tangential dashpot.
//! * Stability (§4.3 "add the active contacts' linearized stiffness ... into K_eff"): k_n n n^T and the
//!   dashpots enter K_eff and the Newmark damping terms (implicit penalty); only the elastic normal
//!   force is explicit. Forces map to nodes with N1, N2 like eqs. (22)–(23); off-axis spheres add the
//!   moment o x F, and their linearisation couples the rotations through the same lever arm
//!   (sphere displacement N1 du1 + N2 du2 - o x (N1 dtheta1 + N2 dtheta2)).
//! * Element pairs whose spheres overlap or are closer than `exemption_gap_over_radius` r in the initial
//!   configuration (members meeting at a frame joint: one solid, not two touching bodies) or right after
//!   a fracture split are exempt until their spheres are farther apart than that gap; walls that a
//!   sphere overlaps initially (a post standing on the floor) are exempt until it separates once.
//!   Elements sharing a node never interact.

use crate::element::rotation::skew;
use crate::model::{Model, State};
use crate::params::ContactParams;
use crate::setup::ContactWall;
use nalgebra::{Matrix3, SMatrix, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeSet, HashSet};

/// (element, element) or (element, wall) index pair.
type ElementPair = (usize, usize);

/// One contact sphere.
#[derive(Debug, Clone, Copy)]
struct Sphere {
    element: usize,
    xi: f64,
    offset: [f64; 2],
    radius: f64,
    mass: f64,
    center: Vector3<f64>,
    velocity: Vector3<f64>,
}

/// An active contact of this step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActiveContact {
    /// Element of the first sphere and its nodal weights (N1, N2).
    pub a: (usize, [f64; 2]),
    /// Element of the second sphere, or `None` for a wall.
    pub b: Option<(usize, [f64; 2])>,
    /// Unit normal pushing the first sphere away from the other body.
    pub normal: Vector3<f64>,
    /// Penetration, m.
    pub penetration_m: f64,
    /// Radius of the (smaller) sphere of the pair, m.
    pub radius_m: f64,
    /// Normal stiffness, N/m.
    pub stiffness_n_m: f64,
    /// Normal dashpot, N s/m.
    pub normal_damping: f64,
    /// Tangential (friction) dashpot, N s/m.
    pub tangential_damping: f64,
    /// Elastic normal force on the first sphere, N.
    pub force_n: Vector3<f64>,
    /// Moment arms (global) of the two spheres' section offsets.
    pub arms: [Vector3<f64>; 2],
}

/// Normalised wall.
#[derive(Debug, Clone, Copy)]
enum Wall {
    Plane {
        point: Vector3<f64>,
        normal: Vector3<f64>,
    },
    Box {
        min: Vector3<f64>,
        max: Vector3<f64>,
    },
}

impl Wall {
    /// Penetration and outward normal of a sphere (centre c, radius r), if touching.
    fn contact(&self, c: &Vector3<f64>, r: f64) -> Option<(f64, Vector3<f64>)> {
        match *self {
            Wall::Plane { point, normal } => {
                let d = (c - point).dot(&normal);
                (d < r).then_some((r - d, normal))
            }
            Wall::Box { min, max } => {
                let q = Vector3::new(
                    c.x.clamp(min.x, max.x),
                    c.y.clamp(min.y, max.y),
                    c.z.clamp(min.z, max.z),
                );
                let diff = c - q;
                let dist = diff.norm();
                if dist > 0.0 {
                    return (dist < r).then(|| (r - dist, diff / dist));
                }
                // centre inside: leave through the nearest face
                let mut best = (f64::INFINITY, Vector3::zeros());
                for k in 0..3 {
                    let lo = c[k] - min[k];
                    let hi = max[k] - c[k];
                    let mut n = Vector3::zeros();
                    if lo < best.0 {
                        n[k] = -1.0;
                        best = (lo, n);
                    }
                    let mut n = Vector3::zeros();
                    if hi < best.0 {
                        n[k] = 1.0;
                        best = (hi, n);
                    }
                }
                Some((r + best.0, best.1))
            }
        }
    }
}

/// Contact detection and forces, with reused buffers.
#[derive(Debug)]
pub struct ContactSystem {
    params: ContactParams,
    walls: Vec<Wall>,
    spheres: Vec<Sphere>,
    keys: Vec<(u64, u32)>,
    /// Verlet neighbour list: sphere index pairs within reach + skin.
    neighbours: Vec<(u32, u32)>,
    /// Sphere centres when the list was built.
    list_centers: Vec<Vector3<f64>>,
    /// False after a topology change (fracture split): the list must be rebuilt.
    list_valid: bool,
    exempt_pairs: HashSet<(usize, usize)>,
    exempt_walls: HashSet<(usize, usize)>,
    seen_pairs: HashSet<(usize, usize)>,
    seen_walls: HashSet<(usize, usize)>,
    found: Vec<(Sphere, Sphere, f64, Vector3<f64>)>,
    /// Contacts of the current state.
    pub contacts: Vec<ActiveContact>,
    max_radius: f64,
}

/// What of a [`ContactSystem`] the next step reads, for checkpoints ([`crate::checkpoint`]).
///
/// Saved: the active contacts of the current state (the next step's forces, K_eff entries and
/// dashpots come from them, and they are not recomputed from the state: after a quasi-static solve
/// they are those of the state before it), the exemptions (they end once a pair has separated, so
/// they are history), and the Verlet neighbour list with the sphere centres it was built at (when
/// it is rebuilt depends on them). The hash sets are saved sorted, so the payload is the same from
/// run to run.
///
/// Not saved, rebuilt before every read: the spheres (placed from the model and the state at every
/// detection and split), `max_radius` (set with them; fixed by the sections), and the scratch lists
/// `keys`, `found`, `seen_pairs`, `seen_walls` (cleared before use). The walls and parameters come
/// from the setup.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactState {
    /// [`ContactSystem::contacts`].
    pub contacts: Vec<ActiveContact>,
    /// Exempt element pairs, sorted.
    pub exempt_pairs: Vec<(usize, usize)>,
    /// Exempt (element, wall) pairs, sorted.
    pub exempt_walls: Vec<(usize, usize)>,
    /// The Verlet neighbour list (sphere index pairs).
    pub neighbours: Vec<(u32, u32)>,
    /// Sphere centres when the list was built.
    pub list_centers: Vec<Vector3<f64>>,
    /// Whether the list is valid for the topology.
    pub list_valid: bool,
}

/// Verlet skin of the neighbour list, in sphere radii: the list is rebuilt when a sphere has moved half of
/// it. Own choice: 0.5 r keeps the list a few times larger than the contacts while a piece moving at the
/// design velocity (2 m/s, r = 0.025 m, dt = 5e-4 s) rebuilds it every 6 steps.
const VERLET_SKIN_OVER_RADIUS: f64 = 0.5;

fn cell_key(c: &Vector3<f64>, h: f64) -> (i64, i64, i64) {
    (
        (c.x / h).floor() as i64,
        (c.y / h).floor() as i64,
        (c.z / h).floor() as i64,
    )
}

fn hash_key(k: (i64, i64, i64)) -> u64 {
    (k.0 as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (k.1 as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (k.2 as u64).wrapping_mul(0x1656_67B1_9E37_79F9)
}

fn shares_node(model: &Model, a: usize, b: usize) -> bool {
    let na = model.elements[a].nodes;
    let nb = model.elements[b].nodes;
    na.iter().any(|n| nb.contains(n))
}

impl ContactSystem {
    /// Builds the contact system and exempts everything that overlaps in `state` (the initial state).
    pub fn new(
        params: &ContactParams,
        walls: &[ContactWall],
        model: &Model,
        state: &State,
        v: &[f64],
    ) -> ContactSystem {
        let walls = walls
            .iter()
            .map(|w| match w {
                ContactWall::Plane { point_m, normal } => Wall::Plane {
                    point: Vector3::from(*point_m),
                    normal: Vector3::from(*normal).normalize(),
                },
                ContactWall::Box { min_m, max_m } => Wall::Box {
                    min: Vector3::from(*min_m),
                    max: Vector3::from(*max_m),
                },
            })
            .collect();
        let mut cs = ContactSystem {
            params: params.clone(),
            walls,
            spheres: Vec::new(),
            keys: Vec::new(),
            neighbours: Vec::new(),
            list_centers: Vec::new(),
            list_valid: false,
            exempt_pairs: HashSet::new(),
            exempt_walls: HashSet::new(),
            seen_pairs: HashSet::new(),
            seen_walls: HashSet::new(),
            found: Vec::new(),
            contacts: Vec::new(),
            max_radius: 0.0,
        };
        cs.place_spheres(model, state, v);
        let (pairs, walls) = cs.overlaps(model);
        cs.exempt_pairs = pairs.into_iter().collect();
        cs.exempt_walls = walls.into_iter().collect();
        cs
    }

    fn place_spheres(&mut self, model: &Model, state: &State, v: &[f64]) {
        self.spheres.clear();
        self.max_radius = 0.0;
        let p = &self.params;
        for (e, el) in model.elements.iter().enumerate() {
            let sec = &model.members[el.member].section;
            let small = sec.width_m.min(sec.depth_m);
            let r = small / (2.0 * p.spheres_across as f64);
            let n_w = ((sec.width_m / (2.0 * r)).round() as usize).max(1);
            let n_d = ((sec.depth_m / (2.0 * r)).round() as usize).max(1);
            let n_a = ((el.l0 / (p.sphere_spacing_over_radius * r)).ceil() as usize).max(1);
            let count = n_a * n_w * n_d;
            let mass = sec.mass_per_length() * el.l0 / count as f64;
            let st = &state.elems[e];
            let [a, b] = el.nodes;
            let (x1, x2) = (state.nodes[a].pos, state.nodes[b].pos);
            let v1 = Vector3::new(v[6 * a], v[6 * a + 1], v[6 * a + 2]);
            let v2 = Vector3::new(v[6 * b], v[6 * b + 1], v[6 * b + 2]);
            let w_a = Vector3::new(v[6 * a + 3], v[6 * a + 4], v[6 * a + 5]);
            let w_b = Vector3::new(v[6 * b + 3], v[6 * b + 4], v[6 * b + 5]);
            for k in 0..n_a {
                let xi = -1.0 + (2 * k + 1) as f64 / n_a as f64;
                let (w1, w2) = (0.5 * (1.0 - xi), 0.5 * (1.0 + xi));
                for i in 0..n_w {
                    for j in 0..n_d {
                        let ox = -0.5 * sec.width_m
                            + (2 * i + 1) as f64 * 0.5 * sec.width_m / n_w as f64;
                        let oy = -0.5 * sec.depth_m
                            + (2 * j + 1) as f64 * 0.5 * sec.depth_m / n_d as f64;
                        let (ox, oy) = if n_w == 1 && n_d == 1 {
                            (0.0, 0.0)
                        } else {
                            (ox, oy)
                        };
                        let arm = st.frame.column(0) * ox + st.frame.column(1) * oy;
                        let center = x1 * w1 + x2 * w2 + arm;
                        self.spheres.push(Sphere {
                            element: e,
                            xi,
                            offset: [ox, oy],
                            radius: r,
                            mass,
                            center,
                            velocity: v1 * w1 + v2 * w2 + (w_a * w1 + w_b * w2).cross(&arm),
                        });
                    }
                }
            }
            self.max_radius = self.max_radius.max(r);
        }
    }

    /// All (element pair) combinations whose spheres overlap or are closer than the exemption gap, and
    /// all overlapping (element, wall) combinations of the placed spheres, ignoring exemptions; elements
    /// sharing a node are skipped.
    fn overlaps(&mut self, model: &Model) -> (Vec<ElementPair>, Vec<ElementPair>) {
        let mut pairs = BTreeSet::new();
        let mut walls = BTreeSet::new();
        self.for_each_candidate(model, |s, t, _, _| {
            pairs.insert((s.element.min(t.element), s.element.max(t.element)));
        });
        for s in &self.spheres {
            for (w, wall) in self.walls.iter().enumerate() {
                if wall.contact(&s.center, s.radius).is_some() {
                    walls.insert((s.element, w));
                }
            }
        }
        (pairs.into_iter().collect(), walls.into_iter().collect())
    }

    /// Rebuilds the neighbour list: every sphere pair of different, node-disjoint elements whose
    /// centres are closer than r_i + r_j + gap min(r) + skin (Verlet list, Verlet 1967; Allen &
    /// Tildesley, *Computer Simulation of Liquids*, 1987, §5.3), found with a hashed uniform grid.
    fn build_neighbour_list(&mut self, model: &Model) {
        let gap = self.params.exemption_gap_over_radius;
        let skin = VERLET_SKIN_OVER_RADIUS * self.max_radius;
        let h = (2.0 + gap) * self.max_radius + skin;
        self.keys.clear();
        for (i, s) in self.spheres.iter().enumerate() {
            self.keys.push((hash_key(cell_key(&s.center, h)), i as u32));
        }
        self.keys.sort_unstable();
        self.neighbours.clear();
        for i in 0..self.spheres.len() {
            let s = self.spheres[i];
            let c = cell_key(&s.center, h);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let key = hash_key((c.0 + dx, c.1 + dy, c.2 + dz));
                        let start = self.keys.partition_point(|&(k, _)| k < key);
                        for &(k, j) in &self.keys[start..] {
                            if k != key {
                                break;
                            }
                            if j as usize <= i {
                                continue;
                            }
                            let t = self.spheres[j as usize];
                            if t.element == s.element || shares_node(model, s.element, t.element) {
                                continue;
                            }
                            let reach = s.radius + t.radius + gap * s.radius.min(t.radius) + skin;
                            if (s.center - t.center).norm_squared() < reach * reach {
                                self.neighbours.push((i as u32, j));
                            }
                        }
                    }
                }
            }
        }
        // two of the 27 cells may share a hash key: keep each pair once, in a fixed order
        self.neighbours.sort_unstable();
        self.neighbours.dedup();
        self.list_centers.clear();
        self.list_centers
            .extend(self.spheres.iter().map(|s| s.center));
        self.list_valid = true;
    }

    /// True when the neighbour list still covers every pair in reach: no sphere moved more than half
    /// the skin since it was built (and the spheres and the topology are the same).
    fn neighbour_list_valid(&self) -> bool {
        if !self.list_valid || self.list_centers.len() != self.spheres.len() {
            return false;
        }
        let half_skin = 0.5 * VERLET_SKIN_OVER_RADIUS * self.max_radius;
        let limit = half_skin * half_skin;
        self.spheres
            .iter()
            .zip(&self.list_centers)
            .all(|(s, c)| (s.center - c).norm_squared() < limit)
    }

    /// Calls `f` for every sphere pair of different, node-disjoint elements that overlaps or is closer
    /// than the exemption gap (`f` gets the penetration, negative for a gap), from the neighbour list
    /// (rebuilt when needed).
    fn for_each_candidate(
        &mut self,
        model: &Model,
        mut f: impl FnMut(&Sphere, &Sphere, f64, Vector3<f64>),
    ) {
        if self.spheres.is_empty() {
            return;
        }
        if !self.neighbour_list_valid() {
            self.build_neighbour_list(model);
        }
        let gap = self.params.exemption_gap_over_radius;
        for &(i, j) in &self.neighbours {
            let (s, t) = (&self.spheres[i as usize], &self.spheres[j as usize]);
            let d = s.center - t.center;
            let dist = d.norm();
            let pen = s.radius + t.radius - dist;
            if pen > -gap * s.radius.min(t.radius) && dist > 0.0 {
                f(s, t, pen, d / dist);
            }
        }
    }

    /// Exempts the pairs (element `e`, elements in `others`) that overlap now (after a fracture split).
    pub fn exempt_after_split(
        &mut self,
        model: &Model,
        state: &State,
        v: &[f64],
        e: usize,
        others: &[usize],
    ) {
        self.place_spheres(model, state, v);
        self.list_valid = false;
        let (pairs, _) = self.overlaps(model);
        for (a, b) in pairs {
            if (a == e && others.contains(&b)) || (b == e && others.contains(&a)) {
                self.exempt_pairs.insert((a, b));
            }
        }
    }

    /// The state the next detection and step read ([`ContactState`]).
    pub fn save_state(&self) -> ContactState {
        let sorted = |set: &HashSet<(usize, usize)>| {
            let mut v: Vec<(usize, usize)> = set.iter().copied().collect();
            v.sort_unstable();
            v
        };
        ContactState {
            contacts: self.contacts.clone(),
            exempt_pairs: sorted(&self.exempt_pairs),
            exempt_walls: sorted(&self.exempt_walls),
            neighbours: self.neighbours.clone(),
            list_centers: self.list_centers.clone(),
            list_valid: self.list_valid,
        }
    }

    /// Replaces the state by a saved one, after checking that its indices fit `model` (whose
    /// spheres this system has placed) and the walls; on error the system is unchanged.
    pub fn restore_state(&mut self, model: &Model, saved: ContactState) -> Result<(), String> {
        let (ne, nw, ns) = (model.elements.len(), self.walls.len(), self.spheres.len());
        for (k, c) in saved.contacts.iter().enumerate() {
            let b = c.b.map(|(e, _)| e);
            if c.a.0 >= ne || b.is_some_and(|e| e >= ne) {
                return Err(format!(
                    "active contact {k} names element {} / {b:?} of {ne} elements",
                    c.a.0
                ));
            }
        }
        if let Some(&(a, b)) = saved
            .exempt_pairs
            .iter()
            .find(|&&(a, b)| a >= ne || b >= ne)
        {
            return Err(format!(
                "exempt element pair ({a}, {b}) out of {ne} elements"
            ));
        }
        if let Some(&(e, w)) = saved
            .exempt_walls
            .iter()
            .find(|&&(e, w)| e >= ne || w >= nw)
        {
            return Err(format!(
                "exempt element-wall pair ({e}, {w}) out of {ne} elements and {nw} walls"
            ));
        }
        if let Some(&(i, j)) = saved
            .neighbours
            .iter()
            .find(|&&(i, j)| i as usize >= ns || j as usize >= ns)
        {
            return Err(format!(
                "neighbour pair ({i}, {j}) out of {ns} contact spheres"
            ));
        }
        self.contacts = saved.contacts;
        self.exempt_pairs = saved.exempt_pairs.into_iter().collect();
        self.exempt_walls = saved.exempt_walls.into_iter().collect();
        self.neighbours = saved.neighbours;
        self.list_centers = saved.list_centers;
        self.list_valid = saved.list_valid;
        Ok(())
    }

    fn coefficients(&self, m_eff: f64, radius: f64, force_scale: f64, v_t: f64) -> (f64, f64, f64) {
        let p = &self.params;
        let delta_max = p.penetration_tolerance_over_radius * radius;
        let k = m_eff * p.design_impact_velocity_m_s.powi(2) / (delta_max * delta_max);
        let ln_e = p.restitution.ln();
        let zeta = -ln_e / (std::f64::consts::PI.powi(2) + ln_e * ln_e).sqrt();
        let c_n = 2.0 * zeta * (m_eff * k).sqrt();
        let c_t =
            p.friction_coefficient * force_scale / v_t.max(p.friction_regularization_velocity_m_s);
        (k, c_n, c_t)
    }

    /// Detects the contacts of `state` (velocities `v`, 6 per node) and computes their forces and
    /// linearisations. Returns the number of active contacts.
    pub fn detect(&mut self, model: &Model, state: &State, v: &[f64]) -> usize {
        self.place_spheres(model, state, v);
        self.contacts.clear();
        self.seen_pairs.clear();
        self.seen_walls.clear();
        let mut found = std::mem::take(&mut self.found);
        found.clear();
        if self.params.member_member {
            self.for_each_candidate(model, |s, t, pen, n| found.push((*s, *t, pen, n)));
        }
        for &(s, t, pen, n) in &found {
            let key = (s.element.min(t.element), s.element.max(t.element));
            if self.exempt_pairs.contains(&key) {
                self.seen_pairs.insert(key);
                continue;
            }
            if pen <= 0.0 {
                continue;
            }
            let m_eff = s.mass * t.mass / (s.mass + t.mass);
            let rel = s.velocity - t.velocity;
            let vt = (rel - n * n.dot(&rel)).norm();
            let (k, c_n, _) = self.coefficients(m_eff, s.radius.min(t.radius), 0.0, vt);
            let fmag = k * pen;
            let (_, _, c_t) = self.coefficients(m_eff, s.radius.min(t.radius), fmag, vt);
            self.contacts.push(ActiveContact {
                a: (s.element, [0.5 * (1.0 - s.xi), 0.5 * (1.0 + s.xi)]),
                b: Some((t.element, [0.5 * (1.0 - t.xi), 0.5 * (1.0 + t.xi)])),
                normal: n,
                penetration_m: pen,
                radius_m: s.radius.min(t.radius),
                stiffness_n_m: k,
                normal_damping: c_n,
                tangential_damping: c_t,
                force_n: n * fmag,
                arms: [arm(state, &s), arm(state, &t)],
            });
        }
        if self.params.member_wall {
            for si in 0..self.spheres.len() {
                let s = self.spheres[si];
                for w in 0..self.walls.len() {
                    let Some((pen, n)) = self.walls[w].contact(&s.center, s.radius) else {
                        continue;
                    };
                    if self.exempt_walls.contains(&(s.element, w)) {
                        self.seen_walls.insert((s.element, w));
                        continue;
                    }
                    let vt = (s.velocity - n * n.dot(&s.velocity)).norm();
                    let (k, c_n, _) = self.coefficients(s.mass, s.radius, 0.0, vt);
                    let fmag = k * pen;
                    let (_, _, c_t) = self.coefficients(s.mass, s.radius, fmag, vt);
                    self.contacts.push(ActiveContact {
                        a: (s.element, [0.5 * (1.0 - s.xi), 0.5 * (1.0 + s.xi)]),
                        b: None,
                        normal: n,
                        penetration_m: pen,
                        radius_m: s.radius,
                        stiffness_n_m: k,
                        normal_damping: c_n,
                        tangential_damping: c_t,
                        force_n: n * fmag,
                        arms: [arm(state, &s), Vector3::zeros()],
                    });
                }
            }
        }
        self.found = found;
        // exemptions end once the pair has separated
        let seen_pairs = &self.seen_pairs;
        self.exempt_pairs.retain(|k| seen_pairs.contains(k));
        let seen_walls = &self.seen_walls;
        self.exempt_walls.retain(|k| seen_walls.contains(k));
        self.contacts.len()
    }

    /// Node pairs the active contacts couple (for the sparsity pattern).
    pub fn coupled_node_pairs(&self, model: &Model, out: &mut BTreeSet<(usize, usize)>) {
        for c in &self.contacts {
            if let Some((eb, _)) = c.b {
                for &p in &model.elements[c.a.0].nodes {
                    for &q in &model.elements[eb].nodes {
                        out.insert((p.min(q), p.max(q)));
                    }
                }
            }
        }
    }

    /// The nodes a contact acts on and the maps G (3 x 6) from their DOF increments to the relative
    /// sphere displacement: G = sign w [I, -[o]x] (sphere centre N1 x1 + N2 x2 + o moves by
    /// w (du - o x dtheta) per node; sign -1 for the second body). Returns the count (2 or 4).
    fn node_maps(
        model: &Model,
        c: &ActiveContact,
        out: &mut [(usize, SMatrix<f64, 3, 6>); 4],
    ) -> usize {
        let mut len = 0;
        let mut side = |e: usize, w: [f64; 2], sign: f64, arm: &Vector3<f64>| {
            let minus_o = -skew(arm);
            for (slot, &n) in model.elements[e].nodes.iter().enumerate() {
                let mut g = SMatrix::<f64, 3, 6>::zeros();
                let f = sign * w[slot];
                g.fixed_view_mut::<3, 3>(0, 0)
                    .copy_from(&(Matrix3::identity() * f));
                g.fixed_view_mut::<3, 3>(0, 3).copy_from(&(minus_o * f));
                out[len] = (n, g);
                len += 1;
            }
        };
        side(c.a.0, c.a.1, 1.0, &c.arms[0]);
        if let Some((eb, wb)) = c.b {
            side(eb, wb, -1.0, &c.arms[1]);
        }
        len
    }

    /// Adds the explicit elastic contact forces (and the moments of off-axis spheres) to `f_ext`.
    pub fn add_forces(&self, model: &Model, f_ext: &mut [f64]) {
        for c in &self.contacts {
            let mut apply = |e: usize, w: [f64; 2], force: Vector3<f64>, arm: Vector3<f64>| {
                let m = arm.cross(&force);
                for (slot, &n) in model.elements[e].nodes.iter().enumerate() {
                    for d in 0..3 {
                        f_ext[6 * n + d] += w[slot] * force[d];
                        f_ext[6 * n + 3 + d] += w[slot] * m[d];
                    }
                }
            };
            apply(c.a.0, c.a.1, c.force_n, c.arms[0]);
            if let Some((eb, wb)) = c.b {
                apply(eb, wb, -c.force_n, c.arms[1]);
            }
        }
    }

    /// Contact 3x3 blocks: stiffness k n n^T plus `damping_factor` times the dashpot matrix.
    fn block(c: &ActiveContact, stiffness_factor: f64, damping_factor: f64) -> Matrix3<f64> {
        let nn = c.normal * c.normal.transpose();
        nn * (stiffness_factor * c.stiffness_n_m + damping_factor * c.normal_damping)
            + (Matrix3::identity() - nn) * (damping_factor * c.tangential_damping)
    }

    /// Calls `add(row_dof, col_dof, value)` for K_c + c1 C_c (all entries, both triangles):
    /// G_p^T (k n n^T + c1 C_s) G_q for every pair of nodes of the contact.
    pub fn for_each_matrix_entry(
        &self,
        model: &Model,
        c1: f64,
        mut add: impl FnMut(usize, usize, f64),
    ) {
        let mut maps = [(0usize, SMatrix::<f64, 3, 6>::zeros()); 4];
        for c in &self.contacts {
            let g = Self::block(c, 1.0, c1);
            let len = Self::node_maps(model, c, &mut maps);
            for &(p, gp) in &maps[..len] {
                let left = gp.transpose() * g;
                for &(q, gq) in &maps[..len] {
                    let k = left * gq;
                    for i in 0..6 {
                        for j in 0..6 {
                            add(6 * p + i, 6 * q + j, k[(i, j)]);
                        }
                    }
                }
            }
        }
    }

    /// y += C_c x (contact dashpots).
    pub fn damping_matvec_add(&self, model: &Model, x: &[f64], y: &mut [f64]) {
        let mut maps = [(0usize, SMatrix::<f64, 3, 6>::zeros()); 4];
        for c in &self.contacts {
            let g = Self::block(c, 0.0, 1.0);
            let len = Self::node_maps(model, c, &mut maps);
            let mut rel = Vector3::zeros();
            for &(q, gq) in &maps[..len] {
                rel += gq * nalgebra::SVector::<f64, 6>::from_column_slice(&x[6 * q..6 * q + 6]);
            }
            let f = g * rel;
            for &(p, gp) in &maps[..len] {
                let yp = gp.transpose() * f;
                for d in 0..6 {
                    y[6 * p + d] += yp[d];
                }
            }
        }
    }

    /// Largest penetration of the active contacts, m.
    pub fn max_penetration_m(&self) -> f64 {
        self.contacts
            .iter()
            .map(|c| c.penetration_m)
            .fold(0.0, f64::max)
    }

    /// The active contact with the largest penetration relative to its sphere radius.
    pub fn deepest_relative(&self) -> Option<&ActiveContact> {
        self.contacts.iter().max_by(|x, y| {
            (x.penetration_m / x.radius_m).total_cmp(&(y.penetration_m / y.radius_m))
        })
    }

    /// Penalty energy of the active contacts, sum 1/2 k_n delta^2, J (the elastic normal law F_n = k_n
    /// delta, §4.3).
    pub fn potential_energy_j(&self) -> f64 {
        self.contacts
            .iter()
            .map(|c| 0.5 * c.stiffness_n_m * c.penetration_m * c.penetration_m)
            .sum()
    }
}

fn arm(state: &State, s: &Sphere) -> Vector3<f64> {
    let f = &state.elems[s.element].frame;
    f.column(0) * s.offset[0] + f.column(1) * s.offset[1]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sphere against a solid box: outside near a face and a corner, and with the centre inside.
    #[test]
    fn box_wall_penetration_and_normal() {
        let w = Wall::Box {
            min: Vector3::new(0.0, 0.0, 0.0),
            max: Vector3::new(1.0, 1.0, 1.0),
        };
        let (pen, n) = w.contact(&Vector3::new(0.5, 0.5, 1.02), 0.05).unwrap();
        assert!((pen - 0.03).abs() < 1e-12 && (n - Vector3::z()).norm() < 1e-12);
        assert!(
            w.contact(&Vector3::new(1.04, 1.04, 0.5), 0.05).is_none(),
            "corner gap 0.0566 > r"
        );
        let (pen, n) = w.contact(&Vector3::new(0.5, 0.97, 0.5), 0.05).unwrap();
        assert!((pen - 0.08).abs() < 1e-12 && (n - Vector3::y()).norm() < 1e-12);
        let p = Wall::Plane {
            point: Vector3::zeros(),
            normal: Vector3::z(),
        };
        let (pen, n) = p.contact(&Vector3::new(3.0, -2.0, 0.01), 0.05).unwrap();
        assert!((pen - 0.04).abs() < 1e-12 && n == Vector3::z());
    }

    /// The Verlet neighbour list finds exactly the sphere pairs a brute-force O(n^2) search finds:
    /// twelve free members (0.05 m square, 4 ASI-Gauss members) laid out in a crossed stack 6 cm apart,
    /// moved towards each other step by step (the 1 cm gaps close after 28 steps; the list is rebuilt several
    /// times), compared at every position (the element pairs and the penetrations, to round-off).
    #[test]
    fn verlet_neighbour_list_matches_brute_force() {
        use crate::setup::{MemberDef, StructureSetup};
        let mut setup = StructureSetup::default();
        for k in 0..12 {
            let z = 0.06 * k as f64;
            let (a, b) = if k % 2 == 0 {
                ([-0.2, 0.01 * k as f64, z], [0.2, 0.01 * k as f64, z])
            } else {
                ([0.01 * k as f64, -0.2, z], [0.01 * k as f64, 0.2, z])
            };
            setup
                .members
                .push(MemberDef::free_seed(a, b, (0.05, 0.05), 4));
        }
        let (model, mut state, v) = Model::build(&setup).unwrap();
        let mut cs = ContactSystem::new(&ContactParams::default(), &[], &model, &state, &v);
        cs.exempt_pairs.clear();
        let (mut rebuilds, mut touching) = (0, 0);
        for step in 0..40 {
            // squeeze the stack: node k moves down by 4 mm per step times its height / 0.66 m, with a
            // small sideways wobble
            for (k, n) in state.nodes.iter_mut().enumerate() {
                let h = n.pos.z / 0.66;
                n.pos.z -= 0.004 * h;
                n.pos.x += 1e-4 * ((k + step) as f64).sin();
            }
            let before = cs.list_centers.last().copied();
            cs.detect(&model, &state, &v);
            if cs.list_centers.last().copied() != before {
                rebuilds += 1;
            }
            let mut fast: Vec<(usize, usize, i64)> = cs
                .contacts
                .iter()
                .filter_map(|c| {
                    c.b.map(|(eb, _)| (c.a.0, eb, (c.penetration_m * 1e12).round() as i64))
                })
                .collect();
            let mut slow = Vec::new();
            let sp = &cs.spheres;
            for i in 0..sp.len() {
                for j in i + 1..sp.len() {
                    let (s, t) = (&sp[i], &sp[j]);
                    if s.element == t.element || shares_node(&model, s.element, t.element) {
                        continue;
                    }
                    let pen = s.radius + t.radius - (s.center - t.center).norm();
                    if pen > 0.0 {
                        slow.push((s.element, t.element, (pen * 1e12).round() as i64));
                    }
                }
            }
            fast.sort_unstable();
            slow.sort_unstable();
            assert_eq!(fast, slow, "step {step}");
            touching += slow.len();
        }
        eprintln!("neighbour list rebuilt {rebuilds} times in 40 positions, {touching} contacts");
        assert!(touching > 0, "the stack must come into contact");
        assert!(
            rebuilds >= 2,
            "the list must have been rebuilt ({rebuilds})"
        );
    }
}
