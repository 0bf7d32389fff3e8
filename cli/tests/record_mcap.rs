//! The MCAP recording contract (interfaces.md, "Recording (MCAP)"): a recording of synthetic
//! ticks read back with the `mcap` crate and with `patwin::record::read`.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use foxglove::Decode;
use foxglove::messages::{FrameTransforms, SceneUpdate};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use patwin::record::{
    CommandSample, CommandValues, ContactSample, JointsSample, PaSample, Poses, RecordError,
    Recorder, RecorderConfig, RunInfo, SceneEntity, SceneShape, TaskSample, TaskUnitsSample, Tick,
    Values, read_recording, read_series, summarize, topics,
};

const TS_NS: u64 = 100_000; // 10 kHz
const JOINTS: [&str; 6] = [
    "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6",
];
const CONTROLLED: [&str; 2] = ["joint_1", "joint_3"];
const LINKS: [&str; 8] = [
    "base_link",
    "link_1",
    "link_2",
    "link_3",
    "link_4",
    "link_5",
    "link_6",
    "tool0",
];

fn out_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("record_mcap")
        .join(format!("{name}.mcap"))
}

fn urdf() -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"synthetic\">\n");
    for link in LINKS {
        s += &format!(
            "  <link name=\"{link}\"><visual><geometry><box size=\"0.05 0.05 0.1\"/></geometry></visual></link>\n"
        );
    }
    for (i, joint) in JOINTS.iter().enumerate() {
        s += &format!(
            "  <joint name=\"{joint}\" type=\"revolute\"><parent link=\"{}\"/><child link=\"{}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"3\"/></joint>\n",
            LINKS[i],
            LINKS[i + 1]
        );
    }
    s += "  <joint name=\"flange\" type=\"fixed\"><parent link=\"link_6\"/><child link=\"tool0\"/></joint>\n</robot>\n";
    s
}

fn scene(operator_x: f64) -> Vec<SceneEntity> {
    vec![
        SceneEntity {
            id: "wall".into(),
            frame_id: "wall".into(),
            pose: Isometry3::identity(),
            shape: SceneShape::Cube {
                size: [0.02, 0.5, 0.5],
            },
            rgba: [0.6, 0.6, 0.7, 0.8],
        },
        SceneEntity {
            id: "operator".into(),
            frame_id: "operator".into(),
            pose: Isometry3::translation(operator_x, 0.0, 0.0),
            shape: SceneShape::Sphere { diameter: 0.08 },
            rgba: [0.9, 0.7, 0.5, 1.0],
        },
    ]
}

fn config(name: &str, capacity: usize) -> RecorderConfig {
    RecorderConfig {
        path: out_path(name),
        run: RunInfo {
            urdf_text: urdf(),
            scenario_json: r#"{"name":"synthetic","duration_s":2.0}"#.into(),
            joint_names: JOINTS.map(String::from).to_vec(),
            controlled_joints: CONTROLLED.map(String::from).to_vec(),
            link_names: LINKS.map(String::from).to_vec(),
            base_frame: "base_link".into(),
            scene: scene(0.5),
            contact_links: LINKS.map(String::from).to_vec(),
            task_axes: vec!["arc".into()],
            arc_radius_m: Some(0.375),
            has_operator: true,
            has_wall: true,
            signals: Vec::new(),
            record_every: 1,
        },
        channel_capacity: capacity,
    }
}

/// A distinct, exactly representable-in-f64 value per (tick, signal, element).
fn value(i: u64, signal: usize, j: usize) -> f64 {
    let t = i as f64 * 1e-4;
    (t * (signal as f64 + 1.0) + j as f64).sin() * (10.0 + signal as f64)
}

fn arr3(i: u64, signal: usize) -> [f64; 3] {
    [
        value(i, signal, 0),
        value(i, signal, 1),
        value(i, signal, 2),
    ]
}

fn arr(i: u64, signal: usize, n: usize) -> Values {
    (0..n).map(|j| value(i, signal, j)).collect()
}

