//! `coupling.sampled_velocity = "undisturbed"` end to end (issue #16 part 1, docs/coupling.md):
//! the real ISPH fluid, the real coordinator, a member towed through still water, whose
//! undisturbed relative velocity is known in advance (the tow speed).

use integration_tests::{Csv, Scratch, case, run_ok, summary};

/// The tow speed of `cases/towed_thin_member`, m/s (in −x).
const TOW_M_S: f64 = 0.5;

/// Mean over t ∈ [0.2, 0.5] s (after the start-up, the member 0.1–0.25 m from its start) of a
/// `forces.csv` column.
fn late_mean(forces: &Csv, column: &str) -> f64 {
    let t = forces.numbers("time_s");
    let v = forces.numbers(column);
    let late: Vec<f64> = t
        .iter()
        .zip(&v)
        .filter(|(t, _)| **t >= 0.2)
        .map(|(_, v)| *v)
        .collect();
    assert!(late.len() > 200, "{} rows after 0.2 s", late.len());
    late.iter().sum::<f64>() / late.len() as f64
}

/// The towed member's relative-speed deficits in one mode, as fractions of the tow speed.
struct Deficits {
    /// Of the velocity the drag law used.
    used: f64,
    /// Of the sampled velocity.
    sampled: f64,
    /// The linear estimate's self-slowing (`self_slowing_m_s`).
    predicted: f64,
    /// Of the reaction-induced velocity the fluid reported (`induced_vx_m_s`; zero unless the
    /// fluid keeps the field).
    induced: f64,
}

/// Runs the towed member in one mode at the particle diameter `d_m`, with the `extra`
/// overrides.
fn towed(mode: &str, d_m: f64, extra: &[&str]) -> Deficits {
    let out = Scratch::new(&format!("towed_{mode}_{d_m}"));
    let mut set = vec![
        format!("coupling.sampled_velocity=\"{mode}\""),
        format!("fluid.particle_diameter_m={d_m}"),
    ];
    set.extend(extra.iter().map(|s| s.to_string()));
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    run_ok(&case("towed_thin_member"), out.path(), &set);
    // The bookkeeping stays exact in either mode (Σ reactions applied = −Σ drag).
    let s = summary(out.path());
    let imbalance = s["momentum"]["max_applied_imbalance_n"].as_f64().unwrap();
    assert!(imbalance <= 1e-9, "imbalance {imbalance} N");
    let forces = Csv::read(&out.join("forces.csv"));
    // Still water: the undisturbed fluid velocity is zero, the relative one +TOW in x; the
    // member's own reaction drags the water along (−x), which lowers the relative speed.
    Deficits {
        used: -late_mean(&forces, "mean_vx_m_s") / TOW_M_S,
        sampled: -late_mean(&forces, "sampled_vx_m_s") / TOW_M_S,
        predicted: late_mean(&forces, "self_slowing_m_s") / TOW_M_S,
        induced: -late_mean(&forces, "induced_vx_m_s") / TOW_M_S,
    }
}

/// TOWING TANK: a D = 5 mm post (D/d = 0.5) towed at 0.5 m/s through still water at d = 10 mm.
///
/// What it pins (measured 2026-12-22, docs/coupling.md "Measurements"): the paper's sampled
/// relative speed is 9.4 % below the tow speed and the linear estimate predicts 8.6 % of it;
/// with the estimate removed from the sample 4.7 % remain. The bounds: the paper's deficit
/// above 6 % (the self-induced slowing is real and measurable; the same run in a tank twice as
/// wide gave 9.7 %, so it is not blockage); the prediction within 2 % of the tow speed of the
/// measured deficit (0.8 % measured; the measured deficit itself moves from 8.2 to 10.5 %
/// across the averaging window); the corrected deficit below 6.5 % and below 0.65 × the
/// paper's (a broken or missing correction gives the paper's deficit or more: in this mode the
/// larger drag slows the water more). Issue #16 asks for 3 %, which the quasi-steady estimate
/// does not reach here: the disturbance in the ISPH fluid keeps growing with the distance
/// travelled (docs/coupling.md, "Limits").
///
/// The paper run keeps the fluid's reaction-induced field as a diagnostic
/// (`fluid.options.induced_field`): in still water it must account for the whole self-slowing,
/// within 1 % of the tow speed (measured 2026-12-25: 9.46 % against 9.43 %). The slowing grows
/// by 2.3 % of the tow speed over the averaging window through the collision model, so a field
/// that left the model out could not follow it (docs/coupling.md).
#[test]
fn towed_member_sees_the_tow_speed_better_with_the_undisturbed_estimate() {
    let paper = towed("paper", 0.01, &["fluid.options.induced_field=true"]);
    assert!(
        (paper.induced - paper.sampled).abs() < 0.01,
        "the induced field's deficit {} against the sampled {}",
        paper.induced,
        paper.sampled
    );
    assert_eq!(
        paper.used, paper.sampled,
        "the paper's form uses the sample"
    );
    assert!(paper.sampled > 0.06, "paper deficit {}", paper.sampled);
    assert!(
        (paper.predicted - paper.sampled).abs() < 0.02,
        "predicted self-slowing {} against the measured {}",
        paper.predicted,
        paper.sampled
    );
    let corrected = towed("undisturbed", 0.01, &[]);
    assert!(
        corrected.used < 0.065 && corrected.used < 0.65 * paper.sampled,
        "corrected deficit {} (paper {})",
        corrected.used,
        paper.sampled
    );
    assert!(corrected.sampled > corrected.used);
}

