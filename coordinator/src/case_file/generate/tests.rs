//! The expansion of `[[member_array]]` and `[[frame]]`: names, positions, staggered offsets,
//! the seeded jitter, and every refusal naming its key.

use std::path::Path;

use protocol::case::{Case, Member, Support};
use protocol::case_fixture::{WOOD, run_and_tank, wood_member};

use super::array::{normal_basis, normal_pair, tilt};
use super::overlap::{point_segment, segment_segment};
use crate::case_file::{CaseError, LoadedCase};

/// A 2 m × 2 m × 1 m tank with wood, and `rest`.
fn case_with(rest: &str) -> String {
    run_and_tank("[2, 2, 1]") + WOOD + rest
}

/// A 3 × 4 array of 0.3 m posts, 0.05 m square, 0.2 m apart in both directions.
const FOREST: &str = r#"
[[member_array]]
name = "forest"
origin_m = [0.5, 0.4, 0.0]
axis_m = [0.0, 0.0, 0.3]
rows = 3
columns = 4
row_spacing_m = [0.2, 0.0, 0.0]
column_spacing_m = [0.0, 0.2, 0.0]
member = { section = { width_m = 0.05, depth_m = 0.05 }, material = "wood", support_start = "fixed" }
"#;

/// A portal: two 0.5 m columns and a 0.6 m beam, fixed at the feet.
const PORTAL: &str = r#"
[[frame]]
name = "portal"
nodes = { a = [0.2, 1.5, 0.0], b = [0.2, 1.5, 0.5], c = [0.8, 1.5, 0.5], d = [0.8, 1.5, 0.0] }
member = { section = { width_m = 0.04, depth_m = 0.04 }, material = "wood", asi_members = 2 }
members = [
    { name = "left", from = "a", to = "b" },
    { name = "beam", from = "b", to = "c", orientation = [0.0, 0.0, 1.0] },
    { name = "right", from = "c", to = "d" },
]
supports = { a = "fixed", d = [true, true, true, false, false, false] }
joints = { b = "rigid" }
"#;

fn check(text: &str, set: &[&str]) -> Result<LoadedCase, Vec<CaseError>> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    crate::check_case(Path::new("case.toml"), text, &set)
}

fn ok(text: &str) -> LoadedCase {
    check(text, &[]).unwrap_or_else(|e| panic!("{e:#?}"))
}

/// The errors, which must include one at `key` whose reason contains `words`.
fn refused(text: &str, key: &str, words: &str) -> Vec<CaseError> {
    let errors = match check(text, &[]) {
        Ok(_) => panic!("accepted, expected `{key}`: {words}"),
        Err(e) => e,
    };
    assert!(
        errors
            .iter()
            .any(|e| e.key == key && e.reason.contains(words)),
        "expected key `{key}` with \"{words}\", got {errors:#?}"
    );
    errors
}

fn member<'a>(case: &'a Case, name: &str) -> &'a Member {
    &case.members[case
        .member_index(name)
        .unwrap_or_else(|| panic!("no member {name}"))]
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12)
}

#[test]
fn an_array_names_and_places_its_members_row_by_row() {
    let loaded = ok(&case_with(FOREST));
    let case = &loaded.case;
    assert_eq!(case.members.len(), 12);
    assert_eq!(case.members[0].name, "forest_r00_c00");
    assert_eq!(case.members[1].name, "forest_r00_c01");
    assert_eq!(case.members[4].name, "forest_r01_c00");
    assert_eq!(case.members[11].name, "forest_r02_c03");
    let m = member(case, "forest_r02_c03");
    assert!(close(m.start_m, [0.9, 1.0, 0.0]), "{:?}", m.start_m);
    assert!(close(m.end_m, [0.9, 1.0, 0.3]), "{:?}", m.end_m);
    // every key of the template reaches every member
    for m in &case.members {
        assert_eq!(m.section.width_m, 0.05);
        assert_eq!(m.material, "wood");
        assert_eq!(m.support_start, Support::Fixed);
        assert_eq!(m.support_end, Support::Free);
    }
    let [record] = loaded.generated.records.as_slice() else {
        panic!("{:?}", loaded.generated.records)
    };
    assert_eq!(
        (
            record.kind.as_str(),
            record.name.as_str(),
            record.key.as_str()
        ),
        ("member_array", "forest", "member_array[0]")
    );
    assert_eq!(record.members.len(), 12);
    assert_eq!(record.members[11], "forest_r02_c03");
}

