//! `patwin verify`: the paper's nine experiments (Table III, Section IV-A) run side by side,
//! every objective graded from the twin's truth against its threshold, in one table.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::scenario::{Setup, load};
use crate::sim::objectives::percent;
use crate::sim::{self, Ending, Failure, Objective, RunOptions, Summary, Verdict};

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
    /// The scenario's name.
    pub scenario: String,
    /// Control type (e.g. "pvaf").
    pub control: String,
    /// How the run ended; `None` when it did not build (`error` says why).
    pub ending: Option<Ending>,
    /// "no stop", or the protective stop's time, body, force and reason.
    pub safety: String,
    /// Largest normal force of the wall on the arm (N).
    pub max_wall_force_n: f64,
    /// Largest force between the operator and the arm (N).
    pub max_operator_force_n: f64,
    /// Simulated time (s).
    pub sim_seconds: f64,
    /// Wall-clock time of the run (s).
    pub wall_seconds: f64,
    /// Table I's objectives, graded.
    pub objectives: Vec<Objective>,
    /// The run's warnings (saturated joints, missing objectives).
    pub warnings: Vec<String>,
    /// The controller's nominal inertia against the twin's true one, per controlled joint: the
    /// model error the scenario's Jn (and the profile's inertia error) mean on this twin.
    pub inertia: Vec<InertiaRatio>,
    /// The largest fraction of a graded window's ticks any joint spent at its current limit,
    /// and which joint and window.
    pub worst_saturation: Option<sim::conditions::WindowSaturation>,
    /// Re-contacts after a lift-off: (wall, operator) counts and the worst peak (N).
    pub wall_recontacts: usize,
    /// Operator re-contacts.
    pub operator_recontacts: usize,
    /// The worst re-contact's peak force (N).
    pub recontact_peak_n: f64,
    /// Why the experiment failed (empty: it passed).
    pub failures: Vec<Failure>,
    /// The experiment passed: objectives graded and within their limits, no failing condition.
    pub passed: bool,
    /// Why the scenario did not build or run, if it did not.
    pub error: Option<String>,
}

/// A controlled joint's nominal inertia Jn (what the controller uses, after the profile's
/// inertia error) against the twin's true inertia J at the initial posture (kg m²).
#[derive(Debug, Clone, Serialize)]
pub struct InertiaRatio {
    /// Joint name.
    pub joint: String,
    /// Nominal inertia Jn the controller uses (kg m²).
    pub jn: f64,
    /// True inertia J of the twin at the initial posture (kg m²).
    pub j: f64,
}

/// All experiments' outcomes.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyReport {
    /// Each experiment's outcome.
    pub experiments: Vec<ExperimentResult>,
    /// Every experiment passed.
    pub passed: bool,
    /// Objectives that passed and failed, all experiments.
    pub objectives_passed: usize,
    /// Objectives that failed.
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
        inertia: Vec::new(),
        worst_saturation: None,
        wall_recontacts: 0,
        operator_recontacts: 0,
        recontact_peak_n: 0.0,
        failures: vec![Failure {
            kind: sim::FailureKind::Ended,
            what: error.clone(),
        }],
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
    let inertia = inertia_ratios(&setup);
    let summary = sim::run(
        setup,
        RunOptions {
            interrupt: opts.interrupt.clone(),
            ..out.map(RunOptions::recording).unwrap_or_default()
        },
    );
    result(path, summary, inertia)
}

/// Jn against the twin's true inertia (the mass matrix's diagonal with the rotors) at the
/// initial posture, per controlled joint.
pub fn inertia_ratios(setup: &Setup) -> Vec<InertiaRatio> {
    let Ok(truth) = crate::robot::NominalModel::new(&setup.description) else {
        return Vec::new();
    };
    let diag = truth.mass_matrix_diagonal(&setup.q0);
    setup
        .controlled
        .iter()
        .map(|&j| InertiaRatio {
            joint: setup.description.joints[j].name.clone(),
            jn: setup.joint_params()[j].nominal.jn,
            j: diag[j],
        })
        .collect()
}

