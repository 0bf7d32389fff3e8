//! Reaction torque observer (RTOB): the DOB structure with the controller's nominal internal
//! torques removed, so that what remains is the reaction torque of eq. (38):
//!
//! ```text
//! f̂ = LPF_gr(Ktn Gr I_applied + gr Jn v - τ_fric(v) - τ_grav) - gr Jn v
//! τ_fric(v) = Fc tanh(v/v_eps) + Dc v
//! ```
//!
//! f̂ (N m, joint space) is positive when it opposes positive motion (a wall pushed by
//! positive motion gives f̂ > 0). `τ_grav` is the nominal torque that holds the posture
//! (supplied per tick by the caller's nominal model). The smoothed sign `tanh(v/v_eps)`
//! keeps a velocity that flips sign with encoder quantisation from flipping the Coulomb term;
//! the default `v_eps` = 0.01 rad/s is a few times the pseudo-derivative's quantisation noise
//! (one encoder count of ~2e-6 rad at the link, times 2 g_pd/(2 + g_pd ts) ≈ 1900 s^-1,
//! ≈ 4e-3 rad/s). Transfer function: `f̂ = Q (Ktn Gr I - Jn s v - τ_fric - τ_grav)`.

use super::error::{ControlError, non_negative, positive};
use super::filter::LowPass;

/// Default width of the smoothed sign of the Coulomb friction (rad/s).
pub const DEFAULT_V_EPS: f64 = 0.01;

/// Reaction torque observer of one joint.
#[derive(Debug, Clone)]
pub struct Rtob {
    jn: f64,
    ktgr: f64,
    g: f64,
    coulomb: f64,
    viscous: f64,
    v_eps: f64,
    lpf: LowPass,
    f: f64,
}

impl Rtob {
    /// Nominal inertia `jn` (kg m^2), torque constant `ktn` (N m/A), gear ratio, cutoff `g`
    /// (rad/s), nominal Coulomb friction `coulomb` (N m) and viscous friction `viscous`
    /// (N m s/rad), smoothing width `v_eps` (rad/s, > 0), sample time `ts` (s).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        jn: f64,
        ktn: f64,
        gear_ratio: f64,
        g: f64,
        coulomb: f64,
        viscous: f64,
        v_eps: f64,
        ts: f64,
    ) -> Result<Self, ControlError> {
        positive("nominal.jn", jn)?;
        positive("nominal.ktn", ktn)?;
        positive("nominal.gear_ratio", gear_ratio)?;
        non_negative("nominal.coulomb", coulomb)?;
        non_negative("nominal.viscous", viscous)?;
        positive("nominal.v_eps", v_eps)?;
        let lpf = LowPass::new(g, ts).map_err(|e| e.named("gains.g_rtob"))?;
        Ok(Self {
            jn,
            ktgr: ktn * gear_ratio,
            g,
            coulomb,
            viscous,
            v_eps,
            lpf,
            f: 0.0,
        })
    }

    /// Nominal friction torque (N m) at velocity `v` (rad/s).
    #[inline]
    pub fn friction(&self, v: f64) -> f64 {
        self.coulomb * (v / self.v_eps).tanh() + self.viscous * v
    }

    /// One tick: velocity `v` (rad/s), current reference of the previous tick (A), nominal
    /// gravity torque `tau_grav` (N m, the torque that holds the posture); returns f̂ (N m).
    #[inline]
    pub fn step(&mut self, v: f64, i_ref_prev: f64, tau_grav: f64) -> f64 {
        let gjv = self.g * self.jn * v;
        let u = self.ktgr * i_ref_prev + gjv - self.friction(v) - tau_grav;
        self.f = self.lpf.step(u) - gjv;
        self.f
    }

    /// The last estimate (N m).
    pub fn force(&self) -> f64 {
        self.f
    }
}
