//! Command signals as sums of windowed sinusoids: `offset + amplitude·sin(ω(t - from) + phase)`
//! for `from < t <= until`, zero outside. The paper's commands are all of this form:
//! `50[1 - cos(πt)]` is offset 50, amplitude -50, phase π/2; a 2 s event of -100 N at 36 s is
//! offset -100, amplitude 0, from 36, until 38.

use serde::{Deserialize, Serialize};

/// A wave whose numbers cannot be used; `field` names the wave (`commands.<channel>.<key>[i]`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaveError {
    /// A number is NaN or infinite.
    #[error("{field}: every number must be finite")]
    NotFinite {
        /// The wave.
        field: String,
    },
    /// The window closes before it opens.
    #[error("{field}: until_s must be after from_s")]
    EmptyWindow {
        /// The wave.
        field: String,
    },
    /// `period_s` is not a positive number, or is given beside `omega_rad_per_s`.
    #[error("{field}: {reason}")]
    Period {
        /// The wave.
        field: String,
        /// What is wrong with the period.
        reason: String,
    },
}

impl WaveError {
    /// The wave the error is about.
    pub fn field(&self) -> &str {
        match self {
            WaveError::NotFinite { field }
            | WaveError::EmptyWindow { field }
            | WaveError::Period { field, .. } => field,
        }
    }
}

/// One windowed sinusoid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wave {
    /// Constant added inside the window (the command's unit: rad, N m, mm or N; default 0).
    #[serde(default)]
    pub offset: f64,
    /// Amplitude of the sine (the command's unit; default 0).
    #[serde(default)]
    pub amplitude: f64,
    /// Angular frequency (rad/s).
    #[serde(default)]
    pub omega_rad_per_s: f64,
    /// The sine's period (s), instead of `omega_rad_per_s`: ω = 2π/period_s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period_s: Option<f64>,
    /// Phase of the sine (rad; default 0).
    #[serde(default)]
    pub phase_rad: f64,
    /// Start of the window (s, exclusive); the sine's time origin.
    #[serde(default)]
    pub from_s: f64,
    /// End of the window (s, inclusive); open when absent.
    #[serde(default)]
    pub until_s: Option<f64>,
}

impl Wave {
    /// Angular frequency (rad/s): `omega_rad_per_s`, or 2π/`period_s` when that is given.
    pub fn omega(&self) -> f64 {
        self.period_s
            .map_or(self.omega_rad_per_s, |p| std::f64::consts::TAU / p)
    }

    fn active(&self, t: f64) -> bool {
        // The first window starts at t = 0 inclusive so that a command holds from the start.
        (t > self.from_s || (self.from_s <= 0.0 && t >= 0.0)) && self.until_s.is_none_or(|u| t <= u)
    }

    /// Value at `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        if !self.active(t) {
            return 0.0;
        }
        self.offset + self.amplitude * (self.omega() * (t - self.from_s) + self.phase_rad).sin()
    }

    /// Time derivative at `t` (per s).
    pub fn rate(&self, t: f64) -> f64 {
        if !self.active(t) {
            return 0.0;
        }
        let w = self.omega();
        self.amplitude * w * (w * (t - self.from_s) + self.phase_rad).cos()
    }

    /// Checks the numbers; `field` names the wave in errors.
    pub fn validate(&self, field: &str) -> Result<(), WaveError> {
        let all = [
            self.offset,
            self.amplitude,
            self.omega_rad_per_s,
            self.phase_rad,
            self.from_s,
        ];
        if all.iter().any(|x| !x.is_finite()) || self.until_s.is_some_and(|u| !u.is_finite()) {
            return Err(WaveError::NotFinite {
                field: field.to_string(),
            });
        }
        match self.period_s {
            Some(p) if !(p > 0.0 && p.is_finite()) => {
                return Err(WaveError::Period {
                    field: field.to_string(),
                    reason: format!("period_s {p} s must be a positive number"),
                });
            }
            Some(_) if self.omega_rad_per_s != 0.0 => {
                return Err(WaveError::Period {
                    field: field.to_string(),
                    reason: "give omega_rad_per_s or period_s, not both".into(),
                });
            }
            _ => {}
        }
        if let Some(u) = self.until_s
            && u <= self.from_s
        {
            return Err(WaveError::EmptyWindow {
                field: field.to_string(),
            });
        }
        Ok(())
    }
}

/// A sum of waves.
pub fn value(waves: &[Wave], t: f64) -> f64 {
    waves.iter().map(|w| w.value(t)).sum()
}

/// Time derivative of a sum of waves.
pub fn rate(waves: &[Wave], t: f64) -> f64 {
    waves.iter().map(|w| w.rate(t)).sum()
}
