//! `patwin bench`: the cost of one 10 kHz tick split into physics, control and recording.

use std::path::PathBuf;

use crate::scenario::Setup;
use crate::sim::{self, RunOptions};

/// Arguments of `patwin bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// The scenario (default scenarios/pvaf.json).
    #[arg(default_value = "scenarios/pvaf.json")]
    pub scenario: PathBuf,
    /// Simulated seconds to measure.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub seconds: f64,
    /// One JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// Run under this realism profile (ideal, realistic) instead of the scenario's `realism`
    /// block.
    #[arg(long, value_name = "PROFILE")]
    pub realism: Option<crate::scenario::Profile>,
}

pub fn run(args: BenchArgs) -> anyhow::Result<i32> {
    super::run::check_seconds("--seconds", Some(args.seconds))?;
    let setup = Setup::from_file_as(&args.scenario, Some(args.seconds), args.realism)?;
    let out = std::env::temp_dir().join(format!("patwin-bench-{}.mcap", std::process::id()));
    let summary = sim::run(
        setup,
        RunOptions {
            measure: true,
            ..RunOptions::recording(&out)
        },
    );
    let bytes = summary.recording.as_ref().map(|r| r.bytes).unwrap_or(0);
    let _ = std::fs::remove_file(&out);
    let cost = summary.tick_us.unwrap_or_default();
    let mib_per_min = bytes as f64 / (1024.0 * 1024.0) * 60.0 / summary.sim_seconds.max(1e-9);
    let doc = serde_json::json!({
        "scenario": summary.scenario,
        "ticks": summary.steps,
        "tick_us": cost,
        "realtime_factor": summary.realtime_factor,
        "recording_mib_per_sim_minute": mib_per_min,
        "recorder_waits": summary.recording.as_ref().map(|r| r.waits),
        "ending": summary.ending,
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        println!(
            "{}: {} ticks, per tick (median): physics {:.2} µs, control {:.2} µs, recording {:.2} µs, total {:.2} µs; {:.1}x real time (wall clock, with the recorder thread); {:.1} MiB per simulated minute",
            summary.scenario,
            summary.steps,
            cost.physics,
            cost.control,
            cost.recording,
            cost.total,
            summary.realtime_factor,
            mib_per_min
        );
    }
    Ok(0)
}
