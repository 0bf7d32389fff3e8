//! Errors of the control blocks: every message names the parameter it is about.

use thiserror::Error;

/// A parameter of a control block that cannot be used.
///
/// `param` is the dotted name of the parameter as a user writes it (for example
/// `pasf.period` or `gains.g_dob`); blocks built on their own use a short default name that
/// [`ControlError::named`] replaces when a block is built as part of a larger one.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// The value must be finite and strictly positive.
    #[error("{param}: {} must be a finite positive number", num(*.value))]
    NotPositive {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The value given.
        value: f64,
    },
    /// The value must be finite and zero or positive.
    #[error("{param}: {} must be a finite number >= 0", num(*.value))]
    Negative {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The value given.
        value: f64,
    },
    /// A cutoff frequency at or above the Nyquist frequency pi/ts.
    #[error(
        "{param}: {} rad/s is not below the Nyquist frequency {} rad/s of ts = {} s",
        num(*.value), num(*.nyquist), num(*.ts)
    )]
    AboveNyquist {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The cutoff given (rad/s).
        value: f64,
        /// The Nyquist frequency π/ts (rad/s).
        nyquist: f64,
        /// Sampling time (s).
        ts: f64,
    },
    /// A period that is not a whole number of samples (within 1e-9 relative); both values as
    /// given, to the last digit.
    #[error("{param}: {period} s is not a whole number of {ts} s samples")]
    PeriodNotWhole {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The period given (s).
        period: f64,
        /// Sampling time (s).
        ts: f64,
    },
    /// A period of more samples than a PASF may hold ([`MAX_PERIOD_SAMPLES`]): each separated
    /// signal keeps one period of samples, 8 bytes each.
    #[error(
        "{param}: {period} s at ts = {ts} s is {} samples per separated signal ({} MB each), \
         more than the {} samples a PASF may hold: a longer ts or a shorter period",
        num(*.samples), num(*.samples * 8.0 / 1e6), MAX_PERIOD_SAMPLES
    )]
    TooManySamples {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The period given (s).
        period: f64,
        /// Sampling time (s).
        ts: f64,
        /// Samples per period, `period / ts`.
        samples: f64,
    },
    /// An order of the higher-order PASF outside the supported range.
    #[error("{param}: {value} is not a supported order (1..={max})")]
    Order {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The order given.
        value: usize,
        /// The highest supported order.
        max: usize,
    },
    /// A control type name that does not exist.
    #[error(
        "{param}: unknown control type \"{name}\" (expected one of position, force, impedance, \
         pvaf, pfav, pvai, piav, pfai, piaf)"
    )]
    UnknownControlType {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The name given.
        name: String,
    },
    /// A P/A control asked to run without its PASFs.
    #[error("{param}: {control} separates its signals and cannot run without its PASFs")]
    NeedsSeparation {
        /// Dotted name of the parameter (e.g. `pasf.period`).
        param: String,
        /// The control type (e.g. "pvaf").
        control: String,
    },
}

impl ControlError {
    /// The same error, about the parameter called `name` (for example `gains.g_dob`).
    pub fn named(mut self, name: &str) -> Self {
        match &mut self {
            ControlError::NotPositive { param, .. }
            | ControlError::Negative { param, .. }
            | ControlError::AboveNyquist { param, .. }
            | ControlError::PeriodNotWhole { param, .. }
            | ControlError::TooManySamples { param, .. }
            | ControlError::Order { param, .. }
            | ControlError::UnknownControlType { param, .. }
            | ControlError::NeedsSeparation { param, .. } => *param = name.to_string(),
        }
        self
    }

    /// What is wrong, without the parameter's name (for a caller that names the field itself).
    pub fn reason(&self) -> String {
        let full = self.to_string();
        let prefix = format!("{}: ", self.param());
        full.strip_prefix(&prefix)
            .map(str::to_string)
            .unwrap_or(full)
    }

