//! The sweep file, `sweeps/*.json`: a base scenario and axes. Unknown keys are errors.
//!
//! ```json
//! { "name": "pvaf_inertia_wall", "scenario": "../scenarios/pvaf.json", "seed": 1,
//!   "set": { "duration_s": 20 },
//!   "axes": [
//!     { "path": "realism.model_error.inertia", "values": [-0.5, 0, 0.5, 1.0] },
//!     { "path": "wall.stiffness_n_per_m", "range": { "from": 500, "to": 5000, "steps": 6 } },
//!     { "path": "control.gains.dv", "scale": true,
//!       "range": { "from": 0.25, "to": 4, "steps": 5, "spacing": "log" } },
//!     { "path": "nominal.x", "random": { "distribution": "normal", "mean": 0, "std": 0.05,
//!       "samples": 20 } } ] }
//! ```
//!
//! Grid axes (`values`, `range`) combine as a product, the first axis varying slowest. Random
//! axes are drawn together, `samples` cases per grid point, each value from a generator
//! seeded by the sweep's `seed`, the case index and the axis index, so that a case's values do
//! not depend on which other cases run, or where.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_distr::Distribution;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::path::{FieldPath, PathError};

/// A problem with a sweep file: one line naming the file and the field.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {field}: {reason}", file.display())]
pub struct SweepError {
    pub file: PathBuf,
    /// Dotted path of the field in the sweep file (`axes[1].range.steps`).
    pub field: String,
    pub reason: String,
}

impl SweepError {
    pub fn new(file: &Path, field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// The sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Name (the default output directory is `runs/sweeps/<name>`).
    pub name: String,
    /// What the sweep asks.
    #[serde(default)]
    pub description: String,
    /// The base scenario, relative to the sweep file.
    pub scenario: String,
    /// Fields set in every case (field path -> JSON value), before the axes.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
    /// Shortens every case to this many seconds as `patwin verify --shorten` does: the
    /// aperiodic events move earlier with the end (s). (`set: {"duration_s": ...}` instead
    /// cuts every case and leaves the events where they are.)
    #[serde(default)]
    pub shorten_s: Option<f64>,
    /// The old name of `shorten_s`, refused with a pointer to it.
    #[serde(default, skip_serializing)]
    pub duration_s: Option<f64>,
    pub axes: Vec<AxisSpec>,
    /// Seed of the random axes.
    #[serde(default)]
    pub seed: u64,
    /// What `patwin sweep plot` draws.
    #[serde(default)]
    pub plot: Option<PlotSpec>,
}

/// One axis: a field path and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Field path into the scenario (`control.gains.kf[0]`).
    pub path: String,
    /// Axis label in figures (default: the path).
    #[serde(default)]
    pub label: Option<String>,
    /// The values multiply the scenario's value (a number, or every number of a list)
    /// instead of replacing it.
    #[serde(default)]
    pub scale: bool,
    /// The values, as JSON (numbers, strings, ...).
    #[serde(default)]
    pub values: Option<Vec<Value>>,
    #[serde(default)]
    pub range: Option<RangeSpec>,
    #[serde(default)]
    pub random: Option<RandomSpec>,
}

/// `steps` values from `from` to `to`, both included.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    pub from: f64,
    pub to: f64,
    pub steps: u32,
    #[serde(default)]
    pub spacing: Spacing,
}

/// How a range's values are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    #[default]
    Linear,
    /// Evenly in the logarithm (`from`, `to` > 0).
    Log,
}

/// A random axis: `samples` draws per grid point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "snake_case", deny_unknown_fields)]
pub enum RandomSpec {
    Uniform { low: f64, high: f64, samples: u32 },
    Normal { mean: f64, std: f64, samples: u32 },
    LogUniform { low: f64, high: f64, samples: u32 },
}

impl RandomSpec {
    fn samples(&self) -> u32 {
        match *self {
            RandomSpec::Uniform { samples, .. }
            | RandomSpec::Normal { samples, .. }
            | RandomSpec::LogUniform { samples, .. } => samples,
        }
    }

