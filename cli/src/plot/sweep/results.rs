//! The sweep's results as a study: the axes (their values in the order the cases met them),
//! the metrics (one case's value, limit and verdict), the force limits, and which axes the
//! figure draws its cases over.

use std::collections::HashMap;
use std::path::Path;

use serde_json::Value;

use super::SweepPlotOptions;
use crate::plot::axis::compact;
use crate::sweep::path::FieldPath;
use crate::sweep::runner::{JOURNAL, MANIFEST};
use crate::sweep::spec::{AxisSpec, RandomSpec, Spacing};
use crate::sweep::{CaseEnding, Manifest, ObjectiveCell, Row};
use patwin::contact::SafetyParams;

// ---------------------------------------------------------------------------------------------
// Metrics

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Force {
    Operator,
    Wall,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Kind {
    /// An objective's key (or `<key> @event`), graded from the truth or the estimate.
    Objective {
        key: String,
        estimate: bool,
    },
    Force(Force),
    Saturation,
}

#[derive(Debug, Clone)]
pub(super) struct Metric {
    pub(super) name: String,
    pub(super) kind: Kind,
}

/// One case's value of a metric, in the figure's units.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Eval {
    pub(super) value: Option<f64>,
    pub(super) limit: Option<f64>,
    /// Some(true): fails; Some(false): passes; None: not graded.
    pub(super) fail: Option<bool>,
}

impl Metric {
    pub(super) fn parse(name: &str) -> Metric {
        let kind = match name {
            "max_operator_force_n" => Kind::Force(Force::Operator),
            "max_wall_force_n" => Kind::Force(Force::Wall),
            "saturation" => Kind::Saturation,
            _ => match name.strip_suffix(" estimate") {
                Some(key) => Kind::Objective {
                    key: key.to_string(),
                    estimate: true,
                },
                None => Kind::Objective {
                    key: name.to_string(),
                    estimate: false,
                },
            },
        };
        Metric {
            name: name.to_string(),
            kind,
        }
    }

    /// The objective of a row this metric names (`@event`: the event window's).
    pub(super) fn objective<'r>(&self, row: &'r Row) -> Option<&'r ObjectiveCell> {
        let Kind::Objective { key, .. } = &self.kind else {
            return None;
        };
        if let Some(o) = row.objective(key) {
            return Some(o);
        }
        let base = key.strip_suffix("@event")?.trim_end();
        let prefix = format!("{base} (event ");
        row.objectives.iter().find(|o| o.key.starts_with(&prefix))
    }

    /// Whether any row has this metric.
    pub(super) fn known(&self, rows: &[Row]) -> bool {
        match self.kind {
            Kind::Objective { .. } => rows.iter().any(|r| self.objective(r).is_some()),
            _ => true,
        }
    }

    pub(super) fn eval(&self, row: &Row, limits: &ForceLimits) -> Eval {
        if !has_result(row) {
            return Eval::default();
        }
        match &self.kind {
            Kind::Objective { estimate, .. } => {
                let Some(o) = self.objective(row) else {
                    return Eval::default();
                };
                let v = if *estimate { o.estimate } else { o.truth };
                Eval {
                    value: v.filter(|v| v.is_finite()).map(|v| 100.0 * v),
                    limit: Some(100.0 * o.limit),
                    fail: match o.verdict.as_str() {
                        "fail" => Some(true),
                        "pass" => Some(false),
                        _ => None,
                    },
                }
            }
            Kind::Force(f) => {
                let v = match f {
                    Force::Operator => row.max_operator_force_n,
                    Force::Wall => row.max_wall_force_n,
                };
                let value = Some(v).filter(|v| v.is_finite());
                let limit = limits.of(*f, row);
                Eval {
                    value,
                    limit,
                    fail: match (value, limit) {
                        (Some(v), Some(l)) => Some(v > l),
                        _ => None,
                    },
                }
            }
            Kind::Saturation => Eval {
                value: Some(100.0 * row.saturation).filter(|v| v.is_finite()),
                limit: None,
                fail: None,
            },
        }
    }

    /// The unit axis' text.
    pub(super) fn unit(&self) -> &'static str {
        match self.kind {
            Kind::Objective {
                estimate: false, ..
            } => "relative RMS error, truth (%)",
            Kind::Objective { estimate: true, .. } => "relative RMS error, estimate (%)",
            Kind::Force(Force::Operator) => "max operator force (N)",
            Kind::Force(Force::Wall) => "max wall force (N)",
            Kind::Saturation => "ticks at a current limit (%)",
        }
    }

    pub(super) fn unit_short(&self) -> &'static str {
        match self.kind {
            Kind::Force(_) => "N",
            _ => "%",
        }
    }

    /// Whether the metric has a limit at all (objectives; forces with a limit).
    pub(super) fn graded(&self, limits: &ForceLimits) -> bool {
        match self.kind {
            Kind::Objective { .. } => true,
            Kind::Force(f) => limits.any(f),
            Kind::Saturation => false,
        }
    }
}

