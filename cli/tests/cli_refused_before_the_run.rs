//! Bad input that used to cost a whole run (or all the memory) is refused before anything runs,
//! with one line naming the file and the field or flag, on the real binary: an output that is
//! a directory or cannot be written, a PASF period of more samples than a PASF may hold, a
//! period that is not a whole number of samples (printed as given), a sweep file given to
//! `check`, a sweep's `shorten_s` that moves an event before the graded window, a
//! `--duration` that cuts an event, and Ctrl-C without a recording.

mod common;

use std::process::{Command, Stdio};
use std::time::Duration;

use common::*;

/// The error lines of a run's stderr.
fn errors(err: &str) -> Vec<&str> {
    err.lines().filter(|l| l.starts_with("error: ")).collect()
}

#[test]
fn an_output_that_is_a_directory_is_refused_and_leaves_nothing() {
    let dir = temp_dir("out-is-dir");
    let (code, out, err) = patwin_out(&[
        "run",
        scenario_path("pvaf").to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{out}\n{err}");
    assert_eq!(errors(&err).len(), 1, "{err}");
    assert!(
        err.contains("--out") && err.contains("is a directory"),
        "{err}"
    );
    assert!(out.is_empty(), "nothing ran: {out}");
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
    assert!(left.is_empty(), "no partial file: {left:?}");
}

#[test]
fn an_unwritable_summary_or_report_is_refused_before_the_run() {
    // /proc takes no new file, whoever runs the test (root included).
    let (code, out, err) = patwin_out(&[
        "run",
        scenario_path("pvaf").to_str().unwrap(),
        "--summary",
        "/proc/patwin-summary.json",
    ]);
    assert_eq!(code, Some(1), "{out}\n{err}");
    assert!(out.is_empty(), "nothing ran: {out}");
    assert_eq!(errors(&err).len(), 1, "{err}");
    assert!(
        err.contains("--summary /proc/patwin-summary.json: cannot write in /proc"),
        "{err}"
    );
    let (code, out, err) = patwin_out(&["verify", "--out", "/proc/patwin-verify.json"]);
    assert_eq!(code, Some(1), "{out}\n{err}");
    assert!(out.is_empty(), "no experiment ran: {out}");
    assert!(
        err.contains("--out /proc/patwin-verify.json: cannot write"),
        "{err}"
    );
}

#[test]
fn a_period_of_too_many_samples_is_refused_for_its_memory() {
    let dir = temp_dir("ts-memory");
    for (ts, samples) in [(1e-8, "200000000"), (1e-9, "2000000000")] {
        let mut j = json("pvaf");
        j["ts_s"] = serde_json::json!(ts);
        let p = write_scenario(&dir, "tiny-ts.json", j);
        let (code, err) = patwin(&["check", p.to_str().unwrap()]);
        assert_eq!(code, Some(1), "{err}");
        let line = errors(&err)[0];
        assert!(
            line.contains("tiny-ts.json: control.pasf.period: 2 s at ts = ")
                && line.contains(&format!("is {samples} samples per separated signal"))
                && line.contains("more than the 1000000 samples a PASF may hold"),
            "{line}"
        );
        assert!(
            !line.contains("whole number"),
            "the period is not to blame: {line}"
        );
    }
}

#[test]
fn a_period_that_is_no_whole_number_of_samples_is_printed_as_given() {
    let dir = temp_dir("period-digits");
    let mut j = json("pvaf");
    j["control"]["pasf"]["period"] = serde_json::json!(2.00003);
    let p = write_scenario(&dir, "period.json", j);
    let (code, err) = patwin(&["check", p.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("control.pasf.period: 2.00003 s is not a whole number of 0.0001 s samples"),
        "{err}"
    );
}

#[test]
fn check_recognises_a_sweep_file_and_warns_where_its_duration_moves_the_events() {
    let sweep = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .join("sweeps/pfav_period.json");
    let (code, out, err) = patwin_out(&["check", sweep.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(
        out.contains("pfav_period.json (sweep of 15 cases over"),
        "{out}"
    );
    // The same sweep at 5 s: the 36-38 s event moves to 1-3 s, into the start-up.
    let dir = temp_dir("sweep-check");
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sweep).unwrap()).unwrap();
    doc["shorten_s"] = serde_json::json!(5.0);
    doc["scenario"] = serde_json::json!(scenario_path("tuned/pfav").display().to_string());
    let p = dir.join("short.json");
    std::fs::write(&p, doc.to_string()).unwrap();
    let (code, out, err) = patwin_out(&["check", p.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(
        err.contains("moves the scenario's events_s[0] from 36-38 s to 1-3 s")
            && err.contains("before the graded steady window starts at 14 s"),
        "{err}"
    );
}

#[test]
fn run_duration_says_which_events_it_cuts() {
    let (code, _, err) = patwin_out(&[
        "run",
        scenario_path("pvaf").to_str().unwrap(),
        "--duration",
        "0.1",
        "--no-record",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("warning: --duration 0.1 s ends before events_s[0] (36-38 s)"),
        "{err}"
    );
}

#[test]
fn ctrl_c_without_a_recording_speaks_of_none() {
    let child = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args([
            "run",
            scenario_path("pvaf").to_str().unwrap(),
            "--no-record",
            "--quiet",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(2));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("interrupted"), "{err}");
    assert!(!err.contains("recording"), "{err}");
}

#[test]
fn a_recording_larger_than_the_free_space_is_refused() {
    // 1e12 s at 10 kHz: about 1e19 bytes of recording, more than any disk.
    let dir = temp_dir("too-long");
    let mut j = json("pvaf");
    j["duration_s"] = serde_json::json!(1e12);
    let p = write_scenario(&dir, "long.json", j);
    let out = dir.join("long.mcap");
    let (code, stdout, err) =
        patwin_out(&["run", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{stdout}\n{err}");
    assert!(
        err.contains("long.mcap: the recording would take about") && err.contains("GB free"),
        "{err}"
    );
    assert!(!out.exists());
}
