//! The live view with a real client (issue "Live"): `patwin run --live` on a free loopback
//! port, and the Foxglove WebSocket client of the npm package `@foxglove/ws-protocol` (over
//! `ws`, tests/live/client.mjs) subscribing to `/joints`, `/pa` and `/tf`, decoding them with
//! the protobuf schemas the server advertised. The values equal the recording's at the same log
//! times, the rates are the ones asked for, and a client that connects late gets the robot
//! description and the scenario at once.
//!
//! Needs Node.js; the client's packages are installed from tests/live/package-lock.json
//! (`npm ci`) when tests/live/node_modules is missing.

mod common;

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

fn live_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/live")
}

/// Installs the client's npm packages once (a lock file guards against two tests at once).
fn npm_ci() {
    let dir = live_dir();
    let lock = std::fs::File::create(std::env::temp_dir().join("patwin-live-npm.lock")).unwrap();
    lock.lock().unwrap();
    if dir.join("node_modules/@foxglove/ws-protocol").exists() {
        return;
    }
    let st = Command::new("npm")
        .args(["ci", "--no-audit", "--no-fund"])
        .current_dir(&dir)
        .status()
        .expect("npm is needed for the live client test (Node.js 18+)");
    assert!(st.success(), "npm ci in tests/live failed");
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn wait_for(port: u16) {
    let t0 = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the live server never listened"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The layouts that ship in `foxglove/`.
const LAYOUTS: [&str; 2] = ["patwin-layout.json", "patwin-layout-joint.json"];

fn client(port: u16, seconds: f64, out: &Path) -> Value {
    let layouts = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("foxglove");
    let st = Command::new("node")
        .arg(live_dir().join("client.mjs"))
        .arg(format!("ws://127.0.0.1:{port}"))
        .arg(out)
        .arg(seconds.to_string())
        .arg("--layout")
        .args(LAYOUTS.map(|l| layouts.join(l)))
        .status()
        .expect("node runs the client");
    assert!(st.success(), "the client failed");
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

/// The log times (ns) and one array field of a topic as the client decoded it.
fn series(doc: &Value, topic: &str, field: &str) -> Vec<(u64, Vec<f64>)> {
    doc["received"][topic]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let t: u64 = m["t"].as_str().unwrap().parse().unwrap();
            let v = m["msg"][field]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            (t, v)
        })
        .collect()
}

#[test]
fn a_real_client_sees_the_recordings_values_at_the_rates_asked_for() {
    npm_ci();
    let dir = std::env::temp_dir().join(format!("patwin-test-live-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("live.mcap");
    let port = free_port();
    let scenario =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("scenarios/pvaf.json");
    let run = Command::new(env!("CARGO_BIN_EXE_patwin"))
        .args(["run", scenario.to_str().unwrap(), "--live", "--port"])
        .arg(port.to_string())
        .args([
            "--duration",
            "3",
            "--live-rate",
            "500",
            "--live-linger",
            "4",
            "--quiet",
        ])
        .arg("--out")
        .arg(&mcap)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(port);
    // Connects while the run goes on (at real time, by default): a late client.
    let doc = client(port, 2.0, &dir.join("client.json"));
    let out = run.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    // 3 s grades nothing: the run worked (exit 2 is the verdict's, not an error's).
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("live: serving on ws://127.0.0.1:"), "{err}");

    // The scenario and the robot reach the late client at once.
    let info = &doc["serverInfo"]["metadata"];
    let scenario: Value = serde_json::from_str(info["scenario"].as_str().unwrap()).unwrap();
    assert_eq!(scenario["name"], "pvaf");
    let urdf = &doc["received"]["/robot_description"];
    assert_eq!(urdf.as_array().unwrap().len(), 1, "{urdf}");
    let urdf_len = urdf[0]["msg"]["length"].as_u64().unwrap();
    let rec = patwin::record::read::read_recording(&mcap, &["/joints", "/pa"]).unwrap();
    assert_eq!(
        urdf_len as usize,
        rec.robot_description.as_ref().unwrap().len()
    );

    // Values: every message the client got equals the recording's at the same log time.
    let mut compared = 0;
    for (topic, field) in [
        ("/joints", "position"),
        ("/joints", "velocity"),
        ("/pa", "force_periodic"),
    ] {
        let table = rec.table(topic).unwrap();
        let by_time: BTreeMap<u64, usize> = table
            .time_ns
            .iter()
            .enumerate()
            .map(|(i, &t)| (t, i))
            .collect();
        let column = table.column(field).unwrap();
        let live = series(&doc, topic, field);
        assert!(live.len() > 100, "{topic}: {} messages", live.len());
        for (t, v) in &live {
            let i = by_time[t];
            assert_eq!(v.as_slice(), column.row(i), "{topic}.{field} at {t} ns");
            compared += 1;
        }
        // The rate asked for: 500 Hz, every 2 ms of simulated time, none missing.
        let gaps: Vec<u64> = live.windows(2).map(|w| w[1].0 - w[0].0).collect();
        let odd: Vec<(usize, u64)> = gaps
            .iter()
            .copied()
            .enumerate()
            .filter(|&(_, g)| g != 2_000_000)
            .collect();
        assert!(
            odd.is_empty(),
            "{topic}: {} of {} gaps are not 2 ms: {:?}",
            odd.len(),
            gaps.len(),
            &odd[..odd.len().min(8)]
        );
    }
    assert!(compared > 300);
    // /tf at about 60 Hz.
    let tf: Vec<u64> = doc["received"]["/tf"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["t"].as_str().unwrap().parse().unwrap())
        .collect();
    let span_s = (tf[tf.len() - 1] - tf[0]) as f64 * 1e-9;
    let rate = (tf.len() - 1) as f64 / span_s;
    assert!((55.0..=65.0).contains(&rate), "/tf at {rate:.1} Hz");
    // The shipped layouts work live: every message path of their plots reads a number (the
    // mode a string) from what the server sent, and every topic their 3D panel draws came
    // (the URDF, /tf, and the /scene that a late subscriber gets again).
    let paths = doc["layout"]["paths"].as_object().unwrap();
    assert!(paths.len() >= 20, "{paths:?}");
    for (path, value) in paths {
        let ok = if path.ends_with(".mode") {
            value.as_str().is_some_and(|m| !m.is_empty())
        } else {
            value.as_f64().is_some_and(f64::is_finite)
        };
        assert!(ok, "layout path {path} reads {value} live");
    }
    for topic in ["/robot_description", "/tf", "/scene"] {
        let n = doc["layout"]["topics"][topic].as_u64().unwrap_or(0);
        assert!(n >= 1, "layout topic {topic}: {n} messages");
    }
    // The task-unit layout plots pvaf in mm: the periodic position command is 50 [1 - cos(πt)].
    let cmd = paths["/command.task_position_periodic[0]"]
        .as_f64()
        .unwrap();
    assert!((0.0..=100.0).contains(&cmd), "{cmd}");

    // Real time by default: the client, connected for 2 s of wall clock, saw about 2 s.
    let live = series(&doc, "/joints", "position");
    let seen_s = (live[live.len() - 1].0 - live[0].0) as f64 * 1e-9;
    assert!(seen_s > 0.9 && seen_s < 2.2, "saw {seen_s:.2} s in 2 s");
}

/// `patwin run pvaf --live --no-record` with `args`: the exit code and stderr.
fn run_live(args: &[&str]) -> (Option<i32>, String) {
    let scenario = common::scenario_path("pvaf").display().to_string();
    let mut all = vec!["run", scenario.as_str(), "--live", "--no-record"];
    all.extend_from_slice(args);
    common::patwin(&all)
}

#[test]
fn a_port_in_use_is_an_error_before_the_run() {
    let busy = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = busy.local_addr().unwrap().port();
    let (code, err) = run_live(&["--port", &port.to_string()]);
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(&format!("--port {port}: 127.0.0.1:{port} is in use")),
        "{err}"
    );
    for (args, says) in [
        (
            ["--host", "10.255.255.1"],
            "--host 10.255.255.1: cannot listen",
        ),
        (["--pace", "-1"], "--pace -1"),
        (["--live-rate", "0"], "--live-rate 0"),
    ] {
        let (code, err) = run_live(&["--port", "0", args[0], args[1]]);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    drop(busy);
}
