//! Recording size: which zstd level and chunk size the recorder uses, measured on real patwin
//! traffic (issue 24; the table and the decision are in docs/recording.md).
//!
//! `cargo bench --bench zstd_choice` (4-5 minutes on the 2-core VM under other engineers' load;
//! Linux: thread CPU times come from `getrusage`). For pvaf (the wall, one joint in task space)
//! and the tuned pvai (three joints in task space, the operator's fingertip pressing the
//! forearm; Table III's pvai diverges at 12 s, README "Tuned variants") it
//! 1. runs the scenario and keeps the ticks of a 2 s window (pvaf 10-12 s: PVAF after the
//!    start-up, pressing the wall; tuned pvai 36-38 s: the touch), and records them with the
//!    real [`Recorder`] (as shipped: zstd level 1, 1 MiB chunks);
//! 2. the table, in rounds (`ZSTD_CHOICE_ROUNDS`, default 3; 0 skips it) that each take every
//!    choice once, so that the machine's changing load falls on all of them alike; medians:
//!    - the shipped recorder thread's CPU per tick on those ticks (process CPU minus the pushing
//!      thread's): encoding plus writing;
//!    - the file's messages re-written with `mcap::Writer` under each compression (none, lz4,
//!      zstd 1, 3, 6, 9) × chunk size (256 KiB, 1 MiB, 4 MiB), as `record::writer` writes them
//!      (same calls, a 1 MiB `BufWriter` on a file, compression on the calling thread): the
//!      writing thread's CPU per tick and the bytes per tick. The recorder thread's cost under
//!      a choice is the encoding (the shipped recorder minus the shipped choice's write, in the
//!      same round) plus that choice's write;
//!    - [`read_recording`] of every compression's 1 MiB file and of zstd 1's at each chunk size
//!      (wall and process CPU), and the decoding of one chunk from the middle of the file (what
//!      a player such as Foxglove does to seek there);
//! 3. criterion on the headline comparisons: `write/<scenario>/<choice>` for none, lz4, zstd 1
//!    and 3 at 1 MiB (the values are the writing thread's CPU µs per tick, not wall time), and
//!    `read/<scenario>/zstd-1/<chunk>` (wall per file);
//! 4. 3 s of each scenario recorded as `patwin run` records it: the simulation thread's CPU per
//!    tick against the recorder thread's (the recorder bounds the real-time factor when it is
//!    the slower of the two).
//!
//! The `zstd_choice:` lines on stderr are the table.

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions};
use patwin::record::{Recorder, RecorderConfig, RunInfo, Tick, TickTopics, read_recording};
use patwin::sim::Sim;
use patwin::sim::sink::{SinkError, SinkReport, TickHeader, TickSink};

const TICK_S: f64 = 1e-4;
const KIB: u64 = 1024;
const MIB: u64 = 1024 * 1024;

fn tmp() -> PathBuf {
    std::env::temp_dir().join("patwin-bench-zstd")
}

/// CPU time (user + system) of the calling thread (`libc::RUSAGE_THREAD`) or of the whole
/// process, finished threads included (`libc::RUSAGE_SELF`). Linux accounts both from the
/// scheduler's runtime, to the microsecond.
fn cpu(who: libc::c_int) -> Duration {
    // SAFETY: getrusage writes only the struct it is handed; zeroed is a valid rusage.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(who, &mut u) };
    assert_eq!(rc, 0, "getrusage failed");
    let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    tv(u.ru_utime) + tv(u.ru_stime)
}

fn thread_cpu() -> Duration {
    cpu(libc::RUSAGE_THREAD)
}

fn process_cpu() -> Duration {
    cpu(libc::RUSAGE_SELF)
}

/// Keeps the run's [`RunInfo`] and the ticks of `[from, until)` ns.
struct Window {
    from_ns: u64,
    until_ns: u64,
    kept: Rc<RefCell<(Option<RunInfo>, Vec<Tick>)>>,
}

impl TickSink for Window {
    fn open(&mut self, run: &RunInfo) -> Result<(), SinkError> {
        self.kept.borrow_mut().0 = Some(run.clone());
        Ok(())
    }
    fn wants(&mut self, tick: &TickHeader) -> bool {
        (self.from_ns..self.until_ns).contains(&tick.time_ns)
    }
    fn push(&mut self, mut tick: Tick) -> Result<(), SinkError> {
        tick.topics = TickTopics::ALL; // a full-rate recording, as the shipped scenarios
        self.kept.borrow_mut().1.push(tick);
        Ok(())
    }
    fn close(&mut self) -> Result<SinkReport, SinkError> {
        Ok(SinkReport::Nothing)
    }
}

