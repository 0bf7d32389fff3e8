//! MCAP recording of a run, per the contract in docs/interfaces.md ("Recording (MCAP)").
//!
//! The simulation loop hands every tick to a [`Recorder`] as plain data ([`Tick`]); a recorder
//! thread behind a bounded channel encodes it (protobuf) and compresses it (zstd chunks) on the
//! other core. When the channel is full the loop waits (back-pressure, nothing is dropped) and
//! the recorder counts how often it had to. The file is finalized (summary, statistics, chunk
//! indexes) by [`Recorder::finish`], and by `Drop` when a run ends early (error, panic).
//!
//! Topics: `/joints`, `/pa`, `/truth`, `/command`, `/task`, `/contact` every tick (schemas
//! `patwin.Joints`, `patwin.Pa` (also `/truth`), ..., see [`schema`]); `/tf` (`foxglove.FrameTransforms`) on ticks that carry
//! poses; `/robot_description` (`std_msgs/String`, ROS 1 encoding, field `data` = the URDF) and
//! `/scene` (`foxglove.SceneUpdate`) at t = 0, `/scene` again on [`Recorder::update_scene`].
//! Metadata records `scenario` (`json`) and `patwin` (`version`). Log time = publish time =
//! simulation time in ns.
//!
//! Each `Recorder` writes its own file with its own `mcap::Writer`; nothing global is involved,
//! so several recorders can run in one process.
//!
//! [`read`] reads recordings back (summary, and the custom topics as columns for plotting).

pub mod encode;
pub mod read;
pub mod schema;
pub mod tick;
mod writer;

use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

use crossbeam_channel::{Sender, TrySendError};

pub use read::{
    Column, Recording, RecordingSummary, Table, TextColumn, TopicSummary, read_recording,
    read_series, summarize,
};
pub use tick::{
    CommandSample, CommandValues, ContactRecord, ContactSample, JointsSample, PaSample, Poses,
    SceneEntity, SceneShape, TaskSample, TaskUnitsSample, Tick, TickTopics, Values,
};

use writer::{Cmd, Sink, WriterReport};

/// Topic names of the contract.
pub mod topics {
    /// Joint states of the whole arm (`patwin.Joints`).
    pub const JOINTS: &str = "/joints";
    /// Periodic/aperiodic split of the controllers' beliefs (`patwin.Pa`).
    pub const PA: &str = "/pa";
    /// Commands per controlled joint and task axis (`patwin.Command`).
    pub const COMMAND: &str = "/command";
    /// Tool position, true and commanded (`patwin.Task`).
    pub const TASK: &str = "/task";
    /// Ground-truth contact forces and the safety monitor's state (`patwin.Contact`).
    pub const CONTACT: &str = "/contact";
    /// Link, operator and wall frames (`foxglove.FrameTransforms`).
    pub const TF: &str = "/tf";
    /// The URDF text, once at the start.
    pub const ROBOT_DESCRIPTION: &str = "/robot_description";
    /// The wall and the operator's body as primitives (`foxglove.SceneUpdate`).
    pub const SCENE: &str = "/scene";
    /// The twin's truth beside `/pa` (schema `patwin.Pa`): true angle, velocity and external
    /// reaction torque, separated by a PASF outside the control loop.
    pub const TRUTH: &str = "/truth";
    /// The named signals of a user's controller (`patwin.ControllerSignals`), every tick, in
    /// a run whose controller declares signals (no other run has the channel).
    pub const SIGNALS: &str = "/signals";
    /// The topics written on every tick.
    pub const EVERY_TICK: [&str; 6] = [JOINTS, PA, TRUTH, COMMAND, TASK, CONTACT];
    /// Every topic of the contract that every recording has (`/signals` is the one optional
    /// topic).
    pub const ALL: [&str; 9] = [
        JOINTS,
        PA,
        TRUTH,
        COMMAND,
        TASK,
        CONTACT,
        TF,
        ROBOT_DESCRIPTION,
        SCENE,
    ];
}

