//! The operator: a hand driven along a scripted path through its own compliance.
//!
//! The hand's path is scripted (a person decides where the hand goes); the force follows from
//! the hand's stiffness (ISO/TS 15066 hand: 75 N/mm) in series with whatever the arm does. A
//! stiff controller therefore meets a larger contact force than a yielding one (for a path
//! fixed in the world or walking with the commanded tool path; a hand riding on a link presses
//! with its spring wherever the link goes).
//!
//! The hand meets the arm at a point of a link (`link`, `offset_m` in that link's frame; the
//! probe at `tool0` by default).
//!
//! - **Touch**: a palm pad (dynamic, weightless, small mass, flat face towards the push), or a
//!   fingertip ball, is pulled along the path by the hand spring and touches the arm's colliders
//!   (the probe and the link shapes, see [`groups::hand`]) through rapier contacts: it can only
//!   push. The operator force is the contact force from the engine.
//! - **Grasp**: the hand holds a point of the arm; the hand spring acts between the path and
//!   that point and can push and pull. The operator force is the spring force (there is no
//!   contact to read); the path is aperiodic (a sum of sines at frequencies that are not
//!   harmonics of the PASF period).

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::contact::{BodyRegion, ContactError, ContactLaw, groups};
use crate::twin::{BodyWrenches, convert};

/// Half thickness of the palm pad along the push direction (m): the hand's centre stops this
/// far from the surface it touches.
pub const PALM_RADIUS: f64 = 0.02;
/// Half width of the palm pad across the push direction (m).
pub const PAD_HALF_WIDTH: f64 = 0.05;
/// Hunt–Crossley dissipation of the skin's contact (s/m): a restitution of about 1 − 0.2 v,
/// 0.96 at 0.2 m/s, so that the contact stays close to ISO/TS 15066's lossless spring at the
/// speeds power and force limiting allows while its ringing dies out.
pub const SKIN_DISSIPATION_S_PER_M: f64 = 0.2;

fn default_friction() -> f64 {
    0.5
}

fn default_stiffness() -> f64 {
    75_000.0
}
fn default_damping() -> f64 {
    150.0
}
fn default_link() -> String {
    crate::robot::description::TOOL_FRAME.to_string()
}

/// Scenario parameters of the operator: exactly one of `touch` and `grasp`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatorParams {
    /// The holding spring (N/m): how stiffly the person's arm pulls the body region along the
    /// scripted path (a grasp: how stiffly the hand holds the grasped point). Default 75 N/mm.
    #[serde(default = "default_stiffness")]
    pub stiffness_n_per_m: f64,
    /// The holding spring's damping (N s/m).
    #[serde(default = "default_damping")]
    pub damping_n_s_per_m: f64,
    /// The body region that touches (ISO/TS 15066 Annex A; a touch only): its effective mass is
    /// the moving body, its spring constant the stiffness of its contact with the arm, its
    /// limits the safety monitor's unless `safety.operator` says otherwise. Default the hand
    /// and fingers (75 N/mm, 0.6 kg, 140 N quasi-static, 280 N transient).
    #[serde(default)]
    pub body_region: BodyRegion,
    /// Coulomb friction between the body region and the arm (-); 0.5, within the 0.3-0.6 that
    /// skin on smooth metal and paint is commonly given.
    #[serde(default = "default_friction")]
    pub friction: f64,
    /// The link the hand meets (a URDF link name: a link of the arm or a frame on one, such as
    /// `flange`); by default `tool0`, where the hand meets the probe.
    #[serde(default = "default_link")]
    pub link: String,
    /// Where on `link` the hand meets the arm: a point in that link's frame (m). A touch's palm
    /// reaches it at `touch_time_s` (put it on the link's collision shape); a grasp holds it.
    #[serde(default)]
    pub offset_m: [f64; 3],
    /// A touch: push and let go.
    #[serde(default)]
    pub touch: Option<Touch>,
    /// A grasp: hold and move the arm.
    #[serde(default)]
    pub grasp: Option<Grasp>,
}

/// How the operator meets the arm.
#[derive(Debug, Clone, PartialEq)]
pub enum OperatorMode {
    /// The hand pushes against the arm.
    Touch(Touch),
    /// The hand holds the arm and moves it along a path.
    Grasp(Grasp),
}

