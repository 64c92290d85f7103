//! Plain-data description of a fluid scene ([`FluidSetup`]) and its validation and
//! particle generation.

use serde::Deserialize;

use crate::error::{FluidError, invalid};
use crate::params::IsphParams;

/// Which faces of the axis-aligned tank are walls. Default: all closed but the top.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoxFaces {
    /// Face x = min.
    pub x_min: bool,
    /// Face x = max.
    pub x_max: bool,
    /// Face y = min.
    pub y_min: bool,
    /// Face y = max.
    pub y_max: bool,
    /// Face z = min (floor).
    pub z_min: bool,
    /// Face z = max (lid).
    pub z_max: bool,
}

impl Default for BoxFaces {
    fn default() -> Self {
        BoxFaces {
            x_min: true,
            x_max: true,
            y_min: true,
            y_max: true,
            z_min: true,
            z_max: false,
        }
    }
}

impl BoxFaces {
    /// Closed flags in the order [x_min, x_max, y_min, y_max, z_min, z_max].
    pub fn as_array(&self) -> [bool; 6] {
        [
            self.x_min, self.x_max, self.y_min, self.y_max, self.z_min, self.z_max,
        ]
    }
}

/// Axis-aligned tank: the fluid lives inside [min_m, max_m].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxWalls {
    /// Lower corner, m.
    pub min_m: [f64; 3],
    /// Upper corner, m.
    pub max_m: [f64; 3],
    /// Which faces are walls (open faces let particles leave; an open top is usual).
    #[serde(default)]
    pub faces: BoxFaces,
    /// Periodic axes [x, y, z] (z must be false): such an axis has no walls on its two faces,
    /// whatever `faces` says; a particle leaving through one comes back through the other, and
    /// the particles near one face see those near the other (docs/isph.md, "Periodic sides").
    #[serde(default)]
    pub periodic: [bool; 3],
}

impl BoxWalls {
    /// Closed flags in the order of [`BoxFaces::as_array`], with the faces of the periodic
    /// axes open.
    pub fn closed_faces(&self) -> [bool; 6] {
        let mut c = self.faces.as_array();
        for k in 0..3 {
            if self.periodic[k] {
                c[2 * k] = false;
                c[2 * k + 1] = false;
            }
        }
        c
    }
}

/// A solid axis-aligned box inside the tank; its six faces are walls (fluid outside).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxObstacle {
    /// Lower corner, m.
    pub min_m: [f64; 3],
    /// Upper corner, m.
    pub max_m: [f64; 3],
}

/// A planar convex wall polygon; the fluid is on the side its normal points to.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallPolygon {
    /// Vertices in order around the polygon (at least 3, coplanar, convex), m.
    pub vertices_m: Vec<[f64; 3]>,
    /// Normal pointing into the fluid (normalised internally).
    pub normal: [f64; 3],
}

/// A box of water filled with particles on a cubic lattice of spacing d, centres at
/// min + (k + ½) d. The number of layers per axis is round((max − min)/d).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterBlock {
    /// Lower corner, m.
    pub min_m: [f64; 3],
    /// Upper corner, m.
    pub max_m: [f64; 3],
    /// Initial velocity of the block's particles, m/s (default at rest).
    #[serde(default)]
    pub initial_velocity_m_s: [f64; 3],
}

/// A named fixed box made of solid particles on the same lattice rule as [`WaterBlock`]
/// (the paper's resolved PMS reference, fluid-isph.md §6). Water particles whose centres fall
/// inside it are not created. The case file's `[[fluid.resolved_body]]` type, reused as it is.
pub use protocol::case::{BodyBoundary, ResolvedBody};

/// A piston wave maker: a side face of the tank moving along its inward normal
/// (`crate::walls::piston`). The case file's `[[fluid.wave_maker]]` type, reused as it is.
pub use protocol::case::{SolitaryWave, TankFace, WaveMaker};

