//! Builds a runnable setup from a scenario, one block at a time: the run's own fields, the
//! robot, the realism block, the twin (truth), the nominal model and each joint's resolved
//! configuration (beliefs and gains, every default, profile and override applied once), the
//! controllers, the verdict and recording fields, the environment and the commands.
//!
//! Each block reads the raw [`Scenario`] once; everything downstream (the tick's stages, the
//! objectives, `analyze`, sweeps) reads what the block built, never the raw spec again.

use std::collections::HashSet;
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

/// Everything a run needs, built and checked. Built only by [`Setup::build_all`] (and the
/// functions that call it), and read-only afterwards: what was validated is what runs.
pub struct Setup {
    pub(crate) scenario: Scenario,
    pub(crate) scenario_path: PathBuf,
    pub(crate) description: RobotDescription,
    pub(crate) twin: Twin,
    pub(crate) model: NominalModel,
    pub(crate) controllers: Vec<JointControl>,
    pub(crate) controlled: Vec<usize>,
    pub(crate) commands: CommandGenerator,
    pub(crate) environment: Environment,
    pub(crate) q0: Vec<f64>,
    pub(crate) duration_s: f64,
    pub(crate) realism: Realism,
    pub(crate) joint_params: Vec<JointParams>,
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
        let mut b = Problems {
            path,
            all: Vec::new(),
        };
        let built = assemble(scenario, duration, &mut b);
        let mut errs = b.all;
        if let Err(e) = built.as_ref() {
            errs.push(e.clone());
        }
        // One line per field: the first reason found for it.
        let mut seen = HashSet::new();
        errs.retain(|e| seen.insert(e.field.clone()));
        match built {
            Ok(s) if errs.is_empty() => Ok(s),
            _ => Err(errs),
        }
    }

    /// The scenario as read, with defaults filled in (recorded as metadata).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The scenario file it was read from (names the file in later errors).
    pub fn scenario_path(&self) -> &Path {
        &self.scenario_path
    }

    /// The robot as its files describe it (URDF and drive data).
    pub fn description(&self) -> &RobotDescription {
        &self.description
    }

    /// The twin (the truth), at its initial state until the run steps it.
    pub fn twin(&self) -> &Twin {
        &self.twin
    }

    /// The controller's nominal model (gravity for the RTOB, kinematics for the commands),
    /// with the scenario's and the realism block's mass errors.
    pub fn model(&self) -> &NominalModel {
        &self.model
    }

    /// One controller per joint, URDF order: the controlled ones run the scenario's control,
    /// the others hold the initial posture by position control. A [`crate::sim::Sim`] built
    /// from this setup moves them into its built-in controller ([`crate::sim::JointLaws`]):
    /// empty from then on.
    pub fn controllers(&self) -> &[JointControl] {
        &self.controllers
    }

    /// Indices (URDF order) of the controlled joints, in the order of `control.joints`.
    pub fn controlled(&self) -> &[usize] {
        &self.controlled
    }

    /// The command generator of the controlled joints.
    pub fn commands(&self) -> &CommandGenerator {
        &self.commands
    }

    /// The wall, the operator and the safety monitor, as placed against the arm.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// Initial posture (rad), URDF order.
    pub fn q0(&self) -> &[f64] {
        &self.q0
    }

    /// Simulated duration (s): the scenario's, or the override it was built with.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The realism block, resolved: what the twin and the nominal model were built with.
    pub fn realism(&self) -> &Realism {
        &self.realism
    }

    /// Each joint controller's resolved configuration, URDF order: its nominal joint (beliefs:
    /// Jn, Ktn, friction, with the realism block's errors), its gains (defaults and the hold's
    /// gains resolved; `jv` named `mv`, `g` as `g_dob` and `g_rtob`) and its PASF. What
    /// everything downstream reads instead of the scenario's raw `control.gains`.
    pub fn joint_params(&self) -> &[JointParams] {
        &self.joint_params
    }
}

/// The problems found so far in one scenario file: the checks of independent fields push here
/// and go on; a block that cannot go on returns its error instead.
struct Problems<'a> {
    path: &'a Path,
    all: Vec<ScenarioError>,
}

