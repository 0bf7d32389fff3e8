//! `patwin sweep plot`: heatmaps and line plots of a results directory built by hand (a
//! manifest and rows through the public types), checked pixel by pixel after decoding the PNG (the `png` crate);
//! one-line errors for bad metrics and axes; and a real tiny sweep drawn through the command
//! line.

mod common;

use std::path::{Path, PathBuf};

use patwin_cli::plot::sweep::{BOUNDARY, NO_VALUE, SweepPlotOptions, compact, plot_sweep};
use patwin_cli::sweep::spec::{AxisSpec, PlotSpec};
use patwin_cli::sweep::{
    CaseEnding, Manifest, ObjectiveCell, Row, Sweep, SweepOptions, SweepSpec, run_sweep,
};
use serde_json::{Value, json};

use common::png::Png;

const OBJ: &str = "joint_1_s periodic force";

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("patwin_sweep_plot_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn force_scenario() -> Value {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("scenarios/force.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn axis(path: &str, label: Option<&str>, scale: bool, values: &[Value]) -> AxisSpec {
    AxisSpec {
        path: path.into(),
        label: label.map(str::to_string),
        scale,
        values: Some(values.to_vec()),
        range: None,
        random: None,
    }
}

/// A row: `err` is the objective's truth (fraction, limit 5 %), `None` for a case that
/// diverged.
fn row(case: usize, params: &[(&str, Value)], err: Option<f64>, operator_n: f64) -> Row {
    let params = params
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let mut r = Row::invalid(case, params, String::new());
    match err {
        Some(e) => {
            r.ending = CaseEnding::Completed;
            r.reason = None;
            r.objectives = vec![ObjectiveCell {
                key: OBJ.into(),
                truth: Some(e),
                estimate: Some(0.9 * e),
                limit: 0.05,
                verdict: if e > 0.05 { "fail" } else { "pass" }.into(),
            }];
            r.passed = e <= 0.05;
            r.max_operator_force_n = operator_n;
            r.max_wall_force_n = 150.0 + operator_n / 10.0;
            r.saturation = 0.01;
        }
        None => {
            r.ending = CaseEnding::Diverged;
            r.reason = Some("joint_1_s past its velocity limit".into());
        }
    }
    r.sim_s = 1.0;
    r
}

fn write_results(dir: &Path, axes: Vec<AxisSpec>, plot: Option<PlotSpec>, rows: &[Row]) {
    let spec = SweepSpec {
        name: "hand made".into(),
        description: String::new(),
        scenario: "../scenarios/force.json".into(),
        set: Default::default(),
        shorten_s: None,
        duration_s: None,
        axes: axes.clone(),
        seed: 0,
        plot,
    };
    let manifest = Manifest {
        fingerprint: "0000000000000000".into(),
        cases: rows.len(),
        shard: None,
        axes: axes.iter().map(|a| a.path.clone()).collect(),
        sweep: spec,
        scenario: force_scenario(),
    };
    std::fs::write(
        dir.join("sweep.json"),
        serde_json::to_string_pretty(&manifest).unwrap(),
    )
    .unwrap();
    let lines: String = rows.iter().map(|r| r.to_json_line() + "\n").collect();
    std::fs::write(dir.join("results.jsonl"), lines).unwrap();
}

const KF: &str = "control.gains.kf[0]";
const K: &str = "wall.stiffness_n_per_m";

/// A 3 x 3 grid (kf across, stiffness up). The objective's error (%) and the operator force (N):
///
/// ```text
///   iy 2 | 3  6  ×        200 250 ×
///   iy 1 | 2  4  6        200 250 300
///   iy 0 | 1  2  3        200 250 300
///          ix 0 1 2
/// ```
/// (× diverged), so the 5 % boundary runs between (1,1)|(2,1), (1,1)/(1,2), (0,2)|(1,2) and
/// (2,0)/(2,1); the 280 N operator limit between ix 1 and 2.
fn grid_dir(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    let kf = [json!(0.5), json!(1), json!(2)];
    let k = [json!(500), json!(1000), json!(2000)];
    let err = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [3.0, 6.0, f64::NAN]];
    let mut rows = Vec::new();
    for (ix, x) in kf.iter().enumerate() {
        for (iy, y) in k.iter().enumerate() {
            let e = err[iy][ix];
            rows.push(row(
                rows.len(),
                &[(KF, x.clone()), (K, y.clone())],
                (!e.is_nan()).then_some(e / 100.0),
                200.0 + 50.0 * ix as f64,
            ));
        }
    }
    write_results(
        &dir,
        vec![
            axis(KF, Some("force gain kf"), true, &kf),
            axis(K, None, false, &k),
        ],
        Some(PlotSpec {
            metrics: vec![OBJ.into(), "max_operator_force_n".into()],
            x: None,
            y: None,
            force_limit_n: None,
        }),
        &rows,
    );
    dir
}

