//! `patwin verify`: the paper's nine experiments (Table III, Section IV-A) run side by side,
//! every objective graded from the twin's truth against its threshold, in one table.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::scenario::{Setup, load};
use crate::sim::objectives::percent;
use crate::sim::{self, Ending, Objective, RunOptions, Summary, Verdict};

/// The nine experiments, as `scenarios/<name>.json`: the three conventional controls, then the
/// six P/A controls.
pub const EXPERIMENTS: [&str; 9] = [
    "position",
    "force",
    "impedance",
    "pvaf",
    "pfav",
    "pvai",
    "piav",
    "pfai",
    "piaf",
];

/// How to verify.
#[derive(Debug, Clone, Default)]
pub struct VerifyOptions {
    /// The scenario files to run.
    pub scenarios: Vec<PathBuf>,
    /// Runs at once (0: one per core).
    pub jobs: usize,
    /// Shorten every run to this many seconds, its aperiodic events moved earlier
    /// ([`crate::scenario::Scenario::shift_events`]); `None`: the scenarios' own durations.
    pub duration_s: Option<f64>,
    /// Record each run as `<dir>/<name>.mcap`; `None` records nothing.
    pub record_dir: Option<PathBuf>,
    /// Run under this realism profile instead of each scenario's block.
    pub realism: Option<crate::scenario::Profile>,
    /// Set (e.g. by a Ctrl-C handler) to stop every run; each ends as interrupted.
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl VerifyOptions {
    /// The nine bundled experiments in `dir` (normally `scenarios/`).
    pub fn experiments(dir: &Path) -> Self {
        Self {
            scenarios: EXPERIMENTS
                .iter()
                .map(|n| dir.join(format!("{n}.json")))
                .collect(),
            ..Self::default()
        }
    }
}

/// One experiment's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentResult {
    /// The scenario's name (`pvaf`), or the file's stem when it did not build.
    pub experiment: String,
    pub scenario: String,
    pub control: String,
    /// How the run ended; `None` when it did not build (`error` says why).
    pub ending: Option<Ending>,
    /// "no stop", or the protective stop's time, body, force and reason.
    pub safety: String,
    pub max_wall_force_n: f64,
    pub max_operator_force_n: f64,
    pub sim_seconds: f64,
    pub wall_seconds: f64,
    pub objectives: Vec<Objective>,
    pub warnings: Vec<String>,
    /// Every graded objective passed (at least one), and the run did not fail or diverge.
    pub passed: bool,
    pub error: Option<String>,
}

/// All experiments' outcomes.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyReport {
    pub experiments: Vec<ExperimentResult>,
    /// Every experiment passed.
    pub passed: bool,
    /// Objectives that passed and failed, all experiments.
    pub objectives_passed: usize,
    pub objectives_failed: usize,
}

/// Runs the experiments (in parallel) and grades them.
pub fn verify(opts: &VerifyOptions) -> VerifyReport {
    let jobs = if opts.jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        opts.jobs
    };
    let run_all = || -> Vec<ExperimentResult> {
        opts.scenarios
            .par_iter()
            .map(|path| run_one(path, opts))
            .collect()
    };
    let experiments = match rayon::ThreadPoolBuilder::new().num_threads(jobs).build() {
        Ok(pool) => pool.install(run_all),
        Err(_) => run_all(),
    };
    let count = |v| {
        experiments
            .iter()
            .flat_map(|e| &e.objectives)
            .filter(|o| o.verdict == v)
            .count()
    };
    VerifyReport {
        passed: experiments.iter().all(|e| e.passed),
        objectives_passed: count(Verdict::Pass),
        objectives_failed: count(Verdict::Fail),
        experiments,
    }
}

fn run_one(path: &Path, opts: &VerifyOptions) -> ExperimentResult {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let failed = |error: String| ExperimentResult {
        experiment: stem.clone(),
        scenario: path.display().to_string(),
        control: String::new(),
        ending: None,
        safety: String::new(),
        max_wall_force_n: 0.0,
        max_operator_force_n: 0.0,
        sim_seconds: 0.0,
        wall_seconds: 0.0,
        objectives: Vec::new(),
        warnings: Vec::new(),
        passed: false,
        error: Some(error),
    };
    let mut scenario = match load(path) {
        Ok(s) => s,
        Err(e) => return failed(e.to_string()),
    };
    if let Some(d) = opts.duration_s {
        scenario.shift_events(scenario.duration_s - d);
    }
    if let Some(p) = opts.realism {
        scenario.realism = crate::scenario::RealismSpec::profile(p);
    }
    let out = opts
        .record_dir
        .as_ref()
        .map(|d| d.join(format!("{}.mcap", scenario.name)));
    let setup = match Setup::build(scenario, path, None) {
        Ok(s) => s,
        Err(e) => return failed(e.to_string()),
    };
    let summary = sim::run(
        setup,
        RunOptions {
            interrupt: opts.interrupt.clone(),
            ..out.map(RunOptions::recording).unwrap_or_default()
        },
    );
    result(path, summary)
}

