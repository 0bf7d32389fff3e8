//! The nine controls on a 1-DOF linear plant `J θ'' = Kt Gr I - f`, `f = D θ' + K θ + f_exo`,
//! simulated at 10 kHz with the DOB and RTOB in the loop (J = 1.2 kg m² against Jn = 1.28,
//! encoder quantized to 2e-6 rad). Each P/A control gets a periodic command at the
//! harmonics of Π = 2 s and a 2 s aperiodic event at 20 < t <= 22 s (shorter than the PASF
//! convergence at ρ = 0.01: ~300 s) together; both Table I objectives are checked against
//! the nominal closed loops of the paper (10)/(11) ... (35)/(36), evaluated here from the
//! transfer functions: steady state at the harmonics for the periodic part, a continuous
//! simulation of the transfer function for the aperiodic event.
//!
//! Tolerances are derived per test from three effects the nominal loops neglect:
//!
//! - PASF interference (eq. 7). The first-order PASF has an immediate feedthrough
//!   λ = ρΠ/(2+ρΠ) (0.99 % at ρ = 0.01, Π = 2 s): during an event λ of it sits in the periodic
//!   estimate, and in the period after it a ghost of ≈ 2λ (λ(x + x[n-N]) + (1-2λ)·λ x[n-N]).
//!   The loop of the *other* objective acts on that leak with its own gain, so its effect on
//!   an objective is the leak times a gain ratio (worked out in each test). It scales with ρ:
//!   halving ρ halves it (checked while diagnosing, see the report).
//! - The ACS is not ideal: the DOB passes (1-Q) = s/(s+g) of the reaction force and the RTOB
//!   sees the inertia error (J - Jn)·θ̈ (J = 1.2, Jn = 1.28 here).
//! - f̂ is noisy: one encoder count q = 2e-6 rad through the pseudo-derivative and the g·Jn·v
//!   term of the RTOB is a spike of g·Jn·q·2g_pd/(2+g_pd ts) ≈ 1.2 N m. The force objectives
//!   are therefore compared as a centred 10 ms mean (±[`SMOOTH`] samples, which changes the
//!   ≤ 50 rad/s loop signals by < (ω h)²/6 = 0.4 %); one count then moves the mean by at most
//!   g·Jn·q/(2h) = 0.13 N m ([`noise_f`]).
//!
//! Start-up: a P/A law whose periodic steady state differs from the start-up law's (PIAF: a
//! force start-up against an impedance objective) sees the difference as an aperiodic step at
//! the switch, which the ρ = 0.01 PASF absorbs only slowly; PIAF's test models it (lifted
//! per-period recursion) and checks the nominal loops after it has died out.

#[path = "control_common/mod.rs"]
mod common;

use common::{C64, Plant, Tf, padd, pmul};
use patwin::control::{
    Commands, ControlType, Gains, JointControl, JointInput, JointParams, JointTick, NominalJoint,
    PasfParams,
};
use std::f64::consts::PI;

const TS: f64 = 1e-4;
/// Default timing: event at 20 s (10 s after the switch), compared over 16..28 s.
const T_EVENT: f64 = 20.0;
const T_END: f64 = 28.0;
const T_CMP: f64 = 16.0;
/// Half-width (samples) of the centred mean the force objectives are compared through.
const SMOOTH: usize = 50;
/// Encoder resolution of the test plant (rad).
const Q_ENC: f64 = 2e-6;
/// Period Π and ρ after the switch (PasfParams::default()).
const PERIOD: f64 = 2.0;
const RHO: f64 = 0.01;

/// Immediate feedthrough of the first-order PASF, λ = ρΠ/(2+ρΠ).
fn lambda() -> f64 {
    RHO * PERIOD / (2.0 + RHO * PERIOD)
}

/// Bound on the quantisation noise of a [`SMOOTH`]-mean of f̂ (N m) for RTOB cutoff g and
/// nominal inertia jn: one count moves it by g·Jn·q/(2h), h = SMOOTH·ts.
fn noise_f(g: f64, jn: f64) -> f64 {
    g * jn * Q_ENC / (2.0 * SMOOTH as f64 * TS)
}

/// |1 - Q(jω)| of the DOB/RTOB low-pass Q = g/(s+g).
fn one_minus_q(g: f64, w: f64) -> f64 {
    w / (w * w + g * g).sqrt()
}

/// Highest frequency of the raised-cosine event edges (rad/s): a half cosine over EDGE s.
const EDGE: f64 = 0.25;
const W_EDGE: f64 = PI / EDGE;

/// A periodic signal Re Σ c_k e^{j ω_k t}.
#[derive(Clone)]
struct Periodic(Vec<(f64, C64)>);

impl Periodic {
    fn at(&self, t: f64) -> f64 {
        self.0
            .iter()
            .map(|(w, c)| (c * C64::from_polar(1.0, w * t)).re)
            .sum()
    }
    fn deriv(&self, t: f64) -> f64 {
        self.0
            .iter()
            .map(|(w, c)| (c * C64::new(0.0, *w) * C64::from_polar(1.0, w * t)).re)
            .sum()
    }
    fn through(&self, tf: &Tf) -> Periodic {
        Periodic(self.0.iter().map(|(w, c)| (*w, tf.at(*w) * c)).collect())
    }
}

