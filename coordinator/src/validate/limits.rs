//! Cheap upper bounds on what a case asks for: counts estimated from the sizes (particles from
//! volumes over d³, windows from end time over dt, sub-members and reaction points from lengths
//! over the sub-member length), sizes against the tank, and deadlines a clock can hold. Each is
//! refused here, before anything allocates or loops in proportion to it, so that a check (and a
//! run's start) stays fast on any input. The limits are far above any case a single machine
//! runs; they are the point beyond which a value can only be a typing error.

use protocol::case::Case;

use super::Problems;

/// Fluid particles (water blocks and resolved bodies over d³) of one case.
pub const MAX_PARTICLES: f64 = 1e9;
/// Particle diameters along one tank axis (the fluid's cell list covers the tank).
pub const MAX_DIAMETERS_PER_AXIS: f64 = 1e6;
/// Particle-diameter cubes in the tank's bounding box (the fluid's cell list covers the tank).
pub const MAX_TANK_CELLS: f64 = 1e10;
/// Coupling windows of one run.
pub const MAX_STEPS: f64 = 1e9;
/// Sub-members of all coupled members (member length over the sub-member length).
pub const MAX_SUB_MEMBERS: f64 = 1e7;
/// Reaction points on the fluid per window (sub-members times the section's tiles).
pub const MAX_REACTION_POINTS: f64 = 1e8;
/// ASI-Gauss members (two elements each) one member may be divided into.
pub const MAX_ASI_MEMBERS: u32 = 10_000;
/// Deadlines, s (about 11 days; a clock deadline must be representable).
pub const MAX_TIMEOUT_S: f64 = 1e6;

/// A number as a person reads it: plain in [1e-4, 1e6), in exponent form outside.
pub(crate) fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn volume(min: [f64; 3], max: [f64; 3]) -> f64 {
    (0..3).map(|k| (max[k] - min[k]).max(0.0)).product()
}

fn length(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (b[k] - a[k]).powi(2)).sum::<f64>().sqrt()
}

/// Whether every value of `v` is finite (the other checks name those that are not).
fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The tank's largest extent and its diagonal, m (`None` for a tank that is not a finite box).
fn tank_size(case: &Case) -> Option<(f64, f64)> {
    let (min, max) = (case.tank.min_m, case.tank.max_m);
    if !(finite(&min) && finite(&max)) || (0..3).any(|k| max[k] <= min[k]) {
        return None;
    }
    let largest = (0..3).map(|k| max[k] - min[k]).fold(0.0, f64::max);
    Some((largest, length(min, max)))
}

/// All bounds of the case.
pub(super) fn check(case: &Case, p: &mut Problems) {
    run(case, p);
    fluid(case, p);
    members(case, p);
    coupling(case, p);
}

fn run(case: &Case, p: &mut Problems) {
    let r = &case.run;
    for (key, v) in [
        ("run.step_timeout_s", r.step_timeout_s),
        ("run.handshake_timeout_s", r.handshake_timeout_s),
    ] {
        if v.is_finite() && v > MAX_TIMEOUT_S {
            p.add(
                key,
                format!(
                    "{} s is longer than the longest deadline, {MAX_TIMEOUT_S:e} s",
                    num(v)
                ),
            );
        }
    }
    if r.dt_s > 0.0 && r.end_time_s > 0.0 && r.dt_s.is_finite() && r.end_time_s.is_finite() {
        let steps = r.end_time_s / r.dt_s;
        if steps > MAX_STEPS {
            p.add(
                "run.end_time_s",
                format!(
                    "{} s at run.dt_s = {} s is {steps:.3e} windows; at most {MAX_STEPS:e}",
                    num(r.end_time_s),
                    num(r.dt_s)
                ),
            );
        }
    }
}

