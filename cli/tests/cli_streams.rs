//! The command line as a user meets it (issue "The command line a control engineer expects"):
//! results on stdout, warnings and errors on stderr, and errors that name the flag or field
//! once, in words. Runs the real binary with `assert_cmd`.

mod common;

use assert_cmd::Command;
use predicates::prelude::*;

/// The binary, run from the repository root (the default robot file is relative to it).
fn patwin() -> Command {
    let mut c = Command::cargo_bin("patwin").unwrap();
    c.current_dir(common::repo_root());
    c
}

fn scenario(name: &str) -> String {
    common::scenario_path(name).display().to_string()
}

#[test]
fn results_go_to_stdout() {
    patwin()
        .args(["inspect", "--posture", "b"])
        .assert()
        .success()
        .stdout(predicate::str::contains("joint_1_s"));
    patwin()
        .args(["check", &scenario("pvaf")])
        .assert()
        .success()
        .stdout(predicate::str::contains("ok:").and(predicate::str::contains("realistic")));
    patwin()
        .args([
            "analyze", "pasf", "--period", "2", "--rho", "0.01", "--points", "3",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("method").and(predicate::str::contains("ts 0.0001 s")));
    patwin()
        .args([
            "analyze",
            "sensitivity",
            "--control",
            "pvaf",
            "--points",
            "3",
        ])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("Mn (nominal inertia)")
                .and(predicate::str::contains("180 deg at DC"))
                .and(predicate::str::contains("SensitivityParams").not()),
        );
    patwin()
        .args(["analyze", "stability", "--scenario", &scenario("pvaf")])
        .assert()
        .success()
        .stdout(
            predicate::str::contains("phase margin")
                .and(predicate::str::contains("largest stable DOB cutoff")),
        );
    patwin()
        .args(["bench", &scenario("pvaf"), "--seconds", "0.05"])
        .assert()
        .success()
        .stdout(predicate::str::contains("per tick"));
    patwin()
        .args([
            "run",
            &scenario("pvaf"),
            "--duration",
            "0.05",
            "--no-record",
        ])
        .assert()
        // 0.05 s grades nothing: the run worked, its verdict cannot say yes.
        .code(2)
        .stdout(predicate::str::contains("pvaf"));
}

#[test]
fn an_exact_zero_gain_is_written_as_zero_not_minus_300_db() {
    patwin()
        .args([
            "analyze", "pasf", "--period", "2", "--rho", "0.01", "--points", "3",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("zero").and(predicate::str::contains("-300.0000").not()));
}

#[test]
fn flag_errors_name_the_flag_once() {
    patwin()
        .args(["analyze", "pasf", "--period", "0", "--rho", "1"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("--period").and(predicate::str::contains("ts:").not()));
    patwin()
        .args(["analyze", "sensitivity", "--control", "foo"])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("--control: unknown control type")
                .and(predicate::str::contains("control.type").not()),
        );
}

#[test]
fn scenario_errors_name_the_field_once_and_json_syntax_by_line() {
    let dir = common::temp_dir("cli-streams");
    let mut j = common::json("pvaf");
    j["control"]["type"] = serde_json::json!("foo");
    let p = common::write_scenario(&dir, "type.json", j);
    patwin()
        .args(["check", p.to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("control.type: unknown control type")
                .and(predicate::str::contains("control.type: control.type").not()),
        );
    let mut j = common::json("pvaf");
    j["control"]["gains"]["ki"] = serde_json::json!([-1]);
    let p = common::write_scenario(&dir, "ki.json", j);
    patwin()
        .args(["check", p.to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("gains.ki: -1")
                .and(predicate::str::contains("ki: gains.ki").not()),
        );
    let p = dir.join("syntax.json");
    std::fs::write(&p, "{\"name\": \"x\",\n \"robot\": ").unwrap();
    patwin()
        .args(["check", p.to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("json: EOF while parsing")
                .and(predicate::str::contains("line 2")),
        );
}

#[test]
fn a_duration_past_the_scenario_says_what_happens() {
    let mut j = common::json("pvaf");
    j["duration_s"] = serde_json::json!(0.05);
    let dir = common::temp_dir("cli-duration");
    let p = common::write_scenario(&dir, "short.json", j);
    patwin()
        .args([
            "run",
            p.to_str().unwrap(),
            "--duration",
            "0.1",
            "--no-record",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "runs past the scenario's duration_s",
        ));
}

#[test]
fn check_names_every_problem_of_a_file() {
    let mut j = common::json("pvaf");
    j["control"]["gains"]["ki"] = serde_json::json!([-1]);
    j["control"]["gains"]["kd"] = serde_json::json!([-2]);
    j["wall"]["stiffness_n_per_m"] = serde_json::json!(-5);
    j["control"]["pasf"]["rho"] = serde_json::json!(-1);
    j["verdict"] = serde_json::json!({"threshold": 2});
    let dir = common::temp_dir("cli-check-all");
    let p = common::write_scenario(&dir, "four.json", j);
    let out = patwin()
        .args(["check", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    for field in [
        "gains.ki: -1",
        "gains.kd: -2",
        "control.pasf.rho: -1",
        "wall.stiffness_n_per_m",
        "verdict.threshold: 2",
    ] {
        assert_eq!(
            lines.iter().filter(|l| l.contains(field)).count(),
            1,
            "{field} once in:\n{err}"
        );
    }
    assert_eq!(lines.len(), 5, "{err}");
    // `run` stops at the first, in one line.
    patwin()
        .args(["run", p.to_str().unwrap(), "--no-record"])
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("gains.ki").and(predicate::str::contains("gains.kd").not()),
        );
}

#[test]
fn the_run_summary_fits_80_columns() {
    let out = patwin()
        .args(["run", &scenario("force"), "--duration", "6", "--no-record"])
        .output()
        .unwrap();
    // Exit 2: the paper's force control fails its verdict (README, Verdicts); the table says so.
    assert_eq!(out.status.code(), Some(2));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("objectives"), "{text}");
    assert!(text.contains("verdict      FAIL"), "{text}");
    for line in text.lines() {
        assert!(
            line.chars().count() <= 80,
            "{} columns: {line}",
            line.chars().count()
        );
    }
}

#[test]
fn every_flag_of_every_subcommand_has_help_text() {
    for cmd in [
        vec!["run"],
        vec!["check"],
        vec!["inspect"],
        vec!["bench"],
        vec!["plot"],
        vec!["figures"],
        vec!["verify"],
        vec!["analyze", "pasf"],
        vec!["analyze", "sensitivity"],
        vec!["analyze", "stability"],
    ] {
        let mut args = cmd.clone();
        args.push("--help");
        let out = patwin().args(&args).output().unwrap();
        assert!(out.status.success(), "{cmd:?}");
        let text = String::from_utf8_lossy(&out.stdout);
        for line in text.lines().filter(|l| l.trim_start().starts_with('-')) {
            // "  -h, --help  Print help": the flag, its value name, then words.
            let rest = line
                .split_whitespace()
                .skip_while(|w| w.starts_with('-') || w.starts_with('<'))
                .count();
            assert!(rest > 0, "{cmd:?}: no help for `{}`", line.trim());
        }
    }
}