/// θ_p^cmd = A(1 - cos πt) + B sin 2πt (harmonics 0, 1, 2 of Π = 2 s).
fn motion(a: f64, b: f64) -> Periodic {
    Periodic(vec![
        (0.0, C64::new(a, 0.0)),
        (PI, C64::new(-a, 0.0)),
        (2.0 * PI, C64::new(0.0, -b)),
    ])
}

/// A 2 s event of height h with raised-cosine edges of 0.25 s (a rectangular edge excites
/// the loops at every harmonic, where the P/A loops switch between their two controllers
/// over the PASF's 1/ρ = 100 s: those slowly-migrating modes are the interference, not
/// the nominal loops, see the report).
fn pulse(t: f64, h: f64) -> f64 {
    pulse_at(t, h, T_EVENT)
}

fn pulse_at(t: f64, h: f64, t_event: f64) -> f64 {
    pulse_edge(t, h, t_event, EDGE)
}

/// The force events use sharper edges (FORCE_EDGE): their loops (√(Kf K), √(K/Mv) ≈ 30-50
/// rad/s) must be excited near their bandwidth, or a wrong Kf or Mv would go unseen.
const FORCE_EDGE: f64 = 0.1;
const W_FORCE_EDGE: f64 = PI / FORCE_EDGE;

fn pulse_edge(t: f64, h: f64, t_event: f64, r: f64) -> f64 {
    let x = t - t_event;
    if x <= 0.0 || x > 2.0 {
        0.0
    } else if x < r {
        h * 0.5 * (1.0 - (PI * x / r).cos())
    } else if x > 2.0 - r {
        h * 0.5 * (1.0 - (PI * (2.0 - x) / r).cos())
    } else {
        h
    }
}

fn half_sine(t: f64, h: f64) -> (f64, f64) {
    if t > T_EVENT && t <= T_EVENT + 2.0 {
        let x = 0.5 * PI * (t - T_EVENT);
        (h * x.sin(), h * 0.5 * PI * x.cos())
    } else {
        (0.0, 0.0)
    }
}

fn params(control: ControlType, g: f64, gains: (f64, f64, f64, f64, f64, f64)) -> JointParams {
    let (ki, kd, kf, mv, dv, kv) = gains;
    JointParams {
        ts: TS,
        control,
        nominal: NominalJoint {
            jn: 1.28,
            ktn: 0.59,
            gear_ratio: 192.0,
            current_limit: 10.0,
            coulomb: 0.0,
            viscous: 0.0,
            v_eps: 0.01,
        },
        gains: Gains {
            g_dob: g,
            g_rtob: g,
            g_pd: 1000.0,
            ki,
            kd,
            kf,
            mv,
            dv,
            kv,
        },
        pasf: PasfParams::default(),
    }
}

struct Run {
    ticks: Vec<(f64, JointTick)>,
    #[allow(dead_code)]
    max_switch_step: f64,
}

fn simulate(
    p: &JointParams,
    env: (f64, f64),
    cmd: &dyn Fn(f64) -> Commands,
    fexo: &dyn Fn(f64) -> f64,
) -> Run {
    simulate_until(p, env, cmd, fexo, T_CMP, T_END)
}

fn simulate_until(
    p: &JointParams,
    env: (f64, f64),
    cmd: &dyn Fn(f64) -> Commands,
    fexo: &dyn Fn(f64) -> f64,
    t_cmp: f64,
    t_end: f64,
) -> Run {
    let mut jc = JointControl::new(p).unwrap();
    let mut plant = Plant {
        j: 1.2,
        ktgr: 0.59 * 192.0,
        d: env.0,
        k: env.1,
        q: Q_ENC,
        theta: 0.0,
        omega: 0.0,
    };
    let mut i_prev = 0.0;
    let mut ticks = Vec::new();
    let mut max_switch_step: f64 = 0.0;
    let n = (t_end / TS).round() as usize;
    for k in 0..=n {
        let t = k as f64 * TS;
        let tick = jc.step(&JointInput {
            t,
            theta: plant.encoder(),
            i_ref_prev: i_prev,
            tau_gravity: 0.0,
            cmd: cmd(t),
        });
        if (t - p.pasf.t_switch).abs() < 1.5 * TS {
            max_switch_step = max_switch_step.max((tick.current - i_prev).abs());
        }
        if t >= t_cmp - 1e-9 {
            ticks.push((t, tick));
        }
        plant.step(tick.current, t, TS, fexo);
        i_prev = tick.current;
    }
    Run {
        ticks,
        max_switch_step,
    }
}

/// Max deviation of `meas` from `expected(t)` over the comparison window.
fn worst(run: &Run, meas: impl Fn(&JointTick) -> f64, expected: impl Fn(f64) -> f64) -> f64 {
    run.ticks
        .iter()
        .map(|(t, k)| (meas(k) - expected(*t)).abs())
        .fold(0.0, f64::max)
}

