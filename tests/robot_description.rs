//! The shipped robot files load, carry the numbers robot/README.md documents, and bad URDFs
//! give one-line errors that name the file and the element.

use std::path::{Path, PathBuf};

use patwin::robot::RobotDescription;

fn urdf_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf")
}

fn robot_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("robot")
}

fn load() -> RobotDescription {
    RobotDescription::load(urdf_path()).expect("the shipped URDF loads")
}

const JOINTS: [&str; 6] = [
    "joint_1_s",
    "joint_2_l",
    "joint_3_u",
    "joint_4_r",
    "joint_5_b",
    "joint_6_t",
];
const LINKS: [&str; 7] = [
    "base_link",
    "link_1_s",
    "link_2_l",
    "link_3_u",
    "link_4_r",
    "link_5_b",
    "link_6_t",
];

#[test]
fn names_and_chain() {
    let d = load();
    assert_eq!(d.name, "motoman_yr_upj3");
    assert_eq!(d.dof(), 6);
    let links: Vec<_> = d.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, LINKS);
    let joints: Vec<_> = d.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, JOINTS);
    let tool = d.tool();
    assert_eq!(tool.link, 6);
    assert!(d.frames.iter().any(|f| f.name == "flange"));
    for l in &d.links[1..] {
        assert!(l.mass > 0.0, "{} has a mass", l.name);
        assert!(
            !l.collisions.is_empty() && !l.visuals.is_empty(),
            "{} has shapes",
            l.name
        );
    }
}

