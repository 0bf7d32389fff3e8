//! [`Sim`]: a run one tick at a time. [`crate::sim::run`] is `Sim::new`, [`Sim::run`] and
//! [`Sim::finish`]; a caller that wants to look between ticks, or to supply the currents
//! itself (a controller outside Rust, a slower control rate), steps it instead.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::contact::ContactForces;
use crate::control::{Commands, JointTick};
use crate::scenario::{Profile, ScenarioError, Setup};
use crate::sim::controller::{ArmController, JointLaws};
use crate::sim::stages::Stages;
use crate::sim::summary::{Ending, RecordingTotals, Summary};
use crate::sim::{RunOptions, SinkReport, TickSink, emit};
use crate::twin::JointState;

/// What the controller has at the present tick: the same data an [`crate::sim::ArmInput`]
/// carries. Slices are per joint, URDF order.
#[derive(Debug, Clone, Copy)]
pub struct Sensed<'a> {
    /// Time of the next tick's sample (s).
    pub t: f64,
    /// Ticks run so far.
    pub tick: u64,
    /// Encoder angles θ (rad, link side, quantized).
    pub theta: &'a [f64],
    /// The current references of the last tick (A).
    pub currents: &'a [f64],
    /// The scenario's commands at the last tick's sample (the coming tick's once
    /// [`Sim::upcoming_commands`] has evaluated them).
    pub commands: &'a [Commands],
    /// The controller's per-joint outputs of the last tick (its estimates).
    pub ticks: &'a [JointTick],
}

/// Currents (or signal values) handed to [`Sim::step_with`] that do not fit the arm (or the
/// declared signals).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WrongCurrents {
    /// Not one current per joint.
    #[error("{got} currents for a {joints}-joint arm")]
    Currents {
        /// How many were given.
        got: usize,
        /// How many the arm has.
        joints: usize,
    },
    /// Not one value per declared signal.
    #[error("{got} signal values for {declared} declared signals")]
    Signals {
        /// How many were given.
        got: usize,
        /// How many were declared ([`Sim::with_signals`]).
        declared: usize,
    },
}

/// A run of a built scenario, a tick at a time.
///
/// ```no_run
/// use patwin::sim::Sim;
///
/// // The scenario's own controller (here PVAF), recorded, to the end:
/// let mut sim = Sim::from_file("scenarios/pvaf.json".as_ref(), None)?
///     .recording("runs/pvaf.mcap");
/// sim.run();
/// let summary = sim.finish();
/// println!("{:?}", summary.ending);
/// # Ok::<(), patwin::scenario::ScenarioError>(())
/// ```
///
/// A controller of one's own, a PD with gravity compensation on every joint, stepped for
/// 0.1 s (the verdict grades it like a built-in one):
///
/// ```
/// use patwin::sim::{ArmInput, Sim};
///
/// let mut last: Vec<f64> = Vec::new();
/// let pd = move |input: &ArmInput<'_>, currents: &mut [f64]| {
///     let tau_g = input.model.gravity_torques(input.theta);
///     if last.is_empty() {
///         last = input.theta.to_vec();
///     }
///     let (kp, kd) = (400.0, 1.0); // N m/rad, N m s/rad
///     for j in 0..currents.len() {
///         let c = &input.commands[j];
///         let e = c.theta_p + c.theta_a - input.theta[j];
///         let v = (input.theta[j] - last[j]) / input.ts; // backward difference (rad/s)
///         let drive = &input.joints[j].nominal;
///         currents[j] = (tau_g[j] + kp * e - kd * v) / (drive.gear_ratio * drive.ktn);
///     }
///     last.copy_from_slice(input.theta);
/// };
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/position.json");
/// let mut sim = Sim::from_file(path.as_ref(), Some(0.1))?.with_controller(pd);
/// sim.step_n(1000);
/// assert_eq!(sim.sensed().tick, 1000);
/// assert!(sim.truth().position.iter().all(|q| q.is_finite()));
/// let summary = sim.finish();
/// assert_eq!(summary.steps, 1000);
/// # Ok::<(), patwin::scenario::ScenarioError>(())
/// ```
pub struct Sim<'a> {
    setup: Setup,
    st: Stages,
    controller: Box<dyn ArmController + 'a>,
    sinks: Vec<Box<dyn TickSink + 'a>>,
    interrupt: Option<Arc<AtomicBool>>,
    progress: Option<&'a mut dyn FnMut(f64)>,
    measure: bool,
    costs: Vec<[f32; 3]>,
    ending: Ending,
    opened: bool,
    /// The coming tick's commands are already evaluated ([`Sim::upcoming_commands`]).
    sensed_ahead: bool,
    steps: u64,
    steps_total: u64,
    tf_every: u64,
    progress_every: u64,
    started: Instant,
}