/// Max deviation of the centred (2·SMOOTH+1)-sample mean of `meas` from `expected(t)`
/// (for the noisy f̂ signals, see the module comment).
fn worst_smooth(run: &Run, meas: impl Fn(&JointTick) -> f64, expected: impl Fn(f64) -> f64) -> f64 {
    let m: Vec<f64> = run.ticks.iter().map(|(_, k)| meas(k)).collect();
    let w = SMOOTH;
    let mut sum: f64 = m[..2 * w].iter().sum();
    let mut e: f64 = 0.0;
    for i in w..m.len().saturating_sub(w) {
        sum += m[i + w];
        e = e.max((sum / (2 * w + 1) as f64 - expected(run.ticks[i].0)).abs());
        sum -= m[i - w];
    }
    e
}

/// Response of `tf` to an event input starting from rest before the event.
fn event_response(tf: &Tf, u: impl Fn(f64) -> f64) -> Box<dyn Fn(f64) -> f64> {
    event_response_at(tf, u, T_EVENT, T_END)
}

fn event_response_at(
    tf: &Tf,
    u: impl Fn(f64) -> f64,
    t_event: f64,
    t_end: f64,
) -> Box<dyn Fn(f64) -> f64> {
    let t0 = t_event - 0.5;
    let y = tf.simulate(u, t0, TS, ((t_end - t0) / TS).round() as usize + 2);
    Box::new(move |t: f64| {
        if t < t0 {
            0.0
        } else {
            y[((t - t0) / TS).round() as usize]
        }
    })
}

fn peak(f: &dyn Fn(f64) -> f64) -> f64 {
    (0..((T_END - T_CMP) / 0.001) as usize)
        .map(|i| f(T_CMP + i as f64 * 0.001).abs())
        .fold(0.0, f64::max)
}

struct Check<'a> {
    name: &'a str,
    error: f64,
    tol: f64,
}

fn assert_all(control: &str, checks: &[Check]) {
    for c in checks {
        eprintln!(
            "{control}: {}: max error {:.3e} (tolerance {:.3e})",
            c.name, c.error, c.tol
        );
    }
    for c in checks {
        assert!(
            c.error <= c.tol,
            "{control}: {} error {:.3e} > {:.3e}",
            c.name,
            c.error,
            c.tol
        );
    }
}

// Transfer functions (ascending coefficients), Ze = D + K/s, Cv = Ki/s + Kd, Zv = Dv + Kv/s.
fn t_velocity(ki: f64, kd: f64) -> Tf {
    Tf::new(&[ki, kd], &[ki, kd, 1.0]) // Cv/(s+Cv), also θ -> θ
}
/// Inertia error of the test plant, J - Jn (kg m²). The RTOB measures
/// f̂ = Q(f + (J - Jn)θ̈): the force loops, closed on f̂, see the environment
/// Ze' = Ze + (J - Jn)s. Neglecting it would put a 16 % (1/Mv laws: Mv + ΔJ = 0.42 for 0.5)
/// or 40 % (Kf = 5: 1 + Kf ΔJ = 0.6) error into the s² coefficient of (11), (15), (30), (36).
const DJ: f64 = 1.2 - 1.28;
/// (11)/(15) with the environment the RTOB sees: Kf Ze'/(s + Kf Ze').
fn t_force_seen(kf: f64, d: f64, k: f64) -> Tf {
    Tf::new(&[kf * k, kf * d, kf * DJ], &[kf * k, kf * d, 1.0 + kf * DJ])
}
/// (30)/(36) with the environment the RTOB sees: Ze'/(Mv s + Ze').
fn t_force_mv_seen(mv: f64, d: f64, k: f64) -> Tf {
    Tf::new(&[k, d, DJ], &[k, d, mv + DJ])
}
/// θ̂ response to f_exo under Cv with the impedance Hv: -Cv/(s + R Cv) Hv⁻¹ / s (eq. 21, 25).
fn t_cv_impedance(ki: f64, kd: f64, mv: f64, dv: f64, kv: f64, d: f64, k: f64) -> Tf {
    let den = padd(
        &pmul(&[kv, dv, mv], &[ki, kd, 1.0]),
        &pmul(&[ki, kd], &[k, d]),
    );
    Tf::new(&[-ki, -kd], &den)
}
/// θ̂ response to f_exo under C = 1/Mv with Zv: -1/(Mv s² + (Dv+D) s + Kv+K) (eq. 31, 35).
fn t_mv_impedance(mv: f64, dv: f64, kv: f64, d: f64, k: f64) -> Tf {
    Tf::new(&[-1.0], &[kv + k, dv + d, mv])
}

/// The nominal event response `n(t)` with the PASF leak of eq. (7) added the way the loops
/// see it (quasi-static, see the tests): `g_in·n(t) + Σ_k g_gh·p^(k-1)·n(t - kΠ)`, with `g_in`
/// the gain during the event, `g_gh` the ghost in the period after it and p the lifted pole
/// (the ghost fades by p per period).
fn with_leak(n: Box<dyn Fn(f64) -> f64>, g_in: f64, g_gh: f64) -> impl Fn(f64) -> f64 {
    let p = (2.0 - RHO * PERIOD) / (2.0 + RHO * PERIOD);
    move |t: f64| {
        g_in * n(t)
            + (1..=4)
                .map(|k| g_gh * p.powi(k - 1) * n(t - k as f64 * PERIOD))
                .sum::<f64>()
    }
}

/// Max |θ̈| (rad/s²) of a Periodic angle.
fn max_accel(th: &Periodic) -> f64 {
    th.0.iter().map(|(w, c)| w * w * c.norm()).sum()
}

