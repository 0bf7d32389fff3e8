//! What consumes a run's ticks: a [`TickSink`]. The tick loop builds a [`Tick`] only when a
//! sink is attached, so a run without one (a sweep case) pays nothing for recording.
//!
//! Sinks: [`FileSink`] (the MCAP recording, every tick, never a drop) and [`ObserverSink`] (a
//! closure, for tests). A run may have several; each gets every tick.

use std::path::PathBuf;

use crate::record::tick::Tick;
use crate::record::{Recorder, RecorderConfig, RunInfo};
use crate::sim::summary::RecordingSummary;

/// What a sink reports when the run ends (for the summary).
#[derive(Debug, Clone, Default)]
pub enum SinkReport {
    /// Nothing to report.
    #[default]
    Nothing,
    /// A finished recording.
    Recording(RecordingSummary),
    /// What the live view sent and dropped.
    Live(crate::live::LiveSummary),
}

/// A consumer of the ticks of a run. A sink's error ends the run as failed (its message names
/// the file or the peer).
pub trait TickSink {
    /// Called once before the first tick.
    fn open(&mut self, run: &RunInfo) -> Result<(), String>;
    /// Called once per tick before [`TickSink::push`], with the tick's time and whether it
    /// carries poses: false skips the push (and the copy of the tick it would need).
    fn wants(&mut self, _time_ns: u64, _has_poses: bool) -> bool {
        true
    }
    /// Called with every tick the sink wants, in order.
    fn push(&mut self, tick: Tick) -> Result<(), String>;
    /// Called once when the run ends, also after an error or an interrupt.
    fn close(&mut self) -> Result<SinkReport, String>;
}

/// The MCAP recording of every tick ([`Recorder`]: a writer thread behind a bounded channel;
/// the loop waits when it is full, nothing is dropped).
pub struct FileSink {
    path: PathBuf,
    channel_capacity: usize,
    recorder: Option<Recorder>,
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
        }
    }
}

impl TickSink for FileSink {
    fn open(&mut self, run: &RunInfo) -> Result<(), String> {
        let cfg = RecorderConfig {
            path: self.path.clone(),
            run: run.clone(),
            channel_capacity: self.channel_capacity,
        };
        self.recorder = Some(Recorder::start(cfg).map_err(|e| e.to_string())?);
        Ok(())
    }

    fn push(&mut self, tick: Tick) -> Result<(), String> {
        match &mut self.recorder {
            Some(r) => r.push(tick).map_err(|e| e.to_string()),
            None => Err(format!(
                "{}: the recording is not open",
                self.path.display()
            )),
        }
    }

    fn close(&mut self) -> Result<SinkReport, String> {
        let Some(r) = self.recorder.take() else {
            return Ok(SinkReport::Nothing);
        };
        let st = r.finish().map_err(|e| e.to_string())?;
        Ok(SinkReport::Recording(RecordingSummary {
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
    fn open(&mut self, _run: &RunInfo) -> Result<(), String> {
        Ok(())
    }

    fn push(&mut self, tick: Tick) -> Result<(), String> {
        (self.0)(&tick);
        Ok(())
    }

    fn close(&mut self) -> Result<SinkReport, String> {
        Ok(SinkReport::Nothing)
    }
}
