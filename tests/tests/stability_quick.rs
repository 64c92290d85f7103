//! The numerical stability stress suite (`cases/bench/stability.toml`) in its quick mode: the
//! fast scenarios (a stable and a refused time step for the fluid and for the structure, the
//! hydrostatic tank for 1 s, the violent
//! column, a dry member, a NaN injected into a sample, determinism, a floating log for 1 s, a
//! dam break from a jittered start, a piston wave maker within and far beyond the CFL limit)
//! each pass their criterion.
//! The long versions run with the command in the suite file; their table is docs/stability.md.

use integration_tests::{Csv, Scratch, bench};

#[test]
fn stability_quick_mode_passes_every_criterion() {
    let out = Scratch::new("stability-quick");
    let o = bench("stability.toml", out.path(), &["--quick"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| scenario"))
        .collect();
    assert_eq!(rows.len(), 14, "{stdout}");
    assert!(rows.iter().all(|r| r.ends_with("| yes |")), "{stdout}");
    // The refused time step names the limit, the injected NaN the participant and the step.
    assert!(
        stdout.contains("exceeds the cfl stability limit"),
        "{stdout}"
    );
    assert!(
        stdout.contains("the piston moves at up to 75.0000 m/s"),
        "{stdout}"
    );
    assert!(
        stdout.contains("fluid participant fluid-proc") && stdout.contains("at step 40"),
        "{stdout}"
    );
    let csv = Csv::read(&out.join("bench.csv"));
    assert!(csv.text("sweep").iter().any(|s| s == "determinism"));
}