fn result(path: &Path, s: Summary, inertia: Vec<InertiaRatio>) -> ExperimentResult {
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
        inertia,
        worst_saturation: s
            .saturation_windows
            .iter()
            .max_by(|a, b| a.fraction.total_cmp(&b.fraction))
            .cloned(),
        wall_recontacts: s.wall_contact.recontacts.len(),
        operator_recontacts: s.operator_contact.recontacts.len(),
        recontact_peak_n: s
            .wall_contact
            .worst_peak_n()
            .max(s.operator_contact.worst_peak_n()),
        failures: s.failures.clone(),
        error: match &s.ending {
            Ending::Diverged(r) => Some(format!("diverged: {r}")),
            Ending::Failed(r) => Some(r.to_string()),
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
/// (truth-graded error, limit, verdict), then each profile's conditions
/// ([`conditions_table`]) and why each failing experiment failed.
pub fn comparison_table(ideal: &VerifyReport, realistic: &VerifyReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<10} {:<52} {:>12} {:>7} {:>6} {:<10} {:>9} {:>8} {:>6} {:<10}",
        "", "", "", "ideal", "", "", "realistic", "", "", ""
    );
    let _ = writeln!(
        s,
        "{:<10} {:<52} {:>12} {:>7} {:>6} {:<10} {:>9} {:>8} {:>6} {:<10}",
        "experiment",
        "objective",
        "reference",
        "truth",
        "limit",
        "verdict",
        "truth",
        "estimate",
        "limit",
        "verdict"
    );
    let cell = |o: Option<&Objective>| match o {
        Some(o) => (
            percent(o.truth.relative_rms_error),
            limit(o),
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
        // Event windows are named by their planned times, which agree between the profiles;
        // the label shows a window's real end where a stop cut it.
        for (i, name) in names.iter().enumerate() {
            let oi = e.objectives.iter().find(|o| &o.name == *name);
            let or = r.and_then(|r| r.objectives.iter().find(|o| &o.name == *name));
            let a = cell(oi);
            let b = cell(or);
            let shown = or.or(oi);
            let _ = writeln!(
                s,
                "{:<10} {:<52} {:>12} {:>7} {:>6} {:<10} {:>9} {:>8} {:>6} {:<10}",
                if i == 0 { e.experiment.as_str() } else { "" },
                shown.map(|o| o.label()).unwrap_or_default(),
                shown.map(reference).unwrap_or_default(),
                a.0,
                a.1,
                a.2,
                b.0,
                or.map(|o| percent(o.estimate.relative_rms_error))
                    .unwrap_or_else(|| "-".into()),
                b.1,
                b.2
            );
            // What the realistic truth sees and its estimate cannot, where it fails.
            for b in or
                .filter(|o| o.verdict == Verdict::Fail)
                .iter()
                .flat_map(|o| &o.blind)
            {
                let _ = writeln!(
                    s,
                    "{:<10}   realistic, blind {:.2} %: {}",
                    "",
                    100.0 * b.relative,
                    b.cause
                );
            }
        }
    }
    let _ = writeln!(s);
    s.push_str(&conditions_table(&[
        ("ideal", ideal),
        ("realistic", realistic),
    ]));
    for (tag, rep) in [("ideal", ideal), ("realistic", realistic)] {
        s.push_str(&failure_lines(tag, rep));
    }
    for (tag, rep) in [("ideal", ideal), ("realistic", realistic)] {
        let _ = writeln!(s, "{tag}: {}", rep.count_line());
    }
    s
}

/// An objective's limit for tables, with "*" where the scenario set it.
fn limit(o: &Objective) -> String {
    format!(
        "{:.1}%{}",
        100.0 * o.threshold,
        if o.threshold_set_by_scenario { "*" } else { "" }
    )
}

/// What an objective grades: the RMS of its reference (the commanded or prescribed motion or
/// force), in the scenario's units where it has them.
fn reference(o: &Objective) -> String {
    match &o.task {
        Some(t) => format!("{:.2} {}", t.reference_rms, t.units),
        None if o.units == "rad" => format!("{:.2} mrad", 1e3 * o.truth.reference_rms),
        None => format!("{:.2} {}", o.truth.reference_rms, o.units),
    }
}

/// One row per experiment and profile: Jn over the true inertia per controlled joint, the
/// largest wall and hand forces, the worst current saturation of a graded window, re-contacts
/// and their worst peak, the safety outcome and the experiment's verdict.
pub fn conditions_table(reports: &[(&str, &VerifyReport)]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<10} {:<9} {:<24} {:>7} {:>7} {:<22} {:<18} {:<7} safety",
        "experiment",
        "profile",
        "Jn/J",
        "wall N",
        "hand N",
        "worst saturation",
        "re-contacts",
        "verdict"
    );
    let Some((_, first)) = reports.first() else {
        return s;
    };
    for e in &first.experiments {
        for (tag, rep) in reports {
            let Some(x) = rep
                .experiments
                .iter()
                .find(|x| x.experiment == e.experiment)
            else {
                continue;
            };
            let jn: Vec<String> = x
                .inertia
                .iter()
                .map(|r| {
                    format!(
                        "{} {:.2}",
                        r.joint
                            .strip_prefix("joint_")
                            .and_then(|j| j.split('_').next())
                            .unwrap_or(&r.joint),
                        r.jn / r.j
                    )
                })
                .collect();
            let sat = match &x.worst_saturation {
                // No graded window ran (the run ended before its first).
                None => "-".to_string(),
                Some(w) if w.fraction == 0.0 => "0".to_string(),
                Some(w) => {
                    format!(
                        "{:.2}% {} {}",
                        100.0 * w.fraction,
                        w.joint.strip_prefix("joint_").unwrap_or(&w.joint),
                        w.window
                    )
                }
            };
            let rc = if x.wall_recontacts + x.operator_recontacts == 0 {
                "0".to_string()
            } else {
                format!(
                    "{} ({:.0} N peak)",
                    x.wall_recontacts + x.operator_recontacts,
                    x.recontact_peak_n
                )
            };
            let _ = writeln!(
                s,
                "{:<10} {:<9} {:<24} {:>7.0} {:>7.0} {:<22} {:<18} {:<7} {}",
                x.experiment,
                tag,
                jn.join(", "),
                x.max_wall_force_n,
                x.max_operator_force_n,
                sat,
                rc,
                if x.passed { "pass" } else { "FAIL" },
                x.safety
            );
        }
    }
    s
}

