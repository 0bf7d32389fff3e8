//! Running sweeps (issue "Sweeps"): a case's row does not depend on the number of jobs or on
//! the shard it ran in; an interrupted sweep resumes where it stopped (also after a kill that
//! tore its last row); one failing case never stops the others.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use patwin_cli::sweep::{self, CaseEnding, Record, Row, Shard, Sweep, SweepOptions};
use serde_json::{Value, json};

/// A sweep of six 1 s cases of the force scenario (PASF period 0.25 s: a graded steady
/// window of 0.5 s), over the force gain and the torque-constant error.
fn write_sweep(dir: &Path, extra_kf: Option<f64>) -> PathBuf {
    let mut kf = vec![json!(1), json!(2), json!(4)];
    if let Some(k) = extra_kf {
        kf.push(json!(k));
    }
    let doc = json!({
        "name": "short",
        "scenario": common::scenario_path("force").display().to_string(),
        "shorten_s": 1.0,
        "set": {"control.pasf.period": 0.25, "operator": null, "events_s": []},
        "axes": [
            {"path": "control.gains.kf[0]", "values": kf},
            {"path": "realism.model_error.torque_constant", "values": [0.0, 0.05]},
        ],
        "plot": {"metrics": ["joint_1_s whole force"]}
    });
    let p = dir.join("short.json");
    std::fs::write(&p, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    p
}

fn opts(dir: &Path, jobs: usize) -> SweepOptions<'static> {
    SweepOptions {
        dir: dir.to_path_buf(),
        jobs,
        shard: None,
        record: Record::None,
        interrupt: None,
        progress: None,
        limit: None,
    }
}

/// The rows without their wall-clock time, as the JSON they are written as.
fn deterministic(rows: &[Row]) -> Vec<String> {
    rows.iter()
        .map(|r| {
            let mut r = r.clone();
            r.wall_s = 0.0;
            r.to_json_line()
        })
        .collect()
}