#[test]
fn generated_members_follow_the_hand_written_ones_and_the_participants_see_only_members() {
    let text = case_with(
        &(wood_member("gate", "[1.8, 0.2, 0.0]", "[1.8, 0.2, 0.3]", (0.05, 0.05))
            + FOREST
            + PORTAL),
    );
    let loaded = ok(&text);
    let names: Vec<&str> = loaded
        .case
        .members
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(names.len(), 1 + 12 + 3);
    assert_eq!(names[0], "gate");
    assert_eq!(names[1], "forest_r00_c00");
    assert_eq!(&names[13..], ["portal_left", "portal_beam", "portal_right"]);
    // what the participants receive parses to the same case, with no generator left in it
    assert!(!loaded.merged.contains_key("member_array"));
    assert!(!loaded.merged.contains_key("frame"));
    assert_eq!(Case::parse(&loaded.merged_toml).unwrap(), loaded.case);
}

#[test]
fn staggered_rows_are_shifted_by_half_a_column_spacing() {
    let loaded = ok(&case_with(
        &FOREST.replace("columns = 4", "columns = 4\nlayout = \"staggered\""),
    ));
    let case = &loaded.case;
    for (name, y) in [
        ("forest_r00_c00", 0.4),
        ("forest_r01_c00", 0.5),
        ("forest_r01_c03", 1.1),
        ("forest_r02_c00", 0.4),
    ] {
        let m = member(case, name);
        assert!((m.start_m[1] - y).abs() < 1e-12, "{name}: {:?}", m.start_m);
    }
    assert!((member(case, "forest_r01_c00").start_m[0] - 0.7).abs() < 1e-12);
}

/// `jitter = { position_m, tilt_deg, seed }`: the same seed gives the same members, another
/// seed others; the offset is normal to the axis, the tilt keeps the length, and the two
/// jitters draw their numbers apart (one does not change when the other is set).
#[test]
fn jitter_is_reproducible_from_its_seed() {
    let big = FOREST
        .replace("rows = 3", "rows = 8")
        .replace("columns = 4", "columns = 8")
        .replace("[0.5, 0.4, 0.0]", "[0.1, 0.1, 0.0]");
    let with = |jitter: &str| {
        ok(&case_with(&format!("{big}jitter = {jitter}\n")))
            .case
            .members
    };
    let a = with("{ position_m = 0.01, tilt_deg = 3.0, seed = 7 }");
    let b = with("{ position_m = 0.01, tilt_deg = 3.0, seed = 7 }");
    let c = with("{ position_m = 0.01, tilt_deg = 3.0, seed = 8 }");
    let moved_only = with("{ position_m = 0.01, seed = 7 }");
    let tilted_only = with("{ tilt_deg = 3.0, seed = 7 }");
    let plain = ok(&case_with(&big)).case.members;
    assert_eq!(a, b, "same seed, same members");
    assert!(
        a.iter().zip(&c).all(|(x, y)| x.start_m != y.start_m),
        "another seed moves every member elsewhere"
    );
    for k in 0..a.len() {
        let (j, p) = (&a[k], &plain[k]);
        let offset: Vec<f64> = (0..3).map(|i| j.start_m[i] - p.start_m[i]).collect();
        assert!(offset[2].abs() < 1e-15, "moved along the axis: {offset:?}");
        assert!(offset[0].hypot(offset[1]) < 0.06, "5 σ: {offset:?}");
        let axis: Vec<f64> = (0..3).map(|i| j.end_m[i] - j.start_m[i]).collect();
        let len = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((len - 0.3).abs() < 1e-12, "length kept: {len}");
        // the position jitter alone moves the start the same way, the tilt alone turns the
        // axis the same way
        assert!(close(moved_only[k].start_m, j.start_m));
        let tilted_axis: Vec<f64> = (0..3)
            .map(|i| tilted_only[k].end_m[i] - tilted_only[k].start_m[i])
            .collect();
        assert!(
            (0..3).all(|i| (tilted_axis[i] - axis[i]).abs() < 1e-12),
            "{tilted_axis:?} {axis:?}"
        );
        assert!(close(tilted_only[k].start_m, p.start_m));
    }
    // Rayleigh-distributed tilt angle: mean σ √(π/2) = 3.76° for σ = 3°; over 64 members the
    // mean lies within 15 % (its standard error is 3.3 %).
    let mean_deg = a
        .iter()
        .map(|m| {
            ((m.end_m[2] - m.start_m[2]) / 0.3)
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees()
        })
        .sum::<f64>()
        / a.len() as f64;
    let expected = 3.0 * (std::f64::consts::PI / 2.0).sqrt();
    assert!(
        (mean_deg - expected).abs() < 0.15 * expected,
        "mean tilt {mean_deg}° against {expected}°"
    );
}