#[test]
fn pvaf_periodic_velocity_and_aperiodic_force() {
    // Environment: K = 500 N m/rad. The periodic loop is a stiff PD+I on θ̂_p (Ki = 6400); the
    // λ-leak of the aperiodic deflection into θ̂_p meets it with λKi = 63 s⁻² against the
    // force loop's Kf·K = 2500 s⁻² (2.5 %; with K = 20 N m/rad it would be 39 %).
    let (ki, kd, kf, d, k) = (6400.0, 160.0, 5.0, 20.0, 500.0);
    let g = 500.0;
    let p = params(ControlType::Pvaf, g, (ki, kd, kf, 0.0, 0.0, 0.0));
    let th = motion(0.05, 0.01);
    let fa = |t: f64| pulse_edge(t, -5.0, T_EVENT, FORCE_EDGE);
    let run = simulate(
        &p,
        (d, k),
        &|t| Commands {
            theta_p: th.at(t),
            v_p: th.deriv(t),
            f_a: fa(t),
            ..Default::default()
        },
        &|_| 0.0,
    );
    let want_p = th.through(&t_velocity(ki, kd)); // (10)
    // Interference, quasi-static and lifted (x: aperiodic deflection, a_ref = 0):
    // during the event θ̂_p = λx, f̂_a = (1-λ)Kx: -Ki·λx + Kf(f_cmd - (1-λ)Kx) = 0, so
    // f̂_a = g_in·f_cmd, g_in = (1-λ)KfK/(λKi + (1-λ)KfK) = 0.975.
    // In the period after, θ̂_p carries the ghost 2λ·x_ev(t-Π) and f̂_a = K((1-λ)x - 2λx_ev):
    // -Ki(λx + 2λx_ev) - KfK((1-λ)x - 2λx_ev) = 0 gives f̂_a = g_gh·f_ev(t-Π),
    // g_gh = 2λ[(1-λ)(KfK - Ki)/(λKi + (1-λ)KfK) - 1] = -0.050: the stiff periodic loop
    // pulls the arm back against the ghost, 2.5 times the bare 2λ.
    let lam = lambda();
    let den = lam * ki + (1.0 - lam) * kf * k;
    let g_in = (1.0 - lam) * kf * k / den;
    let g_gh = 2.0 * lam * ((1.0 - lam) * (kf * k - ki) / den - 1.0);
    let want_a = with_leak(event_response(&t_force_seen(kf, d, k), fa), g_in, g_gh); // (11) + leak
    let (ep, ea) = (0.1, 5.0);
    // Residual budget of f̂_a: the DOB leaves the disturbance acceleration (1-Q)f/Jn, which
    // the force loop turns into a force error (1-Q)f/(Jn Kf) (edge frequency π/0.1 s: 1 %
    // of ea); the RTOB's (J - Jn)θ̈ of the periodic motion lands in f̂_p, only λ of it in
    // f̂_a; the quasi-static leak model misses the dynamic part of the leak at the edges
    // (Kd·λ·v and the ghost's own edge: ≤ λ·ea); the 10 ms mean of f̂ keeps ≤ 0.13 N m of
    // quantisation noise.
    let tol_a = one_minus_q(g, W_FORCE_EDGE) * ea / (1.28 * kf)
        + lam * (1.28 - 1.2) * max_accel(&th)
        + lam * ea
        + noise_f(g, 1.28);
    assert_all(
        "pvaf",
        &[
            Check {
                name: "periodic θ̂_p (10)",
                error: worst(&run, |x| x.theta_p, |t| want_p.at(t)),
                tol: 0.03 * ep + 0.03 * (5.0 / k),
            },
            Check {
                name: "aperiodic f̂_a (11) + PASF leak",
                error: worst_smooth(&run, |x| x.f_a, &want_a),
                tol: tol_a,
            },
        ],
    );
}

#[test]
fn pfav_periodic_force_and_aperiodic_velocity() {
    let (ki, kd, kf, d, k) = (6400.0, 240.0, 2.0, 20.0, 500.0);
    let g = 500.0;
    let p = params(ControlType::Pfav, g, (ki, kd, kf, 0.0, 0.0, 0.0));
    // 5(1 - cos πt) + sin 10πt: the 10th harmonic (31 rad/s) sits near the force loop's
    // bandwidth √(Kf K) = 32 rad/s, where (15) depends on Kf (|T| = 1.28 there).
    let fp = Periodic(vec![
        (0.0, C64::new(5.0, 0.0)),
        (PI, C64::new(-5.0, 0.0)),
        (10.0 * PI, C64::new(0.0, -1.0)),
    ]);
    let run = simulate(
        &p,
        (d, k),
        &|t| {
            let (th, v) = half_sine(t, 0.01);
            Commands {
                f_p: fp.at(t),
                theta_a: th,
                v_a: v,
                ..Default::default()
            }
        },
        &|_| 0.0,
    );
    let want_p = fp.through(&t_force_seen(kf, d, k)); // (15), Ze' as the RTOB sees it
    let want_a = event_response(&t_velocity(ki, kd), |t| half_sine(t, 0.01).0); // (16)
    let (ep, ea) = (10.0, 0.01);
    // Interference on f̂_p: the aperiodic move x_ev (0.01 rad) pushes f_ev = K x_ev + D v_ev
    // (5.03 N m) into the wall; λ of it leaks into f̂_p during the event and a ghost of 2λ
    // stays in the period after. The stiff velocity loop holds x: the periodic force loop's
    // reaction to the ghost moves it by only 2λ(Ki - KfK)/(λKfK + (1-λ)Ki) = 1.7 % of x_ev,
    // so f̂_p deviates by ≈ 2λ·f_ev (0.10 N m). DOB: the force error (1-Q)f/(Jn Kf) of each
    // harmonic (the RTOB's (J - Jn)θ̈ is in the expected response); noise of the 10 ms mean
    // 0.13 N m.
    let lam = lambda();
    let f_ev = k * ea + d * ea * 0.5 * PI;
    let dob: f64 = want_p
        .0
        .iter()
        .map(|(w, c)| one_minus_q(g, *w) * c.norm() / (1.28 * kf))
        .sum();
    let tol_p = 2.0 * lam * f_ev * 1.02 + dob + noise_f(g, 1.28);
    assert_all(
        "pfav",
        &[
            Check {
                name: "periodic f̂_p (15)",
                error: worst_smooth(&run, |x| x.f_p, |t| want_p.at(t)),
                tol: tol_p,
            },
            Check {
                name: "aperiodic θ̂_a (16)",
                error: worst(&run, |x| x.theta_a, &want_a),
                tol: 0.03 * ea + 0.03 * ep / k,
            },
        ],
    );
}

