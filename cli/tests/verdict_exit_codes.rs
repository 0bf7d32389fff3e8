//! The verdict's exit codes on the real binary, and the words that say why: `patwin run` exits
//! 0 on a passing run, 2 on a failed verdict, 3 on an unexpected protective stop, 1 on a
//! malformed scenario, and 0 on a stop the scenario expects; `patwin verify` exits 0 when every
//! experiment passes and 2 when one fails.
//!
//! `run --duration` only cuts a run short (its events stay where they are), so the runs here
//! are copies shortened to 20 s with `Scenario::shift_events` (events at 36 s move to 16 s),
//! written into a temporary directory; `verify --shorten 20` shifts the events itself. The
//! cases are those of tests/verdict_known_bad.rs, measured there.

mod common;

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

/// Writes `j` (the bundled scenario `name`, edited) into `dir` as `file`, shortened to 20 s
/// with its events moved earlier.
fn shortened(dir: &Path, file: &str, name: &str, j: &Value) -> PathBuf {
    let path = common::scenario_path(name);
    let mut s = patwin::scenario::parse(&path, &j.to_string()).expect("scenario parses");
    let shift = s.duration_s - 20.0;
    s.shift_events(shift);
    common::write_scenario(dir, file, serde_json::to_value(&s).unwrap())
}

/// The summary table's verdict line.
fn verdict_line(stdout: &str) -> &str {
    stdout
        .lines()
        .find(|l| l.starts_with("verdict "))
        .unwrap_or_else(|| panic!("no verdict line in:\n{stdout}"))
}

