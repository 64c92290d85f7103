//! Semantic checks of a parsed case, before anything starts: sizes, time steps, geometry inside
//! the tank, references between sections. Each problem is one [`CaseError`] with its key.

use std::collections::HashSet;

use protocol::case::{Case, ProbeKind, SampledVelocity};

use crate::case_file::CaseError;

pub mod limits;
mod wave_makers;

/// Collects problems as (key, reason) pairs.
struct Problems {
    file: String,
    list: Vec<CaseError>,
}

impl Problems {
    fn add(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        self.list.push(CaseError {
            file: self.file.clone(),
            key: key.into(),
            reason: reason.into(),
        });
    }

    fn positive(&mut self, key: impl Into<String>, value: f64) {
        if !(value > 0.0 && value.is_finite()) {
            self.add(key, format!("must be a positive number, got {value}"));
        }
    }

    fn finite3(&mut self, key: impl Into<String>, v: [f64; 3]) -> bool {
        if v.iter().all(|x| x.is_finite()) {
            true
        } else {
            self.add(key, format!("must be finite, got {v:?}"));
            false
        }
    }

    /// A box `[min, max]` with positive extent inside `[lo, hi]` (tolerance `tol`).
    fn inside_box(&mut self, key: &str, min: [f64; 3], max: [f64; 3], tank: &Case, what: &str) {
        if !(self.finite3(format!("{key}.min_m"), min) && self.finite3(format!("{key}.max_m"), max))
        {
            return;
        }
        if (0..3).any(|k| max[k] <= min[k]) {
            self.add(
                format!("{key}.max_m"),
                format!(
                    "{what}: {key}.max_m {max:?} must exceed {key}.min_m {min:?} in every direction"
                ),
            );
            return;
        }
        if !box_inside(min, max, tank) {
            let corner = if point_inside(min, tank) {
                "max_m"
            } else {
                "min_m"
            };
            self.add(
                format!("{key}.{corner}"),
                format!("{what} [{min:?}, {max:?}] is outside {}", the_tank(tank)),
            );
        }
    }
}

const TOL: f64 = 1e-9;

/// Where the members a reference may name come from.
const MADE: &str = " (neither written nor made by a [[member_array]] or [[frame]])";

