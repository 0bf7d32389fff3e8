//! The flexible gear in the loop: the two-inertia plant of [`crate::twin::flex`] as the
//! frequency analyses see it, with its values taken where the twin takes them (the realism
//! profile's flexible joints, the robot files' rotor, the link side of the mass matrix at the
//! scenario's initial posture).

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::robot::NominalModel;
use crate::scenario::Setup;

/// The two-inertia plant of a flexible gear, link side, as the twin has it
/// ([`crate::twin::FlexibleJoint`]): the truth, not the controller's model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gear {
    /// Reflected rotor inertia J_m = Gr² J_rotor (kg m²).
    pub rotor_inertia: f64,
    /// Link-side inertia J_l the gear drives (kg m²; the mass matrix's diagonal at the posture
    /// without the rotor).
    pub link_inertia: f64,
    /// Torsional stiffness k (N m/rad).
    pub stiffness: f64,
    /// Torsional damping c (N m s/rad).
    pub damping: f64,
}

impl Gear {
    /// The rotor's admittance `H(jω) = v_m/τ` (rad/s per N m) against the environment `ze`
    /// (N m s/rad) on the link (see the module docs).
    pub fn rotor_admittance(&self, omega: f64, ze: Complex<f64>) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        let zs = self.damping + self.stiffness / s;
        let link = s * self.link_inertia + ze;
        // As one fraction: finite (zero) at the undamped anti-resonance, where link + zs = 0.
        (link + zs) / (s * self.rotor_inertia * (link + zs) + zs * link)
    }

    /// The free pair's mode `√(k (1/J_m + 1/J_l))` (rad/s): the resonance the rotor sees.
    pub fn mode_rad_s(&self) -> f64 {
        (self.stiffness * (1.0 / self.rotor_inertia + 1.0 / self.link_inertia)).sqrt()
    }

    /// The link's mode on a held rotor `√(k/J_l)` (rad/s): the rotor's anti-resonance.
    pub fn antiresonance_rad_s(&self) -> f64 {
        (self.stiffness / self.link_inertia).sqrt()
    }

    /// Checks every value (positive inertias and stiffness, damping >= 0); the error names the
    /// field under `gear.`.
    pub fn check(&self) -> Result<(), String> {
        for (name, v, min_ok) in [
            ("rotor_inertia", self.rotor_inertia, false),
            ("link_inertia", self.link_inertia, false),
            ("stiffness", self.stiffness, false),
            ("damping", self.damping, true),
        ] {
            if !(v.is_finite() && (v > 0.0 || (min_ok && v == 0.0))) {
                let want = if min_ok { ">= 0" } else { "> 0" };
                return Err(format!("gear.{name}: {v} must be a finite number {want}"));
            }
        }
        Ok(())
    }
}

impl Gear {
    /// The gear of joint `joint` (URDF index) of the twin `setup` builds: its flexible rotor's
    /// stiffness, damping and inertia, and the link-side inertia at the initial posture (the
    /// true mass matrix's diagonal without the rotor, the other joints held: what
    /// [`crate::scenario::Setup`] checks the gear's integration against). `None` where the
    /// joint is rigid.
    pub fn of_joint(setup: &Setup, joint: usize) -> Option<Self> {
        let flex = setup
            .twin()
            .flexible_joints()
            .get(joint)
            .copied()
            .flatten()?;
        // The truth's model (the robot files), not the controller's with its mass errors.
        let model = NominalModel::new(setup.description()).ok()?;
        let link = model.mass_matrix_diagonal(setup.q0())[joint] - model.armature(joint);
        Some(Self {
            rotor_inertia: flex.rotor_inertia,
            link_inertia: link,
            stiffness: flex.params.stiffness,
            damping: flex.params.damping,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::sensitivity::{SensitivityParams, loop_transfer};
    use crate::control::ControlType;

    /// A stiff gear is the rigid plant: with Mn = J_m + J_l the position loop with the real
    /// loop's lags is the nominal one (to the spring's compliance, (ω/ω_mode)² ≤ 2.5e-5 here).
    #[test]
    fn a_stiff_gear_is_the_rigid_loop() {
        let rigid = SensitivityParams {
            mn: 1.5,
            delay_s: 1e-4,
            ts: 1e-4,
            amplifier_hz: 2000.0,
            g_pd: 1000.0,
            ..SensitivityParams::default()
        };
        let gear = Gear {
            rotor_inertia: 1.2,
            link_inertia: 0.3,
            stiffness: 1e12,
            damping: 0.0,
        };
        let flex = SensitivityParams {
            gear: Some(gear),
            ..rigid.clone()
        };
        let c = ControlType::Position;
        for w in [1.0, 100.0, 1000.0, 10_000.0] {
            let (a, b) = (loop_transfer(c, &rigid, w), loop_transfer(c, &flex, w));
            assert!((a - b).norm() <= 1e-4 * a.norm(), "at {w}: {a} vs {b}");
        }
    }

    /// The rotor's admittance has its resonance at √(k (1/J_m + 1/J_l)) and its anti-resonance
    /// at √(k/J_l), and tends to 1/(J_m s) above both.
    #[test]
    fn the_admittance_has_the_pair_s_modes() {
        let g = Gear {
            rotor_inertia: 0.5,
            link_inertia: 0.2,
            stiffness: 13_000.0,
            damping: 0.0,
        };
        let ze = Complex::new(0.0, 0.0);
        let (wr, wa) = (g.mode_rad_s(), g.antiresonance_rad_s());
        assert!((wr - (13_000.0f64 * (2.0 + 5.0)).sqrt()).abs() < 1e-9);
        assert!(g.rotor_admittance(wr * (1.0 + 1e-9), ze).norm() > 1e5);
        let (at, below) = (g.rotor_admittance(wa, ze), g.rotor_admittance(0.5 * wa, ze));
        assert!(at.norm() < 1e-6 * below.norm(), "{at} against {below}");
        let w = 1e5;
        let h = g.rotor_admittance(w, ze);
        assert!((h.norm() * w * 0.5 - 1.0).abs() < 1e-3, "{h}");
    }
}