#[test]
fn yaskawa_axes_and_lengths() {
    let d = load();
    // S +z, L +y, U -y, R -x, B -y, T -x.
    let axes = [
        [0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [-1.0, 0.0, 0.0],
    ];
    for (j, a) in d.joints.iter().zip(axes) {
        assert_eq!(j.axis.as_slice(), &a, "{}", j.name);
        assert_eq!(
            j.origin.rotation.angle(),
            0.0,
            "{}: link frames stay parallel",
            j.name
        );
    }
    let t = |i: usize| d.joints[i].origin.translation.vector;
    assert_eq!(t(1).z, 0.205); // L axis above the S origin (paper)
    assert_eq!(t(2).z, 0.27); // upper arm (paper)
    assert_eq!(t(3).x, 0.09); // forearm to the wrist centre (paper)
    assert_eq!(t(4).norm() + t(5).norm(), 0.0); // R, B, T meet
    assert!((d.tool().origin.translation.x - 0.063).abs() < 1e-15); // flange (MHJ)
}

#[test]
fn limits_from_the_mhj_table() {
    let d = load();
    let deg = std::f64::consts::PI / 180.0;
    let table = [
        (-160.0, 160.0, 160.0),
        (-90.0, 110.0, 130.0),
        (-45.0, 210.0, 200.0),
        (-180.0, 180.0, 300.0),
        (-130.0, 130.0, 400.0),
        (-360.0, 360.0, 500.0),
    ];
    for (j, (lo, hi, v)) in d.joints.iter().zip(table) {
        assert!((j.lower - lo * deg).abs() < 1e-9, "{}", j.name);
        assert!((j.upper - hi * deg).abs() < 1e-9, "{}", j.name);
        assert!((j.velocity_limit - v * deg).abs() < 1e-9, "{}", j.name);
    }
}

#[test]
fn motors_gears_and_encoders() {
    let d = load();
    let gr: Vec<_> = d.joints.iter().map(|j| j.motor.gear_ratio).collect();
    assert_eq!(gr, [192.0, 120.0, 80.0, 80.0, 80.0, 50.0]);
    let kt: Vec<_> = d.joints.iter().map(|j| j.motor.torque_constant).collect();
    assert_eq!(&kt[..3], &[0.59, 0.59, 0.238]);
    // Peak link torques Gr·Kt·Imax of robot/README.md.
    let peak: Vec<_> = d.joints.iter().map(|j| j.motor.peak_torque()).collect();
    for (p, want) in peak.iter().zip([135.936, 84.96, 15.232, 4.8, 4.8, 3.0]) {
        assert!((p - want).abs() < 1e-9, "peak {p} want {want}");
    }
    // Joint 1 carries the wall experiments at a 0.37 m lever (posture w): up to about 110 N m.
    assert!(peak[0] >= 110.0 && peak[0] <= 150.0 && peak[1] >= 60.0 && peak[1] <= 100.0);
    // Armature Gr²·J_rotor.
    let arm: Vec<_> = d.joints.iter().map(|j| j.motor.armature()).collect();
    for (a, want) in arm
        .iter()
        .zip([1.29024, 0.504, 0.00384, 0.00256, 0.00256, 0.001])
    {
        assert!((a - want).abs() < 1e-12, "armature {a} want {want}");
    }
    // Encoder: 2^17 counts per motor turn, 2π/(counts·Gr) at the link.
    for j in &d.joints {
        assert_eq!(j.motor.encoder_counts, 131072);
        let want = 2.0 * std::f64::consts::PI / (131072.0 * j.motor.gear_ratio);
        assert!((j.motor.encoder_resolution() - want).abs() < 1e-20);
    }
    assert!((d.joints[0].motor.encoder_resolution() - 2.4967e-7).abs() < 1e-10);
}

#[test]
fn named_postures() {
    let d = load();
    let deg = std::f64::consts::PI / 180.0;
    let want = [
        ("zero", [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        ("a", [0.0, 0.0, 0.0, 0.0, -90.0, 0.0]),
        ("b", [0.0, 45.0, 20.0, 0.0, -60.0, 0.0]),
        ("c", [0.0, 20.0, 0.0, 0.0, -70.0, 0.0]),
        ("w", [0.0, 60.0, 30.0, 0.0, 0.0, 0.0]),
    ];
    for (name, q) in want {
        let got = d.posture(name).unwrap();
        for (g, w) in got.iter().zip(q) {
            assert!((g - w * deg).abs() < 1e-15, "{name}");
        }
    }
    let err = d.posture("nope").unwrap_err();
    assert_eq!(err.known, ["a", "b", "c", "w", "zero"]);
    assert_eq!(
        err.to_string(),
        "unknown posture 'nope' (known: a, b, c, w, zero)"
    );
}

#[test]
fn urdf_uses_standard_tags_only() {
    let text = std::fs::read_to_string(urdf_path()).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let allowed = [
        "robot",
        "link",
        "joint",
        "inertial",
        "origin",
        "mass",
        "inertia",
        "visual",
        "collision",
        "geometry",
        "box",
        "cylinder",
        "sphere",
        "material",
        "color",
        "parent",
        "child",
        "axis",
        "limit",
        "dynamics",
        "transmission",
        "type",
        "hardwareInterface",
        "actuator",
        "mechanicalReduction",
    ];
    for n in doc.descendants().filter(|n| n.is_element()) {
        let tag = n.tag_name().name();
        assert!(allowed.contains(&tag), "non-standard tag <{tag}>");
    }
    assert!(!text.contains("world"), "no world link");
    assert!(!text.contains("<mesh"), "primitives only");
}

// ------------------------------------------------------------------------------------------
// Bad URDFs: each in its own temp dir beside copies of motors.json and postures.json.

/// Writes `urdf` (and the real motors.json / postures.json, or `motors` instead) into a fresh
/// temp dir and returns the URDF path.
fn bad_dir(tag: &str, urdf: Option<&str>, motors: Option<&str>) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("patwin_robot_bad_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let real_motors = std::fs::read_to_string(robot_dir().join("motors.json")).unwrap();
    std::fs::write(dir.join("motors.json"), motors.unwrap_or(&real_motors)).unwrap();
    std::fs::copy(robot_dir().join("postures.json"), dir.join("postures.json")).unwrap();
    let path = dir.join("motoman_yr_upj3.urdf");
    if let Some(text) = urdf {
        std::fs::write(&path, text).unwrap();
    }
    path
}

fn real_urdf() -> String {
    std::fs::read_to_string(urdf_path()).unwrap()
}

fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "'{from}' occurs once in the URDF"
    );
    text.replacen(from, to, 1)
}

/// Loads, expects an error whose Display is one line naming `file` and containing `element`.
fn expect_error(path: &Path, file: &str, element: &str) -> String {
    let err = match RobotDescription::load(path) {
        Ok(_) => panic!("{} should not load", path.display()),
        Err(e) => e.to_string(),
    };
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
    assert!(!err.contains('\n'), "one line: {err}");
    assert!(err.contains(file), "names the file {file}: {err}");
    assert!(err.contains(element), "names the element {element}: {err}");
    err
}

#[test]
fn bad_missing_file() {
    let path = bad_dir("missing", None, None);
    let err = expect_error(&path, "motoman_yr_upj3.urdf", "cannot read");
    assert!(err.contains(&path.display().to_string()), "{err}");
}

#[test]
fn bad_malformed_xml() {
    let text = replace_once(&real_urdf(), "</robot>", "</robt>");
    let path = bad_dir("malformed", Some(&text), None);
    expect_error(&path, "motoman_yr_upj3.urdf", "malformed");
}

#[test]
fn bad_unknown_parent_link() {
    let text = replace_once(
        &real_urdf(),
        r#"<parent link="link_2_l"/>"#,
        r#"<parent link="link_2_x"/>"#,
    );
    let path = bad_dir("parent", Some(&text), None);
    let err = expect_error(&path, "motoman_yr_upj3.urdf", "joint 'joint_3_u'");
    assert!(err.contains("link_2_x"), "{err}");
}

#[test]
fn bad_prismatic_joint() {
    let text = replace_once(
        &real_urdf(),
        r#"<joint name="joint_2_l" type="revolute">"#,
        r#"<joint name="joint_2_l" type="prismatic">"#,
    );
    let path = bad_dir("prismatic", Some(&text), None);
    let err = expect_error(&path, "motoman_yr_upj3.urdf", "joint 'joint_2_l'");
    assert!(err.contains("prismatic"), "{err}");
}

#[test]
fn bad_floating_joint() {
    let text = replace_once(
        &real_urdf(),
        r#"<joint name="joint_4_r" type="revolute">"#,
        r#"<joint name="joint_4_r" type="floating">"#,
    );
    let path = bad_dir("floating", Some(&text), None);
    let err = expect_error(&path, "motoman_yr_upj3.urdf", "joint 'joint_4_r'");
    assert!(err.contains("floating"), "{err}");
}

#[test]
fn bad_zero_mass() {
    let text = replace_once(
        &real_urdf(),
        r#"<mass value="0.82"/>"#,
        r#"<mass value="0"/>"#,
    );
    let path = bad_dir("zeromass", Some(&text), None);
    let err = expect_error(&path, "motoman_yr_upj3.urdf", "link 'link_3_u'");
    assert!(err.contains("mass"), "{err}");
}

#[test]
fn bad_mass_on_a_fixed_link() {
    let text = replace_once(
        &real_urdf(),
        r#"<link name="tool0"/>"#,
        r#"<link name="tool0"><inertial><mass value="0.5"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>"#,
    );
    let path = bad_dir("fixedmass", Some(&text), None);
    expect_error(&path, "motoman_yr_upj3.urdf", "joint 'flange-tool0'");
}

#[test]
fn bad_missing_motor_entry() {
    let motors = std::fs::read_to_string(robot_dir().join("motors.json")).unwrap();
    let start = motors.find(r#""joint_5_b""#).unwrap();
    let end = start + motors[start..].find('\n').unwrap();
    let motors = format!("{}{}", &motors[..start], &motors[end + 1..]);
    let path = bad_dir("motor", Some(&real_urdf()), Some(&motors));
    expect_error(&path, "motors.json", "motors.joint_5_b");
}

#[test]
fn bad_missing_transmission() {
    let text = real_urdf();
    let start = text
        .find(r#"<transmission name="joint_6_t_trans">"#)
        .unwrap();
    let end = start + text[start..].find("</transmission>").unwrap() + "</transmission>".len();
    let text = format!("{}{}", &text[..start], &text[end..]);
    let path = bad_dir("transmission", Some(&text), None);
    expect_error(&path, "motoman_yr_upj3.urdf", "joint 'joint_6_t'");
}
