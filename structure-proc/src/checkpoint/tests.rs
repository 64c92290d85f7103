//! The bit-for-bit restart tests of [`super`]: elastic, plastic, fracturing and contact runs
//! stepped on from a restored state against the uninterrupted run.

use super::*;
use crate::setup::{
    ContactWall, FractureCriticalValues, Material, MemberDef, PointLoad, RectSection, Support,
};

const DT: f64 = 5e-4;

/// A 0.3 m member of the seed's prism section (0.05 m square, 2 ASI-Gauss members) from
/// `start` to `end`, fixed at its start, gravity on.
fn post(start: [f64; 3], end: [f64; 3], material: Material) -> StructureSetup {
    let mut s = StructureSetup {
        gravity_m_s2: [0.0, 0.0, -9.8],
        ..Default::default()
    };
    s.members.push(MemberDef {
        name: "prism".into(),
        start_m: start,
        end_m: end,
        section: RectSection {
            width_m: 0.05,
            depth_m: 0.05,
            shear_correction: None,
        },
        orientation: None,
        material,
        support_start: Support::Fixed,
        support_end: Support::Free,
        asi_members: Some(2),
        initial_velocity_m_s: [0.0; 3],
    });
    s
}

/// The seed's prism standing on the floor.
fn prism(material: Material) -> StructureSetup {
    post([0.4, 0.1, 0.0], [0.4, 0.1, 0.3], material)
}

/// Table 2 material with M_p = 3.1 N m and critical curvatures of 2 /m (as the fracture tests).
fn breakable() -> Material {
    let mut m = Material::seed_table2();
    m.yield_stress_pa = Some(1e5);
    m.fracture = Some(FractureCriticalValues {
        curvature_x_per_m: Some(2.0),
        curvature_y_per_m: Some(2.0),
        ..Default::default()
    });
    m
}

/// (a) elastic, with Rayleigh damping (the elastic element matrices and the damping terms).
fn elastic() -> StructureSetup {
    let mut m = Material::seed_table2();
    m.yield_stress_pa = None;
    let mut s = prism(m);
    s.params.damping.mass_coefficient_per_s = 0.5;
    s.params.damping.stiffness_coefficient_s = 1e-4;
    s
}

/// (b) yields: a plastic hinge forms at the base, no fracture.
fn plastic() -> StructureSetup {
    prism(breakable())
}

/// (c) fractures at the base.
fn breaking() -> StructureSetup {
    let mut s = prism(breakable());
    s.params.fracture = true;
    s
}

/// (d) a horizontal cantilever 2 mm above the floor (contact on, the floor a wall), pushed
/// down at its tip: the tip touches the floor, the member breaks at its support, the split
/// leaves exemptions, and the piece lands.
fn breaking_on_floor() -> StructureSetup {
    let z = 0.025 + 0.002;
    let mut s = post([0.0, 0.0, z], [0.3, 0.0, z], breakable());
    s.params.fracture = true;
    s.params.contact.enabled = true;
    s.walls = vec![ContactWall::Plane {
        point_m: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
    }];
    s
}

/// (d) two free members crossing 3 cm apart, one moving down at 1.5 m/s: member-member
/// contact.
fn crossing() -> StructureSetup {
    let mut s = StructureSetup::default();
    let mut a = MemberDef::free_seed([-0.3, 0.0, 0.0], [0.3, 0.0, 0.0], (0.05, 0.05), 2);
    a.name = "a".into();
    let mut b = MemberDef::free_seed([0.0, -0.3, 0.08], [0.0, 0.3, 0.08], (0.05, 0.05), 2);
    b.name = "b".into();
    b.initial_velocity_m_s = [0.0, 0.0, -1.5];
    s.members = vec![a, b];
    s.params.contact.enabled = true;
    // a floor that member a's spheres overlap from the start: exempt until they leave it
    s.walls = vec![ContactWall::Plane {
        point_m: [0.0, 0.0, -0.02],
        normal: [0.0, 0.0, 1.0],
    }];
    s
}

/// A case: the setup and the coupling's load, a tip load `peak` N along `dir`, ramped over
/// 0.05 s.
#[derive(Clone, Copy)]
struct Case {
    build: fn() -> StructureSetup,
    peak: f64,
    dir: [f64; 3],
}