/// Errors of recording and reading back. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file (or its parent directories) cannot be created.
    #[error("cannot create recording {}: {source}", path.display())]
    Create {
        /// The recording.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The target is held by another run, or its lock cannot be taken (`reason` names it).
    #[error("{reason}")]
    Claim {
        /// The recording.
        path: PathBuf,
        /// Who holds it, or why the lock failed.
        reason: String,
    },
    /// Writing the file failed (on the recorder thread, or when it was finalized).
    #[error("writing recording {} failed: {reason}", path.display())]
    Write {
        /// The recording.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// The recorder thread panicked.
    #[error("recording {}: the recorder thread panicked", path.display())]
    WriterPanicked {
        /// The recording.
        path: PathBuf,
    },
    /// A tick does not fit the run (e.g. a sample of the wrong width).
    #[error("recording {}: {reason}", path.display())]
    InvalidTick {
        /// The recording.
        path: PathBuf,
        /// What does not fit.
        reason: String,
    },
    /// The file cannot be read back, or is not a valid recording.
    #[error("cannot read recording {}: {reason}", path.display())]
    Read {
        /// The recording.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl RecordError {
    fn read(path: &Path, reason: impl Into<String>) -> RecordError {
        RecordError::Read {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }
}

/// What describes a run before its first tick: what a recording (and the live view) needs
/// besides the ticks.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// The URDF text (`/robot_description`).
    pub urdf_text: String,
    /// The resolved scenario as JSON.
    pub scenario_json: String,
    /// Joint names in URDF joint order.
    pub joint_names: Vec<String>,
    /// Controlled joints (the width of `/pa` and `/command`).
    pub controlled_joints: Vec<String>,
    /// URDF link names, base first.
    pub link_names: Vec<String>,
    /// Frame of the robot's base.
    pub base_frame: String,
    /// The wall and the operator body at t = 0.
    pub scene: Vec<SceneEntity>,
    /// The names the ticks' contact links index.
    pub contact_links: Vec<String>,
    /// The scenario's task axes (`["arc"]`, `["x", "y", "z"]`; empty in joint units): the
    /// `task_axis` of `/pa`, `/truth` and `/command`.
    pub task_axes: Vec<String>,
    /// The arc's radius (m) when the task axis is the tool's arc (metadata `task_space`).
    pub arc_radius_m: Option<f64>,
    /// Whether the scenario has an operator and a wall (their frames are in `/tf` only then).
    pub has_operator: bool,
    /// Whether the scenario has a wall.
    pub has_wall: bool,
    /// The named signals the controller declared (`/signals`; empty: no such topic).
    pub signals: Vec<SignalSpec>,
    /// Ticks per recorded tick of the per-tick topics (1: every tick; the scenario's
    /// `record.rate_hz`).
    pub record_every: u64,
}

/// A named signal a controller records (topic `/signals`): its name and unit, as Foxglove
/// shows them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SignalSpec {
    /// The signal's name (e.g. `theta_hat_1`).
    pub name: String,
    /// Its unit (e.g. `rad`, `N m`; `-` for none).
    pub unit: String,
}

impl SignalSpec {
    /// A signal named `name` in `unit`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }
}

/// What a recording needs besides the ticks.
#[derive(Debug, Clone)]
pub struct RecorderConfig {
    /// Output file (parent directories are created; an existing file is replaced).
    pub path: PathBuf,
    /// The run: URDF (`/robot_description`), scenario (metadata `scenario`), names, `/scene`.
    pub run: RunInfo,
    /// Ticks the channel to the recorder thread holds before the loop has to wait.
    pub channel_capacity: usize,
}

/// Totals of a finished recording.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordStats {
    /// Messages written, all topics.
    pub messages: u64,
    /// Ticks recorded.
    pub ticks: u64,
    /// How often a batch of ticks (or a scene update) found the channel full and had to wait.
    pub waits: u64,
    /// File size (bytes).
    pub bytes: u64,
    /// The file written.
    pub path: PathBuf,
}

/// Ticks per batch sent to the recorder thread (6.4 ms of a 10 kHz run). Sending every tick
/// alone cost the simulation thread about 5 µs per tick in channel wake-ups (the recorder thread
/// keeps up, so it sleeps on an empty channel and every send has to wake it).
pub const BATCH_TICKS: usize = 64;

/// Writes one run to one MCAP file from a recorder thread. See the module docs.
pub struct Recorder {
    tx: Option<Sender<Cmd>>,
    /// Ticks not yet sent (fewer than [`BATCH_TICKS`]).
    pending: Vec<Tick>,
    thread: Option<JoinHandle<Result<WriterReport, RecordError>>>,
    path: PathBuf,
    shape: Shape,
    waits: u64,
    ticks: u64,
    last_time_ns: Option<u64>,
    scene: Vec<SceneEntity>,
    /// Set once the recorder thread has failed: later calls return it again.
    failed: Option<String>,
}

