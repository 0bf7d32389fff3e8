//! The controller's nominal robot model: its *beliefs* about the arm.
//!
//! Built from a [`RobotDescription`] by copying the numbers into its own structs (it never
//! shares a struct with the twin), so that a user can give the controller modelling errors
//! ([`NominalModel::scale_masses`], [`NominalModel::set_armature`], [`NominalModel::link_mut`],
//! the public [`NominalModel::gravity`] field) without touching the twin's truth.
//!
//! Conventions: the world frame is the `base_link` frame (z up); gravity is `-9.81` m/s² along
//! z by default. Joint `i` (0-based, URDF chain order) moves link `i + 1` relative to link `i`;
//! `q`, `qd`, `qdd` are link-side joint angles (rad), velocities (rad/s) and accelerations
//! (rad/s²), slices of length [`NominalModel::dof`]. Torques are link-side (N m), positive in the
//! direction of the joint axis.
//!
//! Kinematics: forward kinematics ([`NominalModel::link_poses`], [`NominalModel::tool_pose`]),
//! the geometric Jacobian at the `tool0` origin ([`NominalModel::jacobian`]) and damped least
//! squares inverse kinematics on a subset of joints. Dynamics: recursive Newton-Euler
//! ([`NominalModel::rnea`]), allocation-free gravity torques
//! ([`NominalModel::gravity_torques_into`], for the 10 kHz loop), and the joint-space mass matrix
//! including the motor armature ([`NominalModel::mass_matrix`]).

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix6xX, Point3, Rotation3, Unit, UnitQuaternion,
    Vector3, Vector6,
};

use std::path::PathBuf;

use super::description::RobotDescription;

/// Largest number of joints the allocation-free dynamics supports.
pub const MAX_DOF: usize = 12;

/// Standard gravity (m/s²).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Inertial parameters of one link as the controller believes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalLink {
    /// Mass (kg). Zero is allowed (a link the controller ignores).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame (kg m²).
    pub inertia: Matrix3<f64>,
}

/// One revolute joint (and its drive) as the controller believes it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelJoint {
    /// URDF joint name.
    pub name: String,
    /// Pose of the joint frame (= child link frame at q = 0) in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Unit rotation axis in the joint (child link) frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position limits (rad).
    pub lower: f64,
    /// Position limits (rad).
    pub upper: f64,
    /// Velocity limit (rad/s).
    pub velocity_limit: f64,
    /// Gear ratio Gr (motor turns per link turn).
    pub gear_ratio: f64,
    /// Nominal torque constant Ktn at the motor (N m/A).
    pub torque_constant: f64,
    /// Reflected rotor inertia Gr²·J_rotor at the link side (kg m²), added to the mass-matrix
    /// diagonal.
    pub armature: f64,
    /// Viscous friction b (N m s/rad, link side).
    pub viscous_friction: f64,
    /// Coulomb friction Fc (N m, link side).
    pub coulomb_friction: f64,
}

/// Why a description cannot become a nominal model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// More joints than the allocation-free dynamics supports.
    #[error(
        "{}: {dof} revolute joints: the nominal model supports at most {max}",
        file.display()
    )]
    TooManyJoints {
        /// The URDF file of the description.
        file: PathBuf,
        /// Its number of joints.
        dof: usize,
        /// [`MAX_DOF`].
        max: usize,
    },
}

/// Why an inverse kinematics request failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The seed or the joint list does not fit the model.
    #[error("inverse kinematics: {0}")]
    BadInput(String),
    /// The iteration did not reach the tolerance: the target is out of reach (for the listed
    /// joints within their limits) or the seed is too far away.
    #[error(
        "inverse kinematics did not converge after {iterations} iterations: residual {residual:.3e} (target unreachable with the listed joints?)"
    )]
    NotConverged {
        /// Remaining error norm (m, or m and rad for a pose).
        residual: f64,
        /// Iterations used.
        iterations: usize,
    },
}

/// Options of the damped least squares inverse kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Convergence tolerance on the position error (m) and, for a pose, on the orientation
    /// error (rad).
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Initial damping λ (m); adapted Levenberg-Marquardt style.
    pub damping: f64,
    /// Largest joint step per iteration (rad).
    pub max_step: f64,
    /// Clamp the moving joints to their position limits.
    pub respect_limits: bool,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            max_iterations: 200,
            damping: 1e-3,
            max_step: 0.2,
            respect_limits: true,
        }
    }
}

