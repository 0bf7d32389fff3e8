//! Gain/phase points and frequency grids shared by the analyses.

use nalgebra::Complex;
use serde::Serialize;

/// Lowest gain written (dB): JSON has no -inf.
pub const GAIN_FLOOR_DB: f64 = -300.0;

/// Gain (dB, >= -300) and phase (degrees, in (-180, 180]) of a complex response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bode {
    /// Gain (dB, >= -300).
    pub gain_db: f64,
    /// Phase (degrees, in (-180, 180]).
    pub phase_deg: f64,
}

impl Bode {
    /// From a complex frequency response value.
    pub fn from_complex(h: Complex<f64>) -> Self {
        let mag = h.norm();
        let gain_db = if mag > 0.0 {
            (20.0 * mag.log10()).max(GAIN_FLOOR_DB)
        } else {
            GAIN_FLOOR_DB
        };
        let mut phase_deg = h.im.atan2(h.re).to_degrees();
        if phase_deg <= -180.0 {
            phase_deg += 360.0;
        }
        Self { gain_db, phase_deg }
    }
}

/// `n` log-spaced frequencies (rad/s) from `lo` to `hi` inclusive.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// Sorts and removes near-duplicates (relative 1e-9).
pub fn sort_dedup(v: &mut Vec<f64>) {
    v.sort_by(|a, b| a.total_cmp(b));
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1e-300));
}