impl OperatorParams {
    /// The mode, or an error unless exactly one of `touch` and `grasp` is given.
    pub fn mode(&self) -> Result<OperatorMode, ContactError> {
        match (&self.touch, &self.grasp) {
            (Some(t), None) => Ok(OperatorMode::Touch(t.clone())),
            (None, Some(g)) => Ok(OperatorMode::Grasp(g.clone())),
            _ => Err(ContactError::invalid(
                "operator",
                "give exactly one of `touch` and `grasp`",
            )),
        }
    }
}

/// Approach along `direction`, meet the arm at `touch_time_s`, push `depth_m` beyond first
/// contact, hold, retreat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Touch {
    /// Direction of the push (world, normalized on use).
    pub direction: [f64; 3],
    /// Time the hand reaches the arm's surface (s).
    pub touch_time_s: f64,
    /// How far the hand's path goes beyond first contact (m).
    pub depth_m: f64,
    /// Hand speed along the path (m/s).
    pub speed_m_per_s: f64,
    /// Time held at full depth (s).
    pub hold_s: f64,
    /// Distance of the resting hand from the surface (m).
    #[serde(default = "default_standoff")]
    pub standoff_m: f64,
    /// The operator walks along with the arm, so that only the scripted push moves the hand
    /// relative to what it touches: at the tool, the hand's path moves with the commanded tool
    /// path (its displacement from the start); on a link, the hand rides on the link (its path
    /// moves and turns as the link has from its pose at the start; a palm pad keeps its
    /// orientation). Off: the hand's path is fixed in the world.
    #[serde(default)]
    pub follow_tool_path: bool,
    /// Touch with a fingertip, a ball of this radius (m), instead of the palm pad: for a spot
    /// that a 10 cm palm cannot reach without meeting its neighbours first (a forearm between
    /// its joint housings). The contact normal is then the arm's surface normal.
    #[serde(default)]
    pub finger_radius_m: Option<f64>,
    /// An impact (ISO/TS 15066's transient contact of a free body region): the region rests
    /// free (no holding spring) at `standoff_m` from the surface, is launched at
    /// `speed_m_per_s` along `direction` so that it reaches the surface at `touch_time_s`, and
    /// flies on free; `depth_m` and `hold_s` do not apply. Launched after the run's end, it
    /// rests where it is, for an arm moving into it.
    #[serde(default)]
    pub free_flight: bool,
    /// With `free_flight`: what moves at `speed_m_per_s` towards the other. `body_region` (the
    /// default): the region is launched, the arm is where its controller keeps it. `arm`: the
    /// region rests free at `standoff_m` and the arm is launched instead at `touch_time_s -
    /// standoff_m / speed_m_per_s`: its point at `offset_m` on `link` is given the velocity
    /// `-speed_m_per_s · direction` by the least-energy change of the joint velocities that
    /// does it (an impulse at that point, `Δq̇ = M⁻¹ Jᵀ Λ Δv`). Give it with `control.off` so
    /// that no controller brakes the arm, and a standoff of a millimetre or so: the arm then
    /// coasts against its joint friction, and the speed at contact is the impact report's.
    #[serde(default)]
    pub moving: Mover,
}

/// What moves in a free-flight touch ([`Touch::moving`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mover {
    /// The body region, launched at the touch's speed.
    #[default]
    BodyRegion,
    /// The arm, launched at the touch's speed into the resting region.
    Arm,
}

impl Touch {
    /// When a free flight's mover is launched (s): it then reaches the other at
    /// `touch_time_s`.
    pub fn launch_time_s(&self) -> f64 {
        self.touch_time_s - self.standoff_m / self.speed_m_per_s
    }
}

/// Hold the arm and move it along an aperiodic path from `start_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grasp {
    /// Time the hand starts moving (s).
    #[serde(default)]
    pub start_s: f64,
    /// Time over which the motion fades in (s).
    #[serde(default = "default_ramp")]
    pub ramp_s: f64,
    /// Sinusoidal components of the path.
    pub path: Vec<PathComponent>,
}

fn default_standoff() -> f64 {
    0.02
}
fn default_ramp() -> f64 {
    1.0
}