    /// The dotted name of the parameter the error is about.
    pub fn param(&self) -> &str {
        match self {
            ControlError::NotPositive { param, .. }
            | ControlError::Negative { param, .. }
            | ControlError::AboveNyquist { param, .. }
            | ControlError::PeriodNotWhole { param, .. }
            | ControlError::TooManySamples { param, .. }
            | ControlError::Order { param, .. }
            | ControlError::UnknownControlType { param, .. }
            | ControlError::NeedsSeparation { param, .. } => param,
        }
    }
}

/// `value` must be finite and > 0.
pub(crate) fn positive(param: &str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ControlError::NotPositive {
            param: param.to_string(),
            value,
        })
    }
}

/// `value` must be finite and >= 0.
pub(crate) fn non_negative(param: &str, value: f64) -> Result<f64, ControlError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ControlError::Negative {
            param: param.to_string(),
            value,
        })
    }
}

/// `cutoff` (rad/s) must be positive and below the Nyquist frequency pi/ts; `ts` must be positive.
pub(crate) fn cutoff(param: &str, value: f64, ts: f64) -> Result<f64, ControlError> {
    positive("ts", ts)?;
    positive(param, value)?;
    let nyquist = std::f64::consts::PI / ts;
    if value < nyquist {
        Ok(value)
    } else {
        Err(ControlError::AboveNyquist {
            param: param.to_string(),
            value,
            nyquist,
            ts,
        })
    }
}

/// The most samples one period may have: a PASF keeps one period of samples per separated
/// signal (8 bytes each), and a run separates a few dozen signals (every joint's velocity and
/// force, the truth's), so 1e6 samples (8 MB per signal: 100 s at 10 kHz) keeps a run within a
/// few hundred MB. The paper's Π = 2 s at 10 kHz is 20 000.
pub const MAX_PERIOD_SAMPLES: usize = 1_000_000;

/// Number of samples in `period` at `ts`: round(period/ts), rejecting a period that is not a
/// whole number of samples within 1e-9 relative (truncation is a known porting bug:
/// 0.3 s / 1e-4 s truncates to 2999) and one longer than [`MAX_PERIOD_SAMPLES`].
pub(crate) fn whole_samples(param: &str, period: f64, ts: f64) -> Result<usize, ControlError> {
    positive("ts", ts)?;
    positive(param, period)?;
    let n = (period / ts).round();
    if n > MAX_PERIOD_SAMPLES as f64 {
        return Err(ControlError::TooManySamples {
            param: param.to_string(),
            period,
            ts,
            samples: n,
        });
    }
    if n < 1.0 || ((n * ts - period).abs() > 1e-9 * period) {
        return Err(ControlError::PeriodNotWhole {
            param: param.to_string(),
            period,
            ts,
        });
    }
    Ok(n as usize)
}

/// A number with 5 significant digits, trailing zeros removed (0.6283185 -> "0.62832").
pub(crate) fn num(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-6..=9).contains(&mag) {
        return format!("{x:.4e}");
    }
    let decimals = (4 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_parameter() {
        let e = whole_samples("pasf.period", 0.2 * std::f64::consts::PI, 1e-4).unwrap_err();
        assert_eq!(
            e.to_string(),
            "pasf.period: 0.6283185307179586 s is not a whole number of 0.0001 s samples"
        );
        assert_eq!(whole_samples("p", 0.3, 1e-4).unwrap(), 3000);
        // The value as given, not rounded to "2 s".
        let e = whole_samples("pasf.period", 2.00003, 1e-4).unwrap_err();
        assert!(
            e.to_string().starts_with("pasf.period: 2.00003 s is not"),
            "{e}"
        );
        // ts = 1e-8 s: 2e8 samples, refused for its memory, not blamed on the period.
        let e = whole_samples("pasf.period", 2.0, 1e-8).unwrap_err();
        assert_eq!(
            e.to_string(),
            "pasf.period: 2 s at ts = 0.00000001 s is 200000000 samples per separated signal \
             (1600 MB each), more than the 1000000 samples a PASF may hold: a longer ts or a \
             shorter period"
        );
        assert_eq!(num(20000.0), "20000");
    }
}
