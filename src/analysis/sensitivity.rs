//! Complementary sensitivity functions of the nine controls: eq. (12), (17), (22), (27),
//! (32), (37) of the paper, and the conventional controls with F = 1.
//!
//! The OCR of the paper garbles some of them, so they are derived here from the block
//! diagram (Fig. 6) and the modelling error `v = (1 + Δ) Ktn (Mn s + Ze)⁻¹ I`: with the DOB
//! `Ktn I = Mn (a_ref - Q s v)/(1 - Q)` and a law written as `a_ref = -K_c(s) v` (commands
//! zero, f̂ = Ze v), the transfer function seen by Δ is
//!
//! ```text
//! T(s) = -(Q s + K_c) / (s + Mn⁻¹ (1 - Q) Ze + K_c)
//! K_c  = -Σ_i C_i Σ_j Γfb_ij G_j,   G = [F, 1 - F, F Ze, (1 - F) Ze]   (conventional: [1, 0, Ze, 0])
//! ```
//!
//! K_c is computed from the same Table II data the controller runs on ([`crate::control::law`]).
//! It reproduces the printed forms: PVAF `K_c = Kf Ze + (Cv - Kf Ze) F` (12), PFAV
//! `Cv + (Kf Ze - Cv) F` (17), PVAI `Cv (Hv + Ze (1 - F))/Hv` (22), PIAV `Cv (Hv + Ze F)/Hv`
//! (27), PFAI `(Ze + Zv (1 - F))/Mv` (32), PIAF `(Ze + Zv F)/Mv` (37) — the test
//! tests/control_sensitivity.rs checks them against those printed formulas. Ktn cancels.
//!
//! A real loop adds, between the DOB's current and the torque, the actuator
//! `P(s) = e^(−s (d Ts + Ts/2)) / (1 + s/ωa)` (d ticks of computation delay, the zero-order
//! hold's half sample, the current amplifier's lag) and, between the angle and the controller,
//! the pseudo-derivative `Gv(s) = g_pd/(s + g_pd)`. With them the modelling error sees
//!
//! ```text
//! T(s) = −P Gv (Q s + K_c) / ((1 − Q)(s + Ze/Mn) + P Gv (Q s + K_c))
//! ```
//!
//! (the formula above when P = Gv = 1), and the nominal loop is stable when the loop transfer
//! `L(s) = P Gv (Q s + K_c) / ((1 − Q)(s + Ze/Mn))` keeps a positive phase margin. In a sampled
//! loop (ts > 0) the DOB reads the current of the previous tick, so `1 − Q` becomes
//! `1 − Q e^(−s ts)` in both
//! ([`crate::analysis::stability`]). All four are off by default (the paper's T).
//!
//! A flexible gear ([`Gear`], the twin's two-inertia joint of [`crate::twin::flex`]) replaces
//! the rigid plant `1/(Mn s + Ze)` by the rotor's admittance, the encoder being on the rotor:
//!
//! ```text
//! J_m s v_m = τ − Zs (v_m − v_l),   J_l s v_l + Ze v_l = Zs (v_m − v_l),   Zs = c + k/s
//! H(s) = v_m/τ = 1 / (J_m s + Zs (J_l s + Ze)/(J_l s + Ze + Zs))
//! L(s) = P Gv Mn H (Q s + K_c) / (1 − Q)
//! ```
//!
//! with the truth's inertias (J_m the reflected rotor, J_l the link side) against the
//! controller's nominal Mn, so that a nominal inertia off the truth shows as a loop gain
//! Mn/(J_m + J_l) at low frequencies and Mn/J_m above the gear's mode. The RTOB's force
//! `f̂ = τ − Mn s v_m` is then `(1/H − Mn s) v_m`, which K_c's force terms take in place of
//! `Ze v` (the two are equal for the rigid nominal plant). Without a gear L is the nominal
//! loop above, unchanged.
//!
//! Defaults (Fig. 7): Mn = 0.3, Ktn = 0.24, Ki = 6400, Kd = 240, Kf = 5, Mv = 0.1, Dv = 50,
//! Kv = 800, ρ = 1 rad/s, Π = 2π s. Not in the caption, chosen: DOB cutoff g = 500 rad/s
//! (Table III's DOB cutoff of the 1-DOF experiments), environment D = 10 N s/m and
//! K = 1000 N/m (a soft environment inside the range Fig. 7 sweeps).

