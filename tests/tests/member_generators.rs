//! Member generators end to end (`cases/member_array_demo`: a staggered 3 × 4 `[[member_array]]`
//! of posts and a three-member `[[frame]]`, `prescribed-flow` and `structure-proc`): the
//! generated members run like hand-written ones, are named in `forces.csv` and `summary.json`,
//! and `output.forces_members` selects the rows of `forces.csv` while `coupling.csv` keeps the
//! total over every member.

use std::collections::BTreeMap;

use integration_tests::{Csv, Scratch, case, run_ok, summary};

/// Windows of the runs here (`run.end_time_s` = 0.01 s at 1 ms).
const STEPS: usize = 10;

/// Rows of `forces.csv` per member name.
fn rows_per_member(forces: &Csv) -> BTreeMap<String, usize> {
    let mut count = BTreeMap::new();
    for name in forces.text("member") {
        *count.entry(name).or_insert(0) += 1;
    }
    count
}

#[test]
fn generated_members_are_named_in_forces_and_summary() {
    let out = Scratch::new("member-gen");
    run_ok(
        &case("member_array_demo"),
        out.path(),
        &["run.end_time_s=0.01"],
    );
    // The case keeps the rows of the middle row of posts and of the portal.
    let forces = Csv::read(&out.join("forces.csv"));
    let expected: BTreeMap<String, usize> = [
        "forest_r01_c00",
        "forest_r01_c01",
        "forest_r01_c02",
        "forest_r01_c03",
        "portal_beam",
        "portal_left",
        "portal_right",
    ]
    .iter()
    .map(|n| (n.to_string(), STEPS))
    .collect();
    assert_eq!(rows_per_member(&forces), expected);
    // Each wet post carries about ½ C_D ρ U² D h = 6.3 N; the dry beam nothing.
    let fx = forces.numbers("fx_n");
    for (name, f) in forces.text("member").iter().zip(&fx) {
        match name.as_str() {
            "portal_beam" => assert_eq!(*f, 0.0, "the beam is not coupled"),
            n if n.starts_with("forest") => assert!((5.5..7.5).contains(f), "{n}: {f} N"),
            n => assert!((7.0..10.0).contains(f), "{n}: {f} N"),
        }
    }
    let s = summary(out.path());
    assert_eq!(s["status"], "completed");
    let generated = s["generated_members"]
        .as_array()
        .expect("generated_members");
    assert_eq!(generated.len(), 2, "{generated:?}");
    assert_eq!(generated[0]["kind"], "member_array");
    assert_eq!(generated[0]["name"], "forest");
    assert_eq!(generated[0]["key"], "member_array[0]");
    let forest: Vec<&str> = generated[0]["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(forest.len(), 12);
    assert_eq!(forest[0], "forest_r00_c00");
    assert_eq!(forest[11], "forest_r02_c03");
    assert_eq!(generated[1]["kind"], "frame");
    assert_eq!(
        generated[1]["members"],
        serde_json::json!(["portal_left", "portal_beam", "portal_right"])
    );
    // the exact case used holds the expanded members and no generator
    let members = s["case"]["member"].as_array().expect("case.member");
    assert_eq!(members.len(), 15);
    assert_eq!(members[4]["name"], "forest_r01_c00");
    assert!(s["case"].get("member_array").is_none() && s["case"].get("frame").is_none());
    // The portal is one structure: its corners are shared nodes. 12 posts of 2 ASI-Gauss
    // members (4 elements, 5 nodes) and 3 frame members of 4 elements with 3 inner nodes each
    // and 4 corner nodes: 60 + 13 = 73 nodes (75 if the corners were not joined).
    assert_eq!(s["counts"]["elements"], 60, "{}", s["counts"]);
    assert_eq!(s["counts"]["nodes"], 73, "{}", s["counts"]);
    // a displacement probe of a generated member
    let probes = Csv::read(&out.join("probes.csv"));
    let tip = probes.numbers("post_tip_x");
    assert!(tip[STEPS] > 0.0, "the post bends downstream: {tip:?}");
    assert!(out.join("plots/forces_x.png").exists());
}

/// `output.forces_members = ["*"]` writes a row per member and window, and Σ fx over those
/// rows is the total `coupling.csv` gives; a narrower selection keeps the same total.
#[test]
fn forces_members_selects_the_rows_and_the_total_covers_every_member() {
    let all = Scratch::new("member-gen-all");
    run_ok(
        &case("member_array_demo"),
        all.path(),
        &["run.end_time_s=0.01", "output.forces_members=[\"*\"]"],
    );
    let forces = Csv::read(&all.join("forces.csv"));
    let rows = rows_per_member(&forces);
    assert_eq!(rows.len(), 15);
    assert!(rows.values().all(|n| *n == STEPS), "{rows:?}");
    let coupling = Csv::read(&all.join("coupling.csv"));
    let total = coupling.numbers("fx_n");
    assert_eq!(total.len(), STEPS);
    let times = forces.numbers("time_s");
    let fx = forces.numbers("fx_n");
    for (k, t) in coupling.numbers("time_s").iter().enumerate() {
        let sum: f64 = times
            .iter()
            .zip(&fx)
            .filter(|(tr, _)| *tr == t)
            .map(|(_, f)| f)
            .sum();
        assert!(
            (sum - total[k]).abs() <= 1e-12 * total[k].abs(),
            "t = {t}: Σ fx {sum} against the total {}",
            total[k]
        );
    }

    let one = Scratch::new("member-gen-one");
    run_ok(
        &case("member_array_demo"),
        one.path(),
        &[
            "run.end_time_s=0.01",
            "output.forces_members=[\"portal_l*\"]",
        ],
    );
    let forces = Csv::read(&one.join("forces.csv"));
    assert_eq!(
        rows_per_member(&forces),
        BTreeMap::from([("portal_left".to_string(), STEPS)])
    );
    let narrow = Csv::read(&one.join("coupling.csv")).numbers("fx_n");
    for (a, b) in total.iter().zip(&narrow) {
        assert!((a - b).abs() <= 1e-9 * a.abs(), "{a} against {b}");
    }
}
