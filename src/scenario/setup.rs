//! Builds a runnable setup from a scenario: the twin (truth), the nominal model and the
//! controllers (beliefs), the environment and the command generator.

use std::path::{Path, PathBuf};

use crate::contact::Environment;
use crate::control::{ControlType, Gains, JointControl, JointParams, NominalJoint, PasfParams};
use crate::robot::description::RobotDescription;
use crate::robot::model::NominalModel;
use crate::scenario::commands::CommandGenerator;
use crate::scenario::spec::Scenario;
use crate::scenario::{Profile, Realism, RealismSpec, ScenarioError, load};
use crate::twin::{ActuatorParams, FlexParams, Twin, TwinParams};

/// Table III's nominal inertias of the position column for joints 1-3 (kg m²).
const TABLE_III_POSITION_JN: [f64; 3] = [7.3, 0.86, 0.008];

/// Everything a run needs, built and checked.
pub struct Setup {
    /// The scenario as read, with defaults filled in (recorded as metadata).
    pub scenario: Scenario,
    pub scenario_path: PathBuf,
    pub description: RobotDescription,
    pub twin: Twin,
    /// The controller's nominal model (gravity for the RTOB).
    pub model: NominalModel,
    /// One controller per joint: the controlled ones run the scenario's control, the others
    /// hold the initial posture by position control.
    pub controllers: Vec<JointControl>,
    /// Indices of the controlled joints.
    pub controlled: Vec<usize>,
    pub commands: CommandGenerator,
    pub environment: Environment,
    /// Initial posture (rad).
    pub q0: Vec<f64>,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// The realism block, resolved: what the twin and the nominal model were built with.
    pub realism: Realism,
    /// Each joint controller's nominal joint (its beliefs: Jn, Ktn, friction), URDF order.
    pub nominal_joints: Vec<NominalJoint>,
    /// Each joint controller's gains as its controller was built with them (defaults and the
    /// hold's gains resolved; `jv` named `mv`, `g` as `g_dob` and `g_rtob`), URDF order: what
    /// everything downstream reads instead of the scenario's raw `control.gains`.
    pub joint_gains: Vec<crate::control::Gains>,
}

impl Setup {
    /// Reads and builds `path`; `duration` overrides the scenario's duration.
    pub fn from_file(path: &Path, duration: Option<f64>) -> Result<Self, ScenarioError> {
        Self::from_file_as(path, duration, None)
    }

    /// Reads and builds `path`; `duration` overrides the scenario's duration and `realism`
    /// replaces its whole `realism` block by the bare profile (its overrides dropped: `ideal`
    /// is then exactly the paper's ideal arm).
    pub fn from_file_as(
        path: &Path,
        duration: Option<f64>,
        realism: Option<Profile>,
    ) -> Result<Self, ScenarioError> {
        let mut scenario = load(path)?;
        if let Some(p) = realism {
            scenario.realism = RealismSpec::profile(p);
        }
        Self::build(scenario, path, duration)
    }

    /// Reads and builds `path`, or names every problem of it ([`Setup::build_all`]).
    pub fn check_file(path: &Path) -> Result<Self, Vec<ScenarioError>> {
        let scenario = load(path).map_err(|e| vec![e])?;
        Self::build_all(scenario, path, None)
    }

    /// Builds a parsed scenario (`path` locates the URDF and names the file in errors); the
    /// first problem is the error.
    pub fn build(
        scenario: Scenario,
        path: &Path,
        duration: Option<f64>,
    ) -> Result<Self, ScenarioError> {
        Self::build_all(scenario, path, duration).map_err(|mut all| all.remove(0))
    }

    /// Builds a parsed scenario, or names every problem it can find, each field once: the
    /// checks of independent fields all run (durations, scales, every joint's gains, the
    /// realism block, events, verdict, record); a problem that leaves nothing to check after
    /// it (an unreadable robot, an unknown joint, a wrong number of values) ends the list.
    pub fn build_all(
        scenario: Scenario,
        path: &Path,
        duration: Option<f64>,
    ) -> Result<Self, Vec<ScenarioError>> {
        let mut errs = Vec::new();
        let built = Self::build_checked(scenario, path, duration, &mut errs);
        if let Err(e) = built.as_ref() {
            errs.push(e.clone());
        }
        // One line per field: the first reason found for it.
        let mut seen = std::collections::HashSet::new();
        errs.retain(|e| seen.insert(e.field.clone()));
        match built {
            Ok(s) if errs.is_empty() => Ok(s),
            _ => Err(errs),
        }
    }

