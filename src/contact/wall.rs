//! The compliant wall: a plate that the tool pushes, with a known impedance Ze = D + K/s.
//!
//! The plate turns on a hinge coaxial with the joint it resists (joint 1 in the paper's force
//! experiments), held by a spring and damper about the hinge (see [`Hinge`]). A flat plate on a
//! slide would make the wall's stiffness in joint space vary as cos²q over the tool's arc (the
//! paper's 100 mm strokes turn joint 1 by about 60°); on a coaxial hinge the tool meets the
//! plate at the same radius r everywhere, so the environment the controller sees is exactly
//! linear: K r² (N m/rad) and D r² (N m s/rad) in joint space, K and D along the tool's arc.
//! The plate is preloaded: its spring rests `preload/K` behind the tool's starting point.

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::contact::{ContactError, ContactLaw, groups};
use crate::twin::{BodyWrenches, convert};

/// Scenario parameters of the wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallParams {
    /// The joint whose axis the wall is hinged on (URDF joint name).
    pub joint: String,
    /// Stiffness K along the tool's path (N/m).
    pub stiffness_n_per_m: f64,
    /// Damping D along the tool's path (N s/m).
    pub damping_n_s_per_m: f64,
    /// Force with which the wall presses on the tool at the initial posture (N).
    pub preload_n: f64,
    /// Mass of the plate (kg); it adds a small inertial term m s to Ze.
    #[serde(default = "default_plate_mass")]
    pub plate_mass_kg: f64,
    /// The plate's surface: the compliant contact between it and the arm, in series with Ze.
    #[serde(default = "default_surface")]
    pub surface: ContactLaw,
}

fn default_plate_mass() -> f64 {
    0.2
}

/// The plate's surface by default: 1000 N/mm (a hard rubber face), frictionless, with the
/// skin's dissipation. In series with the paper's 1.5 kN/m it changes the wall's stiffness by
/// 0.15 %, and on the 0.2 kg plate it rings at 360 Hz, 28 ticks per period.
pub const WALL_SURFACE: ContactLaw = ContactLaw::frictionless(1e6, 0.2);

fn default_surface() -> ContactLaw {
    WALL_SURFACE
}

/// Plate dimensions (m): thickness along the normal, width, height.
const PLATE: [f64; 3] = [0.01, 0.12, 0.12];

/// How the plate is held on its hinge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hinge {
    /// Hinge axis along a world axis: a free body on the axis with the other five motions
    /// locked (rapier's locked axes), the spring and damper applied as a torque every step.
    /// No second multibody: 0.9 µs less per step than [`Hinge::Multibody`], and the same
    /// second-order response (`tests/contact_wall.rs`).
    LockedAxes,
    /// Any other axis: a one-joint multibody with rapier's implicit joint spring and damper.
    Multibody,
}

/// The locks that leave only the rotation about `axis`, if it is a world axis.
fn world_axis_locks(axis: &Unit<Vector3<f64>>) -> Option<LockedAxes> {
    let free = [
        LockedAxes::ROTATION_LOCKED_X,
        LockedAxes::ROTATION_LOCKED_Y,
        LockedAxes::ROTATION_LOCKED_Z,
    ];
    let k = axis.iter().position(|c| (c.abs() - 1.0).abs() < 1e-9)?;
    Some(
        free.iter()
            .enumerate()
            .filter(|&(i, _)| i != k)
            .fold(LockedAxes::TRANSLATION_LOCKED, |acc, (_, &lock)| acc | lock),
    )
}

/// The wall in the physics world.
#[derive(Debug, Clone)]
pub struct Wall {
    /// The wall's scenario parameters.
    pub params: WallParams,
    /// The plate's body and collider.
    pub body: RigidBodyHandle,
    /// The plate's collider.
    pub collider: ColliderHandle,
    /// Distance of the contact point from the hinge axis (m).
    pub radius: f64,
    /// Pose of the plate's box in the plate body frame (for the scene).
    pub plate_pose: Isometry3<f64>,
    /// How the plate is hinged.
    pub hinge: Hinge,
    axis: Unit<Vector3<f64>>,
    rest: f64,
    /// K r² (N m/rad) and D r² (N m s/rad): the wall in the resisted joint's space.
    stiffness: f64,
    damping: f64,
    inertia: f64,
}

