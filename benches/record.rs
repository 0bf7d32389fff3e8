//! Cost of recording one 10 kHz tick, and the size of a recording.
//!
//! `cargo bench --bench record` (add a filter such as `-- prints` to get only the printed lines).
//! Criterion measures, per configuration (6 joints, 2 or 6 controlled):
//! - `push_per_tick`: what the simulation thread pays per tick (the channel hand-over; the channel
//!   is large enough that it never waits),
//! - `throughput_per_tick`: wall time per tick from the first push to a finalized file, bounded by
//!   the recorder thread's encode + zstd work (on the other core; it must stay below the
//!   simulation's own tick time for the loop never to wait).
//!
//! It also prints the recorder thread's CPU time per tick (process CPU minus the pushing thread,
//! so other load on the machine does not inflate it) and MiB per simulated minute, for synthetic
//! signals with full-precision f64 mantissas (they compress about as badly as the twin's).

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use patwin::record::{
    CommandSample, CommandValues, ContactRecord, ContactSample, JointsSample, PaSample, Poses,
    Recorder, RecorderConfig, RunInfo, SceneEntity, SceneShape, TaskSample, TaskUnitsSample, Tick,
    Values,
};

const TS_NS: u64 = 100_000;
const N_JOINTS: usize = 6;
const N_LINKS: usize = 8;

fn out(name: &str) -> PathBuf {
    std::env::temp_dir()
        .join("patwin-bench-record")
        .join(format!("{name}.mcap"))
}

fn config(name: &str, controlled: usize, capacity: usize) -> RecorderConfig {
    RecorderConfig {
        path: out(name),
        run: RunInfo {
            urdf_text: "<robot name=\"bench\"/>".into(),
            scenario_json: "{}".into(),
            joint_names: (1..=N_JOINTS).map(|j| format!("joint_{j}")).collect(),
            controlled_joints: (1..=controlled).map(|j| format!("joint_{j}")).collect(),
            link_names: std::iter::once("base_link".to_string())
                .chain((1..N_LINKS).map(|k| format!("link_{k}")))
                .collect(),
            base_frame: "base_link".into(),
            scene: vec![SceneEntity {
                id: "wall".into(),
                frame_id: "wall".into(),
                pose: Isometry3::identity(),
                shape: SceneShape::Cube {
                    size: [0.02, 0.5, 0.5],
                },
                rgba: [0.5, 0.5, 0.5, 1.0],
            }],
            contact_links: std::iter::once("base_link".to_string())
                .chain((1..N_LINKS).map(|k| format!("link_{k}")))
                .chain(["flange".to_string(), "tool0".to_string()])
                .collect(),
            task_axes: vec!["arc".into()],
            arc_radius_m: Some(0.4),
            has_operator: false,
            has_wall: true,
            signals: Vec::new(),
            record_every: 1,
        },
        channel_capacity: capacity,
    }
}

