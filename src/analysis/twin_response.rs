//! The complementary sensitivity T(jω) measured on the twin itself, through the real loop:
//! what an engineer does on the arm before trusting the analysis of
//! [`crate::analysis::sensitivity`].
//!
//! T is the loop's complementary sensitivity seen by a modelling error at the plant's input,
//! so it is measured there: a sine current `d = A sin(ω t_k)` (A) is added to the current the
//! scenario's own controller writes for one joint, behind the controller's back (its DOB and
//! RTOB read the current *they* wrote, `i_ref_prev`, not `u + d`: `d` is a disturbance to
//! them, as an unmodelled torque would be). In the loop `u = −K P (u + d)`, so
//! `u/d = −L/(1 + L) = T` with `L = K P` the loop transfer of
//! [`crate::analysis::sensitivity::loop_transfer`], exactly the T of `analyze sensitivity`.
//!
//! Stepped sines: one fresh run of the scenario per frequency, the injection on from t = 0,
//! `settle_s` (rounded up to whole periods, at least two) for the transient to die, then
//! `periods` whole periods in which the controller's current `u` is fitted by least squares
//! with `a cos ωt + b sin ωt + c + e t` (the single-bin DFT over whole periods, with the
//! offset and the slow drift of the scenario's own command removed): `T = (b + j a)/A`.
//! Everything but the injection is the scenario's run, bit for bit (its commands, its
//! friction, its gravity compensation, the encoders' rounding).

use super::bode::Bode;
use super::sensitivity::{SensitivityParams, complementary_sensitivity};
use crate::control::{ControlType, JointTick};
use crate::scenario::{Profile, ScenarioError, Setup};
use crate::sim::{ArmController, ArmInput, JointLaws, RunOptions, Sim};
use nalgebra::{Complex, Matrix4, Vector4};
use serde::Serialize;
use std::f64::consts::TAU;
use std::path::Path;

/// How to measure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseOptions {
    /// Index into the scenario's controlled joints.
    pub joint: usize,
    /// Amplitude A of the injected current (A, motor side).
    pub amplitude_a: f64,
    /// Test frequencies (rad/s), each below the Nyquist frequency π/ts.
    pub omegas: Vec<f64>,
    /// Time left for the transient before the measurement (s; rounded up to whole periods,
    /// at least two).
    pub settle_s: f64,
    /// Whole periods measured.
    pub periods: usize,
}

/// One frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponsePoint {
    /// ω (rad/s).
    pub omega: f64,
    /// T(jω) of the analysis.
    pub analytic: Bode,
    /// T(jω) measured on the twin.
    pub measured: Bode,
    /// Measured minus analytic gain (dB).
    pub gain_error_db: f64,
    /// Measured minus analytic phase (degrees, wrapped into (−180, 180]).
    pub phase_error_deg: f64,
    /// Simulated time of this run (s): settling and measurement.
    pub run_s: f64,
}

/// The JSON of `analyze response --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TwinResponse {
    /// The control type of the joint.
    pub control: ControlType,
    /// The joint's URDF name.
    pub joint: String,
    /// The analytic loop's parameters.
    pub params: SensitivityParams,
    /// The twin's true inertia of the joint at the initial posture, the others locked
    /// (kg m², rotor included): T matches the analysis only where Mn is this.
    pub truth_inertia: f64,
    /// How it was measured.
    pub options: ResponseOptions,
    /// The response per frequency.
    pub points: Vec<ResponsePoint>,
}

/// What can stop a measurement.
#[derive(Debug, thiserror::Error)]
pub enum ResponseError {
    /// The scenario does not build.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A bad option (the message names it).
    #[error("{0}")]
    Option(String),
    /// The run ended before the measurement did (a divergence, a failure).
    #[error("the run at {omega} rad/s ended early: {ending}")]
    Ended {
        /// The test frequency (rad/s).
        omega: f64,
        /// The run's ending.
        ending: String,
    },
}

/// Least-squares fit of `y ≈ a cos ωt + b sin ωt + c + e t`.
#[derive(Default)]
struct SineFit {
    m: Matrix4<f64>,
    r: Vector4<f64>,
}

impl SineFit {
    fn add(&mut self, phase: f64, t: f64, y: f64) {
        let x = Vector4::new(phase.cos(), phase.sin(), 1.0, t);
        self.m += x * x.transpose();
        self.r += x * y;
    }
    /// (a, b); `None` when singular (too few samples).
    fn cos_sin(&self) -> Option<(f64, f64)> {
        let x = self.m.lu().solve(&self.r)?;
        Some((x[0], x[1]))
    }
}

/// The scenario's controller with a current injected into one joint's drive behind its back.
struct Injected<'r> {
    laws: JointLaws,
    /// URDF index of the joint.
    joint: usize,
    /// The currents the laws wrote at the previous tick (what their observers must read).
    own_prev: Vec<f64>,
    omega: f64,
    amplitude: f64,
    /// Ticks from which `u` is fitted, and the tick after the last.
    window: (u64, u64),
    /// Tick of the window's start (s), so that the trend regressor stays O(1).
    t0: f64,
    fit: &'r mut SineFit,
}

