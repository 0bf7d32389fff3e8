//! The scenario's task space seen from the joints: how joint-space signals (rad, rad/s, N m)
//! read in the units the scenario states its commands in (mm, mm/s, N), for the recording's
//! `task_*` fields, so that Foxglove's plots and `patwin plot` speak the scenario's language.
//!
//! The controllers run in joint space; this is a view of their signals, never an input. It is
//! the inverse of the command mapping ([`super::CommandGenerator`]), with the nominal model:
//! - Along the tool's arc (one controlled joint, `arc` commands): s = 1000 r (θ − θ0) mm,
//!   v = 1000 r θ̇ mm/s, f = τ / r N; exact.
//! - Along world x, y, z (tool paths): the commands put the periodic path at the posture θp
//!   and the whole path at θp + θa, so the view does the same. The periodic displacement is
//!   the forward kinematics p(θp) − p(θ0) (mm); the whole one p(θ) − p(θ0); the aperiodic one
//!   their difference. Velocities are J v at the same postures (J the linear Jacobian over the
//!   controlled joints), forces (Jᵀ)⁺ τ: the periodic ones at θp, the others at θ.

use nalgebra::{DMatrix, Matrix3xX, Point3};

use crate::robot::model::{MAX_DOF, NominalModel};

/// The units a scenario's commands are stated in.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskSpace {
    /// Joint units: there is no task-space view.
    Joint,
    /// Along the tool's arc about the one controlled joint.
    Arc {
        /// The tool's distance from the joint's axis at the initial posture (m).
        radius_m: f64,
        /// The joint's initial angle, where the arc length is 0 (rad).
        theta0_rad: f64,
    },
    /// The tool's displacement along world x, y, z from its position at the initial posture.
    Tool {
        /// The tool0 origin at the initial posture (m, world; nominal model).
        p0: Point3<f64>,
    },
}

impl TaskSpace {
    /// Names of the task axes (`["arc"]`, `["x", "y", "z"]`; none in joint units).
    pub fn axes(&self) -> &'static [&'static str] {
        match self {
            TaskSpace::Joint => &[],
            TaskSpace::Arc { .. } => &["arc"],
            TaskSpace::Tool { .. } => &["x", "y", "z"],
        }
    }

    /// The view at posture `q` (rad, every joint): the tool's displacement there and the linear
    /// maps of rates and torques at that posture, for the joints `controlled`. `None` in joint
    /// units.
    pub fn at(&self, model: &NominalModel, controlled: &[usize], q: &[f64]) -> Option<TaskMap> {
        let n = controlled.len().min(MAX_DOF);
        let mut map = TaskMap {
            axes: self.axes().len(),
            joints: n,
            ..TaskMap::default()
        };
        match self {
            TaskSpace::Joint => return None,
            TaskSpace::Arc {
                radius_m,
                theta0_rad,
            } => {
                map.displacement_mm[0] = 1e3 * radius_m * (q[controlled[0]] - theta0_rad);
                map.jacobian[0][0] = *radius_m;
                map.force[0][0] = 1.0 / radius_m;
            }
            TaskSpace::Tool { p0 } => {
                let (pose, full) = model.tool_pose_and_jacobian(q);
                let d = (pose.translation.vector - p0.coords) * 1e3;
                map.displacement_mm = [d.x, d.y, d.z];
                let j = Matrix3xX::from_fn(n, |r, c| full[(r, controlled[c])]);
                for r in 0..3 {
                    for c in 0..n {
                        map.jacobian[r][c] = j[(r, c)];
                    }
                }
                let f = force_map(&j);
                for r in 0..3 {
                    for c in 0..n {
                        map.force[r][c] = f[(r, c)];
                    }
                }
            }
        }
        Some(map)
    }
}

/// The task view at one posture: the tool's displacement and the linear maps there. Plain
/// arrays: building one allocates nothing beyond the kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskMap {
    axes: usize,
    joints: usize,
    /// The tool's displacement from the initial posture along each task axis (mm).
    displacement_mm: [f64; 3],
    /// Metres per radian (axes x controlled joints).
    jacobian: [[f64; MAX_DOF]; 3],
    /// Newtons per newton metre (axes x controlled joints).
    force: [[f64; MAX_DOF]; 3],
}

impl TaskMap {
    /// Number of task axes.
    pub fn axes(&self) -> usize {
        self.axes
    }

    /// The tool's displacement from the initial posture along each task axis (mm).
    pub fn displacement_mm(&self) -> &[f64] {
        &self.displacement_mm[..self.axes]
    }

    /// The displacement (mm) at this posture shifted by `dtheta` (rad, controlled joints), to
    /// first order: d + 1000 J Δθ. The neglected term is quadratic: about a micrometre at
    /// 1 mrad per joint for this arm (the twin's true angles beside the encoder's differ by
    /// less).
    pub fn shifted_mm<'a>(&'a self, dtheta: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        (0..self.axes)
            .map(move |r| self.displacement_mm[r] + self.row(&self.jacobian[r], 1e3, dtheta))
    }

    /// Velocity (mm/s) of joint rates `v` (rad/s, controlled joints) at this posture.
    pub fn velocity<'a>(&'a self, v: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        (0..self.axes).map(move |r| self.row(&self.jacobian[r], 1e3, v))
    }

    /// Force (N) of joint torques `tau` (N m, controlled joints) at this posture.
    pub fn force<'a>(&'a self, tau: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        (0..self.axes).map(move |r| self.row(&self.force[r], 1.0, tau))
    }

    fn row(&self, m: &[f64; MAX_DOF], scale: f64, x: &[f64]) -> f64 {
        scale
            * m[..self.joints]
                .iter()
                .zip(x)
                .map(|(a, b)| a * b)
                .sum::<f64>()
    }
}