#[test]
fn a_heatmap_colours_cells_and_draws_the_pass_limit() {
    let dir = grid_dir("heat");
    let fig = plot_sweep(&dir, &SweepPlotOptions::default()).unwrap();
    assert_eq!(fig.file, dir.join("hand_made.png"));
    assert_eq!(fig.x, KF);
    assert_eq!(fig.y.as_deref(), Some(K));
    let png = Png::read(&fig.file);
    assert_eq!((png.width, png.height), fig.size);
    assert_eq!(fig.heatmaps.len(), 2);
    let h = &fig.heatmaps[0];
    assert_eq!(h.x_ticks, ["0.5", "1", "2"]);
    assert_eq!(h.y_ticks, ["500", "1000", "2000"]);
    // Side by side.
    assert!(fig.heatmaps[1].x_edges[0] > h.x_edges[3]);

    // A point inside a cell, away from its centre (the value) and its corners (marks).
    let inside = |h: &patwin_cli::plot::sweep::HeatmapLayout, ix, iy| {
        let (x0, y0, x1, y1) = h.cell(ix, iy);
        (x0 + (x1 - x0) / 5, y0 + (y1 - y0) * 3 / 4)
    };
    let low = png.at(inside(h, 0, 0));
    let high = png.at(inside(h, 2, 1));
    let mid = png.at(inside(h, 1, 1));
    assert_ne!(low, high);
    let lum = |c: [u8; 3]| 0.299 * c[0] as f64 + 0.587 * c[1] as f64 + 0.114 * c[2] as f64;
    // Viridis: dark for the low error, light for the high.
    assert!(
        lum(low) < lum(mid) && lum(mid) < lum(high),
        "{low:?} {mid:?} {high:?}"
    );
    // The same value, the same colour.
    assert_eq!(png.at(inside(h, 1, 0)), png.at(inside(h, 0, 1)));
    // The diverged cell is grey.
    let grey = [NO_VALUE.0, NO_VALUE.1, NO_VALUE.2];
    assert_eq!(png.at(inside(h, 2, 2)), grey);

    // The boundary along the edges between passing and failing cells.
    let red = [BOUNDARY.0, BOUNDARY.1, BOUNDARY.2];
    let mid_y = |iy: usize| (h.y_edges[iy] + h.y_edges[iy + 1]) / 2;
    let mid_x = |ix: usize| (h.x_edges[ix] + h.x_edges[ix + 1]) / 2;
    for (x, y) in [
        (h.x_edges[2], mid_y(1)),
        (h.x_edges[1], mid_y(2)),
        (mid_x(1), h.y_edges[2]),
        (mid_x(2), h.y_edges[1]),
    ] {
        assert_eq!(png.at((x, y)), red, "boundary at ({x}, {y})");
    }
    // Not between two passing cells, nor next to the diverged one.
    for (x, y) in [
        (h.x_edges[1], mid_y(0)),
        (mid_x(0), h.y_edges[1]),
        (h.x_edges[2], mid_y(2)),
        (mid_x(2), h.y_edges[2]),
    ] {
        assert_ne!(png.at((x, y)), red, "no boundary at ({x}, {y})");
    }

    // Operator force against the scenario's 280 N (ISO/TS 15066 hand): between 250 and 300.
    let f = &fig.heatmaps[1];
    let fy = |iy: usize| (f.y_edges[iy] + f.y_edges[iy + 1]) / 2;
    assert_eq!(png.at((f.x_edges[2], fy(0))), red);
    assert_eq!(png.at((f.x_edges[2], fy(1))), red);
    assert_ne!(png.at((f.x_edges[1], fy(0))), red);

    // A force limit given moves it: 220 N is between 200 and 250.
    let out = dir.join("limit.png");
    let fig = plot_sweep(
        &dir,
        &SweepPlotOptions {
            metrics: vec!["max_operator_force_n".into()],
            force_limit_n: Some(220.0),
            out: Some(out.clone()),
            ..Default::default()
        },
    )
    .unwrap();
    let png = Png::read(&out);
    let f = &fig.heatmaps[0];
    let fy = |iy: usize| (f.y_edges[iy] + f.y_edges[iy + 1]) / 2;
    assert_eq!(png.at((f.x_edges[1], fy(0))), red);
    assert_ne!(png.at((f.x_edges[2], fy(0))), red);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cells_that_several_cases_share_show_the_worst() {
    // kf across, stiffness up (one value), damping a third axis: cells {1, 6}, {6, 6}, {1, 1} %.
    let dir = temp_dir("worst");
    let kf = [json!(0.5), json!(1), json!(2)];
    let errs = [[1.0, 6.0], [6.0, 6.0], [1.0, 1.0]];
    let mut rows = Vec::new();
    for (ix, x) in kf.iter().enumerate() {
        for (j, d) in [json!(30), json!(60)].iter().enumerate() {
            rows.push(row(
                rows.len(),
                &[
                    (KF, x.clone()),
                    (K, json!(1500)),
                    ("wall.damping_n_s_per_m", d.clone()),
                ],
                Some(errs[ix][j] / 100.0),
                100.0,
            ));
        }
    }
    write_results(
        &dir,
        vec![
            axis(KF, None, true, &kf),
            axis(K, None, false, &[json!(1500)]),
            axis(
                "wall.damping_n_s_per_m",
                None,
                false,
                &[json!(30), json!(60)],
            ),
        ],
        None,
        &rows,
    );
    let fig = plot_sweep(
        &dir,
        &SweepPlotOptions {
            metrics: vec![OBJ.into()],
            ..Default::default()
        },
    )
    .unwrap();
    let png = Png::read(&fig.file);
    let h = &fig.heatmaps[0];
    assert_eq!(h.y_ticks, ["1500"]);
    let at = |ix| {
        let (x0, y0, x1, y1) = h.cell(ix, 0);
        png.at((x0 + (x1 - x0) / 5, y0 + (y1 - y0) / 5))
    };
    assert_eq!(at(0), at(1));
    assert_ne!(at(1), at(2));
    // The first cell fails (one of its cases does), as the second: the boundary is between
    // the second and the third only.
    let red = [BOUNDARY.0, BOUNDARY.1, BOUNDARY.2];
    let my = (h.y_edges[0] + h.y_edges[1]) / 2;
    assert_eq!(png.at((h.x_edges[2], my)), red);
    assert_ne!(png.at((h.x_edges[1], my)), red);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_axis_draws_lines_with_the_limit() {
    // kf across; stiffness a second axis drawn as two lines (--y none).
    let dir = temp_dir("lines");
    let kf = [json!(0.5), json!(1), json!(2), json!(4)];
    let mut rows = Vec::new();
    for x in &kf {
        for (j, k) in [json!(500), json!(2000)].iter().enumerate() {
            let v = x.as_f64().unwrap();
            let err = if v == 4.0 && j == 1 {
                None
            } else {
                Some(0.03 / v * (1.0 + j as f64))
            };
            rows.push(row(
                rows.len(),
                &[(KF, x.clone()), (K, k.clone())],
                err,
                80.0 * v,
            ));
        }
    }
    write_results(
        &dir,
        vec![
            axis(KF, Some("force gain kf"), true, &kf),
            axis(K, None, false, &[json!(500), json!(2000)]),
        ],
        None,
        &rows,
    );
    let out = dir.join("lines.png");
    let fig = plot_sweep(
        &dir,
        &SweepPlotOptions {
            metrics: vec![OBJ.into(), "max_operator_force_n".into()],
            y: Some("none".into()),
            out: Some(out.clone()),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(fig.heatmaps.is_empty() && fig.y.is_none());
    let png = Png::read(&out);
    assert_eq!((png.width, png.height), fig.size);
    assert_eq!(fig.size, (1600, 584));
    // Two lines (blue and vermilion, Okabe-Ito) and the dashed black limit.
    let count = |c: [u8; 3]| png.pixels().filter(|p| *p == c).count();
    assert!(count([0, 114, 178]) > 200, "blue line");
    assert!(count([213, 94, 0]) > 200, "vermilion line");
    assert!(count([0, 0, 0]) > 500, "limit lines");

    // A sweep of one axis: lines by default.
    let one = temp_dir("one_axis");
    let rows: Vec<Row> = kf
        .iter()
        .enumerate()
        .map(|(i, x)| row(i, &[(KF, x.clone())], Some(0.01 * (i + 1) as f64), 100.0))
        .collect();
    write_results(&one, vec![axis(KF, None, true, &kf)], None, &rows);
    let fig = plot_sweep(
        &one,
        &SweepPlotOptions {
            metrics: vec![OBJ.into()],
            ..Default::default()
        },
    )
    .unwrap();
    assert!(fig.y.is_none() && fig.heatmaps.is_empty());
    let png = Png::read(&fig.file);
    assert_eq!((png.width, png.height), (800, 584));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&one);
}

/// `patwin sweep plot DIR args`: (exit code, stdout, stderr).
fn patwin(args: &[&str], dir: &Path) -> (Option<i32>, String, String) {
    let dir = dir.to_str().unwrap();
    let all: Vec<&str> = ["sweep", "plot", dir]
        .into_iter()
        .chain(args.iter().copied())
        .collect();
    common::patwin_out(&all)
}

#[test]
fn bad_metrics_and_axes_are_one_line_errors() {
    let dir = grid_dir("errors");
    let one_line = |(code, _, err): (Option<i32>, String, String), needles: &[&str]| {
        assert_eq!(code, Some(1), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        for n in needles {
            assert!(err.contains(n), "{n:?} not in {err}");
        }
    };
    one_line(
        patwin(&["--metric", "joint_9 periodic force"], &dir),
        &["--metric", "joint_9", "max_operator_force_n", OBJ],
    );
    one_line(
        patwin(&["--metric", OBJ, "--x", "wall.mass"], &dir),
        &["--x wall.mass", KF, K],
    );
    one_line(
        patwin(&["--metric", OBJ, "--y", "nope"], &dir),
        &["--y nope", KF, K],
    );
    one_line(
        patwin(&["--metric", OBJ, "--y", KF], &dir),
        &["--y", "same axis"],
    );
    one_line(
        patwin(&["--metric", OBJ, "--out", "/nonexistent/dir/x.png"], &dir),
        &["--out", "/nonexistent/dir"],
    );
    // No metric anywhere: names the flag and the file.
    let bare = temp_dir("bare");
    write_results(
        &bare,
        vec![axis(KF, None, false, &[json!(1)])],
        None,
        &[row(0, &[(KF, json!(1))], Some(0.01), 0.0)],
    );
    one_line(patwin(&[], &bare), &["--metric", "sweep.json"]);
    // Not a results directory.
    one_line(patwin(&[], &bare.join("missing")), &["sweep.json"]);

    // A manifest whose scenario has a safety block that does not parse: an error naming the
    // field, not the defaults' limit drawn in its place.
    let bad = temp_dir("bad-safety");
    write_results(
        &bad,
        vec![axis(KF, None, false, &[json!(1)])],
        None,
        &[row(0, &[(KF, json!(1))], Some(0.01), 0.0)],
    );
    let file = bad.join("sweep.json");
    let mut m: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    m["scenario"]["safety"] = json!({"operator": {"transient_n": "a lot"}});
    std::fs::write(&file, m.to_string()).unwrap();
    one_line(
        patwin(&["--metric", "max_operator_force_n"], &bad),
        &["sweep.json: scenario: safety:"],
    );
    let _ = std::fs::remove_dir_all(&bad);

    // The defaults: plot.metrics of the sweep file, DIR/<name>.png, one line on stdout.
    let (code, out, err) = patwin(&[], &dir);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(out.lines().count(), 1, "{out}");
    assert!(out.contains("hand_made.png"), "{out}");
    assert!(dir.join("hand_made.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&bare);
}

#[test]
fn a_case_whose_safety_values_do_not_parse_is_an_error_naming_the_case_and_field() {
    // A case with a result whose safety axis value does not parse (a hand-edited journal, or
    // a scenario changed since): an error naming the journal, the case and the field, not a
    // limit silently left out.
    let dir = temp_dir("bad-case-safety");
    const SAFETY: &str = "safety.operator.transient_n";
    write_results(
        &dir,
        vec![axis(SAFETY, None, false, &[json!(200), json!("a lot")])],
        None,
        &[
            row(0, &[(SAFETY, json!(200))], Some(0.01), 100.0),
            row(1, &[(SAFETY, json!("a lot"))], Some(0.01), 100.0),
        ],
    );
    let file = dir.join("sweep.json");
    let mut m: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    m["scenario"]["safety"] = json!({"operator": {"transient_n": 280, "quasi_static_n": 140,
        "quasi_static_s": 0.5}});
    std::fs::write(&file, m.to_string()).unwrap();
    let (code, _, err) = patwin(&["--metric", "max_operator_force_n"], &dir);
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for n in ["results.jsonl: case 1:", SAFETY, "safety:"] {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn numbers_are_compact() {
    assert_eq!(compact(0.5, 3), "0.5");
    assert_eq!(compact(1000.0, 3), "1000");
    assert_eq!(compact(15000.0, 3), "15 k");
    assert_eq!(compact(2.5e6, 3), "2.5 M");
    assert_eq!(compact(0.00025, 3), "2.5e-4");
    assert_eq!(compact(1.259921, 3), "1.26");
    assert_eq!(compact(-3.0, 3), "-3");
    assert_eq!(compact(0.0, 3), "0");
}

#[test]
fn a_real_tiny_sweep_plots_through_the_command_line() {
    let dir = temp_dir("real");
    let scenario =
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("scenarios/force.json");
    let file = dir.join("tiny.json");
    std::fs::write(
        &file,
        json!({
            "name": "tiny",
            "scenario": scenario.to_str().unwrap(),
            "set": { "duration_s": 0.3 },
            "axes": [
                { "path": KF, "label": "force gain kf", "scale": true, "values": [0.5, 2] },
                { "path": K, "values": [500, 1500] }
            ],
            "plot": { "metrics": ["max_wall_force_n", "saturation"] }
        })
        .to_string(),
    )
    .unwrap();
    let sweep = Sweep::load(&file).unwrap();
    let out = dir.join("out");
    let report = run_sweep(
        &sweep,
        &SweepOptions {
            dir: out.clone(),
            jobs: 2,
            shard: None,
            record: Default::default(),
            interrupt: None,
            progress: None,
            limit: None,
        },
    )
    .unwrap();
    assert_eq!(report.rows.len(), 4);
    let (code, stdout, err) = patwin(&[], &out);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        stdout.trim(),
        format!("wrote {}", out.join("tiny.png").display())
    );
    let png = Png::read(&out.join("tiny.png"));
    assert!(
        png.width > 1000 && png.height > 400,
        "{}x{}",
        png.width,
        png.height
    );
    // Lines of it, to a file of our choosing.
    let lines = dir.join("lines.png");
    let (code, stdout, err) = patwin(
        &[
            "--y",
            "none",
            "--metric",
            "max_wall_force_n",
            "--out",
            lines.to_str().unwrap(),
        ],
        &out,
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("lines.png"), "{stdout}");
    let png = Png::read(&lines);
    assert_eq!((png.width, png.height), (800, 584));
    let _ = std::fs::remove_dir_all(&dir);
}