/// One window with the point loads the coupling would pass for the window starting now (as
/// the participant advances: `step_subdivided`): the tip load and a small load along the
/// member.
fn window(s: &mut Structure, c: Case) {
    let ids = s.member_element_ids(0).unwrap();
    let f = c.peak * (s.time_s() / 0.05).min(1.0);
    let loads = [
        PointLoad {
            element_id: *ids.last().unwrap(),
            xi: 1.0,
            force_n: c.dir.map(|d| d * f),
        },
        PointLoad {
            element_id: ids[1],
            xi: -0.3,
            force_n: [0.0, -0.1 * f, 0.05 * f],
        },
    ];
    s.step_subdivided(DT, &loads, 6).unwrap();
}

fn bits(out: &mut Vec<u64>, v: &[f64]) {
    out.extend(v.iter().map(|x| x.to_bits()));
}

/// Every number the next step reads or a window reports, as bits: the saved state and the
/// caches rebuilt on restore (R, element matrices, rotational inertia, pattern size), the
/// segments and the energies.
fn fingerprint(s: &Structure) -> Vec<u64> {
    let mut out = vec![s.time_s.to_bits(), s.step, s.epoch];
    for (n, st) in s.model.nodes.iter().zip(&s.state.nodes) {
        out.push(n.id);
        bits(&mut out, n.x0.as_slice());
        out.extend(n.fixed.map(u64::from));
        out.push(n.mass.to_bits());
        bits(&mut out, st.pos.as_slice());
        bits(&mut out, st.triad.as_slice());
    }
    for (el, st) in s.model.elements.iter().zip(&s.state.elems) {
        out.extend([el.id, el.nodes[0] as u64, el.nodes[1] as u64]);
        out.push(u64::from(el.fractured));
        bits(&mut out, st.frame.as_slice());
        bits(&mut out, &st.sigma);
        bits(&mut out, &st.strain);
        bits(&mut out, &[st.length, st.s]);
        out.push(st.hinge.map_or(0, |h| h as u64 + 1));
    }
    out.extend(s.model.members.iter().map(|m| u64::from(m.fractured)));
    for v in [&s.v, &s.a, &s.f_prev, &s.r_int] {
        bits(&mut out, v);
    }
    for k in s.mats.tangent.iter().chain(&s.mats.elastic) {
        bits(&mut out, k.as_slice());
    }
    for f in &s.mats.internal {
        bits(&mut out, f.as_slice());
    }
    for j in &s.rot_inertia {
        bits(&mut out, j.as_slice());
    }
    out.extend(
        s.contact_pairs
            .iter()
            .flat_map(|&(a, b)| [a as u64, b as u64]),
    );
    out.extend([s.system.nnz() as u64, s.system.n_dofs() as u64]);
    bits(
        &mut out,
        &[
            s.external_work_j,
            s.absolute_work_j,
            s.initial_energy_j,
            s.previous_excess_j,
        ],
    );
    out.push(s.energy_growth_count as u64);
    for g in s.segments() {
        out.push(g.element_id);
        for p in g.end_positions_m.iter().chain(&g.end_velocities_m_s) {
            bits(&mut out, p);
        }
        bits(&mut out, &g.axis_x);
        out.push(u64::from(g.member_fractured));
    }
    let e = s.energies();
    bits(&mut out, &[e.kinetic_j, e.strain_j, e.contact_j]);
    out
}

fn payload(s: &Structure) -> Vec<u8> {
    let mut out = Vec::new();
    s.save_state(&mut out).unwrap();
    out
}

/// Everything compared between two structures: the fingerprint, the payload (with the
/// contact state and the events), the events and the topology epoch.
fn assert_same(x: &Structure, y: &Structure, what: &str) {
    assert_eq!(x.topology_epoch(), y.topology_epoch(), "{what}: epoch");
    let (fx, fy) = (fingerprint(x), fingerprint(y));
    assert_eq!(fx.len(), fy.len(), "{what}: fingerprint length");
    if let Some(k) = (0..fx.len()).find(|&k| fx[k] != fy[k]) {
        panic!("{what}: fingerprints differ at {k} of {}", fx.len());
    }
    assert!(payload(x) == payload(y), "{what}: payloads differ");
    let ev = |s: &Structure| protocol::codec::to_bytes(&s.events).unwrap();
    assert!(ev(x) == ev(y), "{what}: events differ");
    assert_eq!(x.events, y.events, "{what}: events differ");
    let cs = |s: &Structure| s.contact.as_ref().map(|c| c.save_state());
    assert!(cs(x) == cs(y), "{what}: contact states differ");
}