/// One sine of a grasp path: `amplitude · sin(omega·t + phase)` along `direction`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathComponent {
    /// Direction of the motion (world).
    pub direction: [f64; 3],
    /// Amplitude (m).
    pub amplitude_m: f64,
    /// Angular frequency ω (rad/s).
    pub omega_rad_per_s: f64,
    /// Phase (rad; default 0).
    #[serde(default)]
    pub phase_rad: f64,
    /// When this component starts (s), fading in over the grasp's `ramp_s`; default the
    /// grasp's `start_s`. Lets a non-repeating part start later than the periodic part.
    #[serde(default)]
    pub start_s: Option<f64>,
}

/// The operator in the physics world.
#[derive(Debug, Clone)]
pub struct Operator {
    /// The operator's scenario parameters.
    pub params: OperatorParams,
    mode: OperatorMode,
    /// Where the hand meets the arm at the start (world, m).
    pub contact_point: Point3<f64>,
    palm: Option<(RigidBodyHandle, ColliderHandle)>,
    /// Grasped body and the grasp point in its frame.
    grasp: Option<(RigidBodyHandle, Point3<f64>)>,
    hand: Point3<f64>,
    force_n: f64,
    /// The grasp's force (N, world) on its body at its world point (m), as applied during the
    /// last step: the truth the graders map through Jᵀ.
    grasp_wrench: Option<(RigidBodyHandle, Point3<f64>, Vector3<f64>)>,
    last_shift: Vector3<f64>,
    /// A touch on a link rides on it (when it follows the arm): the link's body and the
    /// inverse of its pose at the start; the target of the last step.
    ride: Option<(RigidBodyHandle, Isometry3<f64>)>,
    ride_last: Option<Point3<f64>>,
    /// Pose of the touch pad in the hand's frame.
    pad: Option<nalgebra::Isometry3<f64>>,
    /// Where a touch's hand stopped when the arm did (world, m): after a protective stop the
    /// person holds still there instead of riding on a link that gives way.
    frozen: Option<Point3<f64>>,
}