    fn check(&self) -> Result<(), (&'static str, String)> {
        let finite = |x: f64| x.is_finite();
        match *self {
            RandomSpec::Uniform { low, high, .. }
                if !(finite(low) && finite(high) && low < high) =>
            {
                Err(("high", format!("{high} must be finite and above low {low}")))
            }
            RandomSpec::LogUniform { low, high, .. }
                if !(finite(low) && finite(high) && 0.0 < low && low < high) =>
            {
                Err((
                    "high",
                    format!("low {low} and high {high} must be positive, low < high"),
                ))
            }
            RandomSpec::Normal { mean, std, .. }
                if !(finite(mean) && finite(std) && std >= 0.0) =>
            {
                Err((
                    "std",
                    format!("{std} must be a finite, non-negative spread"),
                ))
            }
            _ if self.samples() == 0 => Err(("samples", "must be at least 1".into())),
            _ => Ok(()),
        }
    }

    fn draw(&self, rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
        match *self {
            RandomSpec::Uniform { low, high, .. } => rand_distr::Uniform::new(low, high)
                .map(|d| d.sample(rng))
                .unwrap_or(low),
            RandomSpec::LogUniform { low, high, .. } => {
                rand_distr::Uniform::new(low.ln(), high.ln())
                    .map(|d| d.sample(rng).exp())
                    .unwrap_or(low)
            }
            RandomSpec::Normal { mean, std, .. } => rand_distr::Normal::new(mean, std)
                .map(|d| d.sample(rng))
                .unwrap_or(mean),
        }
    }
}

/// What `patwin sweep plot` draws by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// Metrics, one panel each: an objective's name as the summary shows it (the truth's
    /// relative error; `<name> estimate` for the controller's own view),
    /// `max_operator_force_n`, `max_wall_force_n` or `saturation`.
    pub metrics: Vec<String>,
    /// The axis across (a path of `axes`; default the first).
    #[serde(default)]
    pub x: Option<String>,
    /// The axis up, for a heatmap (default the second, if there is one).
    #[serde(default)]
    pub y: Option<String>,
    /// The force limit drawn for force metrics (N; default the scenario's transient limit).
    #[serde(default)]
    pub force_limit_n: Option<f64>,
}

/// An axis, checked: its path and its values (grid) or distribution (random).
#[derive(Debug, Clone)]
pub struct Axis {
    pub path: FieldPath,
    pub label: String,
    pub scale: bool,
    pub kind: AxisKind,
}

/// The values of an axis.
#[derive(Debug, Clone)]
pub enum AxisKind {
    Grid(Vec<Value>),
    Random(RandomSpec),
}

/// One case of a sweep: its index and the values of every axis, in axis order.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub index: usize,
    pub params: Vec<(String, Value)>,
}

/// A checked sweep: the spec, the base scenario's JSON and the axes.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub file: PathBuf,
    pub spec: SweepSpec,
    /// The base scenario file.
    pub scenario_path: PathBuf,
    /// The base scenario's JSON with `set` applied.
    pub base: Value,
    pub axes: Vec<Axis>,
    grid_len: usize,
    samples: usize,
}

