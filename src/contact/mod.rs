//! The environment of the arm: a compliant wall, an operator's hand, the contact forces between
//! them and the arm (from the physics engine), and the safety monitor.

pub mod compliant;
pub mod groups;
pub mod law;
pub mod operator;
pub mod pfl;
pub mod region;
pub mod safety;
pub mod sensor;
pub mod truth;
pub mod wall;

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

pub use compliant::ContactPoint;
pub use law::ContactLaw;
pub use operator::{Grasp, Mover, Operator, OperatorMode, OperatorParams, PathComponent, Touch};
pub use pfl::{ImpactReport, PflWorst, PowerForceLimiting};
pub use region::{BodyRegion, RegionFigures};
pub use safety::{ForceLimit, Monitor, OperatorLimit, Trip};
pub use sensor::ForceSensor;
pub use wall::{Wall, WallParams};

use crate::robot::description::RobotDescription;
use crate::twin::{Twin, convert};

/// A problem building the environment (the wall or the operator) from its parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    /// The scenario field `field` (e.g. `wall.stiffness_n_per_m`) is invalid.
    #[error("{field}: {reason}")]
    Invalid {
        /// The scenario field.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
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

/// How close two colliders come before the engine gives them a contact (m): rapier's default is
/// 20 mm (0.02 of its 1 m length unit), made for 60 Hz steps. At 10 kHz nothing here closes a gap
/// faster than 1 m/s, 0.1 mm per step, and every contact point on the arm is a constraint on its
/// multibody in the solver (about 1 µs each): with 20 mm, a fingertip pressing the forearm
/// made speculative contacts with the three links around it and cost 4 µs per step. Contacts
/// that touch are the same with either margin (the bundled experiments are bit-identical).
pub const PREDICTION_DISTANCE: f64 = 1e-3;

/// The length unit of the physics world once it has an environment (m; rapier's default is
/// 1 m). Rapier's broad phase fattens every collider's box by 0.04 length units and pairs two
/// colliders whose fattened boxes overlap: at 1 m up to 80 mm apart, and the narrow phase then
/// queries every such pair every step (a fingertip on the forearm had pairs with five links).
/// At 1/8 m the skin is 5 mm (the tool moves 0.1 mm per step); a power of two, so that
/// [`set_length_unit`] keeps every other tolerance to the bit.
pub const LENGTH_UNIT: f64 = 0.125;

/// Sets rapier's length unit to `unit` (m) and scales its normalized tolerances by the inverse
/// ratio, so that every length and speed the solver uses stays what it was (allowed
/// penetration, prediction distance, corrective and maximum velocities, contact recycling):
/// only the broad phase's skin changes. Exact when the ratio is a power of two.
pub fn set_length_unit(ip: &mut IntegrationParameters, unit: f64) {
    let k = ip.length_unit / unit;
    ip.normalized_allowed_linear_error *= k;
    ip.normalized_prediction_distance *= k;
    ip.normalized_contact_recycle_distance *= k;
    if ip.normalized_max_corrective_velocity != f64::MAX {
        ip.normalized_max_corrective_velocity *= k;
    }
    if ip.normalized_max_linear_velocity != f64::MAX {
        ip.normalized_max_linear_velocity *= k;
    }
    ip.length_unit = unit;
}

/// Contact-force limits per body.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyParams {
    /// Limit on the operator's contact force: by default the operator's body region's
    /// ISO/TS 15066 limits (the hand's 280 N transient and 140 N quasi-static), `null` for none.
    #[serde(default)]
    pub operator: OperatorLimit,
    /// Limit on the wall's contact force; off by default (the wall is a workpiece, not a person).
    #[serde(default)]
    pub wall: Option<ForceLimit>,
}

/// Where a body of the environment met the arm during one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactAt {
    /// The centre of the contact (world, m): the contact points on the arm weighted by their
    /// normal forces (for a grasp, the grasped point).
    pub point: Point3<f64>,
    /// The link that carried the largest part of the contact: an index into
    /// [`Environment::contact_names`] (the arm's links, then its frames; the probe is `tool0`).
    pub link: u16,
}

