//! Fault injection for tests: `COSIM_FAULT=<kind>@<step>[,<kind>@<step>…]` in the environment
//! of a run makes one participant (or the coordinator) corrupt one value in window `<step>`, so
//! the tests can check that every failure mode ends in a clear stop naming the participant, the
//! quantity and the step, never a silent NaN.
//!
//! | kind | who corrupts | what |
//! |---|---|---|
//! | `sample_nan` | the fluid runtime | the x-velocity of the first sample it answers |
//! | `load_nan` | the coordinator | the x-force of the first point load it sends |
//! | `velocity_nan` | the fluid solver | the velocity of one particle before it advances |
//! | `no_heartbeat` | the participant runtimes | send no heartbeat, like participants of protocol minor < 2 (`@0`) |
//! | `slow_window` | the participant runtimes | take [`SLOW_WINDOW`] longer over window `<step>` (alive: the heartbeat goes on) |
//! | `slow_snapshots` | the participant runtimes | take [`SLOW_SNAPSHOT`] longer over every snapshot from window `<step>` on |
//!
//! Nothing reads the variable unless it is set; a malformed value is ignored with a warning on
//! standard error (it is a test switch, not an input).

/// What to corrupt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// A NaN in a fluid sample.
    SampleNan,
    /// A NaN in a point load.
    LoadNan,
    /// A NaN in a particle velocity.
    VelocityNan,
    /// No heartbeat.
    NoHeartbeat,
    /// One slow window.
    SlowWindow,
    /// Slow snapshots.
    SlowSnapshots,
}

/// How much longer a `slow_window` takes.
pub const SLOW_WINDOW: std::time::Duration = std::time::Duration::from_millis(2500);
/// How much longer each snapshot takes under `slow_snapshots`.
pub const SLOW_SNAPSHOT: std::time::Duration = std::time::Duration::from_millis(1500);

/// The environment variable.
pub const FAULT_ENV: &str = "COSIM_FAULT";

/// The faults requested in the environment, as (kind, window) pairs.
pub fn requested() -> Vec<(FaultKind, u64)> {
    let Ok(text) = std::env::var(FAULT_ENV) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for item in text.split(',').filter(|s| !s.trim().is_empty()) {
        let parsed = item.trim().split_once('@').and_then(|(k, s)| {
            let kind = match k {
                "sample_nan" => FaultKind::SampleNan,
                "load_nan" => FaultKind::LoadNan,
                "velocity_nan" => FaultKind::VelocityNan,
                "no_heartbeat" => FaultKind::NoHeartbeat,
                "slow_window" => FaultKind::SlowWindow,
                "slow_snapshots" => FaultKind::SlowSnapshots,
                _ => return None,
            };
            s.parse::<u64>().ok().map(|step| (kind, step))
        });
        match parsed {
            Some(f) => out.push(f),
            None => eprintln!("warning: {FAULT_ENV}: ignoring `{item}` (want <kind>@<step>)"),
        }
    }
    out
}

/// Whether `kind` is requested for window `step`.
pub fn armed(faults: &[(FaultKind, u64)], kind: FaultKind, step: u64) -> bool {
    faults.iter().any(|&(k, s)| k == kind && s == step)
}

/// Whether `kind` is requested for a window at or before `step`.
pub fn armed_from(faults: &[(FaultKind, u64)], kind: FaultKind, step: u64) -> bool {
    faults.iter().any(|&(k, s)| k == kind && s <= step)
}
