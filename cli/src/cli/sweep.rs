//! `patwin sweep`: many runs of a scenario over axes of its fields, on every core or as the
//! shards of a cluster's job array; `sweep collect` merges shards, `sweep plot` draws a study.

use std::io::IsTerminal;
use std::path::PathBuf;

use crate::sweep::{self, CaseEnding, Record, Shard, Sweep, SweepOptions};

/// Arguments of `patwin sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub cmd: Option<SweepCommand>,
    #[command(flatten)]
    pub run: SweepRunArgs,
}

/// `patwin sweep collect` and `patwin sweep plot`.
#[derive(Debug, clap::Subcommand)]
pub enum SweepCommand {
    /// Merge the shards' results in DIR (DIR/shard-I-of-N/) into DIR/results.csv and
    /// DIR/results.jsonl, in case order (exit 1 if a case has no row).
    Collect {
        /// The sweep's directory (the --out of its shards).
        dir: PathBuf,
    },
    /// Draw a sweep's results: a heatmap of each metric over two axes, or each metric
    /// against one axis, with its pass limit.
    Plot(PlotArgs),
}

/// Arguments of `patwin sweep SWEEP.json`.
#[derive(Debug, clap::Args)]
pub struct SweepRunArgs {
    /// The sweep file (sweeps/*.json).
    #[arg(required = true)]
    pub sweep: Option<PathBuf>,
    /// The results directory (default runs/sweeps/<sweep name>); an interrupted sweep
    /// resumes in it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Cases at once (default: every core).
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
    /// Run only the cases with index ≡ I (mod N), into <out>/shard-I-of-N (default, in a Slurm
    /// array job: SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Keep every case's MCAP recording (<out>/cases/; about 4-5 MB per simulated second).
    #[arg(long, conflicts_with = "record_failing")]
    pub record: bool,
    /// Keep the recordings of the failing cases only.
    #[arg(long)]
    pub record_failing: bool,
    /// No progress bar and no closing lines.
    #[arg(long)]
    pub quiet: bool,
}

/// Arguments of `patwin sweep plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// The sweep's results directory.
    pub dir: PathBuf,
    /// Metrics to draw, one panel each (default: the sweep file's `plot.metrics`): an
    /// objective's name as the summary shows it ("joint_1_s periodic position", "... @event"
    /// for its event window, "... estimate" for the controller's own view),
    /// max_operator_force_n, max_wall_force_n or saturation.
    #[arg(long = "metric")]
    pub metrics: Vec<String>,
    /// The axis across (a field path of the sweep's axes).
    #[arg(long)]
    pub x: Option<String>,
    /// The axis up, for a heatmap ("none": each metric against --x, one line per value of the
    /// other axes).
    #[arg(long)]
    pub y: Option<String>,
    /// The limit drawn for force metrics (N; default the sweep file's plot.force_limit_n, else
    /// the scenario's transient limit).
    #[arg(long, value_name = "N")]
    pub force_limit: Option<f64>,
    /// The PNG file (default <dir>/<sweep name>.png).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: SweepArgs) -> anyhow::Result<i32> {
    match args.cmd {
        Some(SweepCommand::Collect { dir }) => collect(&dir),
        Some(SweepCommand::Plot(p)) => plot(p),
        None => run_sweep(args.run),
    }
}

