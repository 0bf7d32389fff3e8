//! One case's result: a row of `results.jsonl` and `results.csv`.
//!
//! Every field but `wall_s` is a function of the case alone: a row is bit-identical whether
//! it ran in a local sweep, in a shard or on a cluster (numbers are written as the shortest
//! text that reads back to the same `f64`).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use patwin::sim::{Ending, Summary};

/// How a case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseEnding {
    Completed,
    /// A contact force passed its safety limit: the arm stopped (the case fails).
    ProtectiveStop,
    /// The twin blew up (non-finite state or a joint past its velocity limit).
    Diverged,
    /// An error stopped the case (its recording could not be written).
    Failed,
    /// The case's scenario does not build (a value the scenario refuses).
    Invalid,
}

impl CaseEnding {
    pub fn name(self) -> &'static str {
        match self {
            CaseEnding::Completed => "completed",
            CaseEnding::ProtectiveStop => "protective_stop",
            CaseEnding::Diverged => "diverged",
            CaseEnding::Failed => "failed",
            CaseEnding::Invalid => "invalid",
        }
    }
}

/// One objective of a case, graded from the truth and from the estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectiveCell {
    /// The objective's name, as the summary shows it ("joint_1_s periodic position", its event
    /// windows "joint_1_s periodic position (event 36.5-38.0 s)").
    pub key: String,
    /// Relative RMS error graded from the twin's truth (none: nothing to compare with).
    pub truth: Option<f64>,
    /// Relative RMS error as the controller's estimates see it.
    pub estimate: Option<f64>,
    /// The limit the truth must stay within.
    pub limit: f64,
    /// "pass", "fail", "not_graded" (reference below its floor) or "short" (window cut short).
    pub verdict: String,
}

/// The result of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub case: usize,
    /// The axes' values (field path -> value).
    pub params: serde_json::Map<String, Value>,
    pub ending: CaseEnding,
    /// Why it diverged, failed or is invalid; what tripped at a protective stop.
    pub reason: Option<String>,
    /// Completed, and passed as an experiment ([`patwin::sim::Summary::passed`]: objectives
    /// graded and within their limits, no failing condition).
    pub passed: bool,
    pub objectives: Vec<ObjectiveCell>,
    pub max_wall_force_n: f64,
    pub max_operator_force_n: f64,
    /// The largest fraction of ticks any joint spent at its current limit.
    pub saturation: f64,
    /// The joint of `saturation` (none when no joint saturated).
    pub saturated_joint: Option<String>,
    pub sim_s: f64,
    pub steps: u64,
    /// The case's recording, when one was kept.
    pub recording: Option<String>,
    /// Wall-clock time of the case (s): the one field that differs between runs.
    pub wall_s: f64,
}

impl Row {
    /// A case whose scenario does not build.
    pub fn invalid(case: usize, params: serde_json::Map<String, Value>, reason: String) -> Row {
        Row {
            case,
            params,
            ending: CaseEnding::Invalid,
            reason: Some(reason),
            passed: false,
            objectives: Vec::new(),
            max_wall_force_n: 0.0,
            max_operator_force_n: 0.0,
            saturation: 0.0,
            saturated_joint: None,
            sim_s: 0.0,
            steps: 0,
            recording: None,
            wall_s: 0.0,
        }
    }

    /// The row of a case that ran (`None`: it was interrupted, and has no row).
    pub fn from_summary(
        case: usize,
        params: serde_json::Map<String, Value>,
        s: &Summary,
    ) -> Option<Row> {
        let (ending, reason) = match &s.ending {
            Ending::Completed => (CaseEnding::Completed, None),
            Ending::ProtectiveStop => (
                CaseEnding::ProtectiveStop,
                s.protective_stop.as_ref().map(|t| {
                    format!(
                        "{} {:.1} N at {:.4} s ({})",
                        t.body, t.force_n, t.time_s, t.reason
                    )
                }),
            ),
            Ending::Diverged(r) => (CaseEnding::Diverged, Some(r.clone())),
            Ending::Failed(r) => (CaseEnding::Failed, Some(r.to_string())),
            Ending::Interrupted => return None,
        };
        let objectives = s
            .objectives
            .iter()
            .map(|o| ObjectiveCell {
                key: o.name.clone(),
                truth: o.truth.relative_rms_error,
                estimate: o.estimate.relative_rms_error,
                limit: o.threshold,
                verdict: serde_json::to_value(o.verdict)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default(),
            })
            .collect();
        let worst = s
            .saturation
            .iter()
            .filter(|x| x.ticks > 0)
            .max_by(|a, b| a.fraction.total_cmp(&b.fraction));
        Some(Row {
            case,
            params,
            // A stop the scenario expects is part of a pass, as in `run` and `verify`.
            passed: s.passed(),
            ending,
            reason,
            objectives,
            max_wall_force_n: s.max_wall_force_n,
            max_operator_force_n: s.max_operator_force_n,
            saturation: worst.map_or(0.0, |x| x.fraction),
            saturated_joint: worst.map(|x| x.joint.clone()),
            sim_s: s.sim_seconds,
            steps: s.steps,
            recording: s.recording.as_ref().map(|r| r.path.clone()),
            wall_s: s.wall_seconds,
        })
    }

