//! The command generator: the scenario's commands, evaluated each tick and mapped to joint
//! space along the commanded path (control.md, "Task units") with the nominal model, never at
//! the measured posture.

use nalgebra::{DMatrix, DVector, Matrix3, Point3, Vector3};

use crate::control::Commands;
use crate::robot::model::{IkError, IkOptions, NominalModel};
use crate::scenario::spec::{CommandSpec, Units};
use crate::scenario::task_space::TaskSpace;
use crate::scenario::wave::{self, Wave, WaveError};

/// A problem with a scenario's commands; [`CommandError::field`] names the scenario field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommandError {
    /// A channel has a key that is not a controlled joint (joint units) or a task axis.
    #[error("not a key of these commands (expected one of {})", allowed.join(", "))]
    UnknownKey {
        /// `commands.<channel>.<key>`.
        field: String,
        /// The keys these commands accept.
        allowed: Vec<String>,
    },
    /// A wave of `commands.<channel>.<key>` has bad numbers (the source names the wave).
    #[error("{source}")]
    Wave {
        /// `commands.<channel>.<key>`.
        field: String,
        /// What is wrong with the wave.
        #[source]
        source: WaveError,
    },
    /// Task commands mix the arc with the tool axes.
    #[error("use either `arc` or `x`/`y`/`z`, not both")]
    ArcAndAxes,
    /// Arc commands about a joint whose axis goes through the tool.
    #[error("the tool lies on the joint's axis: no arc to command along")]
    ToolOnAxis,
    /// The tool path leaves the reachable space (inverse kinematics failed) at time `t`.
    #[error("tool path at t = {t:.4} s: {source}")]
    Unreachable {
        /// Time (s).
        t: f64,
        /// Why the inverse kinematics failed.
        #[source]
        source: IkError,
    },
}

impl CommandError {
    /// The scenario field the error is about (`commands.<channel>.<key>`, `commands.units` or
    /// `commands`).
    pub fn field(&self) -> &str {
        match self {
            CommandError::UnknownKey { field, .. } | CommandError::Wave { field, .. } => field,
            CommandError::ToolOnAxis => "commands.units",
            CommandError::ArcAndAxes | CommandError::Unreachable { .. } => "commands",
        }
    }
}

/// The four command channels of one key.
#[derive(Debug, Clone, Default)]
struct Channels {
    position_p: Vec<Wave>,
    position_a: Vec<Wave>,
    force_p: Vec<Wave>,
    force_a: Vec<Wave>,
}

// Built once per run and read every tick: the size difference of the variants costs nothing,
// a box would cost an indirection per tick.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Mapping {
    /// One set of channels per controlled joint (rad, N m).
    Joint(Vec<Channels>),
    /// One controlled joint; arc length (mm) and force (N) along the tool's arc of radius `radius`.
    Arc { radius: f64, channels: Channels },
    /// Tool displacement along world x, y, z (mm) and force (N), by IK over the controlled joints.
    Tool {
        axes: [Channels; 3],
        /// The tool position at the initial posture (m), which the displacements add to.
        p0: Point3<f64>,
        /// The IK solutions of the periodic path and of the total (periodic + aperiodic) path.
        periodic: Track,
        total: Track,
    },
}

/// Evaluates the commands of every controlled joint at a time.
#[derive(Debug, Clone)]
pub struct CommandGenerator {
    mapping: Mapping,
    model: NominalModel,
    q0: Vec<f64>,
    controlled: Vec<usize>,
    /// Constant added to the periodic force command of each controlled joint (N m): the wall's preload.
    preload: Vec<f64>,
    out: Vec<Commands>,
    /// The same commands in the scenario's task units, one per task axis (none in joint units):
    /// angles as mm, rates as mm/s, forces as N (see [`Self::task_last`]).
    task_out: Vec<Commands>,
    q_cmd: Vec<f64>,
    tool: Point3<f64>,
}

fn take(map: &std::collections::BTreeMap<String, Vec<Wave>>, key: &str) -> Vec<Wave> {
    map.get(key).cloned().unwrap_or_default()
}

