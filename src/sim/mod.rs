//! The tick loop, the one place that wires truth and beliefs:
//! sense -> control -> observe -> actuate -> step -> contact -> emit ([`stages`], [`emit`]).
//!
//! Time stamps: tick k senses at `t_k = k·ts`, computes the currents that act during
//! `(t_k, t_k+1]`, steps the physics, and is recorded at `t_k+1` with the true state and the
//! contact forces of that interval and the controller signals computed at `t_k`.

pub mod conditions;
pub mod controller;
mod emit;
pub mod objectives;
mod session;
pub mod sink;
mod stages;
pub mod summary;
pub mod truth;
pub mod verdict;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::scenario::Setup;
use stages::Stages;

pub use crate::record::{RunInfo, SignalSpec};
pub use controller::{ArmController, ArmInput, JointLaws};
pub use objectives::{
    BlindSpot, Evaluator, EvaluatorSpec, Grade, GradedWindow, Kind, Objective, Part,
    PrescribedMotion, Signals, ThresholdOverride, Verdict, graded_windows, prescribed_angle,
    settling,
};
pub(crate) use session::built_in_laws;
pub use session::{Sensed, Sim, WrongCurrents};
pub use sink::{FileSink, ObserverSink, SinkError, SinkExtra, SinkReport, TickHeader, TickSink};
pub use summary::{
    Ending, Failure, FailureKind, JointSaturation, RunFailure, SafetySummary, Summary, TickCost,
};
pub use truth::{ErrorStats, EstimatorErrors, EstimatorGrader, TruthObserver};

/// A joint whose current sits at its limit for more than this fraction of the ticks gets a
/// warning in the summary: its response is clipped, not controlled.
pub const SATURATION_WARNING: f64 = 0.01;

/// A joint moving faster than its velocity limit times this margin ends the run as diverged.
pub const VELOCITY_MARGIN: f64 = 1.5;

/// How to run.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// What consumes the ticks (none: nothing is built for them, the fastest run).
    pub sinks: Vec<Box<dyn TickSink + 'a>>,
    /// Set from a signal handler to stop the run (the sinks are closed: a recording is
    /// finalized).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Called about 20 times per simulated second with the simulated time (s).
    pub progress: Option<&'a mut dyn FnMut(f64)>,
    /// Measure the cost of physics, control and recording per tick (bench).
    pub measure: bool,
    /// The arm's controller; `None`: the scenario's own ([`JointLaws`]).
    pub controller: Option<Box<dyn ArmController + 'a>>,
}

impl<'a> RunOptions<'a> {
    /// Records to `path` ([`FileSink`]).
    pub fn recording(path: impl Into<PathBuf>) -> Self {
        Self::default().with_sink(FileSink::new(path))
    }

    /// Adds a sink.
    pub fn with_sink(mut self, sink: impl TickSink + 'a) -> Self {
        self.sinks.push(Box::new(sink));
        self
    }

    /// Runs `controller` in place of the scenario's own.
    pub fn with_controller(mut self, controller: impl ArmController + 'a) -> Self {
        self.controller = Some(Box::new(controller));
        self
    }

    /// Adds an [`ObserverSink`] calling `f` with every tick.
    pub fn observe(self, f: impl FnMut(&crate::record::tick::Tick) + 'a) -> Self {
        self.with_sink(ObserverSink(f))
    }
}

/// Runs a built scenario to its end (or to a protective stop's end, a divergence, an
/// interrupt or an error). Never panics on bad numbers: a divergence is an ending.
pub fn run(setup: Setup, opts: RunOptions) -> Summary {
    let mut sim = Sim::new(setup, opts);
    sim.run();
    sim.finish()
}

fn run_info(setup: &Setup, st: &Stages) -> RunInfo {
    let link_names: Vec<String> = setup
        .description
        .links
        .iter()
        .map(|l| l.name.clone())
        .collect();
    RunInfo {
        urdf_text: setup.description.urdf_text.clone(),
        scenario_json: serde_json::to_string_pretty(&setup.scenario).unwrap_or_default(),
        joint_names: st.names.clone(),
        controlled_joints: st.controlled_names.clone(),
        base_frame: link_names[0].clone(),
        link_names,
        scene: emit::scene(setup),
        contact_links: setup.environment.contact_names().to_vec(),
        task_axes: st.task_space.axes().iter().map(|a| a.to_string()).collect(),
        arc_radius_m: match st.task_space {
            crate::scenario::TaskSpace::Arc { radius_m, .. } => Some(radius_m),
            _ => None,
        },
        has_operator: setup.environment.operator().is_some(),
        has_wall: setup.environment.wall().is_some(),
        signals: st.signal_specs.clone(),
        record_every: crate::scenario::spec::RecordSpec::every_ticks(
            setup.scenario.record.rate_hz,
            setup.scenario.ts_s,
        )
        .unwrap_or(1),
    }
}

