//! `patwin sweep plot`: a figure of a sweep's results (`DIR/results.jsonl` and `DIR/sweep.json`).
//!
//! - Over two axes (x across, y up): one heatmap per metric, side by side. The cells sit on a
//!   regular grid indexed by the axes' values in the order the cases met them (the sweep's
//!   value order), coloured by the metric (objectives in percent of relative RMS error, forces
//!   in N, saturation in percent of the ticks) with a colour bar. A thick line along the cell
//!   edges separates the cells that pass from those that fail, and the limit is marked on the
//!   colour bar. A cell without a value (the case diverged, was invalid or failed, or the
//!   objective was not graded) is grey with a cross. Cells that several cases share (a third
//!   axis, random samples) show the worst (largest) value, and fail when any case fails.
//! - Over one axis: each metric against x (circles joined by a line) with its limit (a dashed
//!   line of each case's limit for an objective, a horizontal line for a force); one line per
//!   combination of the other grid axes' values, the worst over random axes.
//!
//! Metrics: an objective's name as the summary shows it (its truth's relative RMS error),
//! `<name> estimate` (the controller's own view), `<name> @event` for its event window
//! (`<name> (event 36.3-39.1 s)`), `max_operator_force_n`, `max_wall_force_n` and
//! `saturation`. An objective fails where its verdict is "fail"; a force where it exceeds the
//! force limit: the one given, else the sweep file's `plot.force_limit_n`, else the scenario's
//! transient limit (`safety.operator.transient_n`, the ISO/TS 15066 hand's 280 N when the
//! scenario names none; `safety.wall.transient_n`, none by default).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde_json::Value;

use super::render::{self, FONT, Figure, HLine, Line, Mark, Panel, colors};
use crate::sweep::journal;
use crate::sweep::path::FieldPath;
use crate::sweep::runner::MANIFEST;
use crate::sweep::spec::{AxisSpec, RandomSpec, Spacing};
use crate::sweep::{CaseEnding, Manifest, ObjectiveCell, Row};
use patwin::contact::SafetyParams;

/// Colour of the pass/fail boundary (and of the limit on the colour bar).
pub const BOUNDARY: RGBColor = RGBColor(228, 26, 28);
/// Colour of a cell without a value.
pub const NO_VALUE: RGBColor = RGBColor(205, 205, 205);
/// Thickness of the pass/fail boundary (px), centred on the cell edge.
pub const BOUNDARY_WIDTH: i32 = 5;

/// What to draw; `None` and empty fields take the sweep file's `plot` settings or defaults.
#[derive(Debug, Clone, Default)]
pub struct SweepPlotOptions {
    /// Metrics, one panel each (default: the sweep file's `plot.metrics`).
    pub metrics: Vec<String>,
    /// The axis across (default `plot.x`, else the first axis).
    pub x: Option<String>,
    /// The axis up (default `plot.y`, else the first other grid axis); `"none"`: no axis up,
    /// each metric against x.
    pub y: Option<String>,
    /// The PNG file (default `DIR/<sweep name>.png`).
    pub out: Option<PathBuf>,
    /// The force limit of the force metrics (N; default `plot.force_limit_n`, else the
    /// scenario's transient limit).
    pub force_limit_n: Option<f64>,
}

/// The figure written.
#[derive(Debug, Clone)]
pub struct SweepFigure {
    pub file: PathBuf,
    /// Width and height (px).
    pub size: (u32, u32),
    /// The axes drawn (paths): across, and up for heatmaps.
    pub x: String,
    pub y: Option<String>,
    pub metrics: Vec<String>,
    /// Where each heatmap's cells are (none for a line figure).
    pub heatmaps: Vec<HeatmapLayout>,
}

/// Where a heatmap's cells are in the figure.
#[derive(Debug, Clone)]
pub struct HeatmapLayout {
    pub metric: String,
    /// The x values' tick labels, left to right, and the y values', bottom to top.
    pub x_ticks: Vec<String>,
    pub y_ticks: Vec<String>,
    /// Pixel x of the cell edges, left to right (`x_ticks.len() + 1` of them).
    pub x_edges: Vec<i32>,
    /// Pixel y of the cell edges, bottom to top (`y_ticks.len() + 1` of them; decreasing).
    pub y_edges: Vec<i32>,
}

impl HeatmapLayout {
    /// Cell (ix, iy) (iy = 0 the bottom row) as (left, top, right, bottom) pixels; the right
    /// and bottom edges belong to the next cells.
    pub fn cell(&self, ix: usize, iy: usize) -> (i32, i32, i32, i32) {
        (
            self.x_edges[ix],
            self.y_edges[iy + 1],
            self.x_edges[ix + 1],
            self.y_edges[iy],
        )
    }
}

/// Reads the sweep's results in `dir` and writes its figure.
pub fn plot_sweep(dir: &Path, opts: &SweepPlotOptions) -> anyhow::Result<SweepFigure> {
    let manifest = Manifest::read(dir)?;
    let rows = journal::read_results(dir)?;
    let study = Study::new(dir, &manifest, &rows, opts)?;
    let file = match &opts.out {
        Some(f) => f.clone(),
        None => dir.join(format!("{}.png", file_safe(&manifest.sweep.name))),
    };
    if file
        .extension()
        .is_none_or(|e| !e.eq_ignore_ascii_case("png"))
    {
        anyhow::bail!(
            "--out {}: the figure is a PNG: name the file *.png",
            file.display()
        );
    }
    let (size, heatmaps) = match study.y {
        Some(_) => draw_heatmaps(&study, &file)?,
        None => (draw_lines(&study, &file)?, Vec::new()),
    };
    Ok(SweepFigure {
        file,
        size,
        x: study.axes[study.x].path.clone(),
        y: study.y.map(|y| study.axes[y].path.clone()),
        metrics: study.metrics.iter().map(|m| m.name.clone()).collect(),
        heatmaps,
    })
}

