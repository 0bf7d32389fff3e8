//! The scenario file, `scenarios/*.json`: serde types. Unknown keys are errors.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::contact::{OperatorParams, SafetyParams, WallParams};
use crate::control::{ControlType, PasfParams};
use crate::scenario::wave::Wave;

/// A scenario: the arm, its controller, its environment and its commands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (the default recording is `runs/<name>.mcap`).
    pub name: String,
    /// What the scenario shows.
    #[serde(default)]
    pub description: String,
    /// URDF path, relative to the scenario file.
    pub robot: String,
    /// Initial posture: a name from `postures.json` beside the URDF.
    pub posture: String,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Control and physics period (s).
    #[serde(default = "default_ts")]
    pub ts_s: f64,
    /// The controller: type, controlled joints, gains, PASF (`control`).
    pub control: ControlSpec,
    /// The commands, periodic and aperiodic, per joint or task axis (`commands`; default none).
    #[serde(default)]
    pub commands: CommandSpec,
    /// Time windows of the aperiodic events `[from, until]` (s), for the summary's objectives.
    #[serde(default)]
    pub events_s: Vec<[f64; 2]>,
    /// The wall the arm pushes against (`wall`; default none).
    #[serde(default)]
    pub wall: Option<WallParams>,
    /// The operator's hand that touches or grasps the arm (`operator`; default none).
    #[serde(default)]
    pub operator: Option<OperatorParams>,
    /// Force limits of the safety monitor (`safety`; default its defaults).
    #[serde(default)]
    pub safety: SafetyParams,
    /// How real the twin is (delay, amplifier, static friction, flexible gears, encoders) and
    /// how wrong the controller's model: a profile and overrides.
    #[serde(default)]
    pub realism: crate::scenario::realism::RealismSpec,
    /// Deliberate differences of the twin's truth from the robot files.
    #[serde(default)]
    pub twin: TwinSpec,
    /// Deliberate errors of the controller's nominal model.
    #[serde(default)]
    pub nominal: NominalSpec,
    /// Where and what to record (`record`; default `runs/<name>.mcap`).
    #[serde(default)]
    pub record: RecordSpec,
    /// The thresholds the summary's verdict grades the objectives against.
    #[serde(default)]
    pub verdict: VerdictSpec,
}

/// The verdict: the threshold every objective is graded against (relative RMS error, from
/// the truth), and what the scenario expects to happen (a protective stop, a re-contact).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerdictSpec {
    /// Relative RMS error every objective must stay within (default 0.05).
    #[serde(default = "default_threshold")]
    pub threshold: f64,
    /// Thresholds the scenario sets for particular objectives, explicitly: the tables mark
    /// them "set by the scenario". Nothing derives them from the run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objectives: Vec<ObjectiveThreshold>,
    /// The scenario's point is that a safety limit trips (`position`): the stop does not fail
    /// the experiment, and its absence does.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub expect_protective_stop: bool,
    /// Bodies whose lift-off and re-contact with the arm the scenario expects ("wall",
    /// "operator"); any other re-contact fails the experiment.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub expect_recontact: Vec<ContactBody>,
}

impl Default for VerdictSpec {
    fn default() -> Self {
        Self {
            threshold: default_threshold(),
            objectives: Vec::new(),
            expect_protective_stop: false,
            expect_recontact: Vec::new(),
        }
    }
}

/// Relative RMS error an objective must stay within to pass unless `verdict.threshold` says
/// otherwise: 5 %, graded from the twin's truth.
pub const DEFAULT_THRESHOLD: f64 = 0.05;

fn default_threshold() -> f64 {
    DEFAULT_THRESHOLD
}

/// A body the arm touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactBody {
    /// The wall (`"wall"`).
    Wall,
    /// The operator's hand (`"operator"`).
    Operator,
}

