//! `[[fluid.wave_maker]]` against the members: a piston must not sweep through a member. The
//! fluid checks the rest (`fluid-proc --check`: faces, tables, the CFL limit of the piston's
//! speed, obstacles and resolved bodies in the stroke).

use protocol::case::Case;

use super::{Problems, limits};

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
        let s = w.stroke_bound_m();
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