/// A scenario's transient limits (N): the operator's and the wall's.
type Limits = (Option<f64>, Option<f64>);

/// The force limits (N) of the force metrics.
pub(super) struct ForceLimits {
    /// Given (`--force-limit`, `plot.force_limit_n`): for both forces.
    pub(super) given: Option<f64>,
    /// The scenario's, for every case alike.
    pub(super) operator: Option<f64>,
    pub(super) wall: Option<f64>,
    /// The scenario's (operator, wall) per case with a result, by case id, when an axis sets
    /// a `safety` field.
    pub(super) per_case: Option<HashMap<usize, Limits>>,
}

impl ForceLimits {
    /// The limits of `rows` (the journal `journal`): an error naming the file and the field
    /// when the manifest's scenario, or a case's with its `safety` values, does not parse.
    pub(super) fn new(
        manifest: &Manifest,
        manifest_file: &Path,
        journal: &Path,
        rows: &[Row],
        given: Option<f64>,
    ) -> anyhow::Result<ForceLimits> {
        let base = &manifest.scenario;
        let (operator, wall) = safety_limits(base)
            .map_err(|e| anyhow::anyhow!("{}: scenario: {e}", manifest_file.display()))?;
        let safety_axes: Vec<(String, bool)> = manifest
            .sweep
            .axes
            .iter()
            .filter(|a| a.path == "safety" || a.path.starts_with("safety."))
            .map(|a| (a.path.clone(), a.scale))
            .collect();
        let per_case = if safety_axes.is_empty() {
            None
        } else {
            let mut limits = HashMap::new();
            // A case without a result has no limit to draw (and may not have built at all).
            for row in rows.iter().filter(|r| has_result(r)) {
                let s = case_scenario(base, &safety_axes, row).map_err(|e| {
                    anyhow::anyhow!("{}: case {}: {e}", journal.display(), row.case)
                })?;
                let l = safety_limits(&s).map_err(|e| {
                    anyhow::anyhow!(
                        "{}: case {}: the scenario with the case's {} does not parse: {e}",
                        journal.display(),
                        row.case,
                        safety_axes
                            .iter()
                            .map(|(p, _)| p.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })?;
                limits.insert(row.case, l);
            }
            Some(limits)
        };
        Ok(ForceLimits {
            given,
            operator,
            wall,
            per_case,
        })
    }

    /// The limit of force `f` for `row` (a row with a result).
    pub(super) fn of(&self, f: Force, row: &Row) -> Option<f64> {
        if self.given.is_some() {
            return self.given;
        }
        let (operator, wall) = match &self.per_case {
            Some(limits) => limits.get(&row.case).copied().unwrap_or((None, None)),
            None => (self.operator, self.wall),
        };
        match f {
            Force::Operator => operator,
            Force::Wall => wall,
        }
    }

    pub(super) fn any(&self, f: Force) -> bool {
        self.given.is_some()
            || self.per_case.is_some()
            || match f {
                Force::Operator => self.operator.is_some(),
                Force::Wall => self.wall.is_some(),
            }
    }
}

/// Whether a case has a result to draw (it did not diverge, was valid and did not fail).
pub(super) fn has_result(row: &Row) -> bool {
    !matches!(
        row.ending,
        CaseEnding::Diverged | CaseEnding::Invalid | CaseEnding::Failed
    )
}

/// The base scenario with a case's values of the `safety` axes (path, scale) written in; an
/// error names the axis for a value the case lacks or that does not fit the scenario (a
/// results table that does not match its manifest), never the base's value in its place.
fn case_scenario(base: &Value, safety_axes: &[(String, bool)], row: &Row) -> anyhow::Result<Value> {
    let mut s = base.clone();
    for (path, scale) in safety_axes {
        let p = FieldPath::parse(path).map_err(|e| anyhow::anyhow!("axis {path}: {e}"))?;
        let v = row
            .params
            .get(path)
            .ok_or_else(|| anyhow::anyhow!("no value of the axis {path}"))?;
        let v = if *scale {
            match (p.get(&s).and_then(Value::as_f64), v.as_f64()) {
                (Some(b), Some(k)) => Value::from(b * k),
                _ => anyhow::bail!("axis {path}: {v} does not scale the scenario's value"),
            }
        } else {
            v.clone()
        };
        p.set(&mut s, v)
            .map_err(|e| anyhow::anyhow!("axis {path}: {e}"))?;
    }
    Ok(s)
}

/// The transient limits (operator, wall) of a scenario's JSON, with the scenario's defaults
/// where it gives none; an error naming the field for a `safety` block or a body region that
/// does not parse (never its defaults in its place).
fn safety_limits(scenario: &Value) -> anyhow::Result<Limits> {
    let s: SafetyParams = match scenario.get("safety") {
        Some(v) => serde_json::from_value(v.clone()).map_err(|e| anyhow::anyhow!("safety: {e}"))?,
        None => SafetyParams::default(),
    };
    let region = match scenario.pointer("/operator/body_region") {
        Some(r) => serde_json::from_value(r.clone())
            .map_err(|e| anyhow::anyhow!("operator.body_region: {e}"))?,
        None => Default::default(),
    };
    Ok((
        s.operator.resolve(region).map(|l| l.transient_n),
        s.wall.map(|l| l.transient_n),
    ))
}

// ---------------------------------------------------------------------------------------------
// Axes

#[derive(Debug, Clone)]
pub(super) struct AxisInfo {
    pub(super) path: String,
    pub(super) label: String,
    pub(super) scale: bool,
    pub(super) random: bool,
    pub(super) log: bool,
    /// The values in the order the cases met them.
    pub(super) values: Vec<Value>,
    /// Their tick labels.
    pub(super) texts: Vec<String>,
}

impl AxisInfo {
    pub(super) fn new(path: &str, spec: Option<&AxisSpec>, rows: &[Row]) -> AxisInfo {
        let mut values: Vec<Value> = Vec::new();
        for r in rows {
            let v = r.params.get(path).cloned().unwrap_or(Value::Null);
            if !values.contains(&v) {
                values.push(v);
            }
        }
        let texts = value_texts(&values);
        let log = spec.is_some_and(|s| {
            s.range.is_some_and(|r| r.spacing == Spacing::Log)
                || matches!(s.random, Some(RandomSpec::LogUniform { .. }))
        });
        AxisInfo {
            path: path.to_string(),
            label: spec
                .and_then(|s| s.label.clone())
                .unwrap_or_else(|| path.to_string()),
            scale: spec.is_some_and(|s| s.scale),
            random: spec.is_some_and(|s| s.random.is_some()),
            log,
            values,
            texts,
        }
    }

    /// The axis' title in a figure.
    pub(super) fn title(&self) -> String {
        if self.scale {
            format!("{} (× scenario value)", self.label)
        } else {
            self.label.clone()
        }
    }

    pub(super) fn index(&self, row: &Row) -> usize {
        let v = row.params.get(&self.path).unwrap_or(&Value::Null);
        self.values.iter().position(|x| x == v).unwrap_or(0)
    }

    /// The values as numbers, if they all are.
    pub(super) fn numbers(&self) -> Option<Vec<f64>> {
        self.values.iter().map(Value::as_f64).collect()
    }

    /// `label = value` for a legend (a scale axis: `label ×value`); without a label, the
    /// path's last key.
    pub(super) fn legend(&self, i: usize) -> String {
        let name = if self.label == self.path {
            self.path.rsplit('.').next().unwrap_or(&self.path)
        } else {
            &self.label
        };
        if self.scale {
            format!("{name} ×{}", self.texts[i])
        } else {
            format!("{name} = {}", self.texts[i])
        }
    }
}

/// Tick labels of axis values: numbers compact (with the digits that tell them apart),
/// strings as they are, `null` (the scenario's default) as "default".
pub(super) fn value_texts(values: &[Value]) -> Vec<String> {
    for digits in 3..=10 {
        let texts: Vec<String> = values.iter().map(|v| value_text(v, digits)).collect();
        let distinct = texts
            .iter()
            .enumerate()
            .all(|(i, t)| !texts[..i].contains(t));
        if distinct || digits == 10 {
            return texts;
        }
    }
    unreachable!()
}

fn value_text(v: &Value, digits: usize) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) => compact(x, digits),
            None => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Null => "default".into(),
        other => other.to_string(),
    }
}

