//! The control objectives of Table I, graded from a run twice: from the twin's **truth** (true
//! angle, true external joint torque, separated by a PASF outside the loop) and from the
//! controller's own **estimates** (encoder angle, RTOB, the loop's PASFs). The verdict comes
//! from the truth.
//!
//! A P/A control has two objectives per joint, on the periodic and on the aperiodic part; a
//! conventional control has one, on the whole signal (it separates nothing). Each is graded
//! over the steady window (from the end of start-up plus two PASF periods to the end, leaving
//! out the first [`SETTLE_S`] after each edge of an aperiodic event) and over each aperiodic
//! event (without its first [`SETTLE_S`]), and only while the arm runs (not after a protective
//! stop).
//!
//! Errors, joint space, of the part `x` the objective is about:
//! - velocity objective, graded in position as the paper does ("position control equivalent
//!   to the velocity control"): `θ_x^cmd − θ_x` (rad);
//! - force objective: `f_x^cmd − f_x` (N m);
//! - impedance objective, as the paper plots it (Section IV-A: "the position command signals
//!   for the impedance controls were calculated from the force responses and the virtual
//!   impedance parameters"): the angle the impedance prescribes, `θ_x^cmd − Hv⁻¹ f_x` with
//!   `Hv⁻¹ = 1/(Jv s² + Dv s + Kv)` in position form, against the angle response:
//!   `(θ_x^cmd − Hv⁻¹ f_x) − θ_x` (rad).
//!
//! The relative error divides the RMS error by the RMS of a reference, named in
//! [`Objective::reference`]:
//! - a command that moves or pushes: the commanded motion or force (the command minus the
//!   initial angle, or minus the wall's preload for a periodic force);
//! - an impedance: the prescribed motion `θ_x^cmd − Hv⁻¹ f_x − θ0`;
//! - a command that holds still (velocity 0 or force 0 while the operator moves the arm): what
//!   the disturbance would do under the joint's virtual impedance, which is what the other
//!   part of the P/A law (or a conventional impedance control) would let it do. For a zero
//!   velocity: the motion `Hv⁻¹ f_x`; for a zero force: the force `Hv θ_x = Jv θ̈_x + Dv θ̇_x +
//!   Kv θ_x`. Without impedance gains such an objective has no reference: not graded.
//!
//! The verdict: an objective passes when the truth's relative error is within the scenario's
//! fixed threshold (never widened by what the run measured: the errors no estimate can see
//! are reported as [`BlindSpot`]s instead), and is not graded (which fails the experiment) when
//! its reference's RMS is below [`REFERENCE_FLOOR_RAD`] or [`REFERENCE_FLOOR_N_M`].

use serde::Serialize;

use crate::control::{Commands, ControlError, ControlType, ImpedanceFilter, JointTick};

/// Relative RMS error an objective must stay within to pass, unless the scenario's
/// `verdict.threshold` says otherwise (the scenario's default, defined with it).
pub use crate::scenario::spec::DEFAULT_THRESHOLD;

/// A window with less graded time than this (s), e.g. an event cut short by a protective stop,
/// is reported without a verdict: too short to say anything about a 2 s period.
pub const MIN_WINDOW_S: f64 = 0.5;

/// Time after each edge of an aperiodic event that the objectives leave out (s): the
/// controller's own settling after a step of the command or of the environment.
pub const SETTLE_S: f64 = 0.5;

pub use crate::control::objectives::{Kind, Part, kinds, objective_names};

/// One joint's signals in one tick, whole and separated: the controller's estimates or the
/// twin's truth. Angles in rad, velocities in rad/s, reaction torques in N m (positive when
/// they oppose positive motion, eq. 38).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Signals {
    /// Joint angle θ (rad).
    pub theta: f64,
    /// Its periodic part θp (rad).
    pub theta_p: f64,
    /// Its aperiodic part θa (rad).
    pub theta_a: f64,
    /// Joint velocity (rad/s).
    pub v: f64,
    /// Its periodic part (rad/s).
    pub v_p: f64,
    /// Its aperiodic part (rad/s).
    pub v_a: f64,
    /// Reaction torque f (N m).
    pub f: f64,
    /// Its periodic part fp (N m).
    pub f_p: f64,
    /// Its aperiodic part fa (N m).
    pub f_a: f64,
}