fn result(path: &Path, s: Summary) -> ExperimentResult {
    let safety = match &s.protective_stop {
        Some(t) => format!(
            "stop at {:.2} s: {} {:.0} N ({})",
            t.time_s, t.body, t.force_n, t.reason
        ),
        None => "no stop".into(),
    };
    let ran = matches!(s.ending, Ending::Completed | Ending::ProtectiveStop);
    ExperimentResult {
        experiment: s.scenario.clone(),
        scenario: path.display().to_string(),
        control: s.control.clone(),
        passed: ran && s.passed(),
        error: match &s.ending {
            Ending::Diverged(r) => Some(format!("diverged: {r}")),
            Ending::Failed(r) => Some(r.clone()),
            Ending::Interrupted => Some("interrupted".into()),
            _ => None,
        },
        ending: Some(s.ending),
        safety,
        max_wall_force_n: s.max_wall_force_n,
        max_operator_force_n: s.max_operator_force_n,
        sim_seconds: s.sim_seconds,
        wall_seconds: s.wall_seconds,
        objectives: s.objectives,
        warnings: s.warnings,
    }
}

/// The two profiles' verdicts side by side: one row per objective, ideal then realistic
/// (truth-graded error, limit, verdict), and each profile's count.
pub fn comparison_table(ideal: &VerifyReport, realistic: &VerifyReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<10} {:<44} {:>8} {:>6} {:<7} {:>9} {:>6} {:<7}",
        "", "", "ideal", "", "", "realistic", "", ""
    );
    let _ = writeln!(
        s,
        "{:<10} {:<44} {:>8} {:>6} {:<7} {:>9} {:>6} {:<7}",
        "experiment", "objective", "truth", "limit", "verdict", "truth", "limit", "verdict"
    );
    let cell = |o: Option<&Objective>| match o {
        Some(o) => (
            percent(o.truth.relative_rms_error),
            format!("{:.1}%", 100.0 * o.threshold),
            o.verdict.label().to_string(),
        ),
        None => ("-".into(), "-".into(), "-".into()),
    };
    for e in &ideal.experiments {
        let r = realistic
            .experiments
            .iter()
            .find(|x| x.experiment == e.experiment);
        let names: Vec<&String> = {
            let mut v: Vec<&String> = e.objectives.iter().map(|o| &o.name).collect();
            for o in r.iter().flat_map(|r| &r.objectives) {
                if !v.contains(&&o.name) {
                    v.push(&o.name);
                }
            }
            v
        };
        // Event windows are named by their times, which agree between the profiles.
        for (i, name) in names.iter().enumerate() {
            let a = cell(e.objectives.iter().find(|o| &o.name == *name));
            let b = cell(r.and_then(|r| r.objectives.iter().find(|o| &o.name == *name)));
            let _ = writeln!(
                s,
                "{:<10} {:<44} {:>8} {:>6} {:<7} {:>9} {:>6} {:<7}",
                if i == 0 { e.experiment.as_str() } else { "" },
                name.strip_prefix("joint_").unwrap_or(name),
                a.0,
                a.1,
                a.2,
                b.0,
                b.1,
                b.2
            );
        }
        for (tag, x) in [("ideal", Some(e)), ("realistic", r)] {
            if let Some(err) = x.and_then(|x| x.error.as_ref()) {
                let _ = writeln!(s, "{:<10} {tag}: error: {err}", "");
            }
        }
    }
    for (tag, rep) in [("ideal", ideal), ("realistic", realistic)] {
        let _ = writeln!(s, "{tag}: {}", rep.count_line());
    }
    s
}

impl VerifyReport {
    /// The table: one row per objective (truth-graded), the experiment's forces and safety
    /// outcome on its first row.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<10} {:<44} {:>12} {:>8} {:>8} {:>6} {:<7} {:>7} {:>7}  safety",
            "experiment",
            "objective",
            "reference",
            "truth",
            "estimate",
            "limit",
            "verdict",
            "wall N",
            "hand N"
        );
        for e in &self.experiments {
            if let Some(err) = &e.error
                && e.objectives.is_empty()
            {
                let _ = writeln!(s, "{:<10} error: {err}", e.experiment);
                continue;
            }
            for (i, o) in e.objectives.iter().enumerate() {
                let objective = o.name.strip_prefix("joint_").unwrap_or(&o.name);
                let (wall, hand, safety) = if i == 0 {
                    (
                        format!("{:.0}", e.max_wall_force_n),
                        format!("{:.0}", e.max_operator_force_n),
                        e.safety.as_str(),
                    )
                } else {
                    (String::new(), String::new(), "")
                };
                // What the objective grades: the RMS of its reference (the commanded or
                // prescribed motion or force), in the scenario's units where it has them.
                let reference = match &o.task {
                    Some(t) => format!("{:.2} {}", t.reference_rms, t.units),
                    None if o.units == "rad" => format!("{:.1} mrad", 1e3 * o.truth.reference_rms),
                    None => format!("{:.2} {}", o.truth.reference_rms, o.units),
                };
                let _ = writeln!(
                    s,
                    "{:<10} {:<44} {:>12} {:>8} {:>8} {:>5.1}% {:<7} {:>7} {:>7}  {}",
                    if i == 0 { e.experiment.as_str() } else { "" },
                    objective,
                    reference,
                    percent(o.truth.relative_rms_error),
                    percent(o.estimate.relative_rms_error),
                    100.0 * o.threshold,
                    o.verdict.label(),
                    wall,
                    hand,
                    safety
                );
            }
            if let Some(err) = &e.error {
                let _ = writeln!(s, "{:<10} error: {err}", "");
            }
        }
        let _ = writeln!(s, "{}", self.count_line());
        s
    }

    /// "9 of 9 experiments pass; objectives: 37 pass, 0 fail".
    fn count_line(&self) -> String {
        format!(
            "{} of {} experiments pass; objectives: {} pass, {} fail",
            self.experiments.iter().filter(|e| e.passed).count(),
            self.experiments.len(),
            self.objectives_passed,
            self.objectives_failed
        )
    }
}