    fn build_checked(
        scenario: Scenario,
        path: &Path,
        duration: Option<f64>,
        errs: &mut Vec<ScenarioError>,
    ) -> Result<Self, ScenarioError> {
        let err = |field: &str, reason: String| ScenarioError::new(path, field, reason);
        let s = &scenario;
        let duration_s = duration.unwrap_or(s.duration_s);
        if !(duration_s > 0.0 && duration_s.is_finite()) {
            errs.push(err(
                "duration_s",
                format!("{duration_s} s must be a positive number"),
            ));
        }
        if !(s.ts_s > 0.0 && s.ts_s <= 0.01) {
            errs.push(err("ts_s", format!("{} s must be in (0, 0.01]", s.ts_s)));
        }
        if s.name.trim().is_empty() || s.name.contains(['/', '\\']) {
            errs.push(err("name", "must be a non-empty file name".into()));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let urdf = dir.join(&s.robot);
        let description = RobotDescription::load(&urdf).map_err(|e| err("robot", e.to_string()))?;
        // The controller's beliefs (built first: a description it cannot model is the robot's
        // problem, before any other field is looked at).
        let mut model = NominalModel::new(&description).map_err(|e| err("robot", e.to_string()))?;
        let n = description.dof();
        let q0 = description
            .posture(&s.posture)
            .map_err(|e| err("posture", e))?
            .to_vec();
        let names: Vec<String> = description.joints.iter().map(|j| j.name.clone()).collect();

        let gears: Vec<Option<(f64, f64)>> = description
            .joints
            .iter()
            .map(|j| {
                j.motor
                    .gear_stiffness
                    .map(|k| (k, j.motor.gear_damping.unwrap_or(0.0)))
            })
            .collect();
        let realism = s.realism.resolve(&gears).unwrap_or_else(|e| {
            // Go on with the ideal arm, to check the rest.
            errs.push(err(&e.path, e.reason));
            RealismSpec::profile(Profile::Ideal)
                .resolve(&gears)
                .expect("the ideal profile resolves")
        });

        // Link-side inertia of each joint at the initial posture, without the rotor (the
        // robot files' values: the check of a flexible gear's stiffness below).
        let nominal_diag_links: Vec<f64> = model
            .mass_matrix_diagonal(&q0)
            .iter()
            .enumerate()
            .map(|(i, d)| d - model.armature(i))
            .collect();
        // The twin's truth.
        let mut params = TwinParams::from_description(&description);
        params.ts = s.ts_s;
        params.solver_iterations = s.twin.solver_iterations;
        params.actuator = ActuatorParams {
            delay_ticks: realism.delay_ticks,
            amplifier_bandwidth_hz: realism.amplifier_bandwidth_hz,
        };
        for (field, v) in [
            ("twin.torque_constant_scale", s.twin.torque_constant_scale),
            ("twin.friction_scale", s.twin.friction_scale),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                errs.push(err(field, format!("{v} must be > 0")));
            }
        }
        for (i, j) in params.joints.iter_mut().enumerate() {
            j.motor.torque_constant *= s.twin.torque_constant_scale;
            j.viscous_friction *= s.twin.friction_scale;
            j.coulomb_friction *= s.twin.friction_scale;
            j.breakaway_friction = j.coulomb_friction * realism.breakaway_ratio;
            j.stribeck_velocity = realism.stribeck_velocity;
            j.quantization = realism.quantization;
            if let Some(counts) = realism.encoder_counts {
                j.encoder_counts = counts;
            }
            j.flex = realism.flexibility[i]
                .map(|(stiffness, damping)| FlexParams { stiffness, damping });
            if let Some(f) = j.flex {
                // The link side meets the spring explicitly: keep ts·√(k/J_l) small.
                let jl = nominal_diag_links[i];
                let x = s.ts_s * (f.stiffness / jl).sqrt();
                if x > 0.5 {
                    errs.push(err(
                        &format!("realism.flexibility.stiffness_n_m_per_rad[{i}]"),
                        format!(
                            "{} N m/rad on a link of {jl:.3e} kg m² gives ts·√(k/J) = {x:.2}: \
                             at most 0.5 is integrated accurately",
                            f.stiffness
                        ),
                    ));
                }
            }
        }
        let mut twin = Twin::new(&description, params, &q0).map_err(|e| match e {
            crate::twin::TwinError::Invalid { field, reason } => err(&field, reason),
        })?;

        // The controller's beliefs, adjusted.
        for (field, v) in [
            ("nominal.mass_scale", s.nominal.mass_scale),
            ("nominal.friction_scale", s.nominal.friction_scale),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                errs.push(err(field, format!("{v} must be >= 0")));
            }
        }
        model.scale_masses(s.nominal.mass_scale);