impl Problems<'_> {
    fn err(&self, field: &str, reason: String) -> ScenarioError {
        ScenarioError::new(self.path, field, reason)
    }

    fn push(&mut self, field: &str, reason: String) {
        self.all.push(ScenarioError::new(self.path, field, reason));
    }
}

/// The blocks in order: each reads the raw scenario once and hands what it built on.
fn assemble(
    scenario: Scenario,
    duration: Option<f64>,
    b: &mut Problems<'_>,
) -> Result<Setup, ScenarioError> {
    let s = &scenario;
    let duration_s = check_run(s, duration, b);
    let robot = load_robot(s, b)?;
    let realism = resolve_realism(s, &robot.description, b);
    let mut twin = build_twin(s, &robot, &realism, b)?;
    let mut model = robot.model.clone();
    check_nominal_scales(s, b);
    model.scale_masses(s.nominal.mass_scale);
    let controlled = controlled_joints(s, &robot, b)?;
    // Inertias of the hold's default Jn: the scaled model, before the realism block's mass
    // errors (those reach the gravity model; the nominal inertias carry the inertia error).
    let diag = model.mass_matrix_diagonal(&robot.q0);
    for (i, e) in realism.mass_error.iter().enumerate() {
        model.set_link_mass(i + 1, model.link_mass(i + 1) * (1.0 + e));
    }
    let joint_params = resolve_joints(s, &robot, &realism, &controlled, &diag, b)?;
    let controllers = build_controllers(&robot.description, &joint_params, &controlled, b);
    check_events(s, b);
    check_verdict(s, b);
    check_record(s, b);
    let environment = build_environment(s, &mut twin, &robot.description, b)?;
    let commands = build_commands(s, &robot, &model, &controlled, &environment, b)?;
    let RobotBlock {
        description, q0, ..
    } = robot;
    Ok(Setup {
        scenario_path: b.path.to_path_buf(),
        scenario,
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
        joint_params,
    })
}

/// The run's own fields: duration (with its override), sample time, name.
fn check_run(s: &Scenario, duration: Option<f64>, b: &mut Problems<'_>) -> f64 {
    let duration_s = duration.unwrap_or(s.duration_s);
    if !(duration_s > 0.0 && duration_s.is_finite()) {
        b.push(
            "duration_s",
            format!("{duration_s} s must be a positive number"),
        );
    }
    if !(s.ts_s > 0.0 && s.ts_s <= 0.01) {
        b.push("ts_s", format!("{} s must be in (0, 0.01]", s.ts_s));
    }
    if s.name.trim().is_empty() || s.name.contains(['/', '\\']) {
        b.push("name", "must be a non-empty file name".into());
    }
    duration_s
}

/// The robot files, their nominal model and the initial posture.
struct RobotBlock {
    description: RobotDescription,
    /// The nominal model as the robot files give it (no scenario scales or errors yet).
    model: NominalModel,
    q0: Vec<f64>,
    names: Vec<String>,
}

/// Reads the robot (relative to the scenario file) and its posture. The controller's beliefs
/// are built first: a description it cannot model is the robot's problem, before any other
/// field is looked at.
fn load_robot(s: &Scenario, b: &Problems<'_>) -> Result<RobotBlock, ScenarioError> {
    let dir = b.path.parent().unwrap_or(Path::new("."));
    let description =
        RobotDescription::load(dir.join(&s.robot)).map_err(|e| b.err("robot", e.to_string()))?;
    let model = NominalModel::new(&description).map_err(|e| b.err("robot", e.to_string()))?;
    let q0 = description
        .posture(&s.posture)
        .map_err(|e| b.err("posture", e.to_string()))?
        .to_vec();
    let names = description.joints.iter().map(|j| j.name.clone()).collect();
    Ok(RobotBlock {
        description,
        model,
        q0,
        names,
    })
}

