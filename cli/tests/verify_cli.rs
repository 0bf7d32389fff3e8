//! `patwin verify` as a user runs it: one table, a JSON report, exit 0 only when every
//! experiment passes; an experiment that cannot be read is an error row, not a crash.

mod common;

use std::process::Command;

use common::*;

#[test]
fn verify_grades_what_it_finds_and_names_what_it_cannot_read() {
    let dir = temp_dir("verify");
    // Only pfai is there (it passes on the ideal twin); force.json is malformed; the other
    // seven are missing.
    write_scenario(&dir, "pfai.json", json("pfai"));
    std::fs::write(dir.join("force.json"), "{ \"name\": ").unwrap();
    let report = dir.join("verify.json");
    let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args([
            "verify",
            "--shorten",
            "20",
            "--jobs",
            "2",
            "--realism",
            "ideal",
        ])
        .arg("--scenarios")
        .arg(&dir)
        .arg("--out")
        .arg(&report)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Experiments that cannot be read are errors: exit 1, after the others ran and were graded.
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(stdout.contains("1 of 9 experiments pass"), "{stdout}");
    assert!(stdout.contains("pfai"), "{stdout}");

    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(doc["passed"], false);
    let exps = doc["experiments"].as_array().unwrap();
    assert_eq!(exps.len(), 9);
    let find = |name: &str| exps.iter().find(|e| e["experiment"] == name).unwrap();
    // pfai passed both objectives in both windows, graded from the truth.
    let pfai = find("pfai");
    assert_eq!(pfai["passed"], true, "{pfai:#}");
    assert_eq!(pfai["failures"].as_array().unwrap().len(), 0, "{pfai:#}");
    let objectives = pfai["objectives"].as_array().unwrap();
    assert_eq!(objectives.len(), 4);
    for o in objectives {
        assert_eq!(o["verdict"], "pass", "{o:#}");
        assert!(
            o["truth"]["relative_rms_error"].as_f64().unwrap() <= o["threshold"].as_f64().unwrap()
        );
        assert!(o["estimate"]["relative_rms_error"].is_number());
    }
    // The malformed file and a missing one: errors naming the file.
    let force = find("force");
    assert_eq!(force["passed"], false);
    assert_eq!(force["failures"][0]["kind"], "ended", "{force:#}");
    let err = force["error"].as_str().unwrap();
    assert!(err.contains("force.json") && err.contains("json"), "{err}");
    let piaf = find("piaf");
    assert!(
        piaf["error"].as_str().unwrap().contains("cannot read"),
        "{piaf:#}"
    );
}

#[test]
fn verify_rejects_a_bad_shortening_before_running() {
    let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["verify", "--shorten", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--shorten: 0 s must be a positive number"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

/// `--duration` means one thing, the run's length with its events where they are (`run`);
/// verify's shortening, which moves the events, is `--shorten`, and `verify --duration` says
/// so in one line instead of doing the other thing under the same name.
#[test]
fn verify_duration_points_at_shorten() {
    let out = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["verify", "--duration", "20"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--duration: verify's is --shorten SECONDS"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}
