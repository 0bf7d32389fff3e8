//! Shared helpers of the scenario integration tests: load a bundled scenario, shorten it,
//! run it in-process and collect what the tests assert on.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use patwin::record::tick::Tick;
use patwin::scenario::{Scenario, Setup};
use patwin::sim::{self, RunOptions, Summary};

/// The repository's root: the library's manifest directory (these helpers are also included by
/// the tests of the `cli/` crate, one directory below).
pub fn repo_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    if here.join("scenarios").is_dir() {
        here.to_path_buf()
    } else {
        here.parent()
            .expect("cli/ is inside the repository")
            .to_path_buf()
    }
}

/// The bundled scenario file `scenarios/<name>.json`.
pub fn scenario_path(name: &str) -> PathBuf {
    repo_root().join("scenarios").join(format!("{name}.json"))
}

/// Loads a bundled scenario.
pub fn load(name: &str) -> Scenario {
    patwin::scenario::load(&scenario_path(name)).expect("bundled scenario parses")
}

/// The error of building `s` (read as `scenarios/<name>.json`, 10 ms long) that must refuse it;
/// panics if it builds.
pub fn build_error(s: Scenario, name: &str) -> String {
    match Setup::build(s, &scenario_path(name), Some(0.01)) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{name}: the broken scenario was accepted"),
    }
}

/// Moves a scenario's operator touch to `t` seconds.
pub fn touch_at(s: &mut Scenario, t: f64) {
    s.operator
        .as_mut()
        .and_then(|o| o.touch.as_mut())
        .expect("the scenario has an operator touch")
        .touch_time_s = t;
}

/// Moves every aperiodic event `dt` seconds earlier and shortens the run by `dt`
/// ([`Scenario::shift_events`]).
pub fn shift_events(s: &mut Scenario, dt: f64) {
    s.shift_events(dt);
}

/// What a test keeps of each tick (joint 0 of the controlled joints).
#[derive(Debug, Clone, Copy, Default)]
pub struct Sample {
    pub t: f64,
    pub theta_true: f64,
    pub theta_p: f64,
    pub theta_p_cmd: f64,
    pub f: f64,
    pub f_p: f64,
    pub f_a: f64,
    pub f_p_cmd: f64,
    pub f_a_cmd: f64,
    pub wall_n: f64,
    pub operator_n: f64,
    pub stop: bool,
}

/// Builds and runs a scenario in-process; `controlled_joint` is the URDF index of the joint
/// whose true angle is kept.
pub fn run(
    s: Scenario,
    name: &str,
    out: Option<PathBuf>,
    controlled_joint: usize,
) -> (Summary, Vec<Sample>) {
    let setup = Setup::build(s, &scenario_path(name), None).expect("scenario builds");
    let mut samples = Vec::new();
    let mut obs = |t: &Tick| {
        samples.push(Sample {
            t: t.time_ns as f64 * 1e-9,
            theta_true: t.joints.position[controlled_joint],
            theta_p: t.pa.position_periodic[0],
            theta_p_cmd: t.command.values.position_periodic[0],
            f: t.pa.force[0],
            f_p: t.pa.force_periodic[0],
            f_a: t.pa.force_aperiodic[0],
            f_p_cmd: t.command.values.force_periodic[0],
            f_a_cmd: t.command.values.force_aperiodic[0],
            wall_n: t.contact.wall_force,
            operator_n: t.contact.operator_force,
            stop: t.contact.protective_stop,
        })
    };
    let summary = sim::run(
        setup,
        match out {
            Some(path) => RunOptions::recording(path),
            None => RunOptions::default(),
        }
        .observe(&mut obs),
    );
    (summary, samples)
}

/// RMS of `f` over the samples with `from <= t <= until`.
pub fn rms(samples: &[Sample], from: f64, until: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    let v: Vec<f64> = samples
        .iter()
        .filter(|s| s.t >= from && s.t <= until)
        .map(f)
        .collect();
    assert!(!v.is_empty(), "no samples in [{from}, {until}]");
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// A fresh temporary directory for one test.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("patwin-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes a scenario JSON into `dir` with its `robot` pointing at the bundled URDF.
pub fn write_scenario(dir: &Path, file: &str, mut json: serde_json::Value) -> PathBuf {
    let urdf = repo_root().join("robot/motoman_yr_upj3.urdf");
    if json.get("robot").is_some() {
        json["robot"] = serde_json::Value::String(urdf.display().to_string());
    }
    let p = dir.join(file);
    std::fs::write(&p, serde_json::to_string_pretty(&json).unwrap()).unwrap();
    p
}

/// The bundled scenario as JSON.
pub fn json(name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(scenario_path(name)).unwrap()).unwrap()
}

/// Writes a valid, finalized MCAP that is not a patwin recording (one `/foo` JSON channel).
pub fn write_foreign_mcap(path: &Path) {
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(path).unwrap(),
    ))
    .unwrap();
    let schema = w.add_schema("Foo", "jsonschema", b"{}").unwrap();
    let ch = w
        .add_channel(schema, "/foo", "json", &std::collections::BTreeMap::new())
        .unwrap();
    for i in 0..10u64 {
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: ch,
                sequence: i as u32,
                log_time: i,
                publish_time: i,
            },
            b"{}",
        )
        .unwrap();
    }
    w.finish().unwrap();
}

/// The bundled scenario `name` as JSON under the `ideal` profile: the paper's ideal arm, the
/// controller's nominal model equal to the truth.
pub fn json_ideal(name: &str) -> serde_json::Value {
    let mut j = json(name);
    j["realism"] = serde_json::json!({ "profile": "ideal" });
    j
}

/// The loop `analyze response` is tested on (tests/twin_response.rs, cli/tests/analyze_response.rs):
/// position control of joint 1 alone at posture (b), Jn the truth's inertia (returned, kg m²),
/// g 500, Ki 6400, Kd 160, no operator and no events, the joint turning slowly (a 5 rad sine
/// at 0.1 rad/s: 0.5 rad/s, so its velocity never crosses zero and Coulomb friction is a
/// constant torque), the realism block left to the caller.
pub fn slow_joint_1_position_loop() -> (serde_json::Value, f64) {
    let desc =
        patwin::robot::RobotDescription::load(repo_root().join("robot/motoman_yr_upj3.urdf"))
            .unwrap();
    let q0 = desc.posture("b").unwrap().to_vec();
    let jn = patwin::robot::NominalModel::new(&desc)
        .unwrap()
        .mass_matrix_diagonal(&q0)[0];
    let mut json = json("position");
    let obj = json.as_object_mut().unwrap();
    obj.remove("operator");
    obj.insert(
        "commands".into(),
        serde_json::json!({"position_periodic": {"joint_1_s": [
            {"amplitude": 5.0, "omega_rad_per_s": 0.1}]}}),
    );
    obj.insert("events_s".into(), serde_json::json!([]));
    obj.insert(
        "control".into(),
        serde_json::json!({
            "type": "position", "joints": ["joint_1_s"],
            "gains": {"jn": [jn], "g": [500], "ki": [6400], "kd": [160]},
            "pasf": {"period": 2.0, "rho_startup": 1.0, "rho": 0.01, "t_switch": 10.0}}),
    );
    (json, jn)
}