/// (Jᵀ)⁺ = (J Jᵀ)⁻¹ J (3 x controlled): the smallest force whose joint torques best match τ.
/// The normal equations when J has full row rank (three or more joints away from a
/// singularity), the SVD otherwise.
fn force_map(j: &Matrix3xX<f64>) -> Matrix3xX<f64> {
    if let Some(chol) = (j * j.transpose()).cholesky() {
        let m = chol.solve(j);
        if m.iter().all(|x| x.is_finite()) {
            return m;
        }
    }
    let jt = DMatrix::from_fn(j.ncols(), 3, |r, c| j[(c, r)]);
    match jt.pseudo_inverse(1e-9) {
        Ok(p) => Matrix3xX::from_fn(j.ncols(), |r, c| p[(r, c)]),
        Err(_) => Matrix3xX::zeros(j.ncols()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::RobotDescription;

    fn model() -> NominalModel {
        let desc = RobotDescription::load(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"),
        )
        .unwrap();
        NominalModel::new(&desc).unwrap()
    }

    #[test]
    fn arc_is_the_inverse_of_the_command_mapping() {
        let space = TaskSpace::Arc {
            radius_m: 0.4,
            theta0_rad: 0.1,
        };
        // 10 mm of arc at r = 0.4 m is 0.025 rad; 4 N along the arc is 1.6 N m.
        let map = space
            .at(&model(), &[0], &[0.125, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap();
        assert!((map.displacement_mm()[0] - 10.0).abs() < 1e-12, "{map:?}");
        assert!((map.velocity(&[0.5]).next().unwrap() - 200.0).abs() < 1e-12);
        assert!((map.force(&[1.6]).next().unwrap() - 4.0).abs() < 1e-12);
    }

    #[test]
    fn tool_axes_follow_the_kinematics() {
        let m = model();
        let q0 = vec![0.0, 0.3, -0.4, 0.0, 0.5, 0.0];
        let controlled = [0, 1, 2];
        let space = TaskSpace::Tool {
            p0: m.tool_position(&q0),
        };
        // A large move: the displacement is the forward kinematics, not a linearization.
        let q = vec![0.2, 0.5, -0.1, 0.0, 0.5, 0.0];
        let map = space.at(&m, &controlled, &q).unwrap();
        assert_eq!(map.axes(), 3);
        let exact = (m.tool_position(&q) - m.tool_position(&q0)) * 1e3;
        for a in 0..3 {
            assert!(
                (map.displacement_mm()[a] - exact[a]).abs() < 1e-9,
                "{map:?}"
            );
        }
        // Velocity: the tool moves J v, which a small step of the kinematics confirms.
        let v = [0.3, -0.2, 0.5];
        let h = 1e-6;
        let qh: Vec<f64> = (0..6)
            .map(|j| q[j] + h * v.get(j).copied().unwrap_or(0.0))
            .collect();
        let fd = (m.tool_position(&qh) - m.tool_position(&q)) * (1e3 / h);
        let lin: Vec<f64> = map.velocity(&v).collect();
        for a in 0..3 {
            assert!((lin[a] - fd[a]).abs() < 1e-3, "{lin:?} vs {fd:?}");
        }
        // Force: the torques of a tool force f are Jᵀ f; the map gives f back.
        let f = nalgebra::DVector::from_column_slice(&[3.0, -2.0, 5.0]);
        let jac = m.jacobian(&q);
        let j3 = DMatrix::from_fn(3, 3, |r, c| jac[(r, controlled[c])]);
        let tau = j3.transpose() * &f;
        let back: Vec<f64> = map.force(tau.as_slice()).collect();
        for a in 0..3 {
            assert!((back[a] - f[a]).abs() < 1e-9, "{back:?}");
        }
    }

    #[test]
    fn a_small_shift_is_first_order() {
        let m = model();
        let q0 = vec![0.0, 0.3, -0.4, 0.0, 0.5, 0.0];
        let space = TaskSpace::Tool {
            p0: m.tool_position(&q0),
        };
        let q = vec![0.2, 0.5, -0.1, 0.0, 0.5, 0.0];
        let map = space.at(&m, &[0, 1, 2], &q).unwrap();
        let d = [1e-3, -1e-3, 1e-3];
        let q2: Vec<f64> = (0..6)
            .map(|j| q[j] + d.get(j).copied().unwrap_or(0.0))
            .collect();
        let exact = (m.tool_position(&q2) - m.tool_position(&q0)) * 1e3;
        let first: Vec<f64> = map.shifted_mm(&d).collect();
        for a in 0..3 {
            // Within 2 µm (the quadratic term), where the unshifted one is off by up to 0.5 mm.
            assert!((first[a] - exact[a]).abs() < 2e-3, "{first:?} vs {exact:?}");
        }
        let unshifted = map.displacement_mm();
        assert!((0..3).any(|a| (unshifted[a] - exact[a]).abs() > 0.1));
    }

    #[test]
    fn joint_units_have_no_view() {
        assert!(TaskSpace::Joint.at(&model(), &[0], &[0.0; 6]).is_none());
        assert!(TaskSpace::Joint.axes().is_empty());
    }
}
