//! The sweep file's axis grammar (issue "Sweeps"): lists, linear and log ranges, random draws
//! seeded per case, scale factors, `set` and its `null`; and every bad input as one line that
//! names the file and the field, before anything runs.

mod common;

use std::path::{Path, PathBuf};

use patwin_cli::sweep::{AxisKind, Sweep};
use serde_json::{Value, json};

/// Writes a sweep over the bundled `scenario` into `dir`.
fn write_sweep(dir: &Path, file: &str, scenario: &str, mut doc: Value) -> PathBuf {
    doc["scenario"] = Value::String(common::scenario_path(scenario).display().to_string());
    if doc.get("name").is_none() {
        doc["name"] = json!("t");
    }
    let p = dir.join(file);
    std::fs::write(&p, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    p
}

fn load(doc: Value) -> Result<Sweep, String> {
    // One directory per call: the tests of this file run in parallel.
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let dir = common::temp_dir(&format!("sweep-grammar-{n}"));
    let p = write_sweep(&dir, "s.json", "pvaf", doc);
    Sweep::load(&p).map_err(|e| e.to_string())
}

fn grid(s: &Sweep, axis: usize) -> Vec<f64> {
    match &s.axes[axis].kind {
        AxisKind::Grid(v) => v.iter().map(|x| x.as_f64().unwrap()).collect(),
        AxisKind::Random(_) => panic!("not a grid"),
    }
}

#[test]
fn grids_combine_as_a_product_first_axis_slowest() {
    let s = load(json!({"axes": [
        {"path": "control.gains.kf[0]", "values": [5, 15]},
        {"path": "wall.stiffness_n_per_m", "range": {"from": 500, "to": 5000, "steps": 4}},
    ]}))
    .unwrap();
    assert_eq!(s.len(), 8);
    assert_eq!(grid(&s, 1), vec![500.0, 2000.0, 3500.0, 5000.0]);
    let c = s.case(5);
    assert_eq!(c.params[0], ("control.gains.kf[0]".into(), json!(15)));
    assert_eq!(
        c.params[1],
        ("wall.stiffness_n_per_m".into(), json!(2000.0))
    );
    // The case's scenario carries both values, and nothing else changed.
    let j = s.scenario_json(&c).unwrap();
    assert_eq!(j["control"]["gains"]["kf"], json!([15]));
    assert_eq!(j["wall"]["stiffness_n_per_m"], json!(2000.0));
    assert_eq!(j["wall"]["preload_n"], json!(120));
}

#[test]
fn log_ranges_are_geometric() {
    let s = load(json!({"axes": [
        {"path": "wall.stiffness_n_per_m",
         "range": {"from": 100, "to": 10000, "steps": 5, "spacing": "log"}},
    ]}))
    .unwrap();
    let v = grid(&s, 0);
    let want = [
        100.0,
        316.227_766_016_837_9,
        1000.0,
        3_162.277_660_168_379,
        10000.0,
    ];
    for (a, b) in v.iter().zip(want) {
        assert!((a - b).abs() < 1e-9 * b, "{v:?}");
    }
}

#[test]
fn random_axes_are_drawn_per_case_from_the_seed() {
    let doc = |seed: u64| {
        json!({"seed": seed, "axes": [
            {"path": "control.gains.kf[0]", "values": [5, 15]},
            {"path": "realism.model_error.inertia",
             "random": {"distribution": "normal", "mean": 0.0, "std": 0.1, "samples": 200}},
            {"path": "wall.stiffness_n_per_m",
             "random": {"distribution": "log_uniform", "low": 500, "high": 5000, "samples": 200}},
        ]})
    };
    let s = load(doc(7)).unwrap();
    assert_eq!(s.len(), 400, "2 grid values x 200 samples");
    let draws: Vec<(f64, f64)> = (0..s.len())
        .map(|i| {
            let c = s.case(i);
            (
                c.params[1].1.as_f64().unwrap(),
                c.params[2].1.as_f64().unwrap(),
            )
        })
        .collect();
    // The same case draws the same values in another process's sweep, and another seed
    // draws others.
    let again = load(doc(7)).unwrap();
    assert_eq!(again.case(123), s.case(123));
    let other = load(doc(8)).unwrap();
    assert_ne!(other.case(123).params[1], s.case(123).params[1]);
    // The draws follow their distributions: N(0, 0.1) and log-uniform on [500, 5000].
    let n = draws.len() as f64;
    let mean = draws.iter().map(|d| d.0).sum::<f64>() / n;
    let std = (draws.iter().map(|d| (d.0 - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(
        mean.abs() < 0.02 && (std - 0.1).abs() < 0.015,
        "{mean} {std}"
    );
    assert!(draws.iter().all(|d| (500.0..5000.0).contains(&d.1)));
    let log_mean = draws.iter().map(|d| d.1.ln()).sum::<f64>() / n;
    let centre = (500f64.ln() + 5000f64.ln()) / 2.0;
    assert!((log_mean - centre).abs() < 0.12, "{log_mean} vs {centre}");
}

#[test]
fn scale_multiplies_every_number_and_null_removes_a_field() {
    let dir = common::temp_dir("sweep-scale");
    let p = write_sweep(
        &dir,
        "s.json",
        "pfav",
        json!({
        "set": {"commands.force_periodic.arc[0].omega_rad_per_s": null},
        "axes": [
            {"path": "control.gains.kd", "scale": true, "values": [0.5, 2]},
            {"path": "commands.force_periodic.arc[0].period_s", "values": [1.8, 2.2]},
        ]}),
    );
    let s = Sweep::load(&p).unwrap();
    let j = s.scenario_json(&s.case(2)).unwrap();
    assert_eq!(j["control"]["gains"]["kd"], json!([480.0]), "240 x 2");
    let wave = &j["commands"]["force_periodic"]["arc"][0];
    assert!(wave.get("omega_rad_per_s").is_none());
    assert_eq!(wave["period_s"], json!(1.8));
    // The case builds and its command has the period it was given.
    let setup = patwin_cli::sweep::runner::build_case(&s, &s.case(2)).unwrap();
    let w = setup.scenario().commands.force_periodic["arc"][0];
    assert!((w.omega() - std::f64::consts::TAU / 1.8).abs() < 1e-12);
}

/// A case that cannot build says which field, as a typed error (its path and reason apart); an
/// axis that scales what is not a number is refused when the sweep loads, naming the field.
#[test]
fn a_case_that_cannot_build_names_its_field() {
    let dir = common::temp_dir("sweep-field");
    let p = write_sweep(
        &dir,
        "s.json",
        "pfav",
        json!({"axes": [{"path": "wall.stiffness_n_per_m", "values": [-5, 1500]}]}),
    );
    let s = Sweep::load(&p).unwrap();
    let e = match patwin_cli::sweep::runner::build_case(&s, &s.case(0)) {
        Err(e) => e,
        Ok(_) => panic!("a negative wall stiffness built"),
    };
    assert_eq!(e.path, "wall.stiffness_n_per_m");
    assert!(e.reason.contains("> 0"), "{e}");
    let p = write_sweep(
        &dir,
        "t.json",
        "pfav",
        json!({"axes": [{"path": "control.type", "scale": true, "values": [2]}]}),
    );
    // Refused when the sweep loads (every axis value is applied to the scenario then).
    let err = match Sweep::load(&p) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a scaled string was accepted"),
    };
    assert!(
        err.contains("control.type") && err.contains("not a number"),
        "{err}"
    );
}

/// Each bad sweep file: the one-line error names the file and the field.
#[test]
fn bad_sweep_files_name_the_file_and_the_field() {
    let cases: Vec<(Value, &str, &str)> = vec![
        (
            json!({"axes": [{"path": "control.gains.kff", "values": [1]}]}),
            "axes[0].path",
            "unknown field `kff`",
        ),
        (
            json!({"axes": [{"path": "control.gains.kff[0]", "values": [1]}]}),
            "axes[0].path",
            "control.gains.kff is absent from the scenario",
        ),
        (
            json!({"axes": [{"path": "wall.stifness_n_per_m", "values": [1]}]}),
            "axes[0].path",
            "unknown field `stifness_n_per_m`",
        ),
        (
            json!({"axes": [{"path": "control.gains.kf[3]", "values": [1]}]}),
            "axes[0].path",
            "past the end",
        ),
        (
            json!({"axes": [{"path": "control.gains.kf[0]", "values": []}]}),
            "axes[0].values",
            "empty",
        ),
        (
            json!({"axes": [{"path": "control.gains.kf[0]", "values": [1, "x"]}]}),
            "axes[0].values[1]",
            "invalid type",
        ),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m",
                              "range": {"from": 1, "to": 2, "steps": 0}}]}),
            "axes[0].range.steps",
            "at least 1",
        ),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m",
                              "range": {"from": 0, "to": 2, "steps": 3, "spacing": "log"}}]}),
            "axes[0].range.spacing",
            "above 0",
        ),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m",
                              "random": {"distribution": "normal", "mean": 1, "std": -0.1,
                                         "samples": 3}}]}),
            "axes[0].random.std",
            "non-negative",
        ),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m",
                              "random": {"distribution": "uniform", "low": 2, "high": 1,
                                         "samples": 3}}]}),
            "axes[0].random.high",
            "above low",
        ),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m", "values": [1],
                              "range": {"from": 1, "to": 2, "steps": 2}}]}),
            "axes[0]",
            "exactly one of values, range and random",
        ),
        (
            json!({"axes": [{"path": "a", "values": [1]}, {"path": "b",
                   "random": {"distribution": "uniform", "low": 0, "high": 1, "samples": 2}},
                   {"path": "c", "random": {"distribution": "uniform", "low": 0, "high": 1,
                   "samples": 3}}]}),
            "axes[0].path",
            "unknown field `a`",
        ),
        (
            json!({"axes": [{"path": "name", "scale": true, "values": [2]}]}),
            "axes[0].path",
            "not a number",
        ),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m", "values": [1]},
                            {"path": "wall.stiffness_n_per_m", "values": [2]}]}),
            "axes[1].path",
            "already an axis",
        ),
        (json!({"axes": []}), "axes", "at least one axis"),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m", "values": [1]}], "sede": 1}),
            "sede",
            "unknown field `sede`",
        ),
        (
            json!({"axes": [{"path": "wall..x", "values": [1]}]}),
            "axes[0].path",
            "a key is",
        ),
        (
            json!({"set": {"control.gains.kf": "x"},
                   "axes": [{"path": "wall.stiffness_n_per_m", "values": [1]}]}),
            "set",
            "invalid type",
        ),
        (
            json!({"axes": [{"path": "wall.stiffness_n_per_m", "values": [1]}],
                   "plot": {"metrics": ["x"], "x": "wall.damping_n_s_per_m"}}),
            "plot.x",
            "not an axis",
        ),
    ];
    for (doc, field, reason) in cases {
        let e = load(doc.clone()).expect_err(&doc.to_string());
        assert!(!e.contains('\n'), "one line: {e}");
        assert!(e.contains("s.json: "), "names the file: {e}");
        assert!(e.contains(&format!(": {field}: ")), "names {field}: {e}");
        assert!(e.contains(reason), "says {reason}: {e}");
    }
    // Random axes drawn together must agree on their number of samples.
    let e = load(json!({"axes": [
        {"path": "wall.stiffness_n_per_m",
         "random": {"distribution": "uniform", "low": 1000, "high": 2000, "samples": 2}},
        {"path": "wall.damping_n_s_per_m",
         "random": {"distribution": "uniform", "low": 10, "high": 20, "samples": 3}},
    ]}))
    .unwrap_err();
    assert!(
        e.contains("axes[1].random.samples: 3 differs from axes[0]'s 2"),
        "{e}"
    );
}

#[test]
fn the_command_line_refuses_a_bad_sweep_before_running() {
    let dir = common::temp_dir("sweep-cli-bad");
    let p = write_sweep(
        &dir,
        "bad.json",
        "pvaf",
        json!({"axes": [{"path": "wall.stiffness_n_per_m", "range": {"from": 1, "to": 2, "steps": 0}}]}),
    );
    let out = dir.join("out");
    let o = assert_cmd::Command::cargo_bin("patwin")
        .unwrap()
        .args(["sweep", p.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.json: axes[0].range.steps: must be at least 1"),
        "{err}"
    );
    assert!(!out.exists(), "nothing ran, nothing was written");
    for (flag, value, says) in [
        ("--shard", "4/4", "--shard 4/4: needs 0 <= I < N"),
        ("--shard", "1", "--shard 1: write the shard as I/N"),
        ("--jobs", "0", "--jobs 0"),
    ] {
        let o = assert_cmd::Command::cargo_bin("patwin")
            .unwrap()
            .args(["sweep", p.to_str().unwrap(), flag, value])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(says), "{err}");
    }
}