// ---------------------------------------------------------------------------------------------
// The study: what to draw

/// The two axes of a heatmap (indices into the study's axes): across and up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Grid {
    pub(super) x: usize,
    pub(super) y: usize,
}

/// The axes a figure draws its cases over: one (each metric against x) or two (heatmaps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Plane {
    Line { x: usize },
    Heat(Grid),
}

impl Plane {
    /// The axis across.
    pub(super) fn x(self) -> usize {
        match self {
            Plane::Line { x } | Plane::Heat(Grid { x, .. }) => x,
        }
    }

    /// The axis up, for heatmaps.
    pub(super) fn y(self) -> Option<usize> {
        match self {
            Plane::Line { .. } => None,
            Plane::Heat(g) => Some(g.y),
        }
    }
}

/// The sweep's results to draw: the rows, the axes, the metrics and their limits.
pub(super) struct Study<'a> {
    pub(super) name: String,
    pub(super) manifest: &'a Manifest,
    pub(super) rows: &'a [Row],
    pub(super) axes: Vec<AxisInfo>,
    pub(super) plane: Plane,
    pub(super) metrics: Vec<Metric>,
    pub(super) limits: ForceLimits,
}

impl<'a> Study<'a> {
    pub(super) fn new(
        dir: &Path,
        manifest: &'a Manifest,
        rows: &'a [Row],
        opts: &SweepPlotOptions,
    ) -> anyhow::Result<Study<'a>> {
        let manifest_file = dir.join(MANIFEST);
        let plot = manifest.sweep.plot.as_ref();
        let axes: Vec<AxisInfo> = manifest
            .axes
            .iter()
            .map(|p| AxisInfo::new(p, manifest.sweep.axes.iter().find(|a| &a.path == p), rows))
            .collect();
        if axes.is_empty() {
            anyhow::bail!("{}: the sweep has no axes", manifest_file.display());
        }
        let list = || {
            axes.iter()
                .map(|a| a.path.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let find = |flag: &str, path: &str| -> anyhow::Result<usize> {
            axes.iter().position(|a| a.path == path).ok_or_else(|| {
                anyhow::anyhow!(
                    "{flag} {path}: not an axis of this sweep (its axes: {})",
                    list()
                )
            })
        };
        let in_file = |field: &str| format!("{field} in {}", manifest_file.display());
        let x = match (&opts.x, plot.and_then(|p| p.x.as_ref())) {
            (Some(p), _) => find("--x", p)?,
            (None, Some(p)) => find(&in_file("plot.x"), p)?,
            (None, None) => 0,
        };
        let y = match opts.y.as_deref() {
            Some("none") => None,
            Some(p) => {
                let y = find("--y", p)?;
                if y == x {
                    anyhow::bail!(
                        "--y {p}: the same axis as across (--x); give another axis up (its \
                         axes: {}), or --y none for lines",
                        list()
                    );
                }
                Some(y)
            }
            None => match plot.and_then(|p| p.y.as_ref()) {
                Some(p) if find("", p).is_ok_and(|y| y != x) => Some(find("", p)?),
                _ => (0..axes.len()).find(|&i| i != x && !axes[i].random),
            },
        };
        let (names, source) = if !opts.metrics.is_empty() {
            (opts.metrics.clone(), "--metric".to_string())
        } else if let Some(p) = plot.filter(|p| !p.metrics.is_empty()) {
            (p.metrics.clone(), in_file("plot.metrics"))
        } else {
            anyhow::bail!(
                "no metric to draw: give --metric NAME (the rows have: {}), or name \
                 plot.metrics in the sweep file (this sweep's copy, {}, has none)",
                available(rows),
                manifest_file.display()
            );
        };
        let mut metrics: Vec<Metric> = Vec::new();
        for n in &names {
            let m = Metric::parse(n.trim());
            if !m.known(rows) {
                anyhow::bail!(
                    "{source} {n:?}: no row has this metric (the rows have: {})",
                    available(rows)
                );
            }
            if !metrics.iter().any(|x| x.name == m.name) {
                metrics.push(m);
            }
        }
        let given = opts.force_limit_n.or(plot.and_then(|p| p.force_limit_n));
        Ok(Study {
            name: manifest.sweep.name.clone(),
            manifest,
            rows,
            limits: ForceLimits::new(manifest, &manifest_file, &dir.join(JOURNAL), rows, given)?,
            axes,
            plane: match y {
                Some(y) => Plane::Heat(Grid { x, y }),
                None => Plane::Line { x },
            },
            metrics,
        })
    }

    /// The figure's title.
    pub(super) fn title(&self) -> String {
        let passed = self.rows.iter().filter(|r| r.passed).count();
        let cases = if self.rows.len() < self.manifest.cases {
            format!("{} of {} cases", self.rows.len(), self.manifest.cases)
        } else {
            format!("{} cases", self.rows.len())
        };
        let shard = self
            .manifest
            .shard
            .map(|s| format!(" (shard {}/{})", s.index, s.count))
            .unwrap_or_default();
        format!("sweep {}{shard}: {cases}, {passed} pass", self.name)
    }

    /// The axes other than x and y.
    pub(super) fn others(&self) -> Vec<usize> {
        let (x, y) = (self.plane.x(), self.plane.y());
        (0..self.axes.len())
            .filter(|&i| i != x && Some(i) != y)
            .collect()
    }

    /// The heatmap's axes: across and up.
    pub(super) fn grid_axes(&self, grid: Grid) -> (&AxisInfo, &AxisInfo) {
        (&self.axes[grid.x], &self.axes[grid.y])
    }
}

/// The metrics the rows have, for an error message.
fn available(rows: &[Row]) -> String {
    let mut names: Vec<String> = vec![
        "max_operator_force_n".into(),
        "max_wall_force_n".into(),
        "saturation".into(),
    ];
    for r in rows {
        for o in &r.objectives {
            if !names.contains(&o.key) {
                names.push(o.key.clone());
            }
        }
    }
    let objectives = names.len() > 3;
    let mut s = names
        .iter()
        .map(|n| format!("{n:?}"))
        .collect::<Vec<_>>()
        .join(", ");
    if objectives {
        s.push_str("; an objective's \"<name> estimate\" for the controller's view");
    }
    s
}

/// What the cases of one cell or point add up to: the worst value, and fail if any fails.
#[derive(Debug, Clone, Default)]
pub(super) struct Agg {
    pub(super) value: Option<f64>,
    pub(super) fail: Option<bool>,
    pub(super) cases: usize,
    pub(super) stops: usize,
    pub(super) limits: Vec<f64>,
}

impl Agg {
    pub(super) fn add(&mut self, e: Eval, row: &Row) {
        self.cases += 1;
        if row.ending == CaseEnding::ProtectiveStop {
            self.stops += 1;
        }
        if let Some(v) = e.value {
            self.value = Some(self.value.map_or(v, |w| w.max(v)));
        }
        if e.value.is_some() {
            self.fail = match (self.fail, e.fail) {
                (Some(true), _) | (_, Some(true)) => Some(true),
                (Some(false), _) | (_, Some(false)) => Some(false),
                _ => None,
            };
        }
        if let Some(l) = e.limit
            && !self.limits.contains(&l)
        {
            self.limits.push(l);
        }
    }
}

/// Why cases have no value, as "2 diverged, 1 invalid".
pub(super) fn missing_note(
    metric: &Metric,
    rows: &[&Row],
    limits: &ForceLimits,
) -> (usize, String) {
    let mut counts: Vec<(&str, usize)> = Vec::new();
    let mut n = 0;
    for r in rows {
        if metric.eval(r, limits).value.is_some() {
            continue;
        }
        n += 1;
        let why = match r.ending {
            CaseEnding::Diverged | CaseEnding::Invalid | CaseEnding::Failed => r.ending.name(),
            _ => "not graded",
        };
        match counts.iter_mut().find(|(w, _)| *w == why) {
            Some(c) => c.1 += 1,
            None => counts.push((why, 1)),
        }
    }
    let text = counts
        .iter()
        .map(|(w, c)| format!("{c} {w}"))
        .collect::<Vec<_>>()
        .join(", ");
    (n, text)
}

/// "5 %", "5-10 %" for the limits of a panel.
pub(super) fn limits_text(limits: &[f64], unit: &str) -> String {
    let lo = limits.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = limits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if limits.is_empty() {
        String::new()
    } else if lo == hi {
        format!("{} {unit}", compact(lo, 3))
    } else {
        format!("{}-{} {unit}", compact(lo, 3), compact(hi, 3))
    }
}
