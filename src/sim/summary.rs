//! The summary of a run (`run --summary`, `run --json`): the contract of docs/interfaces.md plus a
//! few more keys.

use serde::Serialize;

use crate::contact::{ForceLimit, Trip};
use crate::sim::conditions::{ContactHistory, WindowSaturation};
use crate::sim::objectives::{Objective, Verdict, percent};

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "reason")]
pub enum Ending {
    /// Ran to the end.
    Completed,
    /// A safety limit tripped (the run continued to the end with the arm stopped).
    ProtectiveStop,
    /// The twin diverged (non-finite state or a joint past its velocity limit).
    Diverged(String),
    /// Ctrl-C (SIGINT/SIGTERM).
    Interrupted,
    /// An error stopped the run (e.g. the recording failed).
    Failed(RunFailure),
}

/// The error that stopped a run ([`Ending::Failed`]), kept typed for a caller to match on; the
/// summary's JSON carries its one-line message.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RunFailure {
    /// A sink failed: the recording (its file, and why), the live view, a user's own.
    #[error(transparent)]
    Sink(std::sync::Arc<crate::sim::SinkError>),
    /// The scenario's commands could not be evaluated at the tick's time.
    #[error(transparent)]
    Commands(crate::scenario::CommandError),
}

impl From<crate::sim::SinkError> for RunFailure {
    fn from(e: crate::sim::SinkError) -> Self {
        Self::Sink(std::sync::Arc::new(e))
    }
}

/// Two failures are the same when they say the same (a sink's error has no equality).
impl PartialEq for RunFailure {
    fn eq(&self, other: &Self) -> bool {
        self.to_string() == other.to_string()
    }
}

impl Serialize for RunFailure {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// Why an experiment failed: a category a program can match on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// An objective over its limit.
    Objective,
    /// An objective whose reference was below its floor: the experiment did not show it.
    NotGraded,
    /// No objective was graded at all.
    NoObjectives,
    /// A protective stop the scenario did not expect (or an expected one that did not come).
    ProtectiveStop,
    /// A joint's current at its limit for more than [`crate::sim::conditions::SATURATION_LIMIT`]
    /// of a graded window.
    Saturation,
    /// A lift-off and re-contact at the wall or the hand that the scenario did not expect.
    Recontact,
    /// The twin diverged.
    Diverged,
    /// The run did not end by itself (an error, Ctrl-C).
    Ended,
}

/// One reason an experiment failed.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    /// Which kind of failure.
    pub kind: FailureKind,
    /// What failed, in words: the objective's name or the condition, and the numbers.
    pub what: String,
}

/// The safety limits in force.
#[derive(Debug, Clone, Serialize)]
pub struct SafetySummary {
    /// `None`: the monitor of that body is off.
    pub operator: Option<ForceLimit>,
    /// The wall's limit (`None`: the monitor of that body is off).
    pub wall: Option<ForceLimit>,
    /// Plain words on what is off and why it may be.
    pub note: String,
}

/// The recording's totals.
#[derive(Debug, Clone, Serialize)]
pub struct RecordingTotals {
    /// The recording's file.
    pub path: String,
    /// Messages written, all topics.
    pub messages: u64,
    /// File size (bytes).
    pub bytes: u64,
    /// How often the loop waited for the recorder (back-pressure; nothing is dropped).
    pub waits: u64,
}

/// How often a joint's current sat at its limit.
#[derive(Debug, Clone, Serialize)]
pub struct JointSaturation {
    /// Joint name.
    pub joint: String,
    /// Ticks with the applied current at the limit (before a protective stop).
    pub ticks: u64,
    /// `ticks` over all ticks of the run.
    pub fraction: f64,
}

/// Median cost per tick (µs).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct TickCost {
    /// Physics step (µs).
    pub physics: f64,
    /// Controllers (µs).
    pub control: f64,
    /// Recording (µs).
    pub recording: f64,
    /// The whole tick (µs).
    pub total: f64,
}

