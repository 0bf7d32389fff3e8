//! `patwin bench`: the cost of one 10 kHz tick split into physics, control and recording.

use std::path::PathBuf;

use patwin::scenario::Setup;
use patwin::sim::{self, RunOptions};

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
    pub realism: Option<patwin::scenario::Profile>,
    /// Measure a sweep instead: its cases per minute with --jobs 1 and with every core, the
    /// wall time of a case, and the peak memory.
    #[arg(long, value_name = "SWEEP.json", conflicts_with = "realism")]
    pub sweep: Option<PathBuf>,
    /// With --sweep: only its first N cases.
    #[arg(long, requires = "sweep")]
    pub cases: Option<usize>,
}

pub fn run(args: BenchArgs) -> anyhow::Result<i32> {
    if let Some(file) = &args.sweep {
        return bench_sweep(file, args.cases, args.json);
    }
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

/// Cases per minute of a sweep on one core and on all, without recording, each into a fresh
/// temporary directory.
fn bench_sweep(file: &std::path::Path, cases: Option<usize>, json: bool) -> anyhow::Result<i32> {
    use crate::sweep::{Record, Sweep, SweepOptions, run_sweep};
    let sweep = Sweep::load(file)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results = Vec::new();
    for jobs in [1, cores] {
        let dir =
            std::env::temp_dir().join(format!("patwin-bench-sweep-{}-{jobs}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let report = run_sweep(
            &sweep,
            &SweepOptions {
                dir: dir.clone(),
                jobs,
                shard: None,
                record: Record::None,
                interrupt: Some(super::run::interrupt_flag()),
                progress: None,
                limit: cases,
            },
        );
        let _ = std::fs::remove_dir_all(&dir);
        let report = report?;
        let n = report.rows.len();
        let mean_case_s = report.rows.iter().map(|r| r.wall_s).sum::<f64>() / n.max(1) as f64;
        let sim_s = report.rows.iter().map(|r| r.sim_s).sum::<f64>() / n.max(1) as f64;
        results.push(serde_json::json!({
            "jobs": jobs,
            "cases": n,
            "wall_s": report.wall_s,
            "cases_per_minute": 60.0 * n as f64 / report.wall_s.max(1e-9),
            "mean_case_wall_s": mean_case_s,
            "mean_case_sim_s": sim_s,
        }));
    }
    let speedup = results[1]["cases_per_minute"].as_f64().unwrap_or(0.0)
        / results[0]["cases_per_minute"]
            .as_f64()
            .unwrap_or(1.0)
            .max(1e-9);
    let peak_rss_mib = peak_rss_kib().map(|k| k as f64 / 1024.0);
    let doc = serde_json::json!({
        "sweep": sweep.spec.name,
        "cores": cores,
        "runs": results,
        "speedup": speedup,
        "peak_rss_mib": peak_rss_mib,
    });
    if json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        for r in &results {
            println!(
                "{}: {} cases with --jobs {} in {:.1} s: {:.1} cases per minute, {:.2} s per case of {:.1} simulated s",
                sweep.spec.name,
                r["cases"],
                r["jobs"],
                r["wall_s"].as_f64().unwrap_or(0.0),
                r["cases_per_minute"].as_f64().unwrap_or(0.0),
                r["mean_case_wall_s"].as_f64().unwrap_or(0.0),
                r["mean_case_sim_s"].as_f64().unwrap_or(0.0),
            );
        }
        println!(
            "{speedup:.2}x the cases per minute on {cores} cores; peak RSS {}",
            peak_rss_mib.map_or("unknown".into(), |m| format!("{m:.1} MiB"))
        );
    }
    Ok(0)
}

/// The process's peak resident set (VmHWM, KiB), on Linux.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
