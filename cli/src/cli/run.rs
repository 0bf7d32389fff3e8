//! `patwin run`: a headless run of a scenario, recorded as MCAP.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Context;

use patwin::scenario::Setup;
use patwin::scenario::spec::RecordSpec;
use patwin::sim::{self, Ending, RunOptions, Summary};

/// Arguments of `patwin run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scenario file (scenarios/<type>.json).
    pub scenario: PathBuf,
    /// The recording (default runs/<scenario name>.mcap).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Record nothing (the summary only; faster).
    #[arg(long, conflicts_with = "out")]
    pub no_record: bool,
    /// Rate of the recording's per-tick topics (Hz, a whole divisor of the tick rate),
    /// overriding the scenario's `record.rate_hz`; /contact stays at the tick rate while a
    /// contact is active.
    #[arg(
        long,
        value_name = "HZ",
        conflicts_with = "no_record",
        allow_negative_numbers = true
    )]
    pub record_rate: Option<f64>,
    /// Simulated duration (s), overriding the scenario's.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Also write the summary as JSON to this file.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// Run under this realism profile (ideal, realistic) instead of the scenario's `realism`
    /// block.
    #[arg(long, value_name = "PROFILE")]
    pub realism: Option<patwin::scenario::Profile>,
    /// No progress bar and no table.
    #[arg(long)]
    pub quiet: bool,
    /// Serve the run live over the Foxglove WebSocket protocol while it runs (in Foxglove:
    /// Open connection, Foxglove WebSocket, ws://localhost:8765). The recording is still
    /// written in full.
    #[arg(long)]
    pub live: bool,
    /// Address the live server listens on.
    #[arg(long, default_value = "127.0.0.1", requires = "live")]
    pub host: String,
    /// Port of the live server (0: any free port, printed).
    #[arg(long, default_value_t = 8765, requires = "live")]
    pub port: u16,
    /// Simulated seconds per wall-clock second on the live view (1 = real time, 0.25 = slow
    /// motion, 0 = as fast as it runs).
    #[arg(
        long,
        default_value_t = 1.0,
        requires = "live",
        allow_negative_numbers = true
    )]
    pub pace: f64,
    /// Rate of the per-tick topics on the live view (Hz; /tf and /scene go at 60 Hz).
    #[arg(
        long,
        default_value_t = 1000.0,
        requires = "live",
        allow_negative_numbers = true
    )]
    pub live_rate: f64,
    /// Seconds the live server stays up after the run ends (default: until Ctrl-C).
    #[arg(
        long,
        value_name = "SECONDS",
        requires = "live",
        allow_negative_numbers = true
    )]
    pub live_linger: Option<f64>,
}

/// The process-wide interrupt flag, set by SIGINT/SIGTERM.
pub fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // If a handler cannot be installed the run still works; Ctrl-C then kills it.
        let _ = ctrlc::set_handler(move || f.store(true, Ordering::SeqCst));
        flag
    })
    .clone()
}

/// Exit code of a run when the experiment passed.
pub const EXIT_PASS: i32 = 0;
/// Exit code of an error: bad input, a failed output or recording.
pub const EXIT_ERROR: i32 = 1;
/// Exit code of a run that ran and failed as an experiment: an objective over its limit or not
/// graded, current saturation, an unexpected re-contact, a divergence (the physics' verdict on
/// the gains, not an error of the input), an expected stop that did not come (and `verify`:
/// any experiment).
pub const EXIT_VERDICT_FAILED: i32 = 2;
/// Exit code of a run that a protective stop the scenario does not expect ended.
pub const EXIT_SAFETY_STOP: i32 = 3;
/// Exit code after Ctrl-C (SIGINT/SIGTERM).
pub const EXIT_INTERRUPTED: i32 = 130;

