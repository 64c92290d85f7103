//! Tests of the whole coupling model: conservation across the seam and the analytic
//! uniform-flow case.

use super::*;
use proptest::prelude::*;
use protocol::case::Case;

/// The tank with fluid and two wooden members: "a" upright, "b" oblique.
fn base_case() -> String {
    use protocol::case_fixture::{WOOD, fluid, run_and_tank, wood_member};
    run_and_tank("[1, 1, 1]")
        + &fluid(None)
        + WOOD
        + &wood_member("a", "[0.5, 0.5, 0.0]", "[0.5, 0.5, 0.3]", (0.05, 0.05))
        + &wood_member("b", "[0.2, 0.2, 0.1]", "[0.6, 0.3, 0.2]", (0.02, 0.04))
}

fn case(extra: &str) -> Case {
    Case::parse(&format!("{}\n{extra}", base_case())).unwrap()
}

fn seg(
    id: u64,
    member: u64,
    x0: [f64; 3],
    x1: [f64; 3],
    v: [f64; 3],
    flags: u64,
) -> ElementSegment {
    ElementSegment {
        element_id: id,
        member_index: member,
        flags,
        x0_m: x0,
        x1_m: x1,
        v0_m_s: v,
        v1_m_s: [0.0; 3],
        section_axis_x: [1.0, 0.0, 0.0],
        section_size_m: [0.05, 0.05],
    }
}

/// What fluid-proc declares with its default kernel at d = 0.01 m: Wendland C2, r_e = 2.4 d.
fn wendland_spreading() -> ReactionSpreading {
    let n = 257;
    ReactionSpreading {
        kernel: Some(protocol::control::ReactionKernel {
            radius_m: 0.024,
            profile: (0..n)
                .map(|j| {
                    let q = 2.0 * j as f64 / (n - 1) as f64;
                    (1.0 - 0.5 * q).powi(4) * (1.0 + 2.0 * q)
                })
                .collect(),
        }),
    }
}

/// `n` samples of fully wet water (λ_min = 1) flowing at `velocity_m_s`.
fn wet_samples(velocity_m_s: [f64; 3], n: usize) -> Vec<Sample> {
    vec![
        Sample {
            velocity_m_s,
            lambda_min: 1.0,
            n_neighbours: 50,
            ..Default::default()
        };
        n
    ]
}

/// One window's point loads, point reactions and member totals.
type Evaluated = (Vec<PointLoad>, Vec<PointReaction>, Vec<MemberTotals>);

/// [`CouplingModel::evaluate`] of one window into fresh buffers (two members' totals).
fn evaluate(model: &mut CouplingModel, samples: &[Sample]) -> Result<Evaluated, CouplingError> {
    let (mut loads, mut reactions) = (Vec::new(), Vec::new());
    let mut totals = vec![MemberTotals::default(); 2];
    model.evaluate(samples, &mut loads, &mut reactions, &mut totals)?;
    Ok((loads, reactions, totals))
}

fn sum_reactions(r: &[PointReaction]) -> V3 {
    r.iter().fold(V3::zeros(), |a, p| {
        a + V3::new(p.force_n[0], p.force_n[1], p.force_n[2])
    })
}

fn sum_loads(l: &[PointLoad]) -> V3 {
    l.iter().fold(V3::zeros(), |a, p| {
        a + V3::new(p.force_n[0], p.force_n[1], p.force_n[2])
    })
}