/// Array widths every tick must have (checked on push, so that a mismatch shows where it
/// happens rather than as a malformed file).
#[derive(Debug, Clone, Copy)]
struct Shape {
    joints: usize,
    controlled: usize,
    links: usize,
    contact_links: usize,
    task_axes: usize,
    signals: usize,
}

impl Recorder {
    /// Creates the file (and its parent directories), writes the metadata, schemas,
    /// `/robot_description` and `/scene` at t = 0, and starts the recorder thread.
    pub fn start(cfg: RecorderConfig) -> Result<Recorder, RecordError> {
        let sink = Sink::create(&cfg)?;
        // The channel holds batches: `channel_capacity` ticks, rounded up to whole batches.
        let batches = cfg.channel_capacity.max(1).div_ceil(BATCH_TICKS);
        let (tx, rx) = crossbeam_channel::bounded(batches);
        let thread = std::thread::Builder::new()
            .name("patwin-recorder".into())
            .spawn(move || writer::run(sink, rx))
            .map_err(|e| RecordError::Write {
                path: cfg.path.clone(),
                reason: format!("cannot start the recorder thread: {e}"),
            })?;
        Ok(Recorder {
            tx: Some(tx),
            pending: Vec::with_capacity(BATCH_TICKS),
            thread: Some(thread),
            path: cfg.path,
            shape: Shape {
                joints: cfg.run.joint_names.len(),
                controlled: cfg.run.controlled_joints.len(),
                links: cfg.run.link_names.len(),
                contact_links: cfg.run.contact_links.len(),
                task_axes: cfg.run.task_axes.len(),
                signals: cfg.run.signals.len(),
            },
            waits: 0,
            ticks: 0,
            last_time_ns: None,
            scene: cfg.run.scene,
            failed: None,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// How often the loop has had to wait for the recorder thread so far.
    pub fn waits(&self) -> u64 {
        self.waits
    }

    /// Hands one tick to the recorder thread (in batches of [`BATCH_TICKS`]). Waits while the
    /// channel is full (never drops).
    /// Errors: the tick's arrays do not match the configured joints/links, its time goes back,
    /// or the recorder thread has failed (e.g. disk full; the error names the file).
    pub fn push(&mut self, tick: Tick) -> Result<(), RecordError> {
        self.check(&tick)?;
        self.last_time_ns = Some(tick.time_ns);
        self.ticks += 1;
        self.pending.push(tick);
        if self.pending.len() >= BATCH_TICKS {
            self.flush()?;
        }
        Ok(())
    }

    /// Sends the pending ticks now.
    fn flush(&mut self) -> Result<(), RecordError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let batch = std::mem::replace(&mut self.pending, Vec::with_capacity(BATCH_TICKS));
        self.send(Cmd::Ticks(batch))
    }

    /// Publishes `/scene` again if `entities` differ from the last published scene. Its log time
    /// is `time_ns`, or the last tick's time if that is later (log times stay monotonic).
    pub fn update_scene(
        &mut self,
        time_ns: u64,
        entities: Vec<SceneEntity>,
    ) -> Result<(), RecordError> {
        if entities == self.scene {
            return Ok(());
        }
        self.scene = entities.clone();
        let time_ns = time_ns.max(self.last_time_ns.unwrap_or(0));
        self.flush()?;
        self.send(Cmd::Scene { time_ns, entities })
    }

    /// Ends the recording: waits for the recorder thread to write what is queued and to finalize
    /// the file (summary, statistics, chunk indexes).
    pub fn finish(mut self) -> Result<RecordStats, RecordError> {
        self.close()
    }

    fn check(&self, tick: &Tick) -> Result<(), RecordError> {
        if let Some(reason) = &self.failed {
            return Err(RecordError::Write {
                path: self.path.clone(),
                reason: reason.clone(),
            });
        }
        if let Some(last) = self.last_time_ns
            && tick.time_ns < last
        {
            return Err(self.invalid(format!(
                "tick time {} ns is before the previous tick's {} ns",
                tick.time_ns, last
            )));
        }
        let Shape {
            joints,
            controlled,
            links,
            contact_links,
            task_axes,
            signals,
        } = self.shape;
        let j = &tick.joints;
        let c = &tick.command;
        let u = &tick.task_units;
        let per_joint = tick
            .pa
            .widths()
            .map(|(f, len)| ("pa", f, len))
            .into_iter()
            .chain(tick.truth.widths().map(|(f, len)| ("truth", f, len)))
            .chain(c.values.widths().map(|(f, len)| ("command", f, len)))
            .map(|(t, f, len)| (t, f, len, controlled));
        let per_axis =
            u.pa.widths()
                .map(|(f, len)| ("task_units.pa", f, len))
                .into_iter()
                .chain(
                    u.truth
                        .widths()
                        .map(|(f, len)| ("task_units.truth", f, len)),
                )
                .chain(
                    u.command
                        .widths()
                        .map(|(f, len)| ("task_units.command", f, len)),
                )
                .map(|(t, f, len)| (t, f, len, task_axes));
        for (topic, field, len, want) in per_joint.chain(per_axis) {
            if len != want {
                return Err(self.invalid(format!(
                    "tick at {} ns: {topic}.{field} has {len} values, expected {want}",
                    tick.time_ns
                )));
            }
        }
        let widths: [(&str, usize, usize); 7] = [
            ("signals", tick.signals.len(), signals),
            ("joints.position", j.position.len(), joints),
            ("joints.velocity", j.velocity.len(), joints),
            (
                "joints.velocity_measured",
                j.velocity_measured.len(),
                joints,
            ),
            ("joints.torque", j.torque.len(), joints),
            ("joints.current", j.current.len(), joints),
            (
                "poses.links",
                tick.poses.as_ref().map_or(links, |p| p.links.len()),
                links,
            ),
        ];
        for (field, got, want) in widths {
            if got != want {
                return Err(self.invalid(format!(
                    "tick at {} ns: {field} has {got} values, expected {want}",
                    tick.time_ns
                )));
            }
        }
        let names = contact_links;
        for (field, at) in [
            ("contact.wall_at", tick.contact.wall_at),
            ("contact.operator_at", tick.contact.operator_at),
        ] {
            if let Some((_, link)) = at
                && link as usize >= names
            {
                return Err(self.invalid(format!(
                    "tick at {} ns: {field} names link {link} of {names} contact links",
                    tick.time_ns
                )));
            }
        }
        Ok(())
    }

    fn invalid(&self, reason: String) -> RecordError {
        RecordError::InvalidTick {
            path: self.path.clone(),
            reason,
        }
    }

    fn send(&mut self, cmd: Cmd) -> Result<(), RecordError> {
        if let Some(reason) = &self.failed {
            return Err(RecordError::Write {
                path: self.path.clone(),
                reason: reason.clone(),
            });
        }
        let Some(tx) = &self.tx else {
            return Err(RecordError::Write {
                path: self.path.clone(),
                reason: "the recording is closed".into(),
            });
        };
        let cmd = match tx.try_send(cmd) {
            Ok(()) => return Ok(()),
            Err(TrySendError::Full(cmd)) => cmd,
            Err(TrySendError::Disconnected(_)) => return Err(self.thread_failed()),
        };
        self.waits += 1;
        match tx.send(cmd) {
            Ok(()) => Ok(()),
            Err(_) => Err(self.thread_failed()),
        }
    }

    /// The recorder thread has stopped on its own: join it and return its error.
    fn thread_failed(&mut self) -> RecordError {
        self.tx = None;
        let err = match self.join() {
            Err(e) => e,
            Ok(_) => RecordError::Write {
                path: self.path.clone(),
                reason: "the recorder thread stopped".into(),
            },
        };
        self.failed = Some(match &err {
            RecordError::Write { reason, .. } => reason.clone(),
            other => other.to_string(),
        });
        err
    }

    fn join(&mut self) -> Result<WriterReport, RecordError> {
        match self.thread.take() {
            None => Err(RecordError::Write {
                path: self.path.clone(),
                reason: self
                    .failed
                    .clone()
                    .unwrap_or_else(|| "the recording is closed".into()),
            }),
            Some(handle) => match handle.join() {
                Ok(result) => result,
                Err(_) => Err(RecordError::WriterPanicked {
                    path: self.path.clone(),
                }),
            },
        }
    }

    fn close(&mut self) -> Result<RecordStats, RecordError> {
        // What is pending goes first (an error here is the thread's, reported by the join).
        let _ = self.flush();
        // Dropping the sender ends the recorder thread's loop; it then finalizes the file.
        self.tx = None;
        let report = self.join()?;
        Ok(RecordStats {
            messages: report.messages,
            ticks: self.ticks,
            waits: self.waits,
            bytes: report.bytes,
            path: self.path.clone(),
        })
    }
}

impl Drop for Recorder {
    /// Finalizes the file when the recorder goes away without `finish` (early return on an
    /// error, a panic unwinding): what ran is kept.
    fn drop(&mut self) {
        if self.thread.is_some()
            && let Err(e) = self.close()
        {
            eprintln!("patwin: {e}");
        }
    }
}
