//! `patwin check`: validates scenarios (and the robot files they name) without running them.

use std::path::PathBuf;

use crate::scenario::Setup;

/// Arguments of `patwin check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Scenario files.
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
}

pub fn run(args: CheckArgs) -> anyhow::Result<i32> {
    let mut bad = 0;
    for path in &args.scenarios {
        match Setup::check_file(path) {
            Ok(s) => {
                for w in s.scenario.warnings() {
                    eprintln!("warning: {}: {w}", path.display());
                }
                for w in s.description.warnings() {
                    eprintln!("warning: {}: robot: {w}", path.display());
                }
                println!(
                    "ok: {} ({}, {} s, {} profile)",
                    path.display(),
                    s.scenario.control.control_type,
                    s.duration_s,
                    s.realism.profile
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
