//! `coordinator`: run or check a coupled case. See `coordinator --help` and `docs/case-format.md`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "coordinator",
    version,
    about = "Unresolved fluid-structure coupling: ISPH fluid + ASI-Gauss beams over iceoryx2",
    long_about = "Runs a coupled case: starts the fluid and structure participants named by the \
case file, steps the serial staggered scheme with the paper's drag model, and writes \
summary.json, forces.csv, probes.csv, vtk/ and plots/ into the output folder.\n\n\
Exit codes: 0 completed (or valid), 1 the run failed, 2 invalid input (nothing started, \
nothing written), 130 interrupted."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case.
    Run {
        /// The case file (TOML).
        case: PathBuf,
        /// Output folder (created; must not hold a previous run unless --overwrite).
        #[arg(long)]
        out: PathBuf,
        /// Override a case key: --set run.dt_s=1e-3 (repeatable; arrays of tables by position or
        /// name: --set member.prism.drag_width_m=0.01).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Replace the outputs of a previous run in the output folder.
        #[arg(long)]
        overwrite: bool,
        /// Write a checkpoint every T seconds of simulated time (sets
        /// output.checkpoint_every_s; `coordinator resume` goes on from the newest).
        #[arg(long, value_name = "T")]
        checkpoint_every_s: Option<String>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Go on with a run that stopped (killed, crashed, failed) from its newest complete
    /// checkpoint, with the case it was started with; its CSV files go on from the
    /// checkpoint's rows, so the outputs equal those of a run that never stopped.
    Resume {
        /// The output folder of the run.
        out_dir: PathBuf,
        /// Start from the checkpoint before the newest (if the newest is damaged).
        #[arg(long)]
        from_previous: bool,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Run a case once per value of one key, then gather the results into `sweep.csv` and overlay
    /// plots (e.g. the paper's width study: --vary member.prism.drag_width_m=0.0005,0.001,0.05).
    Sweep {
        /// The case file (TOML).
        case: PathBuf,
        /// Output folder; each run goes into a numbered subfolder.
        #[arg(long)]
        out: PathBuf,
        /// The swept key and its values: KEY=V1,V2,...
        #[arg(long, value_name = "KEY=V1,V2,...")]
        vary: String,
        /// Override a case key in every run (as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Also plot and tabulate forces divided by the swept value (force per unit width).
        #[arg(long)]
        per_value: bool,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Plot time series from run outputs on one figure and print peak, time of peak and RMS
    /// differences against the first (e.g. unresolved against resolved force, the paper's Fig. 4).
    Compare {
        /// A series: LABEL=FILE:COLUMN (probes.csv) or LABEL=FILE:COLUMN:MEMBER (forces.csv);
        /// repeat; the first is the reference (unless --case-reference is given).
        #[arg(long = "series", value_name = "LABEL=FILE:COLUMN[:MEMBER]")]
        series: Vec<String>,
        /// The `[[output.reference]]` data a case gives for a probe (an experiment), drawn as
        /// markers and used as the reference of the differences.
        #[arg(long, value_name = "CASE:PROBE")]
        case_reference: Option<String>,
        /// The PNG to write.
        #[arg(long)]
        out: PathBuf,
        /// Plot title.
        #[arg(long, default_value = "")]
        title: String,
        /// y-axis label.
        #[arg(long, default_value = "value")]
        y_label: String,
        /// Centred moving-average window applied to every series, s (0 = none).
        #[arg(long, default_value_t = 0.0)]
        smooth_s: f64,
    },
    /// Run time against error: run a benchmark suite (cases/bench/*.toml), each point as its own
    /// run, and write bench.csv, log-log plots and (with --docs) the tables into the docs.
    Bench {
        /// The suite file (TOML).
        suite: PathBuf,
        /// Output folder (one subfolder per sweep and point).
        #[arg(long)]
        out: PathBuf,
        /// Quick mode (CI): the quick values and lines only, one run each; exit 1 if an error
        /// exceeds its bound.
        #[arg(long)]
        quick: bool,
        /// Runs per point; the median wall time is reported.
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Write the tables into the suite's doc file and the plots into its image folder.
        #[arg(long)]
        docs: bool,
        /// Run only this sweep (repeatable).
        #[arg(long = "only", value_name = "SWEEP")]
        only: Vec<String>,
        /// Run only the first K values of each sweep (they go from cheap to costly).
        #[arg(long, value_name = "K")]
        max_values: Option<usize>,
    },
    /// Check a case without running it.
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Override a case key (as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Run {
            case,
            out,
            overrides,
            overwrite,
            checkpoint_every_s,
            quiet,
        } => {
            let mut overrides = overrides;
            // As text: the case's own validation judges it, naming the key.
            if let Some(t) = checkpoint_every_s {
                overrides.push(format!("output.checkpoint_every_s={t}"));
            }
            coordinator::run_command(&case, &out, &overrides, overwrite, quiet)
        }
        Command::Resume {
            out_dir,
            from_previous,
            quiet,
        } => coordinator::resume_command(&out_dir, from_previous, quiet),
        Command::Sweep {
            case,
            out,
            vary,
            overrides,
            per_value,
            quiet,
        } => coordinator::sweep::sweep(&coordinator::sweep::SweepOptions {
            case: &case,
            out: &out,
            vary: &vary,
            overrides: &overrides,
            per_value,
            quiet,
        }),
        Command::Compare {
            series,
            case_reference,
            out,
            title,
            y_label,
            smooth_s,
        } => coordinator::compare::compare(&coordinator::compare::CompareOptions {
            series: &series,
            case_reference: case_reference.as_deref(),
            out: &out,
            title: &title,
            y_label: &y_label,
            smooth_s,
        }),
        Command::Bench {
            suite,
            out,
            quick,
            repeats,
            docs,
            only,
            max_values,
        } => coordinator::bench::bench(&coordinator::bench::BenchOptions {
            suite: &suite,
            out: &out,
            quick,
            repeats,
            docs,
            only: &only,
            max_values,
        }),
        Command::Check { case, overrides } => coordinator::check_command(&case, &overrides),
    };
    ExitCode::from(code)
}