impl From<&JointTick> for Signals {
    /// The controller's estimates of one tick.
    fn from(x: &JointTick) -> Self {
        Self {
            theta: x.theta,
            theta_p: x.theta_p,
            theta_a: x.theta_a,
            v: x.v,
            v_p: x.v_p,
            v_a: x.v_a,
            f: x.f,
            f_p: x.f_p,
            f_a: x.f_a,
        }
    }
}

impl Signals {
    /// (angle, velocity, reaction torque) of a part.
    fn part(&self, p: Part) -> (f64, f64, f64) {
        match p {
            Part::Periodic => (self.theta_p, self.v_p, self.f_p),
            Part::Aperiodic => (self.theta_a, self.v_a, self.f_a),
            Part::Whole => (self.theta, self.v, self.f),
        }
    }
}

/// Pass or fail of an objective graded from the truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The truth's relative RMS error is within the threshold.
    Pass,
    /// The truth's relative RMS error exceeds the threshold.
    Fail,
    /// The reference's RMS is below its floor ([`REFERENCE_FLOOR_RAD`],
    /// [`REFERENCE_FLOOR_N_M`]): the experiment did not show this objective. Not a pass: it
    /// fails the experiment.
    NotGraded,
    /// The window was too short to grade ([`MIN_WINDOW_S`]): an event cut by a protective
    /// stop. No verdict of its own; the stop is judged as a condition of the run.
    Short,
}

impl Verdict {
    /// "pass", "FAIL", "NOT GRADED" or "-" for tables.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::NotGraded => "NOT GRADED",
            Verdict::Short => "-",
        }
    }
}

/// A relative error as a percentage for tables ("2.51%"), "-" when there is none.
pub fn percent(r: Option<f64>) -> String {
    r.map(|r| format!("{:.2}%", 100.0 * r))
        .unwrap_or_else(|| "-".into())
}

/// The errors of one objective from one source (truth or estimate).
#[derive(Debug, Clone, Serialize)]
pub struct Grade {
    /// RMS error (`units`).
    pub rms_error: f64,
    /// Largest error (`units`).
    pub max_error: f64,
    /// RMS of the reference (`units`).
    pub reference_rms: f64,
    /// `rms_error / reference_rms`, when the reference is not zero.
    pub relative_rms_error: Option<f64>,
}

/// One evaluated objective (the summary's `objectives` entries).
#[derive(Debug, Clone, Serialize)]
pub struct Objective {
    /// e.g. "joint_1_s periodic position".
    pub name: String,
    /// The controlled joint graded.
    pub joint: String,
    /// Periodic, aperiodic or whole signal.
    pub part: Part,
    /// Table I's objective ("velocity" is graded as the position it integrates to).
    pub kind: Kind,
    /// "steady" (from `from_s` to the end) or "event" (an aperiodic event without its first
    /// 0.5 s).
    pub window: String,
    /// The window's start (s).
    pub from_s: f64,
    /// The window's real end: the last graded tick (earlier than `planned_until_s` when a
    /// protective stop cut it).
    pub until_s: f64,
    /// The window's end as the scenario planned it.
    pub planned_until_s: f64,
    /// True when the run stopped grading before `planned_until_s` (a protective stop, a
    /// divergence).
    pub cut_short: bool,
    /// Time graded (s): the window without the settling after event edges and without what
    /// came after a protective stop. Below [`MIN_WINDOW_S`] there is no verdict.
    pub graded_s: f64,
    /// The truth's RMS and largest error (`units`): docs/interfaces.md's keys, kept at the top.
    pub rms_error: f64,
    /// The truth's largest error (`units`).
    pub max_error: f64,
    /// The truth's relative RMS error, the verdict's measure.
    pub relative_rms_error: Option<f64>,
    /// What the relative error divides by.
    pub reference: &'static str,
    /// Graded from the twin's truth: the verdict's source.
    pub truth: Grade,
    /// Graded from the controller's estimates (what the controller believes it achieved).
    pub estimate: Grade,
    /// Relative RMS error the truth must stay within: the scenario's `verdict.threshold`, or a
    /// threshold the scenario sets for this objective (`threshold_set_by_scenario`). Never
    /// derived from the run.
    pub threshold: f64,
    /// True when the scenario set this objective's threshold explicitly
    /// (`verdict.objectives`); the tables mark it "set by the scenario".
    pub threshold_set_by_scenario: bool,
    /// The scenario's reason for its own threshold, if it gave one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub threshold_why: Option<String>,
    /// The floor below which the reference's RMS leaves the objective not graded (`units`).
    pub reference_floor: f64,
    /// What the truth sees and no estimate can (a wrong torque constant, a flexible gear),
    /// each with the share of the reference it accounts for: why truth and estimate part.
    /// Diagnostics only: they never move the limit.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub blind: Vec<BlindSpot>,
    /// The truth's relative error minus the estimate's ([`Objective::blind_gap`]): what the
    /// controller does not see of its own error.
    pub blind_gap: Option<f64>,
    /// Pass or fail, from the truth's relative RMS error against `threshold`.
    pub verdict: Verdict,
    /// "rad" or "N m".
    pub units: &'static str,
    /// The truth's errors along the tool's arc (mm or N), for commands stated along an arc.
    pub task: Option<TaskError>,
}

