//! The twin: the arm's truth. A rapier multibody built from the URDF, driven by geared motors
//! through current commands, with viscous and Coulomb joint friction, reflected rotor inertia,
//! joint limits and quantized encoders, and the non-idealities of a real arm when its
//! parameters ask for them: a delayed, lagging current drive ([`actuator`]), a static friction
//! peak ([`friction`]), flexible gears with the encoder on the rotor ([`flex`]), truncating
//! encoders ([`encoder`]) and noisy sensors ([`noise`]: the encoder's reading and the drive's
//! current sensor).
//!
//! The twin knows nothing of controllers: it takes currents and gives sensed angles. Its true
//! parameters ([`TwinParams`]) are kept apart from the controller's nominal ones.
//!
//! Torques: rapier has no generalized-force API, so a joint torque τ is applied as `+τ·axis` on
//! the child link and `-τ·axis` on the parent, every step. The twin owns the forces on every
//! rapier body ([`BodyWrenches`]): the motors and the environment (the operator's grasp, the
//! palm pad, the wall's hinge) add their wrenches through [`Twin::add_force_at_point`],
//! [`Twin::add_force`] and [`Twin::add_torque`], and the twin sets them on the bodies once per
//! step, just before the physics step, and clears them. Friction is rapier's implicit per-DoF damping (viscous) and dry
//! friction (Coulomb), rotor inertia its per-DoF armature.
//!
//! Accuracy of one solver iteration (rapier's iterations are solver substeps: one integrates at
//! `ts`, four at `ts/4`), measured in `tests/twin_physics.rs` (`solver_iterations_one_against_four`)
//! at posture (b) over 0.1 s: a frictionless torque step of 5 % of the peak torques (0.7 rad,
//! 14 rad/s at the wrist) differs from four iterations by at most 5.3e-4 rad / 9.3e-4 rad/s;
//! with friction and 20 % of the peak torques by 6.1e-5 rad / 3.2e-3 rad/s. A joint driven into
//! its limit at 14 rad/s (joint 2, peak torque, the other joints braked) passes it by 1.09e-3 rad
//! with one iteration (about 0.75 of a step's travel), 8e-8 rad with four; both then rest on it
//! within 1e-7 rad.

pub mod actuator;
pub mod build;
pub mod convert;
pub mod encoder;
pub mod flex;
pub mod forces;
pub mod friction;
pub mod motor;
pub mod noise;
pub mod params;
pub mod state;
pub mod wrench;

#[cfg(test)]
mod patch_tests;

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::prelude::*;

pub use actuator::{Actuator, ActuatorParams, AmplifierLag};
pub use build::ArmHandles;
pub use encoder::{Encoder, Quantization};
pub use flex::{FlexParams, FlexibleJoint};
pub use forces::BodyWrenches;
pub use friction::DryFriction;
pub use motor::Motor;
pub use noise::{NoiseParams, NoiseSource, Sensor};
pub use params::{DEFAULT_TS, TwinJointParams, TwinParams};

use crate::robot::description::RobotDescription;

/// Distance from a joint limit (rad) within which the twin keeps rapier's limit constraint on.
pub const LIMIT_MARGIN: f64 = 0.01;

