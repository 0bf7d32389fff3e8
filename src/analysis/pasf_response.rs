//! Frequency response of the PASF: analytic (eq. 5, and its m-th order analogue) and measured
//! by driving the discrete-time filter itself with sinusoids until steady state.
//!
//! Measuring method (documented choice, keeps `analyze pasf` at a second or so in release):
//! the discrete PASF is N identical per-phase filters with sample time Π (the lifting), so
//! its steady state at ω is set by the per-phase response, and a transient decays as r^k
//! (r = largest lifted pole magnitude, k = periods). Two measurements of the same code:
//!
//! - `discrete`: the filter at the requested ts (N = Π/ts samples per period) driven with
//!   cos(ω n ts) for K periods, K chosen so that r^K < 1e-7; amplitude and phase are fitted
//!   by least squares over the last period. Used at the harmonics 2πk/Π (k = 0..5) and the
//!   notches (2k+1)π/Π (k = 0..2), where the claim of the paper is made, as long as
//!   K·N stays below 6e7 samples per point.
//! - `lifted`: the very same filter type built with one sample per period (ts = Π, N = 1),
//!   i.e. one phase of the discrete filter, driven with the samples cos(ω(kΠ + τ)) for
//!   7 phases τ until r^K < 1e-13, fitted over the last 8 periods of each phase. Exact for
//!   the discrete filter at the requested ts because each phase of it is this filter. Used on
//!   the log grid (and at the harmonics when the discrete run would be too long).

use super::bode::{Bode, log_grid, sort_dedup};
use crate::control::pasf_high::lifted_pole_radius;
use crate::control::{ControlError, Separator};
use nalgebra::Complex;
use serde::Serialize;
use std::f64::consts::PI;

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct PasfAnalysis {
    /// Period Π (s).
    pub period: f64,
    /// Separation frequency ρ (rad/s).
    pub rho: f64,
    /// Order m of the PASF.
    pub order: usize,
    /// Sample time of the discrete filter (s); `None`: Π/round(Π/1e-4), the paper's 0.1 ms
    /// adjusted so that the period is a whole number of samples.
    pub ts: Option<f64>,
    /// Log grid: from (s) `omega_min` to `omega_max` (rad/s) with `points` points; `None`:
    /// 2π/Π/100 to 10·2π/Π, 61 points.
    pub omega_min: Option<f64>,
    /// Upper end of the grid (rad/s).
    pub omega_max: Option<f64>,
    /// Number of grid points.
    pub points: usize,
}

impl PasfAnalysis {
    /// Defaults for a period and ρ.
    pub fn new(period: f64, rho: f64) -> Self {
        Self {
            period,
            rho,
            order: 1,
            ts: None,
            omega_min: None,
            omega_max: None,
            points: 61,
        }
    }
}

/// One frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PasfPoint {
    /// rad/s.
    pub omega: f64,
    /// The analytic response of the PASF.
    pub analytic: Bode,
    /// The response measured on the discrete filter.
    pub measured: Bode,
    /// "discrete" or "lifted" (see the module docs).
    pub method: &'static str,
    /// |measured - analytic| of the complex responses.
    pub error: f64,
}

/// The whole response (the JSON of `analyze pasf --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PasfResponse {
    /// Period Π of the periodic signal (s).
    pub period: f64,
    /// Separation frequency ρ (rad/s).
    pub rho: f64,
    /// Order m of the PASF.
    pub order: usize,
    /// Sample time used (s).
    pub ts: f64,
    /// The response per frequency.
    pub points: Vec<PasfPoint>,
}

/// Analytic response of the order-m PASF at ω (rad/s): `B_m(j (2/Π) tan(ωΠ/2))`, with `B_m`
/// the Butterworth low-pass of cutoff ρ; for m = 1 eq. (5): `1/(1 + j (2/(ρΠ)) tan(ωΠ/2))`.
pub fn pasf_analytic(order: usize, rho: f64, period: f64, omega: f64) -> Complex<f64> {
    let t = (omega * period / 2.0).tan();
    let w = 2.0 / period * t / rho; // normalised lifted frequency
    if !w.is_finite() || w.abs() > 1e150 {
        return Complex::new(0.0, 0.0);
    }
    butterworth(order, Complex::new(0.0, w))
}

/// Normalised Butterworth low-pass of order m (cutoff 1) at s.
pub fn butterworth(order: usize, s: Complex<f64>) -> Complex<f64> {
    let one = Complex::new(1.0, 0.0);
    let mut h = one;
    for i in 1..=order / 2 {
        let zeta = ((2 * i - 1) as f64 * PI / (2 * order) as f64).sin();
        h /= s * s + s * (2.0 * zeta) + one;
    }
    if order % 2 == 1 {
        h /= s + one;
    }
    h
}

/// The default sample time: Π split into round(Π/1e-4) samples.
pub fn default_ts(period: f64) -> f64 {
    period / (period / 1e-4).round().max(1.0)
}

/// Least-squares fit of y ≈ a cos + b sin, returned as the complex gain a - j b.
#[derive(Default)]
struct Fit {
    cc: f64,
    ss: f64,
    cs: f64,
    yc: f64,
    ys: f64,
}

