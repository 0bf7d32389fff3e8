//! Parameters of one controlled joint ([`super::JointControl`]), serde-deserializable.
//! Units: SI, joint space, link side.

use super::filter::PseudoDerivative;
use super::rtob::DEFAULT_V_EPS;
use super::types::ControlType;
use serde::{Deserialize, Serialize};

/// Everything a [`super::JointControl`] is built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointParams {
    /// Sample time (s), 1e-4 in the paper.
    pub ts: f64,
    /// Control type.
    pub control: ControlType,
    /// The controller's nominal model of the joint.
    pub nominal: NominalJoint,
    /// Observer cutoffs and control gains.
    pub gains: Gains,
    /// PASF and start-up schedule.
    #[serde(default)]
    pub pasf: PasfParams,
}

/// Nominal (believed) joint parameters, link side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalJoint {
    /// Nominal inertia Jn (kg m²).
    pub jn: f64,
    /// Nominal torque constant Ktn (N m/A).
    pub ktn: f64,
    /// Gear ratio Gr.
    pub gear_ratio: f64,
    /// Current limit (A).
    pub current_limit: f64,
    /// Nominal Coulomb friction (N m, link side).
    #[serde(default)]
    pub coulomb: f64,
    /// Nominal viscous friction (N m s/rad).
    #[serde(default)]
    pub viscous: f64,
    /// Width of the smoothed sign of the Coulomb friction (rad/s).
    #[serde(default = "default_v_eps")]
    pub v_eps: f64,
}

/// Cutoffs (rad/s) and control gains (joint space). Gains a law does not use may be 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// DOB cutoff g (rad/s).
    pub g_dob: f64,
    /// RTOB cutoff (rad/s).
    pub g_rtob: f64,
    /// Pseudo-derivative cutoff (rad/s), 1000 in the paper.
    #[serde(default = "default_g_pd")]
    pub g_pd: f64,
    /// Ki (s⁻²).
    #[serde(default)]
    pub ki: f64,
    /// Kd (s⁻¹).
    #[serde(default)]
    pub kd: f64,
    /// Kf (rad s⁻² per N m).
    #[serde(default)]
    pub kf: f64,
    /// Virtual inertia Mv = Jv (kg m²).
    #[serde(default)]
    pub mv: f64,
    /// Virtual viscosity Dv (N m s/rad).
    #[serde(default)]
    pub dv: f64,
    /// Virtual stiffness Kv (N m/rad).
    #[serde(default)]
    pub kv: f64,
}

/// PASF and start-up schedule (Section IV-A).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PasfParams {
    /// Period Π (s), a whole number of samples.
    #[serde(default = "default_period")]
    pub period: f64,
    /// ρ (rad/s) for t < t_switch.
    #[serde(default = "default_rho_startup")]
    pub rho_startup: f64,
    /// ρ (rad/s) from t_switch on.
    #[serde(default = "default_rho")]
    pub rho: f64,
    /// Switch from the start-up control to the P/A control (s).
    #[serde(default = "default_t_switch")]
    pub t_switch: f64,
    /// Order of the PASF (1 = the paper's first order).
    #[serde(default = "default_order")]
    pub order: usize,
    /// Time constant (s) with which the acceleration mismatch between the start-up law and
    /// the P/A law at the switch fades out (bumpless transfer).
    #[serde(default = "default_bumpless_tau")]
    pub bumpless_tau: f64,
    /// The control that runs for t < t_switch.
    #[serde(default)]
    pub startup: Startup,
}

/// The start-up control of a P/A experiment.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Startup {
    /// The conventional control of the same family ([`super::ControlType::startup`]).
    #[default]
    Family,
    /// Impedance control in impedance form, `a_ref = (Zv (v^cmd - v) - f̂)/Mv` on the whole
    /// signals: PIAF's periodic row of Table II without the separation. It needs no position
    /// gains, and it leaves at the switch the periodic force `-Hv θ_p` that PIAF then keeps
    /// (a force start-up at 0 N leaves a periodic force that PIAF must change, and ρ = 0.01 rad/s
    /// learns a change at 2 % per period).
    ImpedanceForm,
}

impl Default for PasfParams {
    fn default() -> Self {
        Self {
            period: default_period(),
            rho_startup: default_rho_startup(),
            rho: default_rho(),
            t_switch: default_t_switch(),
            order: default_order(),
            bumpless_tau: default_bumpless_tau(),
            startup: Startup::Family,
        }
    }
}

fn default_v_eps() -> f64 {
    DEFAULT_V_EPS
}
fn default_g_pd() -> f64 {
    PseudoDerivative::DEFAULT_CUTOFF
}
fn default_period() -> f64 {
    2.0
}
fn default_rho_startup() -> f64 {
    1.0
}
fn default_rho() -> f64 {
    0.01
}
fn default_t_switch() -> f64 {
    10.0
}
fn default_order() -> usize {
    1
}
fn default_bumpless_tau() -> f64 {
    0.1
}