fn link_pose(i: u64, k: usize) -> Isometry3<f64> {
    let t = i as f64 * 1e-4;
    Isometry3::from_parts(
        Translation3::new(0.01 * k as f64, 0.02 * t, 0.1 * k as f64),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3 * k as f64 * t),
    )
}

fn tick(i: u64, tf_every: u64) -> Tick {
    let nj = JOINTS.len();
    let nc = CONTROLLED.len();
    Tick {
        signals: Default::default(),
        topics: Default::default(),
        time_ns: i * TS_NS,
        joints: JointsSample {
            position: arr(i, 0, nj),
            velocity: arr(i, 1, nj),
            velocity_measured: arr(i, 2, nj),
            torque: arr(i, 3, nj),
            current: arr(i, 4, nj),
        },
        pa: PaSample {
            position: arr(i, 5, nc),
            position_periodic: arr(i, 6, nc),
            position_aperiodic: arr(i, 7, nc),
            velocity: arr(i, 8, nc),
            velocity_periodic: arr(i, 9, nc),
            velocity_aperiodic: arr(i, 10, nc),
            force: arr(i, 11, nc),
            force_periodic: arr(i, 12, nc),
            force_aperiodic: arr(i, 13, nc),
        },
        truth: PaSample {
            position: arr(i, 25, nc),
            position_periodic: arr(i, 26, nc),
            position_aperiodic: arr(i, 27, nc),
            velocity: arr(i, 28, nc),
            velocity_periodic: arr(i, 29, nc),
            velocity_aperiodic: arr(i, 30, nc),
            force: arr(i, 31, nc),
            force_periodic: arr(i, 32, nc),
            force_aperiodic: arr(i, 33, nc),
        },
        command: CommandSample {
            mode: if i < 10_000 { "position" } else { "pvaf" },
            values: CommandValues {
                position_periodic: arr(i, 14, nc),
                position_aperiodic: arr(i, 15, nc),
                velocity_periodic: arr(i, 16, nc),
                velocity_aperiodic: arr(i, 17, nc),
                force_periodic: arr(i, 18, nc),
                force_aperiodic: arr(i, 19, nc),
            },
            rho: 3.0 + value(i, 20, 0),
        },
        task_units: TaskUnitsSample {
            pa: PaSample {
                position: arr(i, 40, 1),
                position_periodic: arr(i, 41, 1),
                position_aperiodic: arr(i, 42, 1),
                velocity: arr(i, 43, 1),
                velocity_periodic: arr(i, 44, 1),
                velocity_aperiodic: arr(i, 45, 1),
                force: arr(i, 46, 1),
                force_periodic: arr(i, 47, 1),
                force_aperiodic: arr(i, 48, 1),
            },
            truth: PaSample {
                position: arr(i, 50, 1),
                position_periodic: arr(i, 51, 1),
                position_aperiodic: arr(i, 52, 1),
                velocity: arr(i, 53, 1),
                velocity_periodic: arr(i, 54, 1),
                velocity_aperiodic: arr(i, 55, 1),
                force: arr(i, 56, 1),
                force_periodic: arr(i, 57, 1),
                force_aperiodic: arr(i, 58, 1),
            },
            command: CommandValues {
                position_periodic: arr(i, 60, 1),
                position_aperiodic: arr(i, 61, 1),
                velocity_periodic: arr(i, 62, 1),
                velocity_aperiodic: arr(i, 63, 1),
                force_periodic: arr(i, 64, 1),
                force_aperiodic: arr(i, 65, 1),
            },
        },
        task: TaskSample {
            tool_position: [value(i, 21, 0), value(i, 21, 1), value(i, 21, 2)],
            tool_position_command: [value(i, 22, 0), value(i, 22, 1), value(i, 22, 2)],
            tool_displacement: [value(i, 27, 0), value(i, 27, 1), value(i, 27, 2)],
            tool_displacement_command: [value(i, 28, 0), value(i, 28, 1), value(i, 28, 2)],
        },
        contact: ContactSample {
            wall_force: value(i, 23, 0).abs(),
            operator_force: value(i, 24, 0).abs(),
            protective_stop: i >= 15_000,
            // The wall on the probe (tool0) from tick 100, the operator on link 3 from tick
            // 12 000; none before.
            wall_at: (i >= 100).then(|| (arr3(i, 25), 7)),
            operator_at: (i >= 12_000).then(|| (arr3(i, 26), 3)),
            ..Default::default()
        },
        poses: i.is_multiple_of(tf_every).then(|| Poses {
            links: (0..LINKS.len()).map(|k| link_pose(i, k)).collect(),
            operator: Isometry3::translation(0.5, 0.1 * i as f64 * 1e-4, 0.3),
            wall: Isometry3::translation(0.6, 0.0, 0.3),
        }),
    }
}

