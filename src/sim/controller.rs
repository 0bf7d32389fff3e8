//! The arm's controller as the loop sees it: an [`ArmController`] gets what the real arm's
//! controller gets each tick ([`ArmInput`]: time, encoder angles, its own previous current
//! references, the scenario's commands and read access to the nominal model) and writes one
//! current reference per joint, as the arm's amplifiers take them.
//!
//! The paper's nine laws, one [`JointControl`] per joint, are one implementation of it
//! ([`JointLaws`], what a scenario's `control` block builds). A user's own (computed torque, a
//! task-space impedance, another separation filter) is another: [`crate::sim::RunOptions::controller`]
//! or [`crate::sim::Sim::with_controller`] runs it in place of the built-in one, and the truth
//! grader, the verdict, the safety monitor, the recording and the live view work unchanged.

use crate::control::{Commands, JointControl, JointInput, JointParams, JointTick};
use crate::record::SignalSpec;
use crate::robot::NominalModel;

/// What the arm's controller gets each tick: what the real arm's controller has, nothing of
/// the twin's truth. Slices are per joint, URDF order.
#[derive(Debug, Clone, Copy)]
pub struct ArmInput<'a> {
    /// Time of this tick's sample t_k = k·ts (s).
    pub t: f64,
    /// The tick index k (10 000 per second at the paper's ts = 1e-4 s).
    pub tick: u64,
    /// Sample time ts (s), 1e-4 in the paper.
    pub ts: f64,
    /// Encoder angles θ (rad, link side, quantized by the encoders).
    pub theta: &'a [f64],
    /// The current references this controller wrote at the previous tick (A): all a real
    /// controller knows of its drives' currents (their delay, lag and true limit are the
    /// twin's).
    pub i_ref_prev: &'a [f64],
    /// The scenario's commands of this instant. A joint the scenario does not control gets
    /// its initial angle as its position command `theta_p` (and zeros).
    pub commands: &'a [Commands],
    /// Indices of the joints the scenario controls (the others are to be held).
    pub controlled: &'a [usize],
    /// The controller's nominal model (its beliefs: gravity, mass matrix, Jacobian, forward
    /// kinematics), with the scenario's and the realism profile's model errors.
    pub model: &'a NominalModel,
    /// Each joint's resolved nominal drive and gains (nominal inertia Jn, torque constant Ktn,
    /// gear ratio, current limit, the scenario's gains).
    pub joints: &'a [JointParams],
}

/// A controller of the whole arm. Each tick it writes the current reference of every joint
/// (A, motor side, as the amplifiers take them) into `currents`. The twin saturates at the
/// drives' true limits; a controller that knows its limits saturates itself.
///
/// `ticks` carries what the recording and the estimator grader read of the controller (its
/// velocity and force estimates and their periodic/aperiodic parts, the acceleration
/// reference): a controller that writes them says so with [`ArmController::writes_ticks`].
/// Otherwise the loop fills each joint's tick with the measured angle and the current, and the
/// estimates read 0 (the verdict is graded from the twin's truth either way).
pub trait ArmController {
    /// One tick: the current references for `input`, into `currents` (one per joint).
    fn step(&mut self, input: &ArmInput<'_>, currents: &mut [f64], ticks: &mut [JointTick]);

    /// Whether [`ArmController::step`] fills `ticks` with its own estimates.
    fn writes_ticks(&self) -> bool {
        false
    }

    /// The named signals this controller records (its estimates, its P/A parts, its errors):
    /// asked once, before the first tick. They are written every tick as the topic `/signals`
    /// (`patwin.ControllerSignals`: names, units, values), to the recording and the live
    /// view, so that Foxglove plots them (`/signals.value[0]`, ...). None by default, and
    /// then a run has no `/signals` channel.
    fn signals(&self) -> Vec<SignalSpec> {
        Vec::new()
    }

    /// After each [`ArmController::step`]: the values of the declared signals, in the order
    /// of [`ArmController::signals`] (`values` has that length).
    fn write_signals(&self, values: &mut [f64]) {
        let _ = values;
    }
}

/// Closures are controllers: `|input, currents| ...` writes the currents.
impl<F: FnMut(&ArmInput<'_>, &mut [f64])> ArmController for F {
    fn step(&mut self, input: &ArmInput<'_>, currents: &mut [f64], _ticks: &mut [JointTick]) {
        self(input, currents)
    }
}

/// The paper's controllers: one [`JointControl`] per joint (the scenario's control type on
/// the controlled joints, position control holding the others), each fed with the nominal
/// gravity torque at the measured posture (the RTOB's gravity compensation).
pub struct JointLaws {
    controllers: Vec<JointControl>,
    /// Nominal gravity torques at the measured posture (N m).
    tau_g: Vec<f64>,
    /// With `control.off`: per joint, the nominal amperes per newton metre (1 / (N Ktn)) that
    /// turn the nominal gravity torque into the drive's current instead of the law's output.
    gravity_only: Option<Vec<f64>>,
}

impl JointLaws {
    /// The laws `controllers` (one per joint, URDF order); `gravity_only` (A per N m, per
    /// joint) replaces their output by the nominal gravity's current (`control.off`).
    pub fn new(controllers: Vec<JointControl>, gravity_only: Option<Vec<f64>>) -> Self {
        let n = controllers.len();
        Self {
            controllers,
            tau_g: vec![0.0; n],
            gravity_only,
        }
    }
}

impl ArmController for JointLaws {
    fn step(&mut self, input: &ArmInput<'_>, currents: &mut [f64], ticks: &mut [JointTick]) {
        input
            .model
            .gravity_torques_into(input.theta, &mut self.tau_g);
        for (j, c) in self.controllers.iter_mut().enumerate() {
            let out = c.step(&JointInput {
                t: input.t,
                theta: input.theta[j],
                i_ref_prev: input.i_ref_prev[j],
                tau_gravity: self.tau_g[j],
                cmd: input.commands[j],
            });
            currents[j] = match &self.gravity_only {
                Some(per_nm) => self.tau_g[j] * per_nm[j],
                None => out.current,
            };
            ticks[j] = out;
        }
    }

    fn writes_ticks(&self) -> bool {
        true
    }
}