proptest! {
    /// Newton's third law across the seam: for any segments and samples, the reactions sent to
    /// the fluid sum exactly (to round-off of the summation) to minus the drag on the
    /// structure, and the loads to drag + buoyancy.
    #[test]
    fn reaction_equals_minus_drag_for_any_input(
        ends in prop::collection::vec((prop::array::uniform3(0.0f64..1.0), prop::array::uniform3(0.0f64..1.0)), 1..6),
        flow in prop::collection::vec((prop::array::uniform3(-3.0f64..3.0), 0.0f64..1.2), 1..400),
        axial in any::<bool>(),
        undisturbed in any::<bool>(),
    ) {
        let mode = if undisturbed { "undisturbed" } else { "paper" };
        let axial = if axial { "always" } else { "never" };
        let c = case(&format!(
            "[coupling]\naxial_drag = \"{axial}\"\nsampled_velocity = \"{mode}\""
        ));
        let mut model = CouplingModel::new(&c, 0.01);
        model
            .use_reaction_spreading(undisturbed.then(wendland_spreading).as_ref())
            .unwrap();
        let segments: Vec<ElementSegment> = ends
            .iter()
            .enumerate()
            .filter(|(_, (a, b))| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>() > 1e-6)
            .map(|(i, (a, b))| seg(i as u64, (i % 2) as u64, *a, *b, [0.3, -0.2, 0.1], 0))
            .collect();
        let mut points = Vec::new();
        model.plan(&segments, &mut points).unwrap();
        let samples: Vec<Sample> = (0..points.len())
            .map(|i| {
                let (v, l) = flow[i % flow.len()];
                Sample { velocity_m_s: v, lambda_min: l, n_neighbours: 50, ..Default::default() }
            })
            .collect();
        let (loads, reactions, totals) = evaluate(&mut model, &samples).unwrap();
        let drag = totals.iter().fold(V3::zeros(), |a, t| a + t.drag);
        let buoy = totals.iter().fold(V3::zeros(), |a, t| a + t.buoyancy);
        let scale = 1.0 + drag.norm() + buoy.norm();
        prop_assert!((sum_reactions(&reactions) + drag).norm() <= 1e-12 * scale);
        prop_assert!((sum_loads(&loads) - drag - buoy).norm() <= 1e-12 * scale);
        for l in &loads {
            prop_assert!((-1.0..=1.0).contains(&l.xi));
        }
    }
}

/// One window of the analytic case below: U = 1 m/s in x, a sharp surface at z = 0.2 m, a
/// vertical 0.05 m square member of 0.3 m (30 sub-members); member 0's totals and Σ reactions.
fn uniform_flow(model: &mut CouplingModel) -> (MemberTotals, V3) {
    let mut points = Vec::new();
    let s = seg(0, 0, [0.5, 0.5, 0.0], [0.5, 0.5, 0.3], [0.0; 3], 0);
    model.plan(&[s], &mut points).unwrap();
    assert_eq!(points.len(), 30);
    let samples: Vec<Sample> = points
        .iter()
        .map(|p| Sample {
            velocity_m_s: [1.0, 0.0, 0.0],
            lambda_min: if p.position_m[2] < 0.2 { 1.0 } else { 0.0 },
            n_neighbours: 50,
            ..Default::default()
        })
        .collect();
    let (_, reactions, totals) = evaluate(model, &samples).unwrap();
    (totals[0], sum_reactions(&reactions))
}

/// The analytic case in-process: U = 1 m/s, depth 0.2 m, a vertical 0.05 m square,
/// 0.3 m tall, sharp surface. x-force ½ C_D(0) ρ U² D h and buoyancy ρ g D² h, to round-off.
#[test]
fn uniform_flow_fixed_member_matches_closed_form() {
    let mut model = CouplingModel::new(&case(""), 0.01);
    let (totals, _) = uniform_flow(&mut model);
    let (rho, d, h, g) = (1000.0, 0.05, 0.2, 9.8);
    let drag = 0.5 * 2.10 * rho * d * h;
    assert!(
        (totals.drag.x - drag).abs() < 1e-12 * drag,
        "{}",
        totals.drag.x
    );
    assert!((totals.buoyancy.z - rho * g * d * d * h).abs() < 1e-12);
    assert_eq!(totals.wet, 20);
    assert!((totals.mean_velocity().x - 1.0).abs() < 1e-15);
}

/// A member that moves with the flow feels no drag (relative velocity), unless the case asks
/// for the paper's absolute velocity.
#[test]
fn relative_velocity_switches_off_drag_on_a_piece_moving_with_the_flow() {
    let mut s = seg(0, 0, [0.5, 0.5, 0.0], [0.5, 0.5, 0.1], [1.0, 0.0, 0.0], 0);
    s.v1_m_s = [1.0, 0.0, 0.0];
    let samples = wet_samples([1.0, 0.0, 0.0], 10);
    for (extra, expect_drag) in [("", false), ("[coupling]\nrelative_velocity = false", true)] {
        let mut model = CouplingModel::new(&case(extra), 0.01);
        let mut points = Vec::new();
        model.plan(&[s], &mut points).unwrap();
        let (_, _, totals) = evaluate(&mut model, &samples).unwrap();
        assert_eq!(totals[0].drag.x > 0.0, expect_drag, "{extra}");
    }
}

