//! What consumes a run's ticks: a [`TickSink`]. The tick loop builds a [`Tick`] only when a
//! sink is attached, so a run without one (a sweep case) pays nothing for recording.
//!
//! Sinks: [`FileSink`] (the MCAP recording, every tick, never a drop) and [`ObserverSink`] (a
//! closure, for tests); others (the live view, a user's own) live outside `sim` and report
//! through [`SinkExtra`]. A run may have several; each gets every tick.

use std::path::PathBuf;
use std::sync::Arc;

use crate::record::tick::{Tick, TickTopics};
use crate::record::{RecordError, Recorder, RecorderConfig, RunInfo};
use crate::sim::summary::RecordingTotals;

/// The report of a sink that the simulation does not know (the live view's, a user's own): it
/// goes into the summary under [`SinkExtra::key`], and a caller that knows its type gets it back
/// with [`crate::sim::Summary::sink_report`].
pub trait SinkExtra: std::any::Any + std::fmt::Debug + Send + Sync {
    /// The summary's key for it (`live` for the live view).
    fn key(&self) -> &'static str;
    /// Its value in the summary's JSON.
    fn to_json(&self) -> serde_json::Value;
    /// Its line in the summary's text, if any.
    fn summary_line(&self) -> Option<String> {
        None
    }
}

/// What a sink reports when the run ends (for the summary).
#[derive(Debug, Clone, Default)]
pub enum SinkReport {
    /// Nothing to report.
    #[default]
    Nothing,
    /// A finished recording.
    Recording(RecordingTotals),
    /// Any other sink's report.
    Extra(Arc<dyn SinkExtra>),
}

/// Why a sink failed: it ends the run as failed, with this as the reason (naming the file or
/// the peer).
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// The recording failed (its file, and why).
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A tick came before the sink was opened.
    #[error("{0}: the sink is not open")]
    NotOpen(String),
    /// Another sink's failure: which sink, and its own error.
    #[error("{sink}: {source}")]
    Other {
        /// The sink's name.
        sink: &'static str,
        /// Its error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl SinkError {
    /// Another sink's failure, `source`, in the sink named `sink`.
    pub fn other(
        sink: &'static str,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Self::Other {
            sink,
            source: source.into(),
        }
    }
}

/// What a sink knows of a tick before it is built ([`TickSink::wants`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickHeader {
    /// The tick's log time (ns of simulated time).
    pub time_ns: u64,
    /// Whether it carries the poses (`/tf`).
    pub has_poses: bool,
    /// Whether the wall or the operator is in contact with the arm (or pushes it).
    pub in_contact: bool,
}

/// A consumer of the ticks of a run. A sink's error ends the run as failed.
pub trait TickSink {
    /// Called once before the first tick.
    fn open(&mut self, run: &RunInfo) -> Result<(), SinkError>;
    /// Called once per tick before [`TickSink::push`], with what is known of the tick before
    /// it is built (its time, whether it carries poses, whether the arm is in contact): false
    /// skips the push (and the copy of the tick it would need).
    fn wants(&mut self, tick: &TickHeader) -> bool {
        let _ = tick;
        true
    }
    /// Called with every tick the sink wants, in order.
    fn push(&mut self, tick: Tick) -> Result<(), SinkError>;
    /// Called once when the run ends, also after an error or an interrupt.
    fn close(&mut self) -> Result<SinkReport, SinkError>;
}

/// The MCAP recording ([`Recorder`]: a writer thread behind a bounded channel; the loop waits
/// when it is full, nothing is dropped): every tick, or at the scenario's `record.rate_hz`
/// ([`RunInfo::record_every`]; [`FileSink::every`] overrides it), with `/contact` at the tick
/// rate while a contact is active and on the tick after it ends.
pub struct FileSink {
    path: PathBuf,
    channel_capacity: usize,
    recorder: Option<Recorder>,
    /// Ticks per recorded tick, given here (else the run's).
    every_override: Option<u64>,
    every: u64,
    /// Ticks seen so far.
    seen: u64,
    /// The previous tick was in contact (its end is recorded too).
    was_in_contact: bool,
    /// What the tick being pushed writes.
    topics: TickTopics,
}

impl FileSink {
    /// Records to `path` (written atomically: see [`crate::output`]).
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self::with_capacity(path, 4096)
    }

    /// Records to `path` through a channel of `ticks` ticks.
    pub fn with_capacity(path: impl Into<PathBuf>, ticks: usize) -> Self {
        Self {
            path: path.into(),
            channel_capacity: ticks,
            recorder: None,
            every_override: None,
            every: 1,
            seen: 0,
            was_in_contact: false,
            topics: TickTopics::ALL,
        }
    }

    /// Records the per-tick topics every `ticks` ticks (1: every tick) whatever the scenario's
    /// `record.rate_hz` ([`crate::scenario::spec::RecordSpec::every_ticks`] turns a rate
    /// into ticks).
    pub fn every(mut self, ticks: u64) -> Self {
        self.every_override = Some(ticks.max(1));
        self
    }
}

impl TickSink for FileSink {
    fn open(&mut self, run: &RunInfo) -> Result<(), SinkError> {
        let cfg = RecorderConfig {
            path: self.path.clone(),
            run: run.clone(),
            channel_capacity: self.channel_capacity,
        };
        self.every = self.every_override.unwrap_or(run.record_every).max(1);
        self.recorder = Some(Recorder::start(cfg)?);
        Ok(())
    }

    fn wants(&mut self, tick: &TickHeader) -> bool {
        let k = self.seen;
        self.seen += 1;
        let contact = tick.in_contact || self.was_in_contact;
        self.was_in_contact = tick.in_contact;
        self.topics = TickTopics {
            every_tick: k.is_multiple_of(self.every),
            contact,
        };
        self.topics.every_tick || self.topics.contact || tick.has_poses
    }

    fn push(&mut self, mut tick: Tick) -> Result<(), SinkError> {
        tick.topics = self.topics;
        match &mut self.recorder {
            Some(r) => Ok(r.push(tick)?),
            None => Err(SinkError::NotOpen(self.path.display().to_string())),
        }
    }

    fn close(&mut self) -> Result<SinkReport, SinkError> {
        let Some(r) = self.recorder.take() else {
            return Ok(SinkReport::Nothing);
        };
        let st = r.finish()?;
        Ok(SinkReport::Recording(RecordingTotals {
            path: st.path.display().to_string(),
            messages: st.messages,
            bytes: st.bytes,
            waits: st.waits,
        }))
    }
}

/// Hands every tick to a closure (tests).
pub struct ObserverSink<F: FnMut(&Tick)>(pub F);

impl<F: FnMut(&Tick)> TickSink for ObserverSink<F> {
    fn open(&mut self, _run: &RunInfo) -> Result<(), SinkError> {
        Ok(())
    }

    fn push(&mut self, tick: Tick) -> Result<(), SinkError> {
        (self.0)(&tick);
        Ok(())
    }

    fn close(&mut self) -> Result<SinkReport, SinkError> {
        Ok(SinkReport::Nothing)
    }
}