impl Operator {
    /// Builds the operator meeting the arm at the world point `contact_point` (m, at the
    /// initial posture) of the arm body `grasped` (the body a grasp holds, the body a touch on
    /// a link rides on); `on_link` says whether a touch is on a link rather than at the tool's
    /// probe (see [`groups::hand`]).
    pub fn build(
        world: &mut PhysicsWorld,
        params: OperatorParams,
        contact_point: Point3<f64>,
        grasped: RigidBodyHandle,
        on_link: bool,
    ) -> Result<Self, ContactError> {
        if !(params.stiffness_n_per_m > 0.0) {
            return Err(ContactError::invalid(
                "operator.stiffness_n_per_m",
                "must be > 0",
            ));
        }
        if !(params.damping_n_s_per_m >= 0.0) {
            return Err(ContactError::invalid(
                "operator.damping_n_s_per_m",
                "must be >= 0",
            ));
        }
        let mode = params.mode()?;
        let mut op = Self {
            params: params.clone(),
            mode: mode.clone(),
            contact_point,
            palm: None,
            grasp: None,
            hand: contact_point,
            force_n: 0.0,
            grasp_wrench: None,
            last_shift: Vector3::zeros(),
            ride: None,
            ride_last: None,
            pad: None,
            frozen: None,
        };
        match &mode {
            OperatorMode::Touch(Touch {
                direction,
                touch_time_s,
                depth_m,
                speed_m_per_s,
                hold_s,
                standoff_m,
                finger_radius_m,
                ..
            }) => {
                let d = Vector3::from(*direction);
                if let Some(r) = finger_radius_m
                    && !(*r > 0.0 && *r <= PAD_HALF_WIDTH)
                {
                    return Err(ContactError::invalid(
                        "operator.touch.finger_radius_m",
                        format!("{r} m must be in (0, {PAD_HALF_WIDTH}]"),
                    ));
                }
                if !(d.norm() > 1e-9) {
                    return Err(ContactError::invalid(
                        "operator.direction",
                        "must not be zero",
                    ));
                }
                if !(*speed_m_per_s > 0.0) {
                    return Err(ContactError::invalid(
                        "operator.speed_m_per_s",
                        "must be > 0",
                    ));
                }
                if !(*depth_m >= 0.0
                    && *hold_s >= 0.0
                    && *standoff_m >= 0.0
                    && *touch_time_s >= 0.0)
                {
                    return Err(ContactError::invalid(
                        "operator",
                        "depth_m, hold_s, standoff_m and touch_time_s must be >= 0",
                    ));
                }
                if let OperatorMode::Touch(t) = &mode
                    && t.moving == Mover::Arm
                    && !t.free_flight
                {
                    return Err(ContactError::invalid(
                        "operator.touch.moving",
                        "'arm' needs free_flight: true (the body region rests free where the \
                         arm meets it)",
                    ));
                }
                if !(params.friction >= 0.0 && params.friction.is_finite()) {
                    return Err(ContactError::invalid(
                        "operator.friction",
                        format!("{} must be >= 0", params.friction),
                    ));
                }
                let mass = params.body_region.figures().mass_kg;
                let start = op.hand_position(0.0);
                let body = world.insert_body(
                    RigidBodyBuilder::dynamic()
                        .translation(convert::vector(&start.coords))
                        .additional_mass_properties(MassProperties::new(
                            Vector::ZERO,
                            mass,
                            Vector::splat(0.4 * mass * PALM_RADIUS * PALM_RADIUS),
                        ))
                        .gravity_scale(0.0)
                        .lock_rotations()
                        .can_sleep(false),
                );
                // The palm is a flat pad facing the push direction (its x axis along it): the
                // contact normal stays the push direction wherever on the pad the tool is.
                let face =
                    nalgebra::UnitQuaternion::rotation_between(&Vector3::x(), &d.normalize())
                        .unwrap_or_else(|| {
                            nalgebra::UnitQuaternion::from_axis_angle(
                                &Vector3::z_axis(),
                                std::f64::consts::PI,
                            )
                        });
                let pad = nalgebra::Isometry3::from_parts(nalgebra::Translation3::identity(), face);
                let shape = match finger_radius_m {
                    Some(r) => ColliderBuilder::ball(*r),
                    None => ColliderBuilder::cuboid(PALM_RADIUS, PAD_HALF_WIDTH, PAD_HALF_WIDTH)
                        .position(convert::pose(&pad)),
                };
                // The engine finds the contacts; their force is the compliant law's
                // (`super::compliant`), so the engine's solver leaves the pair alone.
                let collider = world.insert_collider(
                    shape
                        .density(0.0)
                        .friction(0.0)
                        .restitution(0.0)
                        .collision_groups(groups::hand(on_link))
                        .solver_groups(InteractionGroups::none()),
                    Some(body),
                );
                // Its mass properties now, as the first step would (see `Wall::build`).
                world.bodies[body].recompute_mass_properties_from_colliders(&world.colliders);
                if on_link {
                    let pose = convert::to_na_pose(world.bodies[grasped].position());
                    op.ride = Some((grasped, pose.inverse()));
                }
                op.palm = Some((body, collider));
                op.pad = finger_radius_m.is_none().then_some(pad);
                op.hand = start;
            }
            OperatorMode::Grasp(Grasp {
                path,
                ramp_s,
                start_s,
            }) => {
                if path.is_empty() {
                    return Err(ContactError::invalid(
                        "operator.path",
                        "a grasp needs at least one component",
                    ));
                }
                if !(*ramp_s > 0.0 && *start_s >= 0.0) {
                    return Err(ContactError::invalid(
                        "operator",
                        "ramp_s must be > 0 and start_s >= 0",
                    ));
                }
                if let Some(k) = path
                    .iter()
                    .position(|c| c.start_s.is_some_and(|s| !(s >= 0.0)))
                {
                    return Err(ContactError::invalid(
                        format!("operator.grasp.path[{k}].start_s"),
                        "must be >= 0",
                    ));
                }
                let pose = convert::to_na_pose(world.bodies[grasped].position());
                op.grasp = Some((grasped, pose.inverse_transform_point(&contact_point)));
            }
        }
        Ok(op)
    }

