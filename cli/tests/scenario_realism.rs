//! The scenario's `realism` block: the profiles, the overrides, the `--realism` flag, the
//! model errors reaching the controller's beliefs, and bad values named by field.

mod common;

use std::process::Command;

use common::*;
use patwin::scenario::{Profile, Setup};
use patwin::sim::{self, RunOptions};
use serde_json::json;

fn with_realism(name: &str, realism: serde_json::Value, tag: &str) -> std::path::PathBuf {
    let mut j = common::json(name);
    j["realism"] = realism;
    let dir = temp_dir(&format!("realism-{tag}"));
    write_scenario(&dir, &format!("{name}.json"), j)
}

#[test]
fn the_realistic_profile_sets_every_non_ideality_and_the_model_errors() {
    let setup = Setup::from_file(&scenario_path("pvaf"), Some(0.01)).unwrap();
    let r = &setup.realism();
    assert_eq!(r.profile, Profile::Realistic);
    let p = setup.twin().params();
    assert_eq!(p.actuator.delay_ticks, 1);
    assert_eq!(p.actuator.amplifier_bandwidth_hz, Some(2000.0));
    for (j, d) in p.joints.iter().zip(&setup.description().joints) {
        assert!((j.breakaway_friction - 1.3 * d.coulomb_friction).abs() < 1e-12);
        assert_eq!(j.stribeck_velocity, 0.02);
        assert_eq!(j.quantization, patwin::twin::Quantization::Truncate);
        // Flexible where the robot files give a gear stiffness (joints 1-3).
        assert_eq!(
            j.flex.is_some(),
            d.motor.gear_stiffness.is_some(),
            "{}",
            d.name
        );
    }
    assert!(p.joints[..3].iter().all(|j| j.flex.is_some()));
    // The controller believes 10 % more inertia, 2 % more torque constant, 10 % less friction
    // than the scenario's own nominal values.
    let ideal =
        Setup::from_file_as(&scenario_path("pvaf"), Some(0.01), Some(Profile::Ideal)).unwrap();
    for (real, id) in setup.joint_params().iter().zip(ideal.joint_params()) {
        let (real, id) = (&real.nominal, &id.nominal);
        assert!((real.jn / id.jn - 1.10).abs() < 1e-12);
        assert!((real.ktn / id.ktn - 1.02).abs() < 1e-12);
        assert!((real.coulomb / id.coulomb - 0.90).abs() < 1e-12 || id.coulomb == 0.0);
    }
    // The ideal profile is the old twin.
    let p = ideal.twin().params();
    assert_eq!(p.actuator.delay_ticks, 0);
    assert_eq!(p.actuator.amplifier_bandwidth_hz, None);
    assert!(p.joints.iter().all(|j| j.flex.is_none()
        && j.breakaway_friction == j.coulomb_friction
        && j.quantization == patwin::twin::Quantization::Nearest));
}

#[test]
fn overrides_change_one_value_and_keep_the_profiles_others() {
    let path = with_realism(
        "pvaf",
        json!({"profile": "realistic", "delay_ticks": 3, "model_error": {"inertia": [0.2, 0, 0, 0, 0, 0]}}),
        "override",
    );
    let s = Setup::from_file(&path, Some(0.01)).unwrap();
    assert_eq!(s.twin().params().actuator.delay_ticks, 3);
    assert_eq!(
        s.twin().params().actuator.amplifier_bandwidth_hz,
        Some(2000.0)
    );
    // A model_error field overrides only itself: the inertia errors are the field's (20 % on
    // joint 1, 0 on the others), and the profile's torque-constant, friction and mass errors
    // stay.
    let ideal = Setup::from_file_as(&path, Some(0.01), Some(Profile::Ideal)).unwrap();
    let ratio = |f: fn(&patwin::control::NominalJoint) -> f64, j: usize| {
        f(&s.joint_params()[j].nominal) / f(&ideal.joint_params()[j].nominal)
    };
    assert!((ratio(|n| n.jn, 0) - 1.2).abs() < 1e-12);
    assert!((ratio(|n| n.jn, 1) - 1.0).abs() < 1e-12);
    assert!((ratio(|n| n.ktn, 0) - 1.02).abs() < 1e-12);
    assert!((ratio(|n| n.coulomb, 2) - 0.9).abs() < 1e-12);
    assert_eq!(s.realism().mass_error, vec![0.05; 6]);
}

