//! The examples of `examples/` run as a user runs them (`cargo test` builds them): a user's
//! controller on the twin, graded by the same verdict as a built-in one.

use std::path::PathBuf;
use std::process::Command;

mod common;

/// The built example `name` (beside this test's binary: target/<profile>/examples/).
fn example(name: &str) -> Command {
    let exe = std::env::current_exe().expect("the test binary's path");
    let dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps");
    let path: PathBuf = dir.join("examples").join(name);
    assert!(
        path.exists(),
        "{} is missing: `cargo test` builds the examples (`cargo test --test examples` alone \
         does not: `cargo build --examples` first)",
        path.display()
    );
    let mut c = Command::new(path);
    c.current_dir(common::repo_root());
    c
}

/// Runs example `name` with `args`; its stdout (it must exit 0).
fn run(name: &str, args: &[&str]) -> String {
    let out = example(name).args(args).output().expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{name}: exit {:?}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The number after `key` on its line of `text`.
fn number(text: &str, key: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.starts_with(key))
        .unwrap_or_else(|| panic!("no `{key}` in\n{text}"));
    line[key.len()..]
        .split_whitespace()
        .next()
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("no number in `{line}`"))
}

/// The joint rows of the verdict table that grade `objective` (e.g. `whole position`), with
/// their verdict word.
fn rows<'t>(text: &'t str, objective: &str) -> Vec<&'t str> {
    text.lines().filter(|l| l.contains(objective)).collect()
}

/// Example 1, a PD with gravity and friction feedforward on all six joints, tracks the paper's
/// position experiment (the PVAI circle, joints 1-3, under its realistic profile) within the
/// verdict's 5 % on every controlled joint, graded from the twin's truth; the held wrist stays
/// put. 6 s: the start-up, two PASF periods and a graded second.
#[test]
fn a_pd_with_gravity_compensation_passes_the_position_objectives() {
    passes_position(&run("pd_gravity", &["scenarios/position.json", "6"]));
}

/// An example's output: it ran to the end, the verdict graded joints 1-3's position and passed
/// each, and the worst gap between the true angle and the command over the run, start-up
/// included, is below 0.03 rad (1.7°) against the 0.42 rad the forearm sweeps.
fn passes_position(out: &str) {
    assert!(out.contains("ending: Completed"), "{out}");
    let graded = rows(out, "whole position");
    assert_eq!(graded.len(), 3, "joints 1-3 graded:\n{out}");
    for row in graded {
        assert!(row.trim_end().ends_with("pass"), "{row}\n{out}");
    }
    assert!(number(out, "max tracking error:") < 0.03, "{out}");
}

/// Example 2, computed torque from the nominal model under the realistic profile (10 %
/// inertia and 5 % mass error, flexible gears, a delayed 2 kHz amplifier), passes the same
/// objectives.
#[test]
fn computed_torque_under_the_realistic_profile_passes_the_position_objectives() {
    passes_position(&run("computed_torque", &["scenarios/position.json", "6"]));
}