/// Exit code of a run: [`EXIT_PASS`] when it passed as an experiment, [`EXIT_SAFETY_STOP`] for
/// an unexpected protective stop, [`EXIT_VERDICT_FAILED`] for any other failure of the
/// verdict (a divergence included), [`EXIT_ERROR`] when the run failed (its recording, its
/// commands), [`EXIT_INTERRUPTED`] on Ctrl-C.
pub fn exit_code(summary: &Summary) -> i32 {
    match summary.ending {
        Ending::Interrupted => EXIT_INTERRUPTED,
        Ending::Failed(_) => EXIT_ERROR,
        Ending::Diverged(_) => EXIT_VERDICT_FAILED,
        Ending::Completed | Ending::ProtectiveStop if summary.unexpected_stop() => EXIT_SAFETY_STOP,
        Ending::Completed | Ending::ProtectiveStop if summary.passed() => EXIT_PASS,
        Ending::Completed | Ending::ProtectiveStop => EXIT_VERDICT_FAILED,
    }
}

/// A directory an output goes into must exist (patwin creates only its default `runs/`), so
/// that a mistyped path is an error before the run, not a new directory tree after it.
pub fn check_output_dir(flag: &str, path: &std::path::Path) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        anyhow::bail!(
            "{flag} {}: directory {} does not exist (patwin creates only its default runs/)",
            path.display(),
            dir.display()
        );
    }
    Ok(())
}

/// An output file must be writable before anything runs: its directory must exist
/// ([`check_output_dir`]), the path must not be a directory, and the directory must take a new
/// file (tried with an empty probe file, removed at once), so that a read-only directory is
/// refused now rather than after a 40 s run.
pub fn check_output_file(flag: &str, path: &std::path::Path) -> anyhow::Result<()> {
    check_output_dir(flag, path)?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if path.is_dir() {
        anyhow::bail!("{flag} {}: is a directory, not a file", path.display());
    }
    let probe = dir.join(format!(".patwin-probe-{}", std::process::id()));
    match std::fs::File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => anyhow::bail!(
            "{flag} {}: cannot write in {}: {}",
            path.display(),
            dir.display(),
            e
        ),
    }
}

/// What a recording takes per tick (bytes), about: every per-tick topic at the tick rate, as
/// written (zstd). Measured on the bundled runs: 660 for PVAF's one controlled joint, 1030 for
/// PVAI's three; the larger, so as not to promise space that is not there.
pub const RECORDING_BYTES_PER_TICK: f64 = 1030.0;

/// What `/contact` alone takes per tick (bytes), about, when a recording rate below the tick
/// rate keeps it at the tick rate through a contact (measured on pvaf, in contact with the
/// wall throughout: see README, "Recording size").
pub const CONTACT_BYTES_PER_TICK: f64 = 150.0;

/// Refuses a recording of `ticks` ticks, its per-tick topics every `every` ticks, that would
/// not fit in the free space of `out`'s file system (and warns when it would take more than
/// half of it), before the run. With `contact` (a wall or an operator), `/contact` is
/// counted at the tick rate throughout, as if the arm were in contact all the run.
pub(crate) fn check_space(
    out: &std::path::Path,
    ticks: f64,
    every: u64,
    contact: bool,
) -> anyhow::Result<()> {
    let dir = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty() && d.is_dir())
        .unwrap_or(std::path::Path::new("."));
    let Ok(st) = nix::sys::statvfs::statvfs(dir) else {
        return Ok(());
    };
    let free = st.blocks_available() as f64 * st.fragment_size() as f64;
    let recorded = (ticks / every as f64).ceil();
    let per_tick = if contact && every > 1 {
        RECORDING_BYTES_PER_TICK + CONTACT_BYTES_PER_TICK * (every - 1) as f64
    } else {
        RECORDING_BYTES_PER_TICK
    };
    let need = recorded * per_tick;
    if need > free {
        anyhow::bail!(
            "{}: the recording would take about {} ({recorded:.0} recorded ticks at about {:.0} \
             bytes each) and {} has {} free: --no-record, --record-rate, or a shorter --duration",
            out.display(),
            bytes(need),
            per_tick,
            dir.display(),
            bytes(free)
        );
    }
    if need > 0.5 * free {
        eprintln!(
            "warning: {}: the recording will take about {} of the {} free",
            out.display(),
            bytes(need),
            bytes(free)
        );
    }
    Ok(())
}

/// A size in bytes as a person reads it: 2.4 GB, 515 kB, 812 B (decimal units).
pub fn bytes(b: f64) -> String {
    match b {
        b if b >= 1e9 => format!("{:.1} GB", b / 1e9),
        b if b >= 1e6 => format!("{:.1} MB", b / 1e6),
        b if b >= 1e3 => format!("{:.0} kB", b / 1e3),
        b => format!("{b:.0} B"),
    }
}

