//! The joint torques of a force on the arm, from the twin's true kinematics: `τ = Jᵀ(p)·f`.
//!
//! For a force `f` (N, world axes) acting at the world point `p` (m) on link `link`, each
//! revolute joint `j` between the base and that link feels `τ_j = a_j · ((p - o_j) × f)` (N m),
//! with `a_j` the joint's world axis and `o_j` a point on it, both read from the rapier bodies
//! of the step just taken. Joints beyond the link feel nothing. This is the exact transpose of
//! the geometric Jacobian of the point, not a magnitude times a lever.

use nalgebra::{Point3, Vector3};
use rapier3d_f64::prelude::*;

use crate::twin::{ArmHandles, Twin, convert};

impl Twin {
    /// World axis `a_j` and origin `o_j` of joint `j` (0-based) at the current state.
    pub fn joint_axis(&self, j: usize) -> (Vector3<f64>, Point3<f64>) {
        let (axis, origin) = self.axis_and_origin(self.multibody(), j);
        (
            convert::to_na_vector(axis),
            Point3::from(convert::to_na_vector(origin)),
        )
    }

    fn multibody(&self) -> &Multibody {
        self.world
            .multibody_joints
            .get_multibody(self.arm.multibody)
            .expect("the arm's multibody exists")
    }

    /// World axis and origin of joint `j` (see [`joint_frame`]).
    fn axis_and_origin(&self, mb: &Multibody, j: usize) -> (Vector, Vector) {
        let (parent, frame1) = joint_frame(&self.world.bodies, &self.arm, mb, j);
        (
            parent.rotation * (frame1.rotation * Vector::X),
            parent.transform_point(frame1.translation),
        )
    }

    /// Adds to `tau` (one entry per joint, N m) the joint torques of the force `force` (N,
    /// world) acting at `point` (m, world) on link `link` (0 = base, which no joint feels).
    pub fn add_joint_torques_of_force(
        &self,
        link: usize,
        point: &Point3<f64>,
        force: &Vector3<f64>,
        tau: &mut [f64],
    ) {
        self.add_joint_torques_of_wrench(link, force, &point.coords.cross(force), tau);
    }

    /// Adds to `tau` the joint torques of a wrench on link `link`: the total force `force` (N,
    /// world) and its total moment about the world origin `moment` (N m), i.e. `Σ p_i × f_i`
    /// of the forces `f_i` at points `p_i`. One pass over the joints for any number of forces:
    /// `τ_j = a_j · (M - o_j × F)`.
    pub fn add_joint_torques_of_wrench(
        &self,
        link: usize,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
        tau: &mut [f64],
    ) {
        let mb = self.multibody();
        let f = convert::vector(force);
        let m = convert::vector(moment);
        for (j, t) in tau.iter_mut().enumerate().take(link.min(self.dof())) {
            let (axis, origin) = self.axis_and_origin(mb, j);
            *t += axis.dot(m - origin.cross(f));
        }
    }

    /// Index of the link (0 = base) whose rapier body is `body`, if it is one of the arm's.
    pub fn link_of_body(&self, body: RigidBodyHandle) -> Option<usize> {
        self.arm.bodies.iter().position(|&h| h == body)
    }
}

/// The world pose of joint `j`'s parent body and the joint's frame on it (`local_frame1`):
/// the joint turns about that frame's x axis, `parent.rotation * (frame1.rotation * X)`
/// (`GenericJoint::local_axis1` would add the anchor), through its origin.
pub(super) fn joint_frame<'a>(
    bodies: &'a RigidBodySet,
    arm: &ArmHandles,
    mb: &'a Multibody,
    j: usize,
) -> (&'a Pose, Pose) {
    let frame1 = mb
        .link(j + 1)
        .expect("one link per joint")
        .joint()
        .data
        .local_frame1;
    (bodies[arm.bodies[j]].position(), frame1)
}