/// The tank with its keys, for messages about things outside it.
fn the_tank(case: &Case) -> String {
    format!(
        "the tank (tank.min_m = {:?}, tank.max_m = {:?})",
        case.tank.min_m, case.tank.max_m
    )
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn point_inside(p: [f64; 3], case: &Case) -> bool {
    (0..3).all(|k| p[k] >= case.tank.min_m[k] - TOL && p[k] <= case.tank.max_m[k] + TOL)
}

fn box_inside(min: [f64; 3], max: [f64; 3], case: &Case) -> bool {
    point_inside(min, case) && point_inside(max, case)
}

/// All semantic problems of the case (empty = valid).
pub fn validate(case: &Case, file: &str) -> Vec<CaseError> {
    let mut p = Problems {
        file: file.to_string(),
        list: Vec::new(),
    };
    run_and_physics(case, &mut p);
    tank_and_obstacles(case, &mut p);
    periodic(case, &mut p);
    wave_makers::wave_makers(case, &mut p);
    fluid(case, &mut p);
    structure(case, &mut p);
    coupling(case, &mut p);
    probes(case, &mut p);
    limits::check(case, &mut p);
    if !case.has_fluid() && !case.has_structure() {
        p.add(
            "",
            "the case has neither a [fluid] section nor any [[member]]: nothing to simulate",
        );
    }
    p.list
}

fn run_and_physics(case: &Case, p: &mut Problems) {
    let r = &case.run;
    p.positive("run.dt_s", r.dt_s);
    p.positive("run.end_time_s", r.end_time_s);
    if r.dt_s > 0.0 && r.end_time_s > 0.0 && r.end_time_s < r.dt_s {
        p.add(
            "run.end_time_s",
            format!(
                "{} s is shorter than one step (run.dt_s = {} s)",
                limits::num(r.end_time_s),
                limits::num(r.dt_s)
            ),
        );
    }
    p.positive("run.step_timeout_s", r.step_timeout_s);
    p.positive("run.handshake_timeout_s", r.handshake_timeout_s);
    if !(r.hang_factor > 1.0 && r.hang_factor.is_finite()) {
        p.add(
            "run.hang_factor",
            format!(
                "must be a number above 1 (a window may take this many times the slowest so \
                 far), got {}",
                r.hang_factor
            ),
        );
    }
    let beat = protocol::control::HEARTBEAT_INTERVAL.as_secs_f64();
    if !(r.hang_floor_s >= 2.0 * beat && r.hang_floor_s.is_finite()) {
        p.add(
            "run.hang_floor_s",
            format!(
                "must be at least {} s (two heartbeat intervals), got {}",
                2.0 * beat,
                r.hang_floor_s
            ),
        );
    }
    let _ = p.finite3("physics.gravity_m_s2", case.physics.gravity_m_s2);
    p.positive(
        "physics.water_density_kg_m3",
        case.physics.water_density_kg_m3,
    );
    let nu = case.physics.kinematic_viscosity_m2_s;
    if !(nu >= 0.0 && nu.is_finite()) {
        p.add(
            "physics.kinematic_viscosity_m2_s",
            format!("must be zero or positive, got {nu}"),
        );
    }
    if let Some(iv) = case.output.vtk_interval_s
        && !(iv >= 0.0 && iv.is_finite())
    {
        p.add(
            "output.vtk_interval_s",
            format!("must be zero (no VTU) or positive, got {iv}"),
        );
    }
    if let Some(t) = case.output.checkpoint_every_s
        && !(t == 0.0 || (t.is_finite() && t >= r.dt_s))
    {
        p.add(
            "output.checkpoint_every_s",
            format!(
                "must be zero (no checkpoints) or at least one window (run.dt_s = {} s), got {t}",
                r.dt_s
            ),
        );
    }
    for (i, pattern) in case.output.forces_members.iter().enumerate() {
        let key = format!("output.forces_members[{i}]");
        if pattern.is_empty() || pattern.contains([',', '"', '\n', '\r']) {
            p.add(key, format!("{pattern:?} cannot match a member name"));
        } else if !case.members.is_empty()
            && !case
                .members
                .iter()
                .any(|m| protocol::case::glob_match(pattern, &m.name))
        {
            p.add(
                key,
                format!(
                    "`{pattern}` matches no member, written or made by a [[member_array]] or \
                     [[frame]] (`*` stands for any characters, `?` for one)"
                ),
            );
        }
    }
    let keep = case.output.checkpoint_keep;
    if !(1..=1000).contains(&keep) {
        p.add(
            "output.checkpoint_keep",
            format!("must be from 1 to 1000 checkpoints, got {keep}"),
        );
    }
    if r.dt_s > 0.0 && r.end_time_s > 0.0 {
        let every = case.output.snapshot_every(r.end_time_s, r.dt_s);
        for (i, t) in case.output.images_at_s.iter().enumerate() {
            let step = t / r.dt_s;
            let on_snapshot = every > 0
                && (step - step.round()).abs() < 1e-6
                && protocol::control::snapshot_due(step.round() as u64, every, case.n_steps());
            if !(*t >= 0.0 && *t <= r.end_time_s + 0.5 * r.dt_s && on_snapshot) {
                p.add(
                    format!("output.images_at_s[{i}]"),
                    format!(
                        "{t} s is not a snapshot time (snapshots every {} s from 0 to {} s; see output.vtk_interval_s)",
                        every as f64 * r.dt_s,
                        r.end_time_s
                    ),
                );
            }
        }
    }
}

fn tank_and_obstacles(case: &Case, p: &mut Problems) {
    let (min, max) = (case.tank.min_m, case.tank.max_m);
    if p.finite3("tank.min_m", min)
        && p.finite3("tank.max_m", max)
        && (0..3).any(|k| max[k] <= min[k])
    {
        p.add(
            "tank.max_m",
            format!("must exceed tank.min_m {min:?} in every direction, got {max:?}"),
        );
    }
    let mut names = HashSet::new();
    for (i, o) in case.obstacles.iter().enumerate() {
        let key = format!("obstacle[{i}]");
        if !names.insert(o.name.as_str()) {
            p.add(
                format!("{key}.name"),
                format!("duplicate obstacle name `{}`", o.name),
            );
        }
        p.inside_box(
            &key,
            o.min_m,
            o.max_m,
            case,
            &format!("obstacle `{}`", o.name),
        );
    }
}

/// `tank.periodic`: axes "x" and "y" only, each once; nothing solid (obstacle, resolved body,
/// member) within r_e = 2.4 d of a periodic face (there is no wall there, and the fluid's wall
/// images of the shifted neighbours assume none near the seam; the fluid library also checks
/// its exact r_e + skin, the period against the search radius and that the period is a whole
/// number of particle diameters). Water blocks need not span the period.
fn periodic(case: &Case, p: &mut Problems) {
    let mut axes = [false; 3];
    for (i, a) in case.tank.periodic.iter().enumerate() {
        let key = format!("tank.periodic[{i}]");
        let k = match a.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => {
                p.add(
                    key,
                    "z cannot be periodic (gravity acts along it): use \"x\" or \"y\"",
                );
                continue;
            }
            other => {
                p.add(key, format!("unknown axis `{other}`: use \"x\" or \"y\""));
                continue;
            }
        };
        if axes[k] {
            p.add(key, format!("axis `{a}` is repeated"));
        }
        axes[k] = true;
    }
    if !axes.iter().any(|a| *a) {
        return;
    }
    let re = case
        .fluid
        .as_ref()
        .map_or(0.0, |f| 2.4 * f.particle_diameter_m.max(0.0));
    let (lo, hi) = (case.tank.min_m, case.tank.max_m);
    let clear = |min: f64, max: f64, k: usize| min >= lo[k] + re && max <= hi[k] - re;
    let axis_name = |k: usize| ["x", "y"][k];
    for k in (0..2).filter(|&k| axes[k]) {
        let why = |what: String| {
            format!(
                "{what} reaches within r_e = 2.4 d = {} m of a periodic {} face of the tank",
                limits::num(re),
                axis_name(k)
            )
        };
        for (i, o) in case.obstacles.iter().enumerate() {
            if !clear(o.min_m[k], o.max_m[k], k) {
                p.add(
                    format!("obstacle[{i}]"),
                    why(format!("obstacle `{}`", o.name)),
                );
            }
        }
        if let Some(f) = &case.fluid {
            for (i, b) in f.resolved_bodies.iter().enumerate() {
                if !clear(b.min_m[k], b.max_m[k], k) {
                    p.add(
                        format!("fluid.resolved_body[{i}]"),
                        why(format!("resolved body `{}`", b.name)),
                    );
                }
            }
        }
        for (i, m) in case.members.iter().enumerate() {
            let (a, b) = (m.start_m[k].min(m.end_m[k]), m.start_m[k].max(m.end_m[k]));
            if !clear(a, b, k) {
                p.add(format!("member[{i}]"), why(format!("member `{}`", m.name)));
            }
        }
    }
}