impl Wall {
    /// Plate dimensions (m).
    pub const SIZE: [f64; 3] = PLATE;

    /// Builds the wall touching the probe (centre `probe_center`, radius `probe_radius`) from the
    /// side of positive motion of a hinge `axis` through `axis_point` (the resisted joint's axis).
    pub fn build(
        world: &mut PhysicsWorld,
        params: WallParams,
        axis_point: Point3<f64>,
        axis: Unit<Vector3<f64>>,
        probe_center: Point3<f64>,
        probe_radius: f64,
    ) -> Result<Self, ContactError> {
        let p = &params;
        if !(p.stiffness_n_per_m > 0.0) {
            return Err(ContactError::invalid(
                "wall.stiffness_n_per_m",
                "must be > 0",
            ));
        }
        if !(p.damping_n_s_per_m >= 0.0) {
            return Err(ContactError::invalid(
                "wall.damping_n_s_per_m",
                "must be >= 0",
            ));
        }
        if !(p.preload_n >= 0.0) {
            return Err(ContactError::invalid("wall.preload_n", "must be >= 0"));
        }
        if !(p.plate_mass_kg > 0.0) {
            return Err(ContactError::invalid("wall.plate_mass_kg", "must be > 0"));
        }
        p.surface.check("wall.surface")?;
        let rel = probe_center - axis_point;
        let radial = rel - axis.into_inner() * rel.dot(&axis);
        let radius = radial.norm();
        if radius < 0.02 {
            return Err(ContactError::invalid(
                "wall",
                format!(
                    "the tool is {radius:.3} m from the hinge axis; it needs a lever of at least 0.02 m"
                ),
            ));
        }
        // Direction of positive motion of the probe about the axis.
        let normal = Unit::new_normalize(axis.cross(&radial));
        // The face starts pressed into the probe by preload/k of its surface, so that the
        // surface carries the preload from the first tick: the plate starts at rest in
        // equilibrium (a face that only touched would take the preload as a step, and the
        // plate would overshoot to about twice it against its stiff surface).
        let pressed = p.preload_n / p.surface.stiffness_n_per_m;
        let face = probe_center + normal.into_inner() * (probe_radius - pressed);
        let centre = face + normal.into_inner() * (PLATE[0] / 2.0);
        // Plate box: x along the normal, z along the hinge axis.
        let rot = nalgebra::UnitQuaternion::from_basis_unchecked(&[
            normal.into_inner(),
            axis.cross(&normal),
            axis.into_inner(),
        ]);
        let plate_pose = Isometry3::from_parts((centre - axis_point).into(), rot);
        let r2 = radius * radius;
        let stiffness = p.stiffness_n_per_m * r2;
        let damping = p.damping_n_s_per_m * r2;
        // The spring rests preload/K behind the contact: at the start it presses with the preload.
        let rest = -(p.preload_n / p.stiffness_n_per_m) / radius;
        let plate_inertia = Vector::splat(p.plate_mass_kg * 0.12 * 0.12 / 6.0);
        let at_axis = convert::vector(&axis_point.coords);
        let offset = centre - axis_point;
        let radial_offset = offset - axis.into_inner() * offset.dot(&axis);
        let inertia = plate_inertia.x + p.plate_mass_kg * radial_offset.norm_squared();
        let (body, hinge) = match world_axis_locks(&axis) {
            Some(locks) => {
                // A free body turning about its centre of mass, placed on the axis, with every
                // other motion locked: rapier's locked axes are world axes.
                let body = world.insert_body(
                    RigidBodyBuilder::dynamic()
                        .translation(at_axis)
                        .additional_mass_properties(MassProperties::new(
                            Vector::ZERO,
                            p.plate_mass_kg,
                            Vector::splat(inertia),
                        ))
                        .locked_axes(locks)
                        .can_sleep(false),
                );
                (body, Hinge::LockedAxes)
            }
            None => {
                let anchor = world.insert_body(RigidBodyBuilder::fixed().translation(at_axis));
                let body = world.insert_body(
                    RigidBodyBuilder::dynamic()
                        .translation(at_axis)
                        .additional_mass_properties(MassProperties::new(
                            convert::vector(&(centre - axis_point)),
                            p.plate_mass_kg,
                            plate_inertia,
                        ))
                        .can_sleep(false),
                );
                let align = GenericJoint::complete_ang_frame(convert::vector(&axis));
                let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                    .local_frame1(Pose::from_rotation(align))
                    .local_frame2(Pose::from_rotation(align))
                    .contacts_enabled(false)
                    .build();
                let handle = world
                    .insert_multibody_joint(anchor, body, joint)
                    .ok_or_else(|| ContactError::invalid("wall", "cannot hinge the plate"))?;
                let (mb, link_id) = world
                    .multibody_joints
                    .get_mut(handle)
                    .ok_or_else(|| ContactError::invalid("wall", "hinge missing"))?;
                let dof = mb
                    .link(link_id)
                    .ok_or_else(|| ContactError::invalid("wall", "link missing"))?
                    .assembly_id();
                mb.damping_mut()[dof] = damping;
                mb.link_mut(link_id)
                    .ok_or_else(|| ContactError::invalid("wall", "link missing"))?
                    .joint
                    .set_spring(3, stiffness, rest);
                mb.forward_kinematics(&world.bodies, true);
                mb.update_rigid_bodies(&mut world.bodies, true);
                (body, Hinge::Multibody)
            }
        };
        let collider = world.insert_collider(
            ColliderBuilder::cuboid(PLATE[0] / 2.0, PLATE[1] / 2.0, PLATE[2] / 2.0)
                .position(convert::pose(&plate_pose))
                .density(0.0)
                .friction(0.0)
                .restitution(0.0)
                .collision_groups(groups::wall())
                .solver_groups(InteractionGroups::none()),
            Some(body),
        );
        // Its mass properties now, as the first step would: a force queued before that step
        // (the preload's contact) turns about the body's centre of mass, which is not set
        // until then.
        world.bodies[body].recompute_mass_properties_from_colliders(&world.colliders);
        Ok(Self {
            params,
            body,
            collider,
            radius,
            plate_pose,
            hinge,
            axis,
            rest,
            stiffness,
            damping,
            inertia,
        })
    }