#[test]
fn run_exits_0_on_a_passing_run() {
    let dir = common::temp_dir("exit-pass");
    let p = shortened(
        &dir,
        "pfav.json",
        "tuned/pfav",
        &common::json_ideal("tuned/pfav"),
    );
    let (code, out, err) = common::patwin_out(&["run", p.to_str().unwrap(), "--no-record"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(verdict_line(&out).contains("PASS (4 objectives)"), "{out}");
    assert!(!err.contains("verdict:"), "{err}");
}

/// The 20 % torque-constant error: the force objectives fail, exit 2, and both streams say
/// which objective.
#[test]
fn run_exits_2_on_a_failed_verdict() {
    let dir = common::temp_dir("exit-verdict");
    let mut j = common::json_ideal("tuned/pfav");
    j["realism"]["model_error"] = json!({ "torque_constant": 0.2 });
    let p = shortened(&dir, "pfav-kt.json", "tuned/pfav", &j);
    let (code, out, err) = common::patwin_out(&["run", p.to_str().unwrap(), "--no-record"]);
    assert_eq!(code, Some(2), "{out}\n{err}");
    assert!(verdict_line(&out).contains("FAIL"), "{out}");
    assert!(out.contains("fails      1_s periodic force: "), "{out}");
    let line = err
        .lines()
        .find(|l| l.starts_with("verdict: "))
        .unwrap_or_else(|| panic!("no verdict line on stderr:\n{err}"));
    assert!(
        line.contains("pfav-kt.json")
            && line.contains("FAIL")
            && line.contains("1_s periodic force"),
        "{line}"
    );
}

/// The ISO hand on PVAI trips the operator's limit at 16.37 s: exit 3, also when the run goes
/// on to its end with the arm stopped.
#[test]
fn run_exits_3_on_an_unexpected_protective_stop() {
    let dir = common::temp_dir("exit-stop");
    let mut j = common::json_ideal("tuned/pvai");
    j["operator"]["stiffness_n_per_m"] = json!(75_000.0);
    let p = shortened(&dir, "pvai-iso.json", "tuned/pvai", &j);
    let (code, out, err) = common::patwin_out(&["run", p.to_str().unwrap(), "--no-record"]);
    assert_eq!(code, Some(3), "{out}\n{err}");
    assert!(out.contains("ending       protective stop"), "{out}");
    assert!(verdict_line(&out).contains("FAIL"), "{out}");
    assert!(
        err.contains("protective stop: operator contact force"),
        "{err}"
    );
    let line = err
        .lines()
        .find(|l| l.starts_with("verdict: "))
        .unwrap_or_else(|| panic!("no verdict line on stderr:\n{err}"));
    assert!(
        line.contains("FAIL") && line.contains("protective stop at"),
        "{line}"
    );
}

#[test]
fn run_exits_1_on_a_malformed_scenario() {
    let dir = common::temp_dir("exit-malformed");
    let p = dir.join("broken.json");
    std::fs::write(&p, "{ \"name\": ").unwrap();
    let (code, err) = common::patwin(&["run", p.to_str().unwrap(), "--no-record"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("broken.json") && err.contains("json"), "{err}");
    // A well-formed file with an invalid value: an error too, before the run.
    let mut j = common::json("tuned/pfav");
    j["control"]["gains"]["kf"] = json!([-2]);
    let p = common::write_scenario(&dir, "kf.json", j);
    let (code, err) = common::patwin(&["run", p.to_str().unwrap(), "--no-record"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("gains.kf"), "{err}");
    assert!(!err.contains("verdict:"), "{err}");
}

/// The paper's position scenario expects its stop (verdict.expect_protective_stop): shortened
/// with its events, the ISO fingertip trips the quasi-static limit at 16.68 s and the run,
/// otherwise passing, exits 0. Cut with `--duration 20` alone the touch at 36 s never comes:
/// the missing stop fails the verdict (exit 2).
#[test]
fn an_expected_stop_exits_0_and_a_missing_one_2() {
    let dir = common::temp_dir("exit-expected");
    let p = shortened(&dir, "position.json", "position", &common::json("position"));
    let (code, out, err) = common::patwin_out(&["run", p.to_str().unwrap(), "--no-record"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(out.contains("ending       protective stop"), "{out}");
    assert!(verdict_line(&out).contains("PASS"), "{out}");
    assert!(err.contains("protective stop: operator"), "{err}");
    assert!(!err.contains("verdict:"), "{err}");

    let bundled = common::scenario_path("position");
    let (code, out, err) = common::patwin_out(&[
        "run",
        bundled.to_str().unwrap(),
        "--no-record",
        "--duration",
        "20",
    ]);
    assert_eq!(code, Some(2), "{out}\n{err}");
    assert!(out.contains("ending       completed"), "{out}");
    assert!(
        err.contains("verdict: ") && err.contains("expects a protective stop"),
        "{err}"
    );
}

/// A directory of the nine experiment files; each holds tuned PIAF (ideal), a known-good and
/// the cheapest run (the bundled force and pvaf do not pass today, so the real nine cannot
/// show an exit 0), except those given in `replace`.
fn nine(tag: &str, replace: &[(&str, Value)]) -> PathBuf {
    let dir = common::temp_dir(tag);
    for name in patwin::verify::EXPERIMENTS {
        let j = replace
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, j)| j.clone())
            .unwrap_or_else(|| common::json_ideal("tuned/piaf"));
        common::write_scenario(&dir, &format!("{name}.json"), j);
    }
    dir
}

fn verify(dir: &Path) -> (Option<i32>, String, String, Value) {
    let report = dir.join("verify.json");
    let (code, out, err) = common::patwin_out(&[
        "verify",
        "--scenarios",
        dir.to_str().unwrap(),
        "--shorten",
        "20",
        "--jobs",
        "2",
        "--out",
        report.to_str().unwrap(),
    ]);
    let doc = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    (code, out, err, doc)
}

#[test]
fn verify_exits_0_when_every_experiment_passes() {
    let (code, out, err, doc) = verify(&nine("exit-verify-pass", &[]));
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(out.contains("9 of 9 experiments pass"), "{out}");
    assert!(!out.contains(" fails: "), "{out}");
    assert_eq!(doc["passed"], true);
}

#[test]
fn verify_exits_2_when_one_experiment_fails() {
    let mut kt = common::json_ideal("tuned/pfav");
    kt["realism"]["model_error"] = json!({ "torque_constant": 0.2 });
    let (code, out, err, doc) = verify(&nine("exit-verify-fail", &[("pfav", kt)]));
    assert_eq!(code, Some(2), "{out}\n{err}");
    assert!(out.contains("8 of 9 experiments pass"), "{out}");
    assert!(out.contains("pfav fails: 1_s periodic force: "), "{out}");
    assert_eq!(doc["passed"], false);
    let pfav = doc["experiments"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["experiment"] == "pfav")
        .expect("the pfav experiment");
    assert_eq!(pfav["passed"], false, "{pfav:#}");
    assert!(
        pfav["failures"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f["kind"] == "objective"
                && f["what"]
                    .as_str()
                    .unwrap()
                    .starts_with("1_s periodic force")),
        "{pfav:#}"
    );
}