/// The summary of one run.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Control type in use (e.g. "pvaf").
    pub control: String,
    /// Simulated time (s).
    pub sim_seconds: f64,
    /// Ticks simulated.
    pub steps: u64,
    /// Wall-clock time of the run (s).
    pub wall_seconds: f64,
    /// `sim_seconds / wall_seconds` (above 1: faster than real time).
    pub realtime_factor: f64,
    /// Largest normal force of the wall on the arm (N, physics engine).
    pub max_wall_force_n: f64,
    /// Largest force between the operator and the arm (N, physics engine).
    pub max_operator_force_n: f64,
    /// Number of protective stops (0 or 1: a stop lasts to the end of the run).
    pub protective_stops: u32,
    /// The protective stop, if the safety monitor tripped.
    pub protective_stop: Option<Trip>,
    /// The safety limits in force.
    pub safety: SafetySummary,
    /// How the run ended.
    pub ending: Ending,
    /// Table I's objectives, graded from the truth and from the estimates.
    pub objectives: Vec<Objective>,
    /// The controller's estimates against the truth, per controlled joint (steady window).
    pub estimators: Vec<crate::sim::EstimatorErrors>,
    /// Why `objectives` is empty, when it is.
    pub objectives_note: Option<String>,
    /// Current saturation per joint (all joints, URDF order).
    pub saturation: Vec<JointSaturation>,
    /// Current saturation per graded window (its whole span): the worst joint.
    pub saturation_windows: Vec<WindowSaturation>,
    /// The wall's contact with the arm: first contact, lift-offs, re-contacts and their peaks.
    pub wall_contact: ContactHistory,
    /// The operator's.
    pub operator_contact: ContactHistory,
    /// ISO/TS 15066 power and force limiting of a touching body region: the worst ratio of
    /// the approach speed to the permissible speed over the run (`None` without a touch or
    /// an approach).
    pub power_force_limiting: Option<crate::contact::PflWorst>,
    /// The touch's first contact as an impact: speed, effective masses, ISO/TS 15066's peak
    /// v√(μk) beside the measured one, duration.
    pub impact: Option<crate::contact::ImpactReport>,
    /// Why the run failed as an experiment; empty when it passed.
    pub failures: Vec<Failure>,
    /// What a user must know: saturated joints, missing objectives.
    pub warnings: Vec<String>,
    /// The recording's totals, when the run was recorded.
    pub recording: Option<RecordingTotals>,
    /// The reports of the sinks that `sim` does not know ([`crate::sim::SinkExtra`]: the
    /// live view's under `live`), each at the top level under its key.
    #[serde(flatten, serialize_with = "sink_map")]
    pub sinks: Vec<std::sync::Arc<dyn crate::sim::SinkExtra>>,
    /// Per-tick costs, when measured (bench).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tick_us: Option<TickCost>,
}

/// Width the summary table keeps to (folding longer lines).
pub const TABLE_WIDTH: usize = 80;

/// `label` in a 13-column margin, then `text` folded at word boundaries to `width` columns,
/// continuation lines indented to the margin.
fn fold(label: &str, text: &str, width: usize) -> String {
    let margin = 13;
    let mut out = format!("{label:<margin$}");
    let mut col = margin.max(label.len());
    let mut first = true;
    for word in text.split(' ') {
        if !first && col + 1 + word.chars().count() > width {
            out.push('\n');
            out.push_str(&" ".repeat(margin));
            col = margin;
        } else if !first {
            out.push(' ');
            col += 1;
        }
        out.push_str(word);
        col += word.chars().count();
        first = false;
    }
    out.push('\n');
    out
}

/// A joint name without its `joint_` prefix (`joint_1_s` -> `1_s`).
fn short_joint(name: &str) -> &str {
    name.strip_prefix("joint_").unwrap_or(name)
}

impl Summary {
    /// (passed, failed) objectives.
    pub fn verdict_counts(&self) -> (usize, usize) {
        let count = |v| self.objectives.iter().filter(|o| o.verdict == v).count();
        (count(Verdict::Pass), count(Verdict::Fail))
    }

    /// True when the run passed as an experiment: at least one objective graded, none over
    /// its limit or below its floor, and no failing condition (see [`Summary::failures`]).
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    /// True when the run ended in a protective stop the scenario did not expect, or in one
    /// outside the scenario's events where it expects one (exit 3).
    pub fn unexpected_stop(&self) -> bool {
        self.failures
            .iter()
            .any(|f| f.kind == FailureKind::ProtectiveStop && self.protective_stop.is_some())
    }

