//! Checkpoint and restart (`crate::checkpoint`): a restored fluid steps bit for bit like the
//! original, with and without Verlet lists, with resolved bodies and point reactions; payloads
//! of another case, truncated or out of order are refused.

use super::fixture::water_in_tank;
use super::*;
use crate::sampling::PointSample;
use crate::setup::{BodyBoundary, ResolvedBody};

const DT: f64 = 5e-4;
/// The Verlet skin over d of the tests with lists: small, so that the searches are a few steps
/// apart.
const SKIN: f64 = 0.1;

/// The paper's dam break at d = 20 mm (2000 water particles): tank 0.8 × 0.2 × 0.5 m, column
/// 0.2 × 0.2 × 0.4 m, released at 0.3 m/s towards the open side; `skin_over_d` the Verlet
/// skin, optionally a resolved box inside the column (so the water loads it from the first
/// step).
fn dam_break(d: f64, skin_over_d: f64, body: Option<BodyBoundary>) -> FluidSetup {
    let mut s = water_in_tank(d, DT, [0.8, 0.2, 0.5], [0.2, 0.2, 0.4]);
    // Moving from the start, so that the Verlet searches come a few steps apart.
    s.water[0].initial_velocity_m_s = [0.3, 0.0, 0.0];
    s.params.neighbour_skin_over_d = skin_over_d;
    if let Some(boundary) = body {
        s.resolved_bodies.push(ResolvedBody {
            name: "box".into(),
            min_m: [0.06, 0.06, 0.1],
            max_m: [0.14, 0.14, 0.2],
            boundary,
        });
    }
    s
}

/// Everything a step reads or reports, as bits: the particle arrays in their order, the
/// clock, the bodies' forces, the Verlet state and the cells.
fn state_bits(f: &Fluid) -> Vec<(&'static str, Vec<u64>)> {
    let p = &f.parts;
    let v3 = |a: &[[f64; 3]]| a.iter().flatten().map(|c| c.to_bits()).collect();
    let v1 = |a: &[f64]| a.iter().map(|c| c.to_bits()).collect();
    let kinds = p
        .kind
        .iter()
        .map(|k| match k {
            ParticleKind::Fluid => 0,
            ParticleKind::Solid(b) => 1 + *b as u64,
        })
        .collect();
    let forces: Vec<[f64; 3]> = f
        .body_forces
        .iter()
        .flat_map(|b| [b.primary_n, b.secondary_n, b.contact_n])
        .collect();
    let (x_ref, search_next) = f.verlet.saved();
    vec![
        ("x", v3(&p.x)),
        ("v", v3(&p.v)),
        ("p", v1(&p.p)),
        ("p_prev", v1(&p.p_prev)),
        ("lambda", v1(&p.lambda)),
        (
            "free_surface",
            p.free_surface.iter().map(|b| *b as u64).collect(),
        ),
        ("id", p.id.clone()),
        ("kind", kinds),
        ("body_force", v3(&p.body_force)),
        ("rho_hat", v1(&p.rho_hat)),
        (
            "clock",
            vec![f.time.to_bits(), f.step, f.initial_volume.to_bits()],
        ),
        ("body_forces", v3(&forces)),
        ("x_ref", v3(x_ref)),
        ("verlet", vec![search_next as u64, f.verlet.searches]),
        (
            "induced",
            p.induced
                .iter()
                .flat_map(|d| {
                    let mut b: Vec<u64> = v3(&d.v);
                    b.extend(v3(&d.x).iter());
                    b.extend(v1(&d.p).iter());
                    b
                })
                .collect(),
        ),
        (
            "cell_start",
            f.cells.cell_start.iter().map(|c| *c as u64).collect(),
        ),
        (
            "cell_ids",
            f.cells.cell_ids().iter().map(|c| *c as u64).collect(),
        ),
        (
            "probes",
            vec![f.surge_front_x_m().to_bits(), f.volume_m3().to_bits()],
        ),
        (
            "walls",
            f.walls
                .faces
                .iter()
                .flat_map(|w| [w.point[0], w.point[1], w.point[2], w.speed, w.accel])
                .map(f64::to_bits)
                .collect(),
        ),
    ]
}

fn assert_same_state(a: &Fluid, b: &Fluid, when: &str) {
    for ((name, x), (_, y)) in state_bits(a).into_iter().zip(state_bits(b)) {
        assert_eq!(x.len(), y.len(), "{when}: length of {name}");
        if let Some(k) = (0..x.len()).find(|&k| x[k] != y[k]) {
            panic!("{when}: {name}[{k}] differs ({:#x} vs {:#x})", x[k], y[k]);
        }
    }
}