/// A threshold the scenario sets for the objectives whose names start with `objective` (e.g.
/// "joint_3_u periodic impedance": both its windows).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveThreshold {
    /// Prefix of the objectives' names it is for (e.g. "joint_3_u periodic impedance").
    pub objective: String,
    /// "steady" or "event": the window it is for; absent: both.
    #[serde(default)]
    pub window: Option<String>,
    /// Relative RMS error (0-1].
    pub threshold: f64,
    /// Why (shown in the summary).
    #[serde(default)]
    pub why: Option<String>,
}

fn default_ts() -> f64 {
    1e-4
}

/// The controller: type, controlled joints, Table III's gains and the PASF schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// One of position, force, impedance, pvaf, pfav, pvai, piav, pfai, piaf.
    #[serde(rename = "type")]
    pub control_type: ControlType,
    /// Controlled joints (URDF names); all others are held at the initial posture.
    pub joints: Vec<String>,
    /// Per controlled joint, in the order of `joints` (joint space, SI).
    pub gains: GainSpec,
    /// The PASF's separation frequency ρ and its schedule (`pasf`; default ρ = 1 rad/s until 10 s, then 0.01 rad/s, as in the paper).
    #[serde(default)]
    pub pasf: PasfParams,
    /// Position control holding the joints that are not controlled.
    #[serde(default)]
    pub hold: HoldSpec,
    /// The controller is off: every drive gives the current of the nominal model's gravity
    /// torque at the measured posture and nothing else, so that the arm coasts
    /// gravity-compensated (an impact on an arm no controller brakes). The controllers still
    /// run on the measurements and are recorded; their currents are not applied.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub off: bool,
}

/// Gains per controlled joint (arrays as long as `joints`; absent ones are 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSpec {
    /// Nominal inertia Jn (kg m²).
    pub jn: Vec<f64>,
    /// DOB and RTOB cutoff g (rad/s).
    pub g: Vec<f64>,
    /// Position gain Ki (s⁻², Table III).
    #[serde(default)]
    pub ki: Vec<f64>,
    /// Velocity gain Kd (s⁻¹, Table III).
    #[serde(default)]
    pub kd: Vec<f64>,
    /// Force gain Kf (rad s⁻² per N m).
    #[serde(default)]
    pub kf: Vec<f64>,
    /// Virtual inertia Jv = Mv (kg m²).
    #[serde(default)]
    pub jv: Vec<f64>,
    /// Virtual damping Dv (N m s/rad).
    #[serde(default)]
    pub dv: Vec<f64>,
    /// Virtual stiffness Kv (N m/rad).
    #[serde(default)]
    pub kv: Vec<f64>,
    /// Pseudo-derivative cutoff (rad/s).
    #[serde(default = "default_g_pd")]
    pub g_pd: f64,
}

fn default_g_pd() -> f64 {
    1000.0
}

/// Position control of the joints not under control (Table III's position column).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldSpec {
    /// DOB/RTOB cutoff (rad/s).
    pub g: f64,
    /// Position gain Ki (s⁻²; default 400).
    pub ki: f64,
    /// Velocity gain Kd (s⁻¹; default 40).
    pub kd: f64,
    /// Nominal inertias per joint (all joints, URDF order); absent: Table III's 7.3, 0.86, 0.008
    /// for joints 1-3 and the nominal model's mass-matrix diagonal at the initial posture for
    /// the wrist.
    #[serde(default)]
    pub jn: Option<Vec<f64>>,
}

impl Default for HoldSpec {
    fn default() -> Self {
        Self {
            g: 100.0,
            ki: 400.0,
            kd: 40.0,
            jn: None,
        }
    }
}

/// Units of the commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Joint space: keys are joint names; rad and N m.
    #[default]
    Joint,
    /// Task space: keys `x`, `y`, `z` (tool displacement along world axes, via inverse
    /// kinematics over the controlled joints; forces by τ = Jᵀf) or `arc` (one controlled joint:
    /// arc length at the tool and the force along it); mm and N.
    Task,
}