fn fluid(case: &Case, p: &mut Problems) {
    let Some(f) = &case.fluid else {
        return;
    };
    let d = f.particle_diameter_m;
    p.positive("fluid.particle_diameter_m", d);
    if f.solver.trim().is_empty() {
        p.add("fluid.solver", "must name a solver");
    }
    for (i, w) in f.water.iter().enumerate() {
        let key = format!("fluid.water[{i}]");
        p.inside_box(&key, w.min_m, w.max_m, case, "water block");
        if d > 0.0 && (0..3).any(|k| w.max_m[k] - w.min_m[k] < d) {
            p.add(
                format!("{key}.max_m"),
                format!(
                    "water block thinner than one particle diameter (fluid.particle_diameter_m = \
                     {} m) in some direction",
                    limits::num(d)
                ),
            );
        }
    }
    let mut names = HashSet::new();
    for (i, b) in f.resolved_bodies.iter().enumerate() {
        let key = format!("fluid.resolved_body[{i}]");
        if !names.insert(b.name.as_str()) {
            p.add(
                format!("{key}.name"),
                format!("duplicate body name `{}`", b.name),
            );
        }
        p.inside_box(
            &key,
            b.min_m,
            b.max_m,
            case,
            &format!("resolved body `{}`", b.name),
        );
        // The body is a lattice of round(extent / d) particles along each axis.
        if d > 0.0 && (0..3).any(|k| b.max_m[k] - b.min_m[k] < 0.5 * d) {
            p.add(
                format!("{key}.max_m"),
                format!(
                    "resolved body `{}` thinner than half a particle diameter \
                     (fluid.particle_diameter_m = {} m) in some direction: no particle fits",
                    b.name,
                    limits::num(d)
                ),
            );
        }
    }
}