/// A problem building the twin.
#[derive(Debug, thiserror::Error)]
pub enum TwinError {
    /// A parameter of the twin (named by `field`) cannot be used.
    #[error("{field}: {reason}")]
    Invalid {
        /// The parameter.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// The true state of the joints after a step.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    /// True joint angles (rad).
    pub position: Vec<f64>,
    /// True joint velocities (rad/s).
    pub velocity: Vec<f64>,
    /// Currents that flowed during the last step, after saturation (A).
    pub current: Vec<f64>,
    /// Motor torques at the link during the last step, Gr·Kt·I (N m). At a flexible joint
    /// this drives the rotor; the link meets the gear's spring torque.
    pub torque: Vec<f64>,
    /// Rotor angles, link side (rad): equal to `position` at a rigid joint.
    pub rotor_position: Vec<f64>,
}

/// The simulated arm in its physics world.
pub struct Twin {
    world: PhysicsWorld,
    arm: ArmHandles,
    params: TwinParams,
    encoders: Vec<Encoder>,
    /// The noise of each encoder's reading (counts; `None`: exact).
    encoder_noise: Vec<Option<NoiseSource>>,
    actuators: Vec<Actuator>,
    /// Dry friction per joint; the joints in `stribeck` get their bound set every step.
    friction: Vec<DryFriction>,
    stribeck: Vec<usize>,
    /// The rotor of each flexible joint (`None`: a rigid gear).
    flex: Vec<Option<FlexibleJoint>>,
    /// Spring torques of the coming step at the flexible joints (N m).
    spring_torque: Vec<f64>,
    state: JointState,
    measured: Vec<f64>,
    /// Joint limits (rad) and whether rapier's limit constraint is on (see `update_limits`).
    limits: Vec<[f64; 2]>,
    limit_on: Vec<bool>,
    /// Wrenches on rapier bodies for the coming step; slots `0..dof` are the links `1..=dof`.
    wrenches: BodyWrenches,
    time: f64,
    steps: u64,
    stopped: bool,
}

impl Twin {
    /// Builds the arm of `desc` with true parameters `params` at posture `q0` (rad).
    pub fn new(desc: &RobotDescription, params: TwinParams, q0: &[f64]) -> Result<Self, TwinError> {
        let n = desc.dof();
        let invalid = |field: &str, reason: String| TwinError::Invalid {
            field: field.to_string(),
            reason,
        };
        if params.joints.len() != n {
            return Err(invalid(
                "twin.joints",
                format!("{} joints for a {n}-joint arm", params.joints.len()),
            ));
        }
        if q0.len() != n {
            return Err(invalid(
                "posture",
                format!("{} angles for a {n}-joint arm", q0.len()),
            ));
        }
        for (j, &q) in desc.joints.iter().zip(q0) {
            if !(q >= j.lower && q <= j.upper) {
                return Err(invalid(
                    "posture",
                    format!("{} = {q} rad is outside [{}, {}]", j.name, j.lower, j.upper),
                ));
            }
        }
        if !(params.ts > 0.0 && params.ts <= 0.01) {
            return Err(invalid(
                "ts_s",
                format!("{} s must be in (0, 0.01]", params.ts),
            ));
        }
        if params.solver_iterations == 0 {
            return Err(invalid("twin.solver_iterations", "must be >= 1".into()));
        }
        if let Some(f) = params.actuator.amplifier_bandwidth_hz
            && !(f > 0.0 && f.is_finite())
        {
            return Err(invalid(
                "realism.amplifier_bandwidth_hz",
                format!("{f} Hz must be a positive number"),
            ));
        }
        for (j, p) in desc.joints.iter().zip(&params.joints) {
            let ok = p.motor.gear_ratio > 0.0
                && p.motor.torque_constant > 0.0
                && p.motor.current_limit > 0.0
                && p.armature >= 0.0
                && p.viscous_friction >= 0.0
                && p.coulomb_friction >= 0.0
                && p.encoder_counts > 0;
            if !ok {
                return Err(invalid(
                    &format!("twin.{}", j.name),
                    "motor and friction parameters must be positive".into(),
                ));
            }
            let peak = p.stribeck_velocity > 0.0;
            if !((!peak || p.breakaway_friction >= p.coulomb_friction)
                && p.breakaway_friction.is_finite()
                && p.stribeck_velocity >= 0.0
                && p.stribeck_velocity.is_finite())
            {
                return Err(invalid(
                    &format!("realism.friction ({})", j.name),
                    format!(
                        "breakaway {} N m must be >= Coulomb {} N m and the Stribeck velocity \
                         {} rad/s >= 0",
                        p.breakaway_friction, p.coulomb_friction, p.stribeck_velocity
                    ),
                ));
            }
            if let Some(f) = p.flex
                && !(f.stiffness > 0.0
                    && f.stiffness.is_finite()
                    && f.damping >= 0.0
                    && f.damping.is_finite()
                    && p.armature > 0.0)
            {
                return Err(invalid(
                    &format!("realism.flexibility ({})", j.name),
                    format!(
                        "stiffness {} N m/rad must be > 0, damping {} N m s/rad >= 0, and the \
                         joint needs a rotor inertia (armature {} kg m²)",
                        f.stiffness, f.damping, p.armature
                    ),
                ));
            }
            for (key, unit, noise) in [
                ("encoder_noise", "level_counts", p.encoder_noise),
                ("current_noise", "level_a", p.current_noise),
            ] {
                let Some(noise) = noise else { continue };
                noise
                    .check_level()
                    .map_err(|r| invalid(&format!("realism.{key}.{unit} ({})", j.name), r))?;
                noise
                    .check_cutoff(params.ts)
                    .map_err(|r| invalid(&format!("realism.{key}.cutoff_hz"), r))?;
            }
        }
        let mut world = PhysicsWorld::new();
        // Rapier's pipeline counters are on by default: per-stage timers and a scan of every
        // solver-colour bucket each step, about 5 % of a step here. patwin never reads them.
        world.physics_pipeline.counters.disable();
        world.gravity = Vector::new(0.0, 0.0, params.gravity_z);
        let ip = &mut world.integration_parameters;
        ip.dt = params.ts;
        ip.num_solver_iterations = params.solver_iterations;
        ip.contact_recycling = false;
        // No continuous collision detection: at 10 kHz nothing here moves a body's own size in a
        // step (the tool at 1 m/s moves 0.1 mm, against a 10 mm probe), and rapier would otherwise
        // test every body for fast motion twice per step.
        ip.max_ccd_substeps = 0;
        let arm = build::build_arm(&mut world, desc, &params, q0);
        // The links' slots first, in link order: slot `i` is link `i + 1`. Room for the few
        // bodies of the environment (palm pad, wall plate), whose slots come on their first
        // wrench: the step never allocates.
        let mut wrenches = BodyWrenches::with_capacity(arm.bodies.len() + 8);
        for (i, &h) in arm.bodies[1..].iter().enumerate() {
            let slot = wrenches.register(h);
            debug_assert_eq!(slot, i);
        }
        let encoders = params
            .joints
            .iter()
            .zip(q0)
            .map(|(p, &q)| {
                Encoder::new(p.encoder_counts, p.motor.gear_ratio)
                    .with_quantization(p.quantization, q)
            })
            .collect();
        // One stream per sensor per joint (see `noise`), none drawn without noise.
        let source = |noise: Option<NoiseParams>, sensor, j| {
            noise
                .filter(|n| n.level > 0.0)
                .map(|n| NoiseSource::new(n, params.noise_seed, sensor, j, params.ts))
        };
        let encoder_noise = (params.joints.iter().enumerate())
            .map(|(j, p)| source(p.encoder_noise, Sensor::Encoder, j))
            .collect();
        let actuators = (params.joints.iter().enumerate())
            .map(|(j, p)| {
                let a = Actuator::new(p.motor, &params.actuator, params.ts);
                match source(p.current_noise, Sensor::Current, j) {
                    Some(n) => a.with_sensor_noise(n),
                    None => a,
                }
            })
            .collect();
        let friction: Vec<DryFriction> = params
            .joints
            .iter()
            .map(TwinJointParams::dry_friction)
            .collect();
        let stribeck = (0..n).filter(|&i| friction[i].has_static_peak()).collect();
        let flex = params
            .joints
            .iter()
            .zip(q0)
            .map(|(p, &q)| p.flex.map(|f| FlexibleJoint::new(f, p.armature, q)))
            .collect();
        let mut twin = Self {
            world,
            arm,
            params,
            encoders,
            encoder_noise,
            actuators,
            friction,
            stribeck,
            flex,
            spring_torque: vec![0.0; n],
            state: JointState {
                position: q0.to_vec(),
                velocity: vec![0.0; n],
                current: vec![0.0; n],
                torque: vec![0.0; n],
                rotor_position: q0.to_vec(),
            },
            measured: vec![0.0; n],
            limits: desc.joints.iter().map(|j| [j.lower, j.upper]).collect(),
            limit_on: vec![true; n],
            wrenches,
            time: 0.0,
            steps: 0,
            stopped: false,
        };
        twin.read_state();
        twin.update_limits();
        Ok(twin)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.arm.joints.len()
    }