/// A user's controller records the same topics as the scenario's own, each tick (the ticks'
/// estimates read 0 where the controller has none), plus `/signals`, the signals it declares
/// (the built-in controller declares none).
#[test]
fn a_users_controller_records_the_same_topics_as_a_built_in_one() {
    let dir = common::temp_dir("examples-topics");
    let mine = dir.join("pd.mcap");
    run(
        "pd_gravity",
        &["scenarios/position.json", "0.05", mine.to_str().unwrap()],
    );
    let builtin = dir.join("builtin.mcap");
    let setup =
        patwin::scenario::Setup::from_file(&common::scenario_path("position"), Some(0.05)).unwrap();
    patwin::sim::run(setup, patwin::sim::RunOptions::recording(&builtin));
    let (a, b) = (
        patwin::record::read::summarize(&mine).unwrap(),
        patwin::record::read::summarize(&builtin).unwrap(),
    );
    let mut theirs: Vec<&String> = b.topics.keys().collect();
    theirs.push(a.topics.keys().find(|t| *t == "/signals").unwrap());
    theirs.sort();
    assert_eq!(a.topics.keys().collect::<Vec<_>>(), theirs);
    for (topic, t) in a.topics.iter().filter(|(t, _)| *t != "/signals") {
        assert_eq!(t.message_count, b.count(topic), "{topic}");
        assert_eq!(t.schema_name, b.topics[topic].schema_name, "{topic}");
    }
    assert_eq!(a.count("/joints"), 500);
    assert_eq!(a.count("/signals"), 500);
    assert!(!b.topics.contains_key("/signals"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Example 3, PVAF with the user's own separation filter (a comb in place of the PASF), gets
/// the same verdict table as the scenario's PVAF: the same objectives, all graded from the
/// truth, and the periodic position within the verdict's 5 % as PVAF's is. 20 s: the start-up,
/// two periods and six graded seconds (the 36 s event is cut off, for both).
#[test]
fn a_comb_filter_pvaf_is_graded_like_pvaf() {
    let dir = common::temp_dir("examples-comb");
    let json = dir.join("summary.json");
    let table = run(
        "comb_pvaf",
        &["scenarios/pvaf.json", "20", "", json.to_str().unwrap()],
    );
    let comb: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let setup =
        patwin::scenario::Setup::from_file(&common::scenario_path("pvaf"), Some(20.0)).unwrap();
    let pvaf = serde_json::to_value(patwin::sim::run(setup, Default::default())).unwrap();
    let names = |s: &serde_json::Value| -> Vec<String> {
        s["objectives"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| o["name"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(names(&comb), names(&pvaf), "{table}");
    assert!(!names(&comb).is_empty());
    for o in comb["objectives"].as_array().unwrap() {
        assert!(o["graded_s"].as_f64().unwrap() > 5.0, "{o}");
        if o["name"].as_str().unwrap().contains("periodic position") {
            assert!(o["relative_rms_error"].as_f64().unwrap() < 0.05, "{o}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Example 1's own signals reach the recording as `/signals` (`patwin.ControllerSignals`):
/// the names and units it declared, one message per tick, and values that are what it
/// computed. Its position error `e_<joint>` is the command minus the encoder angle, which the
/// recording carries independently (`/command`, and `/pa`'s encoder angle for a controller
/// that writes no estimates), so the two must agree to the bit on every controlled joint and
/// tick. A built-in run declares nothing and has no such channel.
#[test]
fn a_controller_s_named_signals_are_recorded_as_their_own_topic() {
    use patwin::record::read_recording;
    let dir = common::temp_dir("example-signals");
    let out = dir.join("pd.mcap");
    run(
        "pd_gravity",
        &["scenarios/position.json", "0.3", out.to_str().unwrap()],
    );
    let rec = read_recording(&out, &["/signals", "/pa", "/command"]).unwrap();
    let signals = rec.table("/signals").expect("a /signals topic");
    assert_eq!(signals.schema_name, "patwin.ControllerSignals");
    let joints = [
        "joint_1_s",
        "joint_2_l",
        "joint_3_u",
        "joint_4_r",
        "joint_5_b",
        "joint_6_t",
    ];
    let names: Vec<String> = joints
        .iter()
        .map(|j| format!("e_{j}"))
        .chain(joints.iter().map(|j| format!("v_{j}")))
        .collect();
    assert_eq!(signals.labels["name"], names);
    let units: Vec<&str> = [["rad"; 6], ["rad/s"; 6]].concat();
    assert_eq!(signals.labels["unit"], units);
    let pa = rec.table("/pa").unwrap();
    assert_eq!(signals.len(), 3000, "one message per tick of 0.3 s");
    assert_eq!(signals.time_ns, pa.time_ns);
    let value = signals.column("value").unwrap();
    assert_eq!(value.width, 12);
    let command = rec.table("/command").unwrap();
    let controlled = &pa.labels["joint"];
    assert_eq!(controlled, &["joint_1_s", "joint_2_l", "joint_3_u"]);
    let (p, a) = (
        command.column("position_periodic").unwrap(),
        command.column("position_aperiodic").unwrap(),
    );
    let theta = pa.column("position").unwrap();
    for i in 0..signals.len() {
        for (k, name) in controlled.iter().enumerate() {
            let j = joints.iter().position(|n| n == name).unwrap();
            let e = p.row(i)[k] + a.row(i)[k] - theta.row(i)[k];
            assert_eq!(value.row(i)[j], e, "e_{name} at message {i}");
        }
    }
    // The velocity estimates are a pseudo-derivative of a moving arm: not all zero.
    assert!((0..signals.len()).any(|i| value.row(i)[6..].iter().any(|v| v.abs() > 1e-3)));

    // The built-in control of the same scenario has no `/signals` channel.
    let builtin = dir.join("builtin.mcap");
    let mut sim = patwin::sim::Sim::from_file(&common::scenario_path("position"), Some(0.01))
        .unwrap()
        .recording(&builtin);
    sim.run();
    assert!(sim.signals().is_empty());
    sim.finish();
    let summary = patwin::record::summarize(&builtin).unwrap();
    assert_eq!(summary.count("/signals"), 0);
    assert!(summary.count("/pa") > 0);
}
