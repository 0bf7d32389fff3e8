//! The MCAP side of the recorder: owns the file and the `mcap::Writer`, encodes every tick into
//! the contract topics. Runs on the recorder thread (see [`super::Recorder`]).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crossbeam_channel::Receiver;
use foxglove::Encode;
use foxglove::messages::{FrameTransforms, SceneUpdate};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, McapError, WriteOptions};

use super::schema::{
    self, Command, Contact, Joints, Pa, SchemaDef, Task, TfLayout, custom_schema, foxglove_schema,
};
use super::tick::{PaSample, SceneEntity, Tick};
use super::{RecordError, RecorderConfig, topics};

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

/// zstd level of the chunks. Measured on the 2-core target, 6 joints with 2 controlled
/// (benches/record.rs): level 1 costs the recorder thread about 8 µs CPU per tick for 652 B/tick;
/// level 3 (zstd's default) about 35% more for 2% smaller files: full-precision f64 telemetry is
/// mostly incompressible mantissa bits. Multithreaded zstd was slower (each chunk ends in a
/// flush that waits for the worker).
const ZSTD_LEVEL: u32 = 1;
/// Uncompressed chunk size (bytes): about 0.1 s of a 6-joint run per chunk.
const CHUNK_SIZE: u64 = 1024 * 1024;

// Channel slots, in the order the channels are registered.
const JOINTS: usize = 0;
const PA: usize = 1;
const COMMAND: usize = 2;
const TASK: usize = 3;
const CONTACT: usize = 4;
const TF: usize = 5;
const ROBOT_DESCRIPTION: usize = 6;
const SCENE: usize = 7;
const TRUTH: usize = 8;
const N_CHANNELS: usize = 9;

pub(crate) struct Sink {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    /// The target, locked; the writer fills its temporary file until `finish` renames it.
    claim: crate::output::Claim,
    channel_ids: [u16; N_CHANNELS],
    sequences: [u32; N_CHANNELS],
    buf: Vec<u8>,
    joints_msg: Joints,
    pa_msg: Pa,
    truth_msg: Pa,
    command_msg: Command,
    contact_msg: Contact,
    /// Names of the links a contact is on (`RecorderConfig::contact_links`).
    contact_links: Vec<String>,
    tf_layout: TfLayout,
    tf_msg: FrameTransforms,
    scene: Vec<SceneEntity>,
    messages: u64,
}

