//! When a wait for a participant ends the run as hung, besides the fixed `run.step_timeout_s`:
//! the hang rule, which follows the run (docs/protocol.md, "Deadlines").
//!
//! - A participant the coordinator has heard beat (protocol minor 2) is hung once it has been
//!   silent, no heartbeat and no message, for `run.hang_floor_s`, in any wait. The length of a
//!   window does not matter: a 10⁷-particle step that takes minutes beats all along, a stopped
//!   process falls silent at once.
//! - A participant without heartbeat is hung when the window in progress has run longer than
//!   `run.hang_factor` × the slowest window of the same kind so far, and longer than
//!   `run.hang_floor_s`. Windows with a snapshot are one kind, the others another: the first
//!   window of a kind, and the first `run.hang_after_windows` windows, are bounded by the step
//!   timeout only.

use std::time::{Duration, Instant};

use protocol::case::RunSection;

/// The hang rule's settings (`[run]`).
#[derive(Debug, Clone, Copy)]
pub struct HangRule {
    /// `hang_factor`.
    pub factor: f64,
    /// `hang_floor_s`.
    pub floor: Duration,
    /// `hang_after_windows`.
    pub after_windows: u64,
}

impl HangRule {
    /// The rule of a case.
    pub fn of(run: &RunSection) -> HangRule {
        HangRule {
            factor: run.hang_factor,
            floor: Duration::from_secs_f64(run.hang_floor_s),
            after_windows: run.hang_after_windows,
        }
    }
}

/// Which windows are compared with each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindowKind {
    /// A window without outputs from the participants beyond their reports.
    Plain = 0,
    /// A window that ends with a snapshot of every participant.
    Snapshot = 1,
}

/// The window in progress.
#[derive(Debug, Clone, Copy)]
struct Current {
    n: u64,
    start: Instant,
    kind: WindowKind,
}

/// The pace of the run: the slowest window of each kind so far and the window in progress.
#[derive(Debug, Clone)]
pub struct Pace {
    rule: HangRule,
    slowest: [Option<Duration>; 2],
    current: Option<Current>,
}

/// Why a participant without heartbeat is taken for hung.
#[derive(Debug, Clone, Copy)]
pub struct Overdue {
    /// What it was allowed.
    pub limit: Duration,
    /// The slowest window of its kind before it.
    pub slowest: Duration,
    /// The factor.
    pub factor: f64,
}

impl Pace {
    /// No window yet.
    pub fn new(rule: HangRule) -> Pace {
        Pace {
            rule,
            slowest: [None; 2],
            current: None,
        }
    }

    /// The settings.
    pub fn rule(&self) -> &HangRule {
        &self.rule
    }

    /// Window `n` of `kind` starts now.
    pub fn begin(&mut self, n: u64, kind: WindowKind) {
        self.current = Some(Current {
            n,
            start: Instant::now(),
            kind,
        });
    }

    /// The window in progress is over: its time counts towards the slowest of its kind.
    pub fn end(&mut self) {
        if let Some(c) = self.current.take() {
            let took = c.start.elapsed();
            let slot = &mut self.slowest[c.kind as usize];
            *slot = Some(slot.map_or(took, |s| s.max(took)));
        }
    }

    /// The coordinator itself did not run for `gap` (stopped, or starved of CPU): that time
    /// counts against nobody.
    pub fn forgive(&mut self, gap: Duration) {
        if let Some(c) = &mut self.current {
            c.start += gap;
        }
    }

    /// When the window in progress is overdue for a participant without heartbeat, and why;
    /// `None` outside the window loop, in the first windows, and in the first window of a kind.
    pub fn overdue_at(&self) -> Option<(Instant, Overdue)> {
        let c = self.current?;
        if c.n < self.rule.after_windows {
            return None;
        }
        let slowest = self.slowest[c.kind as usize]?;
        let limit = slowest.mul_f64(self.rule.factor).max(self.rule.floor);
        Some((
            c.start + limit,
            Overdue {
                limit,
                slowest,
                factor: self.rule.factor,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule() -> HangRule {
        HangRule {
            factor: 10.0,
            floor: Duration::from_secs(5),
            after_windows: 2,
        }
    }

    #[test]
    fn the_first_windows_and_the_first_of_a_kind_are_not_judged() {
        let mut pace = Pace::new(rule());
        assert!(pace.overdue_at().is_none(), "outside the loop");
        for n in 0..2 {
            pace.begin(n, WindowKind::Plain);
            assert!(pace.overdue_at().is_none(), "window {n}");
            pace.end();
        }
        pace.begin(2, WindowKind::Snapshot);
        assert!(pace.overdue_at().is_none(), "first snapshot window");
        pace.end();
        pace.begin(3, WindowKind::Plain);
        let (at, why) = pace.overdue_at().expect("judged");
        assert_eq!(why.limit, Duration::from_secs(5), "the floor");
        assert!(at > Instant::now() + Duration::from_secs(4));
        pace.end();
        assert!(pace.overdue_at().is_none(), "between windows");
    }

    #[test]
    fn the_limit_is_the_factor_times_the_slowest_of_the_kind() {
        let mut pace = Pace::new(rule());
        pace.slowest = [Some(Duration::from_secs(1)), Some(Duration::from_secs(3))];
        pace.begin(7, WindowKind::Plain);
        assert_eq!(pace.overdue_at().unwrap().1.limit, Duration::from_secs(10));
        pace.begin(8, WindowKind::Snapshot);
        let (at, why) = pace.overdue_at().unwrap();
        assert_eq!(why.limit, Duration::from_secs(30));
        pace.forgive(Duration::from_secs(60));
        assert_eq!(pace.overdue_at().unwrap().0, at + Duration::from_secs(60));
    }
}
