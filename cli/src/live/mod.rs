//! The live view: a run served over the Foxglove WebSocket protocol while it runs
//! (`patwin run --live`), with the recording's topics and schemas.
//!
//! - [`LiveServer::start`] binds the address before the run (a port in use is an error then,
//!   not half-way through), with the scenario and patwin's version in the server info that
//!   every client gets when it connects.
//! - [`LiveSink`] is a [`TickSink`]: on the simulation thread it picks the ticks to send
//!   (the per-tick topics at `rate_hz`, `/tf` at `tf_rate_hz`, and the run's last tick and
//!   last poses whatever the rates), paces the run against the wall clock if asked, and hands
//!   them to the live thread through a bounded queue. When the queue is full the tick is
//!   dropped and counted: a slow or vanished client never holds back the loop, and the file
//!   sink, which never drops, is unaffected.
//! - The live thread encodes with the recording's [`TickEncoder`] and logs to the server's
//!   channels. Latched topics: `/robot_description` and `/scene` are sent again to each
//!   client that subscribes to them, so a client that connects late draws the arm at once;
//!   once the run has ended, so is the last message of every other topic (the run's last
//!   state, as the recording ends).
//! - Subprotocols: the server is the Foxglove SDK's, from `vendor/foxglove` (the published
//!   crate plus a patch, vendor/foxglove/PATCHED.md): `foxglove.sdk.v1.1`, `foxglove.sdk.v1`
//!   and `foxglove.websocket.v1` (ws-protocol's name of `foxglove.sdk.v1`, which the published
//!   crate refuses with a 400; the crate has no option for it).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, TrySendError};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, RawChannel, Schema, WebSocketServer, WebSocketServerHandle};

use patwin::record::encode::{self, ROBOT_DESCRIPTION, SCENE, TF, TickEncoder};
use patwin::record::tick::Tick;
use patwin::sim::{RunInfo, SinkError, SinkExtra, SinkReport, TickHeader, TickSink};

/// Ticks per batch to the live thread: 16 ms at the default 1 kHz, finer than a screen frame.
const BATCH: usize = 16;

/// How the live sink feeds its server.
#[derive(Debug, Clone)]
pub struct LiveOptions {
    /// Simulated seconds per wall-clock second (1: real time); 0 runs free.
    pub pace: f64,
    /// Rate of the per-tick topics (Hz).
    pub rate_hz: f64,
    /// Rate of `/tf` (Hz).
    pub tf_rate_hz: f64,
    /// Ticks the queue to the live thread holds before the sink drops (in batches).
    pub queue: usize,
}

impl Default for LiveOptions {
    fn default() -> Self {
        Self {
            pace: 1.0,
            rate_hz: 1000.0,
            tf_rate_hz: 60.0,
            queue: 1024,
        }
    }
}

/// A problem starting the live server: one line naming the flag.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    #[error(
        "--port {port}: {host}:{port} is in use (another server, or another patwin --live?): choose another --port"
    )]
    InUse { host: String, port: u16 },
    #[error("--host {host}: cannot listen on {host}:{port}: {reason}")]
    Bind {
        host: String,
        port: u16,
        reason: String,
    },
}

/// What the live view did, for the summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LiveSummary {
    /// `ws://host:port`.
    pub url: String,
    /// Ticks handed to the live thread.
    pub sent: u64,
    /// Ticks the sink dropped because the live thread was behind.
    pub dropped: u64,
}

impl SinkExtra for LiveSummary {
    fn key(&self) -> &'static str {
        "live"
    }

    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_default()
    }

    fn summary_line(&self) -> Option<String> {
        Some(format!(
            "{}: {} ticks sent, {} dropped{}",
            self.url,
            self.sent,
            self.dropped,
            if self.dropped > 0 {
                " (the live view fell behind; the recording has every tick)"
            } else {
                ""
            }
        ))
    }
}

