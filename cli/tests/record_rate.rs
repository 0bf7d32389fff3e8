//! A recording rate below the tick rate (`record.rate_hz`, `run --record-rate`): the per-tick
//! topics are the full-rate recording's messages every n ticks, to the bit; `/contact` keeps
//! every tick in contact and the tick after; `/tf` keeps its own rate; the file is smaller and
//! the summary gives its size; `patwin plot` draws it; a rate that does not divide the tick rate is refused, naming
//! the flag or the field.

mod common;

use std::path::Path;

use patwin::record::{Table, read_recording, summarize};

/// The position experiment with the operator's touch moved to the start and made gentler: the
/// finger meets link 3 at 0.3 s, pushes 1 mm at 1 cm/s (about 75 N, below the monitor's
/// 140 N), holds 0.2 s and withdraws by 0.7 s, within the 1 s run, so that a contact begins
/// and ends.
fn touching(dir: &Path) -> std::path::PathBuf {
    let mut j = common::json("position");
    let touch = &mut j["operator"]["touch"];
    touch["touch_time_s"] = 0.3.into();
    touch["standoff_m"] = 0.002.into();
    touch["depth_m"] = 0.001.into();
    touch["hold_s"] = 0.2.into();
    j["duration_s"] = 1.0.into();
    j["events_s"] = serde_json::json!([[0.3, 0.9]]);
    common::write_scenario(dir, "touch.json", j)
}

fn record(scenario: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "run",
        scenario.to_str().unwrap(),
        "--quiet",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = common::patwin_out(&args);
    assert!(code.is_some_and(|c| c != 1), "{stderr}");
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}\n{stderr}"))
}

/// Message `i` of `table`, every numeric field, as bits.
fn row_bits(table: &Table, i: usize) -> Vec<(String, Vec<u64>)> {
    table
        .columns
        .iter()
        .map(|(name, c)| (name.clone(), c.row(i).iter().map(|x| x.to_bits()).collect()))
        .collect()
}

/// Whether message `i` of a `/contact` table has the arm in contact: a force, or a point.
fn in_contact(contact: &Table, i: usize) -> bool {
    let f = |name: &str| contact.column(name).unwrap().row(i)[0];
    f("wall_force") > 0.0
        || f("operator_force") > 0.0
        || !f("wall_point").is_nan()
        || !f("operator_point").is_nan()
}

#[test]
fn a_lower_rate_keeps_every_nth_tick_and_every_contact_tick() {
    let dir = common::temp_dir("record-rate");
    let scenario = touching(&dir);
    let (full_path, low_path) = (dir.join("full.mcap"), dir.join("low.mcap"));
    record(&scenario, &full_path, &[]);
    let summary = record(&scenario, &low_path, &["--record-rate", "100"]);
    let topics = ["/joints", "/pa", "/truth", "/command", "/task", "/contact"];
    let full = read_recording(&full_path, &topics).unwrap();
    let low = read_recording(&low_path, &topics).unwrap();

    // Every 100th tick of the per-tick topics, the same messages to the bit.
    let every = 100;
    for topic in &topics[..5] {
        let (a, b) = (full.table(topic).unwrap(), low.table(topic).unwrap());
        assert_eq!(a.len(), 10_000, "{topic}");
        assert_eq!(b.len(), 100, "{topic}: one message per 100 ticks");
        for (k, i) in (0..a.len()).step_by(every).enumerate() {
            assert_eq!(a.time_ns[i], b.time_ns[k], "{topic} message {k}");
            assert_eq!(row_bits(a, i), row_bits(b, k), "{topic} message {k}");
        }
    }

    // /contact: the grid, plus every tick in contact and the one after it ends.
    let (a, b) = (
        full.table("/contact").unwrap(),
        low.table("/contact").unwrap(),
    );
    let contact: Vec<bool> = (0..a.len()).map(|i| in_contact(a, i)).collect();
    let touched = contact.iter().filter(|&&c| c).count();
    assert!(touched > 3000, "the finger touched for {touched} ticks");
    assert!(
        !contact[a.len() - 1],
        "the contact ended before the run did"
    );
    let kept: Vec<usize> = (0..a.len())
        .filter(|&i| i % every == 0 || contact[i] || (i > 0 && contact[i - 1]))
        .collect();
    assert_eq!(b.len(), kept.len());
    for (k, &i) in kept.iter().enumerate() {
        assert_eq!(a.time_ns[i], b.time_ns[k], "/contact message {k}");
        assert_eq!(row_bits(a, i), row_bits(b, k), "/contact message {k}");
    }
    assert!(b.len() < a.len() / 2);

    // /tf keeps its 200 Hz; the file is smaller, and the summary says how large it is.
    let (sa, sb) = (
        summarize(&full_path).unwrap(),
        summarize(&low_path).unwrap(),
    );
    assert_eq!(sa.count("/tf"), 200);
    assert_eq!(sb.count("/tf"), 200);
    let bytes = std::fs::metadata(&low_path).unwrap().len();
    assert_eq!(summary["recording"]["bytes"], bytes);
    assert!(
        (bytes as f64) < 0.3 * std::fs::metadata(&full_path).unwrap().len() as f64,
        "{bytes} bytes"
    );

    // `patwin plot` draws it (its /contact on the grid of the other topics).
    let plots = dir.join("plots");
    let (code, stderr) = common::patwin(&[
        "plot",
        low_path.to_str().unwrap(),
        "--out",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(plots.join("low_contact.png").exists(), "{stderr}");
}

/// The scenario's `record.rate_hz` does what `--record-rate` does; a rate that is not a whole
/// divisor of the 10 kHz tick rate is refused before the run, naming the flag or the field.
#[test]
fn the_scenario_s_rate_and_bad_rates() {
    let dir = common::temp_dir("record-rate-field");
    let mut j = common::json("position");
    j["duration_s"] = 0.05.into();
    j["record"] = serde_json::json!({ "rate_hz": 1000.0 });
    let ok = common::write_scenario(&dir, "ok.json", j.clone());
    let out = dir.join("ok.mcap");
    record(&ok, &out, &[]);
    let s = summarize(&out).unwrap();
    assert_eq!(s.count("/joints"), 50, "1 kHz over 0.05 s");

    let (code, stderr) = common::patwin(&[
        "run",
        ok.to_str().unwrap(),
        "--record-rate",
        "3000",
        "--out",
        dir.join("bad.mcap").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1));
    assert!(
        stderr.contains("--record-rate: 3000 Hz must be a whole divisor of the 10000 Hz tick rate"),
        "{stderr}"
    );
    assert!(!dir.join("bad.mcap").exists());

    j["record"] = serde_json::json!({ "rate_hz": 3000.0 });
    let bad = common::write_scenario(&dir, "bad.json", j);
    let (code, stderr) = common::patwin(&["check", bad.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(
        stderr.contains("record.rate_hz: 3000 Hz must be a whole divisor"),
        "{stderr}"
    );
}