const TICKS: u64 = 20_000; // 2 s at 10 kHz
const TF_EVERY: u64 = 10; // /tf at 1 kHz

#[test]
fn two_seconds_at_10_khz_read_back_with_the_mcap_crate() {
    let cfg = config("full", 256);
    let path = cfg.path.clone();
    let mut rec = Recorder::start(cfg).unwrap();
    for i in 0..TICKS {
        if i == 12_000 {
            rec.update_scene(i * TS_NS, scene(0.4)).unwrap();
            // Unchanged: not published again.
            rec.update_scene(i * TS_NS, scene(0.4)).unwrap();
        }
        rec.push(tick(i, TF_EVERY)).unwrap();
    }
    let stats = rec.finish().unwrap();
    let n_tf = TICKS / TF_EVERY;
    assert_eq!(stats.ticks, TICKS);
    assert_eq!(stats.messages, 6 * TICKS + n_tf + 1 + 2);
    assert_eq!(stats.path, path);
    assert_eq!(stats.bytes, std::fs::metadata(&path).unwrap().len());

    // Summary via patwin's reader.
    let summary = summarize(&path).unwrap();
    assert!(summary.finalized);
    let expected: BTreeMap<&str, (u64, &str)> = [
        (topics::JOINTS, (TICKS, "patwin.Joints")),
        (topics::PA, (TICKS, "patwin.Pa")),
        (topics::TRUTH, (TICKS, "patwin.Pa")),
        (topics::COMMAND, (TICKS, "patwin.Command")),
        (topics::TASK, (TICKS, "patwin.Task")),
        (topics::CONTACT, (TICKS, "patwin.Contact")),
        (topics::TF, (n_tf, "foxglove.FrameTransforms")),
        (topics::ROBOT_DESCRIPTION, (1, "std_msgs/String")),
        (topics::SCENE, (2, "foxglove.SceneUpdate")),
    ]
    .into_iter()
    .collect();
    assert_eq!(summary.topics.len(), expected.len());
    for (topic, (count, schema)) in &expected {
        let t = &summary.topics[*topic];
        assert_eq!(t.message_count, *count, "{topic}");
        assert_eq!(t.schema_name, *schema, "{topic}");
    }
    assert_eq!(summary.first_log_time_ns, Some(0));
    assert_eq!(summary.last_log_time_ns, Some((TICKS - 1) * TS_NS));
    assert!(summary.metadata.contains(&"scenario".to_string()));
    assert!(summary.metadata.contains(&"patwin".to_string()));

    // The same with the mcap crate alone.
    let bytes = std::fs::read(&path).unwrap();
    let mcap_summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("summary section");
    let st = mcap_summary.stats.as_ref().expect("statistics");
    assert_eq!(st.message_count, stats.messages);
    assert!(!mcap_summary.chunk_indexes.is_empty());
    assert!(
        mcap_summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd")
    );
    let meta: BTreeMap<String, BTreeMap<String, String>> = mcap_summary
        .metadata_indexes
        .iter()
        .map(|idx| {
            let m = mcap::read::metadata(&bytes, idx).unwrap();
            (m.name, m.metadata)
        })
        .collect();
    assert_eq!(
        meta["scenario"]["json"],
        r#"{"name":"synthetic","duration_s":2.0}"#
    );
    assert_eq!(meta["patwin"]["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(meta["task_space"]["axes"], "arc");
    assert_eq!(meta["task_space"]["arc_radius_m"], "0.375");

    let mut last = 0;
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut tf_checked = false;
    let mut scenes = Vec::new();
    let mut urdf_text = None;
    for msg in mcap::MessageStream::new(&bytes).unwrap() {
        let msg = msg.unwrap();
        assert!(
            msg.log_time >= last,
            "log time goes back at {}",
            msg.log_time
        );
        assert_eq!(msg.log_time, msg.publish_time);
        last = msg.log_time;
        *counts.entry(msg.channel.topic.clone()).or_default() += 1;
        match msg.channel.topic.as_str() {
            "/tf" if msg.log_time == 500 * TS_NS => {
                let tf = FrameTransforms::decode(&msg.data[..]).unwrap();
                let pairs: Vec<(&str, &str)> = tf
                    .transforms
                    .iter()
                    .map(|t| (t.parent_frame_id.as_str(), t.child_frame_id.as_str()))
                    .collect();
                let mut want = vec![("world", "base_link")];
                want.extend(LINKS.windows(2).map(|w| (w[0], w[1])));
                want.extend([("world", "operator"), ("world", "wall")]);
                assert_eq!(pairs, want);
                // Composing the chain gives back the world pose of the last link.
                let mut world = Isometry3::identity();
                for t in &tf.transforms[..LINKS.len()] {
                    let p = t.translation.unwrap();
                    let q = t.rotation.unwrap();
                    world *= Isometry3::from_parts(
                        Translation3::new(p.x, p.y, p.z),
                        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                            q.w, q.x, q.y, q.z,
                        )),
                    );
                }
                let want = link_pose(500, LINKS.len() - 1);
                assert!((world.translation.vector - want.translation.vector).norm() < 1e-12);
                assert!(world.rotation.angle_to(&want.rotation) < 1e-12);
                assert_eq!(
                    tf.transforms[0].timestamp.unwrap().total_nanos(),
                    500 * TS_NS
                );
                tf_checked = true;
            }
            "/scene" => scenes.push((msg.log_time, SceneUpdate::decode(&msg.data[..]).unwrap())),
            "/robot_description" => {
                assert_eq!(msg.log_time, 0);
                assert_eq!(msg.channel.message_encoding, "ros1");
                let len = u32::from_le_bytes(msg.data[..4].try_into().unwrap()) as usize;
                urdf_text = Some(String::from_utf8(msg.data[4..4 + len].to_vec()).unwrap());
            }
            _ => {}
        }
    }
    assert!(tf_checked);
    for (topic, (count, _)) in &expected {
        assert_eq!(counts[*topic], *count, "{topic}");
    }
    assert_eq!(urdf_text.as_deref(), Some(urdf().as_str()));
    assert_eq!(scenes.len(), 2);
    assert_eq!(scenes[0].0, 0);
    assert_eq!(scenes[1].0, 12_000 * TS_NS);
    let ids: Vec<&str> = scenes[0].1.entities.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["wall", "operator"]);
    assert_eq!(scenes[0].1.entities[0].cubes.len(), 1);
    assert_eq!(scenes[0].1.entities[1].spheres.len(), 1);
    let moved = scenes[1].1.entities[1].spheres[0]
        .pose
        .unwrap()
        .position
        .unwrap();
    assert_eq!(moved.x, 0.4);

    // Field values round-trip through patwin's decoder.
    let recording = read_recording(&path, &[]).unwrap();
    assert_eq!(
        recording.robot_description.as_deref(),
        Some(urdf().as_str())
    );
    assert!(recording.scenario_json().unwrap().contains("synthetic"));
    let pa = recording.table(topics::PA).unwrap();
    assert_eq!(pa.len(), TICKS as usize);
    assert_eq!(pa.labels["joint"], CONTROLLED);
    for (signal, field) in [
        "position",
        "position_periodic",
        "position_aperiodic",
        "velocity",
        "velocity_periodic",
        "velocity_aperiodic",
        "force",
        "force_periodic",
        "force_aperiodic",
    ]
    .iter()
    .enumerate()
    {
        let col = pa.column(field).unwrap();
        assert_eq!(col.width, CONTROLLED.len());
        for i in [0, 1, 1234, TICKS - 1] {
            assert_eq!(
                col.row(i as usize),
                &arr(i, 5 + signal, 2)[..],
                "{field} at {i}"
            );
        }
    }
    let joints = recording.table(topics::JOINTS).unwrap();
    assert_eq!(joints.labels["name"], JOINTS);
    assert_eq!(
        joints.column("current").unwrap().row(777),
        arr(777, 4, 6).as_slice()
    );
    let command = recording.table(topics::COMMAND).unwrap();
    assert_eq!(command.text["mode"].get(9_999), "position");
    assert_eq!(command.text["mode"].get(10_000), "pvaf");
    assert_eq!(
        command.column("rho").unwrap().values[42],
        3.0 + value(42, 20, 0)
    );
    // The task-unit fields: one axis, named; the commands carry the joint names.
    assert_eq!(pa.labels["task_axis"], ["arc"]);
    for (signal, field) in [
        "task_position",
        "task_position_periodic",
        "task_position_aperiodic",
        "task_velocity",
        "task_velocity_periodic",
        "task_velocity_aperiodic",
        "task_force",
        "task_force_periodic",
        "task_force_aperiodic",
    ]
    .iter()
    .enumerate()
    {
        let col = pa.column(field).unwrap();
        assert_eq!(col.width, 1, "{field}");
        assert_eq!(col.values[1234], value(1234, 40 + signal, 0), "{field}");
    }
    let truth = recording.table(topics::TRUTH).unwrap();
    assert_eq!(truth.labels["task_axis"], ["arc"]);
    assert_eq!(
        truth.column("task_force_aperiodic").unwrap().values[7],
        value(7, 58, 0)
    );
    let command = recording.table(topics::COMMAND).unwrap();
    assert_eq!(command.labels["joint"], CONTROLLED);
    assert_eq!(command.labels["task_axis"], ["arc"]);
    for (signal, field) in [
        "task_position_periodic",
        "task_position_aperiodic",
        "task_velocity_periodic",
        "task_velocity_aperiodic",
        "task_force_periodic",
        "task_force_aperiodic",
    ]
    .iter()
    .enumerate()
    {
        assert_eq!(
            command.column(field).unwrap().values[99],
            value(99, 60 + signal, 0),
            "{field}"
        );
    }
    let task = recording.table(topics::TASK).unwrap();
    assert_eq!(task.text["frame_id"].get(3), "world");
    assert_eq!(
        task.column("tool_displacement").unwrap().row(5),
        [value(5, 27, 0), value(5, 27, 1), value(5, 27, 2)]
    );
    assert_eq!(
        task.column("tool_displacement_command").unwrap().row(5),
        [value(5, 28, 0), value(5, 28, 1), value(5, 28, 2)]
    );
    assert_eq!(task.column("tool_position_command").unwrap().width, 3);
    assert_eq!(
        task.column("tool_position").unwrap().row(5),
        [value(5, 21, 0), value(5, 21, 1), value(5, 21, 2)]
    );
    let contact = recording.table(topics::CONTACT).unwrap();
    let stop = contact.column("protective_stop").unwrap();
    assert_eq!((stop.values[14_999], stop.values[15_000]), (0.0, 1.0));
    assert_eq!(
        contact.column("wall_force").unwrap().values[3],
        value(3, 23, 0).abs()
    );
    // Where the contacts are: the point (NaN without contact) and the link by name.
    let (wall_point, wall_link) = (&contact.columns["wall_point"], &contact.text["wall_link"]);
    assert!(wall_point.row(99).iter().all(|x| x.is_nan()));
    assert_eq!(wall_link.get(99), "");
    assert_eq!(wall_point.row(100), arr3(100, 25).as_slice());
    assert_eq!(wall_link.get(100), "tool0");
    let (op_point, op_link) = (
        &contact.columns["operator_point"],
        &contact.text["operator_link"],
    );
    assert_eq!(op_link.get(11_999), "");
    assert_eq!(op_link.get(12_000), "link_3");
    assert_eq!(op_point.row(19_999), arr3(19_999, 26).as_slice());
    assert!(pa.time_ns.windows(2).all(|w| w[1] - w[0] == TS_NS));

    let series = read_series(&path, topics::PA, "force_periodic").unwrap();
    assert_eq!(series.len(), TICKS as usize);
    assert_eq!(series[100], (100 * TS_NS, arr(100, 12, 2).to_vec()));
    let err = read_series(&path, topics::PA, "nope")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("nope") && err.contains("force_periodic"),
        "{err}"
    );
}

