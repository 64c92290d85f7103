//! The run-time-against-error harness (`coordinator bench`) in its quick mode: every sweep of
//! `cases/bench/accuracy_cost.toml` that has quick values runs one small point, and each error
//! stays under the sweep's bound (the bounds are stated with their reasons in the suite file).

use integration_tests::{Csv, Scratch, bench};

#[test]
fn bench_quick_mode_runs_every_sweep_within_its_bounds() {
    let out = Scratch::new("bench-quick");
    let o = bench("accuracy_cost.toml", out.path(), &["--quick"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let csv = Csv::read(&out.join("bench.csv"));
    let sweeps = csv.text("sweep");
    for name in [
        "fluid_front",
        "fluid_hydrostatic",
        "structure_deflection",
        "structure_frequency",
        "coupled_uniform_flow",
    ] {
        assert!(
            sweeps.iter().any(|s| s == name),
            "{name} missing: {sweeps:?}"
        );
    }
    let (errors, bounds) = (csv.numbers("error"), csv.numbers("bound"));
    for ((s, e), b) in sweeps.iter().zip(&errors).zip(&bounds) {
        assert!(e.is_finite() && e <= b, "{s}: error {e} > bound {b}");
    }
    for (s, rss) in sweeps.iter().zip(csv.numbers("peak_rss_mib")) {
        assert!(rss > 1.0, "{s}: peak memory {rss} MiB not measured");
    }
    assert!(out.join("fluid_front.png").exists());
}

/// A misspelt sweep name or an invalid override in the suite is refused before anything runs.
#[test]
fn bench_refuses_an_unknown_sweep() {
    let out = Scratch::new("bench-bad");
    let o = bench(
        "accuracy_cost.toml",
        out.path(),
        &["--quick", "--only", "fluid_frnt"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no sweep named `fluid_frnt`"));
    assert!(!out.join("bench.csv").exists());
}
