//! Polygon walls by the method of images (fluid-isph.md §4.3, the "IERP-like" semi-implicit
//! formulation; the paper's IERP model itself is not public).
//!
//! Every particle within r_e of a wall face sees the mirror images of its neighbours (and of
//! itself) across that face; near concave orthogonal edges and corners also the double and
//! triple images. An image of j seen from i is admitted only when
//! - every face of the product is within r_e of both i and j (so a_ij = a_ji: the PPE stays
//!   symmetric, because reflections are isometries),
//! - the faces of a product are mutually orthogonal and at most one of them is not a tank face
//!   (products across two faces of one obstacle would double-count its convex edges),
//! - both T x_i and T x_j fall inside solid (so images never overlap real fluid, e.g. next to
//!   an obstacle's convex edge).
//!
//! On a resting lattice these images reproduce the virtual half-lattice of Harada et al.'s
//! wall weight tables exactly (fluid-isph.md §4.3), so a particle next to a wall sees the
//! interior values of ρ̂ and m_i. The same images enter the density, the moment matrix, the
//! PPE (with hydrostatic image pressure p_j' = p_j + ρ0 g·(x_j' − x_j)), the pressure gradient,
//! the divergence, the viscous term (slip-ratio image velocities) and the point sampling.

pub(crate) mod geometry;
pub(crate) mod piston;

use geometry::{FaceOwner, WallFace, segment_hits_box};
use piston::PistonMotion;

use crate::linalg3::{axpy, dot, norm2, sub};
use crate::neighbours::grid::Grid;
use crate::setup::FluidSetup;

/// Most faces one particle interacts with at once (a corner of the tank next to an obstacle).
pub(crate) const MAX_NEAR: usize = 4;

/// The faces within r_e of one particle and which products of them may form images.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct NearPlanes {
    pub n: u8,
    pub ids: [u16; MAX_NEAR],
    /// Signed distance to each face of `ids` (positive: the fluid side), m.
    pub s: [f64; MAX_NEAR],
    /// Bit m (1 ≤ m < 2^n) set when mask m is an admissible transform for this particle:
    /// orthogonal faces, at most one non-tank face, and T x_i inside solid.
    pub ok_masks: u16,
}

