//! The `patwin` command line.

use clap::{Parser, Subcommand};

pub mod analyze;
pub mod bench;
pub mod check;
pub mod figures;
pub mod impact;
pub mod inspect;
pub mod plot;
pub mod run;
pub mod sweep;
pub mod verify;

/// Digital twin of a MOTOMAN YR-UPJ3 arm for periodic/aperiodic motion control.
#[derive(Debug, Parser)]
#[command(name = "patwin", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands of `patwin`.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario headless and record it as MCAP; exit 0 when it passes as an experiment,
    /// 2 when its verdict fails, 3 on an unexpected protective stop, 1 on an error.
    Run(run::RunArgs),
    /// A scenario's first contact as an impact: peak force and duration against ISO/TS 15066's
    /// two-body model v sqrt(mu k), with the robot's effective mass from the twin's model; exit
    /// 0 within the body region's transient limit, 2 above it or without contact.
    Impact(impact::ImpactArgs),
    /// Validate scenarios and the robot files they name, without running.
    Check(check::CheckArgs),
    /// Frequency responses: the PASF (analytic and measured) and the complementary sensitivity
    /// (analytic, and measured on the twin).
    Analyze {
        #[command(subcommand)]
        cmd: Box<analyze::AnalyzeCommand>,
    },
    /// Cost of one 10 kHz tick: physics, control, recording; real-time factor.
    Bench(bench::BenchArgs),
    /// The robot model as the twin sees it: joints, limits, motors, friction, armature, masses;
    /// at a posture the tool pose, gravity torques and mass-matrix diagonal.
    Inspect(inspect::InspectArgs),
    /// The paper's nine experiments in parallel, every objective graded from the twin's truth
    /// against its fixed limit, stops, saturation and re-contacts counted: one table, exit 2 if
    /// any experiment fails.
    Verify(verify::VerifyArgs),
    /// Many runs of a scenario over axes of its fields, on every core or as a Slurm job
    /// array's shards; `sweep collect` merges the shards, `sweep plot` draws the results.
    Sweep(sweep::SweepArgs),
    /// PNG figures of a recording in the style of the paper's Fig. 9 and 10.
    Plot(plot::PlotArgs),
    /// The paper's analysis figures (Fig. 3, 4, 5, 7) from patwin's own code, PNG + CSV.
    Figures(figures::FiguresArgs),
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    // A usage error is an error (exit 1), so that exit 2 means only a failed verdict.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 1 } else { 0 };
        }
    };
    let result: anyhow::Result<i32> = match cli.command {
        Command::Inspect(a) => inspect::run(a),
        Command::Run(a) => run::run(a),
        Command::Impact(a) => impact::run(a),
        Command::Check(a) => check::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Analyze { cmd } => analyze::run(*cmd),
        Command::Plot(a) => plot::run(a),
        Command::Figures(a) => figures::run(a),
        Command::Verify(a) => verify::run(a),
        Command::Sweep(a) => sweep::run(a),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            1
        }
    }
}