/// The statistics of a step without the timings, as text (Debug of an f64 round-trips its bits
/// and tells −0 from +0).
fn stats_text(s: &StepStats) -> String {
    format!(
        "{:?}",
        StepStats {
            timings: PhaseTimes::default(),
            ..*s
        }
    )
}

/// A few reactions inside the column (fixed, the same for every step).
fn apply_reactions(f: &mut Fluid) {
    let centroids = [[0.05, 0.1, 0.3], [0.15, 0.07, 0.05], [0.19, 0.15, 0.2]];
    let forces = [[0.3, -0.1, 0.05], [-0.2, 0.0, 0.4], [0.01, 0.02, -0.03]];
    let applied = f
        .set_point_reactions(&centroids, &centroids, &forces)
        .unwrap();
    assert_eq!(applied.n_applied, 3);
}

/// Steps `a` and `b` side by side for `steps` steps (with the same reactions before each if
/// `reactions`) and checks after each that the statistics and the states agree bit for bit;
/// returns whether each step searched the pairs.
fn step_both(a: &mut Fluid, b: &mut Fluid, steps: usize, reactions: bool) -> Vec<bool> {
    (0..steps)
        .map(|s| {
            if reactions {
                apply_reactions(a);
                apply_reactions(b);
            }
            let sa = a.step(DT).unwrap();
            let sb = b.step(DT).unwrap();
            let when = format!("step {} after the save", a.step - 1);
            assert_eq!(stats_text(&sa), stats_text(&sb), "{when} ({s})");
            assert_same_state(a, b, &when);
            sa.neighbour_search
        })
        .collect()
}

/// Where a save falls relative to the Verlet lists.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SaveAt {
    /// Right after a sort: the next step searches.
    AfterSort,
    /// Between two searches: the next step reuses the candidates.
    BetweenSearches,
}

/// Steps `f` at least `min_steps` and until a save would fall at `at`; panics if that does not
/// happen within 60 steps.
fn advance_to(f: &mut Fluid, min_steps: usize, at: SaveAt) {
    for s in 0.. {
        let search_next = f.verlet.saved().1;
        let here = if search_next {
            SaveAt::AfterSort
        } else {
            SaveAt::BetweenSearches
        };
        if s >= min_steps && here == at {
            return;
        }
        assert!(s < 60, "no save point {at:?} within 60 steps");
        f.step(DT).unwrap();
    }
}

/// Point reactions in a restart test.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reactions {
    None,
    /// [`apply_reactions`] before the save and before every step after it.
    Fixed,
    /// The same, with the reaction-induced field kept (`crate::self_induced`).
    FixedInduced,
}

/// Steps `setup` to the save point `at`, saves, restores into a new fluid, and steps both
/// `after` steps: the restored fluid equals the original right after the restore and after
/// every step. Returns the payload size and the original fluid at the end.
fn restart_bit_for_bit(
    setup: FluidSetup,
    min_steps: usize,
    at: SaveAt,
    after: usize,
    with: Reactions,
) -> (usize, Fluid) {
    let reactions = with != Reactions::None;
    let mut a = Fluid::new(setup.clone()).unwrap();
    if with == Reactions::FixedInduced {
        a.enable_induced_field();
    }
    advance_to(&mut a, min_steps, at);
    if reactions {
        // Pending at the save: restored from the payload's list of non-zero forces (and
        // replaced by `step_both` before the first step after it).
        apply_reactions(&mut a);
    }
    let saved = a.step;
    // A sample point far outside the water is skipped; the count is reported by the next
    // step's statistics, before or after the restart.
    let mut far = [PointSample::default()];
    a.sample(&[[0.7, 0.1, 0.48]], &mut far);
    assert_eq!(a.sample_bounds.pending_skipped(), 1);
    let mut bytes = vec![7u8; 3];
    a.save_state(&mut bytes).unwrap();
    assert_eq!(bytes[..3], [7, 7, 7], "save_state appends");
    let mut b = Fluid::restore(setup, &bytes[3..]).unwrap();
    assert_same_state(&a, &b, "restored");
    if at == SaveAt::BetweenSearches {
        // The candidates the next step reuses were searched again, identically.
        assert_eq!(a.nb.candidates(), b.nb.candidates());
    }
    // The first step after the save searches only if the save came right after a sort; then
    // steps up to and past the next search, `after` of them at least.
    let mut searched = step_both(&mut a, &mut b, 1, reactions);
    assert_eq!(
        searched[0],
        at == SaveAt::AfterSort,
        "first step after the save"
    );
    while searched.len() < after || !searched[1..].contains(&true) {
        assert!(searched.len() < 40, "no search within 40 steps of the save");
        searched.extend(step_both(&mut a, &mut b, 1, reactions));
    }
    println!(
        "save at {at:?} after {saved} steps, {} steps after it",
        searched.len()
    );
    (bytes.len() - 3, a)
}

