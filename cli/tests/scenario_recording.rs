//! The recording of a real run reads back with the `mcap` crate: every topic of the contract,
//! 10 kHz counts, finalized; also after Ctrl-C.

mod common;

use std::process::Command;
use std::time::Duration;

use common::*;
use patwin::record::read::summarize;

const EVERY_TICK: [&str; 6] = ["/joints", "/pa", "/truth", "/command", "/task", "/contact"];

#[test]
fn a_run_records_every_topic_of_the_contract() {
    let dir = temp_dir("rec");
    let out = dir.join("pvaf.mcap");
    let s = load("pvaf");
    let setup = patwin::scenario::Setup::build(s, &scenario_path("pvaf"), Some(0.5)).unwrap();
    let summary = patwin::sim::run(setup, patwin::sim::RunOptions::recording(&out));
    assert_eq!(summary.steps, 5000);
    let rec = summarize(&out).unwrap();
    assert!(rec.finalized, "not finalized");
    for topic in EVERY_TICK {
        assert_eq!(rec.count(topic), 5000, "{topic}");
    }
    // /tf at 200 Hz (>= 100 Hz): 0.5 s -> 100 messages.
    assert!(rec.count("/tf") >= 50, "/tf {}", rec.count("/tf"));
    assert_eq!(rec.topics["/tf"].schema_name, "foxglove.FrameTransforms");
    assert_eq!(rec.count("/robot_description"), 1);
    assert!(rec.count("/scene") >= 1);
    assert_eq!(rec.topics["/scene"].schema_name, "foxglove.SceneUpdate");
    assert!(
        rec.metadata.contains(&"scenario".to_string())
            && rec.metadata.contains(&"patwin".to_string())
    );
    // Simulation time: 0.1 ms per tick, the last tick at 0.5 s.
    assert_eq!(rec.last_log_time_ns, Some(500_000_000));
    // Read back independently with the mcap crate.
    let bytes = std::fs::read(&out).unwrap();
    let mut n_pa = 0;
    let mut last = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        // pvaf has a wall and no operator: /tf has a "wall" frame and no "operator" frame.
        if m.channel.topic == "/tf" {
            let has = |name: &[u8]| m.data.windows(name.len()).any(|w| w == name);
            assert!(has(b"wall") && !has(b"operator"), "/tf at {}", m.log_time);
        }
        assert!(m.log_time >= last || m.channel.topic != "/pa");
        if m.channel.topic == "/pa" {
            last = m.log_time;
            n_pa += 1;
        }
    }
    assert_eq!(n_pa, 5000);
}

#[test]
fn ctrl_c_finalizes_the_recording() {
    let dir = temp_dir("sigint");
    let out = dir.join("interrupted.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args([
            "run",
            scenario_path("pvaf").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .spawn()
        .unwrap();
    // Let it run for a while, then send SIGINT as a terminal's Ctrl-C would.
    std::thread::sleep(Duration::from_secs(3));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let code = child.wait().unwrap().code();
    assert_eq!(code, Some(130), "exit code after Ctrl-C");
    let rec = summarize(&out).unwrap();
    assert!(rec.finalized, "the interrupted recording is finalized");
    let n = rec.count("/pa");
    assert!(n > 100, "{n} ticks recorded");
    for topic in EVERY_TICK {
        assert_eq!(rec.count(topic), n, "{topic}");
    }
}