fn structure(case: &Case, p: &mut Problems) {
    let mut names = HashSet::new();
    for (i, m) in case.materials.iter().enumerate() {
        let key = format!("material[{i}]");
        if !names.insert(m.name.as_str()) {
            p.add(
                format!("{key}.name"),
                format!("duplicate material name `{}`", m.name),
            );
        }
        p.positive(format!("{key}.youngs_modulus_pa"), m.youngs_modulus_pa);
        p.positive(format!("{key}.density_kg_m3"), m.density_kg_m3);
        if !(m.poisson_ratio >= 0.0 && m.poisson_ratio < 0.5) {
            p.add(
                format!("{key}.poisson_ratio"),
                format!("must lie in [0, 0.5), got {}", m.poisson_ratio),
            );
        }
        if let Some(y) = m.yield_stress_pa {
            p.positive(format!("{key}.yield_stress_pa"), y);
        }
        if let Some(fr) = &m.fracture {
            let terms = [
                ("curvature_x_per_m", fr.curvature_x_per_m),
                ("curvature_y_per_m", fr.curvature_y_per_m),
                ("axial_strain", fr.axial_strain),
                ("shear_strain_xz", fr.shear_strain_xz),
                ("shear_strain_yz", fr.shear_strain_yz),
            ];
            for (name, v) in terms {
                if let Some(v) = v {
                    p.positive(format!("{key}.fracture.{name}"), v);
                }
            }
            if terms.iter().all(|(_, v)| v.is_none()) {
                p.add(format!("{key}.fracture"), "names no critical value");
            }
        }
    }
    let mut names = HashSet::new();
    for (i, m) in case.members.iter().enumerate() {
        let key = format!("member[{i}]");
        if !names.insert(m.name.as_str()) {
            p.add(
                format!("{key}.name"),
                format!("duplicate member name `{}`", m.name),
            );
        }
        if m.name.is_empty() || m.name.contains([',', '"', '\n', '\r']) {
            p.add(
                format!("{key}.name"),
                format!(
                    "{:?} cannot name a member: a name is a cell of forces.csv (not empty, no \
                     comma, quote or line break)",
                    m.name
                ),
            );
        }
        let ok = p.finite3(format!("{key}.start_m"), m.start_m)
            & p.finite3(format!("{key}.end_m"), m.end_m);
        if ok {
            let len2: f64 = (0..3).map(|k| (m.end_m[k] - m.start_m[k]).powi(2)).sum();
            if len2.sqrt() <= 1e-9 {
                p.add(
                    format!("{key}.end_m"),
                    format!("member `{}` has zero length", m.name),
                );
            }
            for (end, point) in [("start_m", m.start_m), ("end_m", m.end_m)] {
                if !point_inside(point, case) {
                    p.add(
                        format!("{key}.{end}"),
                        format!(
                            "member `{}` point {point:?} is outside {}",
                            m.name,
                            the_tank(case)
                        ),
                    );
                }
            }
        }
        p.positive(format!("{key}.section.width_m"), m.section.width_m);
        p.positive(format!("{key}.section.depth_m"), m.section.depth_m);
        if let Some(w) = m.drag_width_m {
            p.positive(format!("{key}.drag_width_m"), w);
        }
        if m.asi_members == Some(0) {
            p.add(format!("{key}.asi_members"), "must be at least 1");
        }
        if case.material(&m.material).is_none() {
            p.add(
                format!("{key}.material"),
                format!("no [[material]] named `{}`", m.material),
            );
        }
        if p.finite3(format!("{key}.orientation"), m.orientation) {
            let (o, a) = (m.orientation, sub(m.end_m, m.start_m));
            let cross = [
                o[1] * a[2] - o[2] * a[1],
                o[2] * a[0] - o[0] * a[2],
                o[0] * a[1] - o[1] * a[0],
            ];
            if o.iter().all(|v| *v == 0.0) {
                p.add(format!("{key}.orientation"), "must be a non-zero vector");
            } else if norm(cross) <= 1e-9 * norm(o) * norm(a) && norm(a) > 0.0 {
                p.add(
                    format!("{key}.orientation"),
                    format!(
                        "{o:?} is parallel to the member axis; it must point across the member"
                    ),
                );
            }
        }
    }
    if let Some(s) = &case.structure {
        if case.members.is_empty() {
            p.add(
                "structure",
                "a [structure] section needs at least one [[member]]",
            );
        }
        for (i, l) in s.loads.iter().enumerate() {
            let key = format!("structure.load[{i}]");
            if case.member_index(&l.member).is_none() {
                p.add(
                    format!("{key}.member"),
                    format!("no [[member]] named `{}`{MADE}", l.member),
                );
            }
            if !(0.0..=1.0).contains(&l.eta) {
                p.add(
                    format!("{key}.eta"),
                    format!("must lie in [0, 1], got {}", l.eta),
                );
            }
            let _ = p.finite3(format!("{key}.force_n"), l.force_n);
            if l.time_s.len() != l.factor.len() {
                p.add(
                    format!("{key}.factor"),
                    format!(
                        "has {} entries but {key}.time_s has {}; they pair up",
                        l.factor.len(),
                        l.time_s.len()
                    ),
                );
            } else if l.time_s.windows(2).any(|w| w[1] <= w[0]) {
                p.add(format!("{key}.time_s"), "must be strictly increasing");
            }
        }
    }
}