#[test]
fn dropped_recorder_still_finalizes() {
    let cfg = config("dropped", 64);
    let path = cfg.path.clone();
    {
        let mut rec = Recorder::start(cfg).unwrap();
        for i in 0..3_000 {
            rec.push(tick(i, TF_EVERY)).unwrap();
        }
        // No finish: Drop finalizes.
    }
    let summary = summarize(&path).unwrap();
    assert!(summary.finalized);
    assert_eq!(summary.count(topics::PA), 3_000);
    assert_eq!(summary.count(topics::TF), 300);
    assert_eq!(
        read_recording(&path, &[]).unwrap().tables[topics::JOINTS].len(),
        3_000
    );
}

#[test]
fn panicking_run_still_finalizes() {
    let cfg = config("panicked", 64);
    let path = cfg.path.clone();
    let result = std::panic::catch_unwind(move || {
        let mut rec = Recorder::start(cfg).unwrap();
        for i in 0..2_500 {
            rec.push(tick(i, TF_EVERY)).unwrap();
        }
        panic!("simulation diverged");
    });
    assert!(result.is_err());
    let summary = summarize(&path).unwrap();
    assert!(summary.finalized);
    assert_eq!(summary.count(topics::CONTACT), 2_500);
}

#[test]
fn a_full_channel_waits_and_drops_nothing() {
    let cfg = config("backpressure", 1);
    let path = cfg.path.clone();
    let mut rec = Recorder::start(cfg).unwrap();
    for i in 0..5_000 {
        rec.push(tick(i, 1)).unwrap();
    }
    let stats = rec.finish().unwrap();
    assert!(stats.waits > 0, "capacity 1 never waited");
    let summary = summarize(&path).unwrap();
    for topic in topics::EVERY_TICK {
        assert_eq!(summary.count(topic), 5_000, "{topic}");
    }
    assert_eq!(summary.count(topics::TF), 5_000);
}

