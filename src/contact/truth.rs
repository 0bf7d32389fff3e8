//! The true external joint torques: the engine's contact impulses of the last step, each at its
//! contact point, mapped to the joints through the twin's true Jacobian transpose. The
//! graders compare the controller's reaction torque estimate (RTOB) with these.

use nalgebra::{Point3, Vector3};

use crate::contact::Environment;
use crate::twin::{Twin, convert};

impl Environment {
    /// Adds to `tau` (N m, one entry per joint) the joint torques that the environment applied
    /// to the arm during the last step: every contact on the probe (the arm's only collider
    /// that meets anything: [`Environment::build`] disables the link colliders) at its contact
    /// point and along its normal, and the operator's grasp at the grasped point. Torques are
    /// the environment's action on the arm; the reaction torque of eq. (38) is their negative.
    pub fn add_external_joint_torques(&self, twin: &Twin, tau: &mut [f64]) {
        let world = twin.world();
        let dt = world.integration_parameters.dt;
        if let Some(probe) = world.colliders.get(self.probe)
            && let Some(link) = probe.parent().and_then(|b| twin.link_of_body(b))
        {
            let pose = convert::to_na_pose(probe.position());
            // The probe's contact forces, summed as one wrench on its link.
            let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
            for pair in world.narrow_phase.contact_pairs_with(self.probe) {
                let probe_first = pair.collider1 == self.probe;
                // The normal points from collider 1 to collider 2: the contact pushes
                // collider 1 along -normal and collider 2 along +normal.
                let sign = if probe_first { -1.0 } else { 1.0 };
                for m in pair.solver_manifolds() {
                    let normal = convert::to_na_vector(m.data.normal);
                    for pt in &m.points {
                        if pt.data.impulse == 0.0 {
                            continue;
                        }
                        let local = if probe_first {
                            pt.local_p1
                        } else {
                            pt.local_p2
                        };
                        let p: Point3<f64> = pose * Point3::from(convert::to_na_vector(local));
                        let f: Vector3<f64> = normal * (sign * pt.data.impulse / dt);
                        force += f;
                        moment += p.coords.cross(&f);
                    }
                }
            }
            if force != Vector3::zeros() {
                twin.add_joint_torques_of_wrench(link, &force, &moment, tau);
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