/// Axial drag follows the fracture flag under the paper's default `after_fracture`.
#[test]
fn axial_drag_after_fracture_only() {
    let samples = wet_samples([0.0, 0.0, 1.0], 10);
    for (flags, expect) in [(0, false), (SEGMENT_MEMBER_FRACTURED, true)] {
        let mut model = CouplingModel::new(&case(""), 0.01);
        let mut points = Vec::new();
        let s = seg(0, 0, [0.5, 0.5, 0.0], [0.5, 0.5, 0.1], [0.0; 3], flags);
        model.plan(&[s], &mut points).unwrap();
        let (_, _, totals) = evaluate(&mut model, &samples).unwrap();
        assert_eq!(totals[0].drag.z > 0.0, expect);
    }
}

/// A NaN from the fluid is an error naming the sample, never a load.
#[test]
fn non_finite_samples_are_refused() {
    let mut model = CouplingModel::new(&case(""), 0.01);
    let mut points = Vec::new();
    let s = seg(0, 0, [0.5, 0.5, 0.0], [0.5, 0.5, 0.1], [0.0; 3], 0);
    model.plan(&[s], &mut points).unwrap();
    let mut samples = wet_samples([1.0, 0.0, 0.0], points.len());
    samples[3].velocity_m_s[1] = f64::NAN;
    let err = evaluate(&mut model, &samples).unwrap_err();
    assert!(
        matches!(err, CouplingError::Sample { index: 3, .. }),
        "{err}"
    );
}

/// `local_flow` upstream: the second window samples against the normal flow of the first.
#[test]
fn local_flow_upstream_follows_the_previous_window() {
    let mut model = CouplingModel::new(&case("[coupling]\nupstream = \"local_flow\""), 0.01);
    let s = seg(0, 0, [0.5, 0.5, 0.0], [0.5, 0.5, 0.1], [0.0; 3], 0);
    let mut points = Vec::new();
    model.plan(&[s], &mut points).unwrap();
    // first window: no memory yet, the fixed −x direction
    assert!((points[0].position_m[0] - 0.45).abs() < 1e-12);
    let samples = wet_samples([0.0, 2.0, 0.0], points.len());
    evaluate(&mut model, &samples).unwrap();
    model.plan(&[s], &mut points).unwrap();
    assert!((points[0].position_m[0] - 0.5).abs() < 1e-12);
    assert!((points[0].position_m[1] - 0.45).abs() < 1e-12);
}