/// Smooth signals with full-precision mantissas and a little noise, like a simulation's.
fn tick(i: u64, controlled: usize) -> Tick {
    let t = i as f64 * 1e-4;
    let s = |k: usize, j: usize| {
        let x = (t * (0.5 + k as f64 * 0.37) + j as f64 * 0.7).sin() * (1.0 + k as f64);
        x + 1e-7 * ((i as f64 * 12.9898 + (k * 7 + j) as f64 * 78.233).sin() * 43758.5453).fract()
    };
    let a = |k: usize, n: usize| (0..n).map(|j| s(k, j)).collect::<Values>();
    let c = controlled;
    Tick {
        signals: Default::default(),
        topics: Default::default(),
        time_ns: i * TS_NS,
        joints: JointsSample {
            position: a(0, N_JOINTS),
            velocity: a(1, N_JOINTS),
            velocity_measured: a(2, N_JOINTS),
            torque: a(3, N_JOINTS),
            current: a(4, N_JOINTS),
        },
        pa: PaSample {
            position: a(5, c),
            position_periodic: a(6, c),
            position_aperiodic: a(7, c),
            velocity: a(8, c),
            velocity_periodic: a(9, c),
            velocity_aperiodic: a(10, c),
            force: a(11, c),
            force_periodic: a(12, c),
            force_aperiodic: a(13, c),
        },
        truth: PaSample {
            position: a(25, c),
            position_periodic: a(26, c),
            position_aperiodic: a(27, c),
            velocity: a(28, c),
            velocity_periodic: a(29, c),
            velocity_aperiodic: a(30, c),
            force: a(31, c),
            force_periodic: a(32, c),
            force_aperiodic: a(33, c),
        },
        command: CommandSample {
            mode: "pvaf",
            values: CommandValues {
                position_periodic: a(14, c),
                position_aperiodic: Values::from_elem(0.0, c),
                velocity_periodic: Values::from_elem(0.0, c),
                velocity_aperiodic: a(17, c),
                force_periodic: Values::from_elem(0.0, c),
                force_aperiodic: a(19, c),
            },
            rho: 3.0,
        },
        task_units: TaskUnitsSample {
            pa: PaSample {
                position: a(34, 1),
                position_periodic: a(35, 1),
                position_aperiodic: a(36, 1),
                velocity: a(37, 1),
                velocity_periodic: a(38, 1),
                velocity_aperiodic: a(39, 1),
                force: a(40, 1),
                force_periodic: a(41, 1),
                force_aperiodic: a(42, 1),
            },
            truth: PaSample {
                position: a(43, 1),
                position_periodic: a(44, 1),
                position_aperiodic: a(45, 1),
                velocity: a(46, 1),
                velocity_periodic: a(47, 1),
                velocity_aperiodic: a(48, 1),
                force: a(49, 1),
                force_periodic: a(50, 1),
                force_aperiodic: a(51, 1),
            },
            command: CommandValues {
                position_periodic: a(52, 1),
                position_aperiodic: Values::from_elem(0.0, 1),
                velocity_periodic: Values::from_elem(0.0, 1),
                velocity_aperiodic: a(53, 1),
                force_periodic: Values::from_elem(0.0, 1),
                force_aperiodic: a(54, 1),
            },
        },
        task: TaskSample {
            tool_position: [s(20, 0), s(20, 1), s(20, 2)],
            tool_position_command: [s(21, 0), s(21, 1), s(21, 2)],
            tool_displacement: [s(55, 0), s(55, 1), s(55, 2)],
            tool_displacement_command: [s(56, 0), s(56, 1), s(56, 2)],
        },
        contact: ContactSample {
            wall_force: s(22, 0).abs(),
            operator_force: 0.0,
            protective_stop: false,
            wall_at: Some(([s(23, 0), s(23, 1), s(23, 2)], 7)),
            operator_at: None,
            wall_force_vector: [0.0, s(22, 0).abs(), 0.0],
            operator_force_vector: [0.0; 3],
            wall_force_sensed: s(22, 0).abs(),
            operator_force_sensed: 0.0,
            // One wall contact on the probe, as in pvaf.
            contacts: vec![ContactRecord {
                body: "wall",
                link: 7,
                point: [s(23, 0), s(23, 1), s(23, 2)],
                normal: [0.0, -1.0, 0.0],
                force: [0.0, s(22, 0).abs(), 0.0],
                depth: s(22, 0).abs() * 1e-6,
            }],
        },
        poses: i.is_multiple_of(10).then(|| Poses {
            links: (0..N_LINKS)
                .map(|k| {
                    Isometry3::from_parts(
                        Translation3::new(s(23, k), s(24, k), s(25, k)),
                        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), s(26, k)),
                    )
                })
                .collect(),
            operator: Isometry3::translation(0.5, 0.0, 0.3),
            wall: Isometry3::translation(0.6, 0.0, 0.3),
        }),
    }
}