/// The messages a new subscriber gets at once: the latest of each latched channel (by topic).
/// `/robot_description` and `/scene` (sent once, at t = 0) are latched from the start; the
/// per-tick topics and `/tf` join when the run has ended. While the run goes on a subscriber
/// gets their next message within a batch (16 ms at the default rate), where a latched copy
/// beside the stream could repeat one it brings: the SDK registers a subscription before it
/// calls `on_subscribe`. (For the same reason, a client that subscribes just as the last batch
/// goes out can get its last messages twice, at the same log times.)
#[derive(Default)]
struct Latched {
    channels: HashMap<String, Arc<RawChannel>>,
    /// Log time (ns) and encoded message.
    last: HashMap<String, (u64, Vec<u8>)>,
}

struct Listener {
    latched: Arc<Mutex<Latched>>,
}

impl ServerListener for Listener {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        let l = self.latched.lock().unwrap_or_else(|e| e.into_inner());
        let topic = channel.topic();
        if let (Some(ch), Some((time, data))) = (l.channels.get(topic), l.last.get(topic)) {
            ch.log_with_meta_to_sink(
                data,
                foxglove::PartialMetadata {
                    log_time: Some(*time),
                },
                client.sink_id(),
            );
        }
    }
}

/// A bound Foxglove WebSocket server.
pub struct LiveServer {
    ctx: Arc<Context>,
    handle: WebSocketServerHandle,
    latched: Arc<Mutex<Latched>>,
    host: String,
    port: u16,
}

impl LiveServer {
    /// Binds `host:port` and starts serving; `info` goes into the server info every client
    /// gets on connecting (the scenario as JSON, patwin's version).
    pub fn start(host: &str, port: u16, info: HashMap<String, String>) -> Result<Self, LiveError> {
        // A port that is taken is named as such: the SDK's error is a generic bind failure.
        if port != 0 && std::net::TcpListener::bind((host, port)).is_err() {
            match std::net::TcpListener::bind((host, 0)) {
                Ok(_) => {
                    return Err(LiveError::InUse {
                        host: host.into(),
                        port,
                    });
                }
                Err(e) => {
                    return Err(LiveError::Bind {
                        host: host.into(),
                        port,
                        reason: e.to_string(),
                    });
                }
            }
        }
        let ctx = Context::new();
        let latched = Arc::new(Mutex::new(Latched::default()));
        let handle = WebSocketServer::new()
            .name("patwin")
            .context(&ctx)
            .bind(host, port)
            .server_info(info)
            .listener(Arc::new(Listener {
                latched: latched.clone(),
            }))
            .start_blocking()
            .map_err(|e| LiveError::Bind {
                host: host.into(),
                port,
                reason: e.to_string(),
            })?;
        let port = handle.port();
        Ok(Self {
            ctx,
            handle,
            latched,
            host: host.into(),
            port,
        })
    }

    /// The port listened on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// `ws://host:port`.
    pub fn url(&self) -> String {
        format!("ws://{}:{}", self.host, self.port)
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.handle.client_count()
    }

    /// The sink that feeds this server, for a run of `duration_s` seconds at a control period
    /// of `ts_s` seconds (the run's last tick is sent whatever the rate).
    pub fn sink(&self, opts: &LiveOptions, ts_s: f64, duration_s: f64) -> LiveSink {
        // The last tick's log time, as the run stamps it: (duration / ts) ticks of ts each.
        let steps = (duration_s / ts_s).round();
        LiveSink {
            ctx: self.ctx.clone(),
            latched: self.latched.clone(),
            url: self.url(),
            tick_every: ((1.0 / opts.rate_hz.max(1e-9)) / ts_s).round().max(1.0) as u64,
            tf_period_ns: (1e9 / opts.tf_rate_hz.max(1e-9)).round() as u64,
            end_ns: (steps * ts_s * 1e9).round() as u64,
            half_tick_ns: (ts_s * 0.5e9).round() as u64,
            held_tf: None,
            last_due: false,
            pace: opts.pace,
            queue: opts.queue.max(1),
            tx: None,
            pending: Vec::with_capacity(BATCH),
            thread: None,
            ticks: 0,
            next_tf_ns: 0,
            tf_due: false,
            rate_due: false,
            started: None,
            sent: 0,
            dropped: 0,
        }
    }

    /// Stops the server (clients are disconnected).
    pub fn stop(self) {
        self.handle.stop().wait_blocking();
    }
}