/// Everything the solver needs, as plain data.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSetup {
    /// Particle diameter (lattice spacing) d, m. Paper Table 1: 5e-3.
    pub particle_diameter_m: f64,
    /// Nominal time step, m. Paper Table 1: 5e-4 s. Checked against the viscous and body-force
    /// limits at construction.
    pub dt_s: f64,
    /// Reference density ρ0, kg/m³. Paper Table 1: 1000.
    pub density_kg_m3: f64,
    /// Kinematic viscosity ν, m²/s. Paper Table 1: 1e-6.
    pub kinematic_viscosity_m2_s: f64,
    /// Gravity vector, m/s². Paper Table 1: [0, 0, −9.8].
    pub gravity_m_s2: [f64; 3],
    /// The tank.
    pub tank: BoxWalls,
    /// Solid boxes inside the tank.
    #[serde(default)]
    pub obstacles: Vec<BoxObstacle>,
    /// Extra planar convex wall polygons.
    #[serde(default)]
    pub polygons: Vec<WallPolygon>,
    /// Water blocks.
    pub water: Vec<WaterBlock>,
    /// Resolved bodies (PMS reference).
    #[serde(default)]
    pub resolved_bodies: Vec<ResolvedBody>,
    /// Piston wave makers.
    #[serde(default)]
    pub wave_makers: Vec<WaveMaker>,
    /// Numerics.
    #[serde(default)]
    pub params: IsphParams,
}

/// A generated particle before it enters the solver.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewParticle {
    pub x: [f64; 3],
    pub v: [f64; 3],
    /// `None` for fluid, `Some(body index)` for a resolved-body particle.
    pub body: Option<u16>,
}

fn finite3(name: &str, v: [f64; 3]) -> Result<(), FluidError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(invalid(name, v, "must be finite"))
    }
}

fn check_box(name: &str, min: [f64; 3], max: [f64; 3]) -> Result<(), FluidError> {
    finite3(&format!("{name}.min_m"), min)?;
    finite3(&format!("{name}.max_m"), max)?;
    if (0..3).any(|k| max[k] <= min[k]) {
        return Err(invalid(
            &format!("{name}.max_m"),
            max,
            "every component must exceed min_m",
        ));
    }
    Ok(())
}

/// A wave maker's displacement table: two or more nodes, times finite and strictly
/// increasing, displacements finite, the first 0 and none negative.
fn check_table(name: &str, t: &[f64], x: &[f64]) -> Result<(), FluidError> {
    if t.len() != x.len() {
        return Err(invalid(
            &format!("{name}.displacement_m"),
            x.len(),
            &format!("needs one value per time_s entry ({})", t.len()),
        ));
    }
    if t.len() < 2 {
        return Err(invalid(
            &format!("{name}.time_s"),
            t.len(),
            "needs at least two entries",
        ));
    }
    if let Some(k) = (0..t.len()).find(|&k| !t[k].is_finite() || (k > 0 && t[k] <= t[k - 1])) {
        return Err(invalid(
            &format!("{name}.time_s[{k}]"),
            t[k],
            "times must be finite and strictly increasing",
        ));
    }
    if let Some(k) = (0..x.len()).find(|&k| !x[k].is_finite() || x[k] < 0.0) {
        return Err(invalid(
            &format!("{name}.displacement_m[{k}]"),
            x[k],
            "must be finite and >= 0 (into the tank; the piston may not leave it: move the \
             tank face out and add the offset to the table)",
        ));
    }
    if x[0] != 0.0 {
        return Err(invalid(
            &format!("{name}.displacement_m[0]"),
            x[0],
            "the piston starts at the tank face: the first displacement must be 0",
        ));
    }
    Ok(())
}

fn inside_box(x: [f64; 3], min: [f64; 3], max: [f64; 3]) -> bool {
    (0..3).all(|k| x[k] > min[k] && x[k] < max[k])
}

fn boxes_overlap(a: (&[f64; 3], &[f64; 3]), b: (&[f64; 3], &[f64; 3]), tol: f64) -> bool {
    (0..3).all(|k| a.0[k] < b.1[k] - tol && b.0[k] < a.1[k] - tol)
}

fn lattice_fill(min: [f64; 3], max: [f64; 3], d: f64, mut f: impl FnMut([f64; 3])) {
    let n: Vec<usize> = (0..3)
        .map(|k| ((max[k] - min[k]) / d).round().max(0.0) as usize)
        .collect();
    for iz in 0..n[2] {
        for iy in 0..n[1] {
            for ix in 0..n[0] {
                f([
                    min[0] + (ix as f64 + 0.5) * d,
                    min[1] + (iy as f64 + 0.5) * d,
                    min[2] + (iz as f64 + 0.5) * d,
                ]);
            }
        }
    }
}

