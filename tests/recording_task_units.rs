//! The recording's `task_*` fields speak the scenario's units: the commands are the scenario's
//! own waves in mm, and the responses are the joint signals seen along the arc (exactly) or
//! along world x, y, z (through the nominal kinematics, matching the twin's true tool path).

mod common;

use std::f64::consts::PI;

use common::*;
use patwin::record::{read_recording, topics};

/// Records `name` for `seconds` and reads it back; also returns the initial posture.
fn record(name: &str, seconds: f64) -> (patwin::record::Recording, Vec<f64>) {
    let dir = temp_dir(&format!("task-{name}"));
    let out = dir.join(format!("{name}.mcap"));
    let setup =
        patwin::scenario::Setup::build(load(name), &scenario_path(name), Some(seconds)).unwrap();
    let q0 = setup.q0().to_vec();
    patwin::sim::run(setup, patwin::sim::RunOptions::recording(&out));
    let rec = read_recording(&out, &[]).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (rec, q0)
}

#[test]
fn along_the_arc_the_view_is_the_inverse_of_the_command_mapping() {
    let (rec, q0) = record("pvaf", 1.5);
    let radius: f64 = rec.metadata["task_space"]["arc_radius_m"].parse().unwrap();
    assert_eq!(rec.metadata["task_space"]["axes"], "arc");
    // The tool0 origin of the YR-UPJ3 in posture "b" is about 0.37 m from joint 1's axis.
    assert!((0.30..0.45).contains(&radius), "r = {radius}");
    let pa = rec.table(topics::PA).unwrap();
    let cmd = rec.table(topics::COMMAND).unwrap();
    assert_eq!(pa.labels["task_axis"], ["arc"]);
    assert_eq!(cmd.labels["task_axis"], ["arc"]);
    assert_eq!(cmd.labels["joint"], ["joint_1_s"]);
    let time = pa.times_s();
    let col = |t: &patwin::record::Table, f: &str| t.column(f).unwrap().values.clone();
    let (theta, s) = (col(pa, "position"), col(pa, "task_position"));
    let (tau, f) = (col(pa, "force"), col(pa, "task_force"));
    let (v, vs) = (
        col(pa, "velocity_periodic"),
        col(pa, "task_velocity_periodic"),
    );
    let (cp, fp) = (
        col(cmd, "task_position_periodic"),
        col(cmd, "task_force_periodic"),
    );
    let preload = col(cmd, "force_periodic");
    let mut worst_cmd: f64 = 0.0;
    for k in 0..pa.len() {
        // s = 1000 r (θ − θ0) mm, v = 1000 r θ̇ mm/s, f = τ / r N.
        assert!(
            (s[k] - 1e3 * radius * (theta[k] - q0[0])).abs() < 1e-9,
            "s at {k}"
        );
        assert!((vs[k] - 1e3 * radius * v[k]).abs() < 1e-9, "v at {k}");
        assert!((f[k] - tau[k] / radius).abs() < 1e-9, "f at {k}");
        // The periodic position command is the scenario's 50 [1 - cos(πt)] mm; its force the
        // wall's preload in N (the joint command's N m over r).
        let t = time[k];
        worst_cmd = worst_cmd.max((cp[k] - 50.0 * (1.0 - (PI * t).cos())).abs());
        assert!((fp[k] - preload[k] / radius).abs() < 1e-9, "preload at {k}");
    }
    // Within one tick's motion of the wave (50 π 1e-4 mm), whichever tick's time it is.
    assert!(
        worst_cmd < 0.016,
        "command vs the scenario's wave: {worst_cmd} mm"
    );
}

#[test]
// Every row of several tables at once, by index: clearer than zipped iterators.
#[allow(clippy::needless_range_loop)]
fn along_x_y_z_the_view_follows_the_true_tool() {
    let (rec, _) = record("position", 3.0);
    assert_eq!(rec.metadata["task_space"]["axes"], "x,y,z");
    let pa = rec.table(topics::PA).unwrap();
    let cmd = rec.table(topics::COMMAND).unwrap();
    let task = rec.table(topics::TASK).unwrap();
    assert_eq!(pa.labels["task_axis"], ["x", "y", "z"]);
    assert_eq!(task.text["frame_id"].get(0), "world");
    let time = pa.times_s();
    let (p, pp, pa_) = (
        pa.column("task_position").unwrap(),
        pa.column("task_position_periodic").unwrap(),
        pa.column("task_position_aperiodic").unwrap(),
    );
    let truth = task.column("tool_displacement").unwrap();
    let true_view = rec
        .table(topics::TRUTH)
        .unwrap()
        .column("task_position")
        .unwrap();
    let command = cmd.column("task_position_periodic").unwrap();
    let commanded_path = task.column("tool_displacement_command").unwrap();
    let (mut worst_truth, mut worst_cmd, mut worst_path): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut worst_true_view: f64 = 0.0;
    let mut reach: f64 = 0.0;
    for k in 0..pa.len() {
        let t = time[k];
        // The scenario: x = -50 + 50 cos(πt), y = 50 sin(πt) mm.
        let wave = [-50.0 + 50.0 * (PI * t).cos(), 50.0 * (PI * t).sin(), 0.0];
        for a in 0..3 {
            // Periodic + aperiodic is the whole (their difference by construction).
            assert!((pp.row(k)[a] + pa_.row(k)[a] - p.row(k)[a]).abs() < 1e-9);
            worst_truth = worst_truth.max((p.row(k)[a] - truth.row(k)[a]).abs());
            worst_true_view = worst_true_view.max((true_view.row(k)[a] - truth.row(k)[a]).abs());
            worst_cmd = worst_cmd.max((command.row(k)[a] - wave[a]).abs());
            worst_path = worst_path.max((command.row(k)[a] - commanded_path.row(k)[a]).abs());
        }
        reach = reach.max(p.row(k)[0].abs().max(p.row(k)[1].abs()));
    }
    // The arm really travels the circle (up to 100 mm in x), and the view (nominal kinematics
    // of the encoder angles) stays within half a millimetre of the twin's true tool.
    assert!(reach > 90.0, "reach {reach} mm");
    assert!(worst_truth < 0.5, "view vs true tool: {worst_truth} mm");
    // /truth's view (the true angles) is the true tool to the one tick between the instant the
    // controller sensed and the end of the step (157 mm/s × 0.1 ms = 0.016 mm).
    assert!(
        worst_true_view < 0.02,
        "/truth view vs true tool: {worst_true_view} mm"
    );
    // The commanded displacement is the scenario's wave to one tick of motion (50 π 1e-4 mm),
    // and the IK of the command puts the tool there to the IK tolerance.
    assert!(worst_cmd < 0.016, "command vs wave: {worst_cmd} mm");
    assert!(
        worst_path < 1e-5,
        "command vs commanded tool path: {worst_path} mm"
    );
}

#[test]
fn joint_units_record_no_task_view() {
    let (rec, _) = record("piav", 0.2);
    let pa = rec.table(topics::PA).unwrap();
    assert!(pa.labels.get("task_axis").is_none_or(|a| a.is_empty()));
    assert_eq!(rec.metadata["task_space"]["axes"], "");
    assert!(!rec.metadata["task_space"].contains_key("arc_radius_m"));
    let cmd = rec.table(topics::COMMAND).unwrap();
    assert_eq!(cmd.labels["joint"], ["joint_2_l", "joint_3_u"]);
}