    /// A human-readable table.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let mut line = |label: &str, text: &str| s.push_str(&fold(label, text, TABLE_WIDTH));
        line("scenario", &format!("{} ({})", self.scenario, self.control));
        line(
            "simulated",
            &format!(
                "{:.3} s in {:.2} s wall ({} steps, {:.1}x real time)",
                self.sim_seconds, self.wall_seconds, self.steps, self.realtime_factor
            ),
        );
        let ending = match &self.ending {
            Ending::Completed => "completed".to_string(),
            Ending::ProtectiveStop => "protective stop".to_string(),
            Ending::Diverged(r) => format!("diverged: {r}"),
            Ending::Interrupted => "interrupted".to_string(),
            Ending::Failed(r) => format!("failed: {r}"),
        };
        line("ending", &ending);
        line("wall force", &format!("max {:.1} N", self.max_wall_force_n));
        line(
            "operator",
            &format!("max {:.1} N", self.max_operator_force_n),
        );
        if let Some(i) = &self.impact {
            line(
                "impact",
                &format!(
                    "at {:.4} s on {} at {:.3} m/s: peak {:.1} N (sensor {:.1} N) over {:.1} ms{}; \
                     ISO/TS 15066 v*sqrt(mu k) = {:.1} N with m_R {:.2} kg, m_H {:.2} kg, \
                     k {:.0} N/mm",
                    i.time_s,
                    i.link,
                    i.speed_m_per_s,
                    i.peak_n,
                    i.sensed_peak_n,
                    i.duration_s * 1e3,
                    if i.ended { "" } else { " (still touching)" },
                    i.predicted_peak_n,
                    i.robot_mass_kg,
                    i.region_mass_kg,
                    i.stiffness_n_per_m / 1e3
                ),
            );
        }
        if let Some(w) = &self.power_force_limiting {
            line(
                "PFL",
                &format!(
                    "worst approach {:.2} of ISO/TS 15066's permissible speed: {:.3} m/s against \
                     v_max {:.3} m/s (m_R {:.2} kg) on {} at {:.4} s",
                    w.ratio, w.speed_m_per_s, w.v_max_m_per_s, w.robot_mass_kg, w.link, w.time_s
                ),
            );
        }
        match &self.protective_stop {
            Some(t) => line(
                "safety",
                &format!(
                    "STOP at {:.4} s: {} {:.1} N, {}",
                    t.time_s, t.body, t.force_n, t.reason
                ),
            ),
            None => line("safety", &self.safety.note),
        }
        if let Some(r) = &self.recording {
            line(
                "recording",
                &format!(
                    "{} ({:.1} MiB, {} messages, {} waits)",
                    r.path,
                    r.bytes as f64 / (1024.0 * 1024.0),
                    r.messages,
                    r.waits
                ),
            );
        }
        for x in &self.sinks {
            if let Some(text) = x.summary_line() {
                line(x.key(), &text);
            }
        }
        for w in &self.warnings {
            line("warning", w);
        }
        for e in &self.estimators {
            line(
                "estimator",
                &format!(
                    "{}: RTOB {:.3} N m rms (max {:.3}); encoder PASF periodic {:.2e}, \
                     aperiodic {:.2e} rad rms",
                    short_joint(&e.joint),
                    e.rtob_n_m.rms,
                    e.rtob_n_m.max,
                    e.position_periodic_rad.rms,
                    e.position_aperiodic_rad.rms
                ),
            );
        }
        if !self.objectives.is_empty() {
            let _ = writeln!(
                s,
                "objectives, graded from the truth (rms error; relative: truth, estimate; limit)"
            );
            for o in &self.objectives {
                let (rms, units) = match &o.task {
                    Some(t) => (t.rms_error, t.units),
                    None => (o.truth.rms_error, o.units),
                };
                let name = o.label().replace("(event ", "(ev ").replace(" s)", ")");
                let rms = if rms != 0.0 && rms.abs() < 0.01 {
                    format!("{rms:.2e}")
                } else {
                    format!("{rms:.4}")
                };
                let _ = writeln!(
                    s,
                    " {:<38} {:>9} {:<3} {:>6} {:>6} {:>5.1}%{} {}",
                    name,
                    rms,
                    units.replace("N m", "Nm"),
                    percent(o.truth.relative_rms_error),
                    percent(o.estimate.relative_rms_error),
                    100.0 * o.threshold,
                    if o.threshold_set_by_scenario {
                        "*"
                    } else {
                        " "
                    },
                    o.verdict.label()
                );
                for b in &o.blind {
                    let text = format!("{:.2} % of the reference: {}", 100.0 * b.relative, b.cause);
                    s.push_str(&fold("  blind", &text, TABLE_WIDTH));
                }
            }
            if self.objectives.iter().any(|o| o.threshold_set_by_scenario) {
                let _ = writeln!(s, " * limit set by the scenario");
            }
        }
        let mut line = |label: &str, text: &str| s.push_str(&fold(label, text, TABLE_WIDTH));
        for (label, h) in [
            ("wall", &self.wall_contact),
            ("operator", &self.operator_contact),
        ] {
            if !h.recontacts.is_empty() {
                let first = &h.recontacts[0];
                line(
                    "re-contact",
                    &format!(
                        "{label}: {} (first at {:.4} s after {:.1} ms off, peak {:.1} N; worst \
                         peak {:.1} N)",
                        h.recontacts.len(),
                        first.time_s,
                        1e3 * first.gap_s,
                        first.peak_n,
                        h.worst_peak_n()
                    ),
                );
            }
        }
        if self.failures.is_empty() {
            let (pass, _) = self.verdict_counts();
            line("verdict", &format!("PASS ({pass} objectives)"));
        } else {
            let (pass, fail) = self.verdict_counts();
            line(
                "verdict",
                &format!(
                    "FAIL ({pass} pass, {fail} fail; {} reason{})",
                    self.failures.len(),
                    if self.failures.len() == 1 { "" } else { "s" }
                ),
            );
            for f in &self.failures {
                line("  fails", &f.what);
            }
        }
        s
    }
}

/// The sinks' reports as one map, key by key (flattened into the summary).
fn sink_map<S: serde::Serializer>(
    sinks: &[std::sync::Arc<dyn crate::sim::SinkExtra>],
    ser: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = ser.serialize_map(Some(sinks.len()))?;
    for x in sinks {
        map.serialize_entry(x.key(), &x.to_json())?;
    }
    map.end()
}

impl Summary {
    /// The report of the sink whose report has type `T` (the live view's
    /// `LiveSummary`, a user's own), if one ran.
    pub fn sink_report<T: crate::sim::SinkExtra>(&self) -> Option<&T> {
        self.sinks.iter().find_map(|x| {
            let any: &dyn std::any::Any = x.as_ref();
            any.downcast_ref::<T>()
        })
    }
}
