//! The twin's true parameters: what the simulated arm really is.
//!
//! They start as the robot files say and may be changed on purpose (a scenario's `twin` section)
//! so that the controller's nominal model, which lives elsewhere, is wrong by a known amount.

use crate::robot::description::RobotDescription;
use crate::twin::actuator::ActuatorParams;
use crate::twin::encoder::Quantization;
use crate::twin::flex::FlexParams;
use crate::twin::friction::DryFriction;
use crate::twin::motor::Motor;
use crate::twin::noise::NoiseParams;

/// True parameters of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinJointParams {
    /// The true motor: torque constant, current limit and gear ratio.
    pub motor: Motor,
    /// Reflected rotor inertia Gr²·J_rotor (kg m²), added to the joint's diagonal inertia.
    pub armature: f64,
    /// Viscous friction b (N m s/rad).
    pub viscous_friction: f64,
    /// Coulomb (dry) friction Fc (N m): what friction resists with while sliding.
    pub coulomb_friction: f64,
    /// Breakaway torque Fs ≥ Fc (N m): what dry friction resists with at rest (the static
    /// peak; ignored unless `stribeck_velocity` > 0, see [`TwinJointParams::dry_friction`]).
    pub breakaway_friction: f64,
    /// Stribeck velocity vs (rad/s) over which the static peak fades to Fc.
    pub stribeck_velocity: f64,
    /// Encoder counts per motor revolution.
    pub encoder_counts: u32,
    /// How the encoder counts.
    pub quantization: Quantization,
    /// The gear's torsional stiffness and damping; `None`: a rigid gear.
    pub flex: Option<FlexParams>,
    /// Noise of the encoder's reading, level in counts; `None`: a noiseless encoder.
    pub encoder_noise: Option<NoiseParams>,
    /// Noise of the drive's current sensor, level in amperes (the current loop regulates the
    /// sensed current, so the motor's current carries its negative); `None`: a noiseless one.
    pub current_noise: Option<NoiseParams>,
}

impl TwinJointParams {
    /// The joint's dry friction: a static peak only with a Stribeck velocity above 0 and a
    /// breakaway torque above Coulomb, plain Coulomb friction otherwise (so that setting
    /// `coulomb_friction` alone, e.g. to 0, is what it says).
    pub fn dry_friction(&self) -> DryFriction {
        let f = DryFriction {
            coulomb: self.coulomb_friction,
            breakaway: self.breakaway_friction,
            stribeck_velocity: self.stribeck_velocity,
        };
        if f.has_static_peak() {
            f
        } else {
            DryFriction::coulomb(self.coulomb_friction)
        }
    }
}

/// True parameters of the whole twin.
#[derive(Debug, Clone, PartialEq)]
pub struct TwinParams {
    /// Physics and control period (s); the paper's 0.1 ms by default.
    pub ts: f64,
    /// Rapier solver iterations per step (1 by default; see [`crate::twin`] for the accuracy).
    pub solver_iterations: usize,
    /// Gravity along world z (m/s², negative is down).
    pub gravity_z: f64,
    /// Delay and amplifier between the controller's current and the motor (every joint).
    pub actuator: ActuatorParams,
    /// Per joint, URDF order.
    pub joints: Vec<TwinJointParams>,
    /// Seed of the sensors' noise streams (one stream per sensor per joint, see
    /// [`crate::twin::noise`]).
    pub noise_seed: u64,
}

/// The paper's sampling period (s).
pub const DEFAULT_TS: f64 = 1e-4;

impl TwinParams {
    /// The parameters the robot files describe, stepping at [`DEFAULT_TS`].
    pub fn from_description(desc: &RobotDescription) -> Self {
        Self {
            ts: DEFAULT_TS,
            solver_iterations: 1,
            gravity_z: -9.81,
            actuator: ActuatorParams::IDEAL,
            joints: desc
                .joints
                .iter()
                .map(|j| TwinJointParams {
                    motor: Motor::from_data(&j.motor),
                    armature: j.motor.armature(),
                    viscous_friction: j.viscous_friction,
                    coulomb_friction: j.coulomb_friction,
                    breakaway_friction: j.coulomb_friction,
                    stribeck_velocity: 0.0,
                    encoder_counts: j.motor.encoder_counts,
                    quantization: Quantization::Nearest,
                    flex: None,
                    encoder_noise: None,
                    current_noise: None,
                })
                .collect(),
            noise_seed: 0,
        }
    }

    /// The same parameters without friction (for tests and gravity checks).
    pub fn frictionless(mut self) -> Self {
        for j in &mut self.joints {
            j.viscous_friction = 0.0;
            j.coulomb_friction = 0.0;
            j.breakaway_friction = 0.0;
        }
        self
    }
}