/// The commands, as sums of [`Wave`]s per key, split into periodic and aperiodic parts.
/// Positions are displacements from the initial posture; force commands add to the wall's
/// preload (a constant, hence periodic).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandSpec {
    /// Joint (rad, N m) or task (mm, N) units and keys (`units`; default `joint`).
    #[serde(default)]
    pub units: Units,
    /// Periodic position commands per key (rad or mm).
    #[serde(default)]
    pub position_periodic: BTreeMap<String, Vec<Wave>>,
    /// Aperiodic position commands per key (rad or mm).
    #[serde(default)]
    pub position_aperiodic: BTreeMap<String, Vec<Wave>>,
    /// Periodic force commands per key (N m or N), added to the wall's preload.
    #[serde(default)]
    pub force_periodic: BTreeMap<String, Vec<Wave>>,
    /// Aperiodic force commands per key (N m or N).
    #[serde(default)]
    pub force_aperiodic: BTreeMap<String, Vec<Wave>>,
}

/// Deliberate differences of the twin from the robot files (true parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwinSpec {
    /// Rapier solver iterations per step.
    #[serde(default = "one_usize")]
    pub solver_iterations: usize,
    /// Scale of the true torque constants.
    #[serde(default = "one")]
    pub torque_constant_scale: f64,
    /// Scale of the true friction (viscous and Coulomb).
    #[serde(default = "one")]
    pub friction_scale: f64,
}

impl Default for TwinSpec {
    fn default() -> Self {
        Self {
            solver_iterations: 1,
            torque_constant_scale: 1.0,
            friction_scale: 1.0,
        }
    }
}

/// Deliberate errors of the controller's nominal model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalSpec {
    /// Nominal torque constants Ktn per controlled joint; absent: the robot files' values
    /// (Table III's 0.59, 0.59, 0.238 N m/A for joints 1-3).
    #[serde(default)]
    pub ktn: Option<Vec<f64>>,
    /// Scale of the friction the RTOB compensates.
    #[serde(default = "one")]
    pub friction_scale: f64,
    /// Scale of the link masses in the nominal gravity model.
    #[serde(default = "one")]
    pub mass_scale: f64,
}

impl Default for NominalSpec {
    fn default() -> Self {
        Self {
            ktn: None,
            friction_scale: 1.0,
            mass_scale: 1.0,
        }
    }
}

/// What the recording holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    /// Rate of `/tf` (Hz); at least 100.
    #[serde(default = "default_tf_rate")]
    pub tf_rate_hz: f64,
    /// Rate of the per-tick topics (`/joints`, `/pa`, `/truth`, `/command`, `/task`,
    /// `/contact`, `/signals`) in Hz, a whole divisor of the tick rate 1/ts; every tick when
    /// absent. `/contact` stays at the tick rate while a contact is active (and one tick
    /// after), so that impacts stay resolved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
}

impl Default for RecordSpec {
    fn default() -> Self {
        Self {
            tf_rate_hz: default_tf_rate(),
            rate_hz: None,
        }
    }
}

/// A recording rate that is not a whole divisor of the tick rate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{rate_hz} Hz must be a whole divisor of the {tick_hz} Hz tick rate (e.g. {examples})")]
pub struct RateNotDivisor {
    /// The rate asked for (Hz).
    pub rate_hz: f64,
    /// The tick rate 1/ts (Hz).
    pub tick_hz: f64,
    /// Some rates that are.
    pub examples: String,
}

impl RecordSpec {
    /// Ticks per recorded tick of the per-tick topics at `rate_hz` (Hz; `None`: every tick)
    /// for the sample time `ts` (s).
    ///
    /// Errors: a rate that is not positive, above the tick rate, or does not divide it into
    /// whole ticks (within 1e-9 relative).
    pub fn every_ticks(rate_hz: Option<f64>, ts: f64) -> Result<u64, RateNotDivisor> {
        let Some(rate) = rate_hz else {
            return Ok(1);
        };
        let tick_hz = 1.0 / ts;
        let every = (tick_hz / rate).round();
        if rate > 0.0
            && rate.is_finite()
            && every >= 1.0
            && (every * rate - tick_hz).abs() <= 1e-9 * tick_hz
        {
            return Ok(every as u64);
        }
        let examples = [1u32, 2, 5, 10, 100]
            .iter()
            .map(|d| format!("{}", tick_hz / *d as f64))
            .collect::<Vec<_>>()
            .join(", ");
        Err(RateNotDivisor {
            rate_hz: rate,
            tick_hz,
            examples,
        })
    }
}