#[test]
fn the_random_numbers_are_standard_normal_and_the_basis_is_orthonormal() {
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::SeedableRng;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = 20_000;
    let (mut sum, mut sum2) = (0.0, 0.0);
    for _ in 0..n / 2 {
        let (a, b) = normal_pair(&mut rng);
        sum += a + b;
        sum2 += a * a + b * b;
    }
    let mean = sum / n as f64;
    let var = sum2 / n as f64 - mean * mean;
    assert!(mean.abs() < 0.03, "mean {mean}");
    assert!((var - 1.0).abs() < 0.04, "variance {var}");
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for axis in [[0.0, 0.0, 0.3], [1.0, 0.0, 0.0], [0.3, -0.2, 0.9]] {
        let (e1, e2) = normal_basis(axis);
        assert!(dot(e1, axis).abs() < 1e-12 && dot(e2, axis).abs() < 1e-12);
        assert!((dot(e1, e1) - 1.0).abs() < 1e-12 && (dot(e2, e2) - 1.0).abs() < 1e-12);
        assert!(dot(e1, e2).abs() < 1e-12);
        // a tilt of 10° about e1 turns the axis by 10°
        let turned = tilt(axis, e1, e2, 10f64.to_radians(), 0.0);
        let cos = dot(turned, axis) / dot(axis, axis);
        assert!((cos.acos().to_degrees() - 10.0).abs() < 1e-9);
    }
}

#[test]
fn a_frame_joins_its_members_at_the_nodes_and_supports_them_there() {
    let loaded = ok(&case_with(PORTAL));
    let case = &loaded.case;
    let left = member(case, "portal_left");
    let beam = member(case, "portal_beam");
    let right = member(case, "portal_right");
    assert_eq!(
        left.end_m, beam.start_m,
        "left column and beam share node b"
    );
    assert_eq!(
        beam.end_m, right.start_m,
        "beam and right column share node c"
    );
    assert_eq!(left.start_m, [0.2, 1.5, 0.0]);
    assert_eq!(right.end_m, [0.8, 1.5, 0.0]);
    assert_eq!(left.start_dofs(), [true; 6], "fixed at a");
    assert_eq!(right.end_dofs(), [true, true, true, false, false, false]);
    assert_eq!(left.end_dofs(), [false; 6]);
    // template keys reach every member, the entry's own keys replace them
    assert!(case.members.iter().all(|m| m.asi_members == Some(2)));
    assert_eq!(beam.orientation, [0.0, 0.0, 1.0]);
    assert_eq!(left.orientation, [1.0, 0.0, 0.0]);
    let record = &loaded.generated.records[0];
    assert_eq!(record.kind, "frame");
    assert_eq!(
        record.members,
        ["portal_left", "portal_beam", "portal_right"]
    );
}

#[test]
fn overrides_reach_generators_and_generated_members() {
    let text = case_with(FOREST);
    let loaded = check(
        &text,
        &[
            "member_array.forest.rows=2",
            "member.forest_r01_c02.drag_width_m=0.01",
        ],
    )
    .unwrap();
    assert_eq!(loaded.case.members.len(), 8);
    assert_eq!(
        member(&loaded.case, "forest_r01_c02").drag_width_m,
        Some(0.01)
    );
    assert_eq!(member(&loaded.case, "forest_r01_c01").drag_width_m, None);
}