impl NearPlanes {
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

/// A thin-wall blocker: pairs whose segment crosses it do not interact.
#[derive(Debug, Clone, Copy)]
enum Blocker {
    Obstacle(usize),
    Face(usize),
}

/// A tank face driven as a piston wave maker ([`piston`]).
#[derive(Debug, Clone)]
struct Piston {
    /// Index in [`Walls::faces`].
    face: usize,
    /// Tank face 0..4 in the order [x_min, x_max, y_min, y_max].
    tank_face: usize,
    /// The face's coordinate along its axis at rest, m.
    rest: f64,
    motion: PistonMotion,
}

/// All walls of the scene.
#[derive(Debug, Clone)]
pub(crate) struct Walls {
    pub faces: Vec<WallFace>,
    orthogonal: Vec<bool>,
    /// The tank's faces where they are now (a piston's face moves), m.
    tank_min: [f64; 3],
    tank_max: [f64; 3],
    /// Each tank face's velocity along its inward normal, m/s (a piston's; 0 otherwise).
    tank_speed: [f64; 6],
    tank_closed: [bool; 6],
    pistons: Vec<Piston>,
    obstacles: Vec<([f64; 3], [f64; 3])>,
    /// For each obstacle, the resolved body (`boundary = "walls"`) it is, if any.
    obstacle_body: Vec<Option<u16>>,
    /// Full kernel support at the obstacles' convex edges (`IsphParams::convex_edge_support`).
    convex_edge_support: bool,
    re: f64,
    min_distance: f64,
    slip: f64,
    /// Half the Verlet skin, m: between list builds a particle may be this far from the cell
    /// it was sorted into, so the per-cell face candidates reach this much farther.
    half_skin: f64,
    // Per grid cell: candidate faces and blockers (CSR).
    cell_face_ptr: Vec<u32>,
    cell_faces: Vec<u16>,
    cell_block_ptr: Vec<u32>,
    cell_blocks: Vec<Blocker>,
}

/// Whether `a` and `b` lie beyond opposite faces of the box along some axis.
fn opposite_sides(a: [f64; 3], b: [f64; 3], min: [f64; 3], max: [f64; 3]) -> bool {
    (0..3).any(|k| (a[k] <= min[k] && b[k] >= max[k]) || (b[k] <= min[k] && a[k] >= max[k]))
}

fn box_distance(x: [f64; 3], min: [f64; 3], max: [f64; 3]) -> f64 {
    let mut s = 0.0;
    for k in 0..3 {
        let e = (min[k] - x[k]).max(0.0).max(x[k] - max[k]);
        s += e * e;
    }
    s.sqrt()
}

impl Walls {
    /// Faces of the tank, the obstacles and the polygons; candidate lists on `grid`.
    pub fn new(setup: &FluidSetup, grid: &Grid) -> Walls {
        let d = setup.particle_diameter_m;
        let re = setup.params.influence_radius_over_d * d;
        let t = &setup.tank;
        let closed = t.closed_faces();
        let mut faces = Vec::new();
        for (k, &is_closed) in closed.iter().enumerate() {
            if !is_closed {
                continue;
            }
            let axis = k / 2;
            let mut n = [0.0; 3];
            let point = if k % 2 == 0 {
                n[axis] = 1.0;
                t.min_m
            } else {
                n[axis] = -1.0;
                t.max_m
            };
            faces.push(WallFace::plane(point, n, FaceOwner::Tank(k as u8)));
        }
        let eps = 1e-9 * d;
        let boxes = setup.wall_boxes();
        for (oi, o) in boxes.iter().enumerate() {
            let (omin, omax) = (o.0, o.1);
            for k in 0..6 {
                let axis = k / 2;
                let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut n = [0.0; 3];
                let c = if k % 2 == 0 {
                    n[axis] = -1.0;
                    omin[axis]
                } else {
                    n[axis] = 1.0;
                    omax[axis]
                };
                // A face lying on a closed tank face with its fluid side outside the tank
                // never meets fluid: skip it.
                let on_tank = (k % 2 == 0 && closed[2 * axis] && (c - t.min_m[axis]).abs() < eps)
                    || (k % 2 == 1 && closed[2 * axis + 1] && (c - t.max_m[axis]).abs() < eps);
                if on_tank {
                    continue;
                }
                let corner = |u: f64, v: f64| {
                    let mut p = [0.0; 3];
                    p[axis] = c;
                    p[a1] = u;
                    p[a2] = v;
                    p
                };
                let verts = vec![
                    corner(omin[a1], omin[a2]),
                    corner(omax[a1], omin[a2]),
                    corner(omax[a1], omax[a2]),
                    corner(omin[a1], omax[a2]),
                ];
                faces.push(WallFace::polygon(verts, n, FaceOwner::Obstacle(oi)));
            }
        }
        for (pi, p) in setup.polygons.iter().enumerate() {
            faces.push(WallFace::polygon(
                p.vertices_m.clone(),
                p.normal,
                FaceOwner::Polygon(pi),
            ));
        }
        let g = setup.gravity_m_s2.iter().map(|c| c * c).sum::<f64>().sqrt();
        let pistons = setup
            .wave_makers
            .iter()
            .map(|w| {
                let k = w.face.index();
                let owner = FaceOwner::Tank(k as u8);
                let motion = PistonMotion::of(w, g);
                let axis = k / 2;
                Piston {
                    face: faces
                        .iter()
                        .position(|f| f.owner == owner)
                        .expect("a wave maker's face is a closed tank face (FluidSetup::validate)"),
                    tank_face: k,
                    rest: if k % 2 == 0 {
                        t.min_m[axis]
                    } else {
                        t.max_m[axis]
                    },
                    motion,
                }
            })
            .collect();
        let nf = faces.len();
        let mut orthogonal = vec![false; nf * nf];
        for a in 0..nf {
            for b in 0..nf {
                orthogonal[a * nf + b] = dot(faces[a].normal, faces[b].normal).abs() < 1e-9;
            }
        }
        let obstacles: Vec<_> = boxes.iter().map(|o| (o.0, o.1)).collect();
        let obstacle_body = boxes.iter().map(|o| o.2).collect();
        let mut w = Walls {
            faces,
            orthogonal,
            tank_min: t.min_m,
            tank_max: t.max_m,
            tank_speed: [0.0; 6],
            tank_closed: closed,
            pistons,
            obstacles,
            obstacle_body,
            convex_edge_support: setup.params.convex_edge_support,
            re,
            min_distance: setup.params.wall_min_distance_over_d * d,
            slip: setup.params.slip_ratio,
            half_skin: 0.5 * setup.params.neighbour_skin_over_d * d,
            cell_face_ptr: Vec::new(),
            cell_faces: Vec::new(),
            cell_block_ptr: Vec::new(),
            cell_blocks: Vec::new(),
        };
        w.build_cell_candidates(grid);
        w
    }

