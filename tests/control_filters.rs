//! Every filter and observer against the continuous transfer function it implements:
//! response to sinusoids measured from the discrete block, within 0.1 dB and 1° below a
//! tenth of the Nyquist frequency (3142 rad/s at ts = 0.1 ms).

#[path = "control_common/mod.rs"]
mod common;

use common::{C64, db_deg_error, measure};
use patwin::control::{Dob, ImpedanceFilter, LowPass, PseudoDerivative, Rtob};

const TS: f64 = 1e-4;
const OMEGAS: [f64; 6] = [1.0, 10.0, 100.0, 500.0, 1500.0, 3100.0];

fn check(name: &str, got: C64, want: C64, w: f64) {
    let (db, deg) = db_deg_error(got, want);
    assert!(
        db.abs() < 0.1 && deg.abs() < 1.0,
        "{name} at {w} rad/s: {db:.4} dB, {deg:.4} deg (got {got}, want {want})"
    );
}

fn s(w: f64) -> C64 {
    C64::new(0.0, w)
}

#[test]
fn low_pass_matches_g_over_s_plus_g() {
    for g in [100.0, 500.0, 1000.0] {
        for w in OMEGAS {
            let mut f = LowPass::new(g, TS).unwrap();
            let got = measure(|x| f.step(x), w, TS, 20.0 / g);
            check("low-pass", got, C64::new(g, 0.0) / (s(w) + g), w);
        }
    }
}

#[test]
fn pseudo_derivative_matches_gs_over_s_plus_g() {
    let g = 1000.0;
    for w in OMEGAS {
        let mut f = PseudoDerivative::new(g, TS).unwrap();
        let got = measure(|x| f.step(x), w, TS, 0.02);
        check("pseudo-derivative", got, s(w) * g / (s(w) + g), w);
    }
}

#[test]
fn impedance_filter_matches_both_forms() {
    for (mv, dv, kv) in [(0.1, 50.0, 800.0), (2.0, 50.0, 300.0), (0.5, 10.0, 1000.0)] {
        for w in OMEGAS {
            let den = s(w) * s(w) * mv + s(w) * dv + kv;
            let mut f = ImpedanceFilter::new(mv, dv, kv, TS).unwrap();
            let settle = 40.0 * mv / dv.max(1e-3) + 0.2;
            let pos = measure(|x| f.step(x).position, w, TS, settle);
            if w < 2600.0 {
                check("1/(Mv s^2+Dv s+Kv)", pos, C64::new(1.0, 0.0) / den, w);
            } else {
                // Tustin's frequency warping on a 1/s^2 roll-off: the gain error at ω is
                // 40 log10((2/(ω ts)) tan(ω ts/2)) = 0.14 dB at a tenth of Nyquist, so the
                // position form meets 0.1 dB only up to 0.08 of Nyquist (2600 rad/s). Above
                // that it must equal the continuous response at the warped frequency.
                let ww = 2.0 / TS * (w * TS / 2.0).tan();
                let den_w = s(ww) * s(ww) * mv + s(ww) * dv + kv;
                check(
                    "1/(Mv s^2+Dv s+Kv) (warped)",
                    pos,
                    C64::new(1.0, 0.0) / den_w,
                    w,
                );
            }
            let mut f = ImpedanceFilter::new(mv, dv, kv, TS).unwrap();
            let vel = measure(|x| f.step(x).velocity, w, TS, settle);
            check("s/(Mv s^2+Dv s+Kv)", vel, s(w) / den, w);
        }
    }
}

#[test]
fn dob_estimate_is_q_times_ktgr_i_minus_jn_s_v() {
    let (jn, ktn, gr, g) = (1.28, 0.59, 192.0, 500.0);
    for w in OMEGAS {
        let q = C64::new(g, 0.0) / (s(w) + g);
        // Current path (the applied current the DOB is given), v = 0, a_ref = 0.
        let mut d = Dob::new(jn, ktn, gr, g, 1e9, TS).unwrap();
        let got = measure(
            |i| {
                d.step(0.0, 0.0, i);
                d.tau_dis()
            },
            w,
            TS,
            0.05,
        );
        check("DOB current path", got, q * ktn * gr, w);
        // Velocity path.
        let mut d = Dob::new(jn, ktn, gr, g, 1e9, TS).unwrap();
        let got = measure(
            |v| {
                d.step(0.0, v, 0.0);
                d.tau_dis()
            },
            w,
            TS,
            0.05,
        );
        check("DOB velocity path", got, -q * jn * s(w), w);
    }
}

#[test]
fn dob_current_command_and_saturation() {
    let mut d = Dob::new(1.28, 0.59, 192.0, 500.0, 2.0, TS).unwrap();
    // τ̂ = 0 at rest: I = Jn a / (Ktn Gr).
    let i = d.step(10.0, 0.0, 0.0);
    assert!((i - 1.28 * 10.0 / (0.59 * 192.0)).abs() < 1e-12);
    assert_eq!(d.step(1e6, 0.0, 0.0), 2.0);
    assert_eq!(d.step(-1e6, 0.0, 0.0), -2.0);
}

#[test]
fn rtob_matches_its_transfer_function_and_removes_friction_and_gravity() {
    let (jn, ktn, gr, g) = (0.86, 0.59, 120.0, 300.0);
    for w in OMEGAS {
        let q = C64::new(g, 0.0) / (s(w) + g);
        let mut r = Rtob::new(jn, ktn, gr, g, 0.0, 0.0, 0.01, TS).unwrap();
        let got = measure(|i| r.step(0.0, i, 0.0), w, TS, 0.05);
        check("RTOB current path", got, q * ktn * gr, w);
        let mut r = Rtob::new(jn, ktn, gr, g, 0.0, 0.0, 0.01, TS).unwrap();
        let got = measure(|v| r.step(v, 0.0, 0.0), w, TS, 0.05);
        check("RTOB velocity path", got, -q * jn * s(w), w);
        // Viscous friction Dc: the velocity path becomes -Q (Jn s + Dc).
        let dc = 3.0;
        let mut r = Rtob::new(jn, ktn, gr, g, 0.0, dc, 0.01, TS).unwrap();
        let got = measure(|v| r.step(v, 0.0, 0.0), w, TS, 0.05);
        check("RTOB with viscous friction", got, -q * (s(w) * jn + dc), w);
    }
    // Constant current holding gravity and Coulomb friction while moving at 0.5 rad/s:
    // f̂ settles to Ktn Gr I - Fc - τ_grav (the velocity term vanishes for constant v).
    let (fc, tg, i) = (2.0, 15.0, 0.4);
    let mut r = Rtob::new(jn, ktn, gr, g, fc, 0.0, 0.01, TS).unwrap();
    let mut f = 0.0;
    for _ in 0..2000 {
        f = r.step(0.5, i, tg);
    }
    let want = ktn * gr * i - fc * (0.5f64 / 0.01).tanh() - tg;
    assert!((f - want).abs() < 1e-6, "{f} vs {want}");
    // Paper's sign: a reaction that opposes positive motion is positive: the motor pushes
    // +5 N m against a wall at rest -> f̂ = +5.
    let mut r = Rtob::new(jn, ktn, gr, g, 0.0, 0.0, 0.01, TS).unwrap();
    for _ in 0..2000 {
        f = r.step(0.0, 5.0 / (ktn * gr), 0.0);
    }
    assert!((f - 5.0).abs() < 1e-9);
}