/// An error the controller's estimates cannot see, and how much of the reference it accounts
/// for, computed from the physics the twin knows.
#[derive(Debug, Clone, Serialize)]
pub struct BlindSpot {
    /// e.g. "the encoder reads the rotor: the link yields f/k more than the controller sees".
    pub cause: String,
    /// Relative RMS error this alone would put between truth and estimate (at most, by the
    /// triangle inequality).
    pub relative: f64,
}

impl Objective {
    /// Truth's relative error minus the estimate's: what the controller does not see.
    pub fn blind_gap(&self) -> Option<f64> {
        Some(self.truth.relative_rms_error? - self.estimate.relative_rms_error?)
    }

    /// The window as the tables show it: the name, with the real end of a window a protective
    /// stop or a divergence cut short.
    pub fn label(&self) -> String {
        let short = self.name.strip_prefix("joint_").unwrap_or(&self.name);
        if self.window == "event" && self.cut_short {
            let base = short.split(" (event").next().unwrap_or(short);
            format!(
                "{base} (event {:.1}-{:.2} s, cut short)",
                self.from_s, self.until_s
            )
        } else if self.window == "steady" && self.cut_short {
            format!("{short} (to {:.2} s, cut short)", self.until_s)
        } else {
            short.to_string()
        }
    }
}

/// An objective's errors in task units.
#[derive(Debug, Clone, Serialize)]
pub struct TaskError {
    /// RMS error (`units`).
    pub rms_error: f64,
    /// Largest error (`units`).
    pub max_error: f64,
    /// RMS of the reference (`units`).
    pub reference_rms: f64,
    /// "mm" or "N".
    pub units: &'static str,
}

/// RMS of a reference below which it counts as zero (rad or N m): a command that holds
/// still, graded against its fallback reference instead.
const ZERO_REFERENCE: f64 = 1e-9;

/// Angle objectives whose reference's RMS is below this (rad) are not graded. 1 mrad is 0.37 mm
/// at joint 1's 0.37 m lever in posture (w); 5 % of it, 50 µrad, is what joint 1's 25 kN m/rad
/// gear yields under 1.25 N m and joint 3's 2.9 kN m/rad gear under 0.15 N m, forces any
/// contact or friction reaches. Below it, the grade measures the twin's compliance and
/// friction, not the controller's objective.
pub const REFERENCE_FLOOR_RAD: f64 = 1e-3;

/// Force objectives whose reference's RMS is below this (N m) are not graded. 5 % of 1 N m is
/// 0.05 N m, of the order of the RTOB's own error on this arm (the controller's friction model
/// is 10 % off joints 1-3's Coulomb friction of 1.5, 2.4 and 0.3 N m: 0.03-0.24 N m): below
/// it, the grade is the observer's error.
pub const REFERENCE_FLOOR_N_M: f64 = 1.0;

#[derive(Debug, Clone, Default)]
struct Acc {
    n: u64,
    sum_sq: f64,
    max: f64,
    /// The command's reference and the fallback for a command that holds still.
    ref_sq: f64,
    alt_sq: f64,
    /// What a torque-constant error scales (the force, or an impedance's prescribed motion
    /// f/Hv), for the torque-constant blind spot.
    sig_sq: f64,
    /// The graded part of the true external force (for the gear-compliance blind spot).
    force_sq: f64,
}