    fn build_cell_candidates(&mut self, grid: &Grid) {
        let half_diag = 0.5 * 3f64.sqrt() * grid.cell.iter().fold(0.0, |a: f64, &c| a.max(c));
        let reach = self.re + half_diag + self.half_skin + 1e-12;
        // A piston's face is a candidate wherever its stroke takes it.
        let mut stroke = vec![0.0; self.faces.len()];
        for p in &self.pistons {
            stroke[p.face] = p.motion.max_displacement();
        }
        self.cell_face_ptr = vec![0];
        self.cell_block_ptr = vec![0];
        for cz in 0..grid.dims[2] {
            for cy in 0..grid.dims[1] {
                for cx in 0..grid.dims[0] {
                    let c = grid.centre([cx, cy, cz]);
                    // Boundary cells also hold clamped points from outside the grid: give
                    // them every face within reach of the clamped region conservatively.
                    let boundary = cx == 0
                        || cy == 0
                        || cz == 0
                        || cx + 1 == grid.dims[0]
                        || cy + 1 == grid.dims[1]
                        || cz + 1 == grid.dims[2];
                    for (fi, f) in self.faces.iter().enumerate() {
                        if boundary || f.distance(c) < reach + stroke[fi] {
                            self.cell_faces.push(fi as u16);
                            if !matches!(f.owner, FaceOwner::Tank(_) | FaceOwner::Obstacle(_)) {
                                self.cell_blocks.push(Blocker::Face(fi));
                            }
                        }
                    }
                    for (oi, (mn, mx)) in self.obstacles.iter().enumerate() {
                        if boundary || box_distance(c, *mn, *mx) < reach {
                            self.cell_blocks.push(Blocker::Obstacle(oi));
                        }
                    }
                    self.cell_face_ptr.push(self.cell_faces.len() as u32);
                    self.cell_block_ptr.push(self.cell_blocks.len() as u32);
                }
            }
        }
    }

    /// Whether `cell` has thin-wall blockers (pairs from it need the crossing test).
    #[inline(always)]
    pub fn cell_has_blockers(&self, cell: usize) -> bool {
        self.cell_block_ptr[cell] != self.cell_block_ptr[cell + 1]
    }

    /// Whether the pair a–b (a in `cell`) is separated by an obstacle or polygon.
    pub fn blocked(&self, cell: usize, a: [f64; 3], b: [f64; 3]) -> bool {
        let r = self.cell_block_ptr[cell] as usize..self.cell_block_ptr[cell + 1] as usize;
        self.cell_blocks[r].iter().any(|bl| match *bl {
            Blocker::Obstacle(o) => {
                let (mn, mx) = self.obstacles[o];
                // With the convex-edge support, only a pair on opposite sides of the box (a
                // thin one) is blocked; a pair around one of its convex edges sees each other,
                // as the kernel support of a particle there holds them.
                segment_hits_box(a, b, mn, mx)
                    && (!self.convex_edge_support || opposite_sides(a, b, mn, mx))
            }
            Blocker::Face(f) => self.faces[f].segment_crosses(a, b),
        })
    }

    /// Whether `p` lies inside solid: beyond a closed tank face, inside an obstacle, or
    /// behind a polygon within r_e.
    pub fn in_solid(&self, p: [f64; 3]) -> bool {
        for k in 0..3 {
            if (self.tank_closed[2 * k] && p[k] < self.tank_min[k])
                || (self.tank_closed[2 * k + 1] && p[k] > self.tank_max[k])
            {
                return true;
            }
        }
        if self
            .obstacles
            .iter()
            .any(|(mn, mx)| (0..3).all(|k| p[k] > mn[k] && p[k] < mx[k]))
        {
            return true;
        }
        self.faces.iter().any(|f| {
            matches!(f.owner, FaceOwner::Polygon(_)) && {
                let s = f.signed_distance(p);
                s < 0.0 && s > -self.re && f.projects_inside(p, 0.0)
            }
        })
    }