#[test]
fn realism_ideal_is_bit_identical_to_a_scenario_without_a_realism_block() {
    let mut j = common::json("pvaf");
    j.as_object_mut().unwrap().remove("realism");
    let dir = temp_dir("realism-none");
    let bare = write_scenario(&dir, "pvaf.json", j);
    let run = |setup: Setup| {
        let mut s = sim::run(setup, RunOptions::default());
        s.wall_seconds = 0.0;
        s.realtime_factor = 0.0;
        serde_json::to_string(&s).unwrap()
    };
    let a = run(Setup::from_file(&bare, Some(1.0)).unwrap());
    let b =
        run(Setup::from_file_as(&scenario_path("pvaf"), Some(1.0), Some(Profile::Ideal)).unwrap());
    assert_eq!(a, b);
    let c = run(Setup::from_file(&scenario_path("pvaf"), Some(1.0)).unwrap());
    assert_ne!(a, c, "the realistic twin differs");
}

#[test]
fn the_realism_flag_runs_a_scenario_under_a_profile() {
    let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args([
            "run",
            scenario_path("pvaf").to_str().unwrap(),
            "--duration",
            "0.2",
            "--no-record",
            "--json",
            "--realism",
            "ideal",
        ])
        .output()
        .unwrap();
    // 0.2 s grades nothing: the run worked, and its verdict cannot say yes (exit 2).
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["failures"][0]["kind"], "no_objectives", "{doc:#}");
    let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args([
            "run",
            scenario_path("pvaf").to_str().unwrap(),
            "--realism",
            "perfect",
        ])
        .output()
        .unwrap();
    // A usage error is an error (1), never a verdict (2).
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--realism") && err.contains("ideal, realistic"),
        "{err}"
    );
}

#[test]
fn bad_realism_values_are_named_by_field() {
    for (tag, realism, field) in [
        ("delay", json!({"delay_ticks": 1000}), "realism.delay_ticks"),
        (
            "amp",
            json!({"amplifier_bandwidth_hz": -1}),
            "realism.amplifier_bandwidth_hz",
        ),
        (
            "ratio",
            json!({"breakaway_ratio": 0.5}),
            "realism.breakaway_ratio",
        ),
        (
            "stribeck",
            json!({"breakaway_ratio": 1.3, "stribeck_velocity_rad_per_s": 0}),
            "realism.stribeck_velocity_rad_per_s",
        ),
        (
            "flexlen",
            json!({"flexibility": {"stiffness_n_m_per_rad": [1, 2], "damping_n_m_s_per_rad": [0, 0]}}),
            "realism.flexibility.stiffness_n_m_per_rad",
        ),
        (
            "flexstiff",
            json!({"flexibility": {"stiffness_n_m_per_rad": [0, 0, 0, 0, 0, 1e9], "damping_n_m_s_per_rad": [0, 0, 0, 0, 0, 0]}}),
            "realism.flexibility.stiffness_n_m_per_rad[5]",
        ),
        (
            "inertia",
            json!({"model_error": {"inertia": -2}}),
            "realism.model_error.inertia[0]",
        ),
        (
            "mass",
            json!({"model_error": {"mass": [0, 0]}}),
            "realism.model_error.mass",
        ),
        ("encoder", json!({"encoder": "gray"}), "realism.encoder"),
        ("profile", json!({"profile": "perfect"}), "realism.profile"),
        ("unknown", json!({"latency": 1}), "realism"),
    ] {
        let path = with_realism("pvaf", realism, tag);
        let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
            .args(["check", path.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{tag}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{tag}: not one line: {err}");
        assert!(lines[0].contains(field), "{tag}: no '{field}' in {err}");
        assert!(!err.contains("panicked"), "{tag}: {err}");
    }
}

#[test]
fn encoder_counts_can_be_set_in_the_realism_block() {
    let path = with_realism(
        "pvaf",
        json!({"profile": "realistic", "encoder_counts": 4096}),
        "counts",
    );
    let s = Setup::from_file(&path, Some(0.01)).unwrap();
    for (e, j) in s.twin().encoders().iter().zip(&s.description().joints) {
        let expected = std::f64::consts::TAU / (4096.0 * j.motor.gear_ratio);
        assert!((e.resolution - expected).abs() < 1e-15 * expected.max(1.0));
    }
    let path = with_realism("pvaf", json!({"encoder_counts": 0}), "counts0");
    let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["check", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("realism.encoder_counts"));
}