use super::bode::{Bode, log_grid};
pub use super::gear::Gear;
use super::pasf_response::pasf_analytic;
use crate::control::ControlType;
use crate::control::law::{Atom, Ctrl, law};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// Parameters of T(jω).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensitivityParams {
    /// Nominal mass/inertia Mn.
    pub mn: f64,
    /// Nominal thrust/torque constant (cancels in T; kept for the record).
    pub ktn: f64,
    /// DOB cutoff g (rad/s).
    pub g: f64,
    /// Position gain Ki (s⁻²).
    pub ki: f64,
    /// Velocity gain Kd (s⁻¹).
    pub kd: f64,
    /// Force gain Kf.
    pub kf: f64,
    /// Virtual mass/inertia Mv.
    pub mv: f64,
    /// Virtual damping Dv.
    pub dv: f64,
    /// Virtual stiffness Kv.
    pub kv: f64,
    /// ρ (rad/s).
    pub rho: f64,
    /// Π (s).
    pub period: f64,
    /// Environment viscosity D.
    pub d: f64,
    /// Environment stiffness K.
    pub k: f64,
    /// Computation and I/O delay (s), d·Ts; 0: none.
    #[serde(default)]
    pub delay_s: f64,
    /// Sample time Ts (s) of the zero-order hold (a Ts/2 delay); 0: continuous.
    #[serde(default)]
    pub ts: f64,
    /// Current amplifier bandwidth (Hz); 0: an ideal current source.
    #[serde(default)]
    pub amplifier_hz: f64,
    /// Pseudo-derivative cutoff g_pd (rad/s) of the measured velocity; 0: the true velocity.
    #[serde(default)]
    pub g_pd: f64,
    /// A flexible gear between the motor and the link, the encoder on the rotor; `None`: a
    /// rigid joint (the nominal plant `1/(Mn s + Ze)`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear: Option<Gear>,
    /// The PASF taken as this constant F (0: a P/A law's aperiodic loop, 1: its periodic one;
    /// [`crate::analysis::stability`]'s envelopes); `None`: the PASF's response (eq. 5).
    #[serde(skip)]
    pub pasf_envelope: Option<f64>,
}

impl Default for SensitivityParams {
    fn default() -> Self {
        Self {
            mn: 0.3,
            ktn: 0.24,
            g: 500.0,
            ki: 6400.0,
            kd: 240.0,
            kf: 5.0,
            mv: 0.1,
            dv: 50.0,
            kv: 800.0,
            rho: 1.0,
            period: 2.0 * std::f64::consts::PI,
            d: 10.0,
            k: 1000.0,
            delay_s: 0.0,
            ts: 0.0,
            amplifier_hz: 0.0,
            g_pd: 0.0,
            gear: None,
            pasf_envelope: None,
        }
    }
}

/// One point of T(jω).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityPoint {
    /// Frequency ω (rad/s).
    pub omega: f64,
    /// |T(jω)| (dB).
    pub gain_db: f64,
    /// Phase of T(jω) (degrees).
    pub phase_deg: f64,
}

/// The JSON of `analyze sensitivity --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityResponse {
    /// The control type analysed.
    pub control: ControlType,
    /// The plant and controller parameters used.
    pub params: SensitivityParams,
    /// T(jω) on the frequency grid.
    pub points: Vec<SensitivityPoint>,
}

/// `K_c(jω)` of a control type from Table II (see the module docs).
pub fn loop_gain(c: ControlType, p: &SensitivityParams, omega: f64) -> Complex<f64> {
    let ze = Complex::new(p.d, 0.0) + p.k / Complex::new(0.0, omega);
    loop_gain_with_force(c, p, omega, ze)
}

/// `K_c(jω)` with the force the controller reads per unit of measured velocity, `f̂ = zf v`
/// (N m s/rad; `Ze` for the rigid nominal plant).
pub fn loop_gain_with_force(
    c: ControlType,
    p: &SensitivityParams,
    omega: f64,
    zf: Complex<f64>,
) -> Complex<f64> {
    let s = Complex::new(0.0, omega);
    let one = Complex::new(1.0, 0.0);
    let l = law(c);
    let f = if let Some(f) = p.pasf_envelope {
        Complex::new(f, 0.0)
    } else if l.separated {
        pasf_analytic(1, p.rho, p.period, omega)
    } else {
        one
    };
    let zv = one * p.dv + p.kv / s;
    let hv = s * p.mv + zv;
    let g = if l.separated {
        [f, one - f, f * zf, (one - f) * zf]
    } else {
        [one, Complex::new(0.0, 0.0), zf, Complex::new(0.0, 0.0)]
    };
    let cv = one * p.kd + p.ki / s;
    let n = if l.separated { 2 } else { 1 };
    let mut kc = Complex::new(0.0, 0.0);
    for chan in &l.channels[..n] {
        let ci = match chan.c {
            Ctrl::Cv => cv,
            Ctrl::Kf => one * p.kf,
            Ctrl::InvMv => one / p.mv,
        };
        let mut e = Complex::new(0.0, 0.0);
        for (atom, gj) in chan.fb.iter().zip(g.iter()) {
            let op = match atom {
                Atom::Zero => continue,
                Atom::One => one,
                Atom::MinusOne => -one,
                Atom::Zv => zv,
                Atom::MinusZv => -zv,
                Atom::MinusHvInv => -one / hv,
            };
            e += op * gj;
        }
        kc -= ci * e;
    }
    kc
}