    /// Applies the reflections of `mask` (bits over `near.ids`) to a point.
    #[inline]
    pub fn transform_point(&self, near: &NearPlanes, mask: u8, mut x: [f64; 3]) -> [f64; 3] {
        for b in 0..near.n as usize {
            if mask & (1 << b) != 0 {
                x = self.faces[near.ids[b] as usize].reflect_point(x);
            }
        }
        x
    }

    /// Applies the viscous image-velocity maps (slip ratio s, fluid-isph.md §4.3 item 6:
    /// v' = −v_n + (2s − 1) v_t) of `mask` to a velocity. For the viscous term and the
    /// sampled velocity only; impermeability uses [`Walls::mirror_velocity`].
    #[inline]
    pub fn transform_velocity(&self, near: &NearPlanes, mask: u8, v: [f64; 3]) -> [f64; 3] {
        self.map_velocity(near, mask, v, self.slip)
    }

    /// Applies the fixed-wall mirror of `mask` to a vector (normal component reversed,
    /// tangential copied), ignoring the walls' own motion: for perturbation fields that the
    /// walls' motion does not drive (`crate::self_induced`).
    #[inline]
    pub fn reflect_vector(&self, near: &NearPlanes, mask: u8, mut v: [f64; 3]) -> [f64; 3] {
        for b in 0..near.n as usize {
            if mask & (1 << b) != 0 {
                v = self.faces[near.ids[b] as usize].reflect_vector(v, 1.0);
            }
        }
        v
    }

    /// The tank's lower and upper corners where its faces stand now (a piston moves its face).
    pub fn tank_bounds(&self) -> ([f64; 3], [f64; 3]) {
        (self.tank_min, self.tank_max)
    }

    /// Whether some face moves (a piston wave maker).
    #[inline(always)]
    pub fn has_moving_faces(&self) -> bool {
        !self.pistons.is_empty()
    }

    /// The acceleration of the walls of `mask` over the current step, m/s²: the sum of the
    /// moving faces' accelerations (each along its normal; the faces of a product are
    /// orthogonal, so each component belongs to one face). The image pressure of a fluid
    /// particle across them is the continuation p_j' = p_j + ρ0 (g − a_w)·(x_j' − x_j) of
    /// the momentum balance ∂p/∂n = ρ0 (g − a_w)·n at a wall accelerating at a_w.
    #[inline]
    pub fn image_acceleration(&self, near: &NearPlanes, mask: u8) -> [f64; 3] {
        let mut a = [0.0; 3];
        for b in 0..near.n as usize {
            if mask & (1 << b) != 0 {
                let f = &self.faces[near.ids[b] as usize];
                a = axpy(a, f.accel, f.normal);
            }
        }
        a
    }

    /// Sets the pistons' velocity U(t) and their acceleration (U(t + Δt) − U(t))/Δt for the
    /// step t → t + Δt (the faces stay at X(t), where [`Walls::move_to`] put them). With this
    /// pair the PPE's mirrored v* (relative to U(t)) and the image pressure's −ρ0 a_w step
    /// give the corrected velocity the wall's U(t + Δt) at the face (docs/isph.md, "Piston
    /// wave maker").
    pub fn prepare_step(&mut self, t: f64, dt: f64) {
        for p in &self.pistons {
            let (_, u0) = p.motion.at(t);
            let (_, u1) = p.motion.at(t + dt);
            let f = &mut self.faces[p.face];
            f.speed = u0;
            f.accel = (u1 - u0) / dt;
            self.tank_speed[p.tank_face] = u0;
        }
    }

    /// Moves the pistons to X(t) with velocity U(t) and no acceleration: until the next step's
    /// [`Walls::prepare_step`] (the acceleration over that step depends on its Δt), samples and
    /// probes read the image pressure across a piston without the −ρ0 a_w step.
    pub fn move_to(&mut self, t: f64) {
        for p in &self.pistons {
            let (x, u) = p.motion.at(t);
            let axis = p.tank_face / 2;
            let f = &mut self.faces[p.face];
            // x along the inward normal: +axis for a min face, −axis for a max face.
            let at = p.rest + x * f.normal[axis];
            f.point[axis] = at;
            f.speed = u;
            f.accel = 0.0;
            if p.tank_face % 2 == 0 {
                self.tank_min[axis] = at;
            } else {
                self.tank_max[axis] = at;
            }
            self.tank_speed[p.tank_face] = u;
        }
    }