/// What the environment measured in one step: the forces applied to the arm during it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForces {
    /// The wall's force on the arm (N): the magnitude of the net force vector over its contacts
    /// with the probe and the link colliders, normal and friction.
    pub wall_n: f64,
    /// The operator's force on the arm (N): for a touch the magnitude of the net force vector
    /// of its contacts, for a grasp the hand spring's force.
    pub operator_n: f64,
    /// The wall's net force on the arm (N, world).
    pub wall_force: Vector3<f64>,
    /// The operator's net force on the arm (N, world).
    pub operator_force: Vector3<f64>,
    /// `wall_n` as the safety monitor's force sensor reads it (N; see [`ForceSensor`]).
    pub wall_sensed_n: f64,
    /// `operator_n` as the safety monitor's force sensor reads it (N).
    pub operator_sensed_n: f64,
    /// Where the wall met the arm (`None` without contact).
    pub wall_at: Option<ContactAt>,
    /// Where the operator met the arm (`None` without contact).
    pub operator_at: Option<ContactAt>,
}

/// The body of the environment in a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactBody {
    /// The wall plate.
    Wall,
    /// The operator's hand.
    Operator,
}

impl ContactBody {
    /// "wall" or "operator".
    pub fn name(self) -> &'static str {
        match self {
            Self::Wall => "wall",
            Self::Operator => "operator",
        }
    }
}

/// One contact between the environment and the arm, as applied during the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmContact {
    /// The body of the environment.
    pub body: ContactBody,
    /// The arm link it is on (0 = base).
    pub link: usize,
    /// Its place in [`Environment::contact_names`] (the probe is `tool0`).
    pub name: u16,
    /// The law's contact: point, normal, depth and the force on the arm.
    pub contact: ContactPoint,
}

/// The sum of one step's contact forces on one link: force (N) and moment about the world
/// origin (N m), world axes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkWrench {
    pub link: usize,
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

/// A collider of the arm that takes part in contact.
#[derive(Debug, Clone, Copy)]
struct ArmCollider {
    collider: ColliderHandle,
    /// The link it is fixed to (0 = base).
    link: usize,
    /// Its name in [`Environment::contact_names`].
    name: u16,
}

/// The wall, the operator and the safety monitor around one twin.
pub struct Environment {
    /// The arm's colliders that take part in contact, in link order; the probe after its
    /// link's own collider.
    arm: Vec<ArmCollider>,
    /// Names of the places a contact can be on: the URDF links of the arm (index = link), then
    /// its frames (`flange`, `tool0`, ...).
    contact_names: Vec<String>,
    /// The name of the place the operator's grasp holds (a grasp has no contact to read).
    grasp_name: Option<u16>,
    /// The contacts of the coming (then the last) step summed per link (one entry per link in
    /// `arm`, in its order), for the truth torques, and the twin's step count they belong to.
    link_wrenches: Vec<LinkWrench>,
    wrenches_at_step: Option<u64>,
    /// The compliant contacts applied during that step.
    contacts: Vec<ArmContact>,
    /// Scratch for the contact pass.
    scratch: Vec<ContactPoint>,
    wall: Option<Wall>,
    operator: Option<Operator>,
    /// The safety monitors, each with its body and its force sensor.
    monitors: Vec<(Monitor, ContactBody)>,
    wall_sensor: ForceSensor,
    operator_sensor: ForceSensor,
    /// The operator's limit in force (`None`: no monitor), as the summary reports it.
    operator_limit: Option<ForceLimit>,
    /// Power and force limiting for a touching body region.
    pfl: Option<PowerForceLimiting>,
    /// A free-flight touch whose arm moves ([`operator::Mover::Arm`]), until it is launched.
    launch: Option<ArmLaunch>,
    trip: Option<Trip>,
    forces: ContactForces,
}

