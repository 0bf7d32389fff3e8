//! The MCAP side of the recorder: owns the file and the `mcap::Writer`, and writes what the
//! [`TickEncoder`] makes of every tick. Runs on the recorder thread (see [`super::Recorder`]).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crossbeam_channel::Receiver;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, McapError, WriteOptions};

use super::encode::{self, EncodeError, N_CHANNELS, ROBOT_DESCRIPTION, TickEncoder};
use super::tick::{SceneEntity, Tick};
use super::{RecordError, RecorderConfig};

/// What the simulation thread sends to the recorder thread. Ticks go in batches
/// ([`super::BATCH_TICKS`]): one channel operation, and at most one wake-up of a waiting recorder
/// thread, per batch instead of per tick.
pub(crate) enum Cmd {
    Ticks(Vec<Tick>),
    Scene {
        time_ns: u64,
        entities: Vec<SceneEntity>,
    },
}

/// Totals the recorder thread hands back when it is done.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WriterReport {
    pub messages: u64,
    pub bytes: u64,
}

/// zstd level of the chunks: 1, measured against none, lz4 and zstd 3, 6, 9 on real traffic
/// (`cargo bench --bench zstd_choice`, docs/recording.md; 2 cores, `nproc` 2, `lscpu` "AMD
/// EPYC" family 25 model 1 under KVM, other builds running: load average 5-9). At 1 MiB chunks
/// level 1 writes pvaf's 785 B/tick (one joint in task space) and the tuned pvai's 1394 B/tick
/// (three) for 6.9 and 9.5 µs CPU per tick on the recorder thread (10.0 and 13.5 µs with the
/// encoding); level 3 is 3.6-3.7 % smaller for 58-71 % more write CPU (+40-50 % of the thread),
/// 6 and 9 4-5 % smaller for 3.8-5.8x: full-precision f64 telemetry is mostly incompressible
/// mantissa bits. Level 1 keeps the recorder thread below the simulation thread (10.3 against
/// 14.5 µs/tick in a pvaf run). A 10 s `patwin run` (temporary builds) took 18 % (pvaf) and
/// 15 % (pvai) longer at level 3, with waits on the recorder in 3 of 6 runs, and 49-85 % longer
/// at level 6 (the recorder is the bottleneck: 700-1000 waits). lz4 writes 16-22 % faster but
/// 13-18 % larger, no compression 3x faster but 1.9-2.3x larger. Multithreaded zstd was slower
/// (each chunk ends in a flush that waits for the worker).
const ZSTD_LEVEL: u32 = 1;
/// Uncompressed chunk size (bytes): about 0.04-0.07 s of a run per chunk. Measured against
/// 256 KiB and 4 MiB (zstd 1): sizes within 0.5 %; 256 KiB costs 15-18 % more write CPU (more
/// chunk and index records), 4 MiB no less CPU (zstd 3 and above: more) and seeking (decoding
/// one chunk, what Foxglove does to seek) 14-15 ms against 1.5-2.1 ms (256 KiB: 0.4 ms);
/// `read_recording` takes the same time at all three (within the noise, 10 %). Foxglove asks
/// for chunks of 4 MB or less; 1 MiB is also the `mcap` crate's default.
const CHUNK_SIZE: u64 = 1024 * 1024;

pub(crate) struct Sink {
    out: McapOut,
    encoder: TickEncoder,
}

/// The file and its channels: where the encoder's messages go.
struct McapOut {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    /// The target, locked; the writer fills its temporary file until `finish` renames it.
    claim: crate::output::Claim,
    channel_ids: [u16; N_CHANNELS],
    sequences: [u32; N_CHANNELS],
    messages: u64,
}

/// An `mcap` error as text, with the underlying I/O error (the `mcap` message alone does not say
/// which one).
fn mcap_reason(err: &McapError) -> String {
    match err {
        McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    }
}

fn write_err(path: &Path, what: &str, err: impl std::fmt::Display) -> RecordError {
    RecordError::Write {
        path: path.to_path_buf(),
        reason: format!("{what}: {err}"),
    }
}

