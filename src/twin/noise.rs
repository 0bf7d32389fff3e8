//! Sensor noise, truth side: the random part of what a sensor reads (the paper's n_v and n_f
//! of (39) enter the loop through the sensors: the encoder's angle and the drive's current
//! sensor).
//!
//! Each sensor of each joint draws from its own seeded stream (ChaCha8, keyed by the realism
//! block's `seed`, stream [`stream_id`] of the sensor and the joint), so a run is bit-identical
//! for a given seed and adding a joint or a sensor does not reshuffle the others.
//!
//! The noise is Gaussian with standard deviation σ (the configured level), white at the sample
//! rate or band-limited: white noise through a first-order low-pass of cutoff f_c, discretized
//! exactly (an Ornstein–Uhlenbeck process sampled every ts):
//!
//! ```text
//! x[k+1] = a·x[k] + σ·√(1 − a²)·w[k],   a = e^(−2π f_c ts),   w[k] ~ N(0, 1)
//! ```
//!
//! whose autocorrelation σ²·a^|k| = σ²·e^(−2π f_c |τ|) is the continuous filter's at the sample
//! instants, and whose standard deviation is σ from the first sample on (x[0] ~ N(0, σ²)).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Which sensor a stream belongs to (the high half of its [`stream_id`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sensor {
    /// The encoder's angle reading (noise in counts).
    Encoder = 1,
    /// The drive's current sensor (noise in amperes).
    Current = 2,
}

/// The ChaCha stream of `sensor` on joint `joint`: the sensor in the high 32 bits, the joint
/// in the low ones.
pub fn stream_id(sensor: Sensor, joint: usize) -> u64 {
    ((sensor as u64) << 32) | joint as u64
}

/// The statistics of one sensor's noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseParams {
    /// Standard deviation σ (the sensor's unit: encoder counts or amperes; 0: no noise).
    pub level: f64,
    /// Cutoff of the first-order low-pass (Hz); `None`: white at the sample rate.
    pub cutoff_hz: Option<f64>,
}

impl NoiseParams {
    /// Why the level cannot be used (negative or not finite).
    pub fn check_level(&self) -> Result<(), String> {
        if self.level >= 0.0 && self.level.is_finite() {
            Ok(())
        } else {
            Err(format!(
                "{} must be >= 0 (a standard deviation)",
                self.level
            ))
        }
    }

    /// Why the cutoff cannot be sampled every `ts` seconds (not positive, or above the Nyquist
    /// frequency 1/(2 ts)).
    pub fn check_cutoff(&self, ts: f64) -> Result<(), String> {
        let nyquist = 0.5 / ts;
        match self.cutoff_hz {
            Some(f) if !(f > 0.0 && f <= nyquist) => Err(format!(
                "{f} Hz must be > 0 and at most the Nyquist frequency {nyquist} Hz of ts = {ts} s \
                 (absent: white noise)"
            )),
            _ => Ok(()),
        }
    }

    /// The lag-k autocorrelation coefficient of the sampled noise, a^k (0 for k > 0 when white).
    pub fn autocorrelation(&self, lag: u32, ts: f64) -> f64 {
        match self.cutoff_hz {
            Some(f) => (-std::f64::consts::TAU * f * ts * lag as f64).exp(),
            None if lag == 0 => 1.0,
            None => 0.0,
        }
    }
}

/// One sensor's noise on one joint: its own stream and, band-limited, the filter's state.
#[derive(Debug, Clone)]
pub struct NoiseSource {
    rng: ChaCha8Rng,
    level: f64,
    /// The filter's pole a = e^(−2π f_c ts) and input gain √(1 − a²); `None`: white.
    filter: Option<(f64, f64)>,
    /// The band-limited noise's state (the sample [`NoiseSource::sample`] returns next).
    state: f64,
}

impl NoiseSource {
    /// The noise `params` of `sensor` on joint `joint`, drawn from `seed`'s stream for them and
    /// sampled every `ts` seconds (checked with [`NoiseParams::check`] by the caller).
    pub fn new(params: NoiseParams, seed: u64, sensor: Sensor, joint: usize, ts: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream_id(sensor, joint));
        let filter = params.cutoff_hz.map(|f| {
            let a = (-std::f64::consts::TAU * f * ts).exp();
            (a, (1.0 - a * a).sqrt())
        });
        let mut source = Self {
            rng,
            level: params.level,
            filter,
            state: 0.0,
        };
        if source.filter.is_some() {
            // Start in the stationary distribution: σ from the first sample on.
            source.state = source.normal();
        }
        source
    }

    fn normal(&mut self) -> f64 {
        let w: f64 = StandardNormal.sample(&mut self.rng);
        w * self.level
    }

    /// The noise of this sample (the sensor's unit); one call per sample.
    pub fn sample(&mut self) -> f64 {
        match self.filter {
            None => self.normal(),
            Some((a, b)) => {
                let x = self.state;
                self.state = a * x + b * self.normal();
                x
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_stream_per_sensor_and_joint() {
        let p = NoiseParams {
            level: 1.0,
            cutoff_hz: None,
        };
        let draw = |seed, sensor, joint| {
            let mut s = NoiseSource::new(p, seed, sensor, joint, 1e-4);
            (0..8).map(|_| s.sample()).collect::<Vec<_>>()
        };
        assert_eq!(draw(7, Sensor::Encoder, 2), draw(7, Sensor::Encoder, 2));
        assert_ne!(draw(7, Sensor::Encoder, 2), draw(8, Sensor::Encoder, 2));
        assert_ne!(draw(7, Sensor::Encoder, 2), draw(7, Sensor::Encoder, 3));
        assert_ne!(draw(7, Sensor::Encoder, 2), draw(7, Sensor::Current, 2));
    }

    #[test]
    fn the_check_names_the_nyquist_frequency() {
        let p = |level, cutoff_hz| NoiseParams { level, cutoff_hz };
        assert!(p(0.5, Some(5000.0)).check_cutoff(1e-4).is_ok());
        assert!(p(0.5, None).check_cutoff(1e-4).is_ok());
        assert!(p(0.0, None).check_level().is_ok());
        assert!(p(-0.5, None).check_level().unwrap_err().contains(">= 0"));
        assert!(p(f64::NAN, None).check_level().is_err());
        let e = p(0.5, Some(5001.0)).check_cutoff(1e-4).unwrap_err();
        assert!(e.contains("Nyquist frequency 5000 Hz"), "{e}");
        assert!(p(0.5, Some(0.0)).check_cutoff(1e-4).is_err());
    }
}
