//! The truth grader's signals: the twin's true angle, velocity and external reaction torque per
//! controlled joint, separated into periodic and aperiodic parts by PASFs of its own that sit
//! outside the control loop (same Π, order, ρ schedule and priming as the controller's). It
//! reads the tick and feeds the summary and `/truth`; it never feeds back into control.

use crate::control::{ControlError, PasfParams, Separator};
use crate::sim::objectives::Signals;

/// PASFs on the true signals of the controlled joints.
pub struct TruthObserver {
    /// [angle, velocity, reaction torque] per controlled joint.
    seps: Vec<[Separator; 3]>,
    t_switch: f64,
    rho_startup: f64,
    rho: f64,
    rho_now: f64,
    primed: bool,
    out: Vec<Signals>,
}

impl TruthObserver {
    /// PASFs for `joints` controlled joints, with the controller's PASF parameters at `ts` (s).
    pub fn new(pasf: &PasfParams, ts: f64, joints: usize) -> Result<Self, ControlError> {
        let sep = || Separator::new(pasf.order, pasf.period, pasf.rho_startup, ts);
        let seps = (0..joints)
            .map(|_| Ok([sep()?, sep()?, sep()?]))
            .collect::<Result<Vec<_>, ControlError>>()?;
        Ok(Self {
            seps,
            t_switch: pasf.t_switch,
            rho_startup: pasf.rho_startup,
            rho: pasf.rho,
            rho_now: pasf.rho_startup,
            primed: false,
            out: vec![Signals::default(); joints],
        })
    }

    /// One tick at `t` (s): the true angle (rad), velocity (rad/s) and reaction torque (N m,
    /// positive when it opposes positive motion) of each controlled joint, at the instant the
    /// controller sensed. Returns the separated signals.
    pub fn observe(
        &mut self,
        t: f64,
        theta: impl Iterator<Item = f64>,
        velocity: impl Iterator<Item = f64>,
        reaction: impl Iterator<Item = f64>,
    ) -> &[Signals] {
        let rho = if t < self.t_switch {
            self.rho_startup
        } else {
            self.rho
        };
        let change = rho != self.rho_now;
        for (((seps, out), (th, v)), f) in self
            .seps
            .iter_mut()
            .zip(&mut self.out)
            .zip(theta.zip(velocity))
            .zip(reaction)
        {
            let [s_th, s_v, s_f] = seps;
            if !self.primed {
                // As the controller's: the arm has rested at its initial angle "forever".
                s_th.fill(th);
            }
            if change {
                // ρ was validated with the controller's parameters: these cannot fail.
                let _ = s_th.set_rho(rho);
                let _ = s_v.set_rho(rho);
                let _ = s_f.set_rho(rho);
            }
            let (theta_p, theta_a) = s_th.step(th);
            let (v_p, v_a) = s_v.step(v);
            let (f_p, f_a) = s_f.step(f);
            *out = Signals {
                theta: th,
                theta_p,
                theta_a,
                v,
                v_p,
                v_a,
                f,
                f_p,
                f_a,
            };
        }
        self.primed = true;
        self.rho_now = rho;
        &self.out
    }

    /// The signals of the last tick.
    pub fn signals(&self) -> &[Signals] {
        &self.out
    }
}

/// RMS and largest difference between an estimate and its truth.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct ErrorStats {
    /// RMS difference.
    pub rms: f64,
    /// Largest absolute difference.
    pub max: f64,
}

/// How far the controller's estimates were from the truth over the steady window, per
/// controlled joint (the summary's `estimators`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct EstimatorErrors {
    /// Joint name.
    pub joint: String,
    /// RTOB reaction torque f̂ against the true external reaction torque (N m).
    pub rtob_n_m: ErrorStats,
    /// Periodic and aperiodic reaction torque estimates against the truth's (N m).
    pub force_periodic_n_m: ErrorStats,
    /// Aperiodic reaction torque estimate against the truth's (N m).
    pub force_aperiodic_n_m: ErrorStats,
    /// PASF of the encoder angle against the PASF of the true angle (rad).
    pub position_periodic_rad: ErrorStats,
    /// Aperiodic angle of the encoder against the truth's (rad).
    pub position_aperiodic_rad: ErrorStats,
    /// Pseudo-derivative of the encoder against the true velocity (rad/s).
    pub velocity_rad_per_s: ErrorStats,
}

#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    n: u64,
    sum_sq: f64,
    max: f64,
}

impl Moments {
    fn add(&mut self, e: f64) {
        self.n += 1;
        self.sum_sq += e * e;
        self.max = self.max.max(e.abs());
    }

    fn stats(&self) -> ErrorStats {
        ErrorStats {
            rms: (self.sum_sq / self.n.max(1) as f64).sqrt(),
            max: self.max,
        }
    }
}

/// Accumulates [`EstimatorErrors`] over the steady window: from `from_s` on, while the arm
/// runs, without the first [`crate::sim::objectives::SETTLE_S`] after each event edge.
pub struct EstimatorGrader {
    from_s: f64,
    events: Vec<[f64; 2]>,
    /// Per joint: f, f_p, f_a, θ_p, θ_a, v.
    acc: Vec<[Moments; 6]>,
}

impl EstimatorGrader {
    /// Grades `joints` controlled joints from `from_s` (s) on, around the `events` (s).
    pub fn new(joints: usize, from_s: f64, events: &[[f64; 2]]) -> Self {
        Self {
            from_s,
            events: events.to_vec(),
            acc: vec![[Moments::default(); 6]; joints],
        }
    }

    /// Adds one tick at `t` (s).
    pub fn push(&mut self, t: f64, truth: &[Signals], estimate: &[Signals], running: bool) {
        let settle = crate::sim::objectives::SETTLE_S;
        let settling = self
            .events
            .iter()
            .any(|e| e.iter().any(|&edge| t >= edge && t < edge + settle));
        if !running || t < self.from_s || settling {
            return;
        }
        for ((acc, x), y) in self.acc.iter_mut().zip(truth).zip(estimate) {
            let d = [
                y.f - x.f,
                y.f_p - x.f_p,
                y.f_a - x.f_a,
                y.theta_p - x.theta_p,
                y.theta_a - x.theta_a,
                y.v - x.v,
            ];
            for (a, e) in acc.iter_mut().zip(d) {
                a.add(e);
            }
        }
    }

    /// The errors per joint, named.
    pub fn errors(&self, names: &[String]) -> Vec<EstimatorErrors> {
        self.acc
            .iter()
            .zip(names)
            .filter(|(a, _)| a[0].n > 0)
            .map(|(a, name)| EstimatorErrors {
                joint: name.clone(),
                rtob_n_m: a[0].stats(),
                force_periodic_n_m: a[1].stats(),
                force_aperiodic_n_m: a[2].stats(),
                position_periodic_rad: a[3].stats(),
                position_aperiodic_rad: a[4].stats(),
                velocity_rad_per_s: a[5].stats(),
            })
            .collect()
    }
}