impl Sink {
    /// Opens (truncates) the file and writes what every recording starts with: metadata records
    /// `scenario` and `patwin`, the schemas and channels, `/robot_description` and `/scene` at
    /// t = 0.
    pub fn create(cfg: &RecorderConfig) -> Result<Sink, RecordError> {
        let path = cfg.path.clone();
        let create_err = |source| RecordError::Create {
            path: path.clone(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(create_err)?;
        }
        let claim = crate::output::Claim::new(&path).map_err(|e| RecordError::Claim {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        let file = File::create(claim.temp()).map_err(create_err)?;
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            // Compress on this (the recorder) thread only: the simulation owns the other core.
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE))
            .library(format!(
                "patwin/{} {}",
                env!("CARGO_PKG_VERSION"),
                mcap::LIBRARY_IDENTIFIER
            ));
        let writer = options
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(|e| write_err(&path, "writing the MCAP header", mcap_reason(&e)))?;

        let mut out = McapOut {
            writer,
            path,
            claim,
            channel_ids: [0; N_CHANNELS],
            sequences: [0; N_CHANNELS],
            messages: 0,
        };
        out.metadata("scenario", [("json", cfg.run.scenario_json.as_str())])?;
        out.metadata("patwin", [("version", env!("CARGO_PKG_VERSION"))])?;
        // The units of the `task_*` fields: the axes, and the arc's radius for an arc.
        let axes = cfg.run.task_axes.join(",");
        let radius = cfg.run.arc_radius_m.map(|r| format!("{r}"));
        let mut task = vec![("axes", axes.as_str())];
        if let Some(r) = &radius {
            task.push(("arc_radius_m", r.as_str()));
        }
        out.metadata("task_space", task)?;
        for (slot, topic, def) in encode::channels(&cfg.run) {
            let schema_id = out
                .writer
                .add_schema(&def.name, def.encoding, &def.data)
                .map_err(|e| write_err(&out.path, "adding a schema", mcap_reason(&e)))?;
            out.channel_ids[slot] = out
                .writer
                .add_channel(schema_id, topic, def.message_encoding, &BTreeMap::new())
                .map_err(|e| write_err(&out.path, "adding a channel", mcap_reason(&e)))?;
        }
        out.write_raw(
            ROBOT_DESCRIPTION,
            0,
            &TickEncoder::robot_description(&cfg.run.urdf_text),
        )?;
        let mut sink = Sink {
            out,
            encoder: TickEncoder::new(&cfg.run),
        };
        sink.write_scene(0, cfg.run.scene.clone())?;
        Ok(sink)
    }

    /// Writes the every-tick topics and, when the tick carries poses, `/tf`.
    pub fn write_tick(&mut self, tick: &Tick) -> Result<(), RecordError> {
        let out = &mut self.out;
        let result = self
            .encoder
            .write_tick(tick, &mut |slot, t, data| out.write_raw(slot, t, data));
        result.map_err(|e| self.out.encode_err(e))
    }

    /// Writes a `/scene` update (entities, and deletions of the ids that disappeared).
    pub fn write_scene(
        &mut self,
        time_ns: u64,
        entities: Vec<SceneEntity>,
    ) -> Result<(), RecordError> {
        let out = &mut self.out;
        let result = self
            .encoder
            .write_scene(time_ns, entities, &mut |slot, t, data| {
                out.write_raw(slot, t, data)
            });
        result.map_err(|e| self.out.encode_err(e))
    }

    /// Finalizes the file (last chunk, summary with statistics, chunk and metadata indexes,
    /// footer), flushes it and returns the totals.
    pub fn finish(self) -> Result<WriterReport, RecordError> {
        self.out.finish()
    }
}

impl McapOut {
    fn metadata<'a>(
        &mut self,
        name: &str,
        entries: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<(), RecordError> {
        let metadata = Metadata {
            name: name.to_string(),
            metadata: entries
                .into_iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        };
        self.writer
            .write_metadata(&metadata)
            .map_err(|e| write_err(&self.path, "writing metadata", mcap_reason(&e)))
    }

    fn write_raw(&mut self, slot: usize, time_ns: u64, data: &[u8]) -> Result<(), RecordError> {
        let header = MessageHeader {
            channel_id: self.channel_ids[slot],
            sequence: self.sequences[slot],
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.sequences[slot] = self.sequences[slot].wrapping_add(1);
        self.messages += 1;
        match self.writer.write_to_known_channel(&header, data) {
            Ok(()) => Ok(()),
            Err(e) => Err(write_err(&self.path, "writing", mcap_reason(&e))),
        }
    }

    fn encode_err(&self, e: EncodeError<RecordError>) -> RecordError {
        match e {
            EncodeError::Encode(reason) => write_err(&self.path, "encoding a message", reason),
            EncodeError::Output(e) => e,
        }
    }

    /// Finalizes the file (last chunk, summary with statistics, chunk and metadata indexes,
    /// footer), flushes it and returns the totals.
    pub fn finish(mut self) -> Result<WriterReport, RecordError> {
        self.writer
            .finish()
            .map_err(|e| write_err(&self.path, "finalizing", mcap_reason(&e)))?;
        let path = self.path.clone();
        let messages = self.messages;
        let mut inner = self.writer.into_inner();
        inner.flush().map_err(|e| write_err(&path, "flushing", e))?;
        let file = inner
            .into_inner()
            .map_err(|e| write_err(&path, "flushing", e.error()))?;
        let bytes = file
            .metadata()
            .map(|m| m.len())
            .map_err(|e| write_err(&path, "reading the file size", e))?;
        drop(file);
        // Complete: move it into place (until now it was the hidden temporary file).
        self.claim
            .commit()
            .map_err(|e| write_err(&path, "finalizing", e))?;
        Ok(WriterReport { messages, bytes })
    }
}

/// The recorder thread: writes what arrives until every sender is gone (finish, drop) or a write
/// fails, then finalizes. On a failure the receiver is dropped at once, so the simulation's next
/// push sees the disconnect instead of filling the channel.
pub(crate) fn run(mut sink: Sink, rx: Receiver<Cmd>) -> Result<WriterReport, RecordError> {
    let mut failure = None;
    for cmd in rx.iter() {
        let result = match cmd {
            Cmd::Ticks(ticks) => ticks.iter().try_for_each(|t| sink.write_tick(t)),
            Cmd::Scene { time_ns, entities } => sink.write_scene(time_ns, entities),
        };
        if let Err(e) = result {
            failure = Some(e);
            break;
        }
    }
    drop(rx);
    // Finalize in every case: after a failed write the `mcap` writer refuses further writes, and
    // this reports that; otherwise it completes the file.
    let finished = sink.finish();
    match failure {
        Some(e) => Err(e),
        None => finished,
    }
}