    /// Adds the hinge spring and damper torque (N m) on the plate to `wrenches` for the coming
    /// step (a locked-axes hinge; rapier's implicit joint spring does it for a multibody hinge).
    pub fn before_step(&self, world: &PhysicsWorld, wrenches: &mut BodyWrenches) {
        if self.hinge != Hinge::LockedAxes {
            return;
        }
        let angle = self.angle(world);
        let b = &world.bodies[self.body];
        let axis = self.axis.into_inner();
        let omega = convert::to_na_vector(b.angvel()).dot(&axis);
        let tau = -self.stiffness * (angle - self.rest) - self.damping * omega;
        wrenches.add_torque(self.body, &(axis * tau));
    }

    /// Angle of the plate about its hinge from where it was built (rad, positive in the
    /// direction the tool pushes it).
    pub fn angle(&self, world: &PhysicsWorld) -> f64 {
        let q = convert::to_na_pose(world.bodies[self.body].position()).rotation;
        2.0 * q.imag().dot(&self.axis).atan2(q.w)
    }

    /// Angle at which the spring is relaxed (rad): `-preload/(K r)`.
    pub fn rest_angle(&self) -> f64 {
        self.rest
    }

    /// Moment of inertia of the plate about its hinge (kg m²).
    pub fn hinge_inertia(&self) -> f64 {
        self.inertia
    }

    /// World pose of the plate body (frame "wall").
    pub fn pose(&self, world: &PhysicsWorld) -> Isometry3<f64> {
        convert::to_na_pose(world.bodies[self.body].position())
    }

    /// The plate surface's contact law.
    pub fn surface(&self) -> ContactLaw {
        self.params.surface
    }

    /// Stiffness K r² and damping D r² of the wall in the resisted joint's space.
    pub fn joint_impedance(&self) -> (f64, f64) {
        (self.stiffness, self.damping)
    }
}
