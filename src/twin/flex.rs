//! A flexible joint: the motor's rotor coupled to the link through the gear's torsional
//! stiffness (a harmonic drive's flexspline), the two-inertia model
//!
//! ```text
//! J_m θ̈_m = τ_m − τ_s        J_l θ̈_l = τ_s + (the rest of the arm's dynamics)
//! τ_s = k (θ_m − θ_l) + c (θ̇_m − θ̇_l)
//! ```
//!
//! with everything on the link side of the gear (θ_m the rotor angle divided by Gr, J_m the
//! reflected rotor inertia Gr²·J_rotor, which a rigid joint adds to the link as armature). The
//! rotor is a state of the twin outside rapier; the link meets τ_s as a torque pair (child +,
//! parent −), so the rotor's own reaction on the parent link is left out, as it is for the
//! armature of a rigid joint. The encoder reads the rotor, as on the real arm.
//!
//! Integration: the rotor is stepped first, implicitly in its own spring and damper (stable at
//! any stiffness), against the link's state at the step's start; the link then meets exactly
//! the spring torque the rotor felt over that step (equal and opposite, so the pair conserves
//! momentum). The link side is explicit in the spring: stable while `ts·√(k/J_l) < 2` and
//! accurate for `ts·√(k/J_l) ≪ 1` (the scenario check refuses `> 0.5`).
//! Natural frequency of the free pair: `ω = √(k (1/J_m + 1/J_l))`.

/// Gear stiffness and damping of one joint (link side).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexParams {
    /// Torsional stiffness k (N m/rad).
    pub stiffness: f64,
    /// Torsional damping c (N m s/rad).
    pub damping: f64,
}

/// The rotor of a flexible joint and its spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleJoint {
    /// Stiffness and damping of the gear.
    pub params: FlexParams,
    /// Reflected rotor inertia J_m (kg m²).
    pub rotor_inertia: f64,
    /// Rotor angle θ_m, link side (rad).
    pub angle: f64,
    /// Rotor velocity θ̇_m, link side (rad/s).
    pub velocity: f64,
    /// Held by the brake (a protective stop).
    pub braked: bool,
}

impl FlexibleJoint {
    /// A rotor of inertia `rotor_inertia` (kg m²) at rest at the link's angle `angle` (rad): the
    /// spring relaxed.
    pub fn new(params: FlexParams, rotor_inertia: f64, angle: f64) -> Self {
        Self {
            params,
            rotor_inertia,
            angle,
            velocity: 0.0,
            braked: false,
        }
    }

    /// The spring-damper torque τ_s on the link (N m) for the link's angle and velocity.
    pub fn spring_torque(&self, link_angle: f64, link_velocity: f64) -> f64 {
        self.params.stiffness * (self.angle - link_angle)
            + self.params.damping * (self.velocity - link_velocity)
    }

    /// Steps the rotor by `ts` under the motor torque `motor_torque` (N m, link side) against a
    /// link at `link_angle`, `link_velocity` (the step's start): backward Euler in the rotor's
    /// velocity, so the rotor's spring and damper are implicit. Returns the spring torque the
    /// rotor felt over the step, `τ_m − J_m (θ̇_m' − θ̇_m)/ts` (N m), which is what the link must
    /// meet: action and reaction are then equal, and the pair conserves momentum (a link given
    /// the spring torque of the step's start instead would leave a drag of k·ts on the rotor).
    pub fn step(&mut self, motor_torque: f64, link_angle: f64, link_velocity: f64, ts: f64) -> f64 {
        let FlexParams {
            stiffness: k,
            damping: c,
        } = self.params;
        if self.braked {
            // The brake holds the rotor; the link meets the spring as it stands.
            self.velocity = 0.0;
            return self.spring_torque(link_angle, link_velocity);
        }
        let jm = self.rotor_inertia;
        let v0 = self.velocity;
        self.velocity = (jm * v0
            + ts * (motor_torque - k * (self.angle - link_angle) + c * link_velocity))
            / (jm + ts * c + ts * ts * k);
        self.angle += ts * self.velocity;
        motor_torque - jm * (self.velocity - v0) / ts
    }
}
