//! Builds the arm of a [`RobotDescription`] as a rapier multibody with a fixed base.

use rapier3d_f64::prelude::*;

use crate::robot::description::{Geometry, RobotDescription, Shape};
use crate::twin::convert;
use crate::twin::params::TwinParams;

/// Rapier handles of the arm.
#[derive(Debug, Clone)]
pub struct ArmHandles {
    /// One body per link, `bodies[0]` the fixed base.
    pub bodies: Vec<RigidBodyHandle>,
    /// One multibody joint per joint.
    pub joints: Vec<MultibodyJointHandle>,
    /// Colliders per link.
    pub colliders: Vec<Vec<ColliderHandle>>,
    /// The multibody holding the arm.
    pub multibody: MultibodyIndex,
    /// Generalized-coordinate index of each joint in the multibody.
    pub dofs: Vec<usize>,
}

/// The collision group of the arm's link colliders.
pub const LINK_GROUP: Group = Group::GROUP_1;

/// Collision groups of a link collider: it meets anything but another link. The multibody's
/// self-contacts are off as well (see `build_arm`); the groups say it to the broad phase, which
/// then never pairs two links (ten such pairs cost about 0.9 µs per step in the narrow phase).
pub fn link_groups() -> InteractionGroups {
    InteractionGroups::new(
        LINK_GROUP,
        Group::ALL.difference(LINK_GROUP),
        InteractionTestMode::And,
    )
}

/// A rapier collider of a URDF primitive, positioned in its link frame. URDF cylinders and
/// capsules run along z; rapier's cylinder runs along y, so it is turned.
pub fn collider(shape: &Shape) -> ColliderBuilder {
    let (builder, turn) = match shape.geometry {
        Geometry::Box { size } => (
            ColliderBuilder::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
            false,
        ),
        Geometry::Cylinder { radius, length } => {
            (ColliderBuilder::cylinder(length / 2.0, radius), true)
        }
        Geometry::Capsule { radius, length } => {
            (ColliderBuilder::capsule_z(length / 2.0, radius), false)
        }
        Geometry::Sphere { radius } => (ColliderBuilder::ball(radius), false),
    };
    let mut origin = shape.origin;
    if turn {
        origin *= nalgebra::UnitQuaternion::from_axis_angle(
            &nalgebra::Vector3::x_axis(),
            std::f64::consts::FRAC_PI_2,
        );
    }
    builder.position(convert::pose(&origin))
}

/// A URDF collision primitive as a (pose in the link frame, shape) pair of a compound.
pub fn shape_in_link(shape: &Shape) -> (Pose, SharedShape) {
    let c = collider(shape).build();
    (*c.position(), c.shared_shape().clone())
}

/// Rapier mass properties of a URDF inertial (inertia about the centre of mass, link frame).
///
/// The principal axes come from nalgebra's eigendecomposition, not from
/// `MassProperties::with_inertia_matrix`: that one (glamx 0.3.1's closed-form 3x3 eigensolver,
/// via parry 0.31) pairs the eigenvalues with the wrong eigenvectors when the smallest one is
/// repeated (or the eigenvalue gaps are tiny in absolute terms), e.g. a solid cylinder along x:
/// diag(0.000175, 0.0001295, 0.0001295) came out as diag(0.0001295, 0.000175, 0.0001295), which
/// gave the wrist joints 4 and 6 up to 2 % too little inertia and 40 % too little coupling
/// (tests/twin_physics.rs, armature and coupling). Rapier 0.36 as published also
/// re-diagonalizes a body's inertia with that function whenever it adds a collider's mass
/// properties that are not exactly zero, and a massless collider away from the body origin is
/// not exactly zero (its centre of mass is its position). The vendored rapier skips massless
/// colliders there (vendor/rapier3d-f64/PATCHED.md); the link colliders are massless compounds
/// at the link origins in [`build_arm`] either way. A collider with mass attached to an arm
/// link brings the error back.
pub fn mass_properties(
    mass: f64,
    com: &nalgebra::Vector3<f64>,
    inertia: &nalgebra::Matrix3<f64>,
) -> MassProperties {
    let eigen = inertia.symmetric_eigen();
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let frame = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(axes),
    );
    let e = eigen.eigenvalues.map(|x| x.max(0.0));
    MassProperties::with_principal_inertia_frame(
        convert::vector(com),
        mass,
        Vector::new(e[0], e[1], e[2]),
        convert::rotation(&frame),
    )
}