/// `results.csv` without its `wall_s` column (the last).
fn csv_without_wall(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("results.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

#[test]
fn rows_do_not_depend_on_jobs_or_shards() {
    let dir = common::temp_dir("sweep-det");
    let file = write_sweep(&dir, None);
    let sweep = Sweep::load(&file).unwrap();
    let one = sweep::run_sweep(&sweep, &opts(&dir.join("j1"), 1)).unwrap();
    let two = sweep::run_sweep(&sweep, &opts(&dir.join("j2"), 2)).unwrap();
    assert_eq!(one.rows.len(), 6);
    assert!(one.rows.iter().all(|r| r.ending == CaseEnding::Completed));
    assert!(
        one.rows.iter().all(|r| !r.objectives.is_empty()),
        "every case is graded"
    );
    assert_eq!(deterministic(&one.rows), deterministic(&two.rows));
    assert_eq!(
        csv_without_wall(&dir.join("j1")),
        csv_without_wall(&dir.join("j2"))
    );

    // Three shards into one directory, then collect: the same table in case order.
    let sharded = dir.join("sharded");
    for i in 0..3 {
        let r = sweep::run_sweep(
            &sweep,
            &SweepOptions {
                shard: Some(Shard::parse(&format!("{i}/3")).unwrap()),
                ..opts(&sharded, 1)
            },
        )
        .unwrap();
        assert_eq!(r.rows.len(), 2, "cases {i} and {}", i + 3);
        assert!(r.rows.iter().all(|row| row.case % 3 == i));
    }
    let c = sweep::collect(&sharded).unwrap();
    assert_eq!(c.shards, 3);
    assert_eq!(deterministic(&c.rows), deterministic(&one.rows));
    assert_eq!(
        csv_without_wall(&sharded),
        csv_without_wall(&dir.join("j1"))
    );
    // The merged journal reads back to the same bits.
    let back = sweep::runner::read_journal(&sharded.join("results.jsonl"), |_| true).unwrap();
    assert_eq!(deterministic(&back), deterministic(&one.rows));

    // A collect with a shard missing names the cases without rows.
    let partial = dir.join("partial");
    sweep::run_sweep(
        &sweep,
        &SweepOptions {
            shard: Some(Shard::parse("0/3").unwrap()),
            ..opts(&partial, 1)
        },
    )
    .unwrap();
    let e = sweep::collect(&partial).unwrap_err().to_string();
    assert!(
        e.contains("4 of 6 cases have no row (case 1, 2, 4, 5)")
            && e.contains("no directory for shard-1-of-3, shard-2-of-3"),
        "{e}"
    );
}

#[test]
fn an_interrupted_sweep_resumes() {
    let dir = common::temp_dir("sweep-resume");
    let file = write_sweep(&dir, None);
    let sweep = Sweep::load(&file).unwrap();
    let full = sweep::run_sweep(&sweep, &opts(&dir.join("full"), 2)).unwrap();

    // Interrupt after the second row: the running case stops and gets no row.
    let out = dir.join("resumed");
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let stop_after_two = move |done: usize, _: usize, _: &Row| {
        if done == 2 {
            f.store(true, Ordering::SeqCst);
        }
    };
    let first = sweep::run_sweep(
        &sweep,
        &SweepOptions {
            interrupt: Some(flag),
            progress: Some(&stop_after_two),
            ..opts(&out, 1)
        },
    )
    .unwrap();
    assert!(first.interrupted);
    assert_eq!(first.rows.len(), 2);
    assert_eq!(csv_without_wall(&out).len(), 3, "header and two rows");

    // A kill in the middle of a write leaves a torn row: it is dropped and its case reruns.
    let journal = out.join("results.jsonl");
    let mut text = std::fs::read_to_string(&journal).unwrap();
    let torn = full.rows[2].to_json_line();
    text.push_str(&torn[..torn.len() / 2]);
    std::fs::write(&journal, text).unwrap();

    let second = sweep::run_sweep(&sweep, &opts(&out, 2)).unwrap();
    assert!(!second.interrupted);
    assert_eq!((second.resumed, second.ran), (2, 4));
    assert_eq!(deterministic(&second.rows), deterministic(&full.rows));
    assert_eq!(csv_without_wall(&out), csv_without_wall(&dir.join("full")));
    let lines = std::fs::read_to_string(&journal).unwrap();
    assert_eq!(lines.lines().count(), 6, "no torn row left: {lines}");

    // Run again: nothing to do.
    let third = sweep::run_sweep(&sweep, &opts(&out, 2)).unwrap();
    assert_eq!((third.resumed, third.ran), (6, 0));

    // Another sweep (one more value) refuses the directory instead of mixing results.
    let other = Sweep::load(&write_sweep(&dir, Some(8.0))).unwrap();
    let e = sweep::run_sweep(&other, &opts(&out, 1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds the results of another sweep"), "{e}");
}

#[test]
fn a_diverging_or_invalid_case_does_not_stop_the_sweep() {
    let dir = common::temp_dir("sweep-bad-cases");
    let doc = json!({
        "name": "bad_cases",
        "scenario": common::scenario_path("tuned/pvaf").display().to_string(),
        "shorten_s": 1.0,
        "set": {"events_s": []},
        // A negative nominal inertia is refused by the scenario; a DOB that believes joint 1
        // is 1280 times lighter than it is, at g = 3000 rad/s, runs away (as in
        // cli/tests/scenario_bad_input.rs).
        "axes": [{"path": "control.gains.jn[0]", "values": [1.28, -1.0, 0.001]},
                 {"path": "control.gains.g[0]", "values": [500, 3000]}]
    });
    let p = dir.join("bad.json");
    std::fs::write(&p, doc.to_string()).unwrap();
    let sweep = Sweep::load(&p).unwrap();
    let r = sweep::run_sweep(&sweep, &opts(&dir.join("out"), 2)).unwrap();
    assert_eq!(r.rows.len(), 6, "every case has its row");
    let endings: Vec<CaseEnding> = r.rows.iter().map(|r| r.ending).collect();
    use CaseEnding::*;
    assert_eq!(
        endings,
        vec![Completed, Completed, Invalid, Invalid, Completed, Diverged]
    );
    let reason = r.rows[2].reason.as_deref().unwrap();
    assert!(
        reason.contains("nominal.jn") && reason.contains("positive"),
        "{reason}"
    );
    let reason = r.rows[5].reason.as_deref().unwrap();
    assert!(
        reason.contains("exceeds 1.5x its velocity limit"),
        "{reason}"
    );
    assert!(
        r.rows.iter().all(|r| !r.passed),
        "1 s: nothing graded, nothing passes"
    );
}

#[test]
fn cli_interrupt_then_resume() {
    use nix::sys::signal::{Signal, kill};
    use nix::unistd::Pid;
    let dir = common::temp_dir("sweep-cli-int");
    let file = write_sweep(&dir, None);
    let out = dir.join("out");
    let bin = assert_cmd::cargo::cargo_bin("patwin");
    let child = std::process::Command::new(&bin)
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-j",
            "1",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Ctrl-C once the first row is in the journal.
    let journal = out.join("results.jsonl");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&journal).map_or(true, |t| t.lines().count() < 1) {
        assert!(t0.elapsed().as_secs() < 120, "no row appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).unwrap();
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let rows = std::fs::read_to_string(&journal).unwrap().lines().count();
    if o.status.code() == Some(0) {
        // The signal came after the last case: nothing to resume (a very fast machine).
        assert_eq!(rows, 6);
        return;
    }
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("run the same command again to resume"),
        "{err}"
    );
    assert!((1..6).contains(&rows), "{rows} rows");
    let o = std::process::Command::new(&bin)
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains(&format!("({rows} resumed, {} ran now)", 6 - rows)),
        "{text}"
    );
    let table: Vec<Value> = std::fs::read_to_string(&journal)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let cases: Vec<u64> = table.iter().map(|r| r["case"].as_u64().unwrap()).collect();
    assert_eq!(cases, vec![0, 1, 2, 3, 4, 5], "case order");
}