fn coupling(case: &Case, p: &mut Problems) {
    let c = &case.coupling;
    if !(0.0 < c.lambda_surface && c.lambda_surface < c.lambda_inner && c.lambda_inner <= 1.5) {
        p.add(
            "coupling.lambda_inner",
            format!(
                "need 0 < lambda_surface < lambda_inner, got {} and {}",
                c.lambda_surface, c.lambda_inner
            ),
        );
    }
    if p.finite3("coupling.upstream_direction", c.upstream_direction)
        && c.upstream_direction.iter().all(|v| *v == 0.0)
    {
        p.add("coupling.upstream_direction", "must be a non-zero vector");
    }
    if !(c.upstream_distance_widths >= 0.0 && c.upstream_distance_widths.is_finite()) {
        p.add(
            "coupling.upstream_distance_widths",
            format!(
                "must be zero or positive, got {}",
                c.upstream_distance_widths
            ),
        );
    }
    if let Some(l) = c.sub_member_length_m {
        p.positive("coupling.sub_member_length_m", l);
    }
    let coupled = case.members.iter().filter(|m| m.coupled).count();
    if c.sampled_velocity == SampledVelocity::Induced && coupled > 1 {
        p.add(
            "coupling.sampled_velocity",
            format!(
                "\"induced\" takes one coupled member for now, the case has {coupled}: the \
                 fluid keeps one reaction-induced field for all reactions, which would also \
                 remove the other members' wakes (docs/coupling.md); use \"undisturbed\" or \
                 \"paper\""
            ),
        );
    }
    if let Some(t) = &c.drag_coefficient {
        let key = "coupling.drag_coefficient";
        if t.attack_angle_deg.is_empty() || t.attack_angle_deg.len() != t.cd.len() {
            p.add(
                format!("{key}.cd"),
                format!(
                    "needs as many values as attack_angle_deg ({}), got {}",
                    t.attack_angle_deg.len(),
                    t.cd.len()
                ),
            );
        }
        if t.attack_angle_deg.windows(2).any(|w| w[1] <= w[0])
            || t.attack_angle_deg.iter().any(|a| !(0.0..=45.0).contains(a))
        {
            p.add(
                format!("{key}.attack_angle_deg"),
                "must increase strictly within [0, 45] degrees (the square's symmetry gives the rest)",
            );
        }
        if t.cd.iter().any(|c| !(*c > 0.0 && c.is_finite())) {
            p.add(format!("{key}.cd"), "values must be positive");
        }
    }
}