fn fluid(case: &Case, p: &mut Problems) {
    let Some(f) = &case.fluid else { return };
    let d = f.particle_diameter_m;
    if !(d > 0.0 && d.is_finite()) {
        return;
    }
    let (min, max) = (case.tank.min_m, case.tank.max_m);
    if let Some((largest, _)) = tank_size(case)
        && d > largest
    {
        p.add(
            "fluid.particle_diameter_m",
            format!(
                "{} m is larger than the tank (tank.min_m = {min:?}, tank.max_m = {max:?})",
                num(d)
            ),
        );
        return;
    }
    if tank_size(case).is_some() {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let n = (max[k] - min[k]) / d;
            if n > MAX_DIAMETERS_PER_AXIS {
                p.add(
                    "fluid.particle_diameter_m",
                    format!(
                        "the tank (tank.min_m = {min:?}, tank.max_m = {max:?}) spans {n:.3e} \
                         particle diameters ({} m) along {axis}; at most \
                         {MAX_DIAMETERS_PER_AXIS:e}",
                        num(d)
                    ),
                );
                return;
            }
        }
    }
    if tank_size(case).is_some() {
        let cells: f64 = (0..3).map(|k| ((max[k] - min[k]) / d).max(1.0)).product();
        if cells > MAX_TANK_CELLS {
            p.add(
                "fluid.particle_diameter_m",
                format!(
                    "the tank (tank.min_m = {min:?}, tank.max_m = {max:?}) holds {cells:.3e} \
                     cubes of the particle diameter ({} m); at most {MAX_TANK_CELLS:e}",
                    num(d)
                ),
            );
            return;
        }
    }
    let boxes = f
        .water
        .iter()
        .map(|w| (w.min_m, w.max_m))
        .chain(f.resolved_bodies.iter().map(|b| (b.min_m, b.max_m)))
        .filter(|(a, b)| finite(a) && finite(b));
    let particles: f64 = boxes.map(|(a, b)| volume(a, b) / (d * d * d)).sum();
    if particles > MAX_PARTICLES {
        p.add(
            "fluid.particle_diameter_m",
            format!(
                "the water blocks and resolved bodies hold about {particles:.3e} particles of \
                 {} m; at most {MAX_PARTICLES:e}",
                num(d)
            ),
        );
    }
}

fn members(case: &Case, p: &mut Problems) {
    let size = tank_size(case);
    for (i, m) in case.members.iter().enumerate() {
        let key = format!("member[{i}]");
        if let Some((largest, _)) = size {
            let widths = [
                ("section.width_m", Some(m.section.width_m)),
                ("section.depth_m", Some(m.section.depth_m)),
                ("drag_width_m", m.drag_width_m),
            ];
            for (name, w) in widths {
                if let Some(w) = w
                    && w.is_finite()
                    && w > largest
                {
                    p.add(
                        format!("{key}.{name}"),
                        format!(
                            "{} m is wider than the tank (largest extent {largest} m): the \
                             member does not fit in it",
                            num(w)
                        ),
                    );
                }
            }
        }
        if let Some(n) = m.asi_members
            && n > MAX_ASI_MEMBERS
        {
            p.add(
                format!("{key}.asi_members"),
                format!("{n} is more than {MAX_ASI_MEMBERS} ASI-Gauss members per member"),
            );
        }
    }
}

fn coupling(case: &Case, p: &mut Problems) {
    let Some(f) = &case.fluid else { return };
    let c = &case.coupling;
    let d = f.particle_diameter_m;
    let sub = c.sub_member_length_m.unwrap_or(d);
    let (sub_key, sub_what) = match c.sub_member_length_m {
        Some(_) => ("coupling.sub_member_length_m", "the sub-member length"),
        None => ("fluid.particle_diameter_m", "d (the sub-member length)"),
    };
    if !(sub > 0.0 && sub.is_finite() && d > 0.0 && d.is_finite()) {
        return;
    }
    let mut sub_members = 0.0;
    let mut points = 0.0;
    let mut widest: f64 = 0.0;
    for m in case.members.iter().filter(|m| m.coupled) {
        if !(finite(&m.start_m) && finite(&m.end_m)) {
            continue;
        }
        let widths = m
            .drag_width_m
            .map(|w| [w, w])
            .unwrap_or([m.section.width_m, m.section.depth_m]);
        if !finite(&widths) || widths.iter().any(|w| *w <= 0.0) {
            continue;
        }
        widest = widest.max(widths[0].max(widths[1]));
        let n = (length(m.start_m, m.end_m) / sub).ceil().max(1.0);
        sub_members += n;
        let tiles = match c.reaction_spread {
            protocol::case::ReactionSpread::Centroid => 1.0,
            protocol::case::ReactionSpread::Section => {
                (widths[0] / d).ceil().max(1.0) * (widths[1] / d).ceil().max(1.0)
            }
        };
        points += n * tiles;
    }
    if sub_members > MAX_SUB_MEMBERS {
        p.add(
            sub_key,
            format!(
                "the coupled members split into {sub_members:.3e} sub-members at {sub_what} \
                 {} m; at most {MAX_SUB_MEMBERS:e}",
                num(sub)
            ),
        );
    } else if points > MAX_REACTION_POINTS {
        p.add(
            "coupling.reaction_spread",
            format!(
                "`section` spreads the reactions over {points:.3e} points per window at d = {} \
                 m; at most {MAX_REACTION_POINTS:e} (use `centroid`)",
                num(d)
            ),
        );
    }
    let distance = c.upstream_distance_widths * widest;
    if let Some((_, diagonal)) = tank_size(case)
        && distance.is_finite()
        && distance > diagonal
    {
        p.add(
            "coupling.upstream_distance_widths",
            format!(
                "{} widths of the widest coupled member ({widest} m) put the upstream point \
                 {} m away, beyond the tank's diagonal ({diagonal} m)",
                num(c.upstream_distance_widths),
                num(distance)
            ),
        );
    }
}
