//! `patwin plot RUN.mcap [--out DIR]`: PNG figures of a recording in the style of the paper's
//! Fig. 9 and 10 (see [`crate::plot::recording`] for what each file shows).
//!
//! Human text (the files written, the time taken) goes to stderr. Errors are one line naming
//! the file (exit code 1).

use std::path::PathBuf;

use crate::plot::{default_out_dir, plot_recording};

/// Arguments of `patwin plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// The recording (MCAP written by `patwin run`).
    pub recording: PathBuf,
    /// Output directory; default: the recording's path without `.mcap`.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `patwin plot`; returns the exit code.
pub fn run(args: PlotArgs) -> anyhow::Result<i32> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&args.recording));
    let report = plot_recording(&args.recording, &out)?;
    for f in &report.files {
        println!("wrote {}", f.display());
    }
    eprintln!(
        "{} ticks: read in {:.2} s, drawn in {:.2} s",
        report.ticks, report.read_seconds, report.draw_seconds
    );
    Ok(0)
}
