//! `patwin verify`: the nine experiments, graded from the truth, in one table.

use std::path::PathBuf;

use anyhow::Context;

use patwin::scenario::Profile;
use patwin::verify::{VerifyOptions, verify};

/// Arguments of `patwin verify`.
#[derive(Debug, clap::Args)]
pub struct VerifyArgs {
    /// Directory holding the nine experiments (`<type>.json`).
    #[arg(long, default_value = "scenarios")]
    pub scenarios: PathBuf,
    /// Runs at once (default: one per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Shorten every run to this many seconds, moving its aperiodic events earlier with the
    /// end (at least the start-up, two periods and an event: 20 s for the bundled
    /// experiments). Not `--duration`: `run --duration` cuts a run and leaves its events where
    /// they are.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub shorten: Option<f64>,
    /// Refused with a pointer to `--shorten` (verify's old name for it).
    #[arg(long, hide = true, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Write the report as JSON to this file.
    #[arg(long, default_value = "runs/verify.json")]
    pub out: PathBuf,
    /// Record every run as MCAP in this directory.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Print the report as JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Run every experiment under this realism profile instead of its scenario's `realism`
    /// block; `both` runs both and prints them side by side.
    #[arg(long, value_enum, value_name = "PROFILE")]
    pub realism: Option<RealismChoice>,
}

/// `--realism`: one profile, or both side by side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RealismChoice {
    Ideal,
    Realistic,
    Both,
}

/// Exit 0 when every experiment passes, 2 when one fails, 1 when one could not run (a file that
/// does not load or build, a recording that failed) or on a bad flag, 130 on Ctrl-C (the
/// report holds what ran).
pub fn run(args: VerifyArgs) -> anyhow::Result<i32> {
    if args.duration.is_some() {
        anyhow::bail!(
            "--duration: verify's is --shorten SECONDS (it moves the events earlier with the end; \
             run --duration cuts a run and leaves its events where they are)"
        );
    }
    if let Some(d) = args.shorten
        && !(d > 0.0 && d.is_finite())
    {
        anyhow::bail!("--shorten: {d} s must be a positive number");
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| {
            format!("--out {}: cannot create its directory", args.out.display())
        })?;
    }
    // Checked before the runs, not after them.
    super::run::check_output_file("--out", &args.out)?;
    let mut opts = VerifyOptions::experiments(&args.scenarios);
    opts.jobs = args.jobs;
    opts.duration_s = args.shorten;
    opts.record_dir = args.record.clone();
    opts.interrupt = Some(super::run::interrupt_flag());
    let (json, passed, errors) = match args.realism {
        Some(RealismChoice::Both) => {
            opts.realism = Some(Profile::Ideal);
            let ideal = verify(&opts);
            opts.realism = Some(Profile::Realistic);
            let realistic = verify(&opts);
            let passed = ideal.passed && realistic.passed;
            let errors = ideal.has_errors() || realistic.has_errors();
            let json = serde_json::to_string_pretty(&serde_json::json!({
                "ideal": ideal,
                "realistic": realistic,
                "passed": passed,
            }))?;
            if !args.json {
                print!("{}", patwin::verify::comparison_table(&ideal, &realistic));
            }
            (json, passed, errors)
        }
        choice => {
            opts.realism = choice.map(|c| match c {
                RealismChoice::Ideal => Profile::Ideal,
                _ => Profile::Realistic,
            });
            let report = verify(&opts);
            if !args.json {
                print!("{}", report.table());
            }
            (
                serde_json::to_string_pretty(&report)?,
                report.passed,
                report.has_errors(),
            )
        }
    };
    patwin::output::write_atomic(&args.out, json.as_bytes())
        .with_context(|| format!("--out {}: cannot write the report", args.out.display()))?;
    if args.json {
        println!("{json}");
    } else {
        eprintln!("report: {}", args.out.display());
    }
    let interrupted = opts
        .interrupt
        .as_ref()
        .is_some_and(|f| f.load(std::sync::atomic::Ordering::SeqCst));
    Ok(if interrupted {
        super::run::EXIT_INTERRUPTED
    } else if errors {
        super::run::EXIT_ERROR
    } else if passed {
        super::run::EXIT_PASS
    } else {
        super::run::EXIT_VERDICT_FAILED
    })
}