/// What a structure looked like at a checkpoint.
struct AtCheckpoint {
    windows: usize,
    hinges: usize,
    epoch: u64,
    contacts: usize,
    events: usize,
}

/// Steps `n` windows, saving after each of `ks` windows and restoring into a new structure
/// that is stepped alongside (the events are never taken, so the saved ones are compared too);
/// at the end, and right after each restore, the restored structures must equal the one that
/// ran through, bit for bit. Returns what was seen at the checkpoints, and the end state.
fn restart(c: Case, ks: &[usize], n: usize) -> (Vec<AtCheckpoint>, Structure) {
    let mut run = Structure::new((c.build)()).unwrap();
    let mut restored: Vec<Structure> = Vec::new();
    let mut seen = Vec::new();
    for w in 0..n {
        if ks.contains(&w) {
            let r = Structure::restore((c.build)(), &payload(&run)).unwrap();
            assert_same(&run, &r, &format!("right after restoring at {w}"));
            seen.push(AtCheckpoint {
                windows: w,
                hinges: run.plastic_hinge_count(),
                epoch: run.epoch,
                contacts: run.contact.as_ref().map_or(0, |c| c.contacts.len()),
                events: run.events.len(),
            });
            restored.push(r);
        }
        window(&mut run, c);
        for r in restored.iter_mut() {
            window(r, c);
        }
    }
    for (r, at) in restored.iter().zip(&seen) {
        assert_same(&run, r, &format!("restored at {}, after {n}", at.windows));
        let segments = |s: &Structure| -> Vec<crate::views::Segment> { s.segments().collect() };
        assert_eq!(segments(&run), segments(r));
    }
    (seen, run)
}

const ELASTIC: Case = Case {
    build: elastic,
    peak: 2.0,
    dir: [1.0, 0.2, 0.0],
};
const PLASTIC: Case = Case {
    build: plastic,
    peak: 40.0,
    dir: [1.0, 0.2, 0.0],
};
const BREAKING: Case = Case {
    build: breaking,
    peak: 40.0,
    dir: [1.0, 0.2, 0.0],
};
const ON_FLOOR: Case = Case {
    build: breaking_on_floor,
    peak: 40.0,
    dir: [0.0, 1.0, -0.3],
};
const CROSSING: Case = Case {
    build: crossing,
    peak: 0.0,
    dir: [0.0; 3],
};

/// Before the bitwise restart tests: two runs from [`Structure::new`] are bit identical
/// (element loops on rayon write one output per element; no parallel reductions).
#[test]
fn two_runs_from_new_are_bit_identical() {
    for c in [BREAKING, ON_FLOOR, CROSSING] {
        let run = || {
            let mut s = Structure::new((c.build)()).unwrap();
            for _ in 0..100 {
                window(&mut s, c);
            }
            (fingerprint(&s), payload(&s))
        };
        assert!(run() == run());
    }
}

/// (a) elastic, with Rayleigh damping.
#[test]
fn restart_elastic_bit_for_bit() {
    let (at, end) = restart(ELASTIC, &[10], 25);
    assert_eq!((at[0].hinges, end.plastic_hinge_count()), (0, 0));
}

/// (b) after a plastic hinge formed at the base (and a second one forms after the restart).
#[test]
fn restart_with_plastic_hinges_bit_for_bit() {
    let (at, end) = restart(PLASTIC, &[40], 95);
    assert!(
        at[0].hinges > 0,
        "a hinge must have formed before the checkpoint"
    );
    assert!(end.plastic_hinge_count() > at[0].hinges);
    assert_eq!(end.epoch, 0);
}

/// (c) one checkpoint before the fracture (it happens after the restart) and one after it,
/// with its event not yet taken.
#[test]
fn restart_before_and_after_fracture_bit_for_bit() {
    let (at, end) = restart(BREAKING, &[80, 95], 105);
    assert_eq!((at[0].epoch, at[0].events), (0, 0), "{}", at[0].windows);
    assert!(at[0].hinges > 0);
    assert_eq!((at[1].epoch, at[1].events), (1, 1), "{}", at[1].windows);
    assert_eq!(end.epoch, 1);
    assert!(end.node_count() > Structure::new(breaking()).unwrap().node_count());
}