/// The uniform-flow case of `uniform_flow_fixed_member_matches_closed_form` with the
/// undisturbed-velocity estimate: the sampled 1 m/s is what is left after the member's own
/// reactions slowed the stream, so the drag law sees more than 1 m/s and the drag rises above
/// the closed form of the sampled speed; the reactions stay exactly −drag. The size of the
/// rise is pinned between bounds derived from the model (docs/coupling.md): above 1 % (the
/// local term alone, ½ C_D D l · half the kernel chord, is several per cent per sub-member)
/// and below 50 % (a line source of this strength an upstream distance of one width away
/// disturbs by ½ C_D D/(2π D) ≈ 17 %, doubled by the floor image at most).
#[test]
fn undisturbed_estimate_raises_the_sampled_speed_and_keeps_reactions_exact() {
    let run = |extra: &str, spreading: Option<ReactionSpreading>| {
        let mut model = CouplingModel::new(&case(extra), 0.01);
        model.use_reaction_spreading(spreading.as_ref()).unwrap();
        let (totals, reactions) = uniform_flow(&mut model);
        (model.corrects_sampled_velocity(), totals, reactions)
    };
    let closed_form = 0.5 * 2.10 * 1000.0 * 0.05 * 0.2;
    const UNDISTURBED: &str = "[coupling]\nsampled_velocity = \"undisturbed\"";
    let (on, t, r) = run(UNDISTURBED, Some(wendland_spreading()));
    assert!(on);
    let rise = t.drag.x / closed_form - 1.0;
    assert!((0.01..0.5).contains(&rise), "drag rise {rise}");
    assert!((r + t.drag).norm() <= 1e-12 * t.drag.norm());
    assert!((t.mean_sampled_velocity().x - 1.0).abs() < 1e-15);
    // The drag is quadratic in the speed the law used.
    let u = t.mean_velocity().x;
    // The correction is along the stream (x) by the estimated self-slowing.
    assert!((u - 1.0 - t.mean_self_slowing()).abs() < 1e-12);
    assert!(
        u > 1.0 && (u * u / (1.0 + rise) - 1.0).abs() < 0.02,
        "u {u}"
    );
    // The paper's form (the default), a fluid whose flow the reactions do not change, and a
    // run without reactions use the sample as it is.
    for (extra, spreading) in [
        ("", Some(wendland_spreading())),
        (UNDISTURBED, Some(ReactionSpreading { kernel: None })),
        (
            "[coupling]\nreaction = false\nsampled_velocity = \"undisturbed\"",
            None,
        ),
    ] {
        let (on, t, _) = run(extra, spreading);
        assert!(!on, "{extra}");
        // Reported where a kernel is known (the paper's mode: the diagnostic of what the
        // sample lacks, a little smaller there as the drag is), NaN where there is none.
        let slowing = t.mean_self_slowing();
        if extra.is_empty() {
            assert!(slowing > 0.0 && slowing < u - 1.0, "{slowing}");
        } else if extra == UNDISTURBED {
            assert!(slowing.is_nan());
        }
        assert!(
            (t.drag.x - closed_form).abs() < 1e-12 * closed_form,
            "{extra}"
        );
    }
}

/// A fluid that does not declare its kernel cannot be corrected for: a clear error, unless the
/// case asks for the paper's form; a kernel that cannot be one is refused with the reason.
#[test]
fn undisturbed_estimate_needs_the_fluid_kernel() {
    let mut model = CouplingModel::new(
        &case("[coupling]\nsampled_velocity = \"undisturbed\""),
        0.01,
    );
    let err = model.use_reaction_spreading(None).unwrap_err();
    assert!(err.contains("sampled_velocity = \"paper\""), "{err}");
    // The default is the paper's form, which needs nothing from the fluid.
    let mut paper = CouplingModel::new(&case(""), 0.01);
    paper.use_reaction_spreading(None).unwrap();
    let bad = ReactionSpreading {
        kernel: Some(protocol::control::ReactionKernel {
            radius_m: 0.024,
            profile: vec![1.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        }),
    };
    let err = model.use_reaction_spreading(Some(&bad)).unwrap_err();
    assert!(err.contains("unusable reaction kernel"), "{err}");
    assert!(
        Case::parse(&format!(
            "{}\n[coupling]\nsampled_velocity = \"half\"",
            base_case()
        ))
        .is_err()
    );
}

/// Where the linear estimate has no fixed point (a drag so large that the member's own
/// reaction would stop the flow that brings it) the member keeps its sampled velocity for the
/// window, and the fallback is counted for `summary.json`.
#[test]
fn undisturbed_estimate_without_a_fixed_point_falls_back_to_the_sample() {
    let c = case(
        "[coupling]\nsampled_velocity = \"undisturbed\"\n\
         drag_coefficient = { attack_angle_deg = [0, 45], cd = [300, 300], reference = \"projected\" }",
    );
    let mut model = CouplingModel::new(&c, 0.01);
    model
        .use_reaction_spreading(Some(&wendland_spreading()))
        .unwrap();
    let (totals, reactions) = uniform_flow(&mut model);
    let closed_form = 0.5 * 300.0 * 1000.0 * 0.05 * 0.2;
    assert!(
        (totals.drag.x / closed_form - 1.0).abs() < 1e-12,
        "{}",
        totals.drag.x
    );
    assert_eq!(model.estimate_fallbacks(), 1);
    assert!(totals.mean_self_slowing().is_nan());
    assert!((reactions + totals.drag).norm() <= 1e-12 * closed_form);
}