    /// Applies the mirror reflections of `mask` to a velocity (normal component reversed,
    /// tangential copied, whatever the slip ratio): the image velocity of the divergence of
    /// v* (fluid-isph.md §4.3 item 5, "mirrored velocities, so the wall is impermeable in the
    /// PPE source"). The slip ratio acts in the viscous term only (§4.3 item 6): with the
    /// slip map here, a no-slip floor read a sheet accelerating along it as a divergence
    /// source of 2 v_t·∇W per image (docs/isph.md §10).
    #[inline]
    pub fn mirror_velocity(&self, near: &NearPlanes, mask: u8, v: [f64; 3]) -> [f64; 3] {
        self.map_velocity(near, mask, v, 1.0)
    }

    #[inline(always)]
    fn map_velocity(&self, near: &NearPlanes, mask: u8, mut v: [f64; 3], slip: f64) -> [f64; 3] {
        for b in 0..near.n as usize {
            if mask & (1 << b) != 0 {
                v = self.faces[near.ids[b] as usize].image_velocity(v, slip);
            }
        }
        v
    }

    /// Faces within r_e of `x` on their fluid side, with the admissible transforms.
    pub fn near_planes(&self, cell: usize, x: [f64; 3]) -> NearPlanes {
        let mut near = NearPlanes::default();
        let mut dist = [0.0f64; MAX_NEAR];
        let r = self.cell_face_ptr[cell] as usize..self.cell_face_ptr[cell + 1] as usize;
        for &fi in &self.cell_faces[r] {
            let f = &self.faces[fi as usize];
            let s = f.signed_distance(x);
            if s <= 0.0 || s >= self.re {
                continue;
            }
            let dd = f.distance(x);
            if dd >= self.re {
                continue;
            }
            // Keep the MAX_NEAR nearest.
            let n = near.n as usize;
            if n < MAX_NEAR {
                near.ids[n] = fi;
                near.s[n] = s;
                dist[n] = dd;
                near.n += 1;
            } else {
                let (worst, &wd) = dist
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1.total_cmp(b.1))
                    .unwrap();
                if dd < wd {
                    near.ids[worst] = fi;
                    near.s[worst] = s;
                    dist[worst] = dd;
                }
            }
        }
        let nf = self.faces.len();
        for mask in 1u8..(1u8 << near.n) {
            let mut ok = true;
            let mut non_tank = 0;
            let mut owners = None;
            for a in 0..near.n as usize {
                if mask & (1 << a) == 0 {
                    continue;
                }
                let fa = near.ids[a] as usize;
                let owner = self.faces[fa].owner;
                if !matches!(owner, FaceOwner::Tank(_)) {
                    non_tank += 1;
                    // Faces of one obstacle may form a product (its convex edges and corners,
                    // below); faces of different obstacles or polygons may not.
                    match (owners, owner) {
                        (None, _) => owners = Some(owner),
                        (Some(FaceOwner::Obstacle(o)), FaceOwner::Obstacle(q)) if o == q => {}
                        _ => ok = false,
                    }
                }
                for b in a + 1..near.n as usize {
                    if mask & (1 << b) != 0 && !self.orthogonal[fa * nf + near.ids[b] as usize] {
                        ok = false;
                    }
                }
            }
            let product_ok = non_tank <= 1 || (self.convex_edge_support && ok);
            if ok && product_ok && self.in_solid(self.transform_point(&near, mask, x)) {
                near.ok_masks |= 1 << mask;
            }
        }
        near
    }