#[test]
fn pvai_periodic_velocity_and_aperiodic_impedance() {
    let (ki, kd, mv, dv, kv, d, k) = (400.0, 40.0, 2.0, 50.0, 400.0, 5.0, 100.0);
    let p = params(ControlType::Pvai, 300.0, (ki, kd, 0.0, mv, dv, kv));
    let th = motion(0.05, 0.01);
    let fexo = |t: f64| pulse(t, 10.0);
    let run = simulate(
        &p,
        (d, k),
        &|t| Commands {
            theta_p: th.at(t),
            v_p: th.deriv(t),
            ..Default::default()
        },
        &fexo,
    );
    let want_p = th.through(&t_velocity(ki, kd)); // (20)
    let tf_a = t_cv_impedance(ki, kd, mv, dv, kv, d, k); // (21)
    let want_a = event_response(&tf_a, fexo);
    let ea = peak(&want_a);
    let ep = 0.1;
    assert_all(
        "pvai",
        &[
            Check {
                name: "periodic θ̂_p (20)",
                error: worst(&run, |x| x.theta_p, |t| want_p.at(t)),
                tol: 0.03 * ep + 0.03 * ea,
            },
            Check {
                name: "aperiodic impedance θ̂_a (21)",
                error: worst(&run, |x| x.theta_a, &want_a),
                tol: 0.03 * ea + 0.03 * ep,
            },
        ],
    );
}

#[test]
fn piav_periodic_impedance_and_aperiodic_velocity() {
    let (ki, kd, mv, dv, kv, d, k) = (400.0, 40.0, 2.0, 50.0, 400.0, 5.0, 100.0);
    let p = params(ControlType::Piav, 300.0, (ki, kd, 0.0, mv, dv, kv));
    let fexo_p = Periodic(vec![(PI, C64::new(0.0, -10.0))]); // 10 sin(πt): an operator moving the arm
    let run = simulate(
        &p,
        (d, k),
        &|t| {
            let (th, v) = half_sine(t, 0.01);
            Commands {
                theta_a: th,
                v_a: v,
                ..Default::default()
            }
        },
        &|t| fexo_p.at(t),
    );
    let want_p = fexo_p.through(&t_cv_impedance(ki, kd, mv, dv, kv, d, k)); // (25)
    let want_a = event_response(&t_velocity(ki, kd), |t| half_sine(t, 0.01).0); // (26)
    let ep = 2.0 * want_p.0[0].1.norm();
    let ea = 0.01;
    assert_all(
        "piav",
        &[
            Check {
                name: "periodic impedance θ̂_p (25)",
                error: worst(&run, |x| x.theta_p, |t| want_p.at(t)),
                tol: 0.03 * ep + 0.03 * ea,
            },
            Check {
                name: "aperiodic θ̂_a (26)",
                error: worst(&run, |x| x.theta_a, &want_a),
                tol: 0.03 * ea + 0.03 * ep,
            },
        ],
    );
}

