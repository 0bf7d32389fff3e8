//! The per-joint pipeline a simulator calls once per tick: encoder angle, previous current
//! reference and nominal gravity in; saturated current command and a record of every internal
//! signal out.
//!
//! ```text
//! θ ─ pseudo-derivative ─ v ─┬─ PASF ─ v̂_p, v̂_a ─┐
//! θ ─ PASF ─ θ̂_p, θ̂_a ───────┼───────────────────┼─ law (Table II) ─ a_ref ─ DOB ─ I
//! I_prev, τ_grav ─ RTOB ─ f̂ ─┴─ PASF ─ f̂_p, f̂_a ─┴─ (Hv⁻¹ filters where the law needs them)
//! ```
//!
//! Start-up: for t < t_switch the conventional control of the same family
//! ([`ControlType::startup`]) runs on the summed commands and all PASFs use ρ_startup; from
//! t_switch the P/A law runs with ρ. Bumpless transfer: the PASF, angle and impedance-filter
//! states (the law's "integrator states" in position form, see [`super::law`]) run from t = 0,
//! so they are consistent at the switch; the remaining acceleration mismatch between the two
//! laws at the switch tick is loaded into a bias that decays with time constant
//! `pasf.bumpless_tau`. The current therefore does not step at the switch (the DOB estimate
//! is continuous too).

use super::dob::Dob;
use super::error::{ControlError, cutoff, non_negative, positive};
use super::filter::{ImpedanceFilter, ImpedanceOut, PseudoDerivative};
use super::law::{Ctrl, Law, LawGains, LawInputs, Sig, law};
use super::params::JointParams;
use super::pasf_high::MAX_ORDER;
use super::rtob::Rtob;
use super::separator::Separator;
use super::types::ControlType;

/// Commands of one tick, joint space, as periodic and aperiodic parts (conventional laws use
/// their sum). Angles in rad, velocities in rad/s, forces in N m.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Commands {
    /// Periodic position command θp^cmd (rad, absolute angle).
    pub theta_p: f64,
    /// Aperiodic position command θa^cmd (rad).
    pub theta_a: f64,
    /// Periodic velocity command vp^cmd (rad/s).
    pub v_p: f64,
    /// Aperiodic velocity command va^cmd (rad/s).
    pub v_a: f64,
    /// Periodic force command fp^cmd (N m).
    pub f_p: f64,
    /// Aperiodic force command fa^cmd (N m).
    pub f_a: f64,
}

/// Inputs of one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointInput {
    /// Simulation time (s).
    pub t: f64,
    /// Measured (quantized) link angle θ (rad).
    pub theta: f64,
    /// The current reference this controller wrote at the previous tick, after its own
    /// saturation (A): all a real controller knows of its current. The drive's delay, lag and
    /// true limit are the twin's.
    pub i_ref_prev: f64,
    /// Nominal gravity torque that holds the posture at this joint (N m).
    pub tau_gravity: f64,
    /// Commands.
    pub cmd: Commands,
}

/// Everything a recorder needs from one tick (plain data).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTick {
    /// Current command (A), saturated.
    pub current: f64,
    /// Acceleration reference (rad/s²).
    pub a_ref: f64,
    /// Velocity from the pseudo-derivative (rad/s) and its periodic/aperiodic parts.
    pub v: f64,
    /// Periodic part of the velocity (rad/s).
    pub v_p: f64,
    /// Aperiodic part of the velocity (rad/s).
    pub v_a: f64,
    /// Reaction torque estimate f̂ (N m) and its parts.
    pub f: f64,
    /// Periodic part of the reaction torque (N m).
    pub f_p: f64,
    /// Aperiodic part of the reaction torque (N m).
    pub f_a: f64,
    /// Measured angle (rad) and its parts.
    pub theta: f64,
    /// Periodic part of the angle (rad).
    pub theta_p: f64,
    /// Aperiodic part of the angle (rad).
    pub theta_a: f64,
    /// The law that ran this tick (the start-up control during start-up).
    pub mode: ControlType,
    /// True during start-up.
    pub startup: bool,
    /// ρ of this tick (rad/s).
    pub rho: f64,
    /// DOB disturbance estimate (N m).
    pub tau_dis: f64,
}