/// One recorded message, as the recorder wrote it.
struct Msg {
    channel: u16,
    sequence: u32,
    log_time: u64,
    data: Vec<u8>,
}

/// A scenario's window of real traffic: its ticks and the messages the recorder made of them.
struct Traffic {
    name: &'static str,
    run: RunInfo,
    ticks: Vec<Tick>,
    /// id, name, encoding, data.
    schemas: Vec<(u16, String, String, Vec<u8>)>,
    /// id, schema id, topic, message encoding.
    channels: Vec<(u16, u16, String, String)>,
    messages: Vec<Msg>,
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.json"))
}

/// Runs `name` to `until_s` and keeps the ticks from `from_s`; records them with the shipped
/// recorder (timing its thread) and reads back the messages it wrote.
fn traffic(name: &'static str, from_s: f64, until_s: f64) -> Traffic {
    let kept = Rc::new(RefCell::new((None, Vec::new())));
    let window = Window {
        from_ns: (from_s / TICK_S).round() as u64 * 100_000,
        until_ns: (until_s / TICK_S).round() as u64 * 100_000,
        kept: kept.clone(),
    };
    let mut sim = Sim::from_file(&scenario(name), Some(until_s))
        .unwrap()
        .with_sink(window);
    sim.run();
    let summary = sim.finish();
    assert!(
        matches!(summary.ending, patwin::sim::summary::Ending::Completed),
        "{name}: {:?}",
        summary.ending
    );
    let (run, ticks) = Rc::try_unwrap(kept).ok().unwrap().into_inner();
    let run = run.unwrap();
    let expect = ((until_s - from_s) / TICK_S).round() as usize;
    assert_eq!(ticks.len(), expect, "{name}: ticks in the window");

    let path = tmp().join(format!("{}-shipped.mcap", name.replace('/', "-")));
    record_shipped(&run, &ticks, &path);
    let bytes = std::fs::read(&path).unwrap();
    let mut schemas = BTreeMap::new();
    let mut channels = BTreeMap::new();
    let mut messages = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let ch = &m.channel;
        let schema = ch
            .schema
            .as_ref()
            .expect("every patwin channel has a schema");
        schemas.entry(schema.id).or_insert_with(|| {
            (
                schema.id,
                schema.name.clone(),
                schema.encoding.clone(),
                schema.data.to_vec(),
            )
        });
        channels.entry(ch.id).or_insert_with(|| {
            (
                ch.id,
                schema.id,
                ch.topic.clone(),
                ch.message_encoding.clone(),
            )
        });
        messages.push(Msg {
            channel: ch.id,
            sequence: m.sequence,
            log_time: m.log_time,
            data: m.data.into_owned(),
        });
    }
    Traffic {
        name,
        run,
        ticks,
        schemas: schemas.into_values().collect(),
        channels: channels.into_values().collect(),
        messages,
    }
}

/// Records `ticks` with the shipped [`Recorder`] to `path`; the recorder thread's CPU per tick
/// (µs): the process's CPU minus this (pushing) thread's. The ticks are cloned before the clock
/// starts.
fn record_shipped(run: &RunInfo, ticks: &[Tick], path: &Path) -> f64 {
    let copies = ticks.to_vec();
    let (p0, t0) = (process_cpu(), thread_cpu());
    let mut rec = Recorder::start(RecorderConfig {
        path: path.to_path_buf(),
        run: run.clone(),
        channel_capacity: 1 << 16,
    })
    .unwrap();
    for t in copies {
        rec.push(t).unwrap();
    }
    let stats = rec.finish().unwrap();
    let recorder = (process_cpu() - p0).saturating_sub(thread_cpu() - t0);
    assert_eq!(stats.ticks, ticks.len() as u64);
    recorder.as_secs_f64() * 1e6 / ticks.len() as f64
}

/// How chunks are compressed.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Codec {
    /// Stored uncompressed.
    None,
    /// lz4's default (fast) mode.
    Lz4,
    /// zstd at this level.
    Zstd(u32),
}

/// A compression and a chunk size (uncompressed bytes).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Choice {
    codec: Codec,
    chunk: u64,
    message_indexes: bool,
}

/// The shipped choice (record::writer).
const SHIPPED: Choice = Choice {
    codec: Codec::Zstd(1),
    chunk: MIB,
    message_indexes: true,
};

