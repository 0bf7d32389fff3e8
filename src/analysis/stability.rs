//! Stability margins of the nominal loop `1 + L(jω) = 0` ([`loop_transfer`]) and the largest
//! DOB cutoff g a loop with delay and amplifier lag tolerates.
//!
//! The phase margin is taken at every gain crossover (|L| = 1), as `180° + arg L` with the
//! phase continuous over frequency (a delay's −ωτ is not wrapped); the loop counts as stable
//! when it is positive at all of them. The P/A and
//! conventional loops here are integrator chains with lags (|L| falls through 1 once, or a few
//! times near the PASF's notches), for which this is the Nyquist criterion's practical form.
//! The gain margin is −20 log|L| at the first phase crossover (arg L = −180°) above the last
//! gain crossover. A loop whose gain is still above 1 at the top of the band (the Nyquist
//! frequency π/ts of a sampled loop) is not stable.
//!
//! A P/A law's loop is affine in the PASF's F, which is 1 at the harmonics ω_k = 2πk/Π and 0
//! between them within ±ρ, so its fast dynamics are two loops: the aperiodic one (F = 0) and
//! the periodic one (F = 1). The margins are those of the worse of the two. Near each harmonic
//! F ≈ ρ/(ρ + λ) (λ = s − jω_k), and `1 + L_a + F (L_p − L_a) = 0` puts one closed-loop pole at
//! `λ_k = −ρ (1 + L_p(jω_k)) / (1 + L_a(jω_k))`: a slow mode, growing (Re λ_k > 0) at most at a
//! few ρ, that a loop with flexible gears can have near its mode. Its largest growth rate is
//! reported apart ([`Margins::comb_growth_per_s`]), not counted in `stable`: at ρ = 0.01 rad/s
//! it takes minutes to show. (Taken over the full L, the comb's circles, one per harmonic, cross
//! unit gain thousands of times, which is what the margins of a rigid loop ignore by sampling.)

use serde::Serialize;

use super::bode::log_grid;
use super::sensitivity::{SensitivityParams, loop_lags, loop_transfer};
use crate::control::ControlType;
use crate::control::law::law;

/// Margins of a loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// The smallest phase margin over the gain crossovers (deg); `None`: |L| never crosses 1.
    pub phase_margin_deg: Option<f64>,
    /// Where it is (rad/s).
    pub gain_crossover_rad_s: Option<f64>,
    /// Gain margin (dB) at the first phase crossover above the last gain crossover.
    pub gain_margin_db: Option<f64>,
    /// Where the gain margin is taken (rad/s).
    pub phase_crossover_rad_s: Option<f64>,
    /// Positive phase margin at every gain crossover.
    pub stable: bool,
    /// A P/A law's loop the margins are taken from: "aperiodic" (F = 0) or "periodic" (F = 1).
    pub envelope: Option<&'static str>,
    /// A P/A law's slow modes at the PASF's harmonics: the largest Re λ_k (1/s; positive: a mode
    /// that grows, e-folding in 1/Re λ_k s).
    pub comb_growth_per_s: Option<f64>,
}

/// Frequencies searched: 1e-2 rad/s to the Nyquist frequency π/ts (1e6 rad/s when continuous).
fn grid(p: &SensitivityParams) -> Vec<f64> {
    let top = if p.ts > 0.0 {
        std::f64::consts::PI / p.ts
    } else {
        1e6
    };
    log_grid(1e-2, top, 6000)
}

/// The phase of `L(jω)` on `w` (deg), continuous: the delay's −ωτ and the lags' −atan terms
/// exactly, the rational rest unwrapped from the top of the band down, where it tends to
/// `K/s` (−90°) for every law here.
fn continuous_phase(c: ControlType, p: &SensitivityParams, w: &[f64]) -> Vec<f64> {
    let lags = |x: f64| {
        let mut ph = -x * (p.delay_s + 0.5 * p.ts);
        if p.amplifier_hz > 0.0 {
            ph -= (x / (std::f64::consts::TAU * p.amplifier_hz)).atan();
        }
        if p.g_pd > 0.0 {
            ph -= (x / p.g_pd).atan();
        }
        ph.to_degrees()
    };
    let mut out = vec![0.0; w.len()];
    let mut prev: Option<f64> = None;
    for i in (0..w.len()).rev() {
        let rest = loop_transfer(c, p, w[i]) / loop_lags(p, w[i]);
        let mut ph = rest.arg().to_degrees();
        if let Some(q) = prev {
            ph += 360.0 * ((q - ph) / 360.0).round();
        }
        prev = Some(ph);
        out[i] = ph + lags(w[i]);
    }
    out
}

