//! `patwin impact` on the binary (issue 21): the first contact's figures against ISO/TS 15066's
//! two-body model, the recording with `--out`, the overrides, and bad input refused in one line.

mod common;

use common::*;

/// `scenarios/impact_position.json` shortened to 2.2 s: the fingertip launched at 1.25 s meets
/// the forearm at 2 s, when the circle is back at its start (as at 12 s in the scenario).
fn short_impact(dir: &std::path::Path) -> std::path::PathBuf {
    let mut j = json("impact_position");
    j["operator"]["touch"]["touch_time_s"] = 2.0.into();
    j["duration_s"] = 2.2.into();
    j["events_s"] = serde_json::json!([[1.5, 2.2]]);
    write_scenario(dir, "impact.json", j)
}

#[test]
fn impact_prints_the_first_contact_against_v_sqrt_mu_k_and_records_with_out() {
    let dir = temp_dir("cli-impact");
    let file = short_impact(&dir);
    let out = dir.join("impact.mcap");
    let (code, stdout, stderr) = patwin_out(&[
        "impact",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    for row in [
        "first contact",
        "on link_3_u",
        "closing speed v",
        "robot mass m_R",
        "hands_and_fingers: m_H 0.60 kg, k 75 N/mm",
        "v sqrt(mu k)",
        "peak",
        "duration",
        "transient limit  280 N: within",
    ] {
        assert!(stdout.contains(row), "no '{row}' in\n{stdout}");
    }
    let rec = patwin::record::read::read_recording(&out, &["/contact"]).unwrap();
    let c = rec.table("/contact").unwrap();
    let f = c.column("operator_force").unwrap();
    assert!(f.values.iter().any(|&x| x > 10.0), "no impact recorded");

    // The JSON report carries the same figures, and the peak is v sqrt(mu k) within 10 %.
    let (code, stdout, stderr) = patwin_out(&["impact", file.to_str().unwrap(), "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let i = &doc["impact"];
    let (peak, want) = (
        i["peak_n"].as_f64().unwrap(),
        i["predicted_peak_n"].as_f64().unwrap(),
    );
    assert!(
        (peak / want - 1.0).abs() < 0.10,
        "{peak} N against {want} N"
    );
    assert_eq!(doc["body_region"], "hands_and_fingers");
    assert_eq!(doc["controller"], "position holding");
}

/// The overrides: the arm launched into the resting fingertip with the controller off, and a
/// faster region above the hand's 280 N transient limit (exit 2).
#[test]
fn impact_overrides_the_mover_the_controller_and_the_speed() {
    let dir = temp_dir("cli-impact-overrides");
    let file = short_impact(&dir);
    let f = file.to_str().unwrap();
    let (code, stdout, stderr) = patwin_out(&[
        "impact",
        f,
        "--moving",
        "arm",
        "--controller",
        "off",
        "--standoff",
        "0.001",
        "--speed",
        "0.2",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["moving"], "arm");
    assert!(doc["controller"].as_str().unwrap().starts_with("off"));
    let v = doc["impact"]["speed_m_per_s"].as_f64().unwrap();
    assert!(v > 0.1 && v <= 0.2, "closing at {v} m/s");

    // Far from the arm, a coasting arm stops on its friction before it gets there: no contact,
    // exit 2, and the report says why.
    let (code, stdout, _) = patwin_out(&["impact", f, "--moving", "arm", "--controller", "off"]);
    assert_eq!(code, Some(2), "{stdout}");
    assert!(
        stdout.contains("no contact") && stdout.contains("--standoff"),
        "{stdout}"
    );

    // 2 m/s: ISO/TS 15066 permits about 1.5 m/s for the hand here.
    let (code, stdout, _) = patwin_out(&["impact", f, "--speed", "2.0"]);
    assert_eq!(code, Some(2), "{stdout}");
    assert!(stdout.contains("ABOVE"), "{stdout}");
}

#[test]
fn impact_refuses_a_scenario_without_a_touch_and_bad_numbers_in_one_line() {
    let dir = temp_dir("cli-impact-bad");
    let pvaf = write_scenario(&dir, "pvaf.json", json("pvaf"));
    let (code, stderr) = patwin(&["impact", pvaf.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("operator.touch"), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    let file = short_impact(&dir);
    for (flag, value) in [
        ("--speed", "-1"),
        ("--standoff", "nan"),
        ("--duration", "0"),
    ] {
        let (code, stderr) = patwin(&["impact", file.to_str().unwrap(), flag, value]);
        assert_eq!(code, Some(1), "{flag} {value}");
        assert!(stderr.contains(flag), "{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    }
}

/// `--out` on a disk that cannot hold the recording is refused before the run, as `run` does.
#[test]
fn impact_refuses_a_recording_that_cannot_fit() {
    let dir = temp_dir("cli-impact-space");
    let mut j = json("impact_position");
    j["duration_s"] = 1e9.into();
    let file = write_scenario(&dir, "long.json", j);
    let out = dir.join("long.mcap");
    let (code, stderr) = patwin(&[
        "impact",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("long.mcap: the recording would take about"),
        "{stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(!out.exists());
}
