//! Dry joint friction with a static peak (Stribeck), held by rapier's implicit friction.
//!
//! Rapier's per-DoF dry friction is a constraint whose impulse is bounded by `limit·ts`: it
//! holds a joint exactly (stick) as long as less than `limit` is needed, and resists with
//! exactly `limit` while sliding. The Stribeck curve enters through that bound, set every step
//! from the joint's velocity at the step's start:
//!
//! ```text
//! limit(v) = Fc + (Fs − Fc)·exp(−(v/vs)²)
//! ```
//!
//! so a joint at rest breaks away only at the breakaway torque Fs, and once sliding faster than
//! a few vs it meets the Coulomb level Fc. Viscous friction stays rapier's per-DoF damping.

/// One joint's dry friction (N m, rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DryFriction {
    /// Coulomb level Fc (N m): the resistance while sliding fast.
    pub coulomb: f64,
    /// Breakaway torque Fs ≥ Fc (N m): the largest torque friction resists at rest.
    pub breakaway: f64,
    /// Stribeck velocity vs (rad/s): how fast the static peak fades with speed.
    pub stribeck_velocity: f64,
}

impl DryFriction {
    /// Coulomb friction without a static peak.
    pub fn coulomb(fc: f64) -> Self {
        Self {
            coulomb: fc,
            breakaway: fc,
            stribeck_velocity: 0.0,
        }
    }

    /// True when the bound depends on the velocity (a static peak above Coulomb).
    pub fn has_static_peak(&self) -> bool {
        self.breakaway > self.coulomb && self.stribeck_velocity > 0.0
    }

    /// The largest torque friction resists with at velocity `v` (rad/s): Fs at rest, falling to
    /// Fc with speed.
    pub fn limit(&self, v: f64) -> f64 {
        if !self.has_static_peak() {
            return self.coulomb;
        }
        let r = v / self.stribeck_velocity;
        self.coulomb + (self.breakaway - self.coulomb) * (-r * r).exp()
    }
}
