//! The environment of the arm: a compliant wall, an operator's hand, the contact forces between
//! them and the arm (from the physics engine), and the safety monitor.

pub mod force;
pub mod groups;
pub mod operator;
pub mod safety;
pub mod truth;
pub mod wall;

use nalgebra::{Isometry3, Point3, Unit};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

pub use operator::{Grasp, Operator, OperatorMode, OperatorParams, PathComponent, Touch};
pub use safety::{ForceLimit, Monitor, Trip};
pub use wall::{Wall, WallParams};

use crate::robot::description::RobotDescription;
use crate::twin::{Twin, convert};

/// A problem building the environment (the wall or the operator) from its parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    /// The scenario field `field` (e.g. `wall.stiffness_n_per_m`) is invalid.
    #[error("{field}: {reason}")]
    Invalid { field: String, reason: String },
}

impl ContactError {
    /// An invalid `field` for `reason`.
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The scenario field at fault.
    pub fn field(&self) -> &str {
        match self {
            Self::Invalid { field, .. } => field,
        }
    }

    /// What is wrong with it.
    pub fn reason(&self) -> &str {
        match self {
            Self::Invalid { reason, .. } => reason,
        }
    }
}

/// Radius of the probe ball at `tool0` that touches the wall (m).
pub const PROBE_RADIUS: f64 = 0.01;

/// Contact-force limits per body; `None` switches a body's monitor off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyParams {
    /// Limit on the operator's contact force; ISO/TS 15066 hand by default.
    #[serde(default = "iso_hand")]
    pub operator: Option<ForceLimit>,
    /// Limit on the wall's contact force; off by default (the wall is a workpiece, not a person).
    #[serde(default)]
    pub wall: Option<ForceLimit>,
}

fn iso_hand() -> Option<ForceLimit> {
    Some(ForceLimit::ISO_HAND)
}

impl Default for SafetyParams {
    fn default() -> Self {
        Self {
            operator: iso_hand(),
            wall: None,
        }
    }
}

/// What the environment measured in one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForces {
    /// Normal contact force between probe and wall (N).
    pub wall_n: f64,
    /// Operator force on the arm (N).
    pub operator_n: f64,
}

/// The wall, the operator and the safety monitor around one twin.
pub struct Environment {
    probe: ColliderHandle,
    wall: Option<Wall>,
    operator: Option<Operator>,
    monitors: Vec<(Monitor, bool)>,
    trip: Option<Trip>,
    forces: ContactForces,
}