/// The precondition of the bitwise restart: two runs of the same steps from `Fluid::new` are
/// bitwise identical (every parallel reduction of the step is in a fixed order), with and
/// without Verlet lists and with both body treatments.
#[test]
fn two_runs_are_bitwise_identical() {
    for (skin, body) in [
        (0.0, Some(BodyBoundary::Particles)),
        (SKIN, Some(BodyBoundary::Walls)),
    ] {
        let setup = dam_break(0.02, skin, body);
        let mut a = Fluid::new(setup.clone()).unwrap();
        let mut b = Fluid::new(setup).unwrap();
        step_both(&mut a, &mut b, 6, true);
    }
}

/// (a) The dam break without a body, saved right after a sort (the default: no skin, every
/// step sorts) and, with a 0.1 d skin (frequent searches), between two searches (the next steps reuse the
/// candidates, which the restore searched again) and right after a sort.
#[test]
fn dam_break_restarts_bit_for_bit() {
    let (bytes, _) = restart_bit_for_bit(
        dam_break(0.02, 0.0, None),
        3,
        SaveAt::AfterSort,
        3,
        Reactions::None,
    );
    let per_particle = bytes as f64 / 2000.0;
    println!("payload {bytes} B for 2000 particles without a skin ({per_particle:.1} B each)");
    for at in [SaveAt::BetweenSearches, SaveAt::AfterSort] {
        let (bytes, _) =
            restart_bit_for_bit(dam_break(0.02, SKIN, None), 2, at, 3, Reactions::None);
        println!("skin {SKIN} d, save {at:?}: payload {bytes} B");
    }
}

/// (b) A resolved box in the column, solid particles and walled: the body forces (and the
/// face integral of the walled one) continue bit for bit.
#[test]
fn resolved_bodies_restart_bit_for_bit() {
    for (boundary, skin, at) in [
        (BodyBoundary::Particles, 0.0, SaveAt::AfterSort),
        (BodyBoundary::Walls, 0.0, SaveAt::AfterSort),
        (BodyBoundary::Walls, SKIN, SaveAt::BetweenSearches),
    ] {
        let (_, f) = restart_bit_for_bit(
            dam_break(0.02, skin, Some(boundary)),
            2,
            at,
            3,
            Reactions::None,
        );
        let b = &f.resolved_body_forces()[0];
        for force in [b.primary_n, b.secondary_n] {
            assert!(
                force.iter().all(|c| *c != 0.0),
                "{boundary:?}: the water loads the box ({force:?} N)"
            );
        }
    }
}

/// (c) Point reactions pending at the save and applied before every step after it.
#[test]
fn point_reactions_restart_bit_for_bit() {
    restart_bit_for_bit(
        dam_break(0.02, 0.0, None),
        2,
        SaveAt::AfterSort,
        3,
        Reactions::Fixed,
    );
    restart_bit_for_bit(
        dam_break(0.02, SKIN, Some(BodyBoundary::Particles)),
        2,
        SaveAt::BetweenSearches,
        3,
        Reactions::Fixed,
    );
}

/// (d) The reaction-induced field (δv, δx, δp) is saved and restored with the particles.
#[test]
fn induced_field_restarts_bit_for_bit() {
    let (_, f) = restart_bit_for_bit(
        dam_break(0.02, SKIN, None),
        2,
        SaveAt::BetweenSearches,
        3,
        Reactions::FixedInduced,
    );
    let moved = f
        .parts
        .induced
        .as_ref()
        .unwrap()
        .v
        .iter()
        .flatten()
        .any(|c| *c != 0.0);
    assert!(moved, "the reactions induced no velocity");
}

/// (e) A piston wave maker on the column's wall (x_min), in motion at the save: the restored
/// walls stand where the piston was (`Walls::move_to` of the restore) and the run continues bit
/// for bit.
#[test]
fn moving_piston_restarts_bit_for_bit() {
    let mut setup = dam_break(0.02, SKIN, None);
    setup.wave_makers.push(crate::setup::WaveMaker {
        face: crate::setup::TankFace::XMin,
        time_s: vec![0.0, 0.5, 1.0],
        displacement_m: vec![0.0, 0.05, 0.1],
        solitary: None,
    });
    let (_, f) = restart_bit_for_bit(setup, 4, SaveAt::BetweenSearches, 3, Reactions::None);
    let piston = f
        .walls
        .faces
        .iter()
        .find(|w| w.normal == [1.0, 0.0, 0.0])
        .unwrap();
    assert!(piston.point[0] > 0.0 && piston.speed > 0.0, "{piston:?}");
}

fn refusal(setup: FluidSetup, bytes: &[u8]) -> String {
    match Fluid::restore(setup, bytes) {
        Err(e @ FluidError::Checkpoint { .. }) => e.to_string(),
        Err(e) => panic!("refused with another error: {e}"),
        Ok(_) => panic!("accepted"),
    }
}

