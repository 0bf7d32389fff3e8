//! The stages of one tick, in order: [`Stages::sense`] -> [`Stages::control`] ->
//! [`Stages::observe`] -> [`Stages::actuate`] -> [`Stages::step`] -> [`Stages::contact`]; the
//! emit stage ([`super::emit`]) hands the result to the sinks.
//!
//! [`Stages`] holds what lives from tick to tick besides the setup: the buffers of the loop,
//! the truth graders and the run's running maxima.

use crate::contact::ContactForces;
use crate::control::{Commands, ControlType, JointTick};
use crate::record::SignalSpec;
use crate::scenario::Setup;
use crate::sim::VELOCITY_MARGIN;
use crate::sim::conditions::{ContactHistory, SaturationMonitor};
use crate::sim::controller::{ArmController, ArmInput};
use crate::sim::objectives::{self, Evaluator, EvaluatorSpec, Signals};
use crate::sim::summary::{Ending, RunFailure};
use crate::sim::truth::{EstimatorGrader, TruthObserver};

/// The loop's state between ticks.
pub(super) struct Stages {
    n: usize,
    pub names: Vec<String>,
    pub controlled_names: Vec<String>,
    vel_limits: Vec<f64>,
    current_limits: Vec<f64>,
    /// The controller's currents of this tick (A), all joints.
    pub currents: Vec<f64>,
    /// The controller's currents of the tick before (A): its input `i_ref_prev`.
    currents_prev: Vec<f64>,
    /// The controller's outputs of this tick, all joints.
    pub ticks: Vec<JointTick>,
    /// The scenario's control type (the mode recorded for a controller that writes no ticks).
    control_type: ControlType,
    cmds_all: Vec<Commands>,
    tau_ext: Vec<f64>,
    estimates: Vec<Signals>,
    /// The objectives' grader, or why it could not be set up (the summary says so).
    pub evaluator: Result<Evaluator, crate::control::ControlError>,
    /// The truth's P/A parts (PASFs of the twin's true signals), graded beside the estimates.
    pub truth: TruthObserver,
    pub estimator_grader: EstimatorGrader,
    pub saturated_ticks: Vec<u64>,
    /// Current saturation per graded window's span.
    pub saturation: SaturationMonitor,
    /// The wall's and the operator's contacts with the arm (lift-offs, re-contacts).
    pub wall_contact: ContactHistory,
    pub operator_contact: ContactHistory,
    /// The operator touches (and can lift off); a grasp holds the arm and cannot.
    operator_touches: bool,
    pub max_wall: f64,
    pub max_op: f64,
    /// The commanded tool position at the start of the run (m, world).
    pub tool_start: nalgebra::Point3<f64>,
    /// The tool's true position at the start of the run (m, world), the origin of `/task`'s
    /// `tool_displacement`.
    pub tool_origin: nalgebra::Point3<f64>,
    /// The units the scenario states its commands in, for the recording's `task_*` fields.
    pub task_space: crate::scenario::TaskSpace,
    /// The contact forces of the last step.
    pub forces: ContactForces,
    /// The named signals the controller declared (`/signals`), and their values of this tick.
    pub signal_specs: Vec<SignalSpec>,
    pub signals: Vec<f64>,
}

