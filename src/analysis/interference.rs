//! The interference `(1 - F) F` of eq. (7) between the estimated periodic and aperiodic
//! signals, for the first-order and the m-th order (Butterworth) PASF.
//!
//! Two measures over one lifted band (F repeats every 2π/Π):
//! - `peak`: max over ω of |F(1-F)|. On the bilinear map it depends on the order only.
//! - `mean_square`: the band average of |F(1-F)|², i.e. the fraction of the power of a white
//!   input (or of an aperiodic event one period long, whose lifted spectrum is flat) that
//!   ends up as interference; it scales with ρΠ.
//!
//! Convergence time: the 5 % settling time of the lifted step response (a periodic signal
//! switched on at k = 0), in seconds.
//!
//! Result (`compare(&[1, 2, 3, 4], 0.01, 2.0)`, asserted in tests/control_pasf.rs): the
//! Butterworth PASF does not cut the interference as a whole. Order 2 at equal ρ: peak
//! 0.923 vs 0.500 (+5.3 dB), mean square +0.34 dB; at equal 5 % settling time (ρ = 0.00978)
//! mean square +0.24 dB. Orders 3, 4: mean square +2.0, +3.2 dB at equal ρ; +5.0, +6.8 dB at
//! equal settling time (their step overshoot exceeds 5 %, so they need a larger ρ to settle
//! as fast). It does cut the interference above ρ: |F(1-F)| at w = 10 (w = lifted frequency
//! in units of ρ) is 0.0990 for order 1 and 0.0101 for order 2 (-19.8 dB), -20 dB per decade
//! and order, i.e. it keeps short aperiodic events out of the periodic estimate better; below
//! ρ it is worse (+3.1 dB at w = 0.1 for order 2). The reason: the first-order F is
//! power-complementary (|F|² + |1-F|² = 1), a Butterworth F is not (|1-F| > 1 near ρ).

use super::pasf_response::butterworth;
use crate::control::{ControlError, Separator};
use nalgebra::Complex;
use serde::Serialize;

/// Interference measures of one PASF.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InterferenceMetrics {
    /// Order m of the PASF.
    pub order: usize,
    /// rad/s.
    pub rho: f64,
    /// max |F(1-F)|.
    pub peak: f64,
    /// Band average of |F(1-F)|².
    pub mean_square: f64,
    /// 5 % settling time of the lifted step response (s).
    pub settling_time: f64,
    /// |F(1-F)| at the lifted frequency w = 10 ρ (above the separation frequency).
    pub above_rho: f64,
    /// |F(1-F)| at w = 0.1 ρ (near the harmonics).
    pub below_rho: f64,
}

/// An order compared with the first order at equal ρ and at equal convergence time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InterferenceComparison {
    /// The order's measures at the first order's ρ.
    pub equal_rho: InterferenceMetrics,
    /// The order's measures at the ρ that gives the first order's settling time.
    pub equal_convergence: InterferenceMetrics,
    /// 10 log10(mean_square / mean_square of order 1), dB, at equal ρ.
    pub mean_square_db_equal_rho: f64,
    /// The same at equal convergence time.
    pub mean_square_db_equal_convergence: f64,
    /// 20 log10(peak / 0.5), dB.
    pub peak_db: f64,
}

/// |F(1-F)| at normalised lifted frequency w = (2/(ρΠ)) tan(ωΠ/2).
pub fn interference_at(order: usize, w: f64) -> f64 {
    let f = butterworth(order, Complex::new(0.0, w));
    (f * (Complex::new(1.0, 0.0) - f)).norm()
}

/// Peak and band mean square of the interference of the order-m PASF.
pub fn metrics(order: usize, rho: f64, period: f64) -> Result<InterferenceMetrics, ControlError> {
    let rp = rho * period;
    // ∫ over ω in [0, π/Π], substituted w = (2/(ρΠ)) tan(ωΠ/2):
    // mean = (2/π)(ρΠ/2) ∫_0^∞ |H(w)|² / (1 + (ρΠ w/2)²) dw, integrated in ln w.
    let n = 40000;
    let (a, b) = ((1e-7f64).ln(), (1e7f64).ln());
    let mut peak: f64 = 0.0;
    let mut sum = 0.0;
    let mut prev: Option<f64> = None;
    let h = (b - a) / n as f64;
    for i in 0..=n {
        let w = (a + h * i as f64).exp();
        let v = interference_at(order, w);
        peak = peak.max(v);
        let g = v * v / (1.0 + (rp * w / 2.0).powi(2)) * w;
        if let Some(p) = prev {
            sum += 0.5 * (p + g) * h;
        }
        prev = Some(g);
    }
    let mean_square = (2.0 / std::f64::consts::PI) * (rp / 2.0) * sum;
    Ok(InterferenceMetrics {
        order,
        rho,
        peak,
        mean_square,
        settling_time: settling_time(order, rho, period, 0.05)?,
        above_rho: interference_at(order, 10.0),
        below_rho: interference_at(order, 0.1),
    })
}

/// Time (s) after which the lifted step response stays within `tol` of 1.
pub fn settling_time(order: usize, rho: f64, period: f64, tol: f64) -> Result<f64, ControlError> {
    let mut f = Separator::new(order, period, rho, period)?;
    let r = crate::control::pasf_high::lifted_pole_radius(order, rho, period);
    let k_max = if r < 1e-9 {
        50
    } else {
        ((1e-3f64).ln() / r.ln()).ceil() as usize * 4 + 50
    };
    let mut last_out = 0usize;
    let mut prev_err = 1.0;
    let mut frac = 0.0;
    for k in 0..k_max.min(50_000_000) {
        let (y, _) = f.step(1.0);
        let err = (y - 1.0).abs();
        if err > tol {
            last_out = k + 1;
            frac = 0.0;
        } else if last_out == k {
            // Linear interpolation of the crossing between k-1 and k (in periods).
            frac = if prev_err > err {
                (prev_err - tol) / (prev_err - err)
            } else {
                0.0
            };
        }
        prev_err = err;
    }
    Ok(((last_out as f64) - 1.0 + frac).max(0.0) * period)
}

/// ρ of the order-m PASF whose 5 % settling time equals `t_target` (s), by bisection.
pub fn rho_for_settling(order: usize, t_target: f64, period: f64) -> Result<f64, ControlError> {
    // Every order settles within 0.5/ρ ... 20/ρ: bracket ρ around 1/t_target.
    let (mut lo, mut hi) = (0.5 / t_target, 20.0 / t_target);
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        if settling_time(order, mid, period, 0.05)? > t_target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(hi)
}

/// Each order against order 1 at equal ρ and equal convergence time.
pub fn compare(
    orders: &[usize],
    rho: f64,
    period: f64,
) -> Result<Vec<InterferenceComparison>, ControlError> {
    let first = metrics(1, rho, period)?;
    orders
        .iter()
        .map(|&m| {
            let equal_rho = metrics(m, rho, period)?;
            let rho_m = if m == 1 {
                rho
            } else {
                rho_for_settling(m, first.settling_time, period)?
            };
            let equal_convergence = metrics(m, rho_m, period)?;
            Ok(InterferenceComparison {
                equal_rho,
                equal_convergence,
                mean_square_db_equal_rho: 10.0
                    * (equal_rho.mean_square / first.mean_square).log10(),
                mean_square_db_equal_convergence: 10.0
                    * (equal_convergence.mean_square / first.mean_square).log10(),
                peak_db: 20.0 * (equal_rho.peak / first.peak).log10(),
            })
        })
        .collect()
}