impl FluidSetup {
    /// Checks a setup before anything is built: every value (`FluidSetup::validate`), the
    /// nominal time step against the body-force and viscous limits of fluid-isph.md §2.6, and
    /// against the CFL limit for the fastest flow the water can produce: a dam-break front runs
    /// at 2√(g H) (Ritter's solution), H the height of the tallest water block above the tank
    /// floor. The run itself checks the CFL number every step with the real velocities.
    pub fn check(&self) -> Result<(), FluidError> {
        self.validate()?;
        let p = &self.params;
        let kernel = crate::kernel::Kernel::new(
            p.kernel,
            p.influence_radius_over_d * self.particle_diameter_m,
            p.laplacian_eta2_over_h2,
        );
        let h = kernel.h();
        let g = self.gravity_m_s2.iter().map(|c| c * c).sum::<f64>().sqrt();
        let dt = self.dt_s;
        let unstable = |limit, max_dt_s| FluidError::UnstableTimeStep {
            step: 0,
            limit,
            dt_s: dt,
            max_dt_s,
        };
        if g > 0.0 && dt > 0.25 * (h / g).sqrt() {
            return Err(unstable("gravity", 0.25 * (h / g).sqrt()));
        }
        let nu = self.kinematic_viscosity_m2_s;
        if p.viscous && nu > 0.0 && dt > 0.125 * h * h / nu {
            return Err(unstable("viscous", 0.125 * h * h / nu));
        }
        let height = self
            .water
            .iter()
            .map(|w| w.max_m[2] - self.tank.min_m[2])
            .fold(0.0, f64::max);
        let front = 2.0 * (g * height).sqrt()
            + self
                .water
                .iter()
                .map(|w| {
                    w.initial_velocity_m_s
                        .iter()
                        .map(|c| c * c)
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(0.0, f64::max);
        if front > 0.0 && dt > p.max_cfl * self.particle_diameter_m / front {
            return Err(unstable(
                "cfl",
                p.max_cfl * self.particle_diameter_m / front,
            ));
        }
        // A piston drags the water beside it at its own speed.
        for (i, w) in self.wave_makers.iter().enumerate() {
            let speed = crate::walls::piston::PistonMotion::of(w, g).max_speed();
            let max_dt = p.max_cfl * self.particle_diameter_m / speed;
            if speed > 0.0 && dt > max_dt {
                return Err(invalid(
                    &format!("wave_makers[{i}]"),
                    speed,
                    &format!(
                        "the piston moves at up to {speed:.4} m/s: dt = {dt:e} s exceeds the \
                         CFL stability limit max_cfl d / U = {max_dt:e} s (slow the piston or \
                         shorten the step)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks every value; the error names the key.
    pub(crate) fn validate(&self) -> Result<(), FluidError> {
        let d = self.particle_diameter_m;
        if !(d.is_finite() && d > 0.0) {
            return Err(invalid("particle_diameter_m", d, "must be finite and > 0"));
        }
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(invalid("dt_s", self.dt_s, "must be finite and > 0"));
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 > 0.0) {
            return Err(invalid("density_kg_m3", self.density_kg_m3, "must be > 0"));
        }
        if !(self.kinematic_viscosity_m2_s.is_finite() && self.kinematic_viscosity_m2_s >= 0.0) {
            return Err(invalid(
                "kinematic_viscosity_m2_s",
                self.kinematic_viscosity_m2_s,
                "must be finite and >= 0",
            ));
        }
        finite3("gravity_m_s2", self.gravity_m_s2)?;
        self.params.validate()?;
        let t = &self.tank;
        check_box("tank", t.min_m, t.max_m)?;
        let re = self.params.influence_radius_over_d * d;
        if (0..3).any(|k| t.max_m[k] - t.min_m[k] < 2.0 * d) {
            return Err(invalid(
                "tank",
                (t.min_m, t.max_m),
                "must be at least 2 d wide",
            ));
        }
        let eps = 1e-9 * d;
        if t.periodic[2] {
            return Err(invalid(
                "tank.periodic",
                "z",
                "only x and y may be periodic",
            ));
        }
        let skin = self.params.neighbour_skin_over_d * d;
        for k in (0..2).filter(|&k| t.periodic[k]) {
            let l = t.max_m[k] - t.min_m[k];
            let axis = ["x", "y"][k];
            // Four cells of the search radius: the pairs found directly and across the seam
            // are then distinct, and so are the cells the two searches visit.
            if l < 4.0 * (re + skin) {
                return Err(invalid(
                    "tank.periodic",
                    axis,
                    &format!(
                        "the period {l} m must be at least 4 (r_e + skin) = {} m",
                        4.0 * (re + skin)
                    ),
                ));
            }
            // The lattice must tile the period, or the seam is a gap or an overlap.
            if ((l / d).round() - l / d).abs() > 1e-6 {
                return Err(invalid(
                    "tank.periodic",
                    axis,
                    &format!("the period {l} m must be a whole number of particle diameters"),
                ));
            }
            // Walls near a periodic face would have no counterpart at the other side (the
            // images of the shifted neighbours use the walls of the unshifted ones).
            let near_face = |min: [f64; 3], max: [f64; 3]| {
                min[k] < t.min_m[k] + re + skin || max[k] > t.max_m[k] - re - skin
            };
            for (i, o) in self.obstacles.iter().enumerate() {
                if near_face(o.min_m, o.max_m) {
                    return Err(invalid(
                        &format!("obstacles[{i}]"),
                        (o.min_m, o.max_m),
                        &format!("must stay r_e + skin clear of the periodic {axis} faces"),
                    ));
                }
            }
            for (i, b) in self.resolved_bodies.iter().enumerate() {
                if near_face(b.min_m, b.max_m) {
                    return Err(invalid(
                        &format!("resolved_bodies[{i}]"),
                        (b.min_m, b.max_m),
                        &format!("must stay r_e + skin clear of the periodic {axis} faces"),
                    ));
                }
            }
            if !self.polygons.is_empty() {
                return Err(invalid(
                    "polygons",
                    self.polygons.len(),
                    "wall polygons are not supported with a periodic axis",
                ));
            }
        }
        let in_tank = |min: [f64; 3], max: [f64; 3]| {
            (0..3).all(|k| min[k] >= t.min_m[k] - eps && max[k] <= t.max_m[k] + eps)
        };
        for (i, o) in self.obstacles.iter().enumerate() {
            check_box(&format!("obstacles[{i}]"), o.min_m, o.max_m)?;
            if !in_tank(o.min_m, o.max_m) {
                return Err(invalid(
                    &format!("obstacles[{i}]"),
                    (o.min_m, o.max_m),
                    "must lie inside the tank",
                ));
            }
        }
        for (i, p) in self.polygons.iter().enumerate() {
            let name = format!("polygons[{i}]");
            if p.vertices_m.len() < 3 {
                return Err(invalid(
                    &name,
                    p.vertices_m.len(),
                    "needs at least 3 vertices",
                ));
            }
            for v in &p.vertices_m {
                finite3(&format!("{name}.vertices_m"), *v)?;
            }
            finite3(&format!("{name}.normal"), p.normal)?;
            let nn = p.normal.iter().map(|c| c * c).sum::<f64>().sqrt();
            if nn.is_nan() || nn <= 0.0 {
                return Err(invalid(
                    &format!("{name}.normal"),
                    p.normal,
                    "must be non-zero",
                ));
            }
        }
        if self.water.is_empty() {
            return Err(invalid("water", 0, "at least one water block is needed"));
        }
        for (i, w) in self.water.iter().enumerate() {
            let name = format!("water[{i}]");
            check_box(&name, w.min_m, w.max_m)?;
            finite3(
                &format!("{name}.initial_velocity_m_s"),
                w.initial_velocity_m_s,
            )?;
            if !in_tank(w.min_m, w.max_m) {
                return Err(invalid(
                    &name,
                    (w.min_m, w.max_m),
                    "must lie inside the tank",
                ));
            }
            for (k, w2) in self.water.iter().enumerate().skip(i + 1) {
                if boxes_overlap((&w.min_m, &w.max_m), (&w2.min_m, &w2.max_m), eps) {
                    return Err(invalid(
                        &format!("water[{k}]"),
                        (w2.min_m, w2.max_m),
                        &format!("overlaps water[{i}] (particles would coincide)"),
                    ));
                }
            }
        }
        if self.resolved_bodies.len() >= u16::MAX as usize {
            return Err(invalid(
                "resolved_bodies",
                self.resolved_bodies.len(),
                "too many bodies",
            ));
        }
        for (i, b) in self.resolved_bodies.iter().enumerate() {
            let name = format!("resolved_bodies[{i}]");
            check_box(&name, b.min_m, b.max_m)?;
            if b.name.is_empty() {
                return Err(invalid(&format!("{name}.name"), "", "must not be empty"));
            }
            if self.resolved_bodies[..i].iter().any(|o| o.name == b.name) {
                return Err(invalid(
                    &format!("{name}.name"),
                    &b.name,
                    "duplicate body name",
                ));
            }
            if !in_tank(b.min_m, b.max_m) {
                return Err(invalid(
                    &name,
                    (b.min_m, b.max_m),
                    "must lie inside the tank",
                ));
            }
            if (0..3).any(|k| ((b.max_m[k] - b.min_m[k]) / d).round() < 1.0) {
                return Err(invalid(
                    &name,
                    (b.min_m, b.max_m),
                    "thinner than one particle",
                ));
            }
        }
        self.validate_wave_makers()?;
        Ok(())
    }

    /// `wave_makers`: each on a closed side face, at most one per face, a table or a solitary
    /// wave; the piston starts at the face, never leaves the tank and stays r_e clear of what
    /// stands in the tank (its face is an infinite plane to the wall images).
    fn validate_wave_makers(&self) -> Result<(), FluidError> {
        let t = &self.tank;
        let d = self.particle_diameter_m;
        let re = self.params.influence_radius_over_d * d;
        let closed = t.closed_faces();
        for (i, w) in self.wave_makers.iter().enumerate() {
            let name = format!("wave_makers[{i}]");
            let k = w.face.index();
            let axis = k / 2;
            if !closed[k] {
                return Err(invalid(
                    &format!("{name}.face"),
                    w.face.name(),
                    "is not a wall of the tank (a periodic axis has none)",
                ));
            }
            if self.wave_makers[..i].iter().any(|o| o.face == w.face) {
                return Err(invalid(
                    &format!("{name}.face"),
                    w.face.name(),
                    "has a wave maker already",
                ));
            }
            match (
                &w.solitary,
                w.time_s.is_empty() && w.displacement_m.is_empty(),
            ) {
                (Some(_), false) => {
                    return Err(invalid(
                        &name,
                        "solitary and time_s/displacement_m",
                        "give either a table or a solitary wave, not both",
                    ));
                }
                (None, true) => {
                    return Err(invalid(
                        &name,
                        "neither",
                        "needs a table (time_s, displacement_m) or a solitary wave",
                    ));
                }
                (Some(s), true) => self.check_solitary(&name, s)?,
                (None, false) => check_table(&name, &w.time_s, &w.displacement_m)?,
            }
            let stroke = w.stroke_bound_m();
            let length = t.max_m[axis] - t.min_m[axis];
            let room = length - 2.0 * re;
            if stroke > room {
                // A solitary wave's stroke √(16 H h / 3) grows with both of its keys.
                let (key, what) = if w.solitary.is_some() {
                    (
                        format!("{name}.solitary"),
                        "the stroke √(16 H h / 3) of height_m and depth_m",
                    )
                } else {
                    (format!("{name}.displacement_m"), "the largest displacement")
                };
                return Err(invalid(
                    &key,
                    stroke,
                    &format!(
                        "{what} would bring the piston within r_e of the opposite face: at most \
                         {room} m"
                    ),
                ));
            }
            // What stands in the tank must stay r_e clear of the swept region.
            let swept = |min: [f64; 3], max: [f64; 3]| {
                if k % 2 == 0 {
                    min[axis] < t.min_m[axis] + stroke + re
                } else {
                    max[axis] > t.max_m[axis] - stroke - re
                }
            };
            let boxes = self
                .obstacles
                .iter()
                .map(|o| (o.min_m, o.max_m))
                .chain(self.resolved_bodies.iter().map(|b| (b.min_m, b.max_m)));
            if let Some((min, max)) = boxes.into_iter().find(|(a, b)| swept(*a, *b)) {
                return Err(invalid(
                    &name,
                    (min, max),
                    "an obstacle or resolved body stands within r_e of the piston's stroke",
                ));
            }
            if !self.polygons.is_empty() {
                return Err(invalid(
                    "polygons",
                    self.polygons.len(),
                    "wall polygons are not supported with a wave maker",
                ));
            }
        }
        Ok(())
    }

    /// A solitary wave's height, depth and start.
    fn check_solitary(&self, name: &str, s: &SolitaryWave) -> Result<(), FluidError> {
        let key = |k: &str| format!("{name}.solitary.{k}");
        if !(s.depth_m.is_finite() && s.depth_m > 0.0) {
            return Err(invalid(
                &key("depth_m"),
                s.depth_m,
                "must be finite and > 0",
            ));
        }
        // Beyond H/h ≈ 0.78 a solitary wave breaks (McCowan 1894); Goring's first-order wave
        // is a poor fit well before that (his experiments reach H/h = 0.6).
        if !(s.height_m.is_finite() && s.height_m > 0.0 && s.height_m <= 0.6 * s.depth_m) {
            return Err(invalid(
                &key("height_m"),
                s.height_m,
                "must be > 0 and at most 0.6 depth_m (Goring's first-order wave)",
            ));
        }
        if !(s.start_s.is_finite() && s.start_s >= 0.0) {
            return Err(invalid(
                &key("start_s"),
                s.start_s,
                "must be finite and >= 0",
            ));
        }
        let g = self.gravity_m_s2.iter().map(|c| c * c).sum::<f64>().sqrt();
        if g <= 0.0 {
            return Err(invalid(
                &key("height_m"),
                s.height_m,
                "a solitary wave needs gravity",
            ));
        }
        Ok(())
    }

    /// The boxes whose faces are walls (mirror images, safety net, thin-wall blocking): the
    /// obstacles, then the resolved bodies with `boundary = "walls"`, each with its body index.
    pub(crate) fn wall_boxes(&self) -> Vec<([f64; 3], [f64; 3], Option<u16>)> {
        let obstacles = self.obstacles.iter().map(|o| (o.min_m, o.max_m, None));
        let bodies = self
            .resolved_bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.boundary == BodyBoundary::Walls)
            .map(|(bi, b)| (b.min_m, b.max_m, Some(bi as u16)));
        obstacles.chain(bodies).collect()
    }

    /// Lattice particles: water blocks minus obstacles and bodies, then body particles.
    pub(crate) fn generate_particles(&self) -> Result<Vec<NewParticle>, FluidError> {
        let d = self.particle_diameter_m;
        let mut out = Vec::new();
        let t = &self.tank;
        for w in &self.water {
            lattice_fill(w.min_m, w.max_m, d, |x| {
                let in_obstacle = self
                    .obstacles
                    .iter()
                    .any(|o| inside_box(x, o.min_m, o.max_m));
                let in_body = self
                    .resolved_bodies
                    .iter()
                    .any(|b| inside_box(x, b.min_m, b.max_m));
                if !in_obstacle && !in_body && inside_box(x, t.min_m, t.max_m) {
                    out.push(NewParticle {
                        x,
                        v: w.initial_velocity_m_s,
                        body: None,
                    });
                }
            });
        }
        if out.is_empty() {
            return Err(invalid(
                "water",
                self.water.len(),
                "the water blocks contain no particle at this particle diameter",
            ));
        }
        for (bi, b) in self.resolved_bodies.iter().enumerate() {
            if b.boundary == BodyBoundary::Walls {
                // Its faces are walls (`Walls::new`); no particle inside.
                continue;
            }
            lattice_fill(b.min_m, b.max_m, d, |x| {
                out.push(NewParticle {
                    x,
                    v: [0.0; 3],
                    body: Some(bi as u16),
                })
            });
        }
        if out.len() >= u32::MAX as usize / 128 {
            return Err(invalid(
                "water",
                out.len(),
                "too many particles for u32 indexing",
            ));
        }
        Ok(out)
    }
}