        let c = &s.control;
        if c.joints.is_empty() {
            return Err(err("control.joints", "at least one joint".into()));
        }
        let mut controlled = Vec::new();
        for (k, name) in c.joints.iter().enumerate() {
            let j = names.iter().position(|x| x == name).ok_or_else(|| {
                err(
                    &format!("control.joints[{k}]"),
                    format!(
                        "'{name}' is not a joint of {} (joints: {})",
                        description.name,
                        names.join(", ")
                    ),
                )
            })?;
            if controlled.contains(&j) {
                return Err(err(
                    &format!("control.joints[{k}]"),
                    format!("'{name}' is listed twice"),
                ));
            }
            controlled.push(j);
        }
        let m = controlled.len();
        let g = &c.gains;
        let per_joint =
            |field: &str, v: &Vec<f64>, required: bool| -> Result<Vec<f64>, ScenarioError> {
                match v.len() {
                    0 if !required => Ok(vec![0.0; m]),
                    len if len == m => Ok(v.clone()),
                    len => Err(err(
                        &format!("control.gains.{field}"),
                        format!("{len} values for {m} controlled joints"),
                    )),
                }
            };
        let (jn, gc) = (per_joint("jn", &g.jn, true)?, per_joint("g", &g.g, true)?);
        let (ki, kd, kf) = (
            per_joint("ki", &g.ki, false)?,
            per_joint("kd", &g.kd, false)?,
            per_joint("kf", &g.kf, false)?,
        );
        let (jv, dv, kv) = (
            per_joint("jv", &g.jv, false)?,
            per_joint("dv", &g.dv, false)?,
            per_joint("kv", &g.kv, false)?,
        );
        let ktn: Vec<f64> = match &s.nominal.ktn {
            None => controlled
                .iter()
                .map(|&j| description.joints[j].motor.torque_constant)
                .collect(),
            Some(v) if v.len() == m => v.clone(),
            Some(v) => {
                return Err(err(
                    "nominal.ktn",
                    format!("{} values for {m} controlled joints", v.len()),
                ));
            }
        };
        let diag = model.mass_matrix_diagonal(&q0);
        // The realism block's mass errors reach the gravity model; the nominal inertias (above
        // and the gains' Jn) carry the inertia error instead, not both.
        for (i, e) in realism.mass_error.iter().enumerate() {
            model.set_link_mass(i + 1, model.link_mass(i + 1) * (1.0 + e));
        }
        let hold_jn: Vec<f64> = match &c.hold.jn {
            Some(v) if v.len() == n => v.clone(),
            Some(v) => {
                return Err(err(
                    "control.hold.jn",
                    format!("{} values for {n} joints", v.len()),
                ));
            }
            None => (0..n)
                .map(|j| TABLE_III_POSITION_JN.get(j).copied().unwrap_or(diag[j]))
                .collect(),
        };
        // The model errors of the realism block, on top of the nominal values above.
        let nominal_joint = |j: usize, jn: f64, ktn: f64| {
            let d = &description.joints[j];
            let friction = s.nominal.friction_scale * (1.0 + realism.friction_error[j]);
            NominalJoint {
                jn: jn * (1.0 + realism.inertia_error[j]),
                ktn: ktn * (1.0 + realism.torque_constant_error[j]),
                gear_ratio: d.motor.gear_ratio,
                current_limit: d.motor.current_limit,
                coulomb: d.coulomb_friction * friction,
                viscous: d.viscous_friction * friction,
                v_eps: crate::control::rtob::DEFAULT_V_EPS,
            }
        };
        let mut controllers = Vec::with_capacity(n);
        let mut nominal_joints = Vec::with_capacity(n);
        let mut joint_gains = Vec::with_capacity(n);
        for j in 0..n {
            let (params, field) = match controlled.iter().position(|&x| x == j) {
                Some(k) => (
                    JointParams {
                        ts: s.ts_s,
                        control: c.control_type,
                        nominal: nominal_joint(j, jn[k], ktn[k]),
                        gains: Gains {
                            g_dob: gc[k],
                            g_rtob: gc[k],
                            g_pd: g.g_pd,
                            ki: ki[k],
                            kd: kd[k],
                            kf: kf[k],
                            mv: jv[k],
                            dv: dv[k],
                            kv: kv[k],
                        },
                        pasf: c.pasf.clone(),
                    },
                    format!("control ({})", names[j]),
                ),
                None => (
                    JointParams {
                        ts: s.ts_s,
                        control: ControlType::Position,
                        nominal: nominal_joint(
                            j,
                            hold_jn[j],
                            description.joints[j].motor.torque_constant,
                        ),
                        gains: Gains {
                            g_dob: c.hold.g,
                            g_rtob: c.hold.g,
                            g_pd: g.g_pd,
                            ki: c.hold.ki,
                            kd: c.hold.kd,
                            kf: 0.0,
                            mv: 0.0,
                            dv: 0.0,
                            kv: 0.0,
                        },
                        pasf: PasfParams { ..c.pasf.clone() },
                    },
                    format!("control.hold ({})", names[j]),
                ),
            };
            nominal_joints.push(params.nominal.clone());
            joint_gains.push(params.gains.clone());
            let held = !controlled.contains(&j);
            let named = |e: crate::control::ControlError| {
                let p = e.param().to_string();
                let field = if p.starts_with("pasf.") {
                    format!("control.{p}")
                } else {
                    format!("{field}.{p}")
                };
                err(&field, e.reason())
            };
            let problems = JointControl::check(&params);
            if !problems.is_empty() {
                errs.extend(problems.into_iter().map(named));
                continue;
            }
            match JointControl::new(&params)
                .and_then(|c| if held { c.without_separation() } else { Ok(c) })
            {
                Ok(ctrl) => controllers.push(ctrl),
                Err(e) => errs.push(named(e)),
            }
        }