impl Acc {
    fn add(&mut self, e: f64, r: f64, alt: f64, sig: f64, force: f64) {
        self.n += 1;
        self.sig_sq += sig * sig;
        self.force_sq += force * force;
        self.sum_sq += e * e;
        self.max = self.max.max(e.abs());
        self.ref_sq += r * r;
        self.alt_sq += alt * alt;
    }

    /// The RMS of a sum of squares `sq` over the window's ticks.
    fn rms(&self, sq: f64) -> f64 {
        (sq / self.n.max(1) as f64).sqrt()
    }

    /// The grade against the command's reference, or against the fallback `alt` when the
    /// command held still over the window.
    fn grade(&self, alt: Reference) -> (Grade, bool) {
        let rms = self.rms(self.sum_sq);
        let mut reference = self.rms(self.ref_sq);
        let still = reference < ZERO_REFERENCE;
        if still {
            reference = match alt {
                Reference::None => 0.0,
                _ => self.rms(self.alt_sq),
            };
        }
        let grade = Grade {
            rms_error: rms,
            max_error: self.max,
            reference_rms: reference,
            relative_rms_error: (reference > ZERO_REFERENCE).then(|| rms / reference),
        };
        (grade, still)
    }
}

/// A window the objectives are graded over, as the scenario plans it (s; a protective stop
/// can end the grading earlier).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradedWindow {
    /// "steady" or "event".
    pub name: &'static str,
    /// Start (s).
    pub from_s: f64,
    /// End (s).
    pub until_s: f64,
}

/// The windows every objective is graded over: the steady window from `steady_from` to `end`
/// (s), and each aperiodic event `[start, end]` without its first [`SETTLE_S`], cut at `end`
/// (an event that leaves less than that before the end has none). The steady window leaves
/// out the ticks where [`settling`] holds.
pub fn graded_windows(steady_from: f64, end: f64, events: &[[f64; 2]]) -> Vec<GradedWindow> {
    let mut windows = vec![GradedWindow {
        name: "steady",
        from_s: steady_from,
        until_s: end,
    }];
    for e in events {
        let from = e[0] + SETTLE_S;
        if from < e[1].min(end) {
            windows.push(GradedWindow {
                name: "event",
                from_s: from,
                until_s: e[1].min(end),
            });
        }
    }
    windows
}

/// True at `t` (s) within [`SETTLE_S`] after either edge of an aperiodic event: the steady
/// window leaves these ticks out.
pub fn settling(t: f64, events: &[[f64; 2]]) -> bool {
    events
        .iter()
        .any(|ev| (t >= ev[0] && t < ev[0] + SETTLE_S) || (t >= ev[1] && t < ev[1] + SETTLE_S))
}

/// The angle a virtual impedance prescribes, as the impedance objectives grade it:
/// `θ^cmd − Hv⁻¹ f` (rad) from the command `theta_cmd` (rad) and the motion `yielded` =
/// [`PrescribedMotion::yielded`] (rad) the force makes the impedance yield by.
#[inline]
pub fn prescribed_angle(theta_cmd: f64, yielded: f64) -> f64 {
    theta_cmd - yielded
}

/// The motion `Hv⁻¹ f = f/(Jv s² + Dv s + Kv)` (rad, position form) a reaction torque f
/// (N m) makes a joint's virtual impedance yield by, tick by tick: the impedance objectives'
/// filter (one per graded source, from rest at the run's first tick).
#[derive(Debug, Clone)]
pub struct PrescribedMotion {
    filter: ImpedanceFilter,
}

impl PrescribedMotion {
    /// For the impedance `(Jv, Dv, Kv)` (kg m², N m s/rad, N m/rad) at the sampling time
    /// `ts` (s).
    pub fn new((jv, dv, kv): ImpedanceGains, ts: f64) -> Result<Self, ControlError> {
        Ok(Self {
            filter: ImpedanceFilter::new(jv, dv, kv, ts)?,
        })
    }

    /// One tick: the reaction torque `f` (N m) in, `Hv⁻¹ f` (rad) out.
    #[inline]
    pub fn yielded(&mut self, f: f64) -> f64 {
        self.filter.step(f).position
    }

