//! Running a sweep's cases on every core, resuming what an earlier run of the same sweep left.
//!
//! The output directory holds:
//! - `sweep.json`, the manifest: what ran (the sweep, the base scenario with `set` applied,
//!   their fingerprint, the number of cases and the shard). A directory is resumed only under
//!   the same fingerprint.
//! - `results.jsonl`, the journal: one row per finished case, appended and flushed to disk
//!   as each case ends, in one write. A row torn by a kill is dropped when the sweep resumes
//!   (the case runs again), so the journal never holds half a row. When the sweep ends (or
//!   is interrupted) the journal is rewritten in case order.
//! - `results.csv`, written at the end from the journal, through a temporary file and a
//!   rename.
//! - `cases/case-<index>.mcap` with `--record` (all cases) or `--record-failing` (the failing
//!   ones).

use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The journal reader, here too for the callers that know it as the runner's.
pub use super::journal::read_journal;
use super::journal::write_journal;
use super::row::{Row, to_csv};
use super::spec::{Case, Sweep, SweepSpec};
use patwin::scenario::Setup;
use patwin::sim::{self, RunOptions};

/// Which cases a process runs: those with `index % count == index_of_shard`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (0 <= I < N).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("{text}: write the shard as I/N, e.g. 0/4"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("{text}: I is a whole number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("{text}: N is a whole number"))?;
        Shard::new(index, count).map_err(|r| format!("{text}: {r}"))
    }

    fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 || index >= count {
            return Err(format!("needs 0 <= I < N, got I = {index}, N = {count}"));
        }
        Ok(Shard { index, count })
    }

    /// The shard of a Slurm array task: `SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN` of
    /// `SLURM_ARRAY_TASK_COUNT`; `None` outside an array job.
    pub fn from_slurm_env() -> Result<Option<Shard>, String> {
        let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        let (Some(id), Some(count)) = (var("SLURM_ARRAY_TASK_ID"), var("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let num = |k: &str, v: &str| -> Result<usize, String> {
            v.parse()
                .map_err(|_| format!("{k}={v} is not a whole number"))
        };
        let id = num("SLURM_ARRAY_TASK_ID", &id)?;
        let count = num("SLURM_ARRAY_TASK_COUNT", &count)?;
        let min = match var("SLURM_ARRAY_TASK_MIN") {
            Some(m) => num("SLURM_ARRAY_TASK_MIN", &m)?,
            None => 0,
        };
        let index = id.checked_sub(min).ok_or_else(|| {
            format!("SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}")
        })?;
        // An array with a step (0-15:4) has gaps: its tasks are not shards 0..N-1.
        let max = var("SLURM_ARRAY_TASK_MAX").and_then(|m| m.parse::<usize>().ok());
        if let Some(max) = max
            && max - min + 1 != count
        {
            return Err(format!(
                "the array {min}-{max} has {count} tasks: use a contiguous array (--array=0-{})",
                count - 1
            ));
        }
        Shard::new(index, count)
            .map(Some)
            .map_err(|r| format!("SLURM_ARRAY_TASK_ID/COUNT: {r}"))
    }

    /// The case indices of `total` that `shard` runs (all of them without a shard).
    pub fn cases(shard: Option<Shard>, total: usize) -> impl Iterator<Item = usize> {
        (0..total).filter(move |i| shard.is_none_or(|s| i % s.count == s.index))
    }

    /// The directory of this shard's results inside a sweep's directory.
    pub fn dir_name(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

/// Which case recordings to keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Record {
    #[default]
    None,
    All,
    Failing,
}

/// A sweep's progress callback: (cases done, cases to run, the row just written).
pub type Progress<'a> = dyn Fn(usize, usize, &Row) + Sync + 'a;

/// How to run a sweep.
pub struct SweepOptions<'a> {
    /// The sweep's directory (a shard writes into `<dir>/shard-I-of-N`).
    pub dir: PathBuf,
    /// Cases at once (>= 1).
    pub jobs: usize,
    pub shard: Option<Shard>,
    pub record: Record,
    /// Set from a signal handler: no new case starts, running ones stop (and get no row).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Called with (cases done, cases to run, the row just written) after every case.
    pub progress: Option<&'a Progress<'a>>,
    /// Only the first this many cases (of this shard): a benchmark's subset.
    pub limit: Option<usize>,
}

