//! An incremental encoder on the motor shaft, read through the gear.
//!
//! An incremental encoder counts edges: its count is the number of whole counts the shaft has
//! turned since the count was zeroed, i.e. the angle *truncated* (floored) to the count below,
//! relative to where it was zeroed (the initial posture, as after homing); in either direction of
//! motion, the count changes when an edge is crossed. The ideal encoder rounds to the nearest
//! count instead (no bias, half the error).

/// How an encoder turns an angle into counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Quantization {
    /// The nearest count (an idealisation: zero mean error).
    #[default]
    Nearest,
    /// The count below, counted from the zeroing angle (a real incremental encoder: a mean
    /// error of half a count, against the direction of the angle's increase).
    Truncate,
}

/// Quantizes the link angle to whole encoder counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoder {
    /// Link-side angle of one count, 2π/(counts·Gr) (rad).
    pub resolution: f64,
    /// Rounding of the counts (nearest or truncate).
    pub quantization: Quantization,
    /// Angle at which the count was zeroed (rad; the truncation's origin).
    pub zero: f64,
}

impl Encoder {
    /// A rounding encoder of `counts` per motor revolution behind a gear ratio `gear_ratio`.
    pub fn new(counts: u32, gear_ratio: f64) -> Self {
        Self {
            resolution: std::f64::consts::TAU / (counts as f64 * gear_ratio),
            quantization: Quantization::Nearest,
            zero: 0.0,
        }
    }

    /// The same encoder counting by `quantization`, zeroed at `zero` (rad).
    pub fn with_quantization(mut self, quantization: Quantization, zero: f64) -> Self {
        self.quantization = quantization;
        self.zero = zero;
        self
    }

    /// The measured link angle (rad): the true angle in whole counts.
    pub fn measure(&self, angle: f64) -> f64 {
        match self.quantization {
            Quantization::Nearest => (angle / self.resolution).round() * self.resolution,
            Quantization::Truncate => {
                self.zero + ((angle - self.zero) / self.resolution).floor() * self.resolution
            }
        }
    }
}
