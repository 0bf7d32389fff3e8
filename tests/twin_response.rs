//! T(jω) measured on the twin (`analysis::twin_response`) against the analysis of
//! `analysis::sensitivity`: position control of joint 1 at posture (b) under the ideal
//! profile, Jn the truth's inertia, the joint's viscous friction as the environment, a slow
//! sweep of the joint (0.5 rad/s) so that Coulomb friction is a constant torque.
//!
//! Measured here (6 frequencies, 50 rad/s to 0.3 π/ts): 0.006 dB / 0.05° at 50 rad/s,
//! ≤ 0.094 dB / 0.7° to 406 rad/s, 0.04 dB / 4.4° at 1159 rad/s; at 3305 and 9425 rad/s the
//! continuous analysis departs from the sampled loop (Tustin filters, the hold as a half
//! sample): 0.17 dB / 10° and 1.08 dB / 21°.

mod common;

use patwin::analysis::Bode;
use patwin::analysis::sensitivity::{SensitivityParams, complementary_sensitivity};
use patwin::analysis::twin_response::{
    ResponseOptions, measure_point, measure_response, test_frequencies,
};
use patwin::control::ControlType;
use patwin::robot::RobotDescription;
use std::path::PathBuf;

/// Where the continuous analysis is held to the tight tolerance: ω ts ≤ 0.12.
const TIGHT_BAND_RAD_S: f64 = 1200.0;
/// Tight: gain (dB), phase (deg). The measurement's own error is 100x below (see below).
const TIGHT: (f64, f64) = (0.2, 6.0);
/// Up to 0.3 of the Nyquist frequency.
const LOOSE: (f64, f64) = (1.5, 25.0);

/// The scenario of the module docs, and the analytic loop it builds.
pub fn joint_1_loop(tag: &str) -> (PathBuf, SensitivityParams) {
    let desc =
        RobotDescription::load(common::repo_root().join("robot/motoman_yr_upj3.urdf")).unwrap();
    let (mut json, jn) = common::slow_joint_1_position_loop();
    json["realism"] = serde_json::json!({"profile": "ideal"});
    let dir = common::temp_dir(&format!("twin-response-{tag}"));
    let path = common::write_scenario(&dir, "response.json", json);
    let p = SensitivityParams {
        mn: jn,
        g: 500.0,
        ki: 6400.0,
        kd: 160.0,
        d: desc.joints[0].viscous_friction,
        k: 0.0,
        ts: 1e-4,
        g_pd: 1000.0,
        ..SensitivityParams::default()
    };
    (path, p)
}

fn opts(omegas: Vec<f64>) -> ResponseOptions {
    ResponseOptions {
        joint: 0,
        amplitude_a: 0.2,
        omegas,
        settle_s: 0.1,
        periods: 4,
    }
}

fn errors(h: nalgebra::Complex<f64>, an: nalgebra::Complex<f64>) -> (f64, f64) {
    (
        Bode::from_complex(h).gain_db - Bode::from_complex(an).gain_db,
        (h / an).arg().to_degrees(),
    )
}

#[test]
fn measured_t_matches_the_analysis_on_the_ideal_twin() {
    let (path, p) = joint_1_loop("match");
    let nyquist = std::f64::consts::PI / 1e-4;
    let o = opts(test_frequencies(50.0, 0.3 * nyquist, 6));
    let r = measure_response(&path, None, ControlType::Position, &p, &o).unwrap();
    assert_eq!(r.joint, "joint_1_s");
    assert!((r.truth_inertia / p.mn - 1.0).abs() < 1e-12);
    let total: f64 = r.points.iter().map(|q| q.run_s).sum();
    assert!(total < 2.0, "{total} s simulated");
    let mut wrong_fails = [false; 2];
    for q in &r.points {
        let (tg, tp) = if q.omega <= TIGHT_BAND_RAD_S {
            TIGHT
        } else {
            LOOSE
        };
        eprintln!(
            "{:8.1} rad/s: {:+.4} dB {:+.3} deg",
            q.omega, q.gain_error_db, q.phase_error_deg
        );
        assert!(
            q.gain_error_db.abs() <= tg && q.phase_error_deg.abs() <= tp,
            "{:.1} rad/s: measured {:?} against {:?}",
            q.omega,
            q.measured,
            q.analytic
        );
        // Wrong models: the analysis with the DOB cutoff g or the velocity gain Kd 20 % high.
        if q.omega <= TIGHT_BAND_RAD_S {
            let m = nalgebra::Complex::from_polar(
                10f64.powf(q.measured.gain_db / 20.0),
                q.measured.phase_deg.to_radians(),
            );
            for (k, wrong) in [
                SensitivityParams {
                    g: 1.2 * p.g,
                    ..p.clone()
                },
                SensitivityParams {
                    kd: 1.2 * p.kd,
                    ..p.clone()
                },
            ]
            .iter()
            .enumerate()
            {
                let an = complementary_sensitivity(ControlType::Position, wrong, q.omega);
                let (g, ph) = errors(m, an);
                eprintln!("  wrong model {k}: {g:+.3} dB {ph:+.2} deg");
                wrong_fails[k] |= g.abs() > TIGHT.0 || ph.abs() > TIGHT.1;
            }
        }
    }
    assert_eq!(
        wrong_fails, [true; 2],
        "g or Kd 20 % off must fail the tight tolerance"
    );
    // The curve itself: 0 dB and 180° at low frequency (the DOB rejects d), a peak, -40 dB at
    // 0.3 Nyquist.
    assert!(r.points[0].measured.gain_db.abs() < 0.5);
    assert!(r.points[0].measured.phase_deg.abs() > 175.0);
    assert!(r.points[5].measured.gain_db < -35.0);
}

/// The measurement's own error: half the amplitude and twice the periods give the same T to
/// 0.02 dB and 0.2° (the loop is linear, the transient gone), 10x below the tolerance.
#[test]
fn the_measurement_is_linear_and_settled() {
    let (path, p) = joint_1_loop("own-error");
    for w in [406.5, 1159.2] {
        let (a, _) = measure_point(&path, None, &opts(vec![w]), w).unwrap();
        let o = ResponseOptions {
            amplitude_a: 0.1,
            periods: 8,
            ..opts(vec![w])
        };
        let (b, _) = measure_point(&path, None, &o, w).unwrap();
        let (g, ph) = errors(a, b);
        eprintln!("{w}: {g:+.5} dB {ph:+.4} deg");
        assert!(
            g.abs() < 0.02 && ph.abs() < 0.2,
            "{w} rad/s: {g} dB {ph} deg"
        );
        let an = complementary_sensitivity(ControlType::Position, &p, w);
        assert!(errors(a, an).0.abs() < TIGHT.0);
    }
}
