//! The start-up law of a P/A control: the family's conventional control by default, or
//! impedance control in impedance form (`pasf.startup = impedance_form`), whose acceleration
//! reference is `(Dv (v^cmd - v) + Kv (θ^cmd - θ) - f̂)/Mv` on the whole signals.

#[path = "control_common/mod.rs"]
mod control_common;

use control_common::joint_params;
use patwin::control::{Commands, ControlType, JointControl, JointInput, Startup};

/// Ticks of a joint at rest with a constant command `theta_cmd` and a constant current; the
/// last tick's record.
fn ticks(startup: Startup, control: ControlType, n: usize) -> Vec<patwin::control::JointTick> {
    let mut p = joint_params(control);
    p.pasf.startup = startup;
    let mut c = JointControl::new(&p).unwrap();
    (0..n)
        .map(|k| {
            c.step(&JointInput {
                t: k as f64 * p.ts,
                theta: 0.3,
                i_ref_prev: 0.2,
                tau_gravity: 1.0,
                cmd: Commands {
                    theta_p: 0.31,
                    f_p: 4.0,
                    ..Commands::default()
                },
            })
        })
        .collect()
}

#[test]
fn impedance_form_start_up_follows_its_formula() {
    let g = joint_params(ControlType::Piaf).gains;
    let run = ticks(Startup::ImpedanceForm, ControlType::Piaf, 200);
    for x in &run {
        assert_eq!(x.mode, ControlType::Impedance);
        assert!(x.startup);
        // At rest the pseudo-derivative is 0 and the angle error 0.01 rad.
        let want = (g.dv * (0.0 - x.v) + g.kv * (0.31 - 0.3) - x.f) / g.mv;
        assert!(
            (x.a_ref - want).abs() < 1e-9 * want.abs().max(1.0),
            "{} vs {want}",
            x.a_ref
        );
    }
    // The reaction estimate is not zero (the current and gravity give it something), so the
    // force term is exercised.
    assert!(run.last().unwrap().f.abs() > 1.0);
}

#[test]
fn the_default_start_up_is_the_family_s_conventional_control() {
    let g = joint_params(ControlType::Piaf).gains;
    for x in ticks(Startup::Family, ControlType::Piaf, 50) {
        assert_eq!(x.mode, ControlType::Force);
        // Force control on the whole force command: Kf (f^cmd - f̂).
        let want = g.kf * (4.0 - x.f);
        assert!((x.a_ref - want).abs() < 1e-9 * want.abs().max(1.0));
    }
    // A conventional control ignores the option: it is its own law.
    for x in ticks(Startup::ImpedanceForm, ControlType::Force, 10) {
        assert_eq!(x.mode, ControlType::Force);
        assert!(!x.startup);
    }
}
