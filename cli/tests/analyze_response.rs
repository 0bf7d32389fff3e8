//! `patwin analyze response`: the real binary measures T(jω) on the twin, writes the PNG and
//! its JSON matches the analysis (the loop of tests/twin_response.rs, joint 1 on the ideal twin).

mod common;

use patwin::robot::{NominalModel, RobotDescription};

#[test]
fn analyze_response_measures_t_on_the_twin_and_plots_it() {
    let desc =
        RobotDescription::load(common::repo_root().join("robot/motoman_yr_upj3.urdf")).unwrap();
    let q0 = desc.posture("b").unwrap().to_vec();
    let jn = NominalModel::new(&desc).unwrap().mass_matrix_diagonal(&q0)[0];
    let mut json = common::json("position");
    let obj = json.as_object_mut().unwrap();
    obj.remove("operator");
    obj.insert(
        "commands".into(),
        serde_json::json!({"position_periodic": {"joint_1_s": [
            {"amplitude": 5.0, "omega_rad_per_s": 0.1}]}}),
    );
    obj.insert("events_s".into(), serde_json::json!([]));
    obj.insert(
        "control".into(),
        serde_json::json!({
            "type": "position", "joints": ["joint_1_s"],
            "gains": {"jn": [jn], "g": [500], "ki": [6400], "kd": [160]},
            "pasf": {"period": 2.0, "rho_startup": 1.0, "rho": 0.01, "t_switch": 10.0}}),
    );
    let dir = common::temp_dir("analyze-response");
    let path = common::write_scenario(&dir, "response.json", json);
    let png = dir.join("t.png");
    let (code, stdout, stderr) = common::patwin_out(&[
        "analyze",
        "response",
        "--scenario",
        path.to_str().unwrap(),
        "--realism",
        "ideal",
        "--omega-min",
        "100",
        "--omega-max",
        "400",
        "--points",
        "2",
        "--png",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // Free space: the environment is the joint's viscous friction.
    assert_eq!(
        doc["params"]["d"].as_f64(),
        Some(desc.joints[0].viscous_friction)
    );
    assert_eq!(doc["params"]["k"].as_f64(), Some(0.0));
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    for p in points {
        let (g, ph) = (
            p["gain_error_db"].as_f64().unwrap(),
            p["phase_error_deg"].as_f64().unwrap(),
        );
        assert!(g.abs() < 0.2 && ph.abs() < 6.0, "{p}");
    }
    let bytes = std::fs::read(&png).unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000,
        "{}",
        bytes.len()
    );
    // Without a scenario: a one-line error naming the flag.
    let (code, _, stderr) = common::patwin_out(&["analyze", "response", "--control", "position"]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("--scenario"), "{stderr}");
}