    /// The true parameters.
    pub fn params(&self) -> &TwinParams {
        &self.params
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets the current commands (A) of this tick. Call it once per step: each command enters
    /// its joint's actuator chain (delay, amplifier lag, saturation at the limit), and what
    /// flows during the coming step is the chain's output (zero after a protective stop).
    pub fn set_currents(&mut self, commands: &[f64]) {
        for (i, &c) in commands.iter().enumerate().take(self.dof()) {
            let actuator = &mut self.actuators[i];
            let i_applied = if self.stopped { 0.0 } else { actuator.step(c) };
            self.state.current[i] = i_applied;
            self.state.torque[i] = actuator.motor().torque(i_applied);
        }
    }

    /// Advances the physics by one period with the currents last set and the wrenches added
    /// since the last step (which it then clears).
    pub fn step(&mut self) {
        // The rotors first: each flexible joint's link meets the spring torque its rotor felt.
        let (q, qd) = (&self.state.position, &self.state.velocity);
        for (i, f) in self.flex.iter_mut().enumerate() {
            if let Some(f) = f {
                self.spring_torque[i] = f.step(self.state.torque[i], q[i], qd[i], self.params.ts);
            }
        }
        self.add_motor_torques();
        self.set_friction_limits();
        self.wrenches.apply(&mut self.world.bodies);
        self.world.step();
        self.time = (self.steps + 1) as f64 * self.params.ts;
        self.steps += 1;
        self.read_state();
        self.update_limits();
    }

    /// Sets the dry-friction bound of each joint with a static peak from its velocity at the
    /// step's start (see [`friction`]).
    fn set_friction_limits(&mut self) {
        if self.stribeck.is_empty() || self.stopped {
            return;
        }
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.arm.multibody)
            .expect("the arm's multibody exists");
        for &i in &self.stribeck {
            mb.frictions_mut()[self.arm.dofs[i]] = self.friction[i].limit(self.state.velocity[i]);
        }
    }