    /// Visits the admissible images of x_j seen from x_i: calls `f(mask, x_i − T x_j, T x_j)`
    /// for each with |x_i − T x_j| < r_e. `ni` and `nj` must be the near faces of x_i and x_j
    /// at these positions (their signed distances serve the distance bound below).
    #[inline]
    pub fn for_each_image(
        &self,
        xi: [f64; 3],
        ni: &NearPlanes,
        xj: [f64; 3],
        nj: &NearPlanes,
        mut f: impl FnMut(u8, [f64; 3], [f64; 3]),
    ) {
        let re2 = self.re * self.re;
        // x_j's signed distances to x_i's faces, and which of them x_j is near (an image
        // reflects only across faces near both: beyond r_e from a face, x_j's mirror is
        // farther than r_e from x_i).
        let (mut sj, mut shared) = ([0.0; MAX_NEAR], 0u8);
        for b in 0..ni.n as usize {
            if let Some(k) = nj.ids[..nj.n as usize]
                .iter()
                .position(|&id| id == ni.ids[b])
            {
                sj[b] = nj.s[k];
                shared |= 1 << b;
            }
        }
        if shared == 0 {
            return;
        }
        // Reflections across orthogonal faces move x_j along each normal by −2 s_j(b), so
        // |x_i − T x_j|² = |x_i − x_j|² + 4 Σ_b s_i(b) s_j(b) (s = signed distance, positive
        // on the fluid side). That bound rejects most candidates before the transform; its
        // margin (1e-6 of r_e², far above rounding and the 1e-9 orthogonality tolerance) keeps
        // every image the exact test below would keep.
        let r2 = norm2(sub(xi, xj));
        let reject = re2 * (1.0 + 1e-6);
        let mut m = ni.ok_masks;
        while m != 0 {
            let mask = m.trailing_zeros() as u8;
            m &= m - 1;
            if mask & !shared != 0 {
                continue;
            }
            let mut lift = 0.0;
            for b in 0..ni.n as usize {
                if mask & (1 << b) != 0 {
                    lift += ni.s[b] * sj[b];
                }
            }
            if r2 + 4.0 * lift >= reject {
                continue;
            }
            let img = self.transform_point(ni, mask, xj);
            let rel = sub(xi, img);
            if norm2(rel) < re2 && self.in_solid(img) {
                f(mask, rel, img);
            }
        }
    }

    /// The walled resolved body (`boundary = "walls"`) that face `fi` belongs to, if any.
    #[inline]
    pub fn face_body(&self, fi: usize) -> Option<u16> {
        match self.faces[fi].owner {
            FaceOwner::Obstacle(oi) => self.obstacle_body[oi],
            _ => None,
        }
    }

    /// Safety net (fluid-isph.md §4.3 item 8): a particle closer than the minimum distance to
    /// a wall is put back at that distance and loses its inward normal velocity.
    pub fn enforce_min_distance(&self, x: &mut [f64; 3], v: &mut [f64; 3]) -> Correction {
        let dm = self.min_distance;
        let mut acted = false;
        let mut body = None;
        for k in 0..3 {
            // A moving (piston) face leaves the particle at least its own normal velocity.
            if self.tank_closed[2 * k] && x[k] < self.tank_min[k] + dm {
                x[k] = self.tank_min[k] + dm;
                v[k] = v[k].max(self.tank_speed[2 * k]);
                acted = true;
            }
            if self.tank_closed[2 * k + 1] && x[k] > self.tank_max[k] - dm {
                x[k] = self.tank_max[k] - dm;
                v[k] = v[k].min(-self.tank_speed[2 * k + 1]);
                acted = true;
            }
        }
        for (oi, (mn, mx)) in self.obstacles.iter().enumerate() {
            if (0..3).all(|k| x[k] > mn[k] - dm && x[k] < mx[k] + dm) {
                let before = *v;
                // Push out through the face of least penetration.
                let mut best = (f64::INFINITY, 0usize, 0.0f64);
                for k in 0..3 {
                    let lo = x[k] - (mn[k] - dm);
                    let hi = (mx[k] + dm) - x[k];
                    if lo < best.0 {
                        best = (lo, k, -1.0);
                    }
                    if hi < best.0 {
                        best = (hi, k, 1.0);
                    }
                }
                let (_, k, sgn) = best;
                if sgn < 0.0 {
                    x[k] = mn[k] - dm;
                    v[k] = v[k].min(0.0);
                } else {
                    x[k] = mx[k] + dm;
                    v[k] = v[k].max(0.0);
                }
                if let Some(b) = self.obstacle_body[oi] {
                    body = Some((b, sub(*v, before)));
                }
                acted = true;
            }
        }
        for f in &self.faces {
            if !matches!(f.owner, FaceOwner::Polygon(_)) {
                continue;
            }
            let s = f.signed_distance(*x);
            if s < dm && s > -0.5 * self.re && f.projects_inside(*x, 0.0) {
                *x = axpy(*x, dm - s, f.normal);
                let vn = dot(*v, f.normal);
                if vn < 0.0 {
                    *v = axpy(*v, -vn, f.normal);
                }
                acted = true;
            }
        }
        Correction { acted, body }
    }
}

/// What the wall safety net did to one particle ([`Walls::enforce_min_distance`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Correction {
    /// It acted: the particle was closer than the minimum distance to some wall.
    pub acted: bool,
    /// The walled resolved body that pushed it out, and the velocity change it gave, m/s.
    pub body: Option<(u16, [f64; 3])>,
}
