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
    let err = |text: String| Case::parse(&text).unwrap_err().to_string();
    let e = err(minimal().replace("particle_diameter_m", "particle_diametr_m"));
    assert!(
        e.starts_with("key `fluid.particle_diametr_m`: unknown key"),
        "{e}"
    );
    let e = err(minimal().replace("eta = 1.0", "eta = 1.0\nspeed = 3"));
    assert!(e.starts_with("key `probe[1].speed`: unknown key"), "{e}");
    // A kind without keys of its own refuses any.
    let e = err(minimal().replace("\"surge_front\"", "\"surge_front\"\npositon_m = 1"));
    assert!(
        e.starts_with("key `probe[0].positon_m`: unknown key"),
        "{e}"
    );
    let e = err(minimal() + "\n[extra]\nx = 1\n");
    assert!(e.starts_with("key `extra`: unknown key"), "{e}");
}

#[test]
fn missing_keys_and_probe_values_are_named() {
    let err = |text: String| Case::parse(&text).unwrap_err().to_string();
    let e = err(minimal().replace("particle_diameter_m = 0.01", ""));
    assert!(
        e.starts_with("key `fluid.particle_diameter_m`: required key"),
        "{e}"
    );
    let e = err(minimal().replace("eta = 1.0", ""));
    assert!(e.starts_with("key `probe[1].eta`: required key"), "{e}");
    let e = err(minimal().replace("eta = 1.0", "eta = \"end\""));
    assert!(e.starts_with("key `probe[1].eta`: invalid type"), "{e}");
    let e = err(minimal().replace("\"surge_front\"", "\"surge\""));
    assert!(
        e.starts_with("key `probe[0].kind`: unknown probe kind"),
        "{e}"
    );
    let e = err(minimal().replace("name = \"front\"", "name = 3"));
    assert!(e.starts_with("key `probe[0].name`: invalid type"), "{e}");
}

#[test]
fn non_finite_floats_are_refused_with_their_key() {
    let e = Case::parse(&minimal().replace("eta = 1.0", "eta = nan"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("key `probe[1].eta`: must be a finite number"),
        "{e}"
    );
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

#[test]
fn glob_patterns_match_names() {
    for (pattern, name, expected) in [
        ("*", "forest_r03_c07", true),
        ("*", "", true),
        ("forest_*", "forest_r03_c07", true),
        ("forest_*", "portal_c1", false),
        ("forest_r0?_c07", "forest_r03_c07", true),
        ("forest_r0?_c07", "forest_r13_c07", false),
        ("*_c07", "forest_r03_c07", true),
        ("*_c07", "forest_r03_c071", false),
        ("f*r*_c0*", "forest_r03_c07", true),
        ("prism", "prism", true),
        ("prism", "prism2", false),
        ("pr?sm", "prsm", false),
        ("a*b*c", "aXbYbZc", true),
        ("a*b*c", "aXbYbZ", false),
    ] {
        assert_eq!(glob_match(pattern, name), expected, "{pattern} on {name}");
    }
    let case = Case::parse(&minimal()).unwrap();
    assert_eq!(case.output.forces_members, ["*"]);
    assert!(case.output.writes_forces_of("anything"));
}

/// `[[fluid.wave_maker]]` (a table or a solitary wave) and the `water_level` probe parse; a
/// face that is not a side face, an unknown key and a gauge without its position are named.
#[test]
fn wave_makers_and_water_level_gauges_parse() {
    let text = minimal()
        + r#"
    [[fluid.wave_maker]]
    face = "x_min"
    time_s = [0.0, 1.0]
    displacement_m = [0.0, 0.1]
    [[fluid.wave_maker]]
    face = "y_max"
    solitary = { height_m = 0.02, depth_m = 0.1 }
    [[probe]]
    name = "gauge"
    kind = "water_level"
    position_m = [0.5, 0.25]
"#;
    let case = Case::parse(&text).unwrap();
    let w = &case.fluid.as_ref().unwrap().wave_makers;
    assert_eq!(w[0].face, TankFace::XMin);
    assert_eq!(w[0].displacement_m, vec![0.0, 0.1]);
    assert_eq!(w[1].face.index(), 3);
    let s = w[1].solitary.as_ref().unwrap();
    assert_eq!((s.height_m, s.depth_m, s.start_s), (0.02, 0.1, 0.0));
    assert_eq!(
        case.probes[2].kind,
        ProbeKind::WaterLevel {
            position_m: [0.5, 0.25]
        }
    );
    let err = |text: String| Case::parse(&text).unwrap_err().to_string();
    let e = err(text.replace("\"y_max\"", "\"z_min\""));
    assert!(e.contains("fluid.wave_maker[1].face"), "{e}");
    let e = err(text.replace("depth_m = 0.1 }", "depth_m = 0.1, period_s = 1 }"));
    assert!(e.contains("fluid.wave_maker[1].solitary.period_s"), "{e}");
    let e = err(text.replace("position_m = [0.5, 0.25]", ""));
    assert!(
        e.starts_with("key `probe[2].position_m`: required key"),
        "{e}"
    );
}