#[test]
fn counts_and_spacings_are_refused_by_key() {
    let f = |from: &str, to: &str| case_with(&FOREST.replacen(from, to, 1));
    refused(
        &f("rows = 3", "rows = 0"),
        "member_array[0].rows",
        "at least 1",
    );
    refused(
        &f("columns = 4", "columns = 0"),
        "member_array[0].columns",
        "at least 1",
    );
    refused(
        &f("rows = 3", "rows = 1099511627776"),
        "member_array[0].rows",
        "more than the limit of 100000",
    );
    // 400 × 400: neither alone over the limit, the product is
    refused(
        &f("rows = 3", "rows = 400").replace("columns = 4", "columns = 400"),
        "member_array[0].rows",
        "member_array[0].rows × member_array[0].columns = 400 × 400",
    );
    refused(
        &f("row_spacing_m = [0.2, 0.0, 0.0]\n", ""),
        "member_array[0].row_spacing_m",
        "required key is missing (with rows = 3)",
    );
    refused(
        &f("[0.0, 0.2, 0.0]", "[0.0, 0.0, 0.0]"),
        "member_array[0].column_spacing_m",
        "non-zero vector",
    );
    refused(
        &f("rows = 3", "rows = -3"),
        "member_array[0].rows",
        "invalid value",
    );
    refused(
        &f("columns = 4", "columns = 4\nlayot = \"staggered\""),
        "member_array[0].layot",
        "unknown key",
    );
    refused(
        &f("columns = 4", "columns = 4\nlayout = \"hexagonal\""),
        "member_array[0].layout",
        "unknown variant",
    );
}

#[test]
fn members_outside_the_tank_name_the_keys_that_placed_them() {
    // the third row lands at x = 2.1 m, outside the 2 m tank; few lines for many members
    let errors = refused(
        &case_with(&FOREST.replace("[0.2, 0.0, 0.0]", "[0.8, 0.0, 0.0]")),
        "member_array[0].origin_m",
        "member `forest_r02_c00` point [2.1, 0.4, 0.0] is outside the tank",
    );
    assert!(
        errors[0]
            .reason
            .contains("2 × member_array[0].row_spacing_m"),
        "{}",
        errors[0]
    );
    let at_origin: Vec<&CaseError> = errors
        .iter()
        .filter(|e| e.key == "member_array[0].origin_m")
        .collect();
    assert_eq!(at_origin.len(), 4, "{errors:#?}");
    assert!(at_origin[3].reason.contains("and 1 more generated member"));
    refused(
        &case_with(&FOREST.replace("[0.0, 0.0, 0.3]", "[0.0, 0.0, 1.3]")),
        "member_array[0].axis_m",
        "is outside the tank",
    );
    refused(
        &case_with(&format!(
            "{FOREST}jitter = {{ position_m = 5.0, seed = 1 }}\n"
        )),
        "member_array[0].origin_m",
        "moved by member_array[0].jitter.position_m",
    );
}

#[test]
fn overlapping_and_coincident_members_are_refused() {
    // 0.05 m posts 0.03 m apart
    refused(
        &case_with(&FOREST.replace("[0.0, 0.2, 0.0]", "[0.0, 0.03, 0.0]")),
        "member_array[0].column_spacing_m",
        "they overlap",
    );
    refused(
        &case_with(&FOREST.replace("[0.2, 0.0, 0.0]", "[0.0, 0.03, 0.0]")),
        "member_array[0].row_spacing_m",
        "they overlap",
    );
    // row 1 column 0 starts where row 0 column 2 does
    refused(
        &case_with(&FOREST.replace("[0.2, 0.0, 0.0]", "[0.0, 0.4, 0.0]")),
        "member_array[0].row_spacing_m",
        "start at the same point",
    );
    // a second array on top of the first
    let twice = FOREST.to_string() + &FOREST.replace("\"forest\"", "\"grove\"");
    refused(&case_with(&twice), "member_array[1]", "they overlap");
    // frame members joined at their ends are not overlapping; members that run along each
    // other are
    ok(&case_with(PORTAL));
    refused(
        &case_with(&PORTAL.replace(
            "{ name = \"right\", from = \"c\", to = \"d\" },",
            "{ name = \"right\", from = \"c\", to = \"d\" },\n    { name = \"back\", from = \"c\", to = \"b\", orientation = [0.0, 0.0, 1.0] },",
        )),
        "frame[0].members[3]",
        "run along each other",
    );
    // a post standing under the portal's beam, its top at the beam's middle: they intersect
    let prop = r#"
[[member_array]]
name = "prop"
origin_m = [0.5, 1.5, 0.0]
axis_m = [0.0, 0.0, 0.49]
rows = 1
columns = 1
member = { section = { width_m = 0.04, depth_m = 0.04 }, material = "wood" }
"#;
    refused(
        &case_with(&format!("{PORTAL}{prop}")),
        "frame[0].members[1]",
        "they overlap",
    );
}