fn probes(case: &Case, p: &mut Problems) {
    let mut names = HashSet::new();
    for (i, probe) in case.probes.iter().enumerate() {
        let key = format!("probe[{i}]");
        if probe.name.is_empty() || probe.name.contains(',') || probe.name == "time_s" {
            p.add(
                format!("{key}.name"),
                format!("`{}` cannot be a column name", probe.name),
            );
        }
        if !names.insert(probe.name.as_str()) {
            p.add(
                format!("{key}.name"),
                format!("duplicate probe name `{}`", probe.name),
            );
        }
        let role = probe.kind.role();
        let present = match role {
            protocol::Role::Fluid => case.has_fluid(),
            protocol::Role::Structure => case.has_structure(),
        };
        if !present {
            p.add(
                format!("{key}.kind"),
                format!(
                    "probe `{}` needs a {role} participant, and the case has none",
                    probe.name
                ),
            );
        }
        match &probe.kind {
            ProbeKind::Displacement { member, eta, .. } => {
                if case.member_index(member).is_none() {
                    p.add(
                        format!("{key}.member"),
                        format!("no [[member]] named `{member}`{MADE}"),
                    );
                }
                if !(0.0..=1.0).contains(eta) {
                    p.add(
                        format!("{key}.eta"),
                        format!("must lie in [0, 1], got {eta}"),
                    );
                }
            }
            ProbeKind::Centroid { member, .. } => {
                if case.member_index(member).is_none() {
                    p.add(
                        format!("{key}.member"),
                        format!("no [[member]] named `{member}`{MADE}"),
                    );
                }
            }
            ProbeKind::Pressure { position_m } | ProbeKind::Velocity { position_m, .. } => {
                if !point_inside(*position_m, case) {
                    p.add(
                        format!("{key}.position_m"),
                        format!("{position_m:?} is outside {}", the_tank(case)),
                    );
                }
            }
            ProbeKind::FacePressure { body, position_m } => {
                face_pressure_problems(p, &key, case, body, *position_m)
            }
            ProbeKind::ColumnHeight { x_max_m } => p.positive(format!("{key}.x_max_m"), *x_max_m),
            ProbeKind::WaterLevel { position_m: [x, y] } => {
                let (min, max) = (case.tank.min_m, case.tank.max_m);
                let inside = |v: f64, k: usize| v.is_finite() && v >= min[k] && v <= max[k];
                if !(inside(*x, 0) && inside(*y, 1)) {
                    p.add(
                        format!("{key}.position_m"),
                        format!("[{x}, {y}] is outside the tank's floor {min:?}–{max:?}"),
                    );
                }
            }
            ProbeKind::SurgeFront => {}
        }
    }
}

