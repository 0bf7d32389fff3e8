//! `patwin analyze response`: the real binary measures T(jω) on the twin, writes the PNG and
//! its JSON matches the analysis (the loop of tests/twin_response.rs, joint 1 on the ideal twin).

mod common;

#[test]
fn analyze_response_measures_t_on_the_twin_and_plots_it() {
    let (json, _) = common::slow_joint_1_position_loop();
    let desc = patwin::robot::RobotDescription::load(
        common::repo_root().join("robot/motoman_yr_upj3.urdf"),
    )
    .unwrap();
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