/// Inserts the arm into `world` at posture `q0` (rad).
pub fn build_arm(
    world: &mut PhysicsWorld,
    desc: &RobotDescription,
    params: &TwinParams,
    q0: &[f64],
) -> ArmHandles {
    let mut bodies = Vec::with_capacity(desc.links.len());
    let mut colliders = Vec::with_capacity(desc.links.len());
    for (i, link) in desc.links.iter().enumerate() {
        let builder = if i == 0 {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(mass_properties(link.mass, &link.com, &link.inertia))
                .can_sleep(false)
        };
        let handle = world.insert_body(builder);
        let mut link_colliders = Vec::new();
        if !link.collisions.is_empty() {
            // The URDF inertial is the link's mass: colliders add none. All of a link's shapes
            // go into one compound collider at the link origin, so that the collider's (zero)
            // mass properties stay exactly zero and rapier keeps the inertial above as given
            // (see `mass_properties`).
            let shapes = link.collisions.iter().map(shape_in_link).collect();
            let c = ColliderBuilder::compound(shapes)
                .collision_groups(link_groups())
                .density(0.0)
                .friction(0.0)
                .restitution(0.0);
            link_colliders.push(world.insert_collider(c, Some(handle)));
        }
        // Rapier sums a body's mass properties (here the URDF inertial) only at the next step;
        // until then its centre of mass is the body origin, and a force at a point added before
        // the first step would get the wrong moment (`BodyWrenches::add_force_at_point`). The
        // step sums them again, to the same values.
        world.bodies[handle].recompute_mass_properties_from_colliders(&world.colliders);
        bodies.push(handle);
        colliders.push(link_colliders);
    }
    let mut joints = Vec::with_capacity(desc.joints.len());
    for (i, j) in desc.joints.iter().enumerate() {
        // Rapier's revolute joint turns about the x axis of its frames: align x with the URDF axis.
        let align = GenericJoint::complete_ang_frame(convert::vector(&j.axis));
        let frame1 = convert::pose(&j.origin) * Pose::from_rotation(align);
        let frame2 = Pose::from_rotation(align);
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(frame1)
            .local_frame2(frame2)
            .limits(JointAxis::AngX, [j.lower, j.upper])
            .contacts_enabled(false)
            .build();
        let handle = world
            .insert_multibody_joint(bodies[i], bodies[i + 1], joint)
            .expect("a serial chain never closes a loop");
        joints.push(handle);
    }
    let link = *world
        .multibody_joints
        .rigid_body_link(bodies[1])
        .expect("link 1 is in the multibody");
    let multibody = link.multibody;
    let mb = world
        .multibody_joints
        .get_multibody_mut(multibody)
        .expect("the arm's multibody exists");
    // The root is taken as fixed only once forward kinematics has run: generalized
    // coordinate indices are valid from then on.
    mb.forward_kinematics(&world.bodies, true);
    let dofs: Vec<usize> = (1..desc.links.len())
        .map(|id| mb.link(id).expect("one link per joint").assembly_id())
        .collect();
    // The arm does not collide with itself: adjacent links overlap by design, and the wrist
    // links R, B, T meet in one point. Its links still collide with the environment.
    mb.set_self_contacts_enabled(false);
    for (i, &dof) in dofs.iter().enumerate() {
        let p = &params.joints[i];
        mb.damping_mut()[dof] = p.viscous_friction;
        // Dry friction at rest is the breakaway torque (the Coulomb level without a static
        // peak); a flexible joint's rotor inertia is the rotor's, not the link's.
        mb.frictions_mut()[dof] = p.dry_friction().limit(0.0);
        mb.armature_mut()[dof] = if p.flex.is_some() { 0.0 } else { p.armature };
    }
    let mut disp = vec![0.0; mb.ndofs()];
    for (i, &dof) in dofs.iter().enumerate() {
        disp[dof] = q0[i];
    }
    mb.apply_displacements(&disp);
    mb.forward_kinematics(&world.bodies, true);
    mb.update_rigid_bodies(&mut world.bodies, true);
    ArmHandles {
        bodies,
        joints,
        colliders,
        multibody,
        dofs,
    }
}