/// The arm's launch into a resting body region.
#[derive(Debug, Clone, Copy)]
struct ArmLaunch {
    /// When (s).
    time_s: f64,
    /// The link and the point on it (m, in the link's frame) that meets the region.
    link: usize,
    local: Point3<f64>,
    /// The touch's direction (unit, world): the arm's point moves against it.
    direction: Vector3<f64>,
    speed_m_per_s: f64,
}

/// The place `name` (a URDF link of the arm or a frame on one) of `desc`: its link, the pose of
/// its frame in the link's frame and its index in the contact names (links, then frames).
fn resolve_link(
    desc: &RobotDescription,
    name: &str,
    field: &str,
) -> Result<(usize, Isometry3<f64>, u16), ContactError> {
    if let Some(i) = desc.links.iter().position(|l| l.name == name) {
        return Ok((i, Isometry3::identity(), i as u16));
    }
    if let Some(k) = desc.frames.iter().position(|f| f.name == name) {
        let f = &desc.frames[k];
        return Ok((f.link, f.origin, (desc.links.len() + k) as u16));
    }
    let names: Vec<&str> = desc
        .links
        .iter()
        .map(|l| l.name.as_str())
        .chain(desc.frames.iter().map(|f| f.name.as_str()))
        .collect();
    Err(ContactError::invalid(
        field,
        format!(
            "'{name}' is not a link of {} (links: {})",
            desc.name,
            names.join(", ")
        ),
    ))
}

/// Per environment body (wall or palm): the sums of one step's contacts with the arm.
#[derive(Default)]
struct Tally {
    /// Σ of the forces on the arm (N, world).
    force: Vector3<f64>,
    /// Σ normal force · point and Σ normal force over the contacts.
    weighted: Vector3<f64>,
    normal: f64,
    /// Σ normal force per contact name.
    per_name: smallvec::SmallVec<[(u16, f64); 4]>,
}

impl Tally {
    fn add(&mut self, name: u16, c: &ContactPoint) {
        self.force += c.force;
        self.weighted += c.point.coords * c.normal_n;
        self.normal += c.normal_n;
        match self.per_name.iter_mut().find(|(n, _)| *n == name) {
            Some((_, f)) => *f += c.normal_n,
            None => self.per_name.push((name, c.normal_n)),
        }
    }

    /// The centre of the contact and the name that carried most of it; `None` without a
    /// normal force.
    fn at(&self) -> Option<ContactAt> {
        let (link, _) = self
            .per_name
            .iter()
            .copied()
            .fold(
                (0, f64::NEG_INFINITY),
                |best, x| if x.1 > best.1 { x } else { best },
            );
        (self.normal > 0.0).then(|| ContactAt {
            point: Point3::from(self.weighted / self.normal),
            link,
        })
    }
}

/// Deeper than this, a body of the environment is inside the arm where it is built (m).
const START_OVERLAP: f64 = 1e-4;

/// Whether the environment's collider `body` is clear of the arm's colliders it can meet (by
/// their collision groups; `except` is left out) where everything is built, before the first
/// step: `Err((name, depth))` for the first one it is inside by more than [`START_OVERLAP`].
fn check_clear(
    world: &PhysicsWorld,
    body: ColliderHandle,
    arm: &[(ColliderHandle, u16)],
    except: Option<ColliderHandle>,
) -> Result<(), (u16, f64)> {
    // Colliders take their bodies' poses at the first step: compose them here.
    let pose = |c: &Collider| {
        let parent = c.parent().map(|b| *world.bodies[b].position());
        match (parent, c.position_wrt_parent()) {
            (Some(p), Some(rel)) => p * *rel,
            _ => *c.position(),
        }
    };
    let b = &world.colliders[body];
    let pb = pose(b);
    for &(c, name) in arm {
        let a = &world.colliders[c];
        if Some(c) == except || !a.is_enabled() || !a.collision_groups().test(b.collision_groups())
        {
            continue;
        }
        let contact = rapier3d_f64::parry::query::contact(&pose(a), a.shape(), &pb, b.shape(), 0.0);
        if let Ok(Some(k)) = contact
            && k.dist < -START_OVERLAP
        {
            return Err((name, -k.dist));
        }
    }
    Ok(())
}