impl Choice {
    /// The mcap crate's compression and level.
    fn mcap(&self) -> (Option<Compression>, u32) {
        match self.codec {
            Codec::None => (None, 0),
            Codec::Lz4 => (Some(Compression::Lz4), 0),
            Codec::Zstd(level) => (Some(Compression::Zstd), level),
        }
    }

    fn label(&self) -> String {
        let c = match self.codec {
            Codec::Zstd(level) => format!("zstd-{level}"),
            Codec::Lz4 => "lz4".to_string(),
            Codec::None => "none".to_string(),
        };
        let k = self.chunk / KIB;
        let size = if k >= 1024 {
            format!("{}MiB", k / 1024)
        } else {
            format!("{k}KiB")
        };
        let idx = if self.message_indexes { "" } else { "-noidx" };
        format!("{c}/{size}{idx}")
    }
}

fn choices() -> Vec<Choice> {
    let mut v = Vec::new();
    for chunk in [256 * KIB, MIB, 4 * MIB] {
        for codec in [
            Codec::None,
            Codec::Lz4,
            Codec::Zstd(1),
            Codec::Zstd(3),
            Codec::Zstd(6),
            Codec::Zstd(9),
        ] {
            v.push(Choice {
                codec,
                chunk,
                message_indexes: true,
            });
        }
    }
    // What the per-chunk message indexes (16 B per message, uncompressed) cost.
    v.push(Choice {
        message_indexes: false,
        ..SHIPPED
    });
    v
}

/// Writes `t`'s messages under `choice` to `path` as record::writer does; (CPU time of this
/// thread, file size).
fn rewrite(t: &Traffic, choice: Choice, path: &Path) -> (Duration, u64) {
    let start = thread_cpu();
    let file = File::create(path).unwrap();
    let (compression, level) = choice.mcap();
    let mut w = WriteOptions::new()
        .compression(compression)
        .compression_level(level)
        .compression_threads(0)
        .chunk_size(Some(choice.chunk))
        .emit_message_indexes(choice.message_indexes)
        .library(format!("patwin-bench {}", mcap::LIBRARY_IDENTIFIER))
        .create(BufWriter::with_capacity(1 << 20, file))
        .unwrap();
    w.write_metadata(&Metadata {
        name: "scenario".into(),
        metadata: [("json".to_string(), t.run.scenario_json.clone())].into(),
    })
    .unwrap();
    let mut schema_ids = HashMap::new();
    for (id, name, encoding, data) in &t.schemas {
        schema_ids.insert(*id, w.add_schema(name, encoding, data).unwrap());
    }
    let mut channel_ids = HashMap::new();
    for (id, schema, topic, encoding) in &t.channels {
        let new = w
            .add_channel(schema_ids[schema], topic, encoding, &BTreeMap::new())
            .unwrap();
        channel_ids.insert(*id, new);
    }
    for m in &t.messages {
        let header = MessageHeader {
            channel_id: channel_ids[&m.channel],
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.log_time,
        };
        w.write_to_known_channel(&header, &m.data).unwrap();
    }
    w.finish().unwrap();
    let mut inner = w.into_inner();
    inner.flush().unwrap();
    let file = inner.into_inner().unwrap();
    let cpu = thread_cpu() - start;
    (cpu, file.metadata().unwrap().len())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Decodes every message of the middle chunk of `path` (a seek there); (ms, chunks in file).
fn seek_ms(path: &Path) -> (f64, usize) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let n = summary.chunk_indexes.len();
    let index = &summary.chunk_indexes[n / 2];
    let mut times = Vec::new();
    for _ in 0..9 {
        let t0 = Instant::now();
        let mut count = 0usize;
        for m in summary.stream_chunk(&bytes, index).unwrap() {
            count += std::hint::black_box(m.unwrap()).data.len().min(1);
        }
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        assert!(count > 0);
    }
    (median(&mut times), n)
}