/// The margins of `c`'s loop with parameters `p`: for a P/A law, those of the worse of its
/// aperiodic and periodic loops, and the growth of its slow modes (see the module docs).
pub fn margins(c: ControlType, p: &SensitivityParams) -> Margins {
    if !law(c).separated || p.pasf_envelope.is_some() {
        return loop_margins(c, p);
    }
    let env = |f: f64| SensitivityParams {
        pasf_envelope: Some(f),
        ..p.clone()
    };
    let (pa, pp) = (env(0.0), env(1.0));
    let (a, b) = (loop_margins(c, &pa), loop_margins(c, &pp));
    let pm = |m: &Margins| m.phase_margin_deg.unwrap_or(f64::INFINITY);
    let periodic_worse = match (a.stable, b.stable) {
        (true, false) => true,
        (false, true) => false,
        _ => pm(&b) < pm(&a),
    };
    let (mut m, name) = if periodic_worse {
        (b, "periodic")
    } else {
        (a, "aperiodic")
    };
    m.envelope = Some(name);
    let top = if p.ts > 0.0 {
        std::f64::consts::PI / p.ts
    } else {
        1e6
    };
    let w0 = std::f64::consts::TAU / p.period;
    let mut growth = f64::NEG_INFINITY;
    let mut k = 1.0;
    while k * w0 < top {
        let w = k * w0;
        let (la, lp) = (loop_transfer(c, &pa, w), loop_transfer(c, &pp, w));
        growth = growth.max((-p.rho * (1.0 + lp) / (1.0 + la)).re);
        k += 1.0;
    }
    m.comb_growth_per_s = growth.is_finite().then_some(growth);
    m
}

/// The margins of one loop (a P/A law's full loop, comb included, when no envelope is set).
fn loop_margins(c: ControlType, p: &SensitivityParams) -> Margins {
    let w = grid(p);
    let l: Vec<_> = w.iter().map(|&x| loop_transfer(c, p, x)).collect();
    let phase = continuous_phase(c, p, &w);
    let interp = |i: usize, t: f64| (w[i - 1].ln() + t * (w[i].ln() - w[i - 1].ln())).exp();
    let mut pm: Option<(f64, f64)> = None;
    let mut last_cross = None;
    for i in 1..w.len() {
        let (a, b) = (l[i - 1].norm().ln(), l[i].norm().ln());
        if (a >= 0.0) != (b >= 0.0) {
            let t = a / (a - b);
            let m = 180.0 + phase[i - 1] + t * (phase[i] - phase[i - 1]);
            if pm.is_none_or(|(x, _)| m < x) {
                pm = Some((m, interp(i, t)));
            }
            last_cross = Some(i);
        }
    }
    // The first phase crossover (−180° − k·360°) above the last gain crossover.
    let mut gm = None;
    if let Some(start) = last_cross {
        for i in start.max(1)..w.len() {
            let (a, b) = (phase[i - 1] + 180.0, phase[i] + 180.0);
            let k = (a / 360.0).floor();
            let edge = 360.0 * k;
            if b < edge {
                let t = (a - edge) / (a - b);
                let gain = l[i - 1].norm().ln() + t * (l[i].norm().ln() - l[i - 1].norm().ln());
                gm = Some((-20.0 * gain / std::f64::consts::LN_10, interp(i, t)));
                break;
            }
        }
    }
    Margins {
        phase_margin_deg: pm.map(|x| x.0),
        gain_crossover_rad_s: pm.map(|x| x.1),
        gain_margin_db: gm.map(|x| x.0),
        phase_crossover_rad_s: gm.map(|x| x.1),
        // A loop still above unit gain at the top of the band (the Nyquist frequency of a
        // sampled loop) has its crossover where no margin can be read: not stable.
        stable: pm.is_none_or(|(m, _)| m > 0.0)
            && gm.is_none_or(|(g, _)| g > 0.0)
            && l.last().is_some_and(|x| x.norm() < 1.0),
        envelope: None,
        comb_growth_per_s: None,
    }
}

/// The largest DOB cutoff g (rad/s) up to `g_max` for which `c`'s loop with the other
/// parameters of `p` is stable, by bisection (to 0.1 %); `None` when even `g_min` is not. A
/// sampled loop's cutoff stays below its Nyquist frequency π/ts (the discrete filter's limit),
/// so `g_max` is capped there.
pub fn max_stable_g(c: ControlType, p: &SensitivityParams, g_min: f64, g_max: f64) -> Option<f64> {
    let g_max = if p.ts > 0.0 {
        g_max.min(0.999 * std::f64::consts::PI / p.ts)
    } else {
        g_max
    };
    let stable = |g: f64| margins(c, &SensitivityParams { g, ..p.clone() }).stable;
    if !stable(g_min) {
        return None;
    }
    if stable(g_max) {
        return Some(g_max);
    }
    let (mut lo, mut hi) = (g_min, g_max);
    while hi / lo > 1.001 {
        let mid = (lo * hi).sqrt();
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}