/// A file name from a sweep's name.
fn file_safe(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "sweep".into() } else { s }
}

// ---------------------------------------------------------------------------------------------
// Metrics

#[derive(Debug, Clone, Copy, PartialEq)]
enum Force {
    Operator,
    Wall,
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    /// An objective's key (or `<key> @event`), graded from the truth or the estimate.
    Objective {
        key: String,
        estimate: bool,
    },
    Force(Force),
    Saturation,
}

#[derive(Debug, Clone)]
struct Metric {
    name: String,
    kind: Kind,
}

/// One case's value of a metric, in the figure's units.
#[derive(Debug, Clone, Copy, Default)]
struct Eval {
    value: Option<f64>,
    limit: Option<f64>,
    /// Some(true): fails; Some(false): passes; None: not graded.
    fail: Option<bool>,
}

impl Metric {
    fn parse(name: &str) -> Metric {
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
    fn objective<'r>(&self, row: &'r Row) -> Option<&'r ObjectiveCell> {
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
    fn known(&self, rows: &[Row]) -> bool {
        match self.kind {
            Kind::Objective { .. } => rows.iter().any(|r| self.objective(r).is_some()),
            _ => true,
        }
    }

    fn eval(&self, row: &Row, limits: &ForceLimits) -> Eval {
        if matches!(
            row.ending,
            CaseEnding::Diverged | CaseEnding::Invalid | CaseEnding::Failed
        ) {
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
    fn unit(&self) -> &'static str {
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

    fn unit_short(&self) -> &'static str {
        match self.kind {
            Kind::Force(_) => "N",
            _ => "%",
        }
    }

    /// Whether the metric has a limit at all (objectives; forces with a limit).
    fn graded(&self, limits: &ForceLimits) -> bool {
        match self.kind {
            Kind::Objective { .. } => true,
            Kind::Force(f) => limits.any(f),
            Kind::Saturation => false,
        }
    }
}

/// The force limits (N) of the force metrics.
struct ForceLimits {
    /// Given (`--force-limit`, `plot.force_limit_n`): for both forces.
    given: Option<f64>,
    /// The scenario's, for every case alike.
    operator: Option<f64>,
    wall: Option<f64>,
    /// The scenario's, per case, when an axis sets a `safety` field.
    per_case: Option<(Value, Vec<(String, bool)>)>,
}

impl ForceLimits {
    fn new(manifest: &Manifest, given: Option<f64>) -> anyhow::Result<ForceLimits> {
        let base = &manifest.scenario;
        let (operator, wall) = safety_limits(base)?;
        let safety_axes: Vec<(String, bool)> = manifest
            .sweep
            .axes
            .iter()
            .filter(|a| a.path == "safety" || a.path.starts_with("safety."))
            .map(|a| (a.path.clone(), a.scale))
            .collect();
        Ok(ForceLimits {
            given,
            operator,
            wall,
            per_case: (!safety_axes.is_empty()).then(|| (base.clone(), safety_axes)),
        })
    }

    fn of(&self, f: Force, row: &Row) -> Option<f64> {
        if self.given.is_some() {
            return self.given;
        }
        let (operator, wall) = match &self.per_case {
            Some((base, axes)) => {
                let mut s = base.clone();
                for (path, scale) in axes {
                    let (Ok(p), Some(v)) = (FieldPath::parse(path), row.params.get(path)) else {
                        continue;
                    };
                    let v = if *scale {
                        match (p.get(&s).and_then(Value::as_f64), v.as_f64()) {
                            (Some(b), Some(k)) => Value::from(b * k),
                            _ => continue,
                        }
                    } else {
                        v.clone()
                    };
                    let _ = p.set(&mut s, v);
                }
                // A case whose safety values do not parse could not build: it has no result,
                // and so no limit to draw (not the defaults).
                safety_limits(&s).unwrap_or((None, None))
            }
            None => (self.operator, self.wall),
        };
        match f {
            Force::Operator => operator,
            Force::Wall => wall,
        }
    }