impl JointTick {
    /// A tick that says only what the loop knows without a controller's estimates: the
    /// measured angle `theta` (rad), the current `current` (A) and the mode; the rest 0.
    pub fn measured(theta: f64, current: f64, mode: ControlType) -> Self {
        Self {
            current,
            a_ref: 0.0,
            v: 0.0,
            v_p: 0.0,
            v_a: 0.0,
            f: 0.0,
            f_p: 0.0,
            f_a: 0.0,
            theta,
            theta_p: 0.0,
            theta_a: 0.0,
            mode,
            startup: false,
            rho: 0.0,
            tau_dis: 0.0,
        }
    }
}

/// The control pipeline of one joint.
#[derive(Debug, Clone)]
pub struct JointControl {
    control: ControlType,
    startup_law: &'static Law,
    /// The type the start-up law reports as its mode.
    startup_mode: ControlType,
    pa_law: &'static Law,
    gains: LawGains,
    t_switch: f64,
    rho_startup: f64,
    rho: f64,
    rho_now: f64,
    pd: PseudoDerivative,
    dob: Dob,
    rtob: Rtob,
    /// PASFs of velocity, force and angle; `None` for a joint that only holds a posture
    /// ([`JointControl::without_separation`]).
    seps: Option<Box<[Separator; 3]>>,
    imp: [Option<ImpedanceFilter>; 3],
    in_pa: bool,
    bias: f64,
    bias_decay: f64,
    primed: bool,
}

impl JointControl {
    /// Every problem of `p` that its values show on their own (signs, cutoffs against the
    /// Nyquist frequency, the PASF's ρ and order), all of them: an empty list when there is
    /// none. [`JointControl::new`] refuses the first; a scenario check reports them all.
    pub fn check(p: &JointParams) -> Vec<ControlError> {
        let mut out = Vec::new();
        let mut take = |r: Result<f64, ControlError>| {
            if let Err(e) = r {
                out.push(e);
            }
        };
        let ts = match positive("ts", p.ts) {
            Ok(ts) => ts,
            Err(e) => return vec![e],
        };
        let g = &p.gains;
        let s = &p.pasf;
        let laws = Self::laws(p);
        for (name, v) in [
            ("gains.ki", g.ki),
            ("gains.kd", g.kd),
            ("gains.kf", g.kf),
            ("gains.dv", g.dv),
            ("gains.kv", g.kv),
        ] {
            take(non_negative(name, v));
        }
        if laws.iter().any(|l| l.uses(Ctrl::Kf)) && g.kf >= 0.0 {
            take(positive("gains.kf", g.kf));
        }
        if laws.iter().any(|l| l.uses(Ctrl::Cv)) && g.ki + g.kd <= 0.0 && g.ki >= 0.0 && g.kd >= 0.0
        {
            take(positive("gains.kd", g.kd));
        }
        if laws.iter().any(|l| l.uses_impedance_gains()) {
            take(positive("gains.mv", g.mv));
        }
        take(cutoff("gains.g_pd", g.g_pd, ts));
        take(cutoff("gains.g_dob", g.g_dob, ts));
        take(cutoff("gains.g_rtob", g.g_rtob, ts));
        take(positive("pasf.rho", s.rho));
        take(positive("pasf.rho_startup", s.rho_startup));
        take(non_negative("pasf.t_switch", s.t_switch));
        take(positive("pasf.bumpless_tau", s.bumpless_tau));
        if s.order == 0 || s.order > MAX_ORDER {
            out.push(ControlError::Order {
                param: "pasf.order".into(),
                value: s.order,
                max: MAX_ORDER,
            });
        }
        out
    }

