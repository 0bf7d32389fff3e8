//! A URDF with more joints than the nominal model supports (13 > `MAX_DOF` = 12) is a user's
//! error, not a panic: the library returns a typed error naming the file, `Setup` maps it to the
//! scenario's `robot` field, and `patwin inspect` / `patwin check` print one line and exit 1.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use patwin::robot::model::MAX_DOF;
use patwin::robot::{ModelError, NominalModel, RobotDescription};
use patwin::scenario::Setup;

const JOINTS: usize = 13;

/// A valid serial chain of `n` revolute joints (small boxes, alternating z / y axes) ending in a
/// tool0 frame, with its motors.json and postures.json, in `dir`. Returns the URDF path.
fn write_chain(dir: &Path, n: usize) -> PathBuf {
    let mut urdf = String::from("<?xml version=\"1.0\"?>\n<robot name=\"long_chain\">\n");
    for i in 0..=n {
        urdf += &format!(
            "  <link name=\"l{i}\"><inertial><origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/><mass value=\"0.5\"/>\
             <inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.0005\"/></inertial></link>\n"
        );
    }
    urdf += "  <link name=\"tool0\"/>\n";
    let mut motors = Vec::new();
    for i in 0..n {
        let axis = if i % 2 == 0 { "0 0 1" } else { "0 1 0" };
        let z = if i == 0 { 0.0 } else { 0.1 };
        urdf += &format!(
            "  <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{i}\"/><child link=\"l{}\"/>\
             <origin xyz=\"0 0 {z}\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"3\"/>\
             <dynamics damping=\"0.1\" friction=\"0.1\"/></joint>\n",
            i + 1
        );
        urdf += &format!(
            "  <transmission name=\"j{i}_trans\"><type>transmission_interface/SimpleTransmission</type>\
             <joint name=\"j{i}\"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>\
             <actuator name=\"j{i}_motor\"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>\
             <mechanicalReduction>100</mechanicalReduction></actuator></transmission>\n"
        );
        motors.push(format!(
            "\"j{i}\": {{\"torque_constant\": 0.1, \"rotor_inertia\": 1e-6, \"current_limit\": 1.0, \"encoder_counts\": 131072}}"
        ));
    }
    urdf += &format!(
        "  <joint name=\"l{n}-tool0\" type=\"fixed\"><parent link=\"l{n}\"/><child link=\"tool0\"/>\
         <origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/></joint>\n</robot>\n"
    );
    let path = dir.join("long_chain.urdf");
    std::fs::write(&path, urdf).unwrap();
    std::fs::write(
        dir.join("motors.json"),
        format!("{{\"motors\": {{{}}}}}", motors.join(", ")),
    )
    .unwrap();
    std::fs::write(
        dir.join("postures.json"),
        format!(
            "{{\"unit\": \"rad\", \"postures\": {{\"zero\": [{}]}}}}",
            vec!["0"; n].join(", ")
        ),
    )
    .unwrap();
    path
}

fn assert_one_line_naming(err: &str, file: &Path) {
    assert!(!err.contains("panicked"), "panicked: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "not one line: {err}");
    assert!(
        lines[0].contains(file.to_str().unwrap()),
        "does not name {}: {err}",
        file.display()
    );
    assert!(
        lines[0].contains(&format!("{JOINTS}")),
        "no joint count: {err}"
    );
}

#[test]
fn thirteen_joints_are_a_typed_error_naming_the_file() {
    assert_eq!(MAX_DOF + 1, JOINTS);
    let dir = common::temp_dir("too-many-joints-lib");
    let urdf = write_chain(&dir, JOINTS);
    let desc = RobotDescription::load(&urdf).expect("a valid 13-joint URDF loads");
    assert_eq!(desc.dof(), JOINTS);
    let err = NominalModel::new(&desc).expect_err("13 joints are more than MAX_DOF");
    assert_eq!(
        err,
        ModelError::TooManyJoints {
            file: urdf.clone(),
            dof: JOINTS,
            max: MAX_DOF,
        }
    );
    assert_one_line_naming(&err.to_string(), &urdf);

    // The largest supported chain still builds.
    let dir12 = common::temp_dir("too-many-joints-12");
    let desc12 = RobotDescription::load(write_chain(&dir12, MAX_DOF)).unwrap();
    assert_eq!(NominalModel::new(&desc12).unwrap().dof(), MAX_DOF);

    // A scenario on that robot: the `robot` field.
    let mut json = common::json("position");
    json["robot"] = serde_json::Value::String(urdf.display().to_string());
    json["posture"] = serde_json::Value::String("zero".into());
    json["control"]["joints"] = serde_json::json!(["j0"]);
    let scenario = dir.join("long_chain.json");
    std::fs::write(&scenario, serde_json::to_string_pretty(&json).unwrap()).unwrap();
    let err = Setup::from_file(&scenario, None)
        .err()
        .expect("the scenario's robot has too many joints");
    assert_eq!(err.field, "robot");
    assert_one_line_naming(&err.to_string(), &urdf);
    assert!(
        err.to_string().contains(scenario.to_str().unwrap()),
        "{err}"
    );

    for args in [
        vec!["inspect", "--urdf", urdf.to_str().unwrap()],
        vec!["check", scenario.to_str().unwrap()],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
            .args(&args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert_one_line_naming(&stderr, &urdf);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir12);
}