/// The actuator and velocity measurement in the loop, `P(jω) Gv(jω)` (1 when all are off).
pub fn loop_lags(p: &SensitivityParams, omega: f64) -> Complex<f64> {
    let s = Complex::new(0.0, omega);
    let one = Complex::new(1.0, 0.0);
    let mut x = one;
    let delay = p.delay_s + 0.5 * p.ts;
    if delay > 0.0 {
        x *= Complex::from_polar(1.0, -omega * delay);
    }
    if p.amplifier_hz > 0.0 {
        x /= one + s / (std::f64::consts::TAU * p.amplifier_hz);
    }
    if p.g_pd > 0.0 {
        x *= p.g_pd / (s + p.g_pd);
    }
    x
}

/// Complementary sensitivity T(jω) (with the loop's lags where `p` has them).
pub fn complementary_sensitivity(
    c: ControlType,
    p: &SensitivityParams,
    omega: f64,
) -> Complex<f64> {
    // T = −L/(1 + L): the modelling error sees the loop's complementary sensitivity.
    let l = loop_transfer(c, p, omega);
    -l / (1.0 + l)
}

/// `1 − Q`, or for a sampled loop `1 − Q e^(−s ts)`: the DOB estimates the disturbance from the
/// current it wrote at the previous tick (its `i_ref_prev`), one sample behind.
fn dob_denominator(p: &SensitivityParams, q: Complex<f64>, omega: f64) -> Complex<f64> {
    let one = Complex::new(1.0, 0.0);
    if p.ts > 0.0 {
        one - q * Complex::from_polar(1.0, -omega * p.ts)
    } else {
        one - q
    }
}

/// The loop's transfer `L(jω) = P Gv (Q s + K_c) / ((1 − Q)(s + Ze/Mn))` (the nominal loop),
/// or with a flexible gear `P Gv Mn H (Q s + K_c) / (1 − Q)` (see the module docs): the closed
/// loop's characteristic equation is `1 + L = 0`.
pub fn loop_transfer(c: ControlType, p: &SensitivityParams, omega: f64) -> Complex<f64> {
    let s = Complex::new(0.0, omega);
    let one = Complex::new(1.0, 0.0);
    let q = one * p.g / (s + p.g);
    let ze = one * p.d + p.k / s;
    let den = dob_denominator(p, q, omega);
    match &p.gear {
        None => {
            let kc = loop_gain(c, p, omega);
            loop_lags(p, omega) * (q * s + kc) / (den * (s + ze / p.mn))
        }
        Some(gear) => {
            let h = gear.rotor_admittance(omega, ze);
            let lags = loop_lags(p, omega);
            // The RTOB's f̂ = Q (τ_ref_prev − Mn s v̂) per unit v̂ = Gv v_m, with the true torque
            // τ = P τ_ref (the current of the tick before, e^(−s ts), against the actuator's).
            let prev = if p.ts > 0.0 {
                Complex::from_polar(1.0, -omega * p.ts)
            } else {
                one
            };
            let zf = q * (prev / (lags * h) - s * p.mn);
            let kc = loop_gain_with_force(c, p, omega, zf);
            loop_lags(p, omega) * p.mn * h * (q * s + kc) / den
        }
    }
}

/// Default grid: 1e-2 to 1e4 rad/s, 601 log-spaced points.
pub fn default_grid() -> Vec<f64> {
    log_grid(1e-2, 1e4, 601)
}

/// T(jω) on a grid.
pub fn sensitivity_response(
    c: ControlType,
    p: &SensitivityParams,
    omegas: &[f64],
) -> SensitivityResponse {
    let points = omegas
        .iter()
        .map(|&w| {
            let b = Bode::from_complex(complementary_sensitivity(c, p, w));
            SensitivityPoint {
                omega: w,
                gain_db: b.gain_db,
                phase_deg: b.phase_deg,
            }
        })
        .collect();
    SensitivityResponse {
        control: c,
        params: p.clone(),
        points,
    }
}