    /// The scripted hand position at time `t` (s): for a touch the palm ball's centre on its
    /// path, for a grasp the point the hand holds.
    pub fn hand_position(&self, t: f64) -> Point3<f64> {
        match &self.mode {
            OperatorMode::Touch(Touch {
                direction,
                touch_time_s,
                depth_m,
                speed_m_per_s,
                hold_s,
                standoff_m,
                finger_radius_m,
                ..
            }) => {
                let d = Vector3::from(*direction).normalize();
                // The hand's centre stops this far from the surface it touches.
                let reach = finger_radius_m.unwrap_or(PALM_RADIUS);
                // Distance travelled from the resting point: standoff to the surface, then depth.
                let travel = standoff_m + depth_m;
                let t0 = touch_time_s - standoff_m / speed_m_per_s;
                let t1 = t0 + travel / speed_m_per_s;
                let t2 = t1 + hold_s;
                let s = if t < t0 {
                    0.0
                } else if t < t1 {
                    (t - t0) * speed_m_per_s
                } else if t < t2 {
                    travel
                } else {
                    (travel - (t - t2) * speed_m_per_s).max(0.0)
                };
                self.contact_point - d * (reach + standoff_m) + d * s
            }
            OperatorMode::Grasp(Grasp {
                start_s,
                ramp_s,
                path,
            }) => {
                let mut p = self.contact_point;
                for c in path {
                    let tau = t - c.start_s.unwrap_or(*start_s);
                    if tau <= 0.0 {
                        continue;
                    }
                    // Smooth fade-in so the hand starts at rest.
                    let fade = if tau < *ramp_s {
                        0.5 - 0.5 * (std::f64::consts::PI * tau / ramp_s).cos()
                    } else {
                        1.0
                    };
                    let d = Vector3::from(c.direction).normalize();
                    // Zero offset at the start: sin(ωτ + φ) - sin(φ).
                    p += d
                        * (c.amplitude_m
                            * fade
                            * ((c.omega_rad_per_s * tau + c.phase_rad).sin() - c.phase_rad.sin()));
                }
                p
            }
        }
    }

    /// Adds the hand spring (N) for the step that ends at `t + dt` to `wrenches` (call before
    /// the physics step): on the palm pad for a touch, at the grasped point of the arm link for a
    /// grasp. `tool_shift` is the commanded tool path's displacement from its start at `t + dt`
    /// (m), which a touch that follows the tool path adds to the hand's path.
    pub fn before_step(
        &mut self,
        world: &PhysicsWorld,
        wrenches: &mut BodyWrenches,
        t: f64,
        dt: f64,
        tool_shift: Vector3<f64>,
    ) {
        let k = self.params.stiffness_n_per_m;
        let c = self.params.damping_n_s_per_m;
        let follow = matches!(
            &self.mode,
            OperatorMode::Touch(Touch {
                follow_tool_path: true,
                ..
            })
        );
        let shift = if follow { tool_shift } else { Vector3::zeros() };
        let last_shift = if follow {
            self.last_shift
        } else {
            Vector3::zeros()
        };
        self.last_shift = shift;
        let (target, target_vel) = match (follow, self.ride) {
            _ if let Some(frozen) = self.frozen => (frozen, Vector3::zeros()),
            // Riding on the touched link: the scripted path moved as the link has moved from
            // where it was at the start.
            (true, Some((body, start_inv))) => {
                let moved = convert::to_na_pose(world.bodies[body].position()) * start_inv;
                let target = moved * self.hand_position(t + dt);
                let last = self.ride_last.unwrap_or_else(|| self.hand_position(t));
                self.ride_last = Some(target);
                (target, (target - last) / dt)
            }
            _ => {
                let target = self.hand_position(t + dt) + shift;
                let target_vel = (target - (self.hand_position(t) + last_shift)) / dt;
                (target, target_vel)
            }
        };
        if let (Some((body, _)), OperatorMode::Touch(touch)) = (self.palm, &self.mode)
            && touch.free_flight
        {
            // No holding spring: the launch's impulse m v over the one step that crosses the
            // launch time, then nothing but the contact.
            let rb = &world.bodies[body];
            self.hand = Point3::from(convert::to_na_vector(rb.translation()));
            let launch = touch.launch_time_s();
            if touch.moving == Mover::BodyRegion
                && self.frozen.is_none()
                && t < launch
                && t + dt >= launch
            {
                let d = Vector3::from(touch.direction).normalize();
                wrenches.add_force(body, &(d * (self.mass_kg() * touch.speed_m_per_s / dt)));
            }
            return;
        }
        self.hand = target;
        if let Some((body, _)) = self.palm {
            let rb = &world.bodies[body];
            let p = convert::to_na_vector(rb.translation());
            let v = convert::to_na_vector(rb.linvel());
            let f = (target.coords - p) * k + (target_vel - v) * c;
            wrenches.add_force(body, &f);
        }
        if let Some((body, local)) = self.grasp {
            let rb = &world.bodies[body];
            let pose = convert::to_na_pose(rb.position());
            let p = pose * local;
            let v = convert::to_na_vector(rb.velocity_at_point(convert::vector(&p.coords)));
            let f = (target - p) * k + (target_vel - v) * c;
            self.force_n = f.norm();
            self.grasp_wrench = Some((body, p, f));
            wrenches.add_force_at_point(&world.bodies, body, &f, &p);
        }
    }