#[test]
fn frame_mistakes_are_refused_by_key() {
    let f = |from: &str, to: &str| case_with(&PORTAL.replacen(from, to, 1));
    refused(
        &f("to = \"d\"", "to = \"e\""),
        "frame[0].members[2].to",
        "no frame[0].nodes.e",
    );
    refused(
        &f("from = \"c\"", "from = \"d\""),
        "frame[0].members[2].to",
        "a member runs between two nodes",
    );
    refused(
        &f(
            "{ name = \"left\", from = \"a\", to = \"b\" }",
            "{ name = \"left\", to = \"b\" }",
        ),
        "frame[0].members[0].from",
        "required key is missing",
    );
    refused(
        &f("joints = { b = \"rigid\" }", "joints = { b = \"pinned\" }"),
        "frame[0].joints.b",
        "pinned joints are not supported yet",
    );
    refused(
        &f("supports = { a = \"fixed\"", "supports = { q = \"fixed\""),
        "frame[0].supports.q",
        "no frame[0].nodes.q",
    );
    refused(
        &f("asi_members = 2", "asi_members = 2, start_m = [0, 0, 0]"),
        "frame[0].member.start_m",
        "is not taken here",
    );
    refused(
        &f(
            ", orientation = [0.0, 0.0, 1.0]",
            ", support_end = \"fixed\"",
        ),
        "frame[0].members[1].support_end",
        "supports are given per node",
    );
    refused(
        &f("members = [", "zz = 1\nmembers = ["),
        "frame[0].zz",
        "unknown key",
    );
    let empty = "[[frame]]\nname = \"f\"\nnodes = { a = [0.1, 0.1, 0.0] }\nmembers = []\n";
    refused(&case_with(empty), "frame[0].members", "at least one member");
}

#[test]
fn member_keys_of_generated_members_are_named_where_they_were_written() {
    let f = |from: &str, to: &str| case_with(&FOREST.replacen(from, to, 1));
    refused(
        &f("width_m = 0.05", "width_m = -0.05"),
        "member_array[0].member.section.width_m",
        "must be a positive number",
    );
    refused(
        &f("material = \"wood\"", "material = \"oak\""),
        "member_array[0].member.material",
        "no [[material]] named `oak`",
    );
    refused(
        &f(
            "material = \"wood\"",
            "material = \"wood\", drag_widht_m = 0.01",
        ),
        "member_array[0].member.drag_widht_m",
        "unknown key",
    );
    refused(
        &f("material = \"wood\", ", ""),
        "member_array[0].member.material",
        "required key is missing from the template member_array[0].member",
    );
    refused(
        &f(
            "material = \"wood\"",
            "material = \"wood\", orientation = [0.0, 0.0, 1.0]",
        ),
        "member_array[0].member.orientation",
        "parallel to the member axis",
    );
    refused(
        &f(
            "material = \"wood\"",
            "material = \"wood\", end_m = [0, 0, 1]",
        ),
        "member_array[0].member.end_m",
        "is not taken here",
    );
    refused(
        &f("\"forest\"", "\"for,est\""),
        "member_array[0].name",
        "cannot name a member",
    );
    // a generated name that a hand-written member has
    refused(
        &case_with(
            &(wood_member(
                "forest_r01_c01",
                "[1.8, 0.2, 0.0]",
                "[1.8, 0.2, 0.3]",
                (0.05, 0.05),
            ) + FOREST),
        ),
        "member_array[0].name",
        "duplicate member name `forest_r01_c01`",
    );
    let p = |from: &str, to: &str| case_with(&PORTAL.replacen(from, to, 1));
    refused(
        &p(
            "orientation = [0.0, 0.0, 1.0]",
            "orientation = [1.0, 0.0, 0.0]",
        ),
        "frame[0].members[1].orientation",
        "parallel to the member axis",
    );
    refused(
        &p("width_m = 0.04", "width_m = 0.0"),
        "frame[0].member.section.width_m",
        "must be a positive number",
    );
    refused(
        &p("[0.2, 1.5, 0.5]", "[0.2, 2.5, 0.5]"),
        "frame[0].nodes.b",
        "outside the tank",
    );
    refused(
        &p("material = \"wood\", ", ""),
        "frame[0].member.material",
        "give frame[0].member.material (every member of the frame) or frame[0].members[0].material",
    );
    // a reference to a member that a generator does not make says what it makes
    let probe = "[[probe]]\nname = \"tip\"\nkind = \"displacement\"\nmember = \"portal_roof\"\neta = 1.0\ncomponent = \"x\"\n";
    refused(
        &case_with(&format!("{PORTAL}{probe}")),
        "probe[0].member",
        "(frame[0] `portal` makes portal_left, portal_beam, portal_right (frame[0].members has no entry for it))",
    );
    let probe = probe.replace("portal_roof", "forest_r03_c00");
    refused(
        &case_with(&format!("{FOREST}{probe}")),
        "probe[0].member",
        "(member_array[0] `forest` makes forest_r00_c00 … forest_r02_c03)",
    );
}