/// Why each failing experiment of `rep` failed, a line per reason.
fn failure_lines(tag: &str, rep: &VerifyReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    for e in rep.experiments.iter().filter(|e| !e.passed) {
        for f in &e.failures {
            let tag = if tag.is_empty() {
                String::new()
            } else {
                format!("{tag} ")
            };
            let _ = writeln!(s, "{tag}{} fails: {}", e.experiment, f.what);
        }
    }
    s
}

impl VerifyReport {
    /// True when an experiment could not run: its scenario did not load or build, or its run
    /// failed (a recording error). A divergence is a result, not an error.
    pub fn has_errors(&self) -> bool {
        self.experiments
            .iter()
            .any(|e| e.ending.is_none() || matches!(e.ending, Some(Ending::Failed(_))))
    }

    /// The tables: one row per objective (truth-graded, the estimate beside it, the reference
    /// it grades), then the experiments' conditions ([`conditions_table`]) and why each
    /// failing experiment failed.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<10} {:<52} {:>12} {:>8} {:>8} {:>6} {:<10}",
            "experiment", "objective", "reference", "truth", "estimate", "limit", "verdict"
        );
        for e in &self.experiments {
            if let Some(err) = &e.error
                && e.objectives.is_empty()
            {
                let _ = writeln!(s, "{:<10} error: {err}", e.experiment);
                continue;
            }
            for (i, o) in e.objectives.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{:<10} {:<52} {:>12} {:>8} {:>8} {:>6} {:<10}",
                    if i == 0 { e.experiment.as_str() } else { "" },
                    o.label(),
                    reference(o),
                    percent(o.truth.relative_rms_error),
                    percent(o.estimate.relative_rms_error),
                    limit(o),
                    o.verdict.label(),
                );
                // What the truth sees and the estimate cannot, where it fails.
                for b in o.blind.iter().filter(|_| o.verdict == Verdict::Fail) {
                    let _ = writeln!(
                        s,
                        "{:<10}   blind {:.2} %: {}",
                        "",
                        100.0 * b.relative,
                        b.cause
                    );
                }
            }
            if let Some(err) = &e.error {
                let _ = writeln!(s, "{:<10} error: {err}", "");
            }
        }
        let _ = writeln!(s);
        s.push_str(&conditions_table(&[("", self)]));
        s.push_str(&failure_lines("", self));
        let _ = writeln!(s, "{}", self.count_line());
        s
    }

    /// "9 of 9 experiments pass; objectives: 37 pass, 0 fail, 0 not graded".
    fn count_line(&self) -> String {
        let not_graded = self
            .experiments
            .iter()
            .flat_map(|e| &e.objectives)
            .filter(|o| o.verdict == Verdict::NotGraded)
            .count();
        format!(
            "{} of {} experiments pass; objectives: {} pass, {} fail, {not_graded} not graded",
            self.experiments.iter().filter(|e| e.passed).count(),
            self.experiments.len(),
            self.objectives_passed,
            self.objectives_failed
        )
    }
}
