//! The live view with a real client (issues "Live", "Live view"): `patwin run --live` on a
//! free loopback port, and the Foxglove WebSocket client of the npm package
//! `@foxglove/ws-protocol` (over `ws`, tests/live/client.mjs) subscribing to `/joints`, `/pa`
//! and `/tf`, decoding them with the protobuf schemas the server advertised. The values equal
//! the recording's at the same log times, the rates are the ones asked for, and a client that
//! connects late gets the robot description and the scenario at once. Every subprotocol the
//! server accepts (`foxglove.websocket.v1`, ws-protocol's own, and the SDK's `foxglove.sdk.v1`
//! and `foxglove.sdk.v1.1`) carries the same messages, and a client that connects after the
//! run has ended gets the recording's last message of every topic.
//!
//! Needs Node.js; the client's packages are installed from tests/live/package-lock.json
//! (`npm ci`) when tests/live/node_modules is missing.

mod common;

use std::collections::BTreeMap;
use std::io::{BufRead, Read, Write};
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

/// The tests that run `patwin run --live` take turns: the real-time one measures the pace it
/// sees, and a run beside it at `--pace 0` (with its clients) takes the CPU it needs.
static LIVE_RUN: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The layouts that ship in `foxglove/`.
const LAYOUTS: [&str; 2] = ["patwin-layout.json", "patwin-layout-joint.json"];