    /// The row as one line of JSON (no newline).
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// A metric of this row by name: an objective's key (its truth error), `<key> estimate`,
    /// `max_operator_force_n`, `max_wall_force_n` or `saturation`.
    pub fn metric(&self, name: &str) -> Option<f64> {
        match name {
            "max_operator_force_n" => Some(self.max_operator_force_n),
            "max_wall_force_n" => Some(self.max_wall_force_n),
            "saturation" => Some(self.saturation),
            _ => {
                if let Some(key) = name.strip_suffix(" estimate") {
                    return self.objective(key)?.estimate;
                }
                self.objective(name)?.truth
            }
        }
    }

    /// The objective with this key.
    pub fn objective(&self, key: &str) -> Option<&ObjectiveCell> {
        self.objectives.iter().find(|o| o.key == key)
    }
}

/// The results as CSV: a header and one line per row, in the rows' order. `axes` are the
/// parameter columns, in axis order; the objective columns are the union of the rows'
/// objectives in order of first appearance.
pub fn to_csv(rows: &[Row], axes: &[String]) -> String {
    let mut keys: Vec<&str> = Vec::new();
    for r in rows {
        for o in &r.objectives {
            if !keys.contains(&o.key.as_str()) {
                keys.push(&o.key);
            }
        }
    }
    let mut header: Vec<String> = vec!["case".into()];
    header.extend(axes.iter().cloned());
    header.extend(["ending", "reason", "passed"].map(String::from));
    for k in &keys {
        for part in ["truth", "estimate", "limit", "verdict"] {
            header.push(format!("{k} {part}"));
        }
    }
    header.extend(
        [
            "max_wall_force_n",
            "max_operator_force_n",
            "saturation",
            "saturated_joint",
            "sim_s",
            "steps",
            "recording",
            "wall_s",
        ]
        .map(String::from),
    );
    let mut out = csv_line(&header);
    for r in rows {
        let mut f: Vec<String> = vec![r.case.to_string()];
        for a in axes {
            f.push(r.params.get(a).map(value_text).unwrap_or_default());
        }
        f.push(r.ending.name().into());
        f.push(r.reason.clone().unwrap_or_default());
        f.push(r.passed.to_string());
        for k in &keys {
            match r.objective(k) {
                Some(o) => {
                    f.push(opt(o.truth));
                    f.push(opt(o.estimate));
                    f.push(o.limit.to_string());
                    f.push(o.verdict.clone());
                }
                None => f.extend(std::iter::repeat_n(String::new(), 4)),
            }
        }
        f.push(r.max_wall_force_n.to_string());
        f.push(r.max_operator_force_n.to_string());
        f.push(r.saturation.to_string());
        f.push(r.saturated_joint.clone().unwrap_or_default());
        f.push(r.sim_s.to_string());
        f.push(r.steps.to_string());
        f.push(r.recording.clone().unwrap_or_default());
        f.push(r.wall_s.to_string());
        out.push_str(&csv_line(&f));
    }
    out
}

fn opt(x: Option<f64>) -> String {
    x.map(|x| x.to_string()).unwrap_or_default()
}

fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// One CSV line (RFC 4180 quoting).
fn csv_line(fields: &[String]) -> String {
    let mut line = fields
        .iter()
        .map(|f| {
            if f.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", f.replace('"', "\"\""))
            } else {
                f.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(",");
    line.push('\n');
    line
}