impl Sweep {
    /// Reads and checks a sweep file and its base scenario: every axis path is tried with
    /// every grid value (and a random axis with its centre) on the scenario, so that an
    /// unknown field, a value of the wrong type or an index past a list is an error here,
    /// before anything runs.
    pub fn load(file: &Path) -> Result<Sweep, SweepError> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| SweepError::new(file, "file", format!("cannot read: {e}")))?;
        let spec: SweepSpec = patwin::scenario::parse_json(file, &text)
            .map_err(|e| SweepError::new(file, e.field, e.reason))?;
        Self::from_spec(file, spec)
    }

    /// Checks a parsed spec (`file` locates the scenario and names the file in errors).
    pub fn from_spec(file: &Path, spec: SweepSpec) -> Result<Sweep, SweepError> {
        let err = |field: &str, reason: String| SweepError::new(file, field, reason);
        let dir = file.parent().unwrap_or(Path::new("."));
        let scenario_path = dir.join(&spec.scenario);
        let text = std::fs::read_to_string(&scenario_path).map_err(|e| {
            err(
                "scenario",
                format!("{}: cannot read: {e}", scenario_path.display()),
            )
        })?;
        let mut base: Value = serde_json::from_str(&text)
            .map_err(|e| err("scenario", format!("{}: {e}", scenario_path.display())))?;
        if spec.duration_s.is_some() {
            return Err(err(
                "duration_s",
                "a sweep's shortening is `shorten_s` (it moves the base scenario's events \
                 earlier with the end; `set: {\"duration_s\": ...}` cuts every case instead)"
                    .into(),
            ));
        }
        if let Some(d) = spec.shorten_s
            && !(d > 0.0 && d.is_finite())
        {
            return Err(err("shorten_s", format!("{d} s must be a positive number")));
        }
        for (path, value) in &spec.set {
            let field = format!("set.{path}");
            let p = FieldPath::parse(path).map_err(|r| err(&field, r.to_string()))?;
            p.set(&mut base, value.clone())
                .map_err(|r| err(&field, r.to_string()))?;
        }
        let sweep_probe = |v: &Value| -> Result<(), String> {
            patwin::scenario::parse(&scenario_path, &v.to_string())
                .map(|_| ())
                .map_err(|e| {
                    // The position is in the JSON patwin generated, not in a file: drop it.
                    let reason = match e.reason.rfind(" at line ") {
                        Some(i) => &e.reason[..i],
                        None => &e.reason,
                    };
                    format!("in the scenario: {}: {reason}", e.field)
                })
        };
        sweep_probe(&base).map_err(|r| err("set", r))?;
        if spec.axes.is_empty() {
            return Err(err("axes", "a sweep needs at least one axis".into()));
        }
        let mut axes = Vec::new();
        let mut samples: Option<(usize, u32)> = None;
        for (i, a) in spec.axes.iter().enumerate() {
            let at = |f: &str| {
                if f.is_empty() {
                    format!("axes[{i}]")
                } else {
                    format!("axes[{i}].{f}")
                }
            };
            let path = FieldPath::parse(&a.path).map_err(|r| err(&at("path"), r.to_string()))?;
            if axes.iter().any(|x: &Axis| x.path == path) {
                return Err(err(&at("path"), format!("{path} is already an axis")));
            }
            let kind = match (&a.values, &a.range, &a.random) {
                (Some(v), None, None) => {
                    if v.is_empty() {
                        return Err(err(&at("values"), "the list is empty".into()));
                    }
                    AxisKind::Grid(v.clone())
                }
                (None, Some(r), None) => AxisKind::Grid(
                    range_values(r)
                        .map_err(|(f, r)| err(&at(&format!("range.{f}")), r))?
                        .into_iter()
                        .map(Value::from)
                        .collect(),
                ),
                (None, None, Some(r)) => {
                    r.check()
                        .map_err(|(f, reason)| err(&at(&format!("random.{f}")), reason))?;
                    match samples {
                        Some((j, n)) if n != r.samples() => {
                            return Err(err(
                                &at("random.samples"),
                                format!(
                                    "{} differs from axes[{j}]'s {n}: random axes are drawn \
                                     together, one value each per case",
                                    r.samples()
                                ),
                            ));
                        }
                        _ => samples = Some((i, r.samples())),
                    }
                    AxisKind::Random(*r)
                }
                _ => {
                    return Err(err(
                        &at(""),
                        "give exactly one of values, range and random".into(),
                    ));
                }
            };
            let axis = Axis {
                label: a.label.clone().unwrap_or_else(|| a.path.clone()),
                path,
                scale: a.scale,
                kind,
            };
            // Every grid value (a random axis: a value it can draw) must make a scenario.
            let probes: Vec<Value> = match &axis.kind {
                AxisKind::Grid(v) => v.clone(),
                AxisKind::Random(r) => {
                    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
                    vec![Value::from(r.draw(&mut rng))]
                }
            };
            let field = if matches!(axis.kind, AxisKind::Grid(_)) && a.values.is_some() {
                "values"
            } else {
                "path"
            };
            for (k, v) in probes.iter().enumerate() {
                let mut s = base.clone();
                axis.apply(&mut s, v)
                    .map_err(|r| err(&at("path"), r.to_string()))?;
                sweep_probe(&s).map_err(|r| {
                    // An unknown field is the path's fault, whatever the value.
                    let f = if r.contains("unknown field") {
                        "path".to_string()
                    } else if field == "values" {
                        format!("values[{k}]")
                    } else {
                        field.to_string()
                    };
                    err(&at(&f), format!("{}: {r}", axis.path))
                })?;
            }
            axes.push(axis);
        }
        let grid_len = axes
            .iter()
            .map(|a| match &a.kind {
                AxisKind::Grid(v) => v.len(),
                AxisKind::Random(_) => 1,
            })
            .product();
        let sweep = Sweep {
            file: file.to_path_buf(),
            scenario_path,
            base,
            axes,
            grid_len,
            samples: samples.map_or(1, |(_, n)| n as usize),
            spec,
        };
        if let Some(p) = &sweep.spec.plot {
            sweep
                .check_plot(p)
                .map_err(|(f, r)| err(&format!("plot.{f}"), r))?;
        }
        Ok(sweep)
    }

    fn check_plot(&self, p: &PlotSpec) -> Result<(), (&'static str, String)> {
        if p.metrics.is_empty() {
            return Err(("metrics", "name at least one metric".into()));
        }
        for (f, path) in [("x", &p.x), ("y", &p.y)] {
            if let Some(path) = path
                && self.axis(path).is_none()
            {
                return Err((f, format!("{path} is not an axis of this sweep")));
            }
        }
        Ok(())
    }

    /// The axis with this path.
    pub fn axis(&self, path: &str) -> Option<&Axis> {
        self.axes.iter().find(|a| a.path.to_string() == path)
    }

    /// What a user must know before the sweep runs: where `shorten_s` moves the base
    /// scenario's aperiodic events (as `verify --shorten` does), when that puts one before the
    /// graded steady window (inside the start-up or its two settling periods) or before the run.
    pub fn warnings(&self) -> Vec<String> {
        let Some(d) = self.spec.shorten_s else {
            return Vec::new();
        };
        let Ok(s) = patwin::scenario::parse(&self.scenario_path, &self.base.to_string()) else {
            return Vec::new();
        };
        let shift = s.duration_s - d;
        let steady_from = s.steady_from();
        s.events_s
            .iter()
            .enumerate()
            .filter_map(|(k, e)| {
                let (a, b) = (e[0] - shift, e[1] - shift);
                let moved = format!(
                    "shorten_s {d} s moves the scenario's events_s[{k}] from {}-{} s to {a}-{b} s",
                    e[0], e[1]
                );
                if a < 0.0 {
                    Some(format!("{moved}: before the run starts"))
                } else if a < steady_from {
                    Some(format!(
                        "{moved}: before the graded steady window starts at {steady_from} s (the \
                         start-up and two PASF periods), so the cases do not grade it as the \
                         scenario means"
                    ))
                } else {
                    None
                }
            })
            .collect()
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        self.grid_len * self.samples
    }

    /// True for a sweep of no cases (never: an axis has at least one value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Case `index` (< [`Sweep::len`]).
    pub fn case(&self, index: usize) -> Case {
        let mut grid = index / self.samples;
        let mut params = vec![(String::new(), Value::Null); self.axes.len()];
        // Row-major: the last grid axis varies fastest.
        for (a, axis) in self.axes.iter().enumerate().rev() {
            params[a] = (
                axis.path.to_string(),
                match &axis.kind {
                    AxisKind::Grid(v) => {
                        let value = v[grid % v.len()].clone();
                        grid /= v.len();
                        value
                    }
                    AxisKind::Random(r) => {
                        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(case_seed(
                            self.spec.seed,
                            index as u64,
                            a as u64,
                        ));
                        Value::from(r.draw(&mut rng))
                    }
                },
            );
        }
        Case { index, params }
    }

    /// The scenario JSON of a case; an error names the axis' field in the scenario.
    pub fn scenario_json(&self, case: &Case) -> Result<Value, patwin::field::FieldError> {
        let mut s = self.base.clone();
        for ((_, v), axis) in case.params.iter().zip(&self.axes) {
            axis.apply(&mut s, v)
                .map_err(|e| patwin::field::FieldError::new(axis.path.to_string(), e.reason()))?;
        }
        Ok(s)
    }

    /// A fingerprint of what the cases run: the axes, the seed, the duration and the base
    /// scenario (with `set` applied); not the name, the description or the plot. Results in a
    /// directory are resumed only under the same fingerprint.
    pub fn fingerprint(&self) -> String {
        let s = &self.spec;
        let doc = serde_json::json!({
            "axes": s.axes, "seed": s.seed, "duration_s": s.shorten_s, "scenario": self.base,
        });
        format!("{:016x}", fnv1a(doc.to_string().as_bytes()))
    }
}