/// A real run of `seconds` of `name`, recorded: the simulation thread's and the recorder
/// thread's CPU per tick, wall per tick, the loop's waits (medians of 3; the waits of the last).
fn real_run(name: &str, seconds: f64) -> (f64, f64, f64, u64) {
    let path = tmp().join(format!("{}-run.mcap", name.replace('/', "-")));
    let ticks = (seconds / TICK_S).round();
    let (mut sim_us, mut rec_us, mut wall_us, mut waits) = (vec![], vec![], vec![], 0);
    for _ in 0..3 {
        let mut sim = Sim::from_file(&scenario(name), Some(seconds))
            .unwrap()
            .recording(&path);
        let (p0, t0, w0) = (process_cpu(), thread_cpu(), Instant::now());
        sim.run();
        let summary = sim.finish();
        let wall = w0.elapsed();
        let this = thread_cpu() - t0;
        let recorder = (process_cpu() - p0).saturating_sub(this);
        assert_eq!(summary.steps as f64, ticks);
        waits = summary.recording.as_ref().map_or(0, |r| r.waits);
        sim_us.push(this.as_secs_f64() * 1e6 / ticks);
        rec_us.push(recorder.as_secs_f64() * 1e6 / ticks);
        wall_us.push(wall.as_secs_f64() * 1e6 / ticks);
    }
    (
        median(&mut sim_us),
        median(&mut rec_us),
        median(&mut wall_us),
        waits,
    )
}

/// The rows `read_recording` reads: every compression at 1 MiB, and zstd 1 at every chunk size.
fn read_row(c: &Choice) -> bool {
    c.message_indexes && (c.chunk == MIB || c.codec == Codec::Zstd(1))
}

fn file(t: &Traffic, ci: usize) -> PathBuf {
    tmp().join(format!("{}-{ci}.mcap", t.name.replace('/', "-")))
}

