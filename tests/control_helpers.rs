//! The control tests' own helpers (`tests/control_common`), tested once: the LTI simulator
//! against a closed-form step response, the sinusoidal measurement against a known gain.

#[path = "control_common/mod.rs"]
mod common;

use common::*;

#[test]
fn lti_simulator_matches_first_order_step() {
    // 5/(s+5) step: 1 - exp(-5 t).
    let y = Tf::new(&[5.0], &[5.0, 1.0]).simulate(|_| 1.0, 0.0, 1e-3, 1000);
    for (k, v) in y.iter().enumerate().step_by(100) {
        let t = k as f64 * 1e-3;
        assert!((v - (1.0 - (-5.0 * t).exp())).abs() < 1e-9);
    }
}

#[test]
fn measure_recovers_known_gain() {
    // y[n] = 0.5 x[n-1]: gain 0.5 e^{-jω ts}.
    let mut prev = 0.0;
    let g = measure(
        |x| {
            let y = 0.5 * prev;
            prev = x;
            y
        },
        100.0,
        1e-4,
        0.01,
    );
    let want = C64::from_polar(0.5, -100.0 * 1e-4);
    assert!((g - want).norm() < 1e-9);
}