/// The realism block against the robot's gears; a bad block is reported and the rest is
/// checked with the ideal arm.
fn resolve_realism(s: &Scenario, description: &RobotDescription, b: &mut Problems<'_>) -> Realism {
    let gears: Vec<Option<(f64, f64)>> = description
        .joints
        .iter()
        .map(|j| {
            j.motor
                .gear_stiffness
                .map(|k| (k, j.motor.gear_damping.unwrap_or(0.0)))
        })
        .collect();
    let limits: Vec<f64> = (description.joints.iter())
        .map(|j| j.motor.current_limit)
        .collect();
    s.realism.resolve(&gears, &limits).unwrap_or_else(|e| {
        b.push(&e.path, e.reason);
        RealismSpec::profile(Profile::Ideal)
            .resolve(&gears, &limits)
            .expect("the ideal profile resolves")
    })
}

/// The twin's truth: the robot files' parameters, the scenario's `twin` scales and the realism
/// block's actuator, friction, encoder and gear.
fn build_twin(
    s: &Scenario,
    robot: &RobotBlock,
    realism: &Realism,
    b: &mut Problems<'_>,
) -> Result<Twin, ScenarioError> {
    let model = &robot.model;
    // Link-side inertia of each joint at the initial posture, without the rotor (the robot
    // files' values: the check of a flexible gear's stiffness below).
    let links: Vec<f64> = model
        .mass_matrix_diagonal(&robot.q0)
        .iter()
        .enumerate()
        .map(|(i, d)| d - model.armature(i))
        .collect();
    let mut params = TwinParams::from_description(&robot.description);
    params.ts = s.ts_s;
    params.solver_iterations = s.twin.solver_iterations;
    params.noise_seed = realism.noise_seed;
    params.actuator = ActuatorParams {
        delay_ticks: realism.delay_ticks,
        amplifier_bandwidth_hz: realism.amplifier_bandwidth_hz,
    };
    // A cutoff is checked against ts even where no joint is noisy.
    let cutoffs = [
        (
            "encoder_noise",
            s.realism.encoder_noise.as_ref().and_then(|e| e.cutoff_hz),
        ),
        (
            "current_noise",
            s.realism.current_noise.as_ref().and_then(|c| c.cutoff_hz),
        ),
    ];
    let cutoff_ok = cutoffs.map(|(key, cutoff_hz)| {
        let noise = crate::twin::NoiseParams {
            level: 0.0,
            cutoff_hz,
        };
        let check = noise.check_cutoff(s.ts_s);
        if let Err(reason) = &check {
            b.push(&format!("realism.{key}.cutoff_hz"), reason.clone());
        }
        check.is_ok()
    });
    for (field, v) in [
        ("twin.torque_constant_scale", s.twin.torque_constant_scale),
        ("twin.friction_scale", s.twin.friction_scale),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            b.push(field, format!("{v} must be > 0"));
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
        j.flex =
            realism.flexibility[i].map(|(stiffness, damping)| FlexParams { stiffness, damping });
        // (A refused cutoff is reported above, not again by the twin.)
        j.encoder_noise = realism.encoder_noise[i].filter(|_| cutoff_ok[0]);
        j.current_noise = realism.current_noise[i].filter(|_| cutoff_ok[1]);
        if let Some(f) = j.flex {
            // The link side meets the spring explicitly: keep ts·√(k/J_l) small.
            let jl = links[i];
            let x = s.ts_s * (f.stiffness / jl).sqrt();
            if x > 0.5 {
                b.push(
                    &format!("realism.flexibility.stiffness_n_m_per_rad[{i}]"),
                    format!(
                        "{} N m/rad on a link of {jl:.3e} kg m² gives ts·√(k/J) = {x:.2}: \
                         at most 0.5 is integrated accurately",
                        f.stiffness
                    ),
                );
            }
        }
    }
    Twin::new(&robot.description, params, &robot.q0).map_err(|e| match e {
        crate::twin::TwinError::Invalid { field, reason } => b.err(&field, reason),
    })
}

