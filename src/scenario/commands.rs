//! The command generator: the scenario's commands, evaluated each tick and mapped to joint
//! space along the commanded path (control.md, "Task units") with the nominal model, never at
//! the measured posture.

use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::control::Commands;
use crate::robot::model::{IkOptions, NominalModel};
use crate::scenario::spec::{CommandSpec, Units};
use crate::scenario::wave::{self, Wave};

/// The four command channels of one key.
#[derive(Debug, Clone, Default)]
struct Channels {
    position_p: Vec<Wave>,
    position_a: Vec<Wave>,
    force_p: Vec<Wave>,
    force_a: Vec<Wave>,
}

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
        q_p: Vec<f64>,
        q_t: Vec<f64>,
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
    ) -> Result<Self, (String, String)> {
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
                    return Err((
                        field,
                        format!(
                            "not a key of these commands (expected one of {})",
                            allowed.join(", ")
                        ),
                    ));
                }
                uses_arc |= key == "arc";
                uses_xyz |= AXES.contains(&key.as_str());
                for (i, w) in waves.iter().enumerate() {
                    w.validate(&format!("{field}[{i}]"))
                        .map_err(|e| (field.clone(), e))?;
                }
            }
        }
        if uses_arc && uses_xyz {
            return Err((
                "commands".into(),
                "use either `arc` or `x`/`y`/`z`, not both".into(),
            ));
        }
        let mapping = match spec.units {
            Units::Joint => {
                Mapping::Joint(controlled_names.iter().map(|k| channels(spec, k)).collect())
            }
            Units::Task if uses_arc || (controlled.len() == 1 && !uses_xyz) => {
                let j = controlled[0];
                let radius = tool_radius(&model, q0, j);
                if radius < 1e-3 {
                    return Err((
                        "commands.units".into(),
                        "the tool lies on the joint's axis: no arc to command along".into(),
                    ));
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
                q_p: q0.to_vec(),
                q_t: q0.to_vec(),
            },
        };
        let tool = model.tool_position(q0);
        let mut g = Self {
            mapping,
            model,
            q0: q0.to_vec(),
            controlled: controlled.to_vec(),
            preload,
            out: vec![Commands::default(); controlled.len()],
            q_cmd: q0.to_vec(),
            tool,
        };
        g.at(0.0).map_err(|e| ("commands".to_string(), e))?;
        Ok(g)
    }

    /// Commands at time `t` (s), one per controlled joint; the commanded tool position is
    /// [`Self::tool_command`]. An error when the tool path leaves the reachable space.
    pub fn at(&mut self, t: f64) -> Result<&[Commands], String> {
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
            }
            Mapping::Tool { axes, p0, q_p, q_t } => {
                let v = |f: &dyn Fn(&Channels) -> f64| {
                    Vector3::new(f(&axes[0]), f(&axes[1]), f(&axes[2]))
                };
                let dp_p = v(&|c| wave::value(&c.position_p, t)) * 1e-3;
                let dp_a = v(&|c| wave::value(&c.position_a, t)) * 1e-3;
                let rate_p = v(&|c| wave::rate(&c.position_p, t)) * 1e-3;
                let rate_a = v(&|c| wave::rate(&c.position_a, t)) * 1e-3;
                let f_p = v(&|c| wave::value(&c.force_p, t));
                let f_a = v(&|c| wave::value(&c.force_a, t));
                let target_p = *p0 + dp_p;
                let target_t = target_p + dp_a;
                let opts = IkOptions::default();
                let ik = |seed: &[f64], target| {
                    self.model
                        .inverse_kinematics_position_and_jacobian(
                            seed,
                            &target,
                            &self.controlled,
                            &opts,
                        )
                        .map_err(|e| format!("tool path at t = {t:.4} s: {e}"))
                };
                let (qp, jac_p) = ik(q_p, target_p)?;
                // Without an aperiodic displacement the total path is the periodic one.
                let (qt, jac_t) = if dp_a == Vector3::zeros() {
                    (qp.clone(), jac_p.clone())
                } else {
                    ik(q_t, target_t)?
                };
                *q_p = qp;
                *q_t = qt;
                let columns = |jac: &DMatrix<f64>| {
                    DMatrix::from_fn(3, self.controlled.len(), |r, c| {
                        jac[(r, self.controlled[c])]
                    })
                };
                let (jp, jt) = (columns(&jac_p), columns(&jac_t));
                let vp = least_squares(&jp, &rate_p);
                let vt = least_squares(&jt, &(rate_p + rate_a));
                let tp = jp.transpose() * DVector::from_column_slice(f_p.as_slice());
                let ta = jt.transpose() * DVector::from_column_slice(f_a.as_slice());
                for (k, &j) in self.controlled.iter().enumerate() {
                    self.out[k] = Commands {
                        theta_p: q_p[j],
                        theta_a: q_t[j] - q_p[j],
                        v_p: vp[k],
                        v_a: vt[k] - vp[k],
                        f_p: self.preload[k] + tp[k],
                        f_a: ta[k],
                    };
                }
            }
        }
        for (k, &j) in self.controlled.iter().enumerate() {
            self.q_cmd[j] = self.out[k].theta_p + self.out[k].theta_a;
        }
        self.tool = self.model.tool_position(&self.q_cmd);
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

    /// Metres (and newtons) per joint unit for the objectives: the arc radius for arc commands.
    pub fn arc_radius(&self) -> Option<f64> {
        match self.mapping {
            Mapping::Arc { radius, .. } => Some(radius),
            _ => None,
        }
    }
}

/// The position rows of the Jacobian, columns of the controlled joints.

/// Distance of the tool0 origin from joint `j`'s axis at posture `q` (m).
pub fn tool_radius(model: &NominalModel, q: &[f64], j: usize) -> f64 {
    let jac = model.jacobian(q);
    // |ω × r| with |ω| = 1: the linear column of joint j is the tool's speed per rad/s.
    Vector3::new(jac[(0, j)], jac[(1, j)], jac[(2, j)]).norm()
}

/// The least-squares (and, with more joints than rows, minimum-norm) solution of `j x = rate`:
/// by Cholesky of the normal equations where they are well posed (every tick of a tool path),
/// by SVD at a singular posture.
fn least_squares(j: &DMatrix<f64>, rate: &Vector3<f64>) -> DVector<f64> {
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
