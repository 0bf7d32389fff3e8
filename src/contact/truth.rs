//! The true external joint torques: the engine's contact impulses of the last step, each at its
//! contact point, mapped to the joints through the twin's true Jacobian transpose. The
//! graders compare the controller's reaction torque estimate (RTOB) with these.

use nalgebra::{Point3, Vector3};
use rapier3d_f64::prelude::*;

use crate::contact::Environment;
use crate::twin::{Twin, convert};

impl Environment {
    /// Adds to `tau` (N m, one entry per joint) the joint torques that the environment applied
    /// to the arm during the last step: every contact on an arm collider (the probe, and the
    /// link colliders where they are enabled) at its contact point and along its normal, and the
    /// operator's grasp at the grasped point.
    /// Torques are the environment's action on the arm; the reaction torque of eq. (38) is
    /// their negative.
    pub fn add_external_joint_torques(&self, twin: &Twin, tau: &mut [f64]) {
        let world = twin.world();
        let dt = world.integration_parameters.dt;
        let arm_side = |c: ColliderHandle| {
            c == self.probe
                || (self.links_enabled
                    && world.colliders.get(c).is_some_and(|col| {
                        col.is_enabled()
                            && col.parent().and_then(|b| twin.link_of_body(b)).is_some()
                    }))
        };
        let mut add = |c: ColliderHandle| {
            for pair in world.narrow_phase.contact_pairs_with(c) {
                let mine_first = pair.collider1 == c;
                let other = if mine_first {
                    pair.collider2
                } else {
                    pair.collider1
                };
                // A contact between two arm colliders is internal (and never happens: the
                // link collision groups exclude it); count each external pair once.
                if arm_side(other) {
                    continue;
                }
                let Some(col) = world.colliders.get(c) else {
                    continue;
                };
                let Some(link) = col.parent().and_then(|b| twin.link_of_body(b)) else {
                    continue;
                };
                let pose = convert::to_na_pose(col.position());
                // The pair's forces on this collider's link, summed as one wrench.
                let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
                for m in pair.solver_manifolds() {
                    let normal = convert::to_na_vector(m.data.normal);
                    // The normal points from collider 1 to collider 2: the contact pushes
                    // collider 1 along -normal and collider 2 along +normal.
                    let sign = if mine_first { -1.0 } else { 1.0 };
                    let sub = if mine_first {
                        m.subshape_pos1()
                    } else {
                        m.subshape_pos2()
                    };
                    let sub = sub
                        .map(convert::to_na_pose)
                        .unwrap_or_else(nalgebra::Isometry3::identity);
                    for pt in &m.points {
                        if pt.data.impulse == 0.0 {
                            continue;
                        }
                        let local = if mine_first { pt.local_p1 } else { pt.local_p2 };
                        let p: Point3<f64> =
                            pose * (sub * Point3::from(convert::to_na_vector(local)));
                        let f: Vector3<f64> = normal * (sign * pt.data.impulse / dt);
                        force += f;
                        moment += p.coords.cross(&f);
                    }
                }
                if force != Vector3::zeros() {
                    twin.add_joint_torques_of_wrench(link, &force, &moment, tau);
                }
            }
        };
        add(self.probe);
        // Link colliders meet the environment only where they are enabled (the scenarios
        // disable them: they meet nothing).
        if self.links_enabled {
            for links in &twin.handles().colliders {
                for &c in links {
                    if world.colliders.get(c).is_some_and(|col| col.is_enabled()) {
                        add(c);
                    }
                }
            }
        }
        // The grasp: the hand spring's force at the grasped point (no contact to read).
        if let Some((body, p, f)) = self.operator.as_ref().and_then(|o| o.grasp_wrench())
            && let Some(link) = twin.link_of_body(body)
        {
            twin.add_joint_torques_of_force(link, &p, &f, tau);
        }
    }
}
