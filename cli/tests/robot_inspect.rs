//! `patwin inspect` runs as the built binary and keeps the interfaces.md contract.

use std::process::Command;

fn patwin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_patwin"));
    c.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    c
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = patwin().args(args).output().expect("runs patwin");
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

#[test]
fn inspect_json_has_the_contract_keys() {
    let v = json(&["inspect", "--json"]);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 6);
    for key in [
        "name",
        "lower",
        "upper",
        "velocity_limit",
        "gear_ratio",
        "torque_constant",
        "current_limit",
        "coulomb_friction",
        "viscous_friction",
        "armature",
    ] {
        for j in joints {
            assert!(!j[key].is_null(), "joint key {key}");
        }
    }
    assert_eq!(joints[0]["name"], "joint_1_s");
    assert_eq!(joints[5]["name"], "joint_6_t");
    assert_eq!(joints[0]["gear_ratio"], 192.0);
    assert_eq!(joints[2]["torque_constant"], 0.238);
    let arm = joints[0]["armature"].as_f64().unwrap();
    assert!((arm - 192.0 * 192.0 * 3.5e-5).abs() < 1e-12);
    assert!(v.get("posture").is_none(), "posture only with --posture");
    let links = v["links"].as_array().unwrap();
    assert_eq!(links.len(), 7);
    assert_eq!(links[2]["name"], "link_2_l");
    assert_eq!(links[2]["mass"], 2.12);
}

#[test]
fn inspect_json_at_a_named_posture() {
    let v = json(&["inspect", "--posture", "a", "--json"]);
    let p = &v["posture"];
    let tool: Vec<f64> = serde_json::from_value(p["tool_position"].clone()).unwrap();
    // Posture (a): tool0 at (0.09, 0, 0.475 - 0.063) m.
    assert!(
        (tool[0] - 0.09).abs() < 1e-12 && tool[1].abs() < 1e-12 && (tool[2] - 0.412).abs() < 1e-12
    );
    let q: Vec<f64> = serde_json::from_value(p["q"].clone()).unwrap();
    assert!((q[4] + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let g: Vec<f64> = serde_json::from_value(p["gravity_torque"].clone()).unwrap();
    let m: Vec<f64> = serde_json::from_value(p["mass_matrix_diagonal"].clone()).unwrap();
    assert_eq!((g.len(), m.len()), (6, 6));
    assert!(
        (m[0] - 1.30076).abs() < 1e-5,
        "joint 1 inertia in (a): {}",
        m[0]
    );
    assert!(g[0].abs() < 1e-12, "joint 1 is vertical");
}

#[test]
fn inspect_json_at_radians_matches_the_name() {
    let by_name = json(&["inspect", "--posture", "b", "--json"]);
    let q: Vec<f64> = [0.0f64, 45.0, 20.0, 0.0, -60.0, 0.0]
        .iter()
        .map(|d| d.to_radians())
        .collect();
    let list = q
        .iter()
        .map(|x| format!("{x:.17}"))
        .collect::<Vec<_>>()
        .join(",");
    let by_q = json(&["inspect", "--posture", &list, "--json"]);
    let a: Vec<f64> = serde_json::from_value(by_name["posture"]["gravity_torque"].clone()).unwrap();
    let b: Vec<f64> = serde_json::from_value(by_q["posture"]["gravity_torque"].clone()).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-9);
    }
    // Joint 2 holds the leaning arm: a negative torque of a few N m.
    assert!(a[1] < -3.0 && a[1] > -8.0, "{}", a[1]);
}

#[test]
fn inspect_human_text_goes_to_stdout_when_piped() {
    let out = patwin()
        .args(["inspect", "--posture", "c"])
        .output()
        .unwrap();
    assert!(out.status.success());
    // `patwin inspect > inspect.txt` keeps the table: the result is stdout's.
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("joint_3_u") && text.contains("tool0 at"),
        "{text}"
    );
}

#[test]
fn inspect_errors_are_one_line() {
    for args in [
        vec!["inspect", "--posture", "nope"],
        vec!["inspect", "--posture", "0,0,0"],
        vec!["inspect", "--urdf", "robot/does_not_exist.urdf"],
    ] {
        let out = patwin().args(&args).output().unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}