impl Stages {
    pub fn new(setup: &Setup) -> Self {
        let s = &setup.scenario;
        let ts = s.ts_s;
        let n = setup.twin.dof();
        let m = setup.controlled.len();
        let names: Vec<String> = setup
            .description
            .joints
            .iter()
            .map(|j| j.name.clone())
            .collect();
        let controlled_names: Vec<String> =
            setup.controlled.iter().map(|&j| names[j].clone()).collect();
        // The controlled joints' PASF as their controllers were built with it (one for all).
        let pasf = &setup.joint_params[setup.controlled[0]].pasf;
        let steady_from = s.steady_from();
        // The impedance each controlled joint's controller was built with (resolved gains).
        let imp: Vec<(f64, f64, f64)> = setup
            .controlled
            .iter()
            .map(|&j| {
                let g = &setup.joint_params[j].gains;
                (g.mv, g.dv, g.kv)
            })
            .collect();
        let theta0: Vec<f64> = setup.controlled.iter().map(|&j| setup.q0[j]).collect();
        let preload = setup.commands.preload().to_vec();
        let overrides: Vec<objectives::ThresholdOverride> = s
            .verdict
            .objectives
            .iter()
            .map(|b| objectives::ThresholdOverride {
                objective: b.objective.clone(),
                window: b.window.clone(),
                threshold: b.threshold,
                why: b.why.clone(),
            })
            .collect();
        let per_controlled = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
            setup.controlled.iter().map(|&j| f(j)).collect()
        };
        let evaluator = Evaluator::new(&EvaluatorSpec {
            control: s.control.control_type,
            joints: &controlled_names,
            impedance: &imp,
            theta0: &theta0,
            preload: &preload,
            ts,
            steady_from,
            end: setup.duration_s,
            events: &s.events_s,
            arc_radius: setup.commands.arc_radius(),
            threshold: s.verdict.threshold,
            overrides: &overrides,
            torque_constant_error: &per_controlled(&|j| setup.realism.torque_constant_error[j]),
            gear_compliance: &per_controlled(&|j| {
                setup.twin.params().joints[j]
                    .flex
                    .map_or(0.0, |f| 1.0 / f.stiffness)
            }),
        });
        Stages {
            n,
            vel_limits: setup
                .description
                .joints
                .iter()
                .map(|j| j.velocity_limit)
                .collect(),
            current_limits: setup
                .twin
                .params()
                .joints
                .iter()
                .map(|p| p.motor.current_limit)
                .collect(),
            names,
            controlled_names,
            currents: vec![0.0; n],
            currents_prev: vec![0.0; n],
            ticks: vec![JointTick::measured(0.0, 0.0, s.control.control_type); n],
            control_type: s.control.control_type,
            cmds_all: vec![Commands::default(); n],
            tau_ext: vec![0.0; n],
            estimates: vec![Signals::default(); m],
            evaluator,
            truth: TruthObserver::new(pasf, ts, m)
                .expect("the controllers were built with these PASF parameters"),
            estimator_grader: EstimatorGrader::new(m, steady_from, &s.events_s),
            saturated_ticks: vec![0; n],
            saturation: SaturationMonitor::new(steady_from, setup.duration_s, &s.events_s, n, ts),
            wall_contact: ContactHistory::default(),
            operator_contact: ContactHistory::default(),
            operator_touches: setup.environment.operator().is_some_and(|o| o.is_touch()),
            max_wall: 0.0,
            max_op: 0.0,
            tool_start: setup.commands.tool_command(),
            tool_origin: nalgebra::Point3::from(
                setup
                    .twin
                    .frame_pose(setup.description.tool())
                    .translation
                    .vector,
            ),
            task_space: setup.commands.task_space(),
            forces: ContactForces::default(),
            signal_specs: Vec::new(),
            signals: Vec::new(),
        }
    }

    /// Declares the named signals of the run (before the first tick); their values start at 0.
    pub fn declare_signals(&mut self, specs: Vec<SignalSpec>) {
        self.signals = vec![0.0; specs.len()];
        self.signal_specs = specs;
    }

    /// The commands of the last sense, per joint (held joints: their initial angle).
    pub fn commands(&self) -> &[Commands] {
        &self.cmds_all
    }

    /// Sense: the commands of this instant.
    pub fn sense(&mut self, setup: &mut Setup) -> Result<(), Ending> {
        let t = setup.twin.time();
        setup
            .commands
            .eval(t)
            .map_err(|e| Ending::Failed(RunFailure::Commands(e)))?;
        let cmds = setup.commands.last();
        for j in 0..self.n {
            self.cmds_all[j] = Commands {
                theta_p: setup.q0[j],
                ..Commands::default()
            };
        }
        for (kk, &j) in setup.controlled.iter().enumerate() {
            self.cmds_all[j] = cmds[kk];
        }
        Ok(())
    }

    /// Control: the arm's controller from the sensed values (it knows its own last output,
    /// never the drive's current); `external` replaces it by the caller's currents and, when
    /// given, the values of the declared signals (otherwise they hold their last values).
    pub fn control(
        &mut self,
        setup: &Setup,
        controller: &mut dyn ArmController,
        tick: u64,
        external: Option<(&[f64], Option<&[f64]>)>,
    ) {
        let theta = setup.twin.measured_positions();
        std::mem::swap(&mut self.currents, &mut self.currents_prev);
        let writes_ticks = match external {
            Some((currents, signals)) => {
                self.currents.copy_from_slice(currents);
                if let Some(values) = signals {
                    self.signals.copy_from_slice(values);
                }
                false
            }
            None => {
                let input = ArmInput {
                    t: setup.twin.time(),
                    tick,
                    ts: setup.scenario.ts_s,
                    theta,
                    i_ref_prev: &self.currents_prev,
                    commands: &self.cmds_all,
                    controlled: &setup.controlled,
                    model: &setup.model,
                    joints: &setup.joint_params,
                };
                controller.step(&input, &mut self.currents, &mut self.ticks);
                if !self.signals.is_empty() {
                    controller.write_signals(&mut self.signals);
                }
                controller.writes_ticks()
            }
        };
        if !writes_ticks {
            for (j, tick) in self.ticks.iter_mut().enumerate() {
                *tick = JointTick::measured(theta[j], self.currents[j], self.control_type);
            }
        }
    }

    /// Observe: the truth at the sensing instant beside the estimates (the true state now and
    /// the external torques of the step that led here, what the RTOB saw), for the graders.
    pub fn observe(&mut self, setup: &Setup) {
        let t = setup.twin.time();
        self.tau_ext.iter_mut().for_each(|x| *x = 0.0);
        setup
            .environment
            .add_external_joint_torques(&setup.twin, &mut self.tau_ext);
        let st = setup.twin.state();
        let tr = &mut self.truth;
        let c = &setup.controlled;
        let signals = tr.observe(
            t,
            c.iter().map(|&j| st.position[j]),
            c.iter().map(|&j| st.velocity[j]),
            c.iter().map(|&j| -self.tau_ext[j]),
        );
        for (e, &j) in self.estimates.iter_mut().zip(c) {
            *e = Signals::from(&self.ticks[j]);
        }
        let running = !setup.twin.is_stopped();
        if let Ok(ev) = &mut self.evaluator {
            ev.push(t, setup.commands.last(), signals, &self.estimates, running);
        }
        self.estimator_grader
            .push(t, signals, &self.estimates, running);
    }

    /// Actuate: the currents to the drives; counts the joints at their current limit.
    pub fn actuate(&mut self, setup: &mut Setup) {
        setup.twin.set_currents(&self.currents);
        if setup.twin.is_stopped() {
            return;
        }
        let current = &setup.twin.state().current;
        let limits = &self.current_limits;
        let at_limit = |j: usize| current[j].abs() >= limits[j];
        for (j, count) in self.saturated_ticks.iter_mut().enumerate() {
            if at_limit(j) {
                *count += 1;
            }
        }
        self.saturation.push(setup.twin.time(), at_limit);
    }

    /// Step: the environment moves (the operator along its path), the physics steps.
    pub fn step(&mut self, setup: &mut Setup) {
        let tool_shift = setup.commands.tool_command() - self.tool_start;
        setup.environment.before_step(&mut setup.twin, tool_shift);
        setup.twin.step();
    }

    /// Contact: the contact forces of the step, the safety monitor (a trip is a protective
    /// stop) and the divergence check.
    pub fn contact(&mut self, setup: &mut Setup) -> Option<Ending> {
        let trip = setup.environment.after_step(&mut setup.twin);
        self.forces = setup.environment.forces();
        self.max_wall = self.max_wall.max(self.forces.wall_n);
        self.max_op = self.max_op.max(self.forces.operator_n);
        if !setup.twin.is_stopped() {
            let t = setup.twin.time();
            self.wall_contact.push(t, self.forces.wall_n);
            if self.operator_touches {
                self.operator_contact.push(t, self.forces.operator_n);
            }
        }
        let mut ending = trip.map(|_| Ending::ProtectiveStop);
        let st = setup.twin.state();
        if !setup.twin.is_finite() {
            ending = Some(Ending::Diverged(format!(
                "non-finite joint state at t = {:.4} s",
                setup.twin.time()
            )));
        } else if let Some(j) =
            (0..self.n).find(|&j| st.velocity[j].abs() > VELOCITY_MARGIN * self.vel_limits[j])
        {
            ending = Some(Ending::Diverged(format!(
                "{} at {:.2} rad/s exceeds {}x its velocity limit {:.2} rad/s at t = {:.4} s",
                self.names[j],
                st.velocity[j],
                VELOCITY_MARGIN,
                self.vel_limits[j],
                setup.twin.time()
            )));
        }
        ending
    }
}
