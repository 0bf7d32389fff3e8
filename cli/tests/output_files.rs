//! Output files are never half-written and never shared: a run writes its recording to a
//! hidden temporary file and renames it into place when it is complete, and a second run with
//! the same `--out` refuses to start while the first holds it.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;
use patwin::record::summarize;

#[test]
fn a_second_run_with_the_same_out_refuses_and_the_first_completes() {
    let dir = temp_dir("same-out");
    let out = dir.join("same.mcap");
    let mut first = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["run", &scenario_path("pvaf").display().to_string()])
        .args(["--duration", "4", "--quiet", "--out"])
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the first run is writing (its temporary file exists), not for a fixed time.
    let start = Instant::now();
    let writing = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().contains(".partial-"))
    };
    while !writing() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the first run never started writing"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(!out.exists(), "the target appears only when it is complete");

    let second = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["run", &scenario_path("force").display().to_string()])
        .args(["--duration", "1", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("another run is writing"), "{stderr}");
    assert!(stderr.contains("same.mcap"), "{stderr}");

    let status = first.wait().unwrap();
    // A short run grades nothing (exit 2, the verdict's code): it ran and wrote its file.
    assert_eq!(status.code(), Some(2));
    // The first run's file is whole, and only its own: one scenario's metadata.
    let summary = summarize(&out).unwrap();
    assert!(summary.finalized);
    let rec = patwin::record::read_recording(&out, &["/pa"]).unwrap();
    assert_eq!(rec.table("/pa").unwrap().len(), 40_000);
    // No temporary file is left behind.
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    // The target is free again: a third run may write it.
    let third = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["run", &scenario_path("force").display().to_string()])
        .args(["--duration", "0.2", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    // 0.2 s grades nothing: the run worked and wrote its file; its verdict cannot say yes.
    assert_eq!(
        third.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&third.stderr)
    );
}

#[test]
fn a_summary_is_written_whole_or_not_at_all() {
    let dir = temp_dir("summary-atomic");
    let path = dir.join("s.json");
    patwin::output::write_atomic(&path, b"{\"a\": 1}").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "{\"a\": 1}");
    // A directory where the file should go: an error naming the file, the old content kept.
    let blocked = dir.join("blocked");
    std::fs::create_dir_all(blocked.join("x")).unwrap();
    let err = patwin::output::write_atomic(&blocked, b"new").unwrap_err();
    assert!(err.to_string().contains("blocked"), "{err}");
    assert!(
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .all(|e| !e.file_name().to_string_lossy().contains(".partial-")),
        "a failed write leaves no temporary file"
    );
}

#[test]
fn a_device_is_written_in_place_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    // A summary to /dev/null, and a claim on it as a recording would take.
    patwin::output::write_atomic(std::path::Path::new("/dev/null"), b"{}").unwrap();
    let claim = patwin::output::Claim::new(std::path::Path::new("/dev/null")).unwrap();
    assert_eq!(claim.temp(), std::path::Path::new("/dev/null"));
    // A second claim does not wait for the first: a device has no lock.
    let again = patwin::output::Claim::new(std::path::Path::new("/dev/null")).unwrap();
    claim.commit().unwrap();
    again.commit().unwrap();
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(
        meta.file_type().is_char_device(),
        "/dev/null is still a device"
    );
}

#[test]
fn output_paths_and_durations_are_checked_before_the_run_and_name_their_flag() {
    let pvaf = scenario_path("pvaf").display().to_string();
    let dir = temp_dir("flags");
    let missing = dir.join("no/such/dir/x.mcap").display().to_string();
    let cases: [(&[&str], &str); 6] = [
        (&["run", &pvaf, "--out", &missing], "--out"),
        (&["run", &pvaf, "--summary", &missing], "--summary"),
        (&["run", &pvaf, "--duration", "0"], "--duration"),
        (&["run", &pvaf, "--duration", "-5"], "--duration"),
        (&["bench", &pvaf, "--seconds", "0"], "--seconds"),
        (&["run", &pvaf, "--out", "/proc/x.mcap"], "/proc/x.mcap"),
    ];
    for (args, flag) in cases {
        let (code, stderr) = patwin(args);
        assert_eq!(code, Some(1), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: one line: {stderr}");
        assert!(stderr.contains(flag), "{args:?} names {flag}: {stderr}");
        assert!(
            !stderr.contains("duration_s"),
            "{args:?} blames the flag: {stderr}"
        );
    }
    // Nothing was created for the mistyped directory.
    assert!(!dir.join("no").exists());
}

#[test]
fn a_periodic_command_that_is_no_harmonic_of_the_pasf_period_is_warned_about() {
    let dir = temp_dir("harmonic");
    let mut s = json("pvaf");
    s["control"]["pasf"]["period"] = serde_json::json!(1.5);
    let path = write_scenario(&dir, "pvaf15.json", s);
    let (code, stderr) = patwin(&["check", &path.display().to_string()]);
    assert_eq!(code, Some(0), "{stderr}");
    let warning = stderr
        .lines()
        .find(|l| l.starts_with("warning:"))
        .unwrap_or_else(|| panic!("no warning: {stderr}"));
    assert!(
        warning.contains("pvaf15.json")
            && warning.contains("commands.position_periodic.arc[0]")
            && warning.contains("1.5"),
        "{warning}"
    );
    // The bundled scenarios have none.
    let (_, stderr) = patwin(&["check", &scenario_path("pvaf").display().to_string()]);
    assert!(!stderr.contains("warning"), "{stderr}");
    // A run says it too, in its summary.
    let scenario = patwin::scenario::load(&path).unwrap();
    assert_eq!(scenario.warnings().len(), 1);
}

#[test]
fn inspect_warns_about_a_posture_outside_the_limits_and_check_about_effort_limits() {
    let (code, stderr) = patwin(&["inspect", "--posture", "0,9,0,0,0,0"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr
            .lines()
            .any(|l| l.starts_with("warning: --posture: joint_2_l = 9 rad (515.7 deg)")),
        "{stderr}"
    );
    let (_, stderr) = patwin(&["inspect", "--posture", "b"]);
    assert!(!stderr.contains("warning"), "{stderr}");
    // A URDF whose joint-1 effort limit is below the motor's 135.94 N m peak.
    let dir = temp_dir("effort");
    let robot = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("robot");
    for f in ["motors.json", "postures.json"] {
        std::fs::copy(robot.join(f), dir.join(f)).unwrap();
    }
    let urdf = std::fs::read_to_string(robot.join("motoman_yr_upj3.urdf"))
        .unwrap()
        .replacen("effort=\"135.94\"", "effort=\"85\"", 1);
    std::fs::write(dir.join("arm.urdf"), urdf).unwrap();
    let (code, stderr) = patwin(&[
        "inspect",
        "--urdf",
        &dir.join("arm.urdf").display().to_string(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("joint_1_s: the URDF's effort limit 85 N m is below the motor's peak"),
        "{stderr}"
    );
}
