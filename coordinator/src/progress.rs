//! Progress: a bar with ETA on a terminal, plain periodic lines otherwise (logs, CI).

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// How often plain progress lines are printed.
const LINE_EVERY: Duration = Duration::from_secs(10);

/// Reports progress of the windows.
pub enum Progress {
    /// A terminal bar.
    Bar(ProgressBar),
    /// Plain lines to standard error.
    Lines {
        /// Total windows.
        total: u64,
        /// Windows done before this process started (a resumed run).
        first: u64,
        /// Start of the run.
        started: Instant,
        /// Last line printed.
        last: Instant,
    },
    /// Nothing.
    Quiet,
}

impl Progress {
    /// A bar if standard error is a terminal, plain lines otherwise; nothing if `quiet`. `first`
    /// windows are done already (a resumed run; the ETA counts from there).
    pub fn new(total: u64, first: u64, quiet: bool) -> Progress {
        if quiet {
            return Progress::Quiet;
        }
        if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            let style = ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps  t = {msg}  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar.set_position(first);
            bar.reset_eta();
            Progress::Bar(bar)
        } else {
            let now = Instant::now();
            Progress::Lines {
                total,
                first,
                started: now,
                last: now,
            }
        }
    }

    /// Reports that `done` windows are complete at simulated time `t`.
    pub fn update(&mut self, done: u64, t: f64) {
        match self {
            Progress::Bar(bar) => {
                bar.set_position(done);
                bar.set_message(format!("{t:.4} s"));
            }
            Progress::Lines {
                total,
                first,
                started,
                last,
            } => {
                let now = Instant::now();
                if now.duration_since(*last) >= LINE_EVERY || done == *total {
                    *last = now;
                    let elapsed = now.duration_since(*started).as_secs_f64();
                    let eta = if done > *first {
                        elapsed * (*total - done) as f64 / (done - *first) as f64
                    } else {
                        f64::NAN
                    };
                    eprintln!(
                        "step {done}/{total} ({:.0} %)  t = {t:.4} s  elapsed {elapsed:.0} s  ETA {eta:.0} s",
                        100.0 * done as f64 / (*total).max(1) as f64
                    );
                }
            }
            Progress::Quiet => {}
        }
    }

    /// Ends the bar.
    pub fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}