    /// Turns each joint's limit constraint on only near its limits.
    ///
    /// Rapier builds a limit constraint for every limited joint at every step (an LU solve and a
    /// solver row each, about 1 µs per step for the six joints), but it can only push when the
    /// joint is already past a limit at the start of the step (its impulse bounds are [0, 0]
    /// otherwise). Keeping it on within [`LIMIT_MARGIN`] of either limit is therefore exactly
    /// rapier's behaviour: a joint cannot cross the margin in one step (0.01 rad in 0.1 ms is
    /// 100 rad/s, far past every velocity limit and the divergence check).
    fn update_limits(&mut self) {
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.arm.multibody)
            .expect("the arm's multibody exists");
        for (i, &q) in self.state.position.iter().enumerate() {
            let [lo, hi] = self.limits[i];
            let near = q < lo + LIMIT_MARGIN || q > hi - LIMIT_MARGIN;
            if near != self.limit_on[i] {
                let joint = &mut mb.link_mut(i + 1).expect("one link per joint").joint;
                joint.data.limit_axes.set(JointAxesMask::ANG_X, near);
                self.limit_on[i] = near;
            }
        }
    }

    /// Adds the joint torques to the links' wrenches: `+τ·axis` on the child, `-τ·axis` on the
    /// parent (none on the fixed base). τ is the motor's torque at a rigid joint and the gear's
    /// spring torque at a flexible one (what its rotor felt this step).
    fn add_motor_torques(&mut self) {
        let bodies = &self.world.bodies;
        let mb = self
            .world
            .multibody_joints
            .get_multibody(self.arm.multibody)
            .expect("the arm's multibody exists");
        for (i, &motor_tau) in self.state.torque.iter().enumerate() {
            let tau = if self.flex[i].is_some() {
                self.spring_torque[i]
            } else {
                motor_tau
            };
            if tau == 0.0 {
                continue;
            }
            let (parent, frame1) = wrench::joint_frame(bodies, &self.arm, mb, i);
            let axis = parent.rotation * (frame1.rotation * Vector::X);
            // Slot i is link i + 1 (the child), slot i - 1 the parent link.
            self.wrenches.add_torque_at(i, axis * tau);
            if i > 0 {
                self.wrenches.add_torque_at(i - 1, -axis * tau);
            }
        }
    }

    /// Adds the force `force` (N, world) at the world point `point` (m) on `body` for the
    /// coming step: the force at the body's centre of mass and its moment about it.
    pub fn add_force_at_point(
        &mut self,
        body: RigidBodyHandle,
        force: Vector3<f64>,
        point: Point3<f64>,
    ) {
        self.wrenches
            .add_force_at_point(&self.world.bodies, body, &force, &point);
    }

    /// Adds the force `force` (N, world) at `body`'s centre of mass for the coming step.
    pub fn add_force(&mut self, body: RigidBodyHandle, force: Vector3<f64>) {
        self.wrenches.add_force(body, &force);
    }

    /// Adds the torque `torque` (N m, world) on `body` for the coming step.
    pub fn add_torque(&mut self, body: RigidBodyHandle, torque: Vector3<f64>) {
        self.wrenches.add_torque(body, &torque);
    }

    /// The physics world (to read the bodies) and the wrenches of the coming step (to add to),
    /// together.
    pub fn world_and_wrenches(&mut self) -> (&PhysicsWorld, &mut BodyWrenches) {
        (&self.world, &mut self.wrenches)
    }

    /// The wrenches queued for the coming step.
    pub fn wrenches(&self) -> &BodyWrenches {
        &self.wrenches
    }