/// The summary of a run that ended.
fn finish(
    setup: Setup,
    st: Stages,
    mut ending: Ending,
    steps: u64,
    wall_seconds: f64,
    recording: Option<summary::RecordingTotals>,
    tick_us: Option<TickCost>,
) -> Summary {
    let s = &setup.scenario;
    let ts = s.ts_s;
    let sim_seconds = steps as f64 * ts;
    let trip = setup.environment.trip().cloned();
    if trip.is_some() && ending == Ending::Completed {
        ending = Ending::ProtectiveStop;
    }
    let safety = SafetySummary {
        operator: setup.environment.operator_limit(),
        wall: s.safety.wall,
        note: safety_note(&setup),
    };
    let saturation: Vec<JointSaturation> = st
        .names
        .iter()
        .zip(&st.saturated_ticks)
        .map(|(name, &ticks)| JointSaturation {
            joint: name.clone(),
            ticks,
            fraction: if steps > 0 {
                ticks as f64 / steps as f64
            } else {
                0.0
            },
        })
        .collect();
    let mut warnings: Vec<String> = s.warnings();
    warnings.extend(
        saturation
            .iter()
            .filter(|x| x.fraction > SATURATION_WARNING)
            .map(|x| {
                format!(
                    "{} at its current limit {:.1} % of the time: its response is clipped",
                    x.joint,
                    100.0 * x.fraction
                )
            }),
    );
    let objectives = st
        .evaluator
        .as_ref()
        .map(|e| e.objectives())
        .unwrap_or_default();
    let objectives_note = match &st.evaluator {
        Err(e) => Some(format!("the objectives could not be set up: {e}")),
        Ok(_) if objectives.is_empty() && matches!(ending, Ending::Diverged(_)) => Some(format!(
            "the run diverged at {sim_seconds:.2} s, before any graded window began"
        )),
        Ok(e) if objectives.is_empty() => e.empty_reason(sim_seconds),
        Ok(_) => None,
    };
    if let Some(note) = &objectives_note {
        warnings.push(format!("no objectives: {note}"));
    }
    let saturation_windows = st.saturation.report(&st.names);
    let failures = verdict::failures(
        s,
        &ending,
        trip.as_ref(),
        &objectives,
        objectives_note.as_deref(),
        &saturation_windows,
        &[
            (crate::scenario::ContactBody::Wall, &st.wall_contact),
            (crate::scenario::ContactBody::Operator, &st.operator_contact),
        ],
    );
    Summary {
        scenario: s.name.clone(),
        control: s.control.control_type.to_string(),
        sim_seconds,
        steps,
        wall_seconds,
        realtime_factor: if wall_seconds > 0.0 {
            sim_seconds / wall_seconds
        } else {
            0.0
        },
        max_wall_force_n: st.max_wall,
        max_operator_force_n: st.max_op,
        power_force_limiting: setup
            .environment
            .power_force_limiting()
            .and_then(|p| p.worst().cloned()),
        impact: setup
            .environment
            .power_force_limiting()
            .and_then(|p| p.impact().cloned()),
        protective_stops: trip.is_some() as u32,
        protective_stop: trip,
        safety,
        ending,
        objectives,
        objectives_note,
        estimators: st.estimator_grader.errors(&st.controlled_names),
        saturation,
        saturation_windows,
        wall_contact: st.wall_contact.clone(),
        operator_contact: st.operator_contact.clone(),
        failures,
        warnings,
        recording,
        tick_us,
        sinks: Vec::new(),
    }
}

fn safety_note(setup: &Setup) -> String {
    let s = &setup.scenario.safety;
    let mut parts = Vec::new();
    match (
        setup.environment.operator_limit(),
        setup.environment.operator().is_some(),
    ) {
        (Some(l), true) => parts.push(format!(
            "operator limit {} N transient, {} N quasi-static after {} s of contact{}",
            l.transient_n,
            l.quasi_static_n,
            l.quasi_static_s,
            match s.operator {
                crate::contact::OperatorLimit::BodyRegion => format!(
                    " (ISO/TS 15066 {})",
                    setup
                        .environment
                        .operator()
                        .map_or("", |o| o.params.body_region.name())
                ),
                _ => String::new(),
            }
        )),
        (None, true) => {
            parts.push("operator limit OFF (this scenario switches it off)".to_string())
        }
        (_, false) => parts.push("no operator".to_string()),
    }
    match (s.wall, setup.environment.wall().is_some()) {
        (Some(l), true) => parts.push(format!("wall limit {} N", l.transient_n)),
        (None, true) => parts.push("wall limit off (a workpiece, not a person)".to_string()),
        (_, false) => {}
    }
    parts.join("; ")
}

fn median_costs(costs: &mut [[f32; 3]]) -> TickCost {
    let median = |v: &mut Vec<f32>| -> f64 {
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2] as f64
    };
    let mut cols: [Vec<f32>; 4] = Default::default();
    for c in costs.iter() {
        cols[0].push(c[0]);
        cols[1].push(c[1]);
        cols[2].push(c[2]);
        cols[3].push(c[0] + c[1] + c[2]);
    }
    let [mut a, mut b, mut c, mut d] = cols;
    TickCost {
        physics: median(&mut a),
        control: median(&mut b),
        recording: median(&mut c),
        total: median(&mut d),
    }
}
