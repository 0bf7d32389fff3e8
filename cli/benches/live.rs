//! The live view's cost to the tick loop (issue "Live"): the same 5 s of pvaf without recording,
//! (1) with no sink, (2) with the live server at `--pace 0` and no client, (3) with a client
//! that subscribes and then stops reading (tests/live/client.mjs --stall: a real Foxglove
//! WebSocket client). Ticks per second of each, three rounds alternated.
//!
//! `cargo bench --bench live` (needs Node.js and `npm ci` in tests/live for (3)).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use patwin::scenario::Setup;
use patwin::sim::{self, RunOptions};
use patwin_cli::live::{LiveOptions, LiveServer};

const SECONDS: f64 = 5.0;

fn setup() -> Setup {
    Setup::from_file(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenarios/pvaf.json"
        )),
        Some(SECONDS),
    )
    .expect("scenario")
}

/// Ticks per second of wall clock, and the median cost of a tick on the simulation thread (µs).
fn measure(opts: RunOptions) -> (f64, f64, Option<u64>) {
    let t0 = Instant::now();
    let s = sim::run(
        setup(),
        RunOptions {
            measure: true,
            ..opts
        },
    );
    (
        s.steps as f64 / t0.elapsed().as_secs_f64(),
        s.tick_us.map_or(0.0, |c| c.total),
        s.sink_report::<patwin_cli::live::LiveSummary>()
            .map(|l| l.dropped),
    )
}

fn live(stalled_client: bool) -> (f64, f64, Option<u64>) {
    let server = LiveServer::start("127.0.0.1", 0, Default::default()).expect("bind");
    let port = server.port();
    let ts = 1e-4;
    let sink = server.sink(
        &LiveOptions {
            pace: 0.0,
            ..LiveOptions::default()
        },
        ts,
        SECONDS,
    );
    let mut client = stalled_client.then(|| {
        let out =
            std::env::temp_dir().join(format!("patwin-bench-live-{}.json", std::process::id()));
        let child = Command::new("node")
            .arg("tests/live/client.mjs")
            .arg(format!("ws://127.0.0.1:{port}"))
            .arg(&out)
            .arg("30")
            .arg("--stall")
            .spawn()
            .expect("node runs tests/live/client.mjs (npm ci in tests/live first)");
        // Connected before the run starts.
        let t0 = Instant::now();
        while server.clients() == 0 && t0.elapsed().as_secs() < 20 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        child
    });
    let result = measure(RunOptions::default().with_sink(sink));
    if let Some(c) = &mut client {
        let _ = c.kill();
        let _ = c.wait();
    }
    server.stop();
    result
}

fn main() {
    // `cargo bench` passes --bench; nothing to configure.
    for round in 1..=5 {
        let (plain, plain_us, _) = measure(RunOptions::default());
        let (free, free_us, _) = live(false);
        let (stalled, stalled_us, dropped) = live(true);
        println!(
            "round {round}: ticks/s (median µs per tick on the simulation thread): plain {plain:.0} \
             ({plain_us:.2}); live, no client {free:.0} ({free_us:.2}, {:+.1} %); live, stalled \
             client {stalled:.0} ({stalled_us:.2}, {:+.1} %; {} ticks dropped by the sink)",
            100.0 * (free_us / plain_us - 1.0),
            100.0 * (stalled_us / plain_us - 1.0),
            dropped.unwrap_or(0),
        );
    }
}