    fn any(&self, f: Force) -> bool {
        self.given.is_some()
            || self.per_case.is_some()
            || match f {
                Force::Operator => self.operator.is_some(),
                Force::Wall => self.wall.is_some(),
            }
    }
}

/// The transient limits (operator, wall) of a scenario's JSON, with the scenario's defaults
/// where it gives none; an error naming the field for a `safety` block or a body region that
/// does not parse (never its defaults in its place).
fn safety_limits(scenario: &Value) -> anyhow::Result<(Option<f64>, Option<f64>)> {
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
struct AxisInfo {
    path: String,
    label: String,
    scale: bool,
    random: bool,
    log: bool,
    /// The values in the order the cases met them.
    values: Vec<Value>,
    /// Their tick labels.
    texts: Vec<String>,
}

impl AxisInfo {
    fn new(path: &str, spec: Option<&AxisSpec>, rows: &[Row]) -> AxisInfo {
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
    fn title(&self) -> String {
        if self.scale {
            format!("{} (× scenario value)", self.label)
        } else {
            self.label.clone()
        }
    }

    fn index(&self, row: &Row) -> usize {
        let v = row.params.get(&self.path).unwrap_or(&Value::Null);
        self.values.iter().position(|x| x == v).unwrap_or(0)
    }

    /// The values as numbers, if they all are.
    fn numbers(&self) -> Option<Vec<f64>> {
        self.values.iter().map(Value::as_f64).collect()
    }

    /// `label = value` for a legend (a scale axis: `label ×value`); without a label, the
    /// path's last key.
    fn legend(&self, i: usize) -> String {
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
fn value_texts(values: &[Value]) -> Vec<String> {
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

/// A number in at most about `digits` significant digits: `0.5`, `1000`, `15 k`, `2.5 M`,
/// `2.5e-4`.
pub fn compact(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let digits = digits.max(1);
    let plain = |x: f64| -> String {
        let mag = x.abs().log10().floor() as i64;
        let decimals = (digits as i64 - 1 - mag).max(0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" { "0".into() } else { s }
    };
    if !(1e-3..1e12).contains(&a) {
        let s = format!("{v:.prec$e}", prec = digits - 1);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        return format!("{m}e{e}");
    }
    for (unit, name) in [(1e9, "G"), (1e6, "M"), (1e4, "k")] {
        if a >= unit {
            let unit = if name == "k" { 1e3 } else { unit };
            return format!("{} {name}", plain(v / unit));
        }
    }
    plain(v)
}

// ---------------------------------------------------------------------------------------------
// The study: what to draw

struct Study<'a> {
    name: String,
    manifest: &'a Manifest,
    rows: &'a [Row],
    axes: Vec<AxisInfo>,
    x: usize,
    y: Option<usize>,
    metrics: Vec<Metric>,
    limits: ForceLimits,
}

impl<'a> Study<'a> {
    fn new(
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
            limits: ForceLimits::new(manifest, given)
                .map_err(|e| anyhow::anyhow!("{}: scenario: {e}", manifest_file.display()))?,
            axes,
            x,
            y,
            metrics,
        })
    }

    /// The figure's title.
    fn title(&self) -> String {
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
    fn others(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&i| i != self.x && Some(i) != self.y)
            .collect()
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
struct Agg {
    value: Option<f64>,
    fail: Option<bool>,
    cases: usize,
    stops: usize,
    limits: Vec<f64>,
}

impl Agg {
    fn add(&mut self, e: Eval, row: &Row) {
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
fn missing_note(metric: &Metric, rows: &[&Row], limits: &ForceLimits) -> (usize, String) {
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
fn limits_text(limits: &[f64], unit: &str) -> String {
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

// ---------------------------------------------------------------------------------------------
// Heatmaps

/// A colour scale (linear or logarithmic) from `lo` to `hi`.
#[derive(Debug, Clone, Copy)]
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Scale {
    fn new(values: &[f64], limits: &[f64]) -> Scale {
        let (mut lo, mut hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if values.is_empty() {
            (lo, hi) = (0.0, 1.0);
        }
        let log = lo > 0.0 && hi / lo >= 50.0;
        // A limit near the data widens the scale to show where it is.
        for &l in limits {
            let near = if log {
                l > 0.0 && l >= lo / 10.0 && l <= hi * 10.0
            } else {
                let span = (hi - lo).max(0.25 * hi.abs().max(lo.abs()));
                l >= lo - span && l <= hi + span
            };
            if near {
                lo = lo.min(l);
                hi = hi.max(l);
            }
        }
        if !(hi > lo) {
            let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            if lo >= 0.0 && lo - pad < 0.0 {
                hi = lo + pad;
            } else {
                lo -= pad;
                hi += pad;
            }
        }
        Scale { lo, hi, log }
    }

    /// Position of `v` on the scale, 0..1 (clamped).
    fn t(&self, v: f64) -> f64 {
        let t = if self.log {
            (v.max(self.lo).ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    fn contains(&self, v: f64) -> bool {
        v >= self.lo * (1.0 - 1e-9) && v <= self.hi * (1.0 + 1e-9)
    }

    /// Tick values inside the scale.
    fn ticks(&self) -> Vec<f64> {
        if self.log {
            let (a, b) = (
                self.lo.log10().floor() as i32,
                self.hi.log10().ceil() as i32,
            );
            let decades: Vec<f64> = (a..=b)
                .map(|e| 10f64.powi(e))
                .filter(|v| self.contains(*v))
                .collect();
            if decades.len() >= 3 {
                return decades;
            }
            let mut out: Vec<f64> = (a..=b)
                .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
                .filter(|v| self.contains(*v))
                .collect();
            if out.len() < 2 {
                out = vec![self.lo, self.hi];
            }
            out
        } else {
            let step = nice_step((self.hi - self.lo) / 5.0);
            let first = (self.lo / step).ceil() as i64;
            let last = (self.hi / step).floor() as i64;
            (first..=last).map(|k| k as f64 * step).collect()
        }
    }
}

/// A step of 1, 2 or 5 times a power of ten near `raw`.
fn nice_step(raw: f64) -> f64 {
    if !(raw > 0.0 && raw.is_finite()) {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    k * p
}

/// Viridis at `t` in 0..1.
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn luminance(c: RGBColor) -> f64 {
    (0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64) / 255.0
}

/// One metric's heatmap, ready to draw.
struct Heat {
    metric: Metric,
    /// `nx * ny` cells, row by row from the bottom.
    cells: Vec<Agg>,
    scale: Scale,
    limits: Vec<f64>,
    /// Most cases in one cell.
    per_cell: usize,
    missing: (usize, String),
    stops: usize,
    graded: bool,
}

impl Heat {
    fn new(study: &Study, metric: &Metric, nx: usize, ny: usize) -> Heat {
        let (ax, ay) = (&study.axes[study.x], &study.axes[study.y.expect("heatmap")]);
        let mut cells = vec![Agg::default(); nx * ny];
        for r in study.rows {
            let e = metric.eval(r, &study.limits);
            cells[ay.index(r) * nx + ax.index(r)].add(e, r);
        }
        let values: Vec<f64> = cells.iter().filter_map(|c| c.value).collect();
        let mut limits: Vec<f64> = Vec::new();
        for c in &cells {
            for l in &c.limits {
                if !limits.contains(l) {
                    limits.push(*l);
                }
            }
        }
        limits.sort_by(f64::total_cmp);
        let rows: Vec<&Row> = study.rows.iter().collect();
        Heat {
            scale: Scale::new(&values, &limits),
            per_cell: cells.iter().map(|c| c.cases).max().unwrap_or(0),
            missing: missing_note(metric, &rows, &study.limits),
            stops: study
                .rows
                .iter()
                .filter(|r| r.ending == CaseEnding::ProtectiveStop)
                .count(),
            graded: metric.graded(&study.limits),
            metric: metric.clone(),
            cells,
            limits,
        }
    }
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

fn font(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().color(&BLACK)
}

fn text_width(text: &str, size: u32) -> i32 {
    (FONT, size)
        .into_font()
        .box_size(text)
        .map_or(text.len() as i32 * size as i32 / 2, |(w, _)| w as i32)
}

const TICK: u32 = 13;
const TITLE: u32 = 17;
const DESC: u32 = 14;
const HEADER: i32 = 44;

/// Geometry shared by the panels of a heatmap figure (pixels, relative to a panel).
struct Geometry {
    nx: usize,
    ny: usize,
    panel_w: i32,
    panel_h: i32,
    /// Plot area: left, top, width, height.
    left: i32,
    top: i32,
    pw: i32,
    ph: i32,
    /// Every k-th x tick label is written; rotated when they do not fit across.
    x_every: usize,
    x_rotated: bool,
    x_tick_h: i32,
    y_every: usize,
    bar_label_w: i32,
}

fn geometry(study: &Study, heats: &[Heat]) -> Geometry {
    let (ax, ay) = (&study.axes[study.x], &study.axes[study.y.expect("heatmap")]);
    let (nx, ny) = (ax.values.len(), ay.values.len());
    let pw = (nx as i32 * 72).clamp(360, 760);
    let ph = (ny as i32 * 56).clamp(300, 560);
    let cw = pw as f64 / nx as f64;
    let ch = ph as f64 / ny as f64;
    let x_max = ax
        .texts
        .iter()
        .map(|t| text_width(t, TICK))
        .max()
        .unwrap_or(0);
    let y_max = ay
        .texts
        .iter()
        .map(|t| text_width(t, TICK))
        .max()
        .unwrap_or(0);
    let (x_rotated, x_every) = if (x_max + 8) as f64 <= cw {
        (false, 1)
    } else {
        (true, (18.0 / cw).ceil().max(1.0) as usize)
    };
    let x_tick_h = if x_rotated { x_max + 4 } else { 18 };
    let y_every = (18.0 / ch).ceil().max(1.0) as usize;
    let bar_label_w = heats
        .iter()
        .flat_map(|h| h.scale.ticks().into_iter().map(|v| compact(v, 3)))
        .chain(["limit".to_string()])
        .map(|t| text_width(&t, TICK))
        .max()
        .unwrap_or(30);
    let left = 12 + 20 + 8 + y_max + 10;
    let right = 22 + 18 + 8 + bar_label_w + 10 + 20 + 14;
    let top = 32 + 20;
    let bottom = 8 + x_tick_h + 8 + 20 + 12 + 2 * 22 + 8;
    Geometry {
        nx,
        ny,
        panel_w: left + pw + right,
        panel_h: top + ph + bottom,
        left,
        top,
        pw,
        ph,
        x_every,
        x_rotated,
        x_tick_h,
        y_every,
        bar_label_w,
    }
}

fn draw_heatmaps(study: &Study, file: &Path) -> anyhow::Result<((u32, u32), Vec<HeatmapLayout>)> {
    render::register_font();
    let (ax, ay) = (&study.axes[study.x], &study.axes[study.y.expect("heatmap")]);
    let (nx, ny) = (ax.values.len(), ay.values.len());
    let heats: Vec<Heat> = study
        .metrics
        .iter()
        .map(|m| Heat::new(study, m, nx, ny))
        .collect();
    let g = geometry(study, &heats);
    let cols = heats.len().clamp(1, 3);
    let rows = heats.len().div_ceil(cols).max(1);
    let width = (cols as i32 * g.panel_w).max(640) as u32;
    let height = (HEADER + rows as i32 * g.panel_h) as u32;
    let mut layouts = Vec::new();
    let temp = patwin::output::temp_path(file);
    let special = std::fs::metadata(file).is_ok_and(|m| !m.is_file() && !m.is_dir());
    let target = if special { file } else { temp.as_path() };
    let result = (|| -> anyhow::Result<()> {
        let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("drawing failed: {e}");
        let root = BitMapBackend::new(target, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        root.draw(&Text::new(study.title(), (16, 12), font(22)))
            .map_err(|e| err(&e))?;
        for (k, h) in heats.iter().enumerate() {
            let origin = (
                (k % cols) as i32 * g.panel_w,
                HEADER + (k / cols) as i32 * g.panel_h,
            );
            let layout = draw_heat(&root, study, h, &g, origin).map_err(|e| err(&e))?;
            layouts.push(layout);
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    })();
    let result = result.and_then(|()| {
        if special {
            return Ok(());
        }
        std::fs::rename(&temp, file).map_err(|e| anyhow::anyhow!("cannot move it into place: {e}"))
    });
    if let Err(e) = result {
        if !special {
            let _ = std::fs::remove_file(&temp);
        }
        anyhow::bail!("cannot write {}: {e}", file.display());
    }
    Ok(((width, height), layouts))
}

type DrawResult<T> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

fn draw_heat(
    root: &Area,
    study: &Study,
    heat: &Heat,
    g: &Geometry,
    (ox, oy): (i32, i32),
) -> DrawResult<HeatmapLayout> {
    let (ax, ay) = (&study.axes[study.x], &study.axes[study.y.expect("heatmap")]);
    let (nx, ny) = (g.nx, g.ny);
    let (left, top) = (ox + g.left, oy + g.top);
    let (right, bottom) = (left + g.pw, top + g.ph);
    let x_edges: Vec<i32> = (0..=nx)
        .map(|k| left + (k as f64 * g.pw as f64 / nx as f64).round() as i32)
        .collect();
    let y_edges: Vec<i32> = (0..=ny)
        .map(|k| bottom - (k as f64 * g.ph as f64 / ny as f64).round() as i32)
        .collect();
    let layout = HeatmapLayout {
        metric: heat.metric.name.clone(),
        x_ticks: ax.texts.clone(),
        y_ticks: ay.texts.clone(),
        x_edges,
        y_edges,
    };

    // Title and what the cells show.
    let panel_w = g.panel_w;
    let title_size = if text_width(&heat.metric.name, TITLE) + 24 > panel_w {
        DESC
    } else {
        TITLE
    };
    root.draw(&Text::new(
        heat.metric.name.clone(),
        (ox + panel_w / 2, oy + 8),
        font(title_size).pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    let mut note = heat.metric.unit().to_string();
    if heat.per_cell > 1 {
        let over: Vec<String> = study
            .others()
            .iter()
            .map(|&i| study.axes[i].label.clone())
            .collect();
        let worst = format!("{note}; worst of up to {} cases per cell", heat.per_cell);
        let full = format!("{worst} (over {})", over.join(", "));
        note = if !over.is_empty() && text_width(&full, TICK) + 16 <= panel_w {
            full
        } else {
            worst
        };
    }
    root.draw(&Text::new(
        note,
        (ox + panel_w / 2, oy + 8 + 24),
        (FONT, TICK)
            .into_font()
            .color(&RGBColor(70, 70, 70))
            .pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;

    // Cells, with their values written when every value fits in its cell.
    let min_w = (0..nx)
        .map(|ix| layout.x_edges[ix + 1] - layout.x_edges[ix])
        .min()
        .unwrap_or(0);
    let min_h = (0..ny)
        .map(|iy| layout.y_edges[iy] - layout.y_edges[iy + 1])
        .min()
        .unwrap_or(0);
    let write_values = min_h >= 18
        && heat
            .cells
            .iter()
            .filter_map(|c| c.value)
            .all(|v| text_width(&compact(v, 2), 12) + 6 <= min_w);
    for iy in 0..ny {
        for ix in 0..nx {
            let c = &heat.cells[iy * nx + ix];
            let (x0, y0, x1, y1) = layout.cell(ix, iy);
            if c.cases == 0 {
                continue; // no case here: background
            }
            match c.value {
                Some(v) => {
                    let color = viridis(heat.scale.t(v));
                    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], color.filled()))?;
                    let text = compact(v, 2);
                    if write_values {
                        let ink = if luminance(color) > 0.5 { BLACK } else { WHITE };
                        root.draw(&Text::new(
                            text,
                            ((x0 + x1) / 2, (y0 + y1) / 2),
                            (FONT, 12)
                                .into_font()
                                .color(&ink)
                                .pos(Pos::new(HPos::Center, VPos::Center)),
                        ))?;
                    }
                }
                None => {
                    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], NO_VALUE.filled()))?;
                    draw_cross(root, (x0, y0, x1, y1))?;
                }
            }
            if c.stops > 0 && x1 - x0 >= 16 && y1 - y0 >= 12 {
                draw_stop(root, (x1 - 4, y0 + 3))?;
            }
        }
    }
    // Thin grid between cells.
    let grid = RGBColor(255, 255, 255).mix(0.6);
    for &x in &layout.x_edges[1..nx] {
        root.draw(&PathElement::new(vec![(x, top), (x, bottom)], grid))?;
    }
    for &y in &layout.y_edges[1..ny] {
        root.draw(&PathElement::new(vec![(left, y), (right, y)], grid))?;
    }
    // The pass/fail boundary along the cell edges.
    let fails = |ix: usize, iy: usize| heat.cells[iy * nx + ix].fail;
    let half = BOUNDARY_WIDTH / 2;
    for iy in 0..ny {
        for ix in 0..nx {
            let Some(a) = fails(ix, iy) else { continue };
            if ix + 1 < nx
                && let Some(b) = fails(ix + 1, iy)
                && a != b
            {
                let x = layout.x_edges[ix + 1];
                let (_, y0, _, y1) = layout.cell(ix, iy);
                root.draw(&Rectangle::new(
                    [(x - half, y0 - half), (x + half, y1 + half)],
                    BOUNDARY.filled(),
                ))?;
            }
            if iy + 1 < ny
                && let Some(b) = fails(ix, iy + 1)
                && a != b
            {
                let y = layout.y_edges[iy + 1];
                let (x0, _, x1, _) = layout.cell(ix, iy);
                root.draw(&Rectangle::new(
                    [(x0 - half, y - half), (x1 + half, y + half)],
                    BOUNDARY.filled(),
                ))?;
            }
        }
    }
    root.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        RGBColor(90, 90, 90),
    ))?;

    // Tick labels: the values, at the cell centres.
    let tick_color = RGBColor(90, 90, 90);
    for ix in (0..nx).step_by(g.x_every) {
        let (x0, _, x1, _) = layout.cell(ix, 0);
        let cx = (x0 + x1) / 2;
        root.draw(&PathElement::new(
            vec![(cx, bottom), (cx, bottom + 4)],
            tick_color,
        ))?;
        let style = if g.x_rotated {
            font(TICK)
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Right, VPos::Center))
        } else {
            font(TICK).pos(Pos::new(HPos::Center, VPos::Top))
        };
        root.draw(&Text::new(ax.texts[ix].clone(), (cx, bottom + 7), style))?;
    }
    for iy in (0..ny).step_by(g.y_every) {
        let (_, y0, _, y1) = layout.cell(0, iy);
        let cy = (y0 + y1) / 2;
        root.draw(&PathElement::new(
            vec![(left - 4, cy), (left, cy)],
            tick_color,
        ))?;
        root.draw(&Text::new(
            ay.texts[iy].clone(),
            (left - 7, cy),
            font(TICK).pos(Pos::new(HPos::Right, VPos::Center)),
        ))?;
    }
    // Axis titles.
    let x_desc_y = bottom + 8 + g.x_tick_h + 6;
    root.draw(&Text::new(
        ax.title(),
        ((left + right) / 2, x_desc_y),
        font(DESC).pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    root.draw(&Text::new(
        ay.title(),
        (ox + 12 + 10, (top + bottom) / 2),
        font(DESC)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;

    // The colour bar, its ticks and the limit.
    let bx0 = right + 22;
    let bx1 = bx0 + 18;
    for py in top..bottom {
        let t = (bottom - py) as f64 / (bottom - top).max(1) as f64;
        root.draw(&Rectangle::new(
            [(bx0, py), (bx1, py + 1)],
            viridis(t).filled(),
        ))?;
    }
    root.draw(&Rectangle::new(
        [(bx0, top), (bx1, bottom)],
        RGBColor(90, 90, 90),
    ))?;
    let bar_y = |v: f64| bottom - (heat.scale.t(v) * (bottom - top) as f64).round() as i32;
    let mut shown_limits: Vec<f64> = heat
        .limits
        .iter()
        .copied()
        .filter(|l| heat.scale.contains(*l))
        .collect();
    // Limits that differ from case to case (set by the scenario, or by a sweep axis on verdict.threshold): their range, marked at its ends
    // and joined, one label.
    let span = shown_limits.len() > 2;
    if span {
        let (lo, hi) = shown_limits
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &l| {
                (a.min(l), b.max(l))
            });
        shown_limits = vec![lo, hi];
    }
    let limit_ys: Vec<i32> = shown_limits.iter().map(|&l| bar_y(l)).collect();
    for v in heat.scale.ticks() {
        let y = bar_y(v);
        root.draw(&PathElement::new(vec![(bx1, y), (bx1 + 4, y)], tick_color))?;
        if limit_ys.iter().any(|ly| (ly - y).abs() < 14) {
            continue;
        }
        root.draw(&Text::new(
            compact(v, 3),
            (bx1 + 7, y),
            font(TICK).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    if span {
        root.draw(&Rectangle::new(
            [(bx0 - 5, limit_ys[1]), (bx0 - 3, limit_ys[0])],
            BOUNDARY.filled(),
        ))?;
    }
    for (k, &y) in limit_ys.iter().enumerate() {
        root.draw(&Rectangle::new(
            [(bx0 - 5, y - 1), (bx1 + 5, y + 1)],
            BOUNDARY.filled(),
        ))?;
        if span && k == 0 {
            continue;
        }
        root.draw(&Text::new(
            if span { "limits" } else { "limit" },
            (bx1 + 7, y),
            (FONT, TICK)
                .into_font()
                .color(&BOUNDARY)
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    let bar_desc = if heat.scale.log {
        let u = heat.metric.unit();
        format!("{}, log scale)", u.strip_suffix(')').unwrap_or(u))
    } else {
        heat.metric.unit().to_string()
    };
    let bar_desc = if text_width(&bar_desc, DESC) > g.ph + 40 {
        heat.metric.unit_short().to_string()
    } else {
        bar_desc
    };
    root.draw(&Text::new(
        bar_desc,
        (bx1 + 7 + g.bar_label_w + 10 + 10, (top + bottom) / 2),
        font(DESC)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;

    // The legend: the boundary, cells without a value, protective stops.
    let mut items: Vec<(LegendMark, String)> = Vec::new();
    let unit = heat.metric.unit_short();
    if heat.graded {
        let graded: Vec<bool> = heat.cells.iter().filter_map(|c| c.fail).collect();
        let lim = limits_text(&heat.limits, unit);
        let off: Vec<f64> = heat
            .limits
            .iter()
            .copied()
            .filter(|l| !heat.scale.contains(*l))
            .collect();
        let off = if off.is_empty() {
            String::new()
        } else if off.iter().all(|l| *l > heat.scale.hi) {
            ", above the colour scale".into()
        } else {
            ", off the colour scale".into()
        };
        let what = match heat.metric.kind {
            Kind::Objective { .. } => "verdict pass | fail",
            _ => "pass | fail boundary",
        };
        if graded.is_empty() {
            items.push((
                LegendMark::None,
                format!("no graded cell (limit {lim}{off})"),
            ));
        } else if graded.iter().all(|f| *f) {
            items.push((
                LegendMark::None,
                format!("every cell fails (limit {lim}{off})"),
            ));
        } else if graded.iter().all(|f| !*f) {
            items.push((
                LegendMark::None,
                format!("every cell passes (limit {lim}{off})"),
            ));
        } else {
            items.push((LegendMark::Boundary, format!("{what} (limit {lim}{off})")));
        }
    } else if let Kind::Force(f) = heat.metric.kind {
        let body = if f == Force::Wall { "wall" } else { "operator" };
        items.push((
            LegendMark::None,
            format!("no {body} force limit in the scenario"),
        ));
    }
    if heat.missing.0 > 0 {
        items.push((LegendMark::Cross, format!("no value: {}", heat.missing.1)));
    }
    if heat.stops > 0 {
        items.push((
            LegendMark::Stop,
            format!(
                "protective stop ({} case{})",
                heat.stops,
                if heat.stops == 1 { "" } else { "s" }
            ),
        ));
    }
    let mut lx = left;
    let mut ly = x_desc_y + 20 + 14;
    for (mark, text) in items {
        let w = 30 + text_width(&text, TICK) + 18;
        if lx > left && lx + w > ox + panel_w - 10 {
            lx = left;
            ly += 22;
        }
        let cy = ly + 8;
        let tx = match mark {
            LegendMark::None => lx,
            LegendMark::Boundary => {
                root.draw(&Rectangle::new(
                    [(lx, cy - half), (lx + 22, cy + half)],
                    BOUNDARY.filled(),
                ))?;
                lx + 30
            }
            LegendMark::Cross => {
                let r = (lx + 2, cy - 8, lx + 20, cy + 8);
                root.draw(&Rectangle::new([(r.0, r.1), (r.2, r.3)], NO_VALUE.filled()))?;
                draw_cross(root, r)?;
                lx + 30
            }
            LegendMark::Stop => {
                draw_stop(root, (lx + 16, cy - 5))?;
                lx + 30
            }
        };
        root.draw(&Text::new(
            text.clone(),
            (tx, cy),
            font(TICK).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        lx = tx + text_width(&text, TICK) + 18;
    }
    Ok(layout)
}

enum LegendMark {
    None,
    Boundary,
    Cross,
    Stop,
}

/// A cross over a cell without a value.
fn draw_cross(root: &Area, (x0, y0, x1, y1): (i32, i32, i32, i32)) -> DrawResult<()> {
    let (w, h) = (x1 - x0, y1 - y0);
    let s = (w.min(h) as f64 * 0.28).round().max(3.0) as i32;
    let (cx, cy) = ((x0 + x1) / 2, (y0 + y1) / 2);
    let style = ShapeStyle::from(&RGBColor(110, 110, 110)).stroke_width(2);
    root.draw(&PathElement::new(
        vec![(cx - s, cy - s), (cx + s, cy + s)],
        style,
    ))?;
    root.draw(&PathElement::new(
        vec![(cx - s, cy + s), (cx + s, cy - s)],
        style,
    ))?;
    Ok(())
}

/// The mark of a protective stop: a small white triangle with a black edge, its upper right
/// corner at `(x, y)`.
fn draw_stop(root: &Area, (x, y): (i32, i32)) -> DrawResult<()> {
    let pts = vec![(x - 10, y), (x, y), (x, y + 10)];
    root.draw(&Polygon::new(pts.clone(), WHITE.filled()))?;
    let mut closed = pts;
    closed.push((x - 10, y));
    root.draw(&PathElement::new(closed, BLACK))?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Lines

/// Colours of the lines of one panel.
const LINE_COLORS: [RGBColor; 8] = [
    colors::BLUE,
    colors::VERMILION,
    colors::GREEN,
    colors::PURPLE,
    colors::ORANGE,
    colors::SKY,
    RGBColor(120, 70, 20),
    colors::GREY,
];
/// At most this many lines in a panel; beyond, one line of the worst.
const MAX_LINES: usize = 8;

fn draw_lines(study: &Study, file: &Path) -> anyhow::Result<(u32, u32)> {
    let ax = &study.axes[study.x];
    let nx = ax.values.len();
    // x positions: the numbers, or the values' indices.
    let (xs, categorical) = match ax.numbers() {
        Some(n) => (n, false),
        None => ((0..nx).map(|i| i as f64).collect(), true),
    };
    let x_log = !categorical && ax.log && xs.iter().all(|v| *v > 0.0);
    // A margin on either side, so that the end circles are whole.
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let x_range = if x_log || !(hi > lo) {
        None
    } else {
        let pad = if categorical { 0.3 } else { 0.04 * (hi - lo) };
        Some((lo - pad, hi + pad))
    };
    let mut x_label = ax.title();
    if categorical {
        let legend: Vec<String> = ax
            .texts
            .iter()
            .enumerate()
            .map(|(i, t)| format!("{i} = {t}"))
            .collect();
        x_label = format!("{x_label}: {}", legend.join(", "));
    }
    // Lines: combinations of the other grid axes' values, in case order.
    let group_axes: Vec<usize> = study
        .others()
        .into_iter()
        .filter(|&i| !study.axes[i].random)
        .collect();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let key =
        |r: &Row| -> Vec<usize> { group_axes.iter().map(|&i| study.axes[i].index(r)).collect() };
    for r in study.rows {
        let k = key(r);
        if !groups.contains(&k) {
            groups.push(k);
        }
    }
    let merged = groups.len() > MAX_LINES;
    if merged {
        groups = vec![Vec::new()];
    }
    let random: Vec<String> = study
        .others()
        .into_iter()
        .filter(|&i| study.axes[i].random || merged)
        .map(|i| study.axes[i].label.clone())
        .collect();

    let mut panels = Vec::new();
    for m in &study.metrics {
        let mut panel = Panel {
            title: m.name.clone(),
            x_label: x_label.clone(),
            y_label: m.unit().to_string(),
            x_log,
            x_range,
            ..Panel::default()
        };
        let mut per_point = 0;
        let mut all_limits: Vec<f64> = Vec::new();
        let mut limit_lines: Vec<(Arc<Vec<f64>>, Vec<f64>)> = Vec::new();
        for (gi, g) in groups.iter().enumerate() {
            let mut aggs = vec![Agg::default(); nx];
            let mut samples: Vec<(f64, f64)> = Vec::new();
            for r in study.rows.iter().filter(|r| merged || key(r) == *g) {
                let e = m.eval(r, &study.limits);
                let i = ax.index(r);
                aggs[i].add(e, r);
                if let Some(v) = e.value {
                    samples.push((xs[i], v));
                }
            }
            per_point = per_point.max(aggs.iter().map(|a| a.cases).max().unwrap_or(0));
            let mut order: Vec<usize> = (0..nx).filter(|&i| aggs[i].cases > 0).collect();
            order.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]));
            let px: Vec<f64> = order.iter().map(|&i| xs[i]).collect();
            let py: Vec<f64> = order
                .iter()
                .map(|&i| aggs[i].value.unwrap_or(f64::NAN))
                .collect();
            let lim: Vec<f64> = order
                .iter()
                .map(|&i| {
                    aggs[i]
                        .limits
                        .iter()
                        .copied()
                        .fold(f64::NAN, |a, b| if a.is_nan() { b } else { a.min(b) })
                })
                .collect();
            for l in lim.iter().filter(|l| l.is_finite()) {
                if !all_limits.contains(l) {
                    all_limits.push(*l);
                }
            }
            let color = LINE_COLORS[gi % LINE_COLORS.len()];
            let label = if group_axes.is_empty() || merged {
                None
            } else {
                Some(
                    group_axes
                        .iter()
                        .zip(g)
                        .map(|(&a, &v)| study.axes[a].legend(v))
                        .collect::<Vec<_>>()
                        .join(", "),
                )
            };
            let x = Arc::new(px);
            panel.lines.push(Line {
                label: None,
                ..Line::new("", color, x.clone(), py.clone()).width(2)
            });
            // Several cases per point: every case a circle, the line through the worst.
            let (cx, cy) = if per_point > 1 {
                let mut s = samples;
                s.sort_by(|a, b| a.0.total_cmp(&b.0));
                (
                    Arc::new(s.iter().map(|p| p.0).collect::<Vec<_>>()),
                    s.iter().map(|p| p.1).collect(),
                )
            } else {
                (x.clone(), py)
            };
            panel.lines.push(Line {
                label,
                ..Line::new("", color, cx, cy).mark(Mark::Circles)
            });
            limit_lines.push((x, lim));
        }
        // The limit: one horizontal line when it is the same everywhere, else each case's
        // limit as a dashed line (one per distinct series).
        let unit = m.unit_short();
        if all_limits.len() == 1 {
            let label = match m.kind {
                Kind::Force(f) => format!(
                    "{} limit {} N",
                    if f == Force::Wall { "wall" } else { "operator" },
                    compact(all_limits[0], 3)
                ),
                _ => format!("limit {}", limits_text(&all_limits, unit)),
            };
            panel.hlines.push(HLine {
                label: Some(label),
                y: all_limits[0],
                color: colors::BLACK,
            });
        } else if !all_limits.is_empty() {
            let mut drawn: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
            for (x, lim) in limit_lines {
                let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                if drawn
                    .iter()
                    .any(|(dx, dl)| bits(dx) == bits(&x) && bits(dl) == bits(&lim))
                    || lim.iter().all(|l| !l.is_finite())
                {
                    continue;
                }
                drawn.push((x.to_vec(), lim.clone()));
                panel.lines.push(Line {
                    label: (drawn.len() == 1)
                        .then(|| format!("limit ({})", limits_text(&all_limits, unit))),
                    width: 2,
                    ..Line::new("", colors::BLACK, x, lim).mark(Mark::Dashed)
                });
            }
        }
        let mut notes: Vec<String> = Vec::new();
        if per_point > 1 {
            notes.push(if random.is_empty() {
                format!("line: worst of up to {per_point} cases")
            } else {
                format!(
                    "line: worst of up to {per_point} cases (over {})",
                    random.join(", ")
                )
            });
        }
        let rows: Vec<&Row> = study.rows.iter().collect();
        let (n, why) = missing_note(m, &rows, &study.limits);
        if n > 0 {
            notes.push(format!("no value: {why}"));
        }
        if let Kind::Force(f) = m.kind
            && !m.graded(&study.limits)
        {
            notes.push(format!(
                "no {} force limit",
                if f == Force::Wall { "wall" } else { "operator" }
            ));
        }
        if !notes.is_empty() {
            panel.title = format!("{} ({})", panel.title, notes.join("; "));
        }
        panels.push(panel);
    }
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols).max(1);
    let fig = Figure {
        title: study.title(),
        width: 800 * cols as u32,
        height: HEADER as u32 + 540 * rows as u32,
        cols,
        panels,
    };
    render::render(&fig, file)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", file.display()))?;
    Ok((fig.width, fig.height))
}