/// Replaces the contents of `dst` with `src`, keeping its allocation.
fn refill(dst: &mut Vec<f64>, src: &[f64]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// Refills a `patwin.Pa` message (`/pa` or `/truth`) from a tick's sample.
fn refill_pa(msg: &mut Pa, p: &PaSample) {
    refill(&mut msg.position, &p.position);
    refill(&mut msg.position_periodic, &p.position_periodic);
    refill(&mut msg.position_aperiodic, &p.position_aperiodic);
    refill(&mut msg.velocity, &p.velocity);
    refill(&mut msg.velocity_periodic, &p.velocity_periodic);
    refill(&mut msg.velocity_aperiodic, &p.velocity_aperiodic);
    refill(&mut msg.force, &p.force);
    refill(&mut msg.force_periodic, &p.force_periodic);
    refill(&mut msg.force_aperiodic, &p.force_aperiodic);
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

        let tf_layout = TfLayout::new(&cfg.urdf_text, &cfg.link_names, &cfg.base_frame);
        let tf_msg = tf_layout.template();
        let mut sink = Sink {
            writer,
            path,
            claim,
            channel_ids: [0; N_CHANNELS],
            sequences: [0; N_CHANNELS],
            buf: Vec::with_capacity(4096),
            joints_msg: Joints {
                name: cfg.joint_names.clone(),
                ..Joints::default()
            },
            pa_msg: Pa {
                joint: cfg.controlled_joints.clone(),
                ..Pa::default()
            },
            truth_msg: Pa {
                joint: cfg.controlled_joints.clone(),
                ..Pa::default()
            },
            command_msg: Command::default(),
            contact_msg: Contact::default(),
            contact_links: cfg.contact_links.clone(),
            tf_layout,
            tf_msg,
            scene: Vec::new(),
            messages: 0,
        };
        sink.metadata("scenario", [("json", cfg.scenario_json.as_str())])?;
        sink.metadata("patwin", [("version", env!("CARGO_PKG_VERSION"))])?;

        let defs: [(usize, &str, SchemaDef); N_CHANNELS] = [
            (JOINTS, topics::JOINTS, custom_schema::<Joints>()),
            (PA, topics::PA, custom_schema::<Pa>()),
            (COMMAND, topics::COMMAND, custom_schema::<Command>()),
            (TASK, topics::TASK, custom_schema::<Task>()),
            (CONTACT, topics::CONTACT, custom_schema::<Contact>()),
            (TF, topics::TF, foxglove_schema::<FrameTransforms>()),
            (
                ROBOT_DESCRIPTION,
                topics::ROBOT_DESCRIPTION,
                schema::robot_description_schema(),
            ),
            (SCENE, topics::SCENE, foxglove_schema::<SceneUpdate>()),
            (TRUTH, topics::TRUTH, custom_schema::<Pa>()),
        ];
        for (slot, topic, def) in defs {
            let schema_id = sink
                .writer
                .add_schema(&def.name, def.encoding, &def.data)
                .map_err(|e| write_err(&sink.path, "adding a schema", mcap_reason(&e)))?;
            sink.channel_ids[slot] = sink
                .writer
                .add_channel(schema_id, topic, def.message_encoding, &BTreeMap::new())
                .map_err(|e| write_err(&sink.path, "adding a channel", mcap_reason(&e)))?;
        }

        let mut urdf = Vec::with_capacity(cfg.urdf_text.len() + 4);
        schema::encode_ros1_string(&cfg.urdf_text, &mut urdf);
        sink.write_raw(ROBOT_DESCRIPTION, 0, &urdf)?;
        sink.write_scene(0, cfg.scene.clone())?;
        Ok(sink)
    }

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

    fn write_msg<T: Encode>(
        &mut self,
        slot: usize,
        time_ns: u64,
        msg: &T,
    ) -> Result<(), RecordError> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let result = match msg.encode(&mut buf) {
            Ok(()) => self.write_raw(slot, time_ns, &buf),
            Err(e) => Err(write_err(&self.path, "encoding a message", e)),
        };
        self.buf = buf;
        result
    }

    /// Writes the every-tick topics and, when the tick carries poses, `/tf`.
    pub fn write_tick(&mut self, tick: &Tick) -> Result<(), RecordError> {
        let t = tick.time_ns;
        // The messages live in the sink and are refilled: no allocation per tick once their
        // buffers have grown to the arm's width.
        let mut joints = std::mem::take(&mut self.joints_msg);
        let j = &tick.joints;
        refill(&mut joints.position, &j.position);
        refill(&mut joints.velocity, &j.velocity);
        refill(&mut joints.velocity_measured, &j.velocity_measured);
        refill(&mut joints.torque, &j.torque);
        refill(&mut joints.current, &j.current);
        let result = self.write_msg(JOINTS, t, &joints);
        self.joints_msg = joints;
        result?;

        let mut pa = std::mem::take(&mut self.pa_msg);
        refill_pa(&mut pa, &tick.pa);
        let result = self.write_msg(PA, t, &pa);
        self.pa_msg = pa;
        result?;

        let mut truth = std::mem::take(&mut self.truth_msg);
        refill_pa(&mut truth, &tick.truth);
        let result = self.write_msg(TRUTH, t, &truth);
        self.truth_msg = truth;
        result?;

        let mut command = std::mem::take(&mut self.command_msg);
        let c = &tick.command;
        command.mode = c.mode;
        refill(&mut command.position_periodic, &c.position_periodic);
        refill(&mut command.position_aperiodic, &c.position_aperiodic);
        refill(&mut command.velocity_periodic, &c.velocity_periodic);
        refill(&mut command.velocity_aperiodic, &c.velocity_aperiodic);
        refill(&mut command.force_periodic, &c.force_periodic);
        refill(&mut command.force_aperiodic, &c.force_aperiodic);
        command.rho = c.rho;
        let result = self.write_msg(COMMAND, t, &command);
        self.command_msg = command;
        result?;

        let msg = Task {
            tool_position: tick.task.tool_position,
            tool_position_command: tick.task.tool_position_command,
        };
        self.write_msg(TASK, t, &msg)?;

        let mut contact = std::mem::take(&mut self.contact_msg);
        let c = &tick.contact;
        contact.wall_force = c.wall_force;
        contact.operator_force = c.operator_force;
        contact.protective_stop = c.protective_stop;
        let names = &self.contact_links;
        let place = |at: Option<([f64; 3], u16)>, point: &mut [f64; 3], link: &mut String| {
            link.clear();
            match at {
                Some((p, l)) => {
                    *point = p;
                    link.push_str(names.get(l as usize).map_or("", String::as_str));
                }
                None => *point = [f64::NAN; 3],
            }
        };
        place(c.wall_at, &mut contact.wall_point, &mut contact.wall_link);
        place(
            c.operator_at,
            &mut contact.operator_point,
            &mut contact.operator_link,
        );
        let result = self.write_msg(CONTACT, t, &contact);
        self.contact_msg = contact;
        result?;

        if let Some(poses) = &tick.poses {
            let mut tf = std::mem::take(&mut self.tf_msg);
            self.tf_layout.update(&mut tf, t, poses);
            let result = self.write_msg(TF, t, &tf);
            self.tf_msg = tf;
            result?;
        }
        Ok(())
    }

    /// Writes a `/scene` update (entities, and deletions of the ids that disappeared).
    pub fn write_scene(
        &mut self,
        time_ns: u64,
        entities: Vec<SceneEntity>,
    ) -> Result<(), RecordError> {
        let update = schema::scene_update(time_ns, &entities, &self.scene);
        self.scene = entities;
        self.write_msg(SCENE, time_ns, &update)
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