impl Axis {
    /// Sets (or scales) this axis' field in a scenario's JSON to `v`.
    pub fn apply(&self, scenario: &mut Value, v: &Value) -> Result<(), AxisError> {
        if !self.scale {
            return Ok(self.path.set(scenario, v.clone())?);
        }
        let factor = v.as_f64().ok_or_else(|| AxisError::NotAFactor(v.clone()))?;
        let base = self
            .path
            .get(scenario)
            .ok_or_else(|| AxisError::NothingToScale(self.path.clone()))?;
        let scaled = scale(base, factor).ok_or_else(|| AxisError::NotNumbers {
            path: self.path.clone(),
            value: base.clone(),
        })?;
        Ok(self.path.set(scenario, scaled)?)
    }
}

impl AxisError {
    /// The reason without the field's path (for a [`patwin::field::FieldError`] that carries it).
    pub fn reason(&self) -> String {
        match self {
            Self::NothingToScale(_) => "no value in the scenario to scale".into(),
            Self::NotNumbers { value, .. } => {
                format!("{value} is not a number or a list of numbers")
            }
            e => e.to_string(),
        }
    }
}

/// Why an axis' value cannot be put into a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AxisError {
    /// The field path does not fit the scenario.
    #[error(transparent)]
    Path(#[from] PathError),
    /// A scale axis' value that is not a number.
    #[error("a scale factor is a number, not {0}")]
    NotAFactor(Value),
    /// A scale axis on a field the scenario leaves out.
    #[error("{0}: no value in the scenario to scale")]
    NothingToScale(FieldPath),
    /// A scale axis on a field that is not numeric.
    #[error("{path}: {value} is not a number or a list of numbers")]
    NotNumbers { path: FieldPath, value: Value },
}

