//! The realism block's sensor noise through the binary: bad values are one-line errors that
//! name the file and the field (`patwin check`), and a run's noise follows its `seed`.

mod common;

use common::*;
use serde_json::json;

fn with_realism(realism: serde_json::Value, tag: &str) -> std::path::PathBuf {
    let mut j = common::json("pvaf");
    j["realism"] = realism;
    let dir = temp_dir(&format!("noise-{tag}"));
    write_scenario(&dir, "pvaf.json", j)
}

#[test]
fn bad_noise_values_are_one_line_errors_naming_the_file_and_the_field() {
    for (tag, realism, field, words) in [
        (
            "negative",
            json!({"encoder_noise": {"level_counts": -1}}),
            "realism.encoder_noise.level_counts[0]",
            ">= 0",
        ),
        (
            "negative-joint",
            json!({"current_noise": {"level_a": [0, 0, -0.01, 0, 0, 0]}}),
            "realism.current_noise.level_a[2]",
            ">= 0",
        ),
        (
            "length",
            json!({"current_noise": {"level_a": [0.01, 0.01]}}),
            "realism.current_noise.level_a",
            "2 values for 6 joints",
        ),
        (
            "nyquist",
            json!({"encoder_noise": {"level_counts": 1, "cutoff_hz": 6000}}),
            "realism.encoder_noise.cutoff_hz",
            "Nyquist frequency 5000 Hz",
        ),
        // The profile's level, the block's cutoff.
        (
            "nyquist-profile",
            json!({"profile": "realistic", "current_noise": {"cutoff_hz": 5000.5}}),
            "realism.current_noise.cutoff_hz",
            "Nyquist frequency 5000 Hz",
        ),
        // Refused even where no joint is noisy.
        (
            "nyquist-quiet",
            json!({"current_noise": {"cutoff_hz": 1e5}}),
            "realism.current_noise.cutoff_hz",
            "Nyquist",
        ),
        (
            "zero-cutoff",
            json!({"encoder_noise": {"level_counts": 1, "cutoff_hz": 0}}),
            "realism.encoder_noise.cutoff_hz",
            "> 0",
        ),
        (
            "unknown",
            json!({"encoder_noise": {"level": 1}}),
            "realism.encoder_noise",
            "level",
        ),
        ("seed", json!({"seed": -3}), "realism.seed", ""),
    ] {
        let path = with_realism(realism, tag);
        let (code, err) = patwin(&["check", path.to_str().unwrap()]);
        assert_eq!(code, Some(1), "{tag}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{tag}: not one line: {err}");
        for want in [field, words, "pvaf.json"] {
            assert!(lines[0].contains(want), "{tag}: no '{want}' in {err}");
        }
        assert!(!err.contains("panicked"), "{tag}: {err}");
    }
}

#[test]
fn a_runs_noise_follows_its_seed() {
    // The summary's JSON of a 0.3 s pvaf run under `realistic` with `seed`, timings zeroed.
    let run = |seed: u64| {
        let path = with_realism(
            json!({"profile": "realistic", "seed": seed}),
            &format!("seed-{seed}"),
        );
        let (code, out, err) = patwin_out(&[
            "run",
            path.to_str().unwrap(),
            "--duration",
            "0.3",
            "--no-record",
            "--json",
        ]);
        assert_eq!(code, Some(2), "nothing graded in 0.3 s: {err}");
        let mut doc: serde_json::Value = serde_json::from_str(&out).unwrap();
        doc["wall_seconds"] = json!(0);
        doc["realtime_factor"] = json!(0);
        doc
    };
    let a = run(1);
    assert_eq!(a, run(1));
    // The noise moves the arm (the current sensor's through the drive): another seed, another
    // run. Its largest wall force differs in the last digits.
    let c = run(2);
    assert_ne!(a["max_wall_force_n"], c["max_wall_force_n"], "{a:#}\n{c:#}");
}