#[test]
fn a_generator_table_of_the_wrong_shape_is_named() {
    let text = "member_array = 3\n".to_string() + &run_and_tank("[2, 2, 1]") + WOOD;
    refused(&text, "member_array", "array of tables");
    let text = "frame = [1]\n".to_string() + &run_and_tank("[2, 2, 1]") + WOOD;
    refused(&text, "frame[0]", "invalid type");
}

/// A 60 × 60 grid (3600 members): no overlap found where there is none, in one sweep.
#[test]
fn a_large_grid_is_checked_without_false_overlaps() {
    let text = case_with(
        &FOREST
            .replace("rows = 3", "rows = 60")
            .replace("columns = 4", "columns = 60")
            .replace("[0.5, 0.4, 0.0]", "[0.05, 0.05, 0.0]")
            .replace("[0.2, 0.0, 0.0]", "[0.03, 0.0, 0.0]")
            .replace("[0.0, 0.2, 0.0]", "[0.0, 0.03, 0.0]")
            .replace(
                "width_m = 0.05, depth_m = 0.05",
                "width_m = 0.02, depth_m = 0.02",
            ),
    );
    let loaded = ok(&text);
    assert_eq!(loaded.case.members.len(), 3600);
    assert_eq!(loaded.case.members[3599].name, "forest_r59_c59");
}

#[test]
fn segment_distances() {
    let d = segment_segment;
    // crossing at right angles 0.1 apart
    let e = d(
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, -1.0, 0.1],
        [0.5, 1.0, 0.1],
    );
    assert!((e - 0.1).abs() < 1e-12, "{e}");
    // parallel, overlapping in extent, 0.2 apart
    let e = d(
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, 0.2, 0.0],
        [1.5, 0.2, 0.0],
    );
    assert!((e - 0.2).abs() < 1e-12, "{e}");
    // collinear with a gap of 0.5
    let e = d(
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.5, 0.0, 0.0],
        [2.5, 0.0, 0.0],
    );
    assert!((e - 0.5).abs() < 1e-12, "{e}");
    // end to end, skew
    let e = d(
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.3, 0.4, 1.0],
        [1.0, 1.0, 2.0],
    );
    assert!((e - 0.5).abs() < 1e-12, "{e}");
    let e = point_segment([0.5, 0.3, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    assert!((e - 0.3).abs() < 1e-12, "{e}");
    let e = point_segment([2.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    assert!((e - 1.0).abs() < 1e-12, "{e}");
}

#[test]
fn forces_members_must_match_a_member() {
    let text = case_with(&format!(
        "{FOREST}[output]\nforces_members = [\"forest_r0?_c00\", \"trees*\"]\n"
    ));
    refused(&text, "output.forces_members[1]", "matches no member");
    let text = case_with(&format!(
        "{FOREST}[output]\nforces_members = [\"forest_r01_*\"]\n"
    ));
    let loaded = ok(&text);
    let members = crate::output::MemberOutputs::of(&loaded.case);
    let written: Vec<&str> = members
        .names
        .iter()
        .zip(&members.written)
        .filter(|(_, w)| **w)
        .map(|(n, _)| n.as_str())
        .collect();
    assert_eq!(
        written,
        [
            "forest_r01_c00",
            "forest_r01_c01",
            "forest_r01_c02",
            "forest_r01_c03"
        ]
    );
}
