//! `patwin figures [--out DIR]`: the paper's analysis figures (Fig. 3, 4, 5, 7 and the
//! interference of the first-order vs higher-order PASF) regenerated from patwin's own filters
//! and formulas, each as `<stem>.png` and `<stem>.csv` (see [`crate::figures`]).

use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `patwin figures`.
#[derive(clap::Args, Debug)]
pub struct FiguresArgs {
    /// Output directory.
    #[arg(long, default_value = "docs/figures")]
    pub out: PathBuf,
}

/// Runs `patwin figures`; returns the exit code.
pub fn run(args: FiguresArgs) -> anyhow::Result<i32> {
    let started = Instant::now();
    let written = crate::figures::write_all(&args.out)?;
    for w in &written {
        println!("wrote {} and {}", w.png.display(), w.csv.display());
    }
    eprintln!(
        "{} figures in {:.2} s",
        written.len(),
        started.elapsed().as_secs_f64()
    );
    Ok(0)
}