/// Feeds a [`LiveServer`] from the tick loop. See the module docs.
pub struct LiveSink {
    ctx: Arc<Context>,
    latched: Arc<Mutex<Latched>>,
    url: String,
    tick_every: u64,
    tf_period_ns: u64,
    /// Log time of the run's last tick (ns), sent whatever the rate.
    end_ns: u64,
    half_tick_ns: u64,
    /// The newest poses not sent (off the `/tf` schedule), as a tick with only poses: sent
    /// when the run ends, so that the last `/tf` is the recording's.
    held_tf: Option<Tick>,
    /// The tick `wants` accepted is the run's last.
    last_due: bool,
    pace: f64,
    queue: usize,
    /// Ticks for the live thread, each with whether its per-tick topics are due (else only
    /// its `/tf`).
    tx: Option<Sender<Vec<(Tick, bool)>>>,
    /// Ticks not yet sent: they go in batches of [`BATCH`] (one wake-up of the live thread per
    /// batch, not per tick).
    pending: Vec<(Tick, bool)>,
    thread: Option<JoinHandle<()>>,
    ticks: u64,
    next_tf_ns: u64,
    /// The tick `wants` accepted is due for `/tf`, for the per-tick topics.
    tf_due: bool,
    rate_due: bool,
    started: Option<Instant>,
    sent: u64,
    dropped: u64,
}

impl LiveSink {
    /// Sleeps until the wall clock has caught up with `time_ns` at the pace asked for.
    fn pace(&mut self, time_ns: u64) {
        if self.pace <= 0.0 {
            return;
        }
        let started = *self.started.get_or_insert_with(Instant::now);
        let due = Duration::from_secs_f64(time_ns as f64 * 1e-9 / self.pace);
        let now = started.elapsed();
        // Sleep in steps of at least 2 ms: fewer wake-ups, the same pace on average.
        if due > now + Duration::from_millis(2) {
            std::thread::sleep(due - now);
        }
    }
}

impl LiveSink {
    /// Hands the pending ticks to the live thread, or drops them (counted) if it is behind;
    /// with `wait` (the run has ended: nothing to hold back) it waits for room instead.
    fn flush(&mut self, wait: bool) {
        if self.pending.is_empty() {
            return;
        }
        let batch = std::mem::replace(&mut self.pending, Vec::with_capacity(BATCH));
        let n = batch.len() as u64;
        let sent = match &self.tx {
            Some(tx) if wait => tx.send(batch).is_ok(),
            Some(tx) => match tx.try_send(batch) {
                Ok(()) => true,
                Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => false,
            },
            None => false,
        };
        if sent {
            self.sent += n;
        } else {
            self.dropped += n;
        }
    }
}

impl TickSink for LiveSink {
    fn open(&mut self, run: &RunInfo) -> Result<(), SinkError> {
        let mut channels = Vec::new();
        for (slot, topic, def) in encode::channels(run) {
            let ch = self
                .ctx
                .channel_builder(topic)
                .message_encoding(def.message_encoding)
                .schema(Schema::new(def.name, def.encoding, def.data))
                .build_raw()
                .map_err(|e| {
                    SinkError::other("live", format!("cannot add channel {topic}: {e}"))
                })?;
            channels.push((slot, ch));
        }
        let mut encoder = TickEncoder::new(run);
        {
            let mut l = self.latched.lock().unwrap_or_else(|e| e.into_inner());
            for (slot, ch) in &channels {
                if *slot == ROBOT_DESCRIPTION || *slot == SCENE {
                    l.channels.insert(ch.topic().to_string(), ch.clone());
                }
            }
            let urdf = TickEncoder::robot_description(&run.urdf_text);
            l.last
                .insert(patwin::record::topics::ROBOT_DESCRIPTION.into(), (0, urdf));
            let mut scene = None;
            let _ = encoder.write_scene(0, run.scene.clone(), &mut |_, t, data| {
                scene = Some((t, data.to_vec()));
                Ok::<(), ()>(())
            });
            if let Some(s) = scene {
                l.last.insert(patwin::record::topics::SCENE.into(), s);
            }
        }
        let (tx, rx) = crossbeam_channel::bounded(self.queue.div_ceil(BATCH).max(1));
        self.tx = Some(tx);
        let latched = self.latched.clone();
        self.thread = Some(
            std::thread::Builder::new()
                .name("patwin-live".into())
                .spawn(move || live_thread(rx, encoder, channels, latched))
                .map_err(|e| SinkError::other("live", e))?,
        );
        Ok(())
    }