fn default_tf_rate() -> f64 {
    200.0
}
fn one() -> f64 {
    1.0
}
fn one_usize() -> usize {
    1
}

impl Scenario {
    /// When the objectives' steady window begins (s): after the start-up and two PASF periods
    /// for a P/A control, after two periods for a conventional one.
    pub fn steady_from(&self) -> f64 {
        let pasf = &self.control.pasf;
        if self.control.control_type.is_pa() {
            pasf.t_switch + 2.0 * pasf.period
        } else {
            2.0 * pasf.period
        }
    }

    /// Moves every aperiodic event (command windows that start after t = 0, `events_s`, the
    /// operator's touch, a grasp whose motion starts with an event) `dt` seconds earlier and shortens the run by `dt`: e.g. the paper's
    /// events at 36-38 s happen at 16-18 s of a 20 s run, still two PASF periods after the
    /// switch at 10 s. Periodic commands, the start-up and the grasp's path stay as they are.
    pub fn shift_events(&mut self, dt: f64) {
        let c = &mut self.commands;
        for map in [
            &mut c.position_periodic,
            &mut c.position_aperiodic,
            &mut c.force_periodic,
            &mut c.force_aperiodic,
        ] {
            for waves in map.values_mut() {
                for w in waves {
                    if w.from_s > 0.0 {
                        w.from_s -= dt;
                    }
                    if let Some(u) = &mut w.until_s {
                        *u -= dt;
                    }
                }
            }
        }
        let first_event = self
            .events_s
            .iter()
            .map(|e| e[0])
            .fold(f64::INFINITY, f64::min);
        if let Some(t) = self.operator.as_mut().and_then(|o| o.touch.as_mut()) {
            t.touch_time_s -= dt;
        }
        if let Some(g) = self.operator.as_mut().and_then(|o| o.grasp.as_mut())
            && g.start_s >= first_event
        {
            g.start_s -= dt;
        }
        if let Some(g) = self.operator.as_mut().and_then(|o| o.grasp.as_mut()) {
            for c in &mut g.path {
                if let Some(s) = &mut c.start_s
                    && *s >= first_event
                {
                    *s -= dt;
                }
            }
        }
        for e in &mut self.events_s {
            e[0] -= dt;
            e[1] -= dt;
        }
        self.duration_s -= dt;
    }
}

impl Scenario {
    /// What is valid but likely not what the user meant, one line each naming the field: a
    /// periodic command whose frequency is not a harmonic of the PASF period Π (the PASF then
    /// counts it as aperiodic, and a P/A control's periodic loop fights it).
    pub fn warnings(&self) -> Vec<String> {
        let period = self.control.pasf.period;
        let c = &self.commands;
        let mut out = Vec::new();
        for (name, map) in [
            ("position_periodic", &c.position_periodic),
            ("force_periodic", &c.force_periodic),
        ] {
            for (key, waves) in map {
                for (i, w) in waves.iter().enumerate() {
                    let omega = w.omega();
                    if omega == 0.0 || w.amplitude == 0.0 {
                        continue;
                    }
                    let k = omega * period / std::f64::consts::TAU;
                    if (k - k.round()).abs() > 1e-6 {
                        out.push(format!(
                            "commands.{name}.{key}[{i}]: ω = {} rad/s (period {:.4} s) is not a \
                             harmonic of the PASF period Π = {period} s (ωΠ/2π = {k:.4}): the \
                             PASF takes it as aperiodic",
                            omega,
                            std::f64::consts::TAU / omega.abs()
                        ));
                    }
                }
            }
        }
        out
    }
}