/// (d) contact with the floor before and after the member breaks from its support.
#[test]
fn restart_in_contact_before_and_after_fracture_bit_for_bit() {
    let (at, end) = restart(ON_FLOOR, &[60, 100], 112);
    assert!(at[0].contacts > 0 && at[0].epoch == 0);
    assert!(at[1].contacts > 0 && at[1].epoch == 1);
    assert_eq!(end.epoch, 1);
}

/// (d) member-member contact (and a wall exemption held from the start).
#[test]
fn restart_in_member_contact_bit_for_bit() {
    // at 45 in contact; at 55 apart for a moment, with the coupled node pairs of the first
    // touch still in the sparsity pattern
    let (at, end) = restart(CROSSING, &[45, 55], 70);
    assert!(at[0].contacts > 0 && at[1].contacts == 0);
    let c = end.contact.as_ref().unwrap().save_state();
    assert!(!c.exempt_walls.is_empty());
    assert!(!end.contact_pairs.is_empty());
}

fn refusal(build: fn() -> StructureSetup, state: &[u8]) -> String {
    match Structure::restore(build(), state) {
        Err(e @ StructureError::Checkpoint { .. }) => e.to_string(),
        Err(e) => panic!("refused for another reason: {e}"),
        Ok(_) => panic!("a state that does not fit was accepted"),
    }
}

/// A state of another case (other members, material, contact) is refused naming what does
/// not fit.
#[test]
fn state_of_another_case_is_refused() {
    let mut s = Structure::new(breaking()).unwrap();
    for _ in 0..95 {
        window(&mut s, BREAKING);
    }
    let state = payload(&s);
    let longer = || {
        let mut s = breaking();
        s.members[0].end_m[2] = 0.35;
        s
    };
    let finer = || {
        let mut s = breaking();
        s.members[0].asi_members = Some(4);
        s
    };
    let wider = || {
        let mut s = breaking();
        s.members[0].section.width_m = 0.06;
        s
    };
    let renamed = || {
        let mut s = breaking();
        s.members[0].name = "post".into();
        s
    };
    let with_contact = || {
        let mut s = breaking();
        s.params.contact.enabled = true;
        s
    };
    for (build, what) in [
        (elastic as fn() -> StructureSetup, "member 0"),
        (crossing, "the case 2"),
        (longer, "node 1"),
        (finer, "the case 8"),
        (wider, "member 0"),
        (renamed, "`post`"),
        (with_contact, "contact off"),
    ] {
        let e = refusal(build, &state);
        eprintln!("{e}");
        assert!(e.contains(what), "{e}");
    }
    // a state with a fracture does fit the case (the nodes it added are checked, not refused)
    assert!(Structure::restore(breaking(), &state).is_ok());
}

/// Truncated, lengthened, garbage and empty payloads are refused; corrupted bytes never
/// panic.
#[test]
fn truncated_or_garbage_state_is_refused() {
    let mut s = Structure::new(breaking_on_floor()).unwrap();
    for _ in 0..100 {
        window(&mut s, ON_FLOOR);
    }
    let state = payload(&s);
    eprintln!(
        "payload {} bytes for {} elements, {} nodes",
        state.len(),
        s.element_count(),
        s.node_count()
    );
    let n = state.len();
    for len in (0..n).step_by(n / 40).chain([1, n / 2, n - 8, n - 1]) {
        let e = refusal(breaking_on_floor, &state[..len]);
        if len == n - 1 {
            eprintln!("{e}");
        }
    }
    let mut longer = state.clone();
    longer.push(0);
    eprintln!("{}", refusal(breaking_on_floor, &longer));
    let garbage: Vec<u8> = (0..n).map(|k| (k * 7919 % 251) as u8).collect();
    eprintln!("{}", refusal(breaking_on_floor, &garbage));
    for k in (0..n).step_by(n / 60) {
        let mut bad = state.clone();
        bad[k] ^= 0xA5;
        // either refused or a state that fits; never a panic
        let _ = Structure::restore(breaking_on_floor(), &bad);
    }
}