/// The manifest of a results directory (`sweep.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub fingerprint: String,
    /// Cases of the whole sweep.
    pub cases: usize,
    pub shard: Option<Shard>,
    /// The axes' paths (the CSV's parameter columns).
    pub axes: Vec<String>,
    pub sweep: SweepSpec,
    /// The base scenario with `set` applied.
    pub scenario: Value,
}

impl Manifest {
    pub fn of(sweep: &Sweep, shard: Option<Shard>) -> Manifest {
        Manifest {
            fingerprint: sweep.fingerprint(),
            cases: sweep.len(),
            shard,
            axes: sweep.axes.iter().map(|a| a.path.to_string()).collect(),
            sweep: sweep.spec.clone(),
            scenario: sweep.base.clone(),
        }
    }

    /// Reads `dir/sweep.json`.
    pub fn read(dir: &Path) -> anyhow::Result<Manifest> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
        serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: not a sweep manifest: {e}", path.display()))
    }
}

/// File names in a results directory.
pub const MANIFEST: &str = "sweep.json";
pub use super::journal::JOURNAL;
pub const TABLE: &str = "results.csv";

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    pub dir: PathBuf,
    /// Cases of this process (its shard).
    pub cases: usize,
    /// Already in the journal when it started.
    pub resumed: usize,
    /// Ran now.
    pub ran: usize,
    /// All rows of the directory, in case order.
    pub rows: Vec<Row>,
    pub interrupted: bool,
    pub wall_s: f64,
}