    fn read_state(&mut self) {
        let mb = self
            .world
            .multibody_joints
            .get_multibody(self.arm.multibody)
            .expect("the arm's multibody exists");
        let v = mb.generalized_velocity();
        for i in 0..self.arm.joints.len() {
            let link = mb.link(i + 1).expect("one link per joint");
            // Revolute joints turn about their frame's x axis: angular coordinate 0 (index 3).
            self.state.position[i] = link.joint().coords()[3];
            self.state.velocity[i] = v[self.arm.dofs[i]];
            // The encoder sits on the motor shaft: it reads the rotor.
            self.state.rotor_position[i] = match &self.flex[i] {
                Some(f) => f.angle,
                None => self.state.position[i],
            };
            // Noise moves the angle the encoder digitizes (its interpolation), in counts.
            let angle = match &mut self.encoder_noise[i] {
                Some(n) => self.state.rotor_position[i] + n.sample() * self.encoders[i].resolution,
                None => self.state.rotor_position[i],
            };
            self.measured[i] = self.encoders[i].measure(angle);
        }
    }

    /// The encoder readings: rotor angles (link side) quantized to whole counts (rad); at a
    /// rigid joint, the link angle.
    pub fn measured_positions(&self) -> &[f64] {
        &self.measured
    }

    /// The true joint state (for recording and tests, never for a controller).
    pub fn state(&self) -> &JointState {
        &self.state
    }

    /// The encoders (their resolution per joint).
    pub fn encoders(&self) -> &[Encoder] {
        &self.encoders
    }

    /// The rotors of the flexible joints (`None` at a rigid joint).
    pub fn flexible_joints(&self) -> &[Option<FlexibleJoint>] {
        &self.flex
    }

    /// World pose of link `i` (0 = base).
    pub fn link_pose(&self, i: usize) -> Isometry3<f64> {
        convert::to_na_pose(self.world.bodies[self.arm.bodies[i]].position())
    }

    /// World pose of a frame fixed to a link (e.g. the description's `tool0`).
    pub fn frame_pose(
        &self,
        frame: &crate::robot::description::FrameDescription,
    ) -> Isometry3<f64> {
        self.link_pose(frame.link) * frame.origin
    }

    /// Rapier handles of the arm (for the environment to find the tool link).
    pub fn handles(&self) -> &ArmHandles {
        &self.arm
    }

    /// The physics world, for the environment to add its bodies.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The physics world, mutably, for the crate's environment to set up its bodies and the
    /// contact parameters. Not public: a caller could remove the arm's multibody, which every
    /// step relies on; a user's body goes in with [`Twin::insert_body`]. Not for forces: the
    /// twin owns the forces on the bodies (add wrenches with [`Twin::add_force_at_point`],
    /// [`Twin::add_force`], [`Twin::add_torque`] or [`Twin::world_and_wrenches`]).
    pub(crate) fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    /// Adds a body of the surroundings (an obstacle, a fixture, a probe) with its colliders
    /// attached, and returns its handle and its colliders' handles, in order. The arm meets it
    /// through the colliders' collision groups (the default: everything; see
    /// [`crate::contact::groups`]). Forces on it go through [`Twin::add_force`].
    pub fn insert_body(
        &mut self,
        body: impl Into<RigidBody>,
        colliders: impl IntoIterator<Item = Collider>,
    ) -> (RigidBodyHandle, Vec<ColliderHandle>) {
        let handle = self.world.insert_body(body);
        let colliders = colliders
            .into_iter()
            .map(|c| self.world.insert_collider(c, Some(handle)))
            .collect();
        (handle, colliders)
    }

    /// Protective stop: currents to zero from now on and the holding brakes on. A brake is
    /// modelled as dry joint friction equal to the motor's peak link torque Gr·Kt·I_max (and
    /// the rotor of a flexible joint held where it is).
    pub fn protective_stop(&mut self) {
        self.stopped = true;
        self.actuators.iter_mut().for_each(Actuator::cut);
        self.flex.iter_mut().flatten().for_each(|f| f.braked = true);
        self.set_currents(&vec![0.0; self.dof()]);
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.arm.multibody)
            .expect("the arm's multibody exists");
        for (i, &dof) in self.arm.dofs.iter().enumerate() {
            let m = &self.params.joints[i].motor;
            mb.frictions_mut()[dof] = m.torque(m.current_limit);
        }
    }

    /// True after a protective stop.
    pub fn is_stopped(&self) -> bool {
        self.stopped
    }

    /// True when every joint angle and velocity is finite.
    pub fn is_finite(&self) -> bool {
        self.state
            .position
            .iter()
            .chain(&self.state.velocity)
            .all(|x| x.is_finite())
    }
}