    /// The start-up law (with the type it reports) and the laws that run.
    fn laws(p: &JointParams) -> Vec<&'static Law> {
        let (startup_law, _) = Self::startup(p);
        let pa_law = law(p.control);
        if p.control.is_pa() {
            vec![startup_law, pa_law]
        } else {
            vec![pa_law]
        }
    }

    fn startup(p: &JointParams) -> (&'static Law, ControlType) {
        match (p.control.is_pa(), p.pasf.startup) {
            (true, super::params::Startup::ImpedanceForm) => {
                (&super::law::IMPEDANCE_FORM, ControlType::Impedance)
            }
            _ => (law(p.control.startup()), p.control.startup()),
        }
    }

    /// Builds the pipeline; every bad parameter is an error naming it (e.g. `gains.g_dob`):
    /// the first of [`JointControl::check`]'s, then what the blocks themselves refuse.
    pub fn new(p: &JointParams) -> Result<Self, ControlError> {
        if let Some(e) = Self::check(p).into_iter().next() {
            return Err(e);
        }
        let ts = p.ts;
        let n = &p.nominal;
        let g = &p.gains;
        let s = &p.pasf;
        let control = p.control;
        let (startup_law, startup_mode) = Self::startup(p);
        let pa_law = law(control);
        let laws = Self::laws(p);
        let pd = PseudoDerivative::new(g.g_pd, ts).map_err(|e| e.named("gains.g_pd"))?;
        let dob = Dob::new(n.jn, n.ktn, n.gear_ratio, g.g_dob, n.current_limit, ts)?;
        let rtob = Rtob::new(
            n.jn,
            n.ktn,
            n.gear_ratio,
            g.g_rtob,
            n.coulomb,
            n.viscous,
            n.v_eps,
            ts,
        )?;
        let rho0 = s.rho_startup;
        let sep = || Separator::new(s.order, s.period, rho0, ts);
        let (sep_v, sep_f, sep_th) = (sep()?, sep()?, sep()?);
        let mk_imp = |slot_used: bool| -> Result<Option<ImpedanceFilter>, ControlError> {
            if slot_used {
                ImpedanceFilter::new(g.mv, g.dv, g.kv, ts)
                    .map(Some)
                    .map_err(|e| {
                        let name = format!("gains.{}", e.param());
                        e.named(&name)
                    })
            } else {
                Ok(None)
            }
        };
        // imp[0]: on the whole f̂ (conventional impedance), imp[1]: f̂_p, imp[2]: f̂_a.
        let conv_imp = laws.iter().any(|l| !l.separated && l.uses_impedance(2));
        let p_imp = laws.iter().any(|l| l.separated && l.uses_impedance(2));
        let a_imp = laws.iter().any(|l| l.separated && l.uses_impedance(3));
        let imp = [mk_imp(conv_imp)?, mk_imp(p_imp)?, mk_imp(a_imp)?];
        Ok(Self {
            control,
            startup_law,
            startup_mode,
            pa_law,
            gains: LawGains {
                ki: g.ki,
                kd: g.kd,
                kf: g.kf,
                mv: g.mv,
                dv: g.dv,
                kv: g.kv,
            },
            t_switch: s.t_switch,
            rho_startup: s.rho_startup,
            rho: s.rho,
            rho_now: rho0,
            pd,
            dob,
            rtob,
            seps: Some(Box::new([sep_v, sep_f, sep_th])),
            imp,
            in_pa: false,
            bias: 0.0,
            bias_decay: (-ts / s.bumpless_tau).exp(),
            primed: false,
        })
    }

    /// The same controller without its PASFs, for a joint whose separated signals nobody uses
    /// (a joint held at its posture by a conventional control): three ring buffers fewer to
    /// stream through every tick. Its ticks report the parts v̂_p, v̂_a, f̂_p, f̂_a, θ̂_p, θ̂_a as
    /// NaN. A P/A control needs its PASFs: it is an error naming `control`.
    pub fn without_separation(mut self) -> Result<Self, ControlError> {
        if self.control.is_pa() {
            return Err(ControlError::NeedsSeparation {
                param: "control".into(),
                control: self.control.to_string(),
            });
        }
        self.seps = None;
        Ok(self)
    }

    /// The same controller with a user's own separation filters for the velocity, the
    /// reaction force and the angle (in that order), built by `make(0)`, `make(1)`, `make(2)`;
    /// each is filled with the initial angle's steady state and told ρ as the PASF would be.
    /// A joint without separation (a held joint) stays without.
    pub fn with_separators(
        mut self,
        mut make: impl FnMut(usize) -> Box<dyn super::separator::SeparationFilter>,
    ) -> Self {
        if let Some(seps) = &mut self.seps {
            for (k, s) in seps.iter_mut().enumerate() {
                let mut custom = make(k);
                // ρ as the pipeline starts with it (validated in new()).
                let _ = custom.set_rho(self.rho_now);
                *s = Separator::Custom(custom);
            }
        }
        self
    }

    /// The control type.
    pub fn control(&self) -> ControlType {
        self.control
    }

    /// One tick; no allocation.
    pub fn step(&mut self, x: &JointInput) -> JointTick {
        let rho = if x.t < self.t_switch {
            self.rho_startup
        } else {
            self.rho
        };
        let v = self.pd.step(x.theta);
        let f = self.rtob.step(v, x.i_ref_prev, x.tau_gravity);
        let ((v_p, v_a), (f_p, f_a), (th_p, th_a)) = match &mut self.seps {
            Some(seps) => {
                let [sep_v, sep_f, sep_th] = &mut **seps;
                if !self.primed {
                    // The arm rests at its initial posture: the angle has been constant
                    // "forever".
                    sep_th.fill(x.theta);
                }
                if rho != self.rho_now {
                    // ρ was validated in new(): these cannot fail.
                    let _ = sep_v.set_rho(rho);
                    let _ = sep_f.set_rho(rho);
                    let _ = sep_th.set_rho(rho);
                }
                (sep_v.step(v), sep_f.step(f), sep_th.step(x.theta))
            }
            None => (
                (f64::NAN, f64::NAN),
                (f64::NAN, f64::NAN),
                (f64::NAN, f64::NAN),
            ),
        };
        self.primed = true;
        self.rho_now = rho;
        let step_imp = |flt: &mut Option<ImpedanceFilter>, u: f64| {
            flt.as_mut().map(|i| i.step(u)).unwrap_or_default()
        };
        let imp_full = step_imp(&mut self.imp[0], f);
        let imp_p = step_imp(&mut self.imp[1], f_p);
        let imp_a = step_imp(&mut self.imp[2], f_a);
        let c = &x.cmd;
        let separated = LawInputs {
            meas: [
                Sig::velocity(v_p, th_p),
                Sig::velocity(v_a, th_a),
                Sig::force(f_p),
                Sig::force(f_a),
            ],
            cmd: [
                Sig::velocity(c.v_p, c.theta_p),
                Sig::velocity(c.v_a, c.theta_a),
                Sig::force(c.f_p),
                Sig::force(c.f_a),
            ],
            imp: [imp_p, imp_a],
        };
        let whole = LawInputs {
            meas: [
                Sig::velocity(v, x.theta),
                Sig::default(),
                Sig::force(f),
                Sig::default(),
            ],
            cmd: [
                Sig::velocity(c.v_p + c.v_a, c.theta_p + c.theta_a),
                Sig::default(),
                Sig::force(c.f_p + c.f_a),
                Sig::default(),
            ],
            imp: [imp_full, ImpedanceOut::default()],
        };
        let eval = |l: &Law| l.evaluate(if l.separated { &separated } else { &whole }, &self.gains);
        let want_pa = self.control.is_pa() && x.t >= self.t_switch;
        let a_ref = if want_pa {
            let a_pa = eval(self.pa_law);
            if !self.in_pa {
                self.in_pa = true;
                self.bias = eval(self.startup_law) - a_pa;
            }
            let a = a_pa + self.bias;
            self.bias *= self.bias_decay;
            a
        } else {
            eval(self.startup_law)
        };
        let current = self.dob.step(a_ref, v, x.i_ref_prev);
        JointTick {
            current,
            a_ref,
            v,
            v_p,
            v_a,
            f,
            f_p,
            f_a,
            theta: x.theta,
            theta_p: th_p,
            theta_a: th_a,
            mode: if want_pa {
                self.control
            } else {
                self.startup_mode
            },
            startup: self.control.is_pa() && !want_pa,
            rho,
            tau_dis: self.dob.tau_dis(),
        }
    }
}
