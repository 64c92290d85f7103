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
}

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