/// CPU time of the whole process so far (all threads, finished ones included), from
/// /proc/self/stat (Linux; 10 ms resolution). Zero elsewhere.
fn process_cpu() -> Duration {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return Duration::ZERO;
    };
    // Fields after the command name (which is in parentheses): utime is the 12th, stime the 13th.
    let rest = &stat[stat.rfind(')').map_or(0, |i| i + 1)..];
    let f: Vec<u64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    Duration::from_millis(f.iter().sum::<u64>() * 10)
}

/// Records `n` ticks made by `make` (10 kHz) and returns (time spent in push, first push to
/// finalized file, bytes, waits).
fn record(
    name: &str,
    n: u64,
    mut make: impl FnMut(u64) -> Tick,
    controlled: usize,
    capacity: usize,
) -> (Duration, Duration, u64, u64) {
    let mut rec = Recorder::start(config(name, controlled, capacity)).unwrap();
    let start = Instant::now();
    let mut push = Duration::ZERO;
    for i in 0..n {
        let tick = make(i);
        let t0 = Instant::now();
        rec.push(black_box(tick)).unwrap();
        push += t0.elapsed();
    }
    let stats = rec.finish().unwrap();
    let total = start.elapsed();
    assert_eq!(stats.ticks, n);
    (push, total, stats.bytes, stats.waits)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("record");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for controlled in [2usize, 6] {
        const N: u64 = 20_000; // 2 simulated seconds per sample
        let name = format!("c{controlled}");
        // Time per tick of 2 s recordings: from the first push to the finalized file
        // ("throughput"), or spent in `push` alone ("push").
        for (what, pick) in [
            (
                "throughput",
                (|r: (Duration, Duration)| r.1) as fn(_) -> Duration,
            ),
            ("push", |r: (Duration, Duration)| r.0),
        ] {
            group.bench_function(format!("{what}_per_tick_{controlled}_controlled"), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let mut ticks: Vec<Option<Tick>> =
                            (0..N).map(|i| Some(tick(i, controlled))).collect();
                        let take = |i: u64| ticks[i as usize].take().unwrap();
                        let (push, all, _, _) = record(&name, N, take, controlled, 1 << 16);
                        total += pick((push, all));
                    }
                    total / N as u32
                })
            });
        }

        // CPU cost, robust against other load on the machine: 200k pre-made ticks (20 s
        // simulated); process CPU minus the pushing thread's time is the recorder thread's.
        let n = 200_000u64;
        let mut ticks: Vec<Option<Tick>> = (0..n).map(|i| Some(tick(i, controlled))).collect();
        let cpu0 = process_cpu();
        let (push, total, _, _) = record(
            &name,
            n,
            |i| ticks[i as usize].take().unwrap(),
            controlled,
            1 << 18,
        );
        let recorder_cpu = process_cpu().saturating_sub(cpu0).saturating_sub(push);
        drop(ticks);
        eprintln!(
            "record: {controlled} controlled joints: recorder thread {:.2} µs CPU/tick, \
             push {:.3} µs/tick, {:.2} µs/tick wall to a finalized file",
            recorder_cpu.as_secs_f64() * 1e6 / n as f64,
            push.as_secs_f64() * 1e6 / n as f64,
            total.as_secs_f64() * 1e6 / n as f64,
        );

        // Size: one simulated minute, with a 4096-tick channel.
        let minute = 600_000u64;
        let (_, _, bytes, waits) = record(
            &format!("minute_{name}"),
            minute,
            |i| tick(i, controlled),
            controlled,
            4096,
        );
        eprintln!(
            "record: {controlled} controlled joints, 60 s simulated: {:.1} MiB/min \
             ({:.0} B/tick), {waits} waits",
            bytes as f64 / (1 << 20) as f64,
            bytes as f64 / minute as f64,
        );
    }
    group.finish();
    let _ = std::fs::remove_dir_all(out("x").parent().unwrap());
}

criterion_group! {
    name = benches;
    // Criterion's plots need fonts that this build's plotters does not carry.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
