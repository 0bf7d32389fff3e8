//! DOB-based acceleration control system (ACS) of one joint, Section III-A.
//!
//! Link-side nominal model `Jn θ'' = Ktn Gr I - τ_dis`:
//!
//! ```text
//! I      = Jn a_ref/(Ktn Gr) + τ̂_dis/(Ktn Gr),   then |I| <= I_max
//! τ̂_dis = LPF_g(Ktn Gr I_applied + g Jn v) - g Jn v,   LPF_g = g/(s+g) (Tustin)
//! ```
//!
//! At tick n the observer uses `I_applied[n-1]`, the current that acted during the interval
//! that produced θ[n] (causal, no algebraic loop), and the current actually applied after
//! saturation (no wind-up). The transfer function it implements is
//! `τ̂_dis = Q (Ktn Gr I_applied - Jn s v)`, `Q = g/(s+g)`.

use super::error::{ControlError, positive};
use super::filter::LowPass;

/// DOB acceleration controller of one joint.
#[derive(Debug, Clone)]
pub struct Dob {
    jn: f64,
    ktgr: f64,
    g: f64,
    i_max: f64,
    lpf: LowPass,
    tau_dis: f64,
}

impl Dob {
    /// Nominal link-side inertia `jn` (kg m^2), torque constant `ktn` (N m/A), gear ratio
    /// `gear_ratio`, cutoff `g` (rad/s, below π/ts), current limit `i_max` (A), sample time `ts` (s).
    pub fn new(
        jn: f64,
        ktn: f64,
        gear_ratio: f64,
        g: f64,
        i_max: f64,
        ts: f64,
    ) -> Result<Self, ControlError> {
        positive("nominal.jn", jn)?;
        positive("nominal.ktn", ktn)?;
        positive("nominal.gear_ratio", gear_ratio)?;
        positive("nominal.current_limit", i_max)?;
        let lpf = LowPass::new(g, ts).map_err(|e| e.named("gains.g_dob"))?;
        Ok(Self {
            jn,
            ktgr: ktn * gear_ratio,
            g,
            i_max,
            lpf,
            tau_dis: 0.0,
        })
    }

    /// One tick: acceleration reference `a_ref` (rad/s^2), measured velocity `v` (rad/s),
    /// current reference of the previous tick `i_ref_prev` (A, the
    /// controller's own saturated output: a real controller never sees the drive's current); returns the saturated
    /// current command (A).
    #[inline]
    pub fn step(&mut self, a_ref: f64, v: f64, i_ref_prev: f64) -> f64 {
        let gjv = self.g * self.jn * v;
        self.tau_dis = self.lpf.step(self.ktgr * i_ref_prev + gjv) - gjv;
        self.current_for(a_ref)
    }

    /// The saturated current (A) the last disturbance estimate gives for `a_ref` (rad/s^2).
    #[inline]
    pub fn current_for(&self, a_ref: f64) -> f64 {
        ((self.jn * a_ref + self.tau_dis) / self.ktgr).clamp(-self.i_max, self.i_max)
    }

    /// The disturbance estimate τ̂_dis of the last tick (N m).
    pub fn tau_dis(&self) -> f64 {
        self.tau_dis
    }

    /// Current limit (A).
    pub fn current_limit(&self) -> f64 {
        self.i_max
    }
}