    /// The operator's force on the arm during the last step, magnitude (N) and vector (N,
    /// world): for a touch `touch_force`, the net force of its contacts with the arm; for a
    /// grasp the hand spring's force.
    pub fn after_step(&mut self, touch_force: Vector3<f64>) -> (f64, Vector3<f64>) {
        let f = match (self.palm, self.grasp_wrench) {
            (Some(_), _) => touch_force,
            (None, Some((_, _, f))) => f,
            (None, None) => Vector3::zeros(),
        };
        self.force_n = f.norm();
        (self.force_n, f)
    }

    /// The touching body region's contact with the arm: its spring constant, the skin's
    /// dissipation and the friction.
    pub fn skin(&self) -> ContactLaw {
        ContactLaw {
            stiffness_n_per_m: self.params.body_region.figures().stiffness_n_per_m,
            dissipation_s_per_m: SKIN_DISSIPATION_S_PER_M,
            friction: self.params.friction,
        }
    }

    /// The mass of the touching body (kg): the body region's effective mass.
    pub fn mass_kg(&self) -> f64 {
        self.params.body_region.figures().mass_kg
    }

    /// The touch's body and collider (`None` for a grasp).
    pub fn palm(&self) -> Option<(RigidBodyHandle, ColliderHandle)> {
        self.palm
    }

    /// Lets go: no more force on the arm from the next step on (a protective stop ends a
    /// grasp; the twin clears the wrenches of each step itself).
    pub fn release(&mut self) {
        self.grasp = None;
        self.grasp_wrench = None;
        self.force_n = 0.0;
        // A touch stops where its hand is: it no longer follows its script or the link.
        if self.palm.is_some() {
            self.frozen = Some(self.hand);
        }
    }

    /// The grasp's force of the last step: (arm body, world point (m), force (N, world)).
    pub fn grasp_wrench(&self) -> Option<(RigidBodyHandle, Point3<f64>, Vector3<f64>)> {
        self.grasp_wrench
    }

    /// World pose of the hand (frame "operator").
    pub fn pose(&self, world: &PhysicsWorld) -> Isometry3<f64> {
        match self.palm {
            Some((body, _)) => convert::to_na_pose(world.bodies[body].position()),
            None => Isometry3::translation(self.hand.x, self.hand.y, self.hand.z),
        }
    }

    /// Pose of the touch pad in the hand's frame (a touch with the palm only).
    pub fn pad(&self) -> Option<nalgebra::Isometry3<f64>> {
        self.pad
    }

    /// Diameter of the ball that stands for the hand where there is no pad (m): the fingertip
    /// of a touch with a finger, a 40 mm marker of a grasp.
    pub fn marker_diameter(&self) -> f64 {
        match &self.mode {
            OperatorMode::Touch(Touch {
                finger_radius_m: Some(r),
                ..
            }) => 2.0 * r,
            _ => 0.04,
        }
    }

    /// The palm pad's collider (touch only).
    pub fn palm_collider(&self) -> Option<ColliderHandle> {
        self.palm.map(|(_, c)| c)
    }

    /// The touch, if the operator touches.
    pub fn touch(&self) -> Option<&Touch> {
        match &self.mode {
            OperatorMode::Touch(t) => Some(t),
            OperatorMode::Grasp(_) => None,
        }
    }

    /// True for a touch (palm pad), false for a grasp.
    pub fn is_touch(&self) -> bool {
        self.palm.is_some()
    }
}