        for (k, w) in s.events_s.iter().enumerate() {
            if !(w[0] < w[1]) {
                errs.push(err(
                    &format!("events_s[{k}]"),
                    "from must be before until".into(),
                ));
            }
        }
        let v = &s.verdict;
        if !(v.threshold > 0.0 && v.threshold <= 1.0) {
            errs.push(err(
                "verdict.threshold",
                format!("{} must be in (0, 1]", v.threshold),
            ));
        }
        let objective_names =
            crate::control::objectives::objective_names(c.control_type, &c.joints);
        for (k, b) in v.objectives.iter().enumerate() {
            if !(b.threshold > 0.0 && b.threshold <= 1.0) {
                errs.push(err(
                    &format!("verdict.objectives[{k}].threshold"),
                    format!("{} must be in (0, 1]", b.threshold),
                ));
            }
            if !objective_names.iter().any(|n| n.starts_with(&b.objective))
                || b.objective.is_empty()
            {
                errs.push(err(
                    &format!("verdict.objectives[{k}].objective"),
                    format!(
                        "'{}' names no objective of this scenario ({})",
                        b.objective,
                        objective_names.join(", ")
                    ),
                ));
            }
            if let Some(w) = &b.window
                && w != "steady"
                && w != "event"
            {
                errs.push(err(
                    &format!("verdict.objectives[{k}].window"),
                    format!("'{w}' must be \"steady\" or \"event\""),
                ));
            }
        }
        if !(s.record.tf_rate_hz >= 100.0 && s.record.tf_rate_hz <= 1.0 / s.ts_s) {
            errs.push(err(
                "record.tf_rate_hz",
                format!(
                    "{} Hz must be in [100, {}]",
                    s.record.tf_rate_hz,
                    1.0 / s.ts_s
                ),
            ));
        }
        // The environment.
        let environment = Environment::build(
            &mut twin,
            &description,
            s.wall.clone(),
            s.operator.clone(),
            s.safety,
        )
        .map_err(|e| match e {
            crate::contact::ContactError::Invalid { field, reason } => err(&field, reason),
        })?;
        let preload: Vec<f64> = controlled
            .iter()
            .map(|&j| match (&s.wall, environment.wall()) {
                (Some(w), Some(wall)) if w.joint == names[j] => w.preload_n * wall.radius,
                _ => 0.0,
            })
            .collect();
        let commands = CommandGenerator::new(
            &s.commands,
            model.clone(),
            &q0,
            &controlled,
            &names,
            preload,
        )
        .map_err(|e| err(e.field(), e.to_string()))?;
        Ok(Self {
            scenario,
            scenario_path: path.to_path_buf(),
            description,
            twin,
            model,
            controllers,
            controlled,
            commands,
            environment,
            q0,
            duration_s,
            realism,
            nominal_joints,
            joint_gains,
        })
    }
}