fn client(port: u16, seconds: f64, out: &Path) -> Value {
    let layouts = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("foxglove");
    let mut args = vec!["--layout".to_string()];
    args.extend(LAYOUTS.map(|l| layouts.join(l).display().to_string()));
    let (ok, err) = run_client(port, seconds, out, &args);
    assert!(ok, "the client failed: {err}");
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

/// Runs client.mjs with `args`: whether it succeeded, and its stderr.
fn run_client(port: u16, seconds: f64, out: &Path, args: &[String]) -> (bool, String) {
    let done = Command::new("node")
        .arg(live_dir().join("client.mjs"))
        .arg(format!("ws://127.0.0.1:{port}"))
        .arg(out)
        .arg(seconds.to_string())
        .args(args)
        .stderr(Stdio::piped())
        .output()
        .expect("node runs the client");
    (
        done.status.success(),
        String::from_utf8_lossy(&done.stderr).into_owned(),
    )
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
    let _turn = LIVE_RUN.lock().unwrap_or_else(|e| e.into_inner());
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

    // The standard client offers ws-protocol's own subprotocol name, and is served under it.
    assert_eq!(doc["protocol"], "foxglove.websocket.v1");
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

/// The last message of every topic of a recording: its log time (ns) and bytes.
fn last_messages(mcap: &Path) -> BTreeMap<String, (u64, Vec<u8>)> {
    let bytes = std::fs::read(mcap).unwrap();
    let mut last: BTreeMap<String, (u64, Vec<u8>)> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let newer = last
            .get(&m.channel.topic)
            .is_none_or(|(t, _)| m.log_time >= *t);
        if newer {
            last.insert(m.channel.topic.clone(), (m.log_time, m.data.into_owned()));
        }
    }
    last
}

/// A `patwin run --live` that stays up until Ctrl-C, killed if the test fails before it ends.
struct Lingering(std::process::Child);

impl Drop for Lingering {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn unhex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

#[test]
fn a_client_that_connects_after_the_run_gets_its_last_state_under_every_subprotocol() {
    npm_ci();
    let _turn = LIVE_RUN.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::env::temp_dir().join(format!("patwin-test-live-late-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("late.mcap");
    let port = free_port();
    let scenario = common::scenario_path("pvaf");
    // 1 s of pvaf as fast as it runs; then the server stays up (until Ctrl-C, below).
    let mut run = Lingering(
        Command::new(env!("CARGO_BIN_EXE_patwin"))
            .args(["run", scenario.to_str().unwrap(), "--live", "--port"])
            .arg(port.to_string())
            .args(["--duration", "1", "--pace", "0", "--live-rate", "500"])
            .args(["--quiet", "--out"])
            .arg(&mcap)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let (tx, rx) = std::sync::mpsc::channel();
    let stderr = run.0.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut all = String::new();
        for line in std::io::BufReader::new(stderr).lines() {
            let line = line.unwrap();
            let _ = tx.send(line.clone());
            all += &line;
            all.push('\n');
        }
        all
    });
    let t0 = Instant::now();
    loop {
        let line = rx
            .recv_timeout(Duration::from_secs(120).saturating_sub(t0.elapsed()))
            .expect("the run never ended");
        if line.contains("live: the run has ended") {
            break;
        }
    }

    // The recording is finalized before the server lingers: its last message of each topic.
    let recorded = last_messages(&mcap);
    assert_eq!(recorded.len(), 9, "{:?}", recorded.keys());
    let rec = patwin::record::read::read_recording(&mcap, &["/joints"]).unwrap();
    let joints = rec.table("/joints").unwrap();
    let last = joints.time_ns.len() - 1;
    // The run's last tick: 10 000 ticks of 0.1 ms.
    assert_eq!(joints.time_ns[last], 1_000_000_000);
    assert_eq!(recorded["/joints"].0, 1_000_000_000);
    // The recording's last poses, within one /tf period (pvaf records /tf at 200 Hz) of the end.
    let tf_t = recorded["/tf"].0;
    assert!(
        (995_000_000..1_000_000_000).contains(&tf_t),
        "last /tf at {tf_t} ns"
    );
    let tf =
        <foxglove::schemas::FrameTransforms as foxglove::Decode>::decode(&recorded["/tf"].1[..])
            .unwrap();
    // world -> base, the arm's links, the operator and the wall.
    assert!(tf.transforms.len() >= 7, "{}", tf.transforms.len());

    // The distinct schemas of the run's channels, as the recording stores them.
    let schemas = patwin::record::summarize(&mcap)
        .unwrap()
        .topics
        .values()
        .map(|t| t.schema_name.clone())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    // ws-protocol's client as it comes (foxglove.websocket.v1), and the SDK's names, alone or
    // offered together: the newest offered is chosen.
    for (offer, chosen) in [
        (None, "foxglove.websocket.v1"),
        (Some("foxglove.sdk.v1"), "foxglove.sdk.v1"),
        (
            Some("foxglove.sdk.v1.1,foxglove.sdk.v1"),
            "foxglove.sdk.v1.1",
        ),
        (
            Some("foxglove.websocket.v1,foxglove.sdk.v1"),
            "foxglove.sdk.v1",
        ),
    ] {
        let out = dir.join(format!("late-{}.json", offer.unwrap_or("default")));
        let mut args = vec!["--all".to_string()];
        if let Some(o) = offer {
            args.extend(["--subprotocol".to_string(), o.to_string()]);
        }
        let (ok, err) = run_client(port, 1.0, &out, &args);
        assert!(ok, "{offer:?}: {err}");
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(doc["protocol"], chosen, "{offer:?}");
        // The schemas came in the connection's schema table under v1.1 only (each once: /pa
        // and /truth share theirs), inline otherwise.
        let table = doc["schemaTable"].as_u64().unwrap();
        if chosen == "foxglove.sdk.v1.1" {
            assert_eq!(table as usize, schemas, "{chosen}: schemas in the table");
        } else {
            assert_eq!(table, 0, "{chosen}");
        }
        // Every topic: one message, the recording's last, at its log time, to the byte.
        let received = doc["received"].as_object().unwrap();
        let topics: Vec<&String> = received
            .iter()
            .filter(|(_, m)| !m.as_array().unwrap().is_empty())
            .map(|(t, _)| t)
            .collect();
        assert_eq!(topics, recorded.keys().collect::<Vec<_>>(), "{chosen}");
        for (topic, (t, data)) in &recorded {
            let msgs = received[topic].as_array().unwrap();
            assert_eq!(msgs.len(), 1, "{chosen}: {topic}: {} messages", msgs.len());
            let live_t: u64 = msgs[0]["t"].as_str().unwrap().parse().unwrap();
            assert_eq!(live_t, *t, "{chosen}: {topic}'s log time");
            assert!(
                unhex(msgs[0]["hex"].as_str().unwrap()) == *data,
                "{chosen}: {topic} is not the recording's last message"
            );
        }
        // Decoded: /joints is the recording's last row, /tf its last poses.
        for field in ["position", "velocity", "torque", "current"] {
            let live = series(&doc, "/joints", field);
            assert_eq!(
                live[0].1.as_slice(),
                joints.column(field).unwrap().row(last),
                "{chosen}: /joints.{field}"
            );
        }
        let live_tf = received["/tf"][0]["msg"]["transforms"].as_array().unwrap();
        assert_eq!(live_tf.len(), tf.transforms.len(), "{chosen}");
        for (l, r) in live_tf.iter().zip(&tf.transforms) {
            assert_eq!(l["parentFrameId"], r.parent_frame_id.as_str());
            assert_eq!(l["childFrameId"], r.child_frame_id.as_str());
            let (tr, rot) = (r.translation.unwrap(), r.rotation.unwrap());
            let want = [tr.x, tr.y, tr.z, rot.x, rot.y, rot.z, rot.w];
            let got = [
                &l["translation"]["x"],
                &l["translation"]["y"],
                &l["translation"]["z"],
                &l["rotation"]["x"],
                &l["rotation"]["y"],
                &l["rotation"]["z"],
                &l["rotation"]["w"],
            ]
            .map(|v| v.as_f64().unwrap());
            assert_eq!(got, want, "{chosen}: /tf {}", r.child_frame_id);
        }
    }
    // A subprotocol the server does not speak is refused, as before.
    let (ok, err) = run_client(
        port,
        1.0,
        &dir.join("refused.json"),
        &["--subprotocol".to_string(), "foxglove.sdk.v2".to_string()],
    );
    assert!(
        !ok && err.contains("Unexpected server response: 400"),
        "{err}"
    );

    // Ctrl-C ends the linger; the exit is the run's (1 s grades nothing: exit 2).
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(run.0.id() as i32),
        nix::sys::signal::Signal::SIGINT,
    )
    .unwrap();
    let status = run.0.wait().unwrap();
    let err = reader.join().unwrap();
    assert_eq!(status.code(), Some(2), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The HTTP status and the `Sec-WebSocket-Protocol` answer of a WebSocket handshake offering
/// `offer`.
fn handshake(port: u16, offer: Option<&str>) -> (u16, Option<String>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let mut req = format!(
        "GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
    );
    if let Some(o) = offer {
        req += &format!("Sec-WebSocket-Protocol: {o}\r\n");
    }
    req += "\r\n";
    s.write_all(req.as_bytes()).unwrap();
    let mut head = Vec::new();
    let mut byte = [0u8; 1];
    while !head.ends_with(b"\r\n\r\n") && s.read(&mut byte).unwrap() == 1 {
        head.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&head);
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    let protocol = head.lines().find_map(|l| {
        l.split_once(':')
            .filter(|(k, _)| k.eq_ignore_ascii_case("sec-websocket-protocol"))
            .map(|(_, v)| v.trim().to_string())
    });
    (status, protocol)
}

/// The vendored foxglove patch (vendor/foxglove/PATCHED.md) at the handshake itself: ws-protocol's
/// subprotocol name is accepted and answered as itself, the SDK's names are preferred when
/// offered with it, and names the server does not speak are still refused.
#[test]
fn the_handshake_accepts_ws_protocols_name_and_prefers_the_sdks() {
    let server = patwin_cli::live::LiveServer::start("127.0.0.1", 0, Default::default()).unwrap();
    let port = server.port();
    for (offer, answer) in [
        (Some("foxglove.websocket.v1"), Some("foxglove.websocket.v1")),
        (Some("foxglove.sdk.v1"), Some("foxglove.sdk.v1")),
        (Some("foxglove.sdk.v1.1"), Some("foxglove.sdk.v1.1")),
        (
            Some("foxglove.websocket.v1, foxglove.sdk.v1"),
            Some("foxglove.sdk.v1"),
        ),
        (
            Some("foxglove.sdk.v1.1, foxglove.websocket.v1"),
            Some("foxglove.sdk.v1.1"),
        ),
        (Some("foxglove.websocket.v2"), None),
        (Some("foxglove.websocket"), None),
        (None, None),
    ] {
        let (status, protocol) = handshake(port, offer);
        match answer {
            Some(p) => {
                assert_eq!(status, 101, "{offer:?}");
                assert_eq!(protocol.as_deref(), Some(p), "{offer:?}");
            }
            None => assert_eq!(status, 400, "{offer:?}"),
        }
    }
    server.stop();
}

/// A user's controller that names signals (`ArmController::signals`), run in-process with the
/// live view as a sink beside the recording: the live view advertises `/signals`
/// (`patwin.ControllerSignals`), and a client that connects after the run gets its last
/// message, the recording's to the byte, decoded with the names and units declared.
#[test]
fn a_user_controller_s_signals_are_served_live() {
    use patwin::control::JointTick;
    use patwin::record::SignalSpec;
    use patwin::sim::{ArmController, ArmInput, Sim};

    /// A spring to the command with gravity compensation; it records joint 1's error and the
    /// tick.
    struct Spring {
        error: f64,
        tick: f64,
    }
    impl ArmController for Spring {
        fn step(&mut self, input: &ArmInput<'_>, currents: &mut [f64], _: &mut [JointTick]) {
            let g = input.model.gravity_torques(input.theta);
            for (j, i) in currents.iter_mut().enumerate() {
                let d = &input.joints[j].nominal;
                let c = &input.commands[j];
                *i = (g[j] + 50.0 * (c.theta_p + c.theta_a - input.theta[j]))
                    / (d.gear_ratio * d.ktn);
            }
            let c = &input.commands[0];
            self.error = c.theta_p + c.theta_a - input.theta[0];
            self.tick = input.tick as f64;
        }
        fn signals(&self) -> Vec<SignalSpec> {
            vec![SignalSpec::new("e_1", "rad"), SignalSpec::new("tick", "-")]
        }
        fn write_signals(&self, values: &mut [f64]) {
            values.copy_from_slice(&[self.error, self.tick]);
        }
    }

    npm_ci();
    let _turn = LIVE_RUN.lock().unwrap_or_else(|e| e.into_inner());
    let dir = common::temp_dir("live-signals");
    let mcap = dir.join("signals.mcap");
    let port = free_port();
    let server =
        patwin_cli::live::LiveServer::start("127.0.0.1", port, Default::default()).unwrap();
    let (seconds, ts) = (0.2, 1e-4);
    let live = server.sink(
        &patwin_cli::live::LiveOptions {
            pace: 0.0,
            ..Default::default()
        },
        ts,
        seconds,
    );
    let mut sim = Sim::from_file(&common::scenario_path("position"), Some(seconds))
        .unwrap()
        .with_controller(Spring {
            error: 0.0,
            tick: 0.0,
        })
        .with_sink(live)
        .recording(&mcap);
    sim.run();
    let summary = sim.finish();
    assert_eq!(summary.steps, 2000);

    let recorded = last_messages(&mcap);
    let (t, data) = &recorded["/signals"];
    assert_eq!(*t, 200_000_000);
    let out = dir.join("late.json");
    let (ok, err) = run_client(port, 1.0, &out, &["--all".to_string()]);
    server.stop();
    assert!(ok, "{err}");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let msgs = doc["received"]["/signals"]
        .as_array()
        .expect("a /signals topic");
    assert_eq!(msgs.len(), 1);
    assert_eq!(msgs[0]["t"].as_str().unwrap().parse::<u64>().unwrap(), *t);
    assert!(unhex(msgs[0]["hex"].as_str().unwrap()) == *data);
    let msg = &msgs[0]["msg"];
    assert_eq!(msg["name"], serde_json::json!(["e_1", "tick"]));
    assert_eq!(msg["unit"], serde_json::json!(["rad", "-"]));
    // The last tick is tick 1999 (its sample at t = 0.1999 s, logged at 0.2 s).
    assert_eq!(msg["value"][1].as_f64(), Some(1999.0));
}