/// The scenario's scales of the controller's beliefs.
fn check_nominal_scales(s: &Scenario, b: &mut Problems<'_>) {
    for (field, v) in [
        ("nominal.mass_scale", s.nominal.mass_scale),
        ("nominal.friction_scale", s.nominal.friction_scale),
    ] {
        if !(v >= 0.0 && v.is_finite()) {
            b.push(field, format!("{v} must be >= 0"));
        }
    }
}

/// `control.joints` as indices of the robot's joints, each once.
fn controlled_joints(
    s: &Scenario,
    robot: &RobotBlock,
    b: &Problems<'_>,
) -> Result<Vec<usize>, ScenarioError> {
    let joints = &s.control.joints;
    if joints.is_empty() {
        return Err(b.err("control.joints", "at least one joint".into()));
    }
    let (description, names) = (&robot.description, &robot.names);
    let mut controlled = Vec::new();
    for (k, name) in joints.iter().enumerate() {
        let j = names.iter().position(|x| x == name).ok_or_else(|| {
            b.err(
                &format!("control.joints[{k}]"),
                format!(
                    "'{name}' is not a joint of {} (joints: {})",
                    description.name,
                    names.join(", ")
                ),
            )
        })?;
        if controlled.contains(&j) {
            return Err(b.err(
                &format!("control.joints[{k}]"),
                format!("'{name}' is listed twice"),
            ));
        }
        controlled.push(j);
    }
    Ok(controlled)
}