impl Fit {
    fn add(&mut self, c: f64, s: f64, y: f64) {
        self.cc += c * c;
        self.ss += s * s;
        self.cs += c * s;
        self.yc += y * c;
        self.ys += y * s;
    }
    fn gain(&self) -> Complex<f64> {
        let det = self.cc * self.ss - self.cs * self.cs;
        if det.abs() <= 1e-12 * (self.cc * self.ss).max(1e-300) {
            return Complex::new(self.yc / self.cc, 0.0);
        }
        let a = (self.yc * self.ss - self.ys * self.cs) / det;
        let b = (self.ys * self.cc - self.yc * self.cs) / det;
        Complex::new(a, -b)
    }
}

fn periods_for(r: f64, tol: f64) -> f64 {
    if r < 1e-12 {
        2.0
    } else {
        (tol.ln() / r.ln()).ceil() + 2.0
    }
}

/// Samples (K·N) the discrete measurement needs at one frequency.
pub fn discrete_cost(order: usize, rho: f64, period: f64, ts: f64) -> f64 {
    periods_for(lifted_pole_radius(order, rho, period), 1e-7) * (period / ts).round()
}

/// Measures the discrete filter at ts (N = Π/ts) driven with cos(ω n ts).
pub fn measure_discrete(
    order: usize,
    rho: f64,
    period: f64,
    ts: f64,
    omega: f64,
) -> Result<Complex<f64>, ControlError> {
    let mut f = Separator::new(order, period, rho, ts)?;
    let n = (period / ts).round() as usize;
    let k = periods_for(lifted_pole_radius(order, rho, period), 1e-7) as usize;
    let rot = Complex::from_polar(1.0, omega * ts);
    let mut ph = Complex::new(1.0, 0.0);
    let mut fit = Fit::default();
    for p in 0..k {
        for _ in 0..n {
            let (y, _) = f.step(ph.re);
            if p + 1 == k {
                fit.add(ph.re, ph.im, y);
            }
            ph *= rot;
        }
        ph /= ph.norm();
    }
    Ok(fit.gain())
}

/// Measures one phase of the filter (the same type with ts = Π) at 7 phases τ.
pub fn measure_lifted(
    order: usize,
    rho: f64,
    period: f64,
    omega: f64,
) -> Result<Complex<f64>, ControlError> {
    let k = periods_for(lifted_pole_radius(order, rho, period), 1e-13).min(2e6) as usize + 8;
    let mut fit = Fit::default();
    for i in 0..7 {
        let tau = period * (i as f64 + 0.5) / 7.0;
        let mut f = Separator::new(order, period, rho, period)?;
        for kk in 0..k {
            let t = kk as f64 * period + tau;
            let (c, s) = ((omega * t).cos(), (omega * t).sin());
            let (y, _) = f.step(c);
            if kk + 8 >= k {
                fit.add(c, s, y);
            }
        }
    }
    Ok(fit.gain())
}

/// Analytic and measured response on the grid plus the harmonics k = 0..5 and notches.
pub fn pasf_response(a: &PasfAnalysis) -> Result<PasfResponse, ControlError> {
    if a.order == 0 || a.order > crate::control::pasf_high::MAX_ORDER {
        return Err(ControlError::Order {
            param: "order".into(),
            value: a.order,
            max: crate::control::pasf_high::MAX_ORDER,
        });
    }
    let ts = a.ts.unwrap_or_else(|| default_ts(a.period));
    // Validates period, rho, ts (errors name pasf.period / pasf.rho / ts).
    Separator::new(a.order, a.period, a.rho, ts)?;
    let w0 = 2.0 * PI / a.period;
    let nyq = PI / ts;
    let lo = a.omega_min.unwrap_or(w0 / 100.0);
    let hi = a.omega_max.unwrap_or(10.0 * w0).min(0.999 * nyq);
    let special: Vec<f64> = (0..=5)
        .map(|k| k as f64 * w0)
        .chain((0..3).map(|k| (2 * k + 1) as f64 * PI / a.period))
        .collect();
    let mut omegas = log_grid(lo, hi, a.points.max(2));
    omegas.extend(special.iter().copied().filter(|w| *w < nyq));
    sort_dedup(&mut omegas);
    let discrete_ok = discrete_cost(a.order, a.rho, a.period, ts) <= 6e7;
    let mut points = Vec::with_capacity(omegas.len());
    for &w in &omegas {
        let is_special = special.iter().any(|s| (s - w).abs() <= 1e-9 * w.max(1.0));
        let (h, method) = if is_special && discrete_ok {
            (
                measure_discrete(a.order, a.rho, a.period, ts, w)?,
                "discrete",
            )
        } else {
            (measure_lifted(a.order, a.rho, a.period, w)?, "lifted")
        };
        let an = pasf_analytic(a.order, a.rho, a.period, w);
        points.push(PasfPoint {
            omega: w,
            analytic: Bode::from_complex(an),
            measured: Bode::from_complex(h),
            method,
            error: (h - an).norm(),
        });
    }
    Ok(PasfResponse {
        period: a.period,
        rho: a.rho,
        order: a.order,
        ts,
        points,
    })
}
