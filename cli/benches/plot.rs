//! Time `patwin plot` on a recording: `PATWIN_PLOT_BENCH=RUN.mcap cargo bench --bench plot`
//! (e.g. a 60 s full-rate run: `patwin run scenarios/position.json --duration 60 --out RUN.mcap`).
//! Without the variable a 5 s pvaf run is recorded first. Prints read, draw and total seconds.

use std::path::{Path, PathBuf};
use std::time::Instant;

fn main() {
    let dir = std::env::temp_dir().join(format!("patwin_plot_bench_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rec: PathBuf = match std::env::var_os("PATWIN_PLOT_BENCH") {
        Some(p) => PathBuf::from(p),
        None => {
            let path = dir.join("pvaf_5s.mcap");
            let setup = patwin::scenario::Setup::from_file(
                Path::new(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../scenarios/pvaf.json"
                )),
                Some(5.0),
            )
            .expect("scenario");
            patwin::sim::run(setup, patwin::sim::RunOptions::recording(&path));
            path
        }
    };
    let mut best = f64::INFINITY;
    for round in 0..3 {
        let started = Instant::now();
        let report = patwin_cli::plot::plot_recording(&rec, &dir.join("out")).expect("plot");
        let total = started.elapsed().as_secs_f64();
        best = best.min(total);
        println!(
            "round {round}: {} ticks, {} files: read {:.2} s, draw {:.2} s, total {:.2} s",
            report.ticks,
            report.files.len(),
            report.read_seconds,
            report.draw_seconds,
            total
        );
    }
    println!("plot {}: best {:.2} s", rec.display(), best);
    let _ = std::fs::remove_dir_all(&dir);
}
