//! Coordinator overhead per window (exchange + coupling model) with the reference participants,
//! for 1 000 and 10 000 sub-members. Real processes, real iceoryx2 shared memory.
//!
//! Run: `cargo bench -p coordinator --bench coupling_overhead` (builds the release binaries
//! first). Prints a table and rewrites the marked section of `docs/benchmarks.md`.
//!
//! Each configuration runs `REPEATS` times in this one invocation; the table gives the median.
//! The "in-process" column times `CouplingModel::plan` + `evaluate` alone on the same geometry,
//! so the difference to the run's coupling column is measurement noise, and the exchange column
//! is what crossing process boundaries costs.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use coordinator::coupling::{CouplingModel, MemberTotals};
use protocol::case::Case;
use protocol::wire::{ElementSegment, Sample};

const REPEATS: usize = 3;
const STEPS: usize = 400;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// A case with `members` vertical members of 0.5 m at d = 5 mm: 100 sub-members each.
fn case_text(members: usize) -> String {
    let mut s = format!(
        r#"title = "coupling overhead benchmark, {members} members"
[run]
dt_s = 1.0e-3
end_time_s = {end}
[tank]
min_m = [0.0, 0.0, 0.0]
max_m = [10.0, 10.0, 1.0]
[fluid]
solver = "prescribed-flow"
particle_diameter_m = 0.005
[fluid.options]
velocity_m_s = [1.0, 0.2, 0.0]
surface_height_m = 0.3
surface_ramp = true
[structure]
solver = "rigid-structure"
[output]
vtk_interval_s = 0.0
plots = false
[[material]]
name = "m"
youngs_modulus_pa = 1.0e9
poisson_ratio = 0.3
density_kg_m3 = 500.0
"#,
        end = STEPS as f64 * 1e-3
    );
    for i in 0..members {
        let (x, y) = (0.2 + 0.3 * (i % 30) as f64, 0.2 + 0.3 * (i / 30) as f64);
        s.push_str(&format!(
            "[[member]]\nname = \"m{i}\"\nstart_m = [{x}, {y}, 0.0]\nend_m = [{x}, {y}, 0.5]\nsection = {{ width_m = 0.05, depth_m = 0.05 }}\nmaterial = \"m\"\n"
        ));
    }
    s
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times plan + evaluate in-process on the same geometry, µs per window.
fn in_process(case: &Case) -> f64 {
    let mut model = CouplingModel::new(case, 0.005);
    let segments: Vec<ElementSegment> = case
        .members
        .iter()
        .enumerate()
        .map(|(i, m)| ElementSegment {
            element_id: i as u64,
            member_index: i as u64,
            flags: 0,
            x0_m: m.start_m,
            x1_m: m.end_m,
            v0_m_s: [0.0; 3],
            v1_m_s: [0.0; 3],
            section_axis_x: [1.0, 0.0, 0.0],
            section_size_m: [0.05, 0.05],
        })
        .collect();
    let (mut points, mut loads, mut reactions) = (Vec::new(), Vec::new(), Vec::new());
    let mut totals = vec![MemberTotals::default(); case.members.len()];
    let mut samples = Vec::new();
    let rounds = 200;
    let t = Instant::now();
    for _ in 0..rounds {
        model.plan(&segments, &mut points).unwrap();
        samples.clear();
        samples.extend(points.iter().map(|p| Sample {
            velocity_m_s: [1.0, 0.2, 0.0],
            lambda_min: (0.5 + (0.3 - p.position_m[2]) / 0.005).clamp(0.0, 1.0),
            n_neighbours: 0,
            induced_velocity_m_s: [0.0; 3],
        }));
        totals.iter_mut().for_each(|t| *t = MemberTotals::default());
        model
            .evaluate(&samples, &mut loads, &mut reactions, &mut totals)
            .unwrap();
    }
    t.elapsed().as_secs_f64() / rounds as f64 * 1e6
}

fn main() {
    let status = Command::new(env!("CARGO"))
        .current_dir(root())
        .args(["build", "--release", "--bins", "--workspace", "--quiet"])
        .status()
        .expect("cargo build");
    assert!(status.success());
    let coordinator = root().join("target/release/coordinator");
    let scratch = std::env::temp_dir().join(format!("cosim-bench-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let mut rows = Vec::new();
    for members in [10usize, 100] {
        let text = case_text(members);
        let case = Case::parse(&text).unwrap();
        let path = scratch.join(format!("case{members}.toml"));
        std::fs::write(&path, &text).unwrap();
        let (mut coupling, mut exchange, mut wall) = (Vec::new(), Vec::new(), Vec::new());
        let mut subs = 0;
        for r in 0..REPEATS {
            let out = scratch.join(format!("out{members}-{r}"));
            let o = Command::new(&coordinator)
                .args([
                    "run",
                    path.to_str().unwrap(),
                    "--quiet",
                    "--out",
                    out.to_str().unwrap(),
                ])
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let s: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            let steps = s["steps"].as_f64().unwrap();
            coupling.push(s["timings_s"]["coupling"].as_f64().unwrap() / steps * 1e6);
            exchange.push(s["timings_s"]["exchange"].as_f64().unwrap() / steps * 1e6);
            wall.push(
                (s["wall_time_s"].as_f64().unwrap() - s["timings_s"]["startup"].as_f64().unwrap())
                    / steps
                    * 1e6,
            );
            subs = s["counts"]["sub_members_max"].as_u64().unwrap();
        }
        let inproc = median((0..REPEATS).map(|_| in_process(&case)).collect());
        rows.push((
            subs,
            median(coupling),
            median(exchange),
            median(wall),
            inproc,
        ));
    }
    let base = rows[0].1 + rows[0].2;
    let mut table = String::from(
        "| sub-members | coupling model (µs/window) | exchange (µs/window) | coupling + exchange (µs/window) | ratio to 1 000 | window wall time (µs) | coupling model in-process (µs) |\n|---|---|---|---|---|---|---|\n",
    );
    for (subs, c, e, w, i) in &rows {
        table.push_str(&format!(
            "| {subs} | {c:.1} | {e:.1} | {:.1} | {:.2} | {w:.1} | {i:.1} |\n",
            c + e,
            (c + e) / base
        ));
    }
    println!("{table}");
    let doc = root().join("docs/benchmarks.md");
    let body = format!(
        "Median of {REPEATS} runs of {STEPS} windows each, measured by `cargo bench -p coordinator --bench coupling_overhead` on {}.\n\n{table}",
        coordinator::bench::report::cpu()
    );
    match coordinator::bench::markdown::replace_section(
        &doc,
        "coupling-overhead",
        "Coupling overhead",
        &body,
    ) {
        Ok(()) => println!("updated {}", doc.display()),
        Err(e) => eprintln!("error: {e}"),
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