/// The controller's nominal rigid-body model of a serial arm with a fixed base.
#[derive(Debug, Clone)]
pub struct NominalModel {
    /// Gravity acceleration in the world (= `base_link`) frame (m/s²); default (0, 0, -9.81).
    pub gravity: Vector3<f64>,
    /// URDF robot name.
    name: String,
    /// `links[0]` is the base (fixed), `links[i + 1]` is moved by `joints[i]`.
    links: Vec<NominalLink>,
    joints: Vec<ModelJoint>,
    /// Pose of `tool0` in the frame of `links[tool_link]`.
    tool: Isometry3<f64>,
    tool_link: usize,
}

/// Per-link state of a Newton-Euler pass, on the stack.
#[derive(Clone, Copy)]
struct Kin {
    /// Rotation of link i's frame relative to its parent (maps child coordinates to parent).
    rot: Matrix3<f64>,
    /// Angular velocity, angular acceleration, linear acceleration of the origin (link frame).
    w: Vector3<f64>,
    dw: Vector3<f64>,
    a: Vector3<f64>,
    /// Force and moment exerted by the parent on the link (link frame).
    f: Vector3<f64>,
    n: Vector3<f64>,
}

const ZERO_KIN: Kin = Kin {
    rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    w: Vector3::new(0.0, 0.0, 0.0),
    dw: Vector3::new(0.0, 0.0, 0.0),
    a: Vector3::new(0.0, 0.0, 0.0),
    f: Vector3::new(0.0, 0.0, 0.0),
    n: Vector3::new(0.0, 0.0, 0.0),
};

