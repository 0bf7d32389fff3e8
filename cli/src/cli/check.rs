//! `patwin check`: validates scenarios (and the robot files they name) and sweep files (with
//! their base scenario and every axis value) without running them.

use std::path::PathBuf;

use patwin::scenario::Setup;

/// Arguments of `patwin check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Scenario files, or sweep files (recognised by their `scenario` and `axes` keys).
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
}

pub fn run(args: CheckArgs) -> anyhow::Result<i32> {
    let mut bad = 0;
    for path in &args.scenarios {
        if is_sweep(path) {
            match crate::sweep::Sweep::load(path) {
                Ok(sweep) => {
                    for w in sweep.warnings() {
                        eprintln!("warning: {}: {w}", path.display());
                    }
                    println!(
                        "ok: {} (sweep of {} cases over {})",
                        path.display(),
                        sweep.len(),
                        sweep.scenario_path.display()
                    );
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    bad += 1;
                }
            }
            continue;
        }
        match Setup::check_file(path) {
            Ok(s) => {
                for w in s.scenario().warnings() {
                    eprintln!("warning: {}: {w}", path.display());
                }
                for w in s.description().warnings() {
                    eprintln!("warning: {}: robot: {w}", path.display());
                }
                println!(
                    "ok: {} ({}, {} s, {} profile)",
                    path.display(),
                    s.scenario().control.control_type,
                    s.duration_s(),
                    s.realism().profile
                )
            }
            Err(all) => {
                for e in all {
                    eprintln!("error: {e}");
                }
                bad += 1;
            }
        }
    }
    Ok(if bad == 0 { 0 } else { 1 })
}

/// A sweep file: a JSON object with a `scenario` and `axes` (a scenario has neither).
fn is_sweep(path: &std::path::Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("scenario").is_some() && v.get("axes").is_some())
}