/// A positive, finite number of seconds given with `flag`.
pub fn check_seconds(flag: &str, value: Option<f64>) -> anyhow::Result<()> {
    match value {
        Some(v) if !(v > 0.0 && v.is_finite()) => {
            anyhow::bail!("{flag}: {v} s must be a positive number of seconds")
        }
        _ => Ok(()),
    }
}

pub fn run(args: RunArgs) -> anyhow::Result<i32> {
    check_seconds("--duration", args.duration)?;
    if let Some(out) = &args.out {
        check_output_file("--out", out)?;
    }
    if let Some(summary) = &args.summary {
        check_output_file("--summary", summary)?;
    }
    if args.live {
        if !(args.pace >= 0.0 && args.pace.is_finite()) {
            anyhow::bail!(
                "--pace {}: a pace is a number >= 0 (1 = real time, 0 = free)",
                args.pace
            );
        }
        if !(args.live_rate > 0.0 && args.live_rate.is_finite()) {
            anyhow::bail!(
                "--live-rate {}: a rate is a positive number of Hz",
                args.live_rate
            );
        }
        if let Some(l) = args.live_linger
            && !(l >= 0.0 && l.is_finite())
        {
            anyhow::bail!("--live-linger {l}: seconds >= 0");
        }
    }
    let setup = Setup::from_file_as(&args.scenario, args.duration, args.realism)?;
    let ts = setup.scenario().ts_s;
    let record_every = match args.record_rate {
        Some(rate) => RecordSpec::every_ticks(Some(rate), ts).context("--record-rate")?,
        None => RecordSpec::every_ticks(setup.scenario().record.rate_hz, ts)?,
    };
    // The live server binds before the run: a port in use is an error now, not later.
    let live = if args.live {
        let info = std::collections::HashMap::from([
            (
                "scenario".to_string(),
                serde_json::to_string(&setup.scenario()).unwrap_or_default(),
            ),
            ("patwin".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ]);
        let server = crate::live::LiveServer::start(&args.host, args.port, info)?;
        eprintln!(
            "live: serving on {} (Foxglove: Open connection, Foxglove WebSocket, {})",
            server.url(),
            server.url()
        );
        Some(server)
    } else {
        None
    };
    if !args.quiet {
        for w in setup.scenario().warnings() {
            eprintln!("warning: {}: {w}", args.scenario.display());
        }
        // `run --duration` cuts the run (`verify --shorten` and `shorten_s` move the events earlier
        // instead): say which of the scenario's events the cut leaves out.
        let end = setup.duration_s();
        for (k, e) in setup.scenario().events_s.iter().enumerate() {
            if e[0] >= end {
                eprintln!(
                    "warning: --duration {end} s ends before events_s[{k}] ({}-{} s): the run \
                     does not reach it (verify --shorten and a sweep's shorten_s move events \
                     earlier; run cuts)",
                    e[0], e[1]
                );
            } else if e[1] > end {
                eprintln!(
                    "warning: --duration {end} s cuts events_s[{k}] ({}-{} s) at {end} s",
                    e[0], e[1]
                );
            }
        }
        if let Some(d) = args.duration
            && d > setup.scenario().duration_s
        {
            eprintln!(
                "warning: --duration {d} s runs past the scenario's duration_s {} s: its \
                 commands go on as written (periodic parts repeat, windowed parts follow their \
                 windows) and the steady objective window runs to the end",
                setup.scenario().duration_s
            );
        }
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}.mcap", setup.scenario().name)));
    if !args.no_record && args.out.is_none() && out.is_dir() {
        anyhow::bail!(
            "{}: is a directory, not a recording (give --out)",
            out.display()
        );
    }
    if !args.no_record {
        let ticks = (setup.duration_s() / ts).round();
        let in_contact =
            setup.environment().wall().is_some() || setup.environment().operator().is_some();
        check_space(&out, ticks, record_every, in_contact)?;
    }
    let duration = setup.duration_s();
    let show_progress = !args.quiet && !args.json && std::io::stderr().is_terminal();
    let bar = show_progress.then(|| {
        let bar = indicatif::ProgressBar::new((duration * 1000.0).round() as u64);
        bar.set_style(
            // Narrower than 80 columns: a line the terminal wraps is one the bar cannot clear.
            indicatif::ProgressStyle::with_template("[{bar:30}] {msg} eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar
    });
    let started = std::time::Instant::now();
    let mut progress = |t: f64| {
        if let Some(bar) = &bar {
            bar.set_position((t * 1000.0) as u64);
            let rtf = t / started.elapsed().as_secs_f64().max(1e-9);
            bar.set_message(format!("{t:.1}/{duration:.1} s, {rtf:.1}x real time"));
        }
    };
    let mut opts = RunOptions {
        interrupt: Some(interrupt_flag()),
        progress: Some(&mut progress),
        ..RunOptions::default()
    };
    if let Some(server) = &live {
        let ts = setup.scenario().ts_s;
        opts = opts.with_sink(server.sink(
            &crate::live::LiveOptions {
                pace: args.pace,
                rate_hz: args.live_rate,
                ..crate::live::LiveOptions::default()
            },
            ts,
            duration,
        ));
    }
    if !args.no_record {
        opts = opts.with_sink(patwin::sim::FileSink::new(out).every(record_every));
    }
    let summary = sim::run(setup, opts);
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let code = report(&args, &summary)?;
    if let Some(server) = live {
        linger(&server, args.live_linger, &summary);
        server.stop();
    }
    Ok(code)
}

/// Keeps the live server up after the run (not after an interrupt): `seconds`, or until
/// Ctrl-C.
fn linger(server: &crate::live::LiveServer, seconds: Option<f64>, summary: &Summary) {
    if summary.ending == Ending::Interrupted || seconds == Some(0.0) {
        return;
    }
    let flag = interrupt_flag();
    match seconds {
        Some(s) => eprintln!(
            "live: the run has ended; {} stays up {s} s (Ctrl-C to stop)",
            server.url()
        ),
        None => eprintln!(
            "live: the run has ended; {} shows its last state until Ctrl-C",
            server.url()
        ),
    }
    let started = std::time::Instant::now();
    while !flag.load(Ordering::SeqCst)
        && seconds.is_none_or(|s| started.elapsed().as_secs_f64() < s)
    {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

fn report(args: &RunArgs, summary: &Summary) -> anyhow::Result<i32> {
    let json = serde_json::to_string_pretty(summary)?;
    if let Some(path) = &args.summary {
        patwin::output::write_atomic(path, json.as_bytes())
            .with_context(|| format!("{}: cannot write the summary", path.display()))?;
    }
    // A run that failed before its first step (its recording could not start) has nothing to
    // summarize: the error line says it all.
    let nothing_ran = summary.steps == 0 && matches!(summary.ending, Ending::Failed(_));
    if args.json {
        println!("{json}");
    } else if !args.quiet && !nothing_ran {
        print!("{}", summary.table());
    }
    match &summary.ending {
        Ending::Failed(r) if nothing_ran => eprintln!("error: {r}"),
        Ending::Diverged(r) => eprintln!(
            "diverged: {}: {r}{}",
            args.scenario.display(),
            if args.no_record {
                ""
            } else {
                " (recording kept)"
            }
        ),
        Ending::Failed(r) => eprintln!("error: {}: {r}", args.scenario.display()),
        Ending::Interrupted if args.no_record => eprintln!("interrupted"),
        Ending::Interrupted => eprintln!("interrupted: the recording holds what ran"),
        Ending::ProtectiveStop => {
            if let Some(t) = &summary.protective_stop {
                eprintln!(
                    "protective stop: {} contact force {:.1} N at {:.4} s ({})",
                    t.body, t.force_n, t.time_s, t.reason
                );
            }
        }
        Ending::Completed => {}
    }
    if matches!(summary.ending, Ending::Completed | Ending::ProtectiveStop)
        && let Some(first) = summary.failures.first()
    {
        eprintln!(
            "verdict: {}: FAIL ({} reason{}): {}",
            args.scenario.display(),
            summary.failures.len(),
            if summary.failures.len() == 1 { "" } else { "s" },
            first.what
        );
    }
    Ok(exit_code(summary))
}