fn run_sweep(args: SweepRunArgs) -> anyhow::Result<i32> {
    let file = args.sweep.clone().expect("clap requires the sweep file");
    let jobs = match args.jobs {
        Some(0) => anyhow::bail!("--jobs 0: run at least one case at a time"),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let shard = match &args.shard {
        Some(s) => Some(Shard::parse(s).map_err(|r| anyhow::anyhow!("--shard {r}"))?),
        None => Shard::from_slurm_env().map_err(|r| anyhow::anyhow!("{r}"))?,
    };
    let sweep = Sweep::load(&file)?;
    for w in sweep.warnings() {
        eprintln!("warning: {}: {w}", file.display());
    }
    let dir = match &args.out {
        Some(d) => {
            super::run::check_output_dir("--out", d)?;
            d.clone()
        }
        None => PathBuf::from("runs").join("sweeps").join(&sweep.spec.name),
    };
    let mine = Shard::cases(shard, sweep.len()).count();
    let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(mine as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("[{bar:30}] {pos}/{len} cases {msg} eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar
    });
    let progress = |done: usize, todo: usize, row: &sweep::Row| {
        if let Some(bar) = &bar {
            bar.set_length(todo as u64);
            bar.set_position(done as u64);
            bar.set_message(format!("(case {} {})", row.case, row.ending.name()));
        }
    };
    let report = sweep::run_sweep(
        &sweep,
        &SweepOptions {
            dir,
            jobs,
            shard,
            record: if args.record {
                Record::All
            } else if args.record_failing {
                Record::Failing
            } else {
                Record::None
            },
            interrupt: Some(super::run::interrupt_flag()),
            progress: Some(&progress),
            limit: None,
        },
    );
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let report = report?;
    if !args.quiet {
        let count = |e: CaseEnding| report.rows.iter().filter(|r| r.ending == e).count();
        let passed = report.rows.iter().filter(|r| r.passed).count();
        let completed = count(CaseEnding::Completed);
        println!(
            "{}{}: {} cases ({} resumed, {} ran now) in {:.1} s on {} jobs",
            sweep.spec.name,
            shard
                .map(|s| format!(" shard {}/{}", s.index, s.count))
                .unwrap_or_default(),
            report.cases,
            report.resumed,
            report.ran,
            report.wall_s,
            jobs
        );
        println!(
            "  {passed} pass, {} fail, {} protective stop, {} diverged, {} invalid, {} failed",
            completed - passed,
            count(CaseEnding::ProtectiveStop),
            count(CaseEnding::Diverged),
            count(CaseEnding::Invalid),
            count(CaseEnding::Failed)
        );
        println!(
            "  results: {}",
            report.dir.join(sweep::runner::TABLE).display()
        );
        for r in report
            .rows
            .iter()
            .filter(|r| {
                matches!(
                    r.ending,
                    CaseEnding::Diverged | CaseEnding::Invalid | CaseEnding::Failed
                )
            })
            .take(5)
        {
            eprintln!(
                "warning: case {} {}: {}",
                r.case,
                r.ending.name(),
                r.reason.as_deref().unwrap_or("")
            );
        }
    }
    // A whole sweep that finished draws its figure, when the sweep file says what to draw.
    if shard.is_none() && !report.interrupted && sweep.spec.plot.is_some() {
        match crate::plot::sweep::plot_sweep(&report.dir, &Default::default()) {
            Ok(fig) if !args.quiet => println!("  figure: {}", fig.file.display()),
            Ok(_) => {}
            Err(e) => eprintln!("warning: the figure was not drawn: {e:#}"),
        }
    }
    if report.interrupted {
        eprintln!(
            "interrupted: {} of {} cases have rows; run the same command again to resume",
            report.rows.len(),
            report.cases
        );
        return Ok(130);
    }
    Ok(0)
}

fn collect(dir: &std::path::Path) -> anyhow::Result<i32> {
    let c = sweep::collect(dir)?;
    println!(
        "{}: {} cases from {} shards: {}",
        c.manifest.sweep.name,
        c.rows.len(),
        c.shards,
        dir.join(sweep::runner::TABLE).display()
    );
    Ok(0)
}

fn plot(args: PlotArgs) -> anyhow::Result<i32> {
    if let Some(out) = &args.out {
        super::run::check_output_dir("--out", out)?;
    }
    let fig = crate::plot::sweep::plot_sweep(
        &args.dir,
        &crate::plot::sweep::SweepPlotOptions {
            metrics: args.metrics,
            x: args.x,
            y: args.y,
            out: args.out,
            force_limit_n: args.force_limit,
        },
    )?;
    println!("wrote {}", fig.file.display());
    Ok(0)
}