/// Each joint's controller configuration, URDF order: the scenario's control and gains for
/// the controlled joints, position control with `control.hold` for the others; the nominal
/// values with the realism block's model errors on top.
fn resolve_joints(
    s: &Scenario,
    robot: &RobotBlock,
    realism: &Realism,
    controlled: &[usize],
    diag: &[f64],
    b: &Problems<'_>,
) -> Result<Vec<JointParams>, ScenarioError> {
    let description = &robot.description;
    let (c, g) = (&s.control, &s.control.gains);
    let (n, m) = (description.dof(), controlled.len());
    let per_joint = |field: &str, v: &Vec<f64>, required: bool| match v.len() {
        0 if !required => Ok(vec![0.0; m]),
        len if len == m => Ok(v.clone()),
        len => Err(b.err(
            &format!("control.gains.{field}"),
            format!("{len} values for {m} controlled joints"),
        )),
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
            return Err(b.err(
                "nominal.ktn",
                format!("{} values for {m} controlled joints", v.len()),
            ));
        }
    };
    let hold_jn: Vec<f64> = match &c.hold.jn {
        Some(v) if v.len() == n => v.clone(),
        Some(v) => {
            return Err(b.err(
                "control.hold.jn",
                format!("{} values for {n} joints", v.len()),
            ));
        }
        None => (0..n)
            .map(|j| TABLE_III_POSITION_JN.get(j).copied().unwrap_or(diag[j]))
            .collect(),
    };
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
    Ok((0..n)
        .map(|j| match controlled.iter().position(|&x| x == j) {
            Some(k) => JointParams {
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
            None => JointParams {
                ts: s.ts_s,
                control: ControlType::Position,
                nominal: nominal_joint(j, hold_jn[j], description.joints[j].motor.torque_constant),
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
        })
        .collect())
}

/// One controller per joint from its resolved configuration; every joint's problems are
/// reported, under `control` (`control.hold` for a held joint) and the joint's name.
fn build_controllers(
    description: &RobotDescription,
    joint_params: &[JointParams],
    controlled: &[usize],
    b: &mut Problems<'_>,
) -> Vec<JointControl> {
    let mut controllers = Vec::with_capacity(joint_params.len());
    for (j, params) in joint_params.iter().enumerate() {
        let held = !controlled.contains(&j);
        let block = if held { "control.hold" } else { "control" };
        let field = format!("{block} ({})", description.joints[j].name);
        let path = b.path;
        let named = |e: crate::control::ControlError| {
            let p = e.param().to_string();
            let field = if p.starts_with("pasf.") {
                format!("control.{p}")
            } else {
                format!("{field}.{p}")
            };
            ScenarioError::new(path, field, e.reason())
        };
        let problems = JointControl::check(params);
        if !problems.is_empty() {
            b.all.extend(problems.into_iter().map(named));
            continue;
        }
        match JointControl::new(params)
            .and_then(|c| if held { c.without_separation() } else { Ok(c) })
        {
            Ok(ctrl) => controllers.push(ctrl),
            Err(e) => b.all.push(named(e)),
        }
    }
    controllers
}

/// `events_s`: each window's start before its end.
fn check_events(s: &Scenario, b: &mut Problems<'_>) {
    for (k, w) in s.events_s.iter().enumerate() {
        if !(w[0] < w[1]) {
            b.push(
                &format!("events_s[{k}]"),
                "from must be before until".into(),
            );
        }
    }
}

/// `verdict`: thresholds in (0, 1], objectives this scenario has, windows that exist.
fn check_verdict(s: &Scenario, b: &mut Problems<'_>) {
    let v = &s.verdict;
    if !(v.threshold > 0.0 && v.threshold <= 1.0) {
        b.push(
            "verdict.threshold",
            format!("{} must be in (0, 1]", v.threshold),
        );
    }
    let objective_names =
        crate::control::objectives::objective_names(s.control.control_type, &s.control.joints);
    for (k, o) in v.objectives.iter().enumerate() {
        if !(o.threshold > 0.0 && o.threshold <= 1.0) {
            b.push(
                &format!("verdict.objectives[{k}].threshold"),
                format!("{} must be in (0, 1]", o.threshold),
            );
        }
        if !objective_names.iter().any(|n| n.starts_with(&o.objective)) || o.objective.is_empty() {
            b.push(
                &format!("verdict.objectives[{k}].objective"),
                format!(
                    "'{}' names no objective of this scenario ({})",
                    o.objective,
                    objective_names.join(", ")
                ),
            );
        }
        if let Some(w) = &o.window
            && w != "steady"
            && w != "event"
        {
            b.push(
                &format!("verdict.objectives[{k}].window"),
                format!("'{w}' must be \"steady\" or \"event\""),
            );
        }
    }
}

/// `record`: the pose rate between 100 Hz and the tick rate, the per-tick topics' rate a
/// whole divisor of the tick rate.
fn check_record(s: &Scenario, b: &mut Problems<'_>) {
    let rate = s.record.tf_rate_hz;
    if !(rate >= 100.0 && rate <= 1.0 / s.ts_s) {
        b.push(
            "record.tf_rate_hz",
            format!("{rate} Hz must be in [100, {}]", 1.0 / s.ts_s),
        );
    }
    if s.ts_s > 0.0
        && let Err(e) = crate::scenario::spec::RecordSpec::every_ticks(s.record.rate_hz, s.ts_s)
    {
        b.push("record.rate_hz", e.to_string());
    }
}

/// The wall, the operator and the safety monitor, placed against the twin's arm.
fn build_environment(
    s: &Scenario,
    twin: &mut Twin,
    description: &RobotDescription,
    b: &Problems<'_>,
) -> Result<Environment, ScenarioError> {
    Environment::build(
        twin,
        description,
        s.wall.clone(),
        s.operator.clone(),
        s.safety,
    )
    .map_err(|e| match e {
        crate::contact::ContactError::Invalid { field, reason } => b.err(&field, reason),
    })
}

/// The command generator of the controlled joints, with the wall's preload as the force
/// command's offset on the joint that presses it.
fn build_commands(
    s: &Scenario,
    robot: &RobotBlock,
    model: &NominalModel,
    controlled: &[usize],
    environment: &Environment,
    b: &Problems<'_>,
) -> Result<CommandGenerator, ScenarioError> {
    let names = &robot.names;
    let preload: Vec<f64> = controlled
        .iter()
        .map(|&j| match (&s.wall, environment.wall()) {
            (Some(w), Some(wall)) if w.joint == names[j] => w.preload_n * wall.radius,
            _ => 0.0,
        })
        .collect();
    CommandGenerator::new(
        &s.commands,
        model.clone(),
        &robot.q0,
        controlled,
        names,
        preload,
    )
    .map_err(|e| b.err(e.field(), e.to_string()))
}