#[test]
fn pfai_periodic_force_and_aperiodic_impedance() {
    // Start-up gain Kf = 1/Mv: the force start-up then leaves the periodic steady state of
    // (30) and nothing has to migrate at the switch. (With Table III's Kf = 3 against
    // 1/Mv = 2 the difference, 0.3 N m at the 10th harmonic, would be absorbed only at
    // ρK/(K + Kv)-like rates, τ ≈ 300 s; PIAF's test covers that migration.)
    let (mv, dv, kv, d, k) = (0.5, 10.0, 1000.0, 20.0, 500.0);
    let kf = 1.0 / mv;
    let g = 500.0;
    let p = params(ControlType::Pfai, g, (0.0, 0.0, kf, mv, dv, kv));
    // 5(1 - cos πt) + sin 10πt: the 10th harmonic (31 rad/s) sits at the bandwidth of (30),
    // √(K/Mv) = 32 rad/s, where (30) depends on Mv (|T| = 1.6 there).
    let fp = Periodic(vec![
        (0.0, C64::new(5.0, 0.0)),
        (PI, C64::new(-5.0, 0.0)),
        (10.0 * PI, C64::new(0.0, -1.0)),
    ]);
    let fexo = |t: f64| pulse(t, 10.0);
    let run = simulate(
        &p,
        (d, k),
        &|t| Commands {
            f_p: fp.at(t),
            ..Default::default()
        },
        &fexo,
    );
    let tf_p = t_force_mv_seen(mv, d, k);
    let want_p = fp.through(&tf_p); // (30), Ze' as the RTOB sees it
    let tf_a = t_mv_impedance(mv, dv, kv, d, k);
    let want_a = event_response(&tf_a, fexo); // (31)
    let (ep, ea) = (10.0, peak(&want_a));
    // Interference on f̂_p: the push (10 N m) makes the aperiodic reaction f̂_ev = K θ_ev +
    // f_exo (θ_ev ≈ -10/(Kv + K): 6.7 N m); λ of it leaks into f̂_p, a ghost of 2λ stays in
    // the period after, and the loops hardly react to it (the impedance loop's reaction moves
    // θ by 2λKv/(K + Kv) of θ_ev, i.e. λ·f̂_ev more in f̂_p): ≤ 3λ·max f̂_ev.
    // Start-up: the force start-up (Kf = 3) leaves f̂ = 3Ze/(s + 3Ze)·f_cmd, (30) wants
    // (Ze/Mv)/(s + Ze/Mv) (1/Mv = 2); the PASF absorbs the difference only at ρ/3, so it
    // is still there: |T_start - T_30| at π times the harmonic's 5 N m (0.016 N m).
    // DOB: (1-Q(π)) of the periodic force; noise of the 10 ms mean 0.13 N m.
    let lam = lambda();
    let fev = {
        let th = event_response(&tf_a, fexo);
        (0..4000)
            .map(|i| T_EVENT + i as f64 * 1e-3)
            .map(|t| (k * th(t) + fexo(t)).abs())
            .fold(0.0, f64::max)
    };
    let dob: f64 = want_p
        .0
        .iter()
        .map(|(w, c)| one_minus_q(g, *w) * c.norm() * mv / 1.28)
        .sum();
    let tol_p = 3.0 * lam * fev + dob + noise_f(g, 1.28);
    assert_all(
        "pfai",
        &[
            Check {
                name: "periodic f̂_p (30)",
                error: worst_smooth(&run, |x| x.f_p, |t| want_p.at(t)),
                tol: tol_p,
            },
            Check {
                name: "aperiodic impedance θ̂_a (31)",
                error: worst(&run, |x| x.theta_a, &want_a),
                tol: 0.03 * ea + 0.03 * ep / k,
            },
        ],
    );
}