impl Environment {
    /// Adds the probe, the wall (hinged on joint `wall_joint`'s axis) and the operator to the
    /// twin's world at its current posture.
    pub fn build(
        twin: &mut Twin,
        desc: &RobotDescription,
        wall: Option<WallParams>,
        operator: Option<OperatorParams>,
        safety: SafetyParams,
    ) -> Result<Self, ContactError> {
        let tool = desc.tool();
        let tool_body = twin.handles().bodies[tool.link];
        // Tool pose in world at the initial posture.
        let tool_pose: Isometry3<f64> = twin.frame_pose(tool);
        let tool_point = Point3::from(tool_pose.translation.vector);
        let arm_colliders: Vec<ColliderHandle> =
            twin.handles().colliders.iter().flatten().copied().collect();
        let world = twin.world_mut();
        world.integration_parameters.contact_softness = SpringCoefficients {
            natural_frequency: 2000.0,
            damping_ratio: 1.0,
        };
        // The arm's links take no part in contact (see `groups::arm`): disabled colliders also
        // leave the broad phase, which saves about 1 µs per step.
        for &c in &arm_colliders {
            let collider = &mut world.colliders[c];
            collider.set_collision_groups(groups::arm());
            collider.set_enabled(false);
        }
        // Massless, so it leaves the link's inertia exactly as the twin set it (the vendored
        // rapier skips massless colliders when it sums a body's mass properties; see
        // `the_probe_leaves_the_tool_links_inertia_alone`).
        let probe = world.insert_collider(
            ColliderBuilder::ball(PROBE_RADIUS)
                .position(convert::pose(&tool.origin))
                .density(0.0)
                .friction(0.0)
                .restitution(0.0)
                .collision_groups(groups::probe()),
            Some(tool_body),
        );
        let wall = match wall {
            None => None,
            Some(params) => {
                let j = desc
                    .joints
                    .iter()
                    .position(|jd| jd.name == params.joint)
                    .ok_or_else(|| {
                        ContactError::invalid(
                            "wall.joint",
                            format!("'{}' is not a joint of the arm", params.joint),
                        )
                    })?;
                let joint = &desc.joints[j];
                let frame = twin.link_pose(j) * joint.origin;
                let axis = Unit::new_normalize(frame.rotation * joint.axis.into_inner());
                let point = Point3::from(frame.translation.vector);
                Some(Wall::build(
                    twin.world_mut(),
                    params,
                    point,
                    axis,
                    tool_point,
                    PROBE_RADIUS,
                )?)
            }
        };
        let touchable = vec![probe];
        let operator = match operator {
            None => None,
            Some(p) => Some(Operator::build(
                twin.world_mut(),
                p,
                tool_point,
                tool_body,
                touchable,
            )?),
        };
        let mut monitors = Vec::new();
        if let (Some(limit), true) = (safety.wall, wall.is_some()) {
            monitors.push((Monitor::new("wall", limit), true));
        }
        if let (Some(limit), true) = (safety.operator, operator.is_some()) {
            monitors.push((Monitor::new("operator", limit), false));
        }
        Ok(Self {
            probe,
            wall,
            operator,
            monitors,
            trip: None,
            forces: ContactForces::default(),
        })
    }

    /// Adds the wall's hinge spring and the operator's hand spring to the twin's wrenches for
    /// the coming step (call before the twin steps); `tool_shift` is the commanded tool path's
    /// displacement from its start (m).
    pub fn before_step(&mut self, twin: &mut Twin, tool_shift: nalgebra::Vector3<f64>) {
        let t = twin.time();
        let dt = twin.params().ts;
        let (world, wrenches) = twin.world_and_wrenches();
        if let Some(w) = &self.wall {
            w.before_step(world, wrenches);
        }
        if let Some(op) = &mut self.operator {
            op.before_step(world, wrenches, t, dt, tool_shift);
        }
    }

    /// Reads the contact forces of the step just taken and checks the limits. Returns a trip
    /// the first time a limit is exceeded (then the twin is stopped and the grasp released).
    pub fn after_step(&mut self, twin: &mut Twin) -> Option<Trip> {
        let world = twin.world();
        let dt = world.integration_parameters.dt;
        self.forces.wall_n = self
            .wall
            .as_ref()
            .map(|w| force::normal_force(&world.narrow_phase, self.probe, w.collider, dt))
            .unwrap_or(0.0);
        self.forces.operator_n = self
            .operator
            .as_mut()
            .map(|o| o.after_step(world))
            .unwrap_or(0.0);
        if self.trip.is_some() {
            return None;
        }
        let t = twin.time();
        for (monitor, is_wall) in &mut self.monitors {
            let f = if *is_wall {
                self.forces.wall_n
            } else {
                self.forces.operator_n
            };
            if let Some(trip) = monitor.check(t, f) {
                self.trip = Some(trip.clone());
                twin.protective_stop();
                if let Some(op) = &mut self.operator {
                    op.release();
                }
                return Some(trip);
            }
        }
        None
    }

    /// Contact forces of the last step.
    pub fn forces(&self) -> ContactForces {
        self.forces
    }

    /// The protective stop, once tripped.
    pub fn trip(&self) -> Option<&Trip> {
        self.trip.as_ref()
    }

    pub fn wall(&self) -> Option<&Wall> {
        self.wall.as_ref()
    }

    pub fn operator(&self) -> Option<&Operator> {
        self.operator.as_ref()
    }
}