/// One table row's measurements, one value per round.
#[derive(Default)]
struct Row {
    write_us: Vec<f64>,
    bytes: u64,
    read_ms: Vec<f64>,
    read_cpu_ms: Vec<f64>,
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

/// The table, measured in `rounds` rounds that each take every choice once (the machine's load
/// changes from minute to minute: alternating keeps the comparison fair); medians.
fn table(traffics: &[Traffic], choices: &[Choice], rounds: usize) {
    let shipped = choices.iter().position(|&c| c == SHIPPED).unwrap();
    let mut rows: Vec<Vec<Row>> = traffics
        .iter()
        .map(|_| choices.iter().map(|_| Row::default()).collect())
        .collect();
    let mut recorder: Vec<Vec<f64>> = vec![Vec::new(); traffics.len()];
    let mut encode: Vec<Vec<f64>> = vec![Vec::new(); traffics.len()];
    for _ in 0..rounds {
        for (ti, t) in traffics.iter().enumerate() {
            let n = t.ticks.len() as f64;
            let rec = record_shipped(&t.run, &t.ticks, &tmp().join("shipped-again.mcap"));
            for (ci, &choice) in choices.iter().enumerate() {
                let (cpu, bytes) = rewrite(t, choice, &file(t, ci));
                let row = &mut rows[ti][ci];
                row.write_us.push(cpu.as_secs_f64() * 1e6 / n);
                row.bytes = bytes;
            }
            recorder[ti].push(rec);
            encode[ti].push(rec - rows[ti][shipped].write_us.last().unwrap());
            for (ci, choice) in choices.iter().enumerate() {
                if !read_row(choice) {
                    continue;
                }
                let (p0, w0) = (process_cpu(), Instant::now());
                let rec = read_recording(file(t, ci), &[]).unwrap();
                let row = &mut rows[ti][ci];
                row.read_ms.push(w0.elapsed().as_secs_f64() * 1e3);
                row.read_cpu_ms
                    .push((process_cpu() - p0).as_secs_f64() * 1e3);
                assert_eq!(rec.table("/joints").unwrap().len(), t.ticks.len());
            }
        }
    }
    for (ti, t) in traffics.iter().enumerate() {
        let n = t.ticks.len() as f64;
        let encode = median(&mut encode[ti]);
        eprintln!(
            "zstd_choice: {}: the shipped recorder thread {:.2} µs CPU/tick (encoding {encode:.2}, \
             the rest writing), {} rounds",
            t.name,
            median(&mut recorder[ti]),
            rounds,
        );
        eprintln!(
            "zstd_choice: {:<10} {:<20} {:>15} {:>11} {:>7} {:>7} {:>7} {:>17} seek ms (chunks)",
            "",
            "choice",
            "write µs (range)",
            "recorder µs",
            "B/tick",
            "size %",
            "MiB/min",
            "read ms (CPU ms)",
        );
        let shipped_bytes = rows[ti][shipped].bytes as f64;
        for (ci, choice) in choices.iter().enumerate() {
            let row = &mut rows[ti][ci];
            let write = median(&mut row.write_us);
            let range = format!(
                "{write:.2} ({:.1}-{:.1})",
                row.write_us[0],
                row.write_us[row.write_us.len() - 1]
            );
            let (read, seek) = if read_row(choice) {
                let (ms, chunks) = seek_ms(&file(t, ci));
                (
                    format!(
                        "{:.0} ({:.0})",
                        median(&mut row.read_ms),
                        median(&mut row.read_cpu_ms)
                    ),
                    format!("{ms:.2} ({chunks})"),
                )
            } else {
                ("-".into(), "-".into())
            };
            let bytes = row.bytes as f64;
            eprintln!(
                "zstd_choice: {:<10} {:<20} {:>15} {:>11.2} {:>7.0} {:>7.1} {:>7.0} {:>17} {}",
                t.name,
                choice.label(),
                range,
                encode + write,
                bytes / n,
                100.0 * bytes / shipped_bytes,
                bytes / n * 600_000.0 / MIB as f64,
                read,
                seek,
            );
        }
    }
}

fn bench(c: &mut Criterion) {
    std::fs::create_dir_all(tmp()).unwrap();
    let cpu_name = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_default();
    eprintln!(
        "zstd_choice: machine: {} cores ({cpu_name}), load average {}",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        load_average()
    );
    let traffics = [
        traffic("pvaf", 10.0, 12.0),
        traffic("tuned/pvai", 36.0, 38.0),
    ];
    for t in &traffics {
        let n = t.ticks.len() as f64;
        let raw: usize = t.messages.iter().map(|m| m.data.len()).sum();
        eprintln!(
            "zstd_choice: {}: {} ticks, {} controlled joints, {:.1} messages and {:.0} B of \
             message data per tick",
            t.name,
            t.ticks.len(),
            t.run.controlled_joints.len(),
            t.messages.len() as f64 / n,
            raw as f64 / n,
        );
    }
    let choices = choices();
    // ZSTD_CHOICE_ROUNDS=0 skips the table (only criterion's benches and the real runs).
    let rounds = std::env::var("ZSTD_CHOICE_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(3);
    if rounds > 0 {
        table(&traffics, &choices, rounds);
    }

    // Criterion on the headline comparisons: the codecs at 1 MiB (CPU µs per tick of the
    // writing thread), and reading the zstd-1 file of each chunk size (wall).
    let mut group = c.benchmark_group("write");
    group.sample_size(10);
    group.sampling_mode(SamplingMode::Flat);
    group.warm_up_time(Duration::from_millis(300));
    group.measurement_time(Duration::from_secs(1));
    for t in &traffics {
        let n = t.ticks.len() as f64;
        for (ci, &choice) in choices.iter().enumerate() {
            let headline = matches!(choice.codec, Codec::None | Codec::Lz4 | Codec::Zstd(1 | 3));
            if choice.chunk != MIB || !choice.message_indexes || !headline {
                continue;
            }
            let path = file(t, ci);
            group.bench_function(format!("{}/{}", t.name, choice.label()), |b| {
                b.iter_custom(|iters| {
                    let total: Duration = (0..iters).map(|_| rewrite(t, choice, &path).0).sum();
                    total.div_f64(n)
                })
            });
        }
    }
    group.finish();
    let mut group = c.benchmark_group("read");
    group.sample_size(10);
    group.sampling_mode(SamplingMode::Flat);
    group.warm_up_time(Duration::from_millis(300));
    group.measurement_time(Duration::from_secs(1));
    for t in &traffics {
        for (ci, &choice) in choices.iter().enumerate() {
            if choice.codec != Codec::Zstd(1) || !choice.message_indexes {
                continue;
            }
            let path = file(t, ci);
            rewrite(t, choice, &path);
            group.bench_function(format!("{}/{}", t.name, choice.label()), |b| {
                b.iter(|| read_recording(&path, &[]).unwrap())
            });
        }
    }
    group.finish();

    // The real-time factor: the simulation thread against the recorder thread.
    for name in ["pvaf", "tuned/pvai"] {
        let (sim, rec, wall, waits) = real_run(name, 3.0);
        eprintln!(
            "zstd_choice: {name}: a 3 s recorded run (shipped choice): simulation thread \
             {sim:.2} µs CPU/tick, recorder thread {rec:.2} µs CPU/tick, wall {wall:.2} µs/tick \
             ({:.1}x real time), {waits} waits",
            100.0 / wall
        );
    }
    eprintln!("zstd_choice: load average at the end {}", load_average());
    let _ = std::fs::remove_dir_all(tmp());
}

criterion_group! {
    name = benches;
    // Criterion's plots need fonts that this build's plotters does not carry.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