#[test]
fn piaf_periodic_impedance_and_aperiodic_force() {
    // PIAF starts under force control (Kf = 3, f_cmd = 0), whose periodic response to the
    // operator's 10 sin(πt) N m (θ = -Kf f_exo/(s² + Kf D s + Kf K), 0.020 rad) differs from
    // the impedance objective (35) (0.0067 rad). At the switch the difference is an
    // aperiodic step to the ρ = 0.01 PASF: θ̂_p still holds the old motion and Kv·θ̂_p drives
    // the arm almost in antiphase (20 N m of periodic f̂_a right after the switch). Per
    // period, with the loop quasi-static at ω = π (V: phasor of v, Y: of v̂_p):
    //   V_k = -(Zv·Y_k + F_exo)/(Mv s + Ze),   Y_k = cx(V_k + V_k-1) + cy·Y_k-1,
    // which converges at ≈ ρ|Mv s + Ze + Zv|/|Mv s + Ze| = 3ρ (τ ≈ 33 s). This test checks
    // that migration against the recursion, then (35)/(36) once it has died out: the event
    // is at 200 s (95 periods after the switch, e^-5.7 of the start-up difference left).
    let (kf, mv, dv, kv, d, k) = (3.0, 0.5, 10.0, 1000.0, 20.0, 500.0);
    let g = 500.0;
    let (t_event, t_cmp, t_end) = (200.0, 196.0, 208.0);
    let p = params(ControlType::Piaf, g, (0.0, 0.0, kf, mv, dv, kv));
    let fx = C64::new(0.0, -10.0);
    let fexo_p = Periodic(vec![(PI, fx)]);
    let fa = |t: f64| pulse_edge(t, -5.0, t_event, FORCE_EDGE);
    let run = simulate_until(
        &p,
        (d, k),
        &|t| Commands {
            f_a: fa(t),
            ..Default::default()
        },
        &|t| fexo_p.at(t),
        11.999,
        t_end,
    );
    // The lifted recursion (ideal ACS and RTOB).
    let s = C64::new(0.0, PI);
    let (ze, zv) = (d + k / s, dv + kv / s);
    let (a, b) = (-fx / (mv * s + ze), -zv / (mv * s + ze));
    let rp = RHO * PERIOD;
    let (cx, cy) = (rp / (rp + 2.0), (2.0 - rp) / (rp + 2.0));
    let v_start = -kf * fx / (s + kf * ze);
    let mut lifted = vec![];
    let (mut y, mut v) = (v_start, v_start);
    for _ in 0..100 {
        y = (cx * (a + v) + cy * y) / (1.0 - cx * b);
        v = a + b * y;
        lifted.push(y);
    }
    let t_switch = p.pasf.t_switch;
    let th_lifted = |t: f64| {
        let y = lifted[((t - t_switch) / PERIOD).floor() as usize];
        (y / s * C64::from_polar(1.0, PI * t)).re
    };
    // Migration window 12..40 s (from the second period after the switch, when the switch
    // transient and the bumpless bias have died out). The recursion holds each period's
    // phasor while the arm follows its per-period step within ~0.1 s: budget one step
    // |Y_k - Y_k-1|/π, plus (1-Q(π)) of the motion and a few encoder counts.
    let step = (1..lifted.len())
        .map(|i| (lifted[i] - lifted[i - 1]).norm() / PI)
        .fold(0.0, f64::max);
    let mig: Vec<_> = run.ticks.iter().filter(|(t, _)| *t < 40.0).collect();
    let max_th = mig.iter().map(|(_, x)| x.theta_p.abs()).fold(0.0, f64::max);
    let e_mig = mig
        .iter()
        .map(|(t, x)| (x.theta_p - th_lifted(*t)).abs())
        .fold(0.0, f64::max);
    let tol_mig = step + one_minus_q(g, PI) * max_th + 5.0 * Q_ENC;
    // Late window: what is left of the migration, from the recursion.
    let k_cmp = ((t_cmp - t_switch) / PERIOD).floor() as usize;
    let y_inf = a / (1.0 - b);
    let left_v = (lifted[k_cmp] - y_inf).norm();
    let late = Run {
        ticks: run
            .ticks
            .iter()
            .filter(|(t, _)| *t >= t_cmp)
            .cloned()
            .collect(),
        max_switch_step: 0.0,
    };
    let want_p = fexo_p.through(&t_mv_impedance(mv, dv, kv, d, k)); // (35)
    let n_a = event_response_at(&t_force_mv_seen(mv, d, k), fa, t_event, t_end); // (36), Ze'

    // Interference of the event (x: aperiodic deflection, f̂ = Kx as f_exo is periodic):
    // during it θ̂_p = λx: -Kv·λx - Kx + f_cmd = 0, f̂_a = (1-λ)Kx = g_in·f_cmd,
    // g_in = (1-λ)K/(K + λKv) = 0.971; after it θ̂_p carries 2λx_ev:
    // -Kv(λx + 2λx_ev) - Kx = 0, f̂_a = Kx - K(λx + 2λx_ev) = g_gh·f_ev(t-Π),
    // g_gh = -2λ(K + Kv)/(K + λKv) = -0.058: the periodic stiffness Kv amplifies the ghost.
    let lam = lambda();
    let g_in = (1.0 - lam) * k / (k + lam * kv);
    let g_gh = -2.0 * lam * (k + kv) / (k + lam * kv);
    let want_a = with_leak(n_a, g_in, g_gh);
    let ep = 2.0 * want_p.0[0].1.norm();
    let ea = 5.0;
    // θ̂_p (35): the migration left (|ΔV|/π), (1-Q(π)) of the motion, the event's leak
    // (2λ of its deflection ea/K, the loop keeps 98 % of it: K/(K + λKv)).
    let tol_p = left_v / PI + one_minus_q(g, PI) * ep + 2.0 * lam * ea / k + 5.0 * Q_ENC;
    // f̂_a (36) + leak: the migration left (|Ze ΔV|), the DOB's force error (1-Q)f·Mv/Jn at
    // the edges (the operator's periodic force stays in f̂_p), the dynamic part of the leak
    // (≤ λ·ea), and the noise bound of the 10 ms mean.
    let tol_a = (ze * (lifted[k_cmp] - y_inf)).norm()
        + one_minus_q(g, W_FORCE_EDGE) * ea * mv / 1.28
        + lam * ea
        + noise_f(g, 1.28);
    assert_all(
        "piaf",
        &[
            Check {
                name: "periodic θ̂_p: start-up migration (lifted PASF recursion)",
                error: e_mig,
                tol: tol_mig,
            },
            Check {
                name: "periodic impedance θ̂_p (35)",
                error: worst(&late, |x| x.theta_p, |t| want_p.at(t)),
                tol: tol_p,
            },
            Check {
                name: "aperiodic f̂_a (36) + PASF leak",
                error: worst_smooth(&late, |x| x.f_a, &want_a),
                tol: tol_a,
            },
        ],
    );
}

