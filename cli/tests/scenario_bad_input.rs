//! Bad input gives a one-line error naming the file and the field, for `check` and `run`,
//! never a panic; gains that make the loop diverge stop the run with a reason and a finalized
//! recording.

mod common;

use common::*;
use serde_json::json;

/// Runs `check` and `run` on a scenario file and asserts a one-line error naming `file` and
/// `field`.
fn assert_rejected(path: &std::path::Path, field: &str) {
    let p = path.to_str().unwrap();
    let out = path.with_extension("mcap");
    for args in [
        vec!["check", p],
        vec!["run", p, "--out", out.to_str().unwrap(), "--quiet"],
    ] {
        let (code, err) = patwin(&args);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: not one line: {err}");
        assert!(lines[0].contains(p), "{args:?}: no file name: {err}");
        assert!(
            lines[0].contains(field),
            "{args:?}: no field '{field}': {err}"
        );
    }
}

#[test]
fn malformed_json() {
    let d = temp_dir("bad-json");
    let p = d.join("malformed.json");
    std::fs::write(&p, "{ \"name\": \"x\", ").unwrap();
    assert_rejected(&p, "json");
}

#[test]
fn missing_field() {
    let d = temp_dir("bad-missing");
    let mut j = json("pvaf");
    j.as_object_mut().unwrap().remove("duration_s");
    assert_rejected(&write_scenario(&d, "missing.json", j), "duration_s");
}

#[test]
fn wrong_type() {
    let d = temp_dir("bad-type");
    let mut j = json("pvaf");
    j["control"]["gains"]["kf"] = json!("five");
    assert_rejected(
        &write_scenario(&d, "wrong_type.json", j),
        "control.gains.kf",
    );
}

#[test]
fn unknown_key() {
    let d = temp_dir("bad-key");
    let mut j = json("pvaf");
    j["wall"]["stifness_n_per_m"] = json!(1000);
    assert_rejected(&write_scenario(&d, "unknown_key.json", j), "wall");
}

#[test]
fn unknown_operator_link() {
    let d = temp_dir("bad-link");
    let mut j = json("pvai");
    j["operator"]["link"] = json!("forearm");
    let p = write_scenario(&d, "unknown_link.json", j);
    assert_rejected(&p, "operator.link");
    // The line lists the links that would do.
    let (_, err) = patwin(&["check", p.to_str().unwrap()]);
    assert!(
        err.contains("'forearm'") && err.contains("link_3_u") && err.contains("tool0"),
        "{err}"
    );
}

#[test]
fn unknown_control_type() {
    let d = temp_dir("bad-type-name");
    let mut j = json("pvaf");
    j["control"]["type"] = json!("pvax");
    assert_rejected(
        &write_scenario(&d, "unknown_control.json", j),
        "control.type",
    );
}

#[test]
fn missing_urdf() {
    let d = temp_dir("bad-urdf");
    let mut j = json("pvaf");
    j["robot"] = json!("no_such_robot.urdf");
    let p = d.join("missing_urdf.json");
    std::fs::write(&p, serde_json::to_string(&j).unwrap()).unwrap();
    assert_rejected(&p, "robot");
}

#[test]
fn negative_duration() {
    let d = temp_dir("bad-duration");
    let mut j = json("pvaf");
    j["duration_s"] = json!(-1.0);
    assert_rejected(
        &write_scenario(&d, "negative_duration.json", j),
        "duration_s",
    );
}

#[test]
fn period_not_a_whole_number_of_samples() {
    let d = temp_dir("bad-period");
    let mut j = json("pvaf");
    j["control"]["pasf"]["period"] = json!(0.62831853);
    assert_rejected(&write_scenario(&d, "period.json", j), "control.pasf.period");
}

#[test]
fn diverging_gains_stop_the_run_with_a_reason_and_a_finalized_recording() {
    let d = temp_dir("diverge");
    let mut j = json("pvaf");
    // A DOB that believes joint 1 is 1450 times lighter than it is (Jn = 0.001 kg m² for
    // 1.45 kg m²) at g = 3000 rad/s: the loop is unstable and runs away past 1.5 x the
    // velocity limit.
    j["control"]["gains"]["jn"] = json!([0.001]);
    j["control"]["gains"]["g"] = json!([3000.0]);
    j["duration_s"] = json!(3.0);
    let p = write_scenario(&d, "diverge.json", j);
    let out = d.join("diverge.mcap");
    let (code, err) = patwin(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    // The physics' verdict on the gains (exit 2), not an error of the input (1).
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("diverged"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let rec = patwin::record::read::summarize(&out).unwrap();
    assert!(rec.finalized);
    assert!(rec.count("/pa") > 0);
}
