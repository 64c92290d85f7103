//! The reaction-induced field (`crate::self_induced`) against a flow whose answer is known: in
//! water at rest the flow without the reactions is rest itself, so everything that moves is the
//! reactions' doing and the induced field must equal the velocity, particle by particle, as long
//! as the response stays linear.

use super::fixture::water_in_tank;
use super::*;
use crate::sampling::PointSample;

const DT: f64 = 1e-3;

/// Water 0.4 × 0.2 × 0.15 m at rest, d = 10 mm (12 000 particles); a point force of `f_n`
/// newtons in +x at mid-depth, 0.15 m from the end wall, before each of `steps` steps. Returns
/// the fluid and, over the water particles, (max |v − δv|, max |v|), m/s.
fn pushed(f_n: f64, steps: usize, induced: bool) -> (Fluid, f64, f64) {
    let setup = water_in_tank(0.01, DT, [0.4, 0.2, 0.25], [0.4, 0.2, 0.15]);
    let mut f = Fluid::new(setup).unwrap();
    if induced {
        f.enable_induced_field();
    }
    let c = [[0.15, 0.1, 0.075]];
    for _ in 0..steps {
        f.set_point_reactions(&c, &c, &[[f_n, 0.0, 0.0]]).unwrap();
        f.step(DT).unwrap();
    }
    let (mut diff, mut vmax) = (0.0f64, 0.0f64);
    if induced {
        let dv = &f.parts.induced.as_ref().unwrap().v;
        for (i, v) in f.parts.v.iter().enumerate() {
            let d = [v[0] - dv[i][0], v[1] - dv[i][1], v[2] - dv[i][2]];
            diff = diff.max(norm2(d).sqrt());
            vmax = vmax.max(norm2(*v).sqrt());
        }
    }
    (f, diff, vmax)
}

/// Still water pushed by a 0.01 N point force for 0.2 s (the water reaches 0.08 m/s): the
/// induced field is the velocity to within 15 % of the largest speed, particle by particle, and
/// at the sampling point 10 mm upstream of the force the induced x-velocity is the sampled one
/// to within 8 %. Measured (2026-12-25): 9.6 % and 5.7 % (at 0.005 N 7.1 % and 4.0 %, at 0.02 N
/// 8.0 % and 1.6 %: the share does not vanish with the force, so it is not the response's
/// nonlinearity but the linear effects of the particles' displacement on the discrete operators
/// next to the walls and the surface, which the field leaves out; docs/coupling.md). A wrong
/// sign, a missing projection or a field not carried with the particles misses by 100 % or more.
#[test]
fn in_still_water_the_induced_field_is_the_velocity() {
    let (f, diff, vmax) = pushed(0.01, 200, true);
    println!("max |v - dv| = {diff:.3e}, max |v| = {vmax:.3e} m/s");
    assert!(vmax > 0.01, "the force moved the water at {vmax} m/s only");
    assert!(diff < 0.15 * vmax, "{diff} against {vmax}");
    let mut s = [PointSample::default()];
    f.sample(&[[0.14, 0.1, 0.075]], &mut s);
    let (v, dv) = (s[0].velocity_m_s, s[0].induced_velocity_m_s);
    println!("sample: v = {v:?}, induced = {dv:?}");
    assert!(v[0] > 0.01, "{v:?}");
    assert!((v[0] - dv[0]).abs() < 0.08 * v[0], "{v:?} against {dv:?}");
}

/// Without the field nothing is kept and the samples report no induced velocity; the flow is
/// bit for bit the same as with it (the field only observes).
#[test]
fn the_induced_field_does_not_change_the_flow() {
    let (a, _, _) = pushed(0.05, 20, false);
    let (b, _, _) = pushed(0.05, 20, true);
    assert!(!a.has_induced_field() && b.has_induced_field());
    let bits =
        |f: &Fluid| -> Vec<u64> { f.parts.v.iter().flatten().map(|c| c.to_bits()).collect() };
    assert_eq!(bits(&a), bits(&b));
    let mut s = [PointSample::default()];
    a.sample(&[[0.14, 0.1, 0.075]], &mut s);
    assert_eq!(s[0].induced_velocity_m_s, [0.0; 3]);
}