/// TOWING TANK at d = 14 mm (D/d = 0.36, 6 500 particles), where the fluid's response to the
/// member's reactions is still close to linear: the estimate predicts the paper mode's deficit
/// (6.9 %) to 0.4 % of the tow speed and the corrected deficit is 1.1 % (measured 2026-12-22).
/// Bounds: the paper's deficit above 5 %, the prediction within 1 % of the tow speed, the
/// corrected deficit within issue #16's 3 %. (At d = 10 mm above and 7 mm the response is
/// stronger than linear and the 3 % are not met: docs/coupling.md, "Resolution".)
#[test]
fn towed_member_at_coarse_resolution_sees_the_tow_speed_within_3_percent() {
    let paper = towed("paper", 0.014, &[]);
    assert!(paper.sampled > 0.05, "paper deficit {}", paper.sampled);
    assert!(
        (paper.predicted - paper.sampled).abs() < 0.01,
        "predicted {} against the measured {}",
        paper.predicted,
        paper.sampled
    );
    let corrected = towed("undisturbed", 0.014, &[]);
    assert!(
        corrected.used.abs() < 0.03,
        "corrected deficit {}",
        corrected.used
    );
}

/// TOWING TANK at d = 10 mm with `sampled_velocity = "induced"`: the fluid's reaction-induced
/// field (docs/coupling.md, "The reaction-induced velocity") removes the member's own slowing
/// from the sample. Measured (2026-12-25): the velocity the drag law used is 0.28 % of the tow
/// speed below it over t = 0.2–0.5 s (paper 9.4 %, the linear estimate 4.7 %), drag 0.187 N
/// against the closed form's 0.188 N. Bounds: issue #16's 3 % for the velocity used; the raw
/// sample still shows the self-slowing (above 6 %: the field corrects the sample, it does not
/// change the flow).
#[test]
fn towed_member_sees_the_tow_speed_within_3_percent_with_the_induced_field() {
    let induced = towed("induced", 0.01, &[]);
    assert!(
        induced.used.abs() < 0.03,
        "deficit of the velocity used {}",
        induced.used
    );
    assert!(
        induced.sampled > 0.06,
        "sampled deficit {}",
        induced.sampled
    );
}

/// A prescribed flow is not changed by the reactions: it declares no kernel (protocol minor 1),
/// the estimate is off and the analytic drag ½ C_D(0) ρ U² D h holds exactly.
#[test]
fn prescribed_flow_drag_is_exact_in_undisturbed_mode() {
    // "induced" too: a prescribed flow induces nothing (its samples say so).
    for mode in ["undisturbed", "induced"] {
        let out = Scratch::new(&format!("uniform_{mode}"));
        run_ok(
            &case("uniform_flow_fixed_member"),
            out.path(),
            &[&format!("coupling.sampled_velocity=\"{mode}\"")],
        );
        let forces = Csv::read(&out.join("forces.csv"));
        let expect = 0.5 * 2.10 * 1000.0 * 1.0 * 0.05 * 0.2;
        for (drag, (u, us)) in forces.numbers("drag_x_n").iter().zip(
            forces
                .numbers("mean_vx_m_s")
                .iter()
                .zip(forces.numbers("sampled_vx_m_s")),
        ) {
            assert!((drag - expect).abs() <= 1e-12 * expect, "{mode}: {drag}");
            assert_eq!(*u, us, "{mode}");
        }
    }
}