/// Runs the cases of `sweep` that `opts.shard` selects and that `opts.dir` has no row for.
pub fn run_sweep(sweep: &Sweep, opts: &SweepOptions) -> anyhow::Result<SweepReport> {
    let started = Instant::now();
    sweep.check_base()?;
    let dir = match opts.shard {
        Some(s) => opts.dir.join(s.dir_name()),
        None => opts.dir.clone(),
    };
    std::fs::create_dir_all(&dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot create the directory: {e}", dir.display()))?;
    // One process per directory.
    let _lock = patwin::output::Claim::new(&dir.join(JOURNAL))?;
    let manifest = Manifest::of(sweep, opts.shard);
    match Manifest::read(&dir) {
        Ok(old) if old.fingerprint != manifest.fingerprint => anyhow::bail!(
            "{}: holds the results of another sweep (its sweep file or base scenario differs): \
             choose another --out, or delete the directory to start over",
            dir.display()
        ),
        Err(_) if dir.join(MANIFEST).exists() => {
            anyhow::bail!("{}: not a sweep manifest", dir.join(MANIFEST).display())
        }
        // The same cases: the manifest takes the file's name, description and plot.
        _ => patwin::output::write_atomic(
            &dir.join(MANIFEST),
            serde_json::to_string_pretty(&manifest)?.as_bytes(),
        )?,
    }
    let mine: Vec<usize> = Shard::cases(opts.shard, sweep.len())
        .take(opts.limit.unwrap_or(usize::MAX))
        .collect();
    let journal_path = dir.join(JOURNAL);
    let done = read_journal(&journal_path, |r| {
        mine.binary_search(&r.case).is_ok() && r.params == params_map(&sweep.case(r.case))
    })?;
    let resumed = done.len();
    let have: std::collections::HashSet<usize> = done.iter().map(|r| r.case).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|i| !have.contains(i)).collect();
    let journal = Mutex::new((
        OpenOptions::new()
            .create(true)
            .append(true)
            .open(&journal_path)
            .map_err(|e| anyhow::anyhow!("{}: cannot open: {e}", journal_path.display()))?,
        done,
    ));
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let stop = AtomicBool::new(false);
    let interrupted = || {
        opts.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
    };
    let cases_dir = dir.join("cases");
    let digits = sweep.len().saturating_sub(1).to_string().len().max(4);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .thread_name(|i| format!("patwin-sweep-{i}"))
        .build()?;
    pool.scope(|scope| {
        for _ in 0..opts.jobs.max(1) {
            scope.spawn(|_| {
                loop {
                    if interrupted() || stop.load(Ordering::SeqCst) {
                        return;
                    }
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&index) = todo.get(k) else { return };
                    let case = sweep.case(index);
                    let recording = (opts.record != Record::None)
                        .then(|| cases_dir.join(format!("case-{index:0digits$}.mcap")));
                    let Some(row) = run_case(sweep, &case, recording.as_deref(), opts) else {
                        return; // interrupted: no row, it runs again on resume
                    };
                    let row = keep_recording(row, opts.record);
                    let mut j = journal.lock().unwrap_or_else(|e| e.into_inner());
                    let line = row.to_json_line() + "\n";
                    if let Err(e) = j.0.write_all(line.as_bytes()).and_then(|_| j.0.sync_data()) {
                        *error.lock().unwrap_or_else(|e| e.into_inner()) = Some(anyhow::anyhow!(
                            "{}: cannot append a row: {e}",
                            journal_path.display()
                        ));
                        stop.store(true, Ordering::SeqCst);
                        return;
                    }
                    j.1.push(row);
                    let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                    if let Some(p) = opts.progress {
                        p(n, todo.len(), j.1.last().expect("pushed"));
                    }
                }
            });
        }
    });
    let (_, mut rows) = journal.into_inner().unwrap_or_else(|e| e.into_inner());
    rows.sort_by_key(|r| r.case);
    write_results(&dir, &rows, &manifest.axes)?;
    if let Some(e) = error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    Ok(SweepReport {
        dir,
        cases: mine.len(),
        resumed,
        ran: finished.into_inner(),
        rows,
        interrupted: interrupted(),
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The axes' values of a case as a JSON object.
pub fn params_map(case: &Case) -> serde_json::Map<String, Value> {
    case.params.iter().cloned().collect()
}

/// Runs one case (its recording to `recording`); `None` when it was interrupted.
pub fn run_case(
    sweep: &Sweep,
    case: &Case,
    recording: Option<&Path>,
    opts: &SweepOptions,
) -> Option<Row> {
    let started = Instant::now();
    let params = params_map(case);
    let setup = match build_case(sweep, case) {
        Ok(s) => s,
        Err(e) => return Some(Row::invalid(case.index, params, e.to_string())),
    };
    if let Some(dir) = recording.and_then(Path::parent)
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        let mut row = Row::invalid(case.index, params, String::new());
        row.ending = super::row::CaseEnding::Failed;
        row.reason = Some(format!("{}: cannot create: {e}", dir.display()));
        return Some(row);
    }
    let summary = sim::run(
        setup,
        RunOptions {
            interrupt: opts.interrupt.clone(),
            ..recording.map(RunOptions::recording).unwrap_or_default()
        },
    );
    let mut row = Row::from_summary(case.index, params, &summary)?;
    if recording.is_none() {
        row.recording = None;
    }
    row.wall_s = started.elapsed().as_secs_f64();
    Some(row)
}

impl Sweep {
    /// The base scenario (with `set` and `shorten_s`, no axis) must build: a problem common
    /// to every case is the sweep file's, reported before anything runs.
    pub fn check_base(&self) -> Result<(), super::SweepError> {
        build_scenario(self, self.base.clone())
            .map(|_| ())
            .map_err(|r| {
                super::SweepError::new(
                    &self.file,
                    "set",
                    format!("the base scenario with set and shorten_s does not build: {r}"),
                )
            })
    }
}

/// The setup of a case. The error names the scenario's field, without a file (the row is the
/// same wherever the sweep ran); applying the case's values to the scenario names the axis.
pub fn build_case(sweep: &Sweep, case: &Case) -> Result<Setup, patwin::field::FieldError> {
    build_scenario(sweep, sweep.scenario_json(case)?)
}

fn build_scenario(sweep: &Sweep, json: Value) -> Result<Setup, patwin::field::FieldError> {
    let named =
        |e: patwin::scenario::ScenarioError| patwin::field::FieldError::new(e.field, e.reason);
    let mut scenario =
        patwin::scenario::parse(&sweep.scenario_path, &json.to_string()).map_err(named)?;
    if let Some(d) = sweep.spec.shorten_s {
        scenario.shift_events(scenario.duration_s - d);
        scenario.duration_s = d;
    }
    Setup::build(scenario, &sweep.scenario_path, None).map_err(named)
}

/// Deletes a passing case's recording under `--record-failing`.
fn keep_recording(mut row: Row, record: Record) -> Row {
    if record == Record::Failing
        && row.passed
        && let Some(path) = row.recording.take()
    {
        let _ = std::fs::remove_file(path);
    }
    row
}

/// Writes `results.jsonl` (case order) and `results.csv` into `dir`.
pub fn write_results(dir: &Path, rows: &[Row], axes: &[String]) -> anyhow::Result<()> {
    write_journal(&dir.join(JOURNAL), rows)?;
    patwin::output::write_atomic(&dir.join(TABLE), to_csv(rows, axes).as_bytes())?;
    Ok(())
}