    fn wants(&mut self, tick: &TickHeader) -> bool {
        let k = self.ticks;
        self.ticks += 1;
        let (time_ns, has_poses) = (tick.time_ns, tick.has_poses);
        self.last_due = time_ns + self.half_tick_ns >= self.end_ns;
        self.tf_due = has_poses && time_ns >= self.next_tf_ns;
        self.rate_due = k.is_multiple_of(self.tick_every) || self.last_due;
        // Every tick with poses: those off the /tf schedule are held for the end (at the
        // recording's /tf rate, 200 Hz by default; most are on the per-tick grid anyway).
        self.rate_due || has_poses
    }

    fn push(&mut self, mut tick: Tick) -> Result<(), SinkError> {
        self.pace(tick.time_ns);
        if self.tf_due {
            // On the schedule, not from this tick: poses come on the recording's /tf grid, and
            // the next one after each due time keeps the rate asked for on average.
            self.next_tf_ns += self.tf_period_ns;
            if self.next_tf_ns <= tick.time_ns {
                self.next_tf_ns = tick.time_ns + self.tf_period_ns;
            }
            self.held_tf = None;
        } else if let Some(poses) = tick.poses.take() {
            self.held_tf = Some(Tick {
                time_ns: tick.time_ns,
                poses: Some(poses),
                ..Tick::default()
            });
        }
        if self.rate_due || tick.poses.is_some() {
            self.pending.push((tick, self.rate_due));
        }
        if self.pending.len() >= BATCH {
            self.flush(false);
        }
        Ok(())
    }

    fn close(&mut self) -> Result<SinkReport, SinkError> {
        // The last poses, newer than the last /tf sent (also after a divergence, whose tick
        // carries poses); then the rest, the run's last tick among them, waiting for room.
        if let Some(tf) = self.held_tf.take() {
            self.pending.push((tf, false));
        }
        self.flush(true);
        self.tx = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        Ok(SinkReport::Extra(Arc::new(LiveSummary {
            url: self.url.clone(),
            sent: self.sent,
            dropped: self.dropped,
        })))
    }
}

/// Encodes what arrives and logs it to the channels (the server drops for a client that does
/// not keep up; this thread never waits for one). When the run has ended, the last message of
/// each channel is latched.
fn live_thread(
    rx: Receiver<Vec<(Tick, bool)>>,
    mut encoder: TickEncoder,
    channels: Vec<(usize, Arc<RawChannel>)>,
    latched: Arc<Mutex<Latched>>,
) {
    let by_slot: HashMap<usize, Arc<RawChannel>> = channels.into_iter().collect();
    // The description and the scene at t = 0 for the clients already connected.
    {
        let l = latched.lock().unwrap_or_else(|e| e.into_inner());
        for (topic, (t, data)) in &l.last {
            if let Some(ch) = l.channels.get(topic) {
                ch.log_with_meta(data, foxglove::PartialMetadata { log_time: Some(*t) });
            }
        }
    }
    // The last message logged per slot (buffers reused: no allocation per message).
    let mut last: HashMap<usize, (u64, Vec<u8>)> = HashMap::new();
    for (tick, per_tick) in rx.iter().flatten() {
        let _ = encoder.write_tick(&tick, &mut |slot, t, data| {
            if !per_tick && slot != TF {
                return Ok(());
            }
            if let Some(ch) = by_slot.get(&slot) {
                ch.log_with_meta(data, foxglove::PartialMetadata { log_time: Some(t) });
                let (time, buf) = last.entry(slot).or_default();
                *time = t;
                buf.clear();
                buf.extend_from_slice(data);
            }
            Ok::<(), ()>(())
        });
    }
    // The run has ended (the sink closed the queue): its last state is latched.
    let mut l = latched.lock().unwrap_or_else(|e| e.into_inner());
    for (slot, message) in last {
        if let Some(ch) = by_slot.get(&slot) {
            l.channels.insert(ch.topic().to_string(), ch.clone());
            l.last.insert(ch.topic().to_string(), message);
        }
    }
}