    /// The prescribed angle [`prescribed_angle`] (rad) of every tick of a run, from its
    /// commands `theta_cmd` (rad) and reaction torques `f` (N m) from the first tick on (the
    /// pairs as [`Evaluator::push`] takes them): exactly what the objectives grade against.
    pub fn prescribed_angles(
        gains: ImpedanceGains,
        ts: f64,
        theta_cmd: &[f64],
        f: &[f64],
    ) -> Result<Vec<f64>, ControlError> {
        let mut h = Self::new(gains, ts)?;
        Ok(theta_cmd
            .iter()
            .zip(f)
            .map(|(&c, &f)| prescribed_angle(c, h.yielded(f)))
            .collect())
    }
}

/// How a tracker's reference is formed.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reference {
    /// The command minus an offset (initial angle or preload).
    Command,
    /// The prescribed impedance motion minus the initial angle.
    Impedance,
    /// A zero velocity command: the motion `Hv⁻¹ f` the disturbance would cause.
    YieldMotion,
    /// A zero force command: the force `Hv θ` the motion would meet.
    ResistForce,
    /// Nothing to compare with.
    None,
}

impl Reference {
    fn describe(self, kind: Kind) -> &'static str {
        match (self, kind) {
            (Reference::Command, Kind::Force) => "commanded force (minus the wall's preload)",
            (Reference::Command, _) => "commanded motion (command minus the initial angle)",
            (Reference::Impedance, _) => {
                "prescribed impedance motion (command - Hv^-1 f - initial angle)"
            }
            (Reference::YieldMotion, _) => {
                "motion the disturbance would cause under the virtual impedance (Hv^-1 f)"
            }
            (Reference::ResistForce, _) => {
                "force the motion would meet under the virtual impedance (Hv theta)"
            }
            (Reference::None, _) => "none (nothing commanded, no impedance gains)",
        }
    }
}

/// One source's state of a tracker: its impedance filter, previous velocity, windows.
#[derive(Debug, Clone)]
struct Source {
    imp: Option<PrescribedMotion>,
    v_prev: Option<f64>,
    windows: Vec<Acc>,
}

#[derive(Debug, Clone)]
struct Tracker {
    joint: usize,
    part: Part,
    kind: Kind,
    /// The reference when the command holds still over a window.
    fallback: Reference,
    /// Constant subtracted from the command for the reference (initial angle or preload).
    offset: f64,
    gains: ImpedanceGains,
    /// [truth, estimate].
    sources: [Source; 2],
}

/// A threshold the scenario sets for some objectives, explicitly (`verdict.objectives`).
#[derive(Debug, Clone, PartialEq)]
pub struct ThresholdOverride {
    /// Applies to the objectives whose names start with this.
    pub objective: String,
    /// "steady" or "event"; `None`: both.
    pub window: Option<String>,
    /// Relative RMS error.
    pub threshold: f64,
    /// The scenario's reason, if given.
    pub why: Option<String>,
}

/// Gains an impedance objective needs: (Jv, Dv, Kv).
pub type ImpedanceGains = (f64, f64, f64);

/// What the evaluator needs to know of a run.
#[derive(Debug, Clone)]
pub struct EvaluatorSpec<'a> {
    /// The control in use (Table I), which decides the objectives.
    pub control: ControlType,
    /// Names of the controlled joints.
    pub joints: &'a [String],
    /// Virtual impedance per controlled joint (zeros where there is none).
    pub impedance: &'a [ImpedanceGains],
    /// Initial angle per controlled joint (rad).
    pub theta0: &'a [f64],
    /// The wall's preload per controlled joint (N m).
    pub preload: &'a [f64],
    /// Sampling time (s; 1e-4 s in the paper).
    pub ts: f64,
    /// Start of the steady window (s).
    pub steady_from: f64,
    /// End of the run (s).
    pub end: f64,
    /// Each aperiodic event's [start, end] (s).
    pub events: &'a [[f64; 2]],
    /// Metres (and newtons) per joint unit for the task-space figures.
    pub arc_radius: Option<f64>,
    /// Relative RMS error an objective must stay within ...
    pub threshold: f64,
    /// ... unless the scenario sets one of these for it.
    pub overrides: &'a [ThresholdOverride],
    /// Relative error of the controller's torque constant per controlled joint, Ktn/Kt − 1
    /// (empty: none). The RTOB reads the motor torque through Ktn, so a force it holds exactly
    /// is off by about this fraction of itself, and so is the motion f/Hv an impedance yields
    /// by: reported as a [`BlindSpot`] of |δ|·RMS(f)/RMS(reference), never as room.
    pub torque_constant_error: &'a [f64],
    /// The gear's compliance 1/k (rad/(N m)) per controlled joint (0 or empty: rigid). The
    /// encoder reads the rotor, so under a force f the link yields f/k more than any estimate
    /// sees: reported for impedance and position objectives as a [`BlindSpot`] of
    /// RMS(f)/k/RMS(reference).
    pub gear_compliance: &'a [f64],
}