impl<'a> Sim<'a> {
    /// Reads and builds the scenario at `path` ([`Setup::from_file`]); `duration` (s)
    /// overrides its duration.
    pub fn from_file(path: &Path, duration: Option<f64>) -> Result<Sim<'a>, ScenarioError> {
        Self::from_file_as(path, duration, None)
    }

    /// As [`Sim::from_file`], under the realism profile `realism` instead of the scenario's
    /// `realism` block ([`Setup::from_file_as`]).
    pub fn from_file_as(
        path: &Path,
        duration: Option<f64>,
        realism: Option<Profile>,
    ) -> Result<Sim<'a>, ScenarioError> {
        Ok(Sim::new(
            Setup::from_file_as(path, duration, realism)?,
            RunOptions::default(),
        ))
    }

    /// A run of `setup` with `opts` (its sinks, interrupt flag, progress callback and
    /// controller; without one, the scenario's [`JointLaws`]). The sinks are opened at the
    /// first tick (or at [`Sim::finish`] when none runs).
    pub fn new(mut setup: Setup, opts: RunOptions<'a>) -> Sim<'a> {
        let ts = setup.scenario.ts_s;
        let mut st = Stages::new(&setup);
        let controller: Box<dyn ArmController + 'a> = opts
            .controller
            .unwrap_or_else(|| Box::new(built_in_laws(&mut setup)));
        st.declare_signals(controller.signals());
        Sim {
            steps_total: (setup.duration_s / ts).round() as u64,
            tf_every: ((1.0 / setup.scenario.record.tf_rate_hz) / ts)
                .round()
                .max(1.0) as u64,
            progress_every: ((0.05 / ts).round() as u64).max(1),
            setup,
            st,
            controller,
            sinks: opts.sinks,
            interrupt: opts.interrupt,
            progress: opts.progress,
            measure: opts.measure,
            costs: Vec::new(),
            ending: Ending::Completed,
            opened: false,
            sensed_ahead: false,
            steps: 0,
            started: Instant::now(),
        }
    }

    /// Runs `controller` in place of the scenario's own (before the first tick). Its named
    /// signals ([`ArmController::signals`]) are recorded as `/signals`.
    pub fn with_controller(mut self, controller: impl ArmController + 'a) -> Self {
        self.st.declare_signals(controller.signals());
        self.controller = Box::new(controller);
        self
    }

    /// Declares named signals for a caller that computes the currents itself (before the
    /// first tick): [`Sim::step_with_signals`] hands their values with each tick's currents,
    /// recorded as `/signals`. Replaces the controller's own declaration.
    pub fn with_signals(mut self, signals: Vec<crate::record::SignalSpec>) -> Self {
        self.st.declare_signals(signals);
        self
    }

    /// The named signals this run records (`/signals`), as declared.
    pub fn signals(&self) -> &[crate::record::SignalSpec] {
        &self.st.signal_specs
    }

    /// Adds a sink (before the first tick).
    pub fn with_sink(mut self, sink: impl TickSink + 'a) -> Self {
        self.sinks.push(Box::new(sink));
        self
    }

    /// Records the run to `path` ([`crate::sim::FileSink`]).
    pub fn recording(self, path: impl Into<std::path::PathBuf>) -> Self {
        self.with_sink(crate::sim::FileSink::new(path))
    }

    /// The setup being run (its scenario, robot, resolved joints).
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// True once the run has ended: its duration reached, or a divergence, an error or an
    /// interrupt stopped it. A protective stop does not end it (the arm stands braked).
    pub fn is_done(&self) -> bool {
        self.steps >= self.steps_total
            || matches!(
                self.ending,
                Ending::Diverged(_) | Ending::Failed(_) | Ending::Interrupted
            )
    }

    /// What the controller has now (after the last tick).
    pub fn sensed(&self) -> Sensed<'_> {
        Sensed {
            t: self.setup.twin.time(),
            tick: self.steps,
            theta: self.setup.twin.measured_positions(),
            currents: &self.st.currents,
            commands: self.st.commands(),
            ticks: &self.st.ticks,
        }
    }

    /// The scenario's commands for the coming tick, per joint: what its controller gets
    /// ([`ArmInput::commands`](crate::sim::ArmInput)), for a caller that computes the currents
    /// itself and hands them to [`Sim::step_with`] ([`Sim::sensed`]'s `commands` are the last
    /// tick's until this is called, then these). They are evaluated once: the tick uses them,
    /// so calling this changes nothing of the run. A command that cannot be evaluated (a tool
    /// path out of reach) ends the run as the tick would (`Failed`); the last ones are returned.
    pub fn upcoming_commands(&mut self) -> &[Commands] {
        if !self.sensed_ahead && !self.is_done() {
            match self.st.sense(&mut self.setup) {
                Ok(()) => self.sensed_ahead = true,
                Err(e) => self.ending = e,
            }
        }
        self.st.commands()
    }

    /// Marks the run as interrupted (Ctrl-C): nothing runs after it and the summary's ending
    /// is `Interrupted`, as for [`crate::sim::RunOptions::interrupt`] under [`Sim::run`]. A
    /// run that had already diverged or failed keeps that ending.
    pub fn interrupt(&mut self) {
        if !matches!(self.ending, Ending::Diverged(_) | Ending::Failed(_)) {
            self.ending = Ending::Interrupted;
        }
    }

    /// The twin's true joint state now (rad, rad/s, A, N m).
    pub fn truth(&self) -> &JointState {
        self.setup.twin.state()
    }

    /// The contact forces of the last step (N).
    pub fn contact(&self) -> &ContactForces {
        &self.st.forces
    }

    /// How the run stands (its ending so far: `Completed` while it runs normally).
    pub fn ending(&self) -> &Ending {
        &self.ending
    }

    /// One tick with the controller. False when the run had already ended (nothing ran).
    pub fn step(&mut self) -> bool {
        self.tick(None)
    }

    /// Up to `n` ticks with the controller; the number run (fewer when the run ends).
    pub fn step_n(&mut self, n: u64) -> u64 {
        let mut k = 0;
        while k < n && self.tick(None) {
            k += 1;
        }
        k
    }

    /// One tick with the caller's current references `currents` (A, one per joint) instead
    /// of the controller's; the same grading, safety monitor and recording (the declared
    /// signals hold their last values). False when the run had already ended.
    pub fn step_with(&mut self, currents: &[f64]) -> Result<bool, WrongCurrents> {
        self.check_currents(currents)?;
        Ok(self.tick(Some((currents, None))))
    }

    /// As [`Sim::step_with`], with the values of the declared signals ([`Sim::with_signals`],
    /// one per signal, in their order) recorded at this tick.
    pub fn step_with_signals(
        &mut self,
        currents: &[f64],
        signals: &[f64],
    ) -> Result<bool, WrongCurrents> {
        self.check_currents(currents)?;
        let declared = self.st.signals.len();
        if signals.len() != declared {
            return Err(WrongCurrents::Signals {
                got: signals.len(),
                declared,
            });
        }
        Ok(self.tick(Some((currents, Some(signals)))))
    }

    fn check_currents(&self, currents: &[f64]) -> Result<(), WrongCurrents> {
        let joints = self.st.currents.len();
        if currents.len() != joints {
            return Err(WrongCurrents::Currents {
                got: currents.len(),
                joints,
            });
        }
        Ok(())
    }

    /// Runs to the end (its duration, a divergence, an error or the interrupt flag), calling
    /// the progress callback about 20 times per simulated second.
    pub fn run(&mut self) {
        while self.tick(None) {
            if self.steps.is_multiple_of(self.progress_every) {
                if let Some(p) = &mut self.progress {
                    p(self.setup.twin.time());
                }
                if self
                    .interrupt
                    .as_ref()
                    .is_some_and(|f| f.load(Ordering::SeqCst))
                {
                    self.ending = Ending::Interrupted;
                    break;
                }
            }
        }
    }

    /// Opens the sinks once, before the first tick.
    fn open(&mut self) {
        if self.opened {
            return;
        }
        self.opened = true;
        self.started = Instant::now();
        let info = super::run_info(&self.setup, &self.st);
        for sink in &mut self.sinks {
            if let Err(e) = sink.open(&info) {
                self.ending = Ending::Failed(e.into());
                break;
            }
        }
    }

    fn tick(&mut self, external: Option<(&[f64], Option<&[f64]>)>) -> bool {
        self.open();
        if self.is_done() {
            return false;
        }
        let k = self.steps;
        let (setup, st) = (&mut self.setup, &mut self.st);
        let t0 = Instant::now();
        if !std::mem::take(&mut self.sensed_ahead)
            && let Err(e) = st.sense(setup)
        {
            self.ending = e;
            return false;
        }
        st.control(setup, self.controller.as_mut(), k, external);
        st.observe(setup);
        let t1 = Instant::now();
        st.actuate(setup);
        st.step(setup);
        if let Some(e) = st.contact(setup) {
            self.ending = e;
        }
        self.steps = k + 1;
        let t2 = Instant::now();
        if !self.sinks.is_empty() {
            let with_poses =
                k.is_multiple_of(self.tf_every) || matches!(self.ending, Ending::Diverged(_));
            if let Err(e) = emit::emit(setup, st, &mut self.sinks, with_poses) {
                self.ending = Ending::Failed(e.into());
            }
        }
        if self.measure {
            let t3 = Instant::now();
            self.costs.push([
                (t2 - t1).as_secs_f32() * 1e6,
                (t1 - t0).as_secs_f32() * 1e6,
                (t3 - t2).as_secs_f32() * 1e6,
            ]);
        }
        !matches!(self.ending, Ending::Diverged(_) | Ending::Failed(_))
    }

    /// Ends the run: closes the sinks (a recording is finalized) and grades it, exactly as
    /// [`crate::sim::run`] does.
    pub fn finish(mut self) -> Summary {
        self.open();
        let mut recording: Option<RecordingTotals> = None;
        let mut extras = Vec::new();
        for sink in &mut self.sinks {
            match sink.close() {
                Ok(SinkReport::Recording(r)) => recording = recording.or(Some(r)),
                Ok(SinkReport::Extra(x)) => extras.push(x),
                Ok(SinkReport::Nothing) => {}
                Err(e) => {
                    if !matches!(self.ending, Ending::Failed(_)) {
                        self.ending = Ending::Failed(e.into());
                    }
                }
            }
        }
        let wall_seconds = self.started.elapsed().as_secs_f64();
        let tick_us = self.measure.then(|| super::median_costs(&mut self.costs));
        let mut summary = super::finish(
            self.setup,
            self.st,
            self.ending,
            self.steps,
            wall_seconds,
            recording,
            tick_us,
        );
        summary.sinks = extras;
        summary
    }
}

/// The scenario's own controller: its joint laws, built with the setup (moved out of it).
pub(crate) fn built_in_laws(setup: &mut Setup) -> JointLaws {
    let gravity_only = setup.scenario.control.off.then(|| {
        setup
            .joint_params
            .iter()
            .map(|p| 1.0 / (p.nominal.gear_ratio * p.nominal.ktn))
            .collect()
    });
    JointLaws::new(std::mem::take(&mut setup.controllers), gravity_only)
}