impl NominalModel {
    /// Copies the kinematics, inertials, friction and drive data of `desc` into a new model
    /// with standard gravity (0, 0, -9.81) m/s².
    ///
    /// An error if the description has more than [`MAX_DOF`] joints.
    pub fn new(desc: &RobotDescription) -> Result<Self, ModelError> {
        if desc.dof() > MAX_DOF {
            return Err(ModelError::TooManyJoints {
                file: desc.urdf_path.clone(),
                dof: desc.dof(),
                max: MAX_DOF,
            });
        }
        let links = desc
            .links
            .iter()
            .map(|l| NominalLink {
                mass: l.mass,
                com: l.com,
                inertia: l.inertia,
            })
            .collect();
        let joints = desc
            .joints
            .iter()
            .map(|j| ModelJoint {
                name: j.name.clone(),
                origin: j.origin,
                axis: j.axis,
                lower: j.lower,
                upper: j.upper,
                velocity_limit: j.velocity_limit,
                gear_ratio: j.motor.gear_ratio,
                torque_constant: j.motor.torque_constant,
                armature: j.motor.armature(),
                viscous_friction: j.viscous_friction,
                coulomb_friction: j.coulomb_friction,
            })
            .collect();
        let tool = desc.tool();
        Ok(Self {
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            name: desc.name.clone(),
            links,
            joints,
            tool: tool.origin,
            tool_link: tool.link,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// URDF robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Links, `links()[0]` being the fixed base.
    pub fn links(&self) -> &[NominalLink] {
        &self.links
    }

    /// Joints in chain order.
    pub fn joints(&self) -> &[ModelJoint] {
        &self.joints
    }

    /// Mutable access to link `i` (0 = base) to give the controller modelling errors.
    pub fn link_mut(&mut self, i: usize) -> &mut NominalLink {
        &mut self.links[i]
    }

    /// Mutable access to joint `j` (armature, friction, Ktn, ...).
    pub fn joint_mut(&mut self, j: usize) -> &mut ModelJoint {
        &mut self.joints[j]
    }

    /// Pose of `tool0` in the frame of the link carrying it (see [`NominalModel::tool_link`]).
    pub fn tool_offset(&self) -> Isometry3<f64> {
        self.tool
    }

    /// Index into [`NominalModel::links`] of the link carrying `tool0` (the last link for the
    /// YR-UPJ3).
    pub fn tool_link(&self) -> usize {
        self.tool_link
    }

    /// Scales the mass and inertia tensor of every moving link by `factor` (centres of mass
    /// unchanged).
    pub fn scale_masses(&mut self, factor: f64) {
        for l in self.links.iter_mut().skip(1) {
            l.mass *= factor;
            l.inertia *= factor;
        }
    }

    /// The mass of link `i` (kg; 0 is the base).
    pub fn link_mass(&self, i: usize) -> f64 {
        self.links[i].mass
    }

    /// Sets the mass of link `i` (kg), scaling its inertia tensor by the same ratio (a zero
    /// mass zeroes the tensor).
    pub fn set_link_mass(&mut self, i: usize, mass: f64) {
        let l = &mut self.links[i];
        l.inertia = if l.mass > 0.0 {
            l.inertia * (mass / l.mass)
        } else {
            Matrix3::zeros()
        };
        l.mass = mass;
    }

    /// Armature Gr²·J_rotor of joint `j` (kg m², link side).
    pub fn armature(&self, j: usize) -> f64 {
        self.joints[j].armature
    }

    /// Sets the armature of joint `j` (kg m², link side).
    pub fn set_armature(&mut self, j: usize, armature: f64) {
        self.joints[j].armature = armature;
    }

    /// Scales every joint's armature by `factor`.
    pub fn scale_armature(&mut self, factor: f64) {
        for j in &mut self.joints {
            j.armature *= factor;
        }
    }

    /// Total mass of the moving links (kg).
    pub fn moving_mass(&self) -> f64 {
        self.links.iter().skip(1).map(|l| l.mass).sum()
    }

    fn check_len(&self, what: &str, v: &[f64]) {
        assert_eq!(
            v.len(),
            self.dof(),
            "{what} has {} entries for {} joints",
            v.len(),
            self.dof()
        );
    }

    /// Pose of link `i + 1` relative to link `i` at joint angle `q` (rad).
    fn joint_transform(&self, i: usize, q: f64) -> Isometry3<f64> {
        let j = &self.joints[i];
        j.origin * UnitQuaternion::from_axis_angle(&j.axis, q)
    }

    /// Rotation matrix of link `i + 1` relative to link `i` (no heap).
    fn joint_rotation(&self, i: usize, q: f64) -> Matrix3<f64> {
        let j = &self.joints[i];
        j.origin.rotation.to_rotation_matrix().into_inner()
            * Rotation3::from_axis_angle(&j.axis, q).into_inner()
    }

    // ----------------------------------------------------------------------------------------
    // Kinematics

    /// World poses of `links[0..=dof]` at `q` (rad); `[0]` is the base (identity).
    pub fn link_poses(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        self.check_len("q", q);
        let mut out = Vec::with_capacity(self.dof() + 1);
        let mut t = Isometry3::identity();
        out.push(t);
        for (i, &qi) in q.iter().enumerate() {
            t *= self.joint_transform(i, qi);
            out.push(t);
        }
        out
    }

    /// World pose of `tool0` at `q` (rad).
    pub fn tool_pose(&self, q: &[f64]) -> Isometry3<f64> {
        self.check_len("q", q);
        let mut t = Isometry3::identity();
        for (i, &qi) in q.iter().enumerate().take(self.tool_link) {
            t *= self.joint_transform(i, qi);
        }
        t * self.tool
    }

    /// World position of the `tool0` origin at `q` (m).
    pub fn tool_position(&self, q: &[f64]) -> Point3<f64> {
        Point3::from(self.tool_pose(q).translation.vector)
    }

    /// World positions of the links' centres of mass at `q` (m), `[0]` the base's.
    pub fn com_positions(&self, q: &[f64]) -> Vec<Point3<f64>> {
        self.link_poses(q)
            .iter()
            .zip(&self.links)
            .map(|(t, l)| t * Point3::from(l.com))
            .collect()
    }

    /// Geometric Jacobian (6 x dof) of the `tool0` origin in the world frame: rows 0-2 map
    /// joint velocities (rad/s) to the linear velocity of the tool0 origin (m/s), rows 3-5 to
    /// the angular velocity of the tool (rad/s).
    pub fn jacobian(&self, q: &[f64]) -> Matrix6xX<f64> {
        self.tool_pose_and_jacobian(q).1
    }

    /// [`NominalModel::tool_pose`] and [`NominalModel::jacobian`] from one pass of forward
    /// kinematics.
    pub fn tool_pose_and_jacobian(&self, q: &[f64]) -> (Isometry3<f64>, Matrix6xX<f64>) {
        let poses = self.link_poses(q);
        let tool = poses[self.tool_link] * self.tool;
        let p_tool = tool.translation.vector;
        let mut jac = Matrix6xX::zeros(self.dof());
        // Joints beyond the tool's link do not move it: their columns stay zero.
        for i in 0..self.tool_link {
            let frame = &poses[i + 1];
            let z = frame.rotation * self.joints[i].axis.into_inner();
            let lin = z.cross(&(p_tool - frame.translation.vector));
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        (tool, jac)
    }

    /// Inverse kinematics of the tool0 *position* with default [`IkOptions`] (tolerance
    /// 1e-9 m, 200 iterations, joint limits respected): moves only `joints` (0-based indices),
    /// the others stay at `q_seed`. Returns the full joint vector (rad).
    pub fn inverse_kinematics_position(
        &self,
        q_seed: &[f64],
        target: &Point3<f64>,
        joints: &[usize],
    ) -> Result<Vec<f64>, IkError> {
        self.inverse_kinematics_position_with(q_seed, target, joints, &IkOptions::default())
    }

    /// [`NominalModel::inverse_kinematics_position`] with explicit options.
    pub fn inverse_kinematics_position_with(
        &self,
        q_seed: &[f64],
        target: &Point3<f64>,
        joints: &[usize],
        opts: &IkOptions,
    ) -> Result<Vec<f64>, IkError> {
        self.inverse_kinematics_position_and_jacobian(q_seed, target, joints, opts)
            .map(|(q, _)| q)
    }

    /// [`NominalModel::inverse_kinematics_position_with`], also returning the linear rows of
    /// the Jacobian at the solution (3 x dof), which a caller mapping tool rates and forces
    /// to the joints needs next.
    pub fn inverse_kinematics_position_and_jacobian(
        &self,
        q_seed: &[f64],
        target: &Point3<f64>,
        joints: &[usize],
        opts: &IkOptions,
    ) -> Result<(Vec<f64>, DMatrix<f64>), IkError> {
        self.dls(q_seed, joints, opts, 3, |q| {
            let (tool, jac) = self.tool_pose_and_jacobian(q);
            let e = target.coords - tool.translation.vector;
            (
                DVector::from_column_slice(e.as_slice()),
                jac.rows(0, 3).into_owned(),
            )
        })
    }

    /// Inverse kinematics of the full tool0 *pose* (position and orientation) with default
    /// [`IkOptions`] (tolerance 1e-9 m and 1e-9 rad), moving only `joints`.
    pub fn inverse_kinematics_pose(
        &self,
        q_seed: &[f64],
        target: &Isometry3<f64>,
        joints: &[usize],
    ) -> Result<Vec<f64>, IkError> {
        self.inverse_kinematics_pose_with(q_seed, target, joints, &IkOptions::default())
    }

    /// [`NominalModel::inverse_kinematics_pose`] with explicit options.
    pub fn inverse_kinematics_pose_with(
        &self,
        q_seed: &[f64],
        target: &Isometry3<f64>,
        joints: &[usize],
        opts: &IkOptions,
    ) -> Result<Vec<f64>, IkError> {
        self.dls(q_seed, joints, opts, 6, |q| {
            let (t, jac) = self.tool_pose_and_jacobian(q);
            let ep = target.translation.vector - t.translation.vector;
            let er = (target.rotation * t.rotation.inverse()).scaled_axis();
            let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
            (
                DVector::from_column_slice(e.as_slice()),
                jac.resize(6, self.dof(), 0.0),
            )
        })
        .map(|(q, _)| q)
    }

    /// Damped least squares (Levenberg-Marquardt) on the joints `joints`; `task(q)` returns the
    /// error (target - current) and the full-width task Jacobian.
    fn dls(
        &self,
        q_seed: &[f64],
        joints: &[usize],
        opts: &IkOptions,
        rows: usize,
        task: impl Fn(&[f64]) -> (DVector<f64>, DMatrix<f64>),
    ) -> Result<(Vec<f64>, DMatrix<f64>), IkError> {
        if q_seed.len() != self.dof() {
            return Err(IkError::BadInput(format!(
                "seed has {} angles for {} joints",
                q_seed.len(),
                self.dof()
            )));
        }
        if joints.is_empty() {
            return Err(IkError::BadInput("no joint to move".into()));
        }
        for (k, &j) in joints.iter().enumerate() {
            if j >= self.dof() {
                return Err(IkError::BadInput(format!(
                    "joint index {j} out of range 0..{}",
                    self.dof()
                )));
            }
            if joints[..k].contains(&j) {
                return Err(IkError::BadInput(format!("joint index {j} listed twice")));
            }
        }
        let clamp = |q: &mut [f64]| {
            if opts.respect_limits {
                for &j in joints {
                    q[j] = q[j].clamp(self.joints[j].lower, self.joints[j].upper);
                }
            }
        };
        let mut q = q_seed.to_vec();
        clamp(&mut q);
        let (mut e, mut jac) = task(&q);
        let mut err = e.norm();
        let mut lambda = opts.damping;
        for it in 0..opts.max_iterations {
            if err <= opts.tolerance {
                return Ok((q, jac));
            }
            let js = DMatrix::from_fn(rows, joints.len(), |r, c| jac[(r, joints[c])]);
            // dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e
            let mut a = &js * js.transpose();
            for d in 0..rows {
                a[(d, d)] += lambda * lambda;
            }
            let Some(chol) = a.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let mut dq = js.transpose() * chol.solve(&e);
            let n = dq.amax();
            if n > opts.max_step {
                dq *= opts.max_step / n;
            }
            let mut trial = q.clone();
            for (c, &j) in joints.iter().enumerate() {
                trial[j] += dq[c];
            }
            clamp(&mut trial);
            let (e2, jac2) = task(&trial);
            let err2 = e2.norm();
            if err2 < err {
                q = trial;
                e = e2;
                jac = jac2;
                err = err2;
                lambda = (lambda * 0.1).max(1e-9);
            } else {
                lambda *= 10.0;
                if lambda > 1e6 {
                    return Err(IkError::NotConverged {
                        residual: err,
                        iterations: it + 1,
                    });
                }
            }
        }
        if err <= opts.tolerance {
            Ok((q, jac))
        } else {
            Err(IkError::NotConverged {
                residual: err,
                iterations: opts.max_iterations,
            })
        }
    }

    // ----------------------------------------------------------------------------------------
    // Dynamics

    /// Recursive Newton-Euler inverse dynamics of the links, with gravity: the joint torques
    /// (N m) that produce `qdd` (rad/s²) at `q` (rad), `qd` (rad/s). Link inertials only: no
    /// armature, no friction.
    pub fn rnea(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let mut tau = vec![0.0; self.dof()];
        self.rnea_into(q, qd, qdd, &mut tau);
        tau
    }

    /// [`NominalModel::rnea`] into `tau` (no heap allocation).
    pub fn rnea_into(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        self.check_len("q", q);
        self.check_len("qd", qd);
        self.check_len("qdd", qdd);
        self.check_len("tau", tau);
        self.newton_euler(q, Some(qd), Some(qdd), self.gravity, tau);
    }

    /// Gravity torques g(q) (N m): the joint torques that *hold* the posture `q` (rad) against
    /// gravity, i.e. applying `+g(q)` at the joints cancels gravity. Equal to
    /// `rnea(q, 0, 0)`.
    pub fn gravity_torques(&self, q: &[f64]) -> Vec<f64> {
        let mut tau = vec![0.0; self.dof()];
        self.gravity_torques_into(q, &mut tau);
        tau
    }

    /// [`NominalModel::gravity_torques`] into `tau` (no heap allocation; for the 10 kHz loop).
    pub fn gravity_torques_into(&self, q: &[f64], tau: &mut [f64]) {
        self.check_len("q", q);
        self.check_len("tau", tau);
        self.newton_euler(q, None, None, self.gravity, tau);
    }

    /// Nominal friction torques (N m) at velocities `qd` (rad/s): `Fc·sign(qd) + b·qd` per
    /// joint (zero Coulomb part at exactly zero velocity). No heap allocation.
    pub fn friction_torques_into(&self, qd: &[f64], tau: &mut [f64]) {
        self.check_len("qd", qd);
        self.check_len("tau", tau);
        for ((t, &v), j) in tau.iter_mut().zip(qd).zip(&self.joints) {
            let s = if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            };
            *t = j.coulomb_friction * s + j.viscous_friction * v;
        }
    }

    /// Joint-space mass matrix M(q) (kg m², dof x dof) of the links *plus the armature* on the
    /// diagonal, by columns of the Newton-Euler recursion without gravity and velocity.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        self.check_len("q", q);
        let n = self.dof();
        let mut m = DMatrix::zeros(n, n);
        let zero = [0.0; MAX_DOF];
        let mut e = [0.0; MAX_DOF];
        let mut col = [0.0; MAX_DOF];
        for c in 0..n {
            e[..n].fill(0.0);
            e[c] = 1.0;
            self.newton_euler(
                q,
                Some(&zero[..n]),
                Some(&e[..n]),
                Vector3::zeros(),
                &mut col[..n],
            );
            for r in 0..n {
                m[(r, c)] = col[r];
            }
        }
        // Symmetrise away round-off, then add the armature.
        let mt = m.transpose();
        m = (m + mt) * 0.5;
        for (i, j) in self.joints.iter().enumerate() {
            m[(i, i)] += j.armature;
        }
        m
    }

    /// Diagonal of [`NominalModel::mass_matrix`] (kg m²): each joint's inertia with the others
    /// locked, armature included.
    pub fn mass_matrix_diagonal(&self, q: &[f64]) -> Vec<f64> {
        let m = self.mass_matrix(q);
        (0..self.dof()).map(|i| m[(i, i)]).collect()
    }

    /// Kinetic energy ½ qdᵀ M(q) qd (J), armature included.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.check_len("qd", qd);
        let m = self.mass_matrix(q);
        let v = DVector::from_column_slice(qd);
        0.5 * v.dot(&(&m * &v))
    }

    /// Potential energy of the links in gravity, -Σ mᵢ gᵀ cᵢ (J), zero at the world origin.
    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        self.com_positions(q)
            .iter()
            .zip(&self.links)
            .skip(1)
            .map(|(c, l)| -l.mass * self.gravity.dot(&c.coords))
            .sum()
    }