fn scale(v: &Value, factor: f64) -> Option<Value> {
    match v {
        Value::Number(n) => Some(Value::from(n.as_f64()? * factor)),
        Value::Array(a) => a
            .iter()
            .map(|x| scale(x, factor))
            .collect::<Option<Vec<_>>>()
            .map(Value::Array),
        _ => None,
    }
}

fn range_values(r: &RangeSpec) -> Result<Vec<f64>, (&'static str, String)> {
    if r.steps == 0 {
        return Err(("steps", "must be at least 1 (the number of values)".into()));
    }
    if !(r.from.is_finite() && r.to.is_finite()) {
        return Err(("from", "from and to must be finite".into()));
    }
    if r.steps == 1 && r.from != r.to {
        return Err((
            "steps",
            format!(
                "1 value cannot span {} to {}: give steps >= 2",
                r.from, r.to
            ),
        ));
    }
    if r.spacing == Spacing::Log && !(r.from > 0.0 && r.to > 0.0) {
        return Err(("spacing", "log spacing needs from and to above 0".into()));
    }
    let n = r.steps as usize;
    Ok((0..n)
        .map(|k| {
            if k + 1 == n {
                return r.to;
            }
            let u = k as f64 / (n - 1).max(1) as f64;
            let x = match r.spacing {
                Spacing::Linear => r.from + u * (r.to - r.from),
                Spacing::Log => (r.from.ln() + u * (r.to.ln() - r.from.ln())).exp(),
            };
            // 15 significant digits: 1.8 + 2·0.05 is 1.9, as a user would write it, not
            // 1.9000000000000001.
            format!("{x:.14e}").parse().unwrap_or(x)
        })
        .collect())
}

/// The seed of one random draw: the sweep seed, the case and the axis, mixed (SplitMix64).
fn case_seed(seed: u64, case: u64, axis: u64) -> u64 {
    let mut z =
        seed ^ case.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ axis.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_both_ends() {
        let lin = range_values(&RangeSpec {
            from: 0.5,
            to: 5.0,
            steps: 4,
            spacing: Spacing::Linear,
        })
        .unwrap();
        assert_eq!(lin, vec![0.5, 2.0, 3.5, 5.0]);
        let log = range_values(&RangeSpec {
            from: 1.0,
            to: 100.0,
            steps: 3,
            spacing: Spacing::Log,
        })
        .unwrap();
        assert_eq!(log, vec![1.0, 10.0, 100.0]);
        let tenths = range_values(&RangeSpec {
            from: 1.8,
            to: 2.2,
            steps: 9,
            spacing: Spacing::Linear,
        })
        .unwrap();
        assert_eq!(tenths[2], 1.9, "{tenths:?}");
        assert!(
            range_values(&RangeSpec {
                from: 0.0,
                to: 1.0,
                steps: 0,
                spacing: Spacing::Linear
            })
            .is_err()
        );
        assert!(
            range_values(&RangeSpec {
                from: 0.0,
                to: 1.0,
                steps: 3,
                spacing: Spacing::Log
            })
            .is_err()
        );
    }

    #[test]
    fn seeds_differ_by_case_and_axis() {
        let s = [
            case_seed(1, 0, 0),
            case_seed(1, 1, 0),
            case_seed(1, 0, 1),
            case_seed(2, 0, 0),
        ];
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                assert_ne!(s[i], s[j]);
            }
        }
    }
}
