//! The actuator chain of one joint, truth side: what happens to a current command between the
//! controller's output and the motor's torque.
//!
//! ```text
//! command ─ delay (d ticks) ─ amplifier lag 1/(1 + s/ωa) ─ saturation ±I_max ─ Gr·Kt ─ torque
//! ```
//!
//! A real-time controller reads its sensors at tick k and writes its output at the next sample,
//! so the current computed at tick k acts from tick k + d (d = 1 in a single-rate loop; d = 0 is
//! the ideal, the current acts during the very interval it was computed for). The servo
//! amplifier's current loop is a first-order lag of bandwidth `ωa = 2π·f_a`; the torque acting
//! during a physics step is the lag's *mean* current over the step (its exact response to the
//! held input, integrated), so the impulse a step delivers is exact at any `ωa·ts`. The drive
//! then clamps to its current limit.
//!
//! The amplifier's loop regulates the current its sensor reads, so the sensor's noise n
//! (`realism.current_noise`, [`crate::twin::noise`]) enters with the reference: the motor's
//! current is the lag's response to `due − n` (an ideal source: `due − n` itself), and the
//! sensor reads that current plus n.

use std::collections::VecDeque;

use crate::twin::motor::Motor;
use crate::twin::noise::NoiseSource;

/// Delay and amplifier of one joint (the motor itself is [`Motor`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// Computation and I/O delay in ticks: a command acts `delay_ticks` ticks after it is set.
    pub delay_ticks: usize,
    /// Bandwidth of the amplifier's current loop (Hz); `None`: an ideal current source.
    pub amplifier_bandwidth_hz: Option<f64>,
}

impl ActuatorParams {
    /// Today's ideal chain: no delay, no lag.
    pub const IDEAL: Self = Self {
        delay_ticks: 0,
        amplifier_bandwidth_hz: None,
    };
}

/// A first-order lag 1/(1 + s/ωa) with a held input, stepped exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmplifierLag {
    /// e^(−ωa·ts).
    decay: f64,
    /// (1 − e^(−ωa·ts)) / (ωa·ts): the mean over a step of the response's decaying part.
    mean_factor: f64,
    /// Current at the start of the coming step (A).
    state: f64,
}

impl AmplifierLag {
    /// A lag of bandwidth `bandwidth_hz` stepped every `ts` seconds.
    pub fn new(bandwidth_hz: f64, ts: f64) -> Self {
        let a = std::f64::consts::TAU * bandwidth_hz * ts;
        let decay = (-a).exp();
        Self {
            decay,
            mean_factor: -(-a).exp_m1() / a,
            state: 0.0,
        }
    }

    /// Holds `input` (A) for one step; returns the mean current over the step (A) and moves the
    /// state to the step's end.
    pub fn step(&mut self, input: f64) -> f64 {
        let gap = self.state - input;
        self.state = input + gap * self.decay;
        input + gap * self.mean_factor
    }

    /// The current at the end of the last step (A).
    pub fn current(&self) -> f64 {
        self.state
    }
}

/// One joint's chain from current command to link torque.
#[derive(Debug, Clone)]
pub struct Actuator {
    motor: Motor,
    /// Commands waiting to act, oldest first (`delay_ticks` of them).
    pending: VecDeque<f64>,
    lag: Option<AmplifierLag>,
    /// The current sensor's noise (A); `None`: an exact sensor.
    sensor_noise: Option<NoiseSource>,
}

impl Actuator {
    /// A chain of `motor` behind `params`, stepped every `ts` seconds, at rest.
    pub fn new(motor: Motor, params: &ActuatorParams, ts: f64) -> Self {
        Self {
            motor,
            pending: std::iter::repeat_n(0.0, params.delay_ticks).collect(),
            lag: params
                .amplifier_bandwidth_hz
                .map(|f| AmplifierLag::new(f, ts)),
            sensor_noise: None,
        }
    }

    /// The same chain with a noisy current sensor (one sample per [`Actuator::step`]).
    pub fn with_sensor_noise(mut self, noise: NoiseSource) -> Self {
        self.sensor_noise = Some(noise);
        self
    }

    /// Takes the command set for this tick (A); returns the current that flows during the coming
    /// step (A): the command of `delay_ticks` ago, less the current sensor's noise, through
    /// the lag, saturated. A non-finite command is refused by the drive (zero current).
    pub fn step(&mut self, command: f64) -> f64 {
        let command = if command.is_finite() { command } else { 0.0 };
        let mut due = if self.pending.is_empty() {
            command
        } else {
            self.pending.push_back(command);
            self.pending.pop_front().unwrap_or(0.0)
        };
        if let Some(noise) = &mut self.sensor_noise {
            // The loop drives the sensed current, I + n, to the reference.
            due -= noise.sample();
        }
        let current = match &mut self.lag {
            Some(lag) => lag.step(due),
            None => due,
        };
        self.motor.saturate(current)
    }

    /// Drops every pending command and the lag's current (a protective stop opens the drive).
    pub fn cut(&mut self) {
        self.pending.iter_mut().for_each(|c| *c = 0.0);
        if let Some(lag) = &mut self.lag {
            lag.state = 0.0;
        }
    }

    /// The motor.
    pub fn motor(&self) -> &Motor {
        &self.motor
    }
}