/// (d) A payload of another case (another particle diameter, another body, another skin), a
/// truncated or extended one, garbage, and particles out of their cell order are refused with
/// a checkpoint error that says why.
#[test]
fn foreign_truncated_and_corrupt_payloads_are_refused() {
    let setup = dam_break(0.02, SKIN, None);
    let mut f = Fluid::new(setup.clone()).unwrap();
    for _ in 0..2 {
        f.step(DT).unwrap();
    }
    let mut bytes = Vec::new();
    f.save_state(&mut bytes).unwrap();

    let other_d = refusal(dam_break(0.025, SKIN, None), &bytes);
    assert!(other_d.contains("particle diameter"), "{other_d}");
    let other_body = refusal(dam_break(0.02, SKIN, Some(BodyBoundary::Particles)), &bytes);
    assert!(other_body.contains("resolved bodies"), "{other_body}");
    let other_skin = refusal(dam_break(0.02, 0.2, None), &bytes);
    assert!(other_skin.contains("skin"), "{other_skin}");
    // The same diameter and count but another arrangement of the kinds: a body of solid
    // particles where the case has water.
    let mut solid = Fluid::new(dam_break(0.02, SKIN, Some(BodyBoundary::Particles))).unwrap();
    let mut with_body = Vec::new();
    solid.step(DT).unwrap();
    solid.save_state(&mut with_body).unwrap();
    let mut no_body = dam_break(0.02, SKIN, None);
    no_body.resolved_bodies.clear();
    let e = refusal(no_body, &with_body);
    assert!(e.contains("another case"), "{e}");

    for cut in [0, 1, 10, bytes.len() / 2, bytes.len() - 1] {
        let e = refusal(setup.clone(), &bytes[..cut]);
        assert!(e.contains("does not decode"), "cut at {cut}: {e}");
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(refusal(setup.clone(), &longer).contains("left over"));
    let garbage: Vec<u8> = (0..bytes.len()).map(|i| (i * 7919 % 251) as u8).collect();
    refusal(setup.clone(), &garbage);

    // Two particles of different cells swapped in every array: not the order of a sort.
    let n = f.parts.len();
    let (i, j) = (0, n - 1);
    assert_ne!(f.cells.cell(i), f.cells.cell(j));
    let p = &mut f.parts;
    p.x.swap(i, j);
    p.v.swap(i, j);
    p.id.swap(i, j);
    p.kind.swap(i, j);
    let (x_ref, search_next) = f.verlet.saved();
    let mut x_ref = x_ref.to_vec();
    x_ref.swap(i, j);
    f.verlet = VerletState::restored(f.verlet.skin, x_ref, search_next, f.verlet.searches);
    let mut swapped = Vec::new();
    f.save_state(&mut swapped).unwrap();
    let e = refusal(setup, &swapped);
    assert!(e.contains("cell order"), "{e}");
}

/// Payload size and the times of a save and a restore at about 54 000 particles (d = 6.67 mm,
/// release build: `cargo test --release -p fluid-proc --lib checkpoint_timing -- --ignored
/// --nocapture`), without a skin and with a 0.3 d skin saved between searches (the restore
/// searches the candidates again). The restored fluid's next step is checked bit for bit.
#[test]
#[ignore]
fn checkpoint_timing_54k_particles() {
    use std::time::Instant;
    // At this d a 0.1 d skin is searched every step of the start: 0.3 d.
    for (skin, at) in [(0.0, SaveAt::AfterSort), (0.3, SaveAt::BetweenSearches)] {
        let setup = dam_break(0.2 / 30.0, skin, None);
        let t = Instant::now();
        let mut a = Fluid::new(setup.clone()).unwrap();
        let new_s = t.elapsed().as_secs_f64();
        advance_to(&mut a, 2, at);
        let n = a.parts.len();
        let mut bytes = Vec::new();
        let t = Instant::now();
        a.save_state(&mut bytes).unwrap();
        let save_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut b = Fluid::restore(setup, &bytes).unwrap();
        let restore_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        a.step(DT).unwrap();
        let step_s = t.elapsed().as_secs_f64();
        b.step(DT).unwrap();
        assert_same_state(&a, &b, "first step after the restore");
        println!(
            "skin {skin} d, {n} particles, save {at:?}: payload {} B ({:.1} B/particle); save \
             {:.1} ms, restore {:.1} ms (of which Fluid::new {:.1} ms); one step {:.1} ms",
            bytes.len(),
            bytes.len() as f64 / n as f64,
            1e3 * save_s,
            1e3 * restore_s,
            1e3 * new_s,
            1e3 * step_s
        );
    }
}