/// A `face_pressure` probe names a resolved body and sits on one of its faces: within d/2 of the
/// box's surface, outside it or inside (a sensor is a point on the face at the particles'
/// resolution).
fn face_pressure_problems(p: &mut Problems, key: &str, case: &Case, body: &str, x: [f64; 3]) {
    let Some(fluid) = &case.fluid else { return };
    let Some(b) = fluid.resolved_bodies.iter().find(|b| b.name == body) else {
        let names: Vec<&str> = fluid
            .resolved_bodies
            .iter()
            .map(|b| b.name.as_str())
            .collect();
        p.add(
            format!("{key}.body"),
            format!("no [[fluid.resolved_body]] named `{body}` (the case has {names:?})"),
        );
        return;
    };
    let half = 0.5 * fluid.particle_diameter_m;
    // Distance outside the box (0 inside) and depth inside it (0 outside).
    let outside = (0..3)
        .map(|k| (b.min_m[k] - x[k]).max(x[k] - b.max_m[k]).max(0.0))
        .map(|e| e * e)
        .sum::<f64>()
        .sqrt();
    let depth = (0..3)
        .map(|k| (x[k] - b.min_m[k]).min(b.max_m[k] - x[k]))
        .fold(f64::INFINITY, f64::min)
        .max(0.0);
    if outside > half || depth > half {
        p.add(
            format!("{key}.position_m"),
            format!(
                "{x:?} is {:.4} m from the faces of body `{body}`; a face_pressure probe sits \
                 on a face, within d/2 = {half} m of it",
                outside.max(depth)
            ),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A valid case: a fixed wooden prism downstream of a water block.
    fn ok() -> String {
        use protocol::case_fixture::{WOOD, fluid, run_and_tank, wood_member};
        run_and_tank("[1, 0.5, 1]")
            + &fluid(Some("[0.5, 0.5, 0.2]"))
            + WOOD
            + &wood_member(
                "prism",
                "[0.7, 0.25, 0.0]",
                "[0.7, 0.25, 0.3]",
                (0.05, 0.05),
            )
            + "support_start = \"fixed\"\n"
    }

    fn problems(edit: impl Fn(&str) -> String) -> Vec<CaseError> {
        validate(&Case::parse(&edit(&ok())).unwrap(), "case.toml")
    }

    /// `coupling.sampled_velocity = "induced"` takes one coupled member: the fluid's one field
    /// would also remove a second member's wake.
    #[test]
    fn induced_sampling_takes_one_coupled_member() {
        use protocol::case_fixture::wood_member;
        let induced = |s: &str| format!("{s}\n[coupling]\nsampled_velocity = \"induced\"\n");
        assert!(problems(|s| induced(s)).is_empty());
        let two = problems(|s| {
            induced(&format!(
                "{s}{}support_start = \"fixed\"\n",
                wood_member("b", "[0.8, 0.25, 0.0]", "[0.8, 0.25, 0.3]", (0.05, 0.05))
            ))
        });
        assert_eq!(two.len(), 1, "{two:?}");
        assert_eq!(two[0].key, "coupling.sampled_velocity");
        assert!(two[0].reason.contains("has 2"), "{}", two[0].reason);
    }

    /// A member in the region a piston sweeps (plus r_e) is refused; the `water_level` gauge
    /// must stand over the tank's floor.
    #[test]
    fn wave_makers_keep_clear_of_members_and_gauges_stand_in_the_tank() {
        let piston = |stroke: f64| {
            move |s: &str| {
                format!(
                    "{s}[[fluid.wave_maker]]
face = \"x_min\"
time_s = [0.0, 1.0]
\
                     displacement_m = [0.0, {stroke}]
"
                )
            }
        };
        // The member at x = 0.7: a 0.6 m stroke leaves 0.1 m > r_e = 0.024 m; 0.68 m does not.
        assert!(problems(piston(0.6)).is_empty());
        let near = problems(piston(0.68));
        assert_eq!(near.len(), 1, "{near:?}");
        assert_eq!(near[0].key, "member[0]");
        assert!(near[0].reason.contains("fluid.wave_maker[0]"), "{near:?}");
        let gauge = |at: &str| {
            problems(|s| {
                format!(
                    "{s}[[probe]]
name = \"g\"
kind = \"water_level\"
position_m = {at}
"
                )
            })
        };
        assert!(gauge("[0.5, 0.25]").is_empty());
        let out = gauge("[1.5, 0.25]");
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].key, "probe[0].position_m");
    }

    /// `tank.periodic`: the axes and what may stand near a periodic face.
    #[test]
    fn periodic_axes_and_what_crosses_their_faces() {
        let with = |axes: &str| {
            problems(|s| s.replace("[tank]", &format!("[tank]\nperiodic = {axes}")))
                .into_iter()
                .map(|e| e.key)
                .collect::<Vec<_>>()
        };
        assert_eq!(with("[\"x\"]"), Vec::<String>::new());
        assert_eq!(with("[\"z\"]"), vec!["tank.periodic[0]"]);
        assert_eq!(with("[\"x\", \"w\"]"), vec!["tank.periodic[1]"]);
        assert_eq!(with("[\"x\", \"x\"]"), vec!["tank.periodic[1]"]);
        // The member at y = 0.25 of a 0.5 m wide tank is 0.25 m from the y faces, more than
        // r_e = 0.024 m: fine; moved to y = 0.01 it is refused.
        assert_eq!(with("[\"x\", \"y\"]"), Vec::<String>::new());
        let near = problems(|s| {
            s.replace("[tank]", "[tank]\nperiodic = [\"y\"]")
                .replace("[0.7, 0.25, 0.0]", "[0.7, 0.01, 0.0]")
                .replace("[0.7, 0.25, 0.3]", "[0.7, 0.01, 0.3]")
        });
        assert_eq!(
            near.iter().map(|e| e.key.as_str()).collect::<Vec<_>>(),
            vec!["member[0]"],
            "{near:?}"
        );
    }

    #[test]
    fn the_reference_case_is_valid() {
        assert_eq!(problems(|s| s.to_string()), vec![]);
    }

    #[test]
    fn each_kind_of_mistake_names_its_key() {
        let cases: Vec<(&str, &str, &str)> = vec![
            ("dt_s = 1e-3", "dt_s = -1e-3", "run.dt_s"),
            ("dt_s = 1e-3", "dt_s = 0.0", "run.dt_s"),
            ("end_time_s = 0.1", "end_time_s = 1e-4", "run.end_time_s"),
            (
                "particle_diameter_m = 0.01",
                "particle_diameter_m = 0.0",
                "fluid.particle_diameter_m",
            ),
            (
                "max_m = [0.5, 0.5, 0.2]",
                "max_m = [1.5, 0.5, 0.2]",
                "fluid.water[0].max_m",
            ),
            (
                "end_m = [0.7, 0.25, 0.3]",
                "end_m = [0.7, 0.25, 1.3]",
                "member[0].end_m",
            ),
            (
                "material = \"wood\"",
                "material = \"steel\"",
                "member[0].material",
            ),
            (
                "poisson_ratio = 0.3",
                "poisson_ratio = 0.7",
                "material[0].poisson_ratio",
            ),
            (
                "width_m = 0.05",
                "width_m = -0.05",
                "member[0].section.width_m",
            ),
            ("max_m = [1, 0.5, 1]", "max_m = [1, -0.5, 1]", "tank.max_m"),
            // Sizes and counts far outside the tank or any run.
            (
                "width_m = 0.05",
                "width_m = 1e30",
                "member[0].section.width_m",
            ),
            (
                "particle_diameter_m = 0.01",
                "particle_diameter_m = 1e-7",
                "fluid.particle_diameter_m",
            ),
            ("dt_s = 1e-3", "dt_s = 1e-300", "run.end_time_s"),
            (
                "dt_s = 1e-3",
                "dt_s = 1e-3\nstep_timeout_s = 1e30",
                "run.step_timeout_s",
            ),
            (
                "material = \"wood\"",
                "material = \"wood\"\nasi_members = 4000000000",
                "member[0].asi_members",
            ),
            (
                "material = \"wood\"",
                "material = \"wood\"\norientation = [0, 0, -2]",
                "member[0].orientation",
            ),
            (
                "[tank]",
                "[coupling]\nsub_member_length_m = 1e-9\n[tank]",
                "coupling.sub_member_length_m",
            ),
            (
                "[tank]",
                "[coupling]\nupstream_distance_widths = 1e6\n[tank]",
                "coupling.upstream_distance_widths",
            ),
        ];
        for (from, to, key) in cases {
            let found = problems(|s| s.replacen(from, to, 1));
            assert!(
                found.iter().any(|e| e.key == key),
                "{to}: expected key {key}, got {found:?}"
            );
        }
    }

    #[test]
    fn probes_need_their_participant_and_references() {
        let found = problems(|s| {
            format!(
                "{s}\n[[probe]]\nname = \"tip\"\nkind = \"displacement\"\nmember = \"beam\"\neta = 1.0\ncomponent = \"x\"\n"
            )
        });
        assert!(
            found.iter().any(|e| e.key == "probe[0].member"),
            "{found:?}"
        );
    }

    #[test]
    fn face_pressure_probes_sit_on_a_named_body_face() {
        let with = |probe: &str| {
            problems(|s| {
                format!(
                    "{s}\n[[fluid.resolved_body]]\nname = \"box\"\nmin_m = [0.6, 0.0, 0.0]\n\
                     max_m = [0.8, 0.1, 0.1]\n[[probe]]\nname = \"p\"\nkind = \"face_pressure\"\n{probe}"
                )
            })
        };
        // On the face x = 0.6, and 3 mm off it (within d/2 = 5 mm): valid.
        for at in [
            "[0.6, 0.05, 0.05]",
            "[0.597, 0.05, 0.05]",
            "[0.604, 0.05, 0.05]",
        ] {
            let found = with(&format!("body = \"box\"\nposition_m = {at}"));
            assert_eq!(found, vec![], "{at}");
        }
        // 2 cm in front of the face, and the body's centre: not on a face.
        for at in ["[0.58, 0.05, 0.05]", "[0.7, 0.05, 0.05]"] {
            let found = with(&format!("body = \"box\"\nposition_m = {at}"));
            assert!(
                found
                    .iter()
                    .any(|e| e.key == "probe[0].position_m" && e.reason.contains("within d/2")),
                "{at}: {found:?}"
            );
        }
        let found = with("body = \"crate\"\nposition_m = [0.6, 0.05, 0.05]");
        assert!(
            found
                .iter()
                .any(|e| e.key == "probe[0].body" && e.reason.contains("`crate`")),
            "{found:?}"
        );
    }
}
