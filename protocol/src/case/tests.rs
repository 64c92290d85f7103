use super::*;

/// A fluid-only case with a surge-front and a displacement probe.
fn minimal() -> String {
    use crate::case_fixture::{fluid, run_and_tank};
    run_and_tank("[1, 1, 1]")
        + &fluid(Some("[0.5, 1, 0.2]"))
        + r#"
    [[probe]]
    name = "front"
    kind = "surge_front"
    [[probe]]
    name = "tip"
    kind = "displacement"
    member = "m"
    eta = 1.0
    component = "x"
"#
}

#[test]
fn minimal_case_parses_with_defaults() {
    let case = Case::parse(&minimal()).unwrap();
    assert_eq!(case.physics.gravity_m_s2, [0.0, 0.0, -9.8]);
    assert_eq!(case.coupling.lambda_inner, 0.9);
    assert_eq!(case.n_steps(), 100);
    assert_eq!(case.probes[0].kind, ProbeKind::SurgeFront);
    assert!(matches!(
        case.probes[1].kind,
        ProbeKind::Displacement {
            component: Component::X,
            ..
        }
    ));
}

#[test]
fn unknown_keys_are_named_with_their_path() {
    let text = minimal().replace("particle_diameter_m", "particle_diametr_m");
    let err = Case::parse(&text).unwrap_err().to_string();
    assert!(err.contains("fluid"), "{err}");
    assert!(err.contains("particle_diametr_m"), "{err}");
    let text = minimal().replace("eta = 1.0", "eta = 1.0\nspeed = 3");
    let err = Case::parse(&text).unwrap_err().to_string();
    assert!(err.contains("speed"), "{err}");
}

#[test]
fn wrong_types_are_named_with_their_path() {
    let text = minimal().replace("dt_s = 1e-3", "dt_s = \"fast\"");
    let err = Case::parse(&text).unwrap_err().to_string();
    assert!(err.contains("run.dt_s"), "{err}");
}

#[test]
fn load_factor_history_is_piecewise_linear_and_held_outside() {
    let load = PrescribedLoad {
        member: "m".into(),
        eta: 1.0,
        force_n: [1.0, 0.0, 0.0],
        time_s: vec![0.0, 1.0, 2.0],
        factor: vec![0.0, 1.0, 0.5],
    };
    assert_eq!(load.factor_at(-1.0), 0.0);
    assert!((load.factor_at(0.5) - 0.5).abs() < 1e-15);
    assert!((load.factor_at(1.5) - 0.75).abs() < 1e-15);
    assert_eq!(load.factor_at(3.0), 0.5);
}