impl Environment {
    /// Adds the probe, the wall (hinged on joint `wall_joint`'s axis) and the operator to the
    /// twin's world at its current posture, and lets the arm's link colliders meet them (see
    /// [`groups`]).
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
        let contact_names: Vec<String> = desc
            .links
            .iter()
            .map(|l| l.name.clone())
            .chain(desc.frames.iter().map(|f| f.name.clone()))
            .collect();
        // The probe is `tool0`'s contact (a frame of every description).
        let probe_name = (desc.links.len()
            + desc
                .frames
                .iter()
                .position(|f| f.name == tool.name)
                .unwrap_or(0)) as u16;
        // Where the operator meets the arm: a point of a link (the tool0 frame's origin, the
        // probe, by default).
        let target = match &operator {
            None => None,
            Some(p) => {
                let (link, frame, name) = resolve_link(desc, &p.link, "operator.link")?;
                if !p.offset_m.iter().all(|x| x.is_finite()) {
                    return Err(ContactError::invalid(
                        "operator.offset_m",
                        format!(
                            "{:?} must be finite (m, in the frame of '{}')",
                            p.offset_m, p.link
                        ),
                    ));
                }
                let local = frame * Point3::from(Vector3::from(p.offset_m));
                let at_probe = name == probe_name && p.offset_m == [0.0; 3];
                Some((link, local, name, at_probe))
            }
        };
        let touch = operator.as_ref().is_some_and(|p| p.touch.is_some());
        let touch_on_link = touch && target.is_some_and(|(.., at_probe)| !at_probe);
        let dof = twin.dof();
        let link_colliders: Vec<(usize, ColliderHandle)> = twin
            .handles()
            .colliders
            .iter()
            .enumerate()
            .flat_map(|(i, cs)| cs.iter().map(move |&c| (i, c)))
            .collect();
        // The link colliders take part only when something can meet them (a wall or a palm);
        // disabled colliders also leave the broad phase. Only the wrist links meet nothing but a
        // palm on a link.
        let meets = |link: usize| {
            if groups::is_wrist(link, dof) {
                touch_on_link
            } else {
                touch || wall.is_some()
            }
        };
        let world = twin.world_mut();
        let ip = &mut world.integration_parameters;
        set_length_unit(ip, LENGTH_UNIT);
        ip.normalized_prediction_distance = PREDICTION_DISTANCE / ip.length_unit;
        for &(link, c) in &link_colliders {
            let collider = &mut world.colliders[c];
            collider.set_collision_groups(groups::link(link, dof));
            collider.set_enabled(meets(link));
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
        // In link order, the probe after its link's own collider.
        let mut arm: Vec<ArmCollider> = link_colliders
            .iter()
            .filter(|&&(link, _)| meets(link))
            .map(|&(link, collider)| ArmCollider {
                collider,
                link,
                name: link as u16,
            })
            .collect();
        let at = arm.partition_point(|a| a.link <= tool.link);
        arm.insert(
            at,
            ArmCollider {
                collider: probe,
                link: tool.link,
                name: probe_name,
            },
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
        let mut grasp_name = None;
        let launch = match (&operator, target) {
            (Some(p), Some((link, local, ..))) => p
                .touch
                .as_ref()
                .filter(|t| t.free_flight && t.moving == operator::Mover::Arm)
                .map(|t| ArmLaunch {
                    time_s: t.launch_time_s(),
                    link,
                    local,
                    direction: Vector3::from(t.direction).normalize(),
                    speed_m_per_s: t.speed_m_per_s,
                }),
            _ => None,
        };
        let operator = match (operator, target) {
            (Some(p), Some((link, local, name, _))) => {
                let body = twin.handles().bodies[link];
                let contact_point = twin.link_pose(link) * local;
                if p.grasp.is_some() {
                    grasp_name = Some(name);
                }
                Some(Operator::build(
                    twin.world_mut(),
                    p,
                    contact_point,
                    body,
                    touch_on_link,
                )?)
            }
            _ => None,
        };
        // Nothing of the environment may start inside the arm (the wall is placed against the
        // probe by design).
        let arm_colliders: Vec<(ColliderHandle, u16)> =
            arm.iter().map(|a| (a.collider, a.name)).collect();
        if let Some(w) = &wall {
            check_clear(twin.world(), w.collider, &arm_colliders, Some(probe)).map_err(
                |(name, depth)| {
                    ContactError::invalid(
                        "wall",
                        format!(
                            "the plate starts {:.1} mm inside {} at the initial posture",
                            depth * 1e3,
                            contact_names[name as usize]
                        ),
                    )
                },
            )?;
        }
        if let Some(palm) = operator.as_ref().and_then(|o| o.palm_collider()) {
            check_clear(twin.world(), palm, &arm_colliders, None).map_err(|(name, depth)| {
                ContactError::invalid(
                    "operator",
                    format!(
                        "the resting hand starts {:.1} mm inside {} at the initial posture \
                         (move it: link, offset_m, direction, standoff_m)",
                        depth * 1e3,
                        contact_names[name as usize]
                    ),
                )
            })?;
        }
        let mut monitors = Vec::new();
        if let (Some(limit), true) = (safety.wall, wall.is_some()) {
            monitors.push((Monitor::new("wall", limit), ContactBody::Wall));
        }
        let operator_limit = operator
            .as_ref()
            .and_then(|o| safety.operator.resolve(o.params.body_region));
        if let Some(limit) = operator_limit {
            monitors.push((Monitor::new("operator", limit), ContactBody::Operator));
        }
        let dt = twin.params().ts;
        let pfl = match &operator {
            Some(o) if o.is_touch() => {
                let mut model = crate::robot::model::NominalModel::new(desc)
                    .map_err(|e| ContactError::invalid("robot", e.to_string()))?;
                // The link side of each joint as the twin's multibody has it: a flexible gear
                // leaves its rotor behind the spring.
                for (j, p) in twin.params().joints.iter().enumerate() {
                    model.set_armature(j, if p.flex.is_some() { 0.0 } else { p.armature });
                }
                let region = o.params.body_region;
                let transient =
                    operator_limit.map_or(region.figures().transient_n, |l| l.transient_n);
                Some(PowerForceLimiting::new(model, region.figures(), transient))
            }
            _ => None,
        };

        let mut link_wrenches: Vec<LinkWrench> = Vec::new();
        for a in &arm {
            if link_wrenches.last().is_none_or(|w| w.link != a.link) {
                link_wrenches.push(LinkWrench {
                    link: a.link,
                    force: Vector3::zeros(),
                    moment: Vector3::zeros(),
                });
            }
        }
        Ok(Self {
            link_wrenches,
            wrenches_at_step: None,
            contacts: Vec::with_capacity(8),
            scratch: Vec::with_capacity(8),
            arm,
            contact_names,
            grasp_name,
            wall,
            operator,
            monitors,
            wall_sensor: ForceSensor::new(dt),
            operator_sensor: ForceSensor::new(dt),
            operator_limit,
            pfl,
            launch,
            trip: None,
            forces: ContactForces::default(),
        })
    }

    /// Adds the wall's hinge spring, the operator's hand spring and the compliant contacts
    /// between them and the arm (at the state the last step ended with) to the twin's wrenches
    /// for the coming step (call before the twin steps); `tool_shift` is the commanded tool
    /// path's displacement from its start (m). Without this call a step has no contact forces:
    /// the engine's own contact solver is off for the environment's pairs.
    pub fn before_step(&mut self, twin: &mut Twin, tool_shift: nalgebra::Vector3<f64>) {
        let t = twin.time();
        let dt = twin.params().ts;
        let step = twin.steps() + 1;
        if let Some(l) = self.launch
            && t + dt >= l.time_s
        {
            self.launch = None;
            self.launch_arm(twin, &l);
        }
        let (world, wrenches) = twin.world_and_wrenches();
        if let Some(w) = &self.wall {
            w.before_step(world, wrenches);
        }
        if let Some(op) = &mut self.operator {
            op.before_step(world, wrenches, t, dt, tool_shift);
        }
        self.apply_contacts(world, wrenches, step == 1);
        self.wrenches_at_step = Some(step);
    }

    /// Gives the arm's point of `l` the launch speed against the touch direction (the whole
    /// velocity of the point), as an impulse there would
    /// ([`PowerForceLimiting::launch_velocities`]); a launch that is due after a
    /// protective stop, or that no joint can make, does nothing.
    fn launch_arm(&self, twin: &mut Twin, l: &ArmLaunch) {
        let Some(pfl) = &self.pfl else { return };
        if twin.is_stopped() {
            return;
        }
        let point = twin.link_pose(l.link) * l.local;
        let velocity = -l.direction * l.speed_m_per_s;
        if let Some(qd) = pfl.launch_velocities(twin, l.link, &point, &velocity) {
            // Finite by construction (a positive-definite solve); nothing to refuse.
            let _ = twin.set_joint_velocities(&qd);
        }
    }

    /// The compliant contacts of the wall and the palm with the arm at the current state: each
    /// one's force on its arm link and its negative on the environment's body, at the contact
    /// point; summed per link for the truth torques and per body for the forces reported.
    /// `first_step`: before the twin's first step, when the narrow phase has not run
    /// ([`compliant::initial_contacts_of`]).
    fn apply_contacts(
        &mut self,
        world: &PhysicsWorld,
        wrenches: &mut crate::twin::BodyWrenches,
        first_step: bool,
    ) {
        self.contacts.clear();
        for w in &mut self.link_wrenches {
            w.force = Vector3::zeros();
            w.moment = Vector3::zeros();
        }
        let (mut wall, mut palm) = (Tally::default(), Tally::default());
        let bodies = [
            self.wall.as_ref().map(|w| {
                (
                    ContactBody::Wall,
                    w.collider,
                    w.body,
                    w.surface(),
                    w.params.plate_mass_kg,
                )
            }),
            self.operator.as_ref().and_then(|o| {
                let (body, collider) = o.palm()?;
                Some((ContactBody::Operator, collider, body, o.skin(), o.mass_kg()))
            }),
        ];
        for (kind, collider, env_body, law, mass) in bodies.into_iter().flatten() {
            self.scratch.clear();
            if first_step {
                let arm = self.arm.iter().map(|a| a.collider);
                compliant::initial_contacts_of(world, collider, arm, &law, mass, &mut self.scratch);
            } else {
                compliant::contacts_of(world, collider, &law, mass, &mut self.scratch);
            }
            for c in &self.scratch {
                let Some(a) = self.arm.iter().find(|a| a.collider == c.other) else {
                    continue;
                };
                let Some(arm_body) = world.colliders[c.other].parent() else {
                    continue;
                };
                wrenches.add_force_at_point(&world.bodies, arm_body, &c.force, &c.point);
                wrenches.add_force_at_point(&world.bodies, env_body, &(-c.force), &c.point);
                if let Some(w) = self.link_wrenches.iter_mut().find(|w| w.link == a.link) {
                    w.force += c.force;
                    w.moment += c.point.coords.cross(&c.force);
                }
                match kind {
                    ContactBody::Wall => wall.add(a.name, c),
                    ContactBody::Operator => palm.add(a.name, c),
                }
                self.contacts.push(ArmContact {
                    body: kind,
                    link: a.link,
                    name: a.name,
                    contact: *c,
                });
            }
        }
        self.forces.wall_force = wall.force;
        self.forces.wall_n = wall.force.norm();
        self.forces.wall_at = wall.at();
        self.forces.operator_force = palm.force;
        self.forces.operator_at = palm.at();
    }

    /// Reads what the environment did during the step just taken and checks the limits through
    /// the force sensors. Returns a trip the first time a limit is exceeded (then the twin is
    /// stopped and the grasp released).
    pub fn after_step(&mut self, twin: &mut Twin) -> Option<Trip> {
        if let Some(o) = &mut self.operator {
            let (n, f) = o.after_step(self.forces.operator_force);
            self.forces.operator_n = n;
            self.forces.operator_force = f;
        }
        if let (Some(o), Some(name)) = (&self.operator, self.grasp_name) {
            self.forces.operator_at = o
                .grasp_wrench()
                .map(|(_, point, _)| ContactAt { point, link: name });
        }
        self.forces.wall_sensed_n = self.wall_sensor.step(self.forces.wall_n);
        self.forces.operator_sensed_n = self.operator_sensor.step(self.forces.operator_n);
        if let (Some(pfl), Some((_, palm))) =
            (&mut self.pfl, self.operator.as_ref().and_then(|o| o.palm()))
        {
            let arm = &self.arm;
            pfl.step(
                twin,
                palm,
                |c| {
                    arm.iter()
                        .find(|a| a.collider == c)
                        .map(|a| (a.link, a.name))
                },
                &self.contact_names,
                self.forces.operator_n,
                self.forces.operator_sensed_n,
                self.forces.operator_n > 0.0,
            );
        }
        if self.trip.is_some() {
            return None;
        }
        let t = twin.time();
        for (monitor, body) in &mut self.monitors {
            let (sensed, touching) = match body {
                ContactBody::Wall => (self.forces.wall_sensed_n, self.forces.wall_n > 0.0),
                ContactBody::Operator => {
                    (self.forces.operator_sensed_n, self.forces.operator_n > 0.0)
                }
            };
            if let Some(trip) = monitor.check(t, sensed, touching) {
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

    /// The contacts of the last step summed per link, if [`Environment::before_step`] made
    /// them for the twin's latest step.
    pub(crate) fn link_wrenches(&self, twin: &Twin) -> Option<&[LinkWrench]> {
        (self.wrenches_at_step == Some(twin.steps())).then_some(self.link_wrenches.as_slice())
    }

    /// Contact forces of the last step.
    pub fn forces(&self) -> ContactForces {
        self.forces
    }

    /// Every contact between the environment and the arm during the last step, as applied:
    /// per body and arm collider, with its point, normal, depth and force.
    pub fn contacts(&self) -> &[ArmContact] {
        &self.contacts
    }

    /// Power and force limiting of a touching body region (`None` without a touch).
    pub fn power_force_limiting(&self) -> Option<&PowerForceLimiting> {
        self.pfl.as_ref()
    }

    /// The operator's force limit in force (`None` without an operator or a monitor).
    pub fn operator_limit(&self) -> Option<ForceLimit> {
        self.operator_limit
    }

    /// The names of the places a contact can be on ([`ContactAt::link`] indexes them): the
    /// URDF links of the arm, base first, then its frames (the probe is `tool0`).
    pub fn contact_names(&self) -> &[String] {
        &self.contact_names
    }

    /// The protective stop, once tripped.
    pub fn trip(&self) -> Option<&Trip> {
        self.trip.as_ref()
    }

    /// The wall, if the scenario has one.
    pub fn wall(&self) -> Option<&Wall> {
        self.wall.as_ref()
    }

    /// The operator, if the scenario has one.
    pub fn operator(&self) -> Option<&Operator> {
        self.operator.as_ref()
    }
}