fn channels(spec: &CommandSpec, key: &str) -> Channels {
    Channels {
        position_p: take(&spec.position_periodic, key),
        position_a: take(&spec.position_aperiodic, key),
        force_p: take(&spec.force_periodic, key),
        force_a: take(&spec.force_aperiodic, key),
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl CommandGenerator {
    /// Builds the generator; errors name the `commands.<channel>.<key>` field.
    pub fn new(
        spec: &CommandSpec,
        model: NominalModel,
        q0: &[f64],
        controlled: &[usize],
        joint_names: &[String],
        preload: Vec<f64>,
    ) -> Result<Self, CommandError> {
        let maps = [
            ("position_periodic", &spec.position_periodic),
            ("position_aperiodic", &spec.position_aperiodic),
            ("force_periodic", &spec.force_periodic),
            ("force_aperiodic", &spec.force_aperiodic),
        ];
        let controlled_names: Vec<&str> = controlled
            .iter()
            .map(|&j| joint_names[j].as_str())
            .collect();
        let allowed: Vec<&str> = match spec.units {
            Units::Joint => controlled_names.clone(),
            Units::Task if controlled.len() == 1 => vec!["arc", "x", "y", "z"],
            Units::Task => vec!["x", "y", "z"],
        };
        let mut uses_arc = false;
        let mut uses_xyz = false;
        for (channel, map) in maps {
            for (key, waves) in map.iter() {
                let field = format!("commands.{channel}.{key}");
                if !allowed.contains(&key.as_str()) {
                    return Err(CommandError::UnknownKey {
                        field,
                        allowed: allowed.iter().map(|k| k.to_string()).collect(),
                    });
                }
                uses_arc |= key == "arc";
                uses_xyz |= AXES.contains(&key.as_str());
                for (i, w) in waves.iter().enumerate() {
                    w.validate(&format!("{field}[{i}]"))
                        .map_err(|source| CommandError::Wave {
                            field: field.clone(),
                            source,
                        })?;
                }
            }
        }
        if uses_arc && uses_xyz {
            return Err(CommandError::ArcAndAxes);
        }
        let mapping = match spec.units {
            Units::Joint => {
                Mapping::Joint(controlled_names.iter().map(|k| channels(spec, k)).collect())
            }
            Units::Task if uses_arc || (controlled.len() == 1 && !uses_xyz) => {
                let j = controlled[0];
                let radius = tool_radius(&model, q0, j);
                if radius < 1e-3 {
                    return Err(CommandError::ToolOnAxis);
                }
                Mapping::Arc {
                    radius,
                    channels: channels(spec, "arc"),
                }
            }
            Units::Task => Mapping::Tool {
                axes: [
                    channels(spec, "x"),
                    channels(spec, "y"),
                    channels(spec, "z"),
                ],
                p0: model.tool_position(q0),
                periodic: Track::new(&model, q0, controlled),
                total: Track::new(&model, q0, controlled),
            },
        };
        let tool = model.tool_position(q0);
        let axes = match mapping {
            Mapping::Joint(_) => 0,
            Mapping::Arc { .. } => 1,
            Mapping::Tool { .. } => 3,
        };
        let mut g = Self {
            mapping,
            model,
            q0: q0.to_vec(),
            controlled: controlled.to_vec(),
            preload,
            out: vec![Commands::default(); controlled.len()],
            task_out: vec![Commands::default(); axes],
            q_cmd: q0.to_vec(),
            tool,
        };
        g.eval(0.0)?;
        Ok(g)
    }

    /// Commands at time `t` (s), one per controlled joint; the commanded tool position is
    /// [`Self::tool_command`]. An error ([`CommandError::Unreachable`]) when the tool path
    /// leaves the reachable space.
    pub fn eval(&mut self, t: f64) -> Result<&[Commands], CommandError> {
        // The tool position of the commanded angles, where the mapping already has it.
        let mut tool = None;
        match &mut self.mapping {
            Mapping::Joint(per_joint) => {
                for (k, ch) in per_joint.iter().enumerate() {
                    self.out[k] = Commands {
                        theta_p: self.q0[self.controlled[k]] + wave::value(&ch.position_p, t),
                        theta_a: wave::value(&ch.position_a, t),
                        v_p: wave::rate(&ch.position_p, t),
                        v_a: wave::rate(&ch.position_a, t),
                        f_p: self.preload[k] + wave::value(&ch.force_p, t),
                        f_a: wave::value(&ch.force_a, t),
                    };
                }
            }
            Mapping::Arc {
                radius,
                channels: ch,
            } => {
                let r = *radius;
                self.out[0] = Commands {
                    theta_p: self.q0[self.controlled[0]]
                        + 1e-3 * wave::value(&ch.position_p, t) / r,
                    theta_a: 1e-3 * wave::value(&ch.position_a, t) / r,
                    v_p: 1e-3 * wave::rate(&ch.position_p, t) / r,
                    v_a: 1e-3 * wave::rate(&ch.position_a, t) / r,
                    f_p: self.preload[0] + wave::value(&ch.force_p, t) * r,
                    f_a: wave::value(&ch.force_a, t) * r,
                };
                self.task_out[0] = Commands {
                    theta_p: wave::value(&ch.position_p, t),
                    theta_a: wave::value(&ch.position_a, t),
                    v_p: wave::rate(&ch.position_p, t),
                    v_a: wave::rate(&ch.position_a, t),
                    f_p: self.preload[0] / r + wave::value(&ch.force_p, t),
                    f_a: wave::value(&ch.force_a, t),
                };
            }
            Mapping::Tool {
                axes,
                p0,
                periodic,
                total,
            } => {
                let v = |f: &dyn Fn(&Channels) -> f64| {
                    Vector3::new(f(&axes[0]), f(&axes[1]), f(&axes[2]))
                };
                // The scenario's values (mm, mm/s, N), then metres.
                let mm_p = v(&|c| wave::value(&c.position_p, t));
                let mm_a = v(&|c| wave::value(&c.position_a, t));
                let mm_rate_p = v(&|c| wave::rate(&c.position_p, t));
                let mm_rate_a = v(&|c| wave::rate(&c.position_a, t));
                let (dp_p, dp_a) = (mm_p * 1e-3, mm_a * 1e-3);
                let (rate_p, rate_a) = (mm_rate_p * 1e-3, mm_rate_a * 1e-3);
                let f_p = v(&|c| wave::value(&c.force_p, t));
                let f_a = v(&|c| wave::value(&c.force_a, t));
                let target_p = *p0 + dp_p;
                let err = |source: IkError| CommandError::Unreachable { t, source };
                periodic
                    .follow(&self.model, &self.controlled, &target_p)
                    .map_err(err)?;
                if dp_a == Vector3::zeros() {
                    // Without an aperiodic displacement the total path is the periodic one.
                    total.copy_from(periodic);
                } else {
                    total
                        .follow(&self.model, &self.controlled, &(target_p + dp_a))
                        .map_err(err)?;
                }
                let (jp, jt) = (&periodic.jacobian, &total.jacobian);
                let vp = least_squares(jp, &rate_p);
                let vt = least_squares(jt, &(rate_p + rate_a));
                let tp = jp.transpose() * DVector::from_column_slice(f_p.as_slice());
                let ta = jt.transpose() * DVector::from_column_slice(f_a.as_slice());
                // The preload (joint space) as a tool force along the periodic path: (Jᵀ)⁺ τ.
                let preload = if self.preload.iter().all(|&p| p == 0.0) {
                    Vector3::zeros()
                } else {
                    let tau = DVector::from_column_slice(&self.preload);
                    jp.transpose()
                        .pseudo_inverse(1e-9)
                        .map(|pinv| {
                            let f = pinv * tau;
                            Vector3::new(f[0], f[1], f[2])
                        })
                        .unwrap_or_else(|_| Vector3::zeros())
                };
                for a in 0..3 {
                    self.task_out[a] = Commands {
                        theta_p: mm_p[a],
                        theta_a: mm_a[a],
                        v_p: mm_rate_p[a],
                        v_a: mm_rate_a[a],
                        f_p: preload[a] + f_p[a],
                        f_a: f_a[a],
                    };
                }
                for (k, &j) in self.controlled.iter().enumerate() {
                    self.out[k] = Commands {
                        theta_p: periodic.q[j],
                        theta_a: total.q[j] - periodic.q[j],
                        v_p: vp[k],
                        v_a: vt[k] - vp[k],
                        f_p: self.preload[k] + tp[k],
                        f_a: ta[k],
                    };
                }
                // The total path's angles are the commanded ones (θp + θa, to rounding), and
                // its tracked tool position is the forward kinematics there.
                tool = Some(total.tool);
            }
        }
        for (k, &j) in self.controlled.iter().enumerate() {
            self.q_cmd[j] = self.out[k].theta_p + self.out[k].theta_a;
        }
        self.tool = tool.unwrap_or_else(|| self.model.tool_position(&self.q_cmd));
        Ok(&self.out)
    }

    /// The commanded tool position at the last [`Self::at`] (m).
    pub fn tool_command(&self) -> Point3<f64> {
        self.tool
    }

    /// The constant added to each controlled joint's periodic force command (N m): the wall's
    /// preload in joint space.
    pub fn preload(&self) -> &[f64] {
        &self.preload
    }

    /// The controlled joints' commands of the last [`Self::at`].
    pub fn last(&self) -> &[Commands] {
        &self.out
    }

    /// The commands of the last [`Self::eval`] in the scenario's task units, one per axis of
    /// [`Self::task_space`] (none in joint units): `theta_*` the displacement (mm, the periodic
    /// one from the initial posture), `v_*` its rate (mm/s), `f_*` the force (N, the periodic
    /// one with the wall's preload).
    pub fn task_last(&self) -> &[Commands] {
        &self.task_out
    }

    /// The units the scenario states its commands in, for viewing joint signals in them.
    pub fn task_space(&self) -> TaskSpace {
        match &self.mapping {
            Mapping::Joint(_) => TaskSpace::Joint,
            Mapping::Arc { radius, .. } => TaskSpace::Arc {
                radius_m: *radius,
                theta0_rad: self.q0[self.controlled[0]],
            },
            Mapping::Tool { p0, .. } => TaskSpace::Tool { p0: *p0 },
        }
    }

    /// Metres (and newtons) per joint unit for the objectives: the arc radius for arc commands.
    pub fn arc_radius(&self) -> Option<f64> {
        match self.mapping {
            Mapping::Arc { radius, .. } => Some(radius),
            _ => None,
        }
    }
}

/// Distance of the tool0 origin from joint `j`'s axis at posture `q` (m).
pub fn tool_radius(model: &NominalModel, q: &[f64], j: usize) -> f64 {
    let jac = model.jacobian(q);
    // |ω × r| with |ω| = 1: the linear column of joint j is the tool's speed per rad/s.
    Vector3::new(jac[(0, j)], jac[(1, j)], jac[(2, j)]).norm()
}

/// The IK solution of a tool path, followed from tick to tick: the joint angles, the tool
/// position they reach and the linear Jacobian there (3 x controlled joints).
///
/// A tool path moves micrometres per 0.1 ms tick, so one Newton step from the last solution with
/// its Jacobian lands within the IK tolerance; it is accepted only when the forward kinematics
/// at the new angles confirm that (and no joint limit is crossed), otherwise the full damped
/// least-squares IK runs from the last solution. Either way the result is what
/// [`NominalModel::inverse_kinematics_position`] accepts, for one kinematics pass per tick.
#[derive(Debug, Clone)]
struct Track {
    q: Vec<f64>,
    tool: Point3<f64>,
    jacobian: DMatrix<f64>,
}

impl Track {
    fn new(model: &NominalModel, q0: &[f64], controlled: &[usize]) -> Self {
        let (tool, jac) = model.tool_pose_and_jacobian(q0);
        Self {
            q: q0.to_vec(),
            tool: Point3::from(tool.translation.vector),
            jacobian: DMatrix::from_fn(3, controlled.len(), |r, c| jac[(r, controlled[c])]),
        }
    }

    fn follow(
        &mut self,
        model: &NominalModel,
        controlled: &[usize],
        target: &Point3<f64>,
    ) -> Result<(), IkError> {
        let opts = IkOptions::default();
        let e = target - self.tool;
        if e.norm() <= opts.tolerance {
            return Ok(());
        }
        let dq = least_squares(&self.jacobian, &e);
        let mut q = self.q.clone();
        let joints = model.joints();
        let mut within = true;
        for (k, &j) in controlled.iter().enumerate() {
            q[j] += dq[k];
            within &= q[j] >= joints[j].lower && q[j] <= joints[j].upper;
        }
        let (mut tool, mut jac) = model.tool_pose_and_jacobian(&q);
        if !(within && (target.coords - tool.translation.vector).norm() <= opts.tolerance) {
            let (q_ik, _) = model
                .inverse_kinematics_position_and_jacobian(&self.q, target, controlled, &opts)?;
            q = q_ik;
            (tool, jac) = model.tool_pose_and_jacobian(&q);
        }
        self.q = q;
        self.tool = Point3::from(tool.translation.vector);
        for (c, &j) in controlled.iter().enumerate() {
            for r in 0..3 {
                self.jacobian[(r, c)] = jac[(r, j)];
            }
        }
        Ok(())
    }

    /// Becomes `other` (without allocating).
    fn copy_from(&mut self, other: &Track) {
        self.q.copy_from_slice(&other.q);
        self.tool = other.tool;
        self.jacobian.copy_from(&other.jacobian);
    }
}

/// The least-squares (and, with more joints than rows, minimum-norm) solution of `j x = rate`:
/// by Cholesky of the normal equations where they are well posed (every tick of a tool path),
/// by SVD at a singular posture.
fn least_squares(j: &DMatrix<f64>, rate: &Vector3<f64>) -> DVector<f64> {
    if j.ncols() == 3 {
        // Three joints (every shipped tool path): the same normal equations in fixed size,
        // without the heap.
        let j3 = Matrix3::from_fn(|r, c| j[(r, c)]);
        if let Some(x) = (j3 * j3.transpose())
            .cholesky()
            .map(|c| j3.transpose() * c.solve(rate))
            .filter(|x| x.iter().all(|v| v.is_finite()))
        {
            return DVector::from_column_slice(x.as_slice());
        }
    }
    let b = DVector::from_column_slice(rate.as_slice());
    let normal = if j.ncols() >= j.nrows() {
        // x = Jᵀ (J Jᵀ)⁻¹ b
        (j * j.transpose())
            .cholesky()
            .map(|c| j.transpose() * c.solve(&b))
    } else {
        // x = (Jᵀ J)⁻¹ Jᵀ b
        (j.transpose() * j)
            .cholesky()
            .map(|c| c.solve(&(j.transpose() * &b)))
    };
    normal
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .unwrap_or_else(|| {
            j.clone()
                .svd(true, true)
                .solve(&b, 1e-12)
                .unwrap_or_else(|_| DVector::zeros(j.ncols()))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::RobotDescription;

    fn model() -> (NominalModel, Vec<f64>) {
        let desc = RobotDescription::load(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"),
        )
        .unwrap();
        let q0 = desc.posture("b").unwrap().to_vec();
        (NominalModel::new(&desc).unwrap(), q0)
    }

    /// The commanded tool position of a tool path is the forward kinematics of the commanded
    /// angles θp + θa (it is taken from the tracked solution, not computed again), with and
    /// without an aperiodic displacement.
    #[test]
    fn the_tool_command_is_where_the_commanded_angles_put_the_tool() {
        let (m, q0) = model();
        let spec: CommandSpec = serde_json::from_value(serde_json::json!({
            "units": "task",
            "position_periodic": {
                "x": [{"amplitude": 50, "omega_rad_per_s": std::f64::consts::PI}],
                "y": [{"amplitude": 30, "omega_rad_per_s": std::f64::consts::PI, "phase_rad": 1.0}]
            },
            "position_aperiodic": {
                "z": [{"offset": 20, "amplitude": 20, "omega_rad_per_s": 0.7}]
            }
        }))
        .unwrap();
        let names: Vec<String> = m.joints().iter().map(|j| j.name.clone()).collect();
        let controlled = [0, 1, 2];
        let mut g = CommandGenerator::new(&spec, m.clone(), &q0, &controlled, &names, vec![0.0; 3])
            .unwrap();
        let mut worst: f64 = 0.0;
        let mut aperiodic_seen = false;
        for k in 0..2_000 {
            let t = k as f64 * 1e-3;
            let cmds = g.eval(t).unwrap().to_vec();
            let mut q = q0.clone();
            for (c, &j) in controlled.iter().enumerate() {
                q[j] = cmds[c].theta_p + cmds[c].theta_a;
                aperiodic_seen |= cmds[c].theta_a.abs() > 1e-3;
            }
            worst = worst.max((g.tool_command() - m.tool_position(&q)).norm());
        }
        assert!(aperiodic_seen, "the aperiodic path moved the joints");
        assert!(
            worst < 1e-12,
            "tool command off the commanded angles by {worst:e} m"
        );
    }

    /// A 50 mm circle at 0.5 Hz, one 0.1 ms tick at a time, then a 20 mm jump (which one
    /// Newton step cannot take): every tick the tool is on the target within the IK tolerance,
    /// and the Jacobian kept is the one at the angles reached.
    #[test]
    fn a_tracked_tool_path_stays_on_its_target() {
        let (m, q0) = model();
        let joints = [0, 1, 2];
        let mut track = Track::new(&m, &q0, &joints);
        let p0 = m.tool_position(&q0);
        let tol = IkOptions::default().tolerance;
        let w = std::f64::consts::PI;
        for k in 1..=20_000 {
            let t = k as f64 * 1e-4;
            let target = p0 + Vector3::new(0.05 * ((w * t).cos() - 1.0), 0.05 * (w * t).sin(), 0.0);
            track.follow(&m, &joints, &target).unwrap();
            let reached = m.tool_position(&track.q);
            assert!(
                (reached - target).norm() <= tol,
                "tick {k}: {:e} m",
                (reached - target).norm()
            );
        }
        let target = m.tool_position(&track.q) + Vector3::new(0.0, 0.0, 0.02);
        track.follow(&m, &joints, &target).unwrap();
        assert!((m.tool_position(&track.q) - target).norm() <= tol);
        let jac = m.jacobian(&track.q);
        for (c, &j) in joints.iter().enumerate() {
            for r in 0..3 {
                assert_eq!(track.jacobian[(r, c)], jac[(r, j)]);
            }
        }
        // Only the controlled joints move.
        assert_eq!(&track.q[3..], &q0[3..]);
    }
}