/// Accumulates the objectives tick by tick (no allocation per tick).
pub struct Evaluator {
    trackers: Vec<Tracker>,
    names: Vec<String>,
    /// (window name, from, until) shared by every tracker.
    windows: Vec<(&'static str, f64, f64)>,
    arc_radius: Option<f64>,
    events: Vec<[f64; 2]>,
    ts: f64,
    threshold: f64,
    overrides: Vec<ThresholdOverride>,
    torque_constant_error: Vec<f64>,
    gear_compliance: Vec<f64>,
    steady_from: f64,
    last_t: f64,
    /// Which windows take the current tick (scratch, one per window).
    active: Vec<bool>,
}

impl Evaluator {
    /// The objectives of `spec.control` on its controlled joints.
    pub fn new(spec: &EvaluatorSpec) -> Result<Self, ControlError> {
        let (kp, ka) = kinds(spec.control);
        let parts: Vec<(Part, Kind)> = if spec.control.is_pa() {
            vec![(Part::Periodic, kp), (Part::Aperiodic, ka)]
        } else {
            vec![(Part::Whole, kp)]
        };
        let windows: Vec<(&'static str, f64, f64)> =
            graded_windows(spec.steady_from, spec.end, spec.events)
                .into_iter()
                .map(|w| (w.name, w.from_s, w.until_s))
                .collect();
        let mut trackers = Vec::new();
        for k in 0..spec.joints.len() {
            let gains = spec.impedance.get(k).copied().unwrap_or((0.0, 0.0, 0.0));
            let has_imp = gains.0 > 0.0;
            for &(part, kind) in &parts {
                let fallback = match kind {
                    Kind::Impedance => Reference::Impedance,
                    Kind::Velocity if has_imp => Reference::YieldMotion,
                    Kind::Force if has_imp => Reference::ResistForce,
                    _ => Reference::None,
                };
                let source = || -> Result<Source, ControlError> {
                    Ok(Source {
                        imp: if has_imp {
                            Some(PrescribedMotion::new(gains, spec.ts)?)
                        } else {
                            None
                        },
                        v_prev: None,
                        windows: vec![Acc::default(); windows.len()],
                    })
                };
                let offset = match (part, kind) {
                    (Part::Aperiodic, _) => 0.0,
                    (_, Kind::Force) => spec.preload[k],
                    _ => spec.theta0[k],
                };
                trackers.push(Tracker {
                    joint: k,
                    part,
                    kind,
                    fallback,
                    offset,
                    gains,
                    sources: [source()?, source()?],
                });
            }
        }
        Ok(Self {
            trackers,
            names: spec.joints.to_vec(),
            arc_radius: spec.arc_radius,
            events: spec.events.to_vec(),
            ts: spec.ts,
            threshold: spec.threshold,
            overrides: spec.overrides.to_vec(),
            torque_constant_error: spec.torque_constant_error.to_vec(),
            gear_compliance: spec.gear_compliance.to_vec(),
            steady_from: spec.steady_from,
            last_t: f64::NEG_INFINITY,
            active: vec![false; windows.len()],
            windows,
        })
    }

    /// Adds one tick at `t` (s): the commands, the twin's truth and the controller's estimates
    /// per controlled joint. `running` is false after a protective stop: the filters go on,
    /// the windows take nothing.
    pub fn push(
        &mut self,
        t: f64,
        cmds: &[Commands],
        truth: &[Signals],
        estimate: &[Signals],
        running: bool,
    ) {
        // The steady window skips the first SETTLE_S after each edge of an event.
        let settling = settling(t, &self.events);
        for (a, (name, from, until)) in self.active.iter_mut().zip(&self.windows) {
            *a = running && t >= *from && t <= *until && !(settling && *name == "steady");
        }
        if running {
            self.last_t = t;
        }
        let ts = self.ts;
        for tr in &mut self.trackers {
            let c = &cmds[tr.joint];
            let (theta_cmd, f_cmd) = match tr.part {
                Part::Periodic => (c.theta_p, c.f_p),
                Part::Aperiodic => (c.theta_a, c.f_a),
                Part::Whole => (c.theta_p + c.theta_a, c.f_p + c.f_a),
            };
            let (jv, dv, kv) = tr.gains;
            for (src, sig) in tr
                .sources
                .iter_mut()
                .zip([&truth[tr.joint], &estimate[tr.joint]])
            {
                let (theta, v, f) = sig.part(tr.part);
                let y = src.imp.as_mut().map(|h| h.yielded(f)).unwrap_or(0.0);
                let a = src.v_prev.map(|vp| (v - vp) / ts).unwrap_or(0.0);
                src.v_prev = Some(v);
                let (e, r) = match tr.kind {
                    Kind::Velocity => (theta_cmd - theta, theta_cmd - tr.offset),
                    Kind::Force => (f_cmd - f, f_cmd - tr.offset),
                    Kind::Impedance => {
                        let target = prescribed_angle(theta_cmd, y);
                        (target - theta, target - tr.offset)
                    }
                };
                let alt = match tr.fallback {
                    Reference::YieldMotion => y,
                    // The part's own motion (about the initial angle for the whole signal).
                    Reference::ResistForce => {
                        let rest = if tr.part == Part::Aperiodic {
                            0.0
                        } else {
                            theta_cmd
                        };
                        jv * a + dv * v + kv * (theta - rest)
                    }
                    _ => 0.0,
                };
                for (acc, _) in src
                    .windows
                    .iter_mut()
                    .zip(&self.active)
                    .filter(|(_, a)| **a)
                {
                    // What a torque-constant error scales: the force held, or the motion
                    // the impedance prescribes from the force.
                    let scaled = if tr.kind == Kind::Impedance { y } else { f };
                    acc.add(e, r, alt, scaled, f);
                }
            }
        }
    }

    /// The objectives evaluated so far.
    pub fn objectives(&self) -> Vec<Objective> {
        let mut out = Vec::new();
        for tr in &self.trackers {
            for (w, (window, from, until)) in self.windows.iter().enumerate() {
                let [truth, estimate] = [&tr.sources[0].windows[w], &tr.sources[1].windows[w]];
                if truth.n == 0 {
                    continue;
                }
                let (truth, still) = truth.grade(tr.fallback);
                let (estimate, _) = estimate.grade(tr.fallback);
                let reference = if still && tr.kind != Kind::Impedance {
                    tr.fallback
                } else if tr.kind == Kind::Impedance {
                    Reference::Impedance
                } else {
                    Reference::Command
                };
                let force = tr.kind == Kind::Force;
                let suffix = if *window == "event" {
                    format!(" (event {from:.1}-{until:.1} s)")
                } else {
                    String::new()
                };
                let name = format!(
                    "{} {} {}{suffix}",
                    self.names[tr.joint],
                    tr.part.name(),
                    tr.kind.name()
                );
                let (threshold, why, set_by_scenario) = self
                    .overrides
                    .iter()
                    .find(|b| {
                        name.starts_with(b.objective.as_str())
                            && b.window.as_deref().is_none_or(|w| w == *window)
                    })
                    .map(|b| (b.threshold, b.why.clone(), true))
                    // A scenario's own global threshold is marked as set by it too.
                    .unwrap_or((self.threshold, None, self.threshold != DEFAULT_THRESHOLD));
                let floor = if force {
                    REFERENCE_FLOOR_N_M
                } else {
                    REFERENCE_FLOOR_RAD
                };
                let acc = &tr.sources[0].windows[w];
                let blind = if truth.reference_rms > ZERO_REFERENCE {
                    self.blind_spots(tr, acc, truth.reference_rms)
                } else {
                    Vec::new()
                };
                let blind_gap = truth
                    .relative_rms_error
                    .zip(estimate.relative_rms_error)
                    .map(|(t, e)| t - e);
                let graded_s = tr.sources[0].windows[w].n as f64 * self.ts;
                let verdict = match truth.relative_rms_error {
                    _ if graded_s < MIN_WINDOW_S => Verdict::Short,
                    _ if reference == Reference::None || truth.reference_rms < floor => {
                        Verdict::NotGraded
                    }
                    Some(r) if r <= threshold => Verdict::Pass,
                    _ => Verdict::Fail,
                };
                out.push(Objective {
                    name,
                    joint: self.names[tr.joint].clone(),
                    part: tr.part,
                    kind: tr.kind,
                    window: window.to_string(),
                    from_s: *from,
                    until_s: until.min(self.last_t.max(*from)),
                    planned_until_s: *until,
                    cut_short: self.last_t + 1.5 * self.ts < *until,
                    graded_s,
                    rms_error: truth.rms_error,
                    max_error: truth.max_error,
                    relative_rms_error: truth.relative_rms_error,
                    reference: reference.describe(tr.kind),
                    task: self.arc_radius.map(|r| {
                        let scale = if force { 1.0 / r } else { 1000.0 * r };
                        TaskError {
                            rms_error: truth.rms_error * scale,
                            max_error: truth.max_error * scale,
                            reference_rms: truth.reference_rms * scale,
                            units: if force { "N" } else { "mm" },
                        }
                    }),
                    truth,
                    estimate,
                    threshold,
                    threshold_set_by_scenario: set_by_scenario,
                    threshold_why: why,
                    reference_floor: floor,
                    blind,
                    blind_gap,
                    verdict,
                    units: if force { "N m" } else { "rad" },
                });
            }
        }
        out
    }

    /// What the truth sees and the estimates cannot, for one tracker's window: the share of
    /// the reference (RMS `reference`) each blind error accounts for.
    fn blind_spots(&self, tr: &Tracker, acc: &Acc, reference: f64) -> Vec<BlindSpot> {
        let mut out = Vec::new();
        let delta = self
            .torque_constant_error
            .get(tr.joint)
            .copied()
            .unwrap_or(0.0);
        let force = tr.kind == Kind::Force;
        if (force || tr.kind == Kind::Impedance) && delta != 0.0 {
            // |e_truth| ≤ |e_estimate| + |δ·f| (RMS, triangle inequality).
            let f_rms = acc.rms(acc.sig_sq);
            let what = if force {
                format!("the force it holds {:.1} % off", 100.0 * delta.abs())
            } else {
                format!(
                    "the force {:.1} % off, and so the motion f/Hv it yields by ({:.3} mrad RMS)",
                    100.0 * delta.abs(),
                    1e3 * f_rms
                )
            };
            out.push(BlindSpot {
                cause: format!(
                    "the controller's torque constant is {:+.1} % off the truth: the RTOB reads \
                     {what}",
                    100.0 * delta
                ),
                relative: delta.abs() * f_rms / reference,
            });
        }
        let compliance = self.gear_compliance.get(tr.joint).copied().unwrap_or(0.0);
        if !force && compliance > 0.0 {
            let f_rms = acc.rms(acc.force_sq);
            out.push(BlindSpot {
                cause: format!(
                    "the encoder reads the rotor: through the {:.0} N m/rad gear the link yields \
                     f/k = {:.3} mrad RMS more than the controller sees",
                    1.0 / compliance,
                    1e3 * compliance * f_rms
                ),
                relative: compliance * f_rms / reference,
            });
        }
        out.retain(|b| b.relative >= 1e-4);
        out
    }

    /// Why there are no objectives, when there are none.
    pub fn empty_reason(&self, sim_seconds: f64) -> Option<String> {
        if self.trackers.is_empty() {
            return Some("no controlled joint to grade".into());
        }
        let any = self.trackers[0].sources[0].windows.iter().any(|a| a.n > 0);
        if any {
            return None;
        }
        Some(if sim_seconds < self.steady_from {
            format!(
                "run shorter than the steady window (it starts at {:.1} s: the end of start-up \
                 plus two PASF periods; the run ended at {:.1} s)",
                self.steady_from, sim_seconds
            )
        } else {
            "the arm stopped before any window began".into()
        })
    }
}
