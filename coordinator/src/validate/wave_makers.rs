//! `[[fluid.wave_maker]]` against the members: a piston must not sweep through a member. The
//! fluid checks the rest (`fluid-proc --check`: faces, tables, the CFL limit of the piston's
//! speed, obstacles and resolved bodies in the stroke).

use protocol::case::{Case, WaveMaker};

use super::{Problems, limits};

/// The largest displacement of a wave maker, m: the table's largest value, or for a solitary
/// wave the paddle's long-time stroke 2H/(k h), k = √(3H/(4h³)) (Goring 1978), which bounds
/// the stroke the paddle makes.
fn stroke(w: &WaveMaker) -> f64 {
    match &w.solitary {
        Some(s) if s.height_m > 0.0 && s.depth_m > 0.0 => {
            let k = (3.0 * s.height_m / (4.0 * s.depth_m.powi(3))).sqrt();
            2.0 * s.height_m / (k * s.depth_m)
        }
        Some(_) => 0.0,
        None => w.displacement_m.iter().fold(0.0, |a: f64, &b| a.max(b)),
    }
}

/// Every member's axis must stay r_e = 2.4 d clear of the region a piston sweeps (its face
/// from rest to the largest displacement): the piston is a wall the structure does not know.
pub(super) fn wave_makers(case: &Case, p: &mut Problems) {
    let Some(f) = &case.fluid else {
        return;
    };
    let re = 2.4 * f.particle_diameter_m.max(0.0);
    let (lo, hi) = (case.tank.min_m, case.tank.max_m);
    for (wi, w) in f.wave_makers.iter().enumerate() {
        let k = w.face.index();
        let axis = k / 2;
        let s = stroke(w);
        let swept = |v: f64| {
            if k % 2 == 0 {
                v < lo[axis] + s + re
            } else {
                v > hi[axis] - s - re
            }
        };
        for (i, m) in case.members.iter().enumerate() {
            if swept(m.start_m[axis]) || swept(m.end_m[axis]) {
                p.add(
                    format!("member[{i}]"),
                    format!(
                        "member `{}` stands within r_e = 2.4 d of the region that \
                         fluid.wave_maker[{wi}] sweeps ({} m in from the {} face)",
                        m.name,
                        limits::num(s),
                        w.face.name()
                    ),
                );
            }
        }
    }
}