#[test]
fn conventional_controls() {
    // Position: θ = Cv/(s+Cv) θcmd; the reaction force (wall and a 10 N m push) is rejected.
    let (ki, kd, d, k) = (400.0, 40.0, 5.0, 100.0);
    let th = motion(0.05, 0.01);
    let fexo = |t: f64| pulse(t, 10.0);
    let p = params(ControlType::Position, 300.0, (ki, kd, 0.0, 0.0, 0.0, 0.0));
    let run = simulate(
        &p,
        (d, k),
        &|t| Commands {
            theta_p: th.at(t),
            v_p: th.deriv(t),
            ..Default::default()
        },
        &fexo,
    );
    let want = th.through(&t_velocity(ki, kd));
    // The DOB passes (1-Q) of the 10 N m step: peak deviation ≈ 10/(Jn g) / (Kd) ≈ 1e-3 rad.
    let pos = Check {
        name: "θ (position)",
        error: worst(&run, |x| x.theta, |t| want.at(t)),
        tol: 0.03 * 0.1 + 1.5e-3,
    };
    assert!(
        run.ticks
            .iter()
            .all(|(_, x)| x.mode == ControlType::Position && !x.startup)
    );
    // Force: f̂ = Kf Ze/(s + Kf Ze) fcmd + s/(s + Kf Ze) f_exo.
    let (kf, d2, k2) = (2.0, 20.0, 500.0);
    let fcmd = Periodic(vec![(0.0, C64::new(5.0, 0.0)), (PI, C64::new(-5.0, 0.0))]);
    let p = params(ControlType::Force, 500.0, (0.0, 0.0, kf, 0.0, 0.0, 0.0));
    let run = simulate(
        &p,
        (d2, k2),
        &|t| Commands {
            f_p: fcmd.at(t),
            ..Default::default()
        },
        &fexo,
    );
    let want_p = fcmd.through(&t_force_seen(kf, d2, k2));
    let rej = Tf::new(&[0.0, 1.0], &[kf * k2, kf * d2, 1.0]);
    let rej = Tf::new(&pmul(&rej.num, &[0.0, 1.0]), &rej.den); // s²/(s² + Kf D s + Kf K) · f_exo
    let want_a = event_response(&rej, fexo);
    // f̂ is compared through the 10 ms mean (module comment). Budget: the DOB passes (1-Q)
    // of the 10 N m push at its edge frequency π/0.25 s (2.5 %) and of the 10 N m periodic
    // force at π (0.6 %), the RTOB sees (J - Jn)θ̈ (θ ≈ f/K: < 0.01 N m), noise 0.13 N m.
    let force = Check {
        name: "f̂ (force)",
        error: worst_smooth(&run, |x| x.f, |t| want_p.at(t) + want_a(t)),
        tol: one_minus_q(500.0, W_EDGE) * 10.0
            + one_minus_q(500.0, PI) * 10.0
            + 0.01
            + noise_f(500.0, 1.28),
    };
    // Impedance (admittance form): θ = -Cv/(s + R Cv) Hv⁻¹ f_exo / s about the equilibrium 0.
    let (mv, dv, kv) = (2.0, 50.0, 300.0);
    let p = params(ControlType::Impedance, 300.0, (ki, kd, 0.0, mv, dv, kv));
    let run = simulate(&p, (d, k), &|_| Commands::default(), &fexo);
    let want = event_response(&t_cv_impedance(ki, kd, mv, dv, kv, d, k), fexo);
    let imp = Check {
        name: "θ (impedance)",
        error: worst(&run, |x| x.theta, &want),
        tol: 0.03 * peak(&want) + 1e-4,
    };
    assert_all("conventional", &[pos, force, imp]);
}

#[test]
fn switch_at_10_s_is_bumpless() {
    // PVAF with an aperiodic force command across the switch (9 < t < 11 s): the P/A law's
    // a_ref differs from the position law's by Kf·5 = 25 rad/s² (0.28 A) at the switch.
    let (ki, kd, kf, d, k) = (6400.0, 160.0, 5.0, 20.0, 2000.0);
    let th = motion(0.05, 0.01);
    for control in ControlType::PA {
        let p = params(control, 500.0, (ki, kd, kf, 0.5, 10.0, 1000.0));
        let mut jc = JointControl::new(&p).unwrap();
        let mut plant = Plant {
            j: 1.2,
            ktgr: 0.59 * 192.0,
            d,
            k,
            q: 2e-6,
            theta: 0.0,
            omega: 0.0,
        };
        let mut i_prev = 0.0;
        let mut worst_switch: f64 = 0.0;
        let mut worst_before: f64 = 0.0;
        for n in 0..(10.5 / TS) as usize {
            let t = n as f64 * TS;
            let f_a = if t > 9.0 && t < 11.0 { -5.0 } else { 0.0 };
            let cmd = Commands {
                theta_p: th.at(t),
                v_p: th.deriv(t),
                f_a,
                ..Default::default()
            };
            let x = jc.step(&JointInput {
                t,
                theta: plant.encoder(),
                i_ref_prev: i_prev,
                tau_gravity: 0.0,
                cmd,
            });
            let step = (x.current - i_prev).abs();
            if (t - 10.0).abs() < 0.5 * TS {
                worst_switch = worst_switch.max(step);
                assert_eq!(x.mode, control);
                assert!(!x.startup && x.rho == 0.01);
            } else if t > 9.5 && t < 10.0 {
                worst_before = worst_before.max(step);
                assert!(x.startup && x.rho == 1.0 && x.mode == control.startup());
            }
            plant.step(x.current, t, TS, &|_| 0.0);
            i_prev = x.current;
        }
        eprintln!(
            "{control}: current step at the switch {worst_switch:.2e} A, largest step in the 0.5 s before {worst_before:.2e} A"
        );
        assert!(
            worst_switch < 0.05 * p.nominal.current_limit,
            "{control}: {worst_switch} A"
        );
        assert!(worst_switch < 0.02, "{control}: {worst_switch} A");
    }
}