    /// The Newton-Euler recursion on the stack. `qd`/`qdd` of `None` mean zero; `gravity` in
    /// the world frame.
    fn newton_euler(
        &self,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        gravity: Vector3<f64>,
        tau: &mut [f64],
    ) {
        let n = self.dof();
        let mut k = [ZERO_KIN; MAX_DOF + 1];
        // Base: a fictitious upward acceleration -g stands in for gravity.
        k[0].a = -gravity;
        for i in 0..n {
            let rot = self.joint_rotation(i, q[i]);
            let p = self.joints[i].origin.translation.vector;
            let z = self.joints[i].axis.into_inner();
            let (v, acc) = (qd.map_or(0.0, |x| x[i]), qdd.map_or(0.0, |x| x[i]));
            let parent = k[i];
            let rt = rot.transpose();
            let w_p = rt * parent.w;
            let w = w_p + z * v;
            let dw = rt * parent.dw + w_p.cross(&(z * v)) + z * acc;
            let a = rt * (parent.a + parent.dw.cross(&p) + parent.w.cross(&parent.w.cross(&p)));
            let link = &self.links[i + 1];
            let c = link.com;
            let ac = a + dw.cross(&c) + w.cross(&w.cross(&c));
            let f = link.mass * ac;
            let nn = link.inertia * dw + w.cross(&(link.inertia * w));
            k[i + 1] = Kin {
                rot,
                w,
                dw,
                a,
                // Net force / moment about the COM for now; the backward pass adds the child's.
                f,
                n: nn + c.cross(&f),
            };
        }
        for i in (1..=n).rev() {
            if i < n {
                let child = k[i + 1];
                let p = self.joints[i].origin.translation.vector;
                let fc = child.rot * child.f;
                k[i].f += fc;
                k[i].n += child.rot * child.n + p.cross(&fc);
            }
            tau[i - 1] = k[i].n.dot(&self.joints[i - 1].axis);
        }
    }
}