#[test]
fn an_unwritable_path_is_an_error_naming_it() {
    let blocker = out_path("blocker");
    std::fs::create_dir_all(blocker.parent().unwrap()).unwrap();
    std::fs::write(&blocker, "a file, not a directory").unwrap();
    let mut cfg = config("unused", 8);
    cfg.path = blocker.join("sub").join("run.mcap");
    let err = Recorder::start(cfg).err().expect("must fail");
    assert!(matches!(err, RecordError::Create { .. }));
    assert!(
        err.to_string().contains(&*blocker.to_string_lossy()),
        "{err}"
    );
}

/// A 64 kB tmpfs of the test's own, unmounted when dropped: a real full disk. Mounting needs
/// root (CI runs as root); as another user the tests fall back to /dev/full.
struct TinyFs(PathBuf);

impl TinyFs {
    fn mount(tag: &str) -> Result<TinyFs, String> {
        let dir = std::env::temp_dir().join(format!("patwin-tinyfs-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let out = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(&dir)
            .output()
            .map_err(|e| format!("mount: {e}"))?;
        if !out.status.success() {
            let _ = std::fs::remove_dir(&dir);
            return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
        }
        Ok(TinyFs(dir))
    }
}

impl Drop for TinyFs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

/// Whether this process runs as root (the tmpfs can then be mounted, and must be).
fn is_root() -> bool {
    nix::unistd::Uid::effective().is_root()
}

/// Pushes ticks into a recording at `path` until the disk refuses: the error (from start, a
/// push or finish), which must name the file and say the disk is full.
fn fill(path: &Path) -> String {
    let mut cfg = config("unused", 8);
    cfg.path = path.to_path_buf();
    let err = match Recorder::start(cfg) {
        Err(e) => e,
        Ok(mut rec) => {
            let mut err = None;
            for i in 0..50_000 {
                if let Err(e) = rec.push(tick(i, TF_EVERY)) {
                    err = Some(e);
                    break;
                }
            }
            match err {
                Some(e) => {
                    // Later calls keep failing, and finish reports it too.
                    assert!(rec.push(tick(60_000, TF_EVERY)).is_err());
                    assert!(rec.finish().is_err());
                    e
                }
                None => rec.finish().expect_err("50 000 ticks cannot fit in 64 kB"),
            }
        }
    };
    err.to_string()
}

/// A recording onto a full disk fails with an error naming the file and the cause: on a 64 kB
/// tmpfs that the test mounts (as root), else on /dev/full (which fails every write with
/// ENOSPC).
#[test]
fn a_write_failure_comes_back_as_an_error() {
    let (tiny, path) = match TinyFs::mount("record") {
        Ok(fs) => {
            let p = fs.0.join("full.mcap");
            (Some(fs), p)
        }
        Err(why) => {
            assert!(!is_root(), "as root the tmpfs must mount: {why}");
            assert!(
                Path::new("/dev/full").exists(),
                "neither a tmpfs ({why}) nor /dev/full for a full disk"
            );
            eprintln!("not root ({why}): /dev/full instead of a tmpfs");
            (None, PathBuf::from("/dev/full"))
        }
    };
    let text = fill(&path);
    assert!(text.contains(&path.display().to_string()), "{text}");
    assert!(text.to_lowercase().contains("space"), "{text}");
    drop(tiny);
}

/// The command line on the full tmpfs: a run whose recording cannot fit is refused before it
/// starts, in one line naming the file, the size it needs and the space there is.
#[test]
fn a_run_onto_a_full_disk_is_refused_before_it_starts() {
    let fs = match TinyFs::mount("cli") {
        Ok(fs) => fs,
        Err(why) => {
            assert!(!is_root(), "as root the tmpfs must mount: {why}");
            eprintln!("not root ({why}): no tmpfs to fill, nothing to test");
            return;
        }
    };
    let out = fs.0.join("pvaf.mcap");
    let (code, stderr) = common::patwin(&[
        "run",
        common::scenario_path("pvaf").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "0.5",
        "--quiet",
    ]);
    assert_eq!(code, Some(1), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("no error in {stderr}"));
    assert!(
        line.contains("pvaf.mcap: the recording would take about 5.2 MB (5000 recorded ticks")
            && line.contains("kB free"),
        "{line}"
    );
    assert!(!out.exists(), "a file was left: {}", out.display());
}

#[test]
fn bad_ticks_are_refused() {
    let cfg = config("bad_ticks", 8);
    let mut rec = Recorder::start(cfg).unwrap();
    rec.push(tick(10, 1)).unwrap();
    let err = rec.push(tick(9, 1)).unwrap_err().to_string();
    assert!(err.contains("before"), "{err}");
    let mut t = tick(11, 1);
    t.pa.force.pop();
    let err = rec.push(t).unwrap_err().to_string();
    assert!(err.contains("pa.force has 1 values, expected 2"), "{err}");
    let mut t = tick(12, 1);
    t.poses.as_mut().unwrap().links.pop();
    assert!(rec.push(t).is_err());
    let mut t = tick(12, 1);
    t.contact.operator_at = Some(([0.0; 3], LINKS.len() as u16));
    let err = rec.push(t).unwrap_err().to_string();
    assert!(err.contains("contact.operator_at names link 8"), "{err}");
    rec.push(tick(13, 1)).unwrap();
    assert_eq!(rec.finish().unwrap().ticks, 2);
}

#[test]
fn foreign_truncated_and_text_files_are_clear_errors() {
    let dir = out_path("x").parent().unwrap().to_path_buf();
    std::fs::create_dir_all(&dir).unwrap();

    let text = dir.join("notes.mcap");
    std::fs::write(&text, "this is not an MCAP file\n").unwrap();
    let err = summarize(&text).unwrap_err().to_string();
    assert!(
        err.contains("not an MCAP file") && err.contains("notes.mcap"),
        "{err}"
    );
    assert!(read_recording(&text, &[]).is_err());
    let empty = dir.join("empty.mcap");
    std::fs::write(&empty, "").unwrap();
    assert!(summarize(&empty).is_err());
    assert!(summarize(dir.join("missing.mcap")).is_err());

    // A finished recording cut in half (a killed process).
    let cfg = config("to_truncate", 64);
    let path = cfg.path.clone();
    let mut rec = Recorder::start(cfg).unwrap();
    for i in 0..4_000 {
        rec.push(tick(i, TF_EVERY)).unwrap();
    }
    rec.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    for cut in [bytes.len() / 2, bytes.len() - 3, 20] {
        let truncated = dir.join("truncated.mcap");
        std::fs::write(&truncated, &bytes[..cut]).unwrap();
        let err = summarize(&truncated).unwrap_err().to_string();
        assert!(
            err.contains("truncated") && err.contains("truncated.mcap"),
            "{err}"
        );
        assert!(read_recording(&truncated, &[]).is_err());
    }

    // A valid MCAP from someone else: summarizes, but is not a patwin recording.
    let foreign = dir.join("foreign.mcap");
    common::write_foreign_mcap(&foreign);
    let summary = summarize(&foreign).unwrap();
    assert!(summary.finalized);
    assert_eq!(summary.count("/foo"), 10);
    let err = read_recording(&foreign, &[]).unwrap_err().to_string();
    assert!(
        err.contains("/joints") && err.contains("foreign.mcap"),
        "{err}"
    );
    assert!(read_series(&foreign, "/foo", "x").is_err());
}

#[test]
fn recorders_in_parallel_write_independent_files() {
    let handles: Vec<_> = (0..3)
        .map(|k| {
            std::thread::spawn(move || {
                let cfg = config(&format!("parallel_{k}"), 32);
                let path = cfg.path.clone();
                let mut rec = Recorder::start(cfg).unwrap();
                for i in 0..(1_000 * (k + 1)) {
                    rec.push(tick(i, TF_EVERY)).unwrap();
                }
                rec.finish().unwrap();
                (k, path)
            })
        })
        .collect();
    for h in handles {
        let (k, path) = h.join().unwrap();
        assert_eq!(summarize(&path).unwrap().count(topics::PA), 1_000 * (k + 1));
    }
}

/// Every field of the custom schemas stored in a recording carries a comment that starts with
/// its unit, so a Foxglove user (or any protobuf tool) reading the file knows what the numbers
/// are.
#[test]
fn the_stored_schemas_name_each_fields_unit() {
    use prost::Message;
    let cfg = config("units", 16);
    let path = cfg.path.clone();
    let mut rec = Recorder::start(cfg).unwrap();
    rec.push(tick(0, 1)).unwrap();
    rec.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let units = ["-", "rad", "rad/s", "N m", "A", "mm", "mm/s", "N", "m"];
    let mut checked = 0;
    for schema in summary.schemas.values() {
        if !schema.name.starts_with("patwin.") {
            continue;
        }
        let set = foxglove::prost_types::FileDescriptorSet::decode(&schema.data[..]).unwrap();
        let file = &set.file[0];
        let message = &file.message_type[0];
        let locations = &file.source_code_info.as_ref().unwrap().location;
        for (i, field) in message.field.iter().enumerate() {
            let comment = locations
                .iter()
                .find(|l| l.path == [4, 0, 2, i as i32])
                .and_then(|l| l.trailing_comments.as_deref())
                .unwrap_or_else(|| panic!("{}.{} has no comment", schema.name, field.name()));
            let unit = comment.trim().split(';').next().unwrap();
            assert!(
                units.contains(&unit),
                "{}.{}: comment {comment:?} does not start with a unit",
                schema.name,
                field.name()
            );
            checked += 1;
        }
    }
    // Joints 6, Pa 20 (/pa and /truth share it), Command 16, Task 5, Contact 17.
    assert_eq!(checked, 6 + 20 + 16 + 5 + 17);
}