impl ArmController for Injected<'_> {
    fn step(&mut self, input: &ArmInput<'_>, currents: &mut [f64], ticks: &mut [JointTick]) {
        if input.tick == 0 {
            self.own_prev = input.i_ref_prev.to_vec();
        }
        let own = ArmInput {
            i_ref_prev: &self.own_prev,
            ..*input
        };
        self.laws.step(&own, currents, ticks);
        self.own_prev.copy_from_slice(currents);
        let phase = self.omega * input.t;
        let u = currents[self.joint];
        currents[self.joint] += self.amplitude * phase.sin();
        if (self.window.0..self.window.1).contains(&input.tick) {
            self.fit.add(phase, input.t - self.t0, u);
        }
    }

    fn writes_ticks(&self) -> bool {
        true
    }
}

/// Measures T(jω) on the twin at one frequency: a fresh run of the scenario at `path` (under
/// `realism`, or its own block) with the injection of the module docs into `opts.joint`.
pub fn measure_point(
    path: &Path,
    realism: Option<Profile>,
    opts: &ResponseOptions,
    omega: f64,
) -> Result<(Complex<f64>, f64), ResponseError> {
    let probe = Setup::from_file_as(path, Some(0.01), realism)?;
    let ts = probe.scenario().ts_s;
    let period_ticks = TAU / omega / ts;
    let settle_periods = (opts.settle_s * omega / TAU).ceil().max(2.0);
    let start = (settle_periods * period_ticks).round() as u64;
    let end = start + (opts.periods as f64 * period_ticks).round() as u64;
    let run_s = end as f64 * ts;
    let mut setup = Setup::from_file_as(path, Some(run_s), realism)?;
    let joint = *setup.controlled().get(opts.joint).ok_or_else(|| {
        ResponseError::Option(format!(
            "joint {}: the scenario controls {} joints",
            opts.joint,
            setup.controlled().len()
        ))
    })?;
    let laws = crate::sim::built_in_laws(&mut setup);
    let mut fit = SineFit::default();
    let injected = Injected {
        laws,
        joint,
        own_prev: Vec::new(),
        omega,
        amplitude: opts.amplitude_a,
        window: (start, end),
        t0: start as f64 * ts,
        fit: &mut fit,
    };
    let mut sim = Sim::new(setup, RunOptions::default().with_controller(injected));
    sim.run();
    let steps = sim.sensed().tick;
    let ending = format!("{:?}", sim.ending());
    drop(sim.finish());
    if steps < end {
        return Err(ResponseError::Ended { omega, ending });
    }
    let (a, b) = fit.cos_sin().ok_or_else(|| ResponseError::Ended {
        omega,
        ending: "too few samples to fit".into(),
    })?;
    Ok((Complex::new(b, a) / opts.amplitude_a, run_s))
}

/// The truth's inertia of URDF joint `j` at the initial posture, the others locked (kg m²,
/// the rotor's armature included): the robot files' model, not the controller's.
pub fn truth_inertia(setup: &Setup, j: usize) -> Result<f64, ResponseError> {
    let model = crate::robot::NominalModel::new(setup.description())
        .map_err(|e| ResponseError::Option(format!("the robot's model: {e}")))?;
    Ok(model.mass_matrix_diagonal(setup.q0())[j])
}

/// `n` log-spaced test frequencies from `lo` to `hi` (rad/s).
pub fn test_frequencies(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    super::bode::log_grid(lo, hi, n)
}

/// Measures T(jω) of the scenario's joint at every frequency of `opts` and sets it beside the
/// analytic T of `params` (the loop the analysis believes in; [`ResponseOptions`]).
pub fn measure_response(
    path: &Path,
    realism: Option<Profile>,
    control: ControlType,
    params: &SensitivityParams,
    opts: &ResponseOptions,
) -> Result<TwinResponse, ResponseError> {
    let setup = Setup::from_file_as(path, Some(0.01), realism)?;
    let ts = setup.scenario().ts_s;
    let nyquist = std::f64::consts::PI / ts;
    if !(opts.amplitude_a.is_finite() && opts.amplitude_a > 0.0) {
        return Err(ResponseError::Option(format!(
            "amplitude {} A must be a positive number",
            opts.amplitude_a
        )));
    }
    if opts.periods == 0 || !(opts.settle_s.is_finite() && opts.settle_s >= 0.0) {
        return Err(ResponseError::Option(
            "periods must be >= 1 and settle_s a number >= 0".into(),
        ));
    }
    if let Some(w) = opts
        .omegas
        .iter()
        .find(|w| !(w.is_finite() && **w > 0.0 && **w < nyquist))
    {
        return Err(ResponseError::Option(format!(
            "frequency {w} rad/s must be above 0 and below the Nyquist frequency {nyquist:.0} rad/s"
        )));
    }
    let j = *setup.controlled().get(opts.joint).ok_or_else(|| {
        ResponseError::Option(format!(
            "joint {}: the scenario controls {} joints",
            opts.joint,
            setup.controlled().len()
        ))
    })?;
    let truth_inertia = truth_inertia(&setup, j)?;
    let mut points = Vec::with_capacity(opts.omegas.len());
    for &w in &opts.omegas {
        let (h, run_s) = measure_point(path, realism, opts, w)?;
        let an = complementary_sensitivity(control, params, w);
        let (a, m) = (Bode::from_complex(an), Bode::from_complex(h));
        let dphi = (h / an).arg().to_degrees();
        points.push(ResponsePoint {
            omega: w,
            analytic: a,
            measured: m,
            gain_error_db: m.gain_db - a.gain_db,
            phase_error_deg: if dphi <= -180.0 { dphi + 360.0 } else { dphi },
            run_s,
        });
    }
    Ok(TwinResponse {
        control,
        joint: setup.description().joints[j].name.clone(),
        params: params.clone(),
        truth_inertia,
        options: opts.clone(),
        points,
    })
}
