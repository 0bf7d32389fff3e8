//! Putting the twin in a given joint state (for tests of the dynamics at speed, for starting a
//! run from a moving state, and for launching the arm in an impact).

use super::{Twin, TwinError};

impl Twin {
    /// Sets the true joint angles `q` (rad) and velocities `qd` (rad/s), link side, through the
    /// multibody's generalized coordinates and velocities, then runs the forward kinematics,
    /// moves the link bodies (poses and velocities) and reads the state back, as a step would.
    /// The currents, time and step count are unchanged; the encoders read the new angles (a
    /// flexible joint's rotor moves with its link, the spring relaxed).
    ///
    /// An error (nothing changed) if a slice has the wrong length, a value is not finite or an
    /// angle is outside its joint's limits.
    pub fn set_joint_state(&mut self, q: &[f64], qd: &[f64]) -> Result<(), TwinError> {
        let n = self.dof();
        let invalid = |field: &str, reason: String| TwinError::Invalid {
            field: field.to_string(),
            reason,
        };
        for (field, v) in [("q", q), ("qd", qd)] {
            if v.len() != n {
                return Err(invalid(
                    field,
                    format!("{} values for a {n}-joint arm", v.len()),
                ));
            }
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(invalid(field, format!("{x} is not finite")));
            }
        }
        for (i, (&qi, [lo, hi])) in q.iter().zip(&self.limits).enumerate() {
            if !(qi >= *lo && qi <= *hi) {
                return Err(invalid(
                    "q",
                    format!("joint {} = {qi} rad is outside [{lo}, {hi}]", i + 1),
                ));
            }
        }
        let world = &mut self.world;
        let mb = world
            .multibody_joints
            .get_multibody_mut(self.arm.multibody)
            .expect("the arm's multibody exists");
        // Revolute coordinates are absolute angles; rapier only offers displacements.
        let mut disp = vec![0.0; mb.ndofs()];
        for (i, &dof) in self.arm.dofs.iter().enumerate() {
            let link = mb.link(i + 1).expect("one link per joint");
            disp[dof] = q[i] - link.joint().coords()[3];
        }
        mb.apply_displacements(&disp);
        {
            let mut v = mb.generalized_velocity_mut();
            v.fill(0.0);
            for (i, &dof) in self.arm.dofs.iter().enumerate() {
                v[dof] = qd[i];
            }
        }
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        // A flexible joint's rotor moves with its link, the spring relaxed.
        for (i, f) in self.flex.iter_mut().enumerate() {
            if let Some(f) = f {
                f.angle = q[i];
                f.velocity = qd[i];
            }
        }
        self.read_state();
        self.sync_link_velocities();
        self.update_limits();
        Ok(())
    }
}

impl Twin {
    /// Sets the true joint velocities `qd` (rad/s), link side, keeping the angles: as an
    /// impulse would, at this instant (a flexible joint's rotor takes its link's velocity, its
    /// spring keeps its deflection). Then moves the link bodies' velocities and reads the state
    /// back. An error (nothing changed) if `qd` has the wrong length or a value is not finite.
    pub fn set_joint_velocities(&mut self, qd: &[f64]) -> Result<(), TwinError> {
        let n = self.dof();
        if qd.len() != n || qd.iter().any(|x| !x.is_finite()) {
            return Err(TwinError::Invalid {
                field: "qd".into(),
                reason: format!("{n} finite values needed, got {qd:?}"),
            });
        }
        let world = &mut self.world;
        let mb = world
            .multibody_joints
            .get_multibody_mut(self.arm.multibody)
            .expect("the arm's multibody exists");
        {
            let mut v = mb.generalized_velocity_mut();
            for (i, &dof) in self.arm.dofs.iter().enumerate() {
                v[dof] = qd[i];
            }
        }
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        for (f, &v) in self.flex.iter_mut().zip(qd) {
            if let Some(f) = f {
                f.velocity = v;
            }
        }
        self.read_state();
        self.sync_link_velocities();
        Ok(())
    }
}

impl Twin {
    /// Gives each link body the velocity its joints' velocities make (the engine does this at
    /// the start of a step, privately): angular `Σ a_j q̇_j` and, at the body's centre of mass
    /// c, linear `Σ a_j × (c − o_j) q̇_j` over the joints j before the link (world axes a_j
    /// through o_j), so that a body's point velocities are right before the next step.
    fn sync_link_velocities(&mut self) {
        let n = self.dof();
        let axes: Vec<_> = (0..n).map(|j| self.joint_axis(j)).collect();
        let qd = self.state.velocity.clone();
        for (link, &body) in self.arm.bodies.iter().enumerate().skip(1) {
            let rb = &mut self.world.bodies[body];
            let com = super::convert::to_na_vector(rb.center_of_mass());
            let (mut w, mut v) = (nalgebra::Vector3::zeros(), nalgebra::Vector3::zeros());
            for (j, (axis, origin)) in axes.iter().enumerate().take(link.min(n)) {
                w += axis * qd[j];
                v += axis.cross(&(com - origin.coords)) * qd[j];
            }
            rb.set_linvel(super::convert::vector(&v), true);
            rb.set_angvel(super::convert::vector(&w), true);
        }
    }
}
