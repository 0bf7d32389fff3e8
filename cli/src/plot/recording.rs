//! `patwin plot`: PNG figures of a recording in the style of the paper's Fig. 9 and 10.
//!
//! Files written to the output directory, `<stem>` being the recording's file name without
//! `.mcap`:
//! - `<stem>_<joint>.png` ([`JOINT_SIZE`]) per controlled joint: position and force with their
//!   commands (`/command` periodic + aperiodic), and below them the periodic and aperiodic
//!   parts. Each panel draws the twin's truth (`/truth`: true angle, true external torque and
//!   their PASF parts, what the verdict grades) over the controller's estimate (`/pa`: encoder,
//!   RTOB). Panels of the objectives the control type grades (Table I) say so in their title;
//!   an impedance objective's position panel draws, instead of the equilibrium command, the
//!   angle the impedance prescribes from the true force, `θ^cmd − f/(Jv s² + Dv s + Kv)`,
//!   computed by the verdict's own [`PrescribedMotion`]. The aperiodic panels fit their y-axis
//!   to the graded windows (from the end of start-up plus two periods on) and clip the
//!   start-up's transient, saying so in their caption.
//! - `<stem>_contact.png` ([`CONTACT_SIZE`]): the ground-truth contact forces of the wall and the
//!   operator (`/contact`) with the safety limits of the scenario's `safety` object (the
//!   operator's defaults to ISO/TS 15066 hand, 140 N quasi-static and 280 N transient) and the
//!   protective stops shaded.
//! - `<stem>_task.png` ([`TASK_SIZE`]), when the scenario states its commands in task units:
//!   the tool's displacement from its initial position (`/task`), true and commanded, in mm.
//!
//! Every time plot shades the start-up mode grey (`/command` `mode` differing from the
//! scenario's control type, e.g. "position" before a PVAF run switches) and the scenario's
//! aperiodic events (`events_s`) light yellow, and marks the windows the verdict grades with
//! strips along its bottom: green the steady window (without the settling after each event
//! edge), purple each event's window; both as the verdict computes them
//! ([`graded_windows`], [`settling`]) and only while the arm ran (up to a protective stop).
//! The legend of each figure's first panel names them.
//!
//! Units: joint space (rad, N m); but when the scenario commands one joint along the tool's arc
//! (`/pa` `task_axis` = `["arc"]`), positions are shown in mm of arc length from the initial
//! posture and forces in N along the arc, like the paper's figures. Those are the recording's
//! own `task_*` fields (see [`patwin::scenario::TaskSpace`]), so the figure shows exactly what
//! Foxglove plots from the same file.
//!
//! Every series is decimated per pixel column with min/max envelopes (see
//! [`super::envelope`]), so a minute at 10 kHz plots in about as long as it takes to read.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use serde_json::Value;

use super::render::{Band, Figure, HLine, Line, Panel, RenderError, Span, YFit, colors, render};
use patwin::control::ControlType;
use patwin::record::{Column, RecordError, Recording, Table, read_recording, topics};
use patwin::scenario::Scenario;
use patwin::sim::objectives::{Kind, kinds};
use patwin::sim::{PrescribedMotion, graded_windows, settling};

/// Size (px) of a joint figure.
pub const JOINT_SIZE: (u32, u32) = (1600, 1200);
/// Size (px) of the contact figure.
pub const CONTACT_SIZE: (u32, u32) = (1600, 720);
/// Size (px) of the tool-path figure.
pub const TASK_SIZE: (u32, u32) = (1600, 960);

/// Errors of `patwin plot`; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Read(#[from] RecordError),
    #[error("{}: not a patwin recording: {reason}", path.display())]
    NotPatwin { path: PathBuf, reason: String },
    #[error("cannot write {}: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
    #[error("cannot write {}: {source}", path.display())]
    Render {
        path: PathBuf,
        #[source]
        source: RenderError,
    },
}

/// What `plot_recording` did.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotReport {
    /// PNG files written.
    pub files: Vec<PathBuf>,
    /// Ticks (messages of `/pa`).
    pub ticks: usize,
    /// Seconds spent reading the recording and drawing.
    pub read_seconds: f64,
    pub draw_seconds: f64,
}

/// The default output directory: the recording's path without `.mcap` (beside it).
pub fn default_out_dir(recording: &Path) -> PathBuf {
    let stem = recording
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plots".into());
    let name = if recording.extension().is_none() {
        format!("{stem}_plots")
    } else {
        stem
    };
    recording.with_file_name(name)
}

fn read(path: &Path) -> Result<Recording, PlotError> {
    Ok(read_recording(
        path,
        &[
            topics::PA,
            topics::TRUTH,
            topics::COMMAND,
            topics::CONTACT,
            topics::TASK,
        ],
    )?)
}

/// The figures of the recording `path`, each with its file name, as [`plot_recording`] draws
/// them (see [`super::render::layout`] for where each panel lands).
pub fn figures(path: &Path) -> Result<Vec<(String, Figure)>, PlotError> {
    let rec = read(path)?;
    Ok(Run::new(path, &rec)?.figures())
}

/// Reads the recording `path` and writes its figures into `out_dir` (created if needed).
pub fn plot_recording(path: &Path, out_dir: &Path) -> Result<PlotReport, PlotError> {
    let started = Instant::now();
    let rec = read(path)?;
    let read_seconds = started.elapsed().as_secs_f64();
    let drawing = Instant::now();
    let run = Run::new(path, &rec)?;
    std::fs::create_dir_all(out_dir).map_err(|e| PlotError::Write {
        path: out_dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let figures = run.figures();
    // Render in parallel on the available cores (each figure is independent).
    let jobs: Vec<(PathBuf, Figure)> = figures
        .into_iter()
        .map(|(name, fig)| (out_dir.join(name), fig))
        .collect();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(jobs.len())
        .max(1);
    let results: Vec<Result<(), PlotError>> = std::thread::scope(|scope| {
        let chunks: Vec<&[(PathBuf, Figure)]> = jobs.chunks(jobs.len().div_ceil(threads)).collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|(file, fig)| {
                            render(fig, file).map_err(|source| PlotError::Render {
                                path: file.clone(),
                                source,
                            })
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join().unwrap_or_else(|_| {
                    vec![Err(PlotError::Write {
                        path: out_dir.to_path_buf(),
                        reason: "a drawing thread panicked".into(),
                    })]
                })
            })
            .collect()
    });
    for r in results {
        r?;
    }
    Ok(PlotReport {
        files: jobs.into_iter().map(|(f, _)| f).collect(),
        ticks: run.time.len(),
        read_seconds,
        draw_seconds: drawing.elapsed().as_secs_f64(),
    })
}

fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Which signal an objective of the control type is about (Table I), per panel row of a joint
/// figure: the whole signal (a conventional control's one objective), the periodic part, the
/// aperiodic part (a P/A control's two); `None` where nothing is graded.
fn graded_kinds(control: ControlType) -> [Option<Kind>; 3] {
    let (kp, ka) = kinds(control);
    if control.is_pa() {
        [None, Some(kp), Some(ka)]
    } else {
        [Some(kp), None, None]
    }
}

/// A panel's title tag for an objective of `kind` on its position (`force` false) or force
/// panel: "controlled" for a velocity (position) or force objective, "impedance" on both.
fn tag(kind: Option<Kind>, force: bool) -> &'static str {
    match (kind, force) {
        (Some(Kind::Impedance), _) => " (impedance)",
        (Some(Kind::Velocity), false) | (Some(Kind::Force), true) => " (controlled)",
        _ => "",
    }
}

/// A span the verdict graded: (from s, until s, "steady" or "event").
type GradedSpan = (f64, f64, &'static str);

/// A safety limit of the scenario: (quasi-static N, transient N).
type Limit = Option<(f64, f64)>;

/// The data of one recording, ready to plot.
struct Run<'a> {
    path: &'a Path,
    name: String,
    control: String,
    /// The resolved scenario as recorded (`None`: its metadata does not parse as one, e.g. a
    /// recording of another patwin version: no graded windows or prescribed motion then).
    scenario: Option<Scenario>,
    joints: Vec<String>,
    time: Arc<Vec<f64>>,
    pa: &'a Table,
    /// `/truth` (`None` in recordings without it).
    truth: Option<&'a Table>,
    command: &'a Table,
    /// `/contact` on `/pa`'s grid (resampled from a recording at a lower rate, which keeps
    /// every tick in contact).
    contact: std::borrow::Cow<'a, Table>,
    task: &'a Table,
    /// Shaded start-up spans (s).
    startup: Vec<(f64, f64, String)>,
    /// Protective stop spans (s).
    stops: Vec<(f64, f64)>,
    /// The scenario's aperiodic events `events_s` (s), kept clear of legends.
    events: Vec<(f64, f64)>,
    /// The spans the verdict graded.
    graded: Vec<GradedSpan>,
    /// The x interval the aperiodic panels fit their y-axis to (s).
    fit: Option<(f64, f64)>,
    wall_limit: Limit,
    operator_limit: Limit,
    task_units: bool,
    /// Positions and forces are shown along the tool's arc (mm, N), from the recording's
    /// `task_*` fields; the arc's radius (m), when the recording names it.
    arc: Option<Option<f64>>,
}

fn column<'t>(path: &Path, t: &'t Table, field: &str) -> Result<&'t Column, PlotError> {
    t.column(field).ok_or_else(|| PlotError::NotPatwin {
        path: path.to_path_buf(),
        reason: format!("{} has no field {field}", t.topic),
    })
}

fn limit(v: Option<&Value>) -> Limit {
    let v = v?;
    let q = v.get("quasi_static_n")?.as_f64()?;
    let t = v.get("transient_n")?.as_f64()?;
    Some((q, t))
}

/// Intervals where `pred(i)` holds, as (t_start, t_end) (the end is the next sample's time).
fn spans(time: &[f64], mut pred: impl FnMut(usize) -> bool) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for i in 0..time.len() {
        match (pred(i), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((time[s], time[i]));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&last)) = (start, time.last()) {
        out.push((time[s], last));
    }
    out
}

/// The spans of the recorded ticks (times `time`, s) that the verdict graded, and the interval
/// the aperiodic panels fit their y-axis to. A recorded tick's time is the end of its step, one
/// `ts` after the instant its truth was sensed and graded; the windows ([`graded_windows`],
/// [`settling`]) are tested at that instant, and a tick is graded only while the arm runs (its
/// tick before tripped no protective stop), as in the verdict.
fn graded_spans(
    sc: &Scenario,
    time: &[f64],
    contact: &Table,
) -> (Vec<GradedSpan>, Option<(f64, f64)>) {
    let ts = sc.ts_s;
    let Some(&last) = time.last() else {
        return (Vec::new(), None);
    };
    let end = sc.duration_s.min(last);
    let steady_from = sc.steady_from();
    let stop = contact.column("protective_stop").filter(|c| c.width == 1);
    let running = |i: usize| i == 0 || stop.is_none_or(|c| c.values[i - 1] <= 0.5);
    let mut out = Vec::new();
    for w in graded_windows(steady_from, end, &sc.events_s) {
        let steady = w.name == "steady";
        for (a, b) in spans(time, |i| {
            let t = time[i] - ts;
            running(i) && t >= w.from_s && t <= w.until_s && !(steady && settling(t, &sc.events_s))
        }) {
            out.push((a, b, w.name));
        }
    }
    let pasf = &sc.control.pasf;
    let fit = if end > steady_from {
        Some((steady_from, end))
    } else if sc.control.control_type.is_pa() && end > pasf.t_switch {
        Some((pasf.t_switch, end))
    } else {
        None
    };
    (out, fit)
}

impl<'a> Run<'a> {
    fn new(path: &'a Path, rec: &'a Recording) -> Result<Run<'a>, PlotError> {
        let not = |reason: String| PlotError::NotPatwin {
            path: path.to_path_buf(),
            reason,
        };
        let scenario: Value = match rec.scenario_json() {
            Some(text) => serde_json::from_str(text)
                .map_err(|e| not(format!("its `scenario` metadata is not JSON: {e}")))?,
            None => return Err(not("it has no `scenario` metadata record".into())),
        };
        let table = |t: &str| rec.table(t).ok_or_else(|| not(format!("no topic {t}")));
        let (pa, command, contact, task) = (
            table(topics::PA)?,
            table(topics::COMMAND)?,
            table(topics::CONTACT)?,
            table(topics::TASK)?,
        );
        if pa.is_empty() {
            return Err(not("/pa has no messages (a run of no ticks)".into()));
        }
        // At a recording rate below the tick rate, /contact also has every tick in contact:
        // the figures draw it on the grid of the other topics.
        let contact = match contact.len() > pa.len() {
            true => contact
                .at_times(&pa.time_ns)
                .map_or(std::borrow::Cow::Borrowed(contact), std::borrow::Cow::Owned),
            false => std::borrow::Cow::Borrowed(contact),
        };
        for t in [command, &*contact, task] {
            if t.len() != pa.len() {
                return Err(not(format!(
                    "{} has {} messages but /pa {}: every tick topic must have one per tick",
                    t.topic,
                    t.len(),
                    pa.len()
                )));
            }
        }
        let width = column(path, pa, "position")?.width;
        let joints = match pa.labels.get("joint") {
            Some(l) if l.len() == width => l.clone(),
            _ => (1..=width).map(|k| format!("joint{k}")).collect(),
        };
        let name = scenario
            .get("name")
            .and_then(Value::as_str)
            .unwrap_or("run")
            .to_string();
        let control = scenario
            .pointer("/control/type")
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_string();
        let time = Arc::new(pa.times_s());
        let truth = rec.table(topics::TRUTH).filter(|t| t.len() == pa.len());
        let typed: Option<Scenario> = rec
            .scenario_json()
            .and_then(|text| serde_json::from_str(text).ok());

        let startup = match command.text.get("mode") {
            Some(mode) if !control.is_empty() => {
                let mut out = Vec::new();
                for (a, b) in spans(&time, |i| mode.get(i) != control) {
                    let i = time.partition_point(|&t| t < a).min(time.len() - 1);
                    out.push((a, b, mode.get(i).to_string()));
                }
                out
            }
            _ => Vec::new(),
        };
        let stops = match contact.column("protective_stop") {
            Some(c) if c.width == 1 => spans(&time, |i| c.values[i] > 0.5),
            _ => Vec::new(),
        };
        let safety = scenario.get("safety");
        let operator_limit = match safety.and_then(|s| s.get("operator")) {
            // Absent: the default, ISO/TS 15066 hand; null: switched off.
            None => Some((140.0, 280.0)),
            Some(v) => limit(Some(v)),
        };
        let wall_limit = limit(safety.and_then(|s| s.get("wall")));
        let commands = scenario.get("commands");
        let task_units = commands
            .and_then(|c| c.get("units"))
            .and_then(Value::as_str)
            == Some("task");
        // The recording's task view along the arc (`/pa` `task_axis` = ["arc"]): recorded in
        // mm and N, exactly as Foxglove plots it.
        let along_arc = width == 1
            && pa.labels.get("task_axis").is_some_and(|a| a == &["arc"])
            && pa.column("task_position").is_some_and(|c| c.width == 1)
            && command
                .column("task_position_periodic")
                .is_some_and(|c| c.width == 1);
        let radius = rec
            .metadata
            .get("task_space")
            .and_then(|m| m.get("arc_radius_m"))
            .and_then(|r| r.parse::<f64>().ok());
        let (graded, fit) = match &typed {
            Some(sc) => graded_spans(sc, &time, &contact),
            None => (Vec::new(), None),
        };
        Ok(Run {
            path,
            name,
            control,
            scenario: typed,
            joints,
            time,
            pa,
            truth,
            command,
            contact,
            task,
            startup,
            stops,
            events: scenario
                .get("events_s")
                .and_then(Value::as_array)
                .map(|v| {
                    v.iter()
                        .filter_map(|e| Some((e.get(0)?.as_f64()?, e.get(1)?.as_f64()?)))
                        .collect()
                })
                .unwrap_or_default(),
            graded,
            fit,
            wall_limit,
            operator_limit,
            task_units,
            arc: along_arc.then_some(radius),
        })
    }

    /// Every figure with its file name: one per controlled joint, the contact forces, and the
    /// tool path when the scenario commands in task units. Only the first panel of each
    /// figure names the shaded spans in its legend.
    fn figures(&self) -> Vec<(String, Figure)> {
        let stem = self
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into());
        let mut figures: Vec<(String, Figure)> = Vec::new();
        for j in 0..self.joints.len() {
            figures.push((
                format!("{stem}_{}.png", file_safe(&self.joints[j])),
                self.joint_figure(j),
            ));
        }
        figures.push((format!("{stem}_contact.png"), self.contact_figure()));
        if self.task_units {
            figures.push((format!("{stem}_task.png"), self.task_figure()));
        }
        for (_, fig) in &mut figures {
            for p in fig.panels.iter_mut().skip(1) {
                for s in &mut p.spans {
                    s.label = None;
                }
            }
        }
        figures
    }

    fn series(&self, t: &Table, field: &str, j: usize) -> Vec<f64> {
        match t.column(field) {
            Some(c) if j < c.width => c.element(j).collect(),
            _ => vec![f64::NAN; self.time.len()],
        }
    }

    fn shading(&self) -> Vec<Span> {
        let mut out: Vec<Span> = self
            .startup
            .iter()
            .enumerate()
            .map(|(k, (a, b, mode))| Span {
                label: (k == 0).then(|| format!("start-up ({mode} control)")),
                x0: *a,
                x1: *b,
                color: colors::STARTUP,
                band: Band::Full,
            })
            .collect();
        out.extend(self.events.iter().enumerate().map(|(k, &(a, b))| Span {
            label: (k == 0).then(|| "aperiodic event (events_s)".to_string()),
            x0: a,
            x1: b,
            color: colors::EVENT,
            band: Band::Full,
        }));
        for (name, color, row, label) in [
            ("steady", colors::GRADED_STEADY, 0, "graded: steady window"),
            ("event", colors::GRADED_EVENT, 1, "graded: event window"),
        ] {
            let mut first = true;
            for &(a, b, _) in self.graded.iter().filter(|g| g.2 == name) {
                out.push(Span {
                    label: std::mem::take(&mut first).then(|| label.to_string()),
                    x0: a,
                    x1: b,
                    color,
                    band: Band::Strip(row),
                });
            }
        }
        out
    }

    fn panel(&self, title: String, y_label: &str, lines: Vec<Line>) -> Panel {
        Panel {
            title,
            x_label: "time (s)".into(),
            y_label: y_label.into(),
            lines,
            spans: self.shading(),
            x_range: Some((self.time[0], *self.time.last().unwrap())),
            keep_clear: self.events.clone(),
            ..Default::default()
        }
    }

    fn joint_figure(&self, j: usize) -> Figure {
        let (pa, cmd) = (self.pa, self.command);
        // Along the arc: the `task_*` fields (mm, N); else the joint's (rad, N m).
        let (prefix, p_unit, f_unit) = match self.arc {
            Some(_) => (
                "task_",
                "position (mm, arc length)",
                "force (N, along the arc)",
            ),
            None => ("", "angle (rad)", "torque (N m)"),
        };
        let field = |f: &str| format!("{prefix}{f}");
        let sum =
            |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x + y).collect() };
        let t = &self.time;
        let kinds = self
            .scenario
            .as_ref()
            .map_or([None; 3], |sc| graded_kinds(sc.control.control_type));
        let mut panels = Vec::new();
        for (row, (part, what)) in [
            ("", ""),
            ("_periodic", "periodic "),
            ("_aperiodic", "aperiodic "),
        ]
        .into_iter()
        .enumerate()
        {
            for force in [false, true] {
                let q = if force { "force" } else { "position" };
                // The command of this part, as recorded and in joint units.
                let command = |prefix: &str| -> Vec<f64> {
                    let f = |p: &str| self.series(cmd, &format!("{prefix}{q}{p}"), j);
                    match part {
                        "" => sum(&f("_periodic"), &f("_aperiodic")),
                        p => f(p),
                    }
                };
                let truth = self
                    .truth
                    .map(|tr| self.series(tr, &field(&format!("{q}{part}")), j));
                let mut lines = vec![
                    Line::new(
                        if force {
                            "estimate (RTOB, /pa)"
                        } else {
                            "estimate (encoder, /pa)"
                        },
                        colors::SKY,
                        t.clone(),
                        self.series(pa, &field(&format!("{q}{part}")), j),
                    )
                    .width(1),
                ];
                if let Some(v) = truth {
                    lines.push(Line::new("truth (/truth)", colors::BLUE, t.clone(), v));
                }
                let kind = kinds[row];
                let prescribed = (kind == Some(Kind::Impedance) && !force)
                    .then(|| self.prescribed(j, part, &command("")))
                    .flatten();
                let label = match part {
                    "" => "command (P + A)".to_string(),
                    _ => format!("{what}command"),
                };
                match prescribed {
                    Some(v) => lines.push(Line::new(
                        "prescribed: command - f/Hv (true f)",
                        colors::VERMILION,
                        t.clone(),
                        v,
                    )),
                    None => lines.push(Line::new(
                        label,
                        colors::VERMILION,
                        t.clone(),
                        command(prefix),
                    )),
                }
                let title = match part {
                    "" if force => format!(
                        "force: truth, RTOB estimate and command{}",
                        tag(kind, force)
                    ),
                    "" => format!("position: truth, estimate and command{}", tag(kind, force)),
                    _ => format!("{what}{q}{}", tag(kind, force)),
                };
                let mut p = self.panel(title, if force { f_unit } else { p_unit }, lines);
                if row == 2 {
                    p.y_fit = self.fit.map(|(a, b)| YFit {
                        x0: a,
                        x1: b,
                        clipped: format!("t < {} s", super::axis::compact(a, 3)),
                    });
                }
                panels.push(p);
            }
        }
        let units = match self.arc {
            Some(Some(r)) => format!("task units along the tool's arc, r = {:.1} mm", r * 1e3),
            Some(None) => "task units along the tool's arc".into(),
            None => "joint space".into(),
        };
        Figure {
            title: format!(
                "{} ({}), {}: {} [{}]",
                self.name,
                self.control.to_uppercase(),
                self.joints[j],
                self.file_name(),
                units
            ),
            width: JOINT_SIZE.0,
            height: JOINT_SIZE.1,
            cols: 2,
            panels,
        }
    }

    /// The angle the impedance of controlled joint `j` prescribes for the part `part` ("",
    /// "_periodic", "_aperiodic") from its command `theta_cmd` (rad) and the true reaction
    /// torque, by the verdict's own filter ([`PrescribedMotion`]), in the panel's units (mm
    /// along the arc: the recorded task command moved by the same angle). `None` without
    /// `/truth`, impedance gains or (along the arc) the arc's radius.
    fn prescribed(&self, j: usize, part: &str, theta_cmd: &[f64]) -> Option<Vec<f64>> {
        let sc = self.scenario.as_ref()?;
        let g = &sc.control.gains;
        let gain = |v: &Vec<f64>| v.get(j).copied().unwrap_or(0.0);
        let gains = (gain(&g.jv), gain(&g.dv), gain(&g.kv));
        if !(gains.0 > 0.0) {
            return None;
        }
        let f = self.series(self.truth?, &format!("force{part}"), j);
        let angle = PrescribedMotion::prescribed_angles(gains, sc.ts_s, theta_cmd, &f).ok()?;
        match self.arc {
            None => Some(angle),
            Some(None) => None,
            Some(Some(r)) => {
                let task: Vec<f64> = match part {
                    "" => {
                        let a = self.series(self.command, "task_position_periodic", j);
                        let b = self.series(self.command, "task_position_aperiodic", j);
                        a.iter().zip(&b).map(|(x, y)| x + y).collect()
                    }
                    p => self.series(self.command, &format!("task_position{p}"), j),
                };
                Some(
                    task.iter()
                        .zip(angle.iter().zip(theta_cmd))
                        .map(|(s, (a, c))| s + 1000.0 * r * (a - c))
                        .collect(),
                )
            }
        }
    }

    /// The recording's file name, for figure titles.
    fn file_name(&self) -> std::borrow::Cow<'_, str> {
        self.path
            .file_name()
            .map(|f| f.to_string_lossy())
            .unwrap_or_default()
    }

    fn contact_figure(&self) -> Figure {
        let t = &self.time;
        let mut panels = Vec::new();
        for (field, body, lim) in [
            ("wall_force", "wall", self.wall_limit),
            ("operator_force", "operator", self.operator_limit),
        ] {
            let v = self.series(&self.contact, field, 0);
            let max = v
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(0.0, f64::max);
            let mut p = self.panel(
                format!("{body}: contact force (ground truth), max {max:.1} N"),
                "force (N)",
                vec![Line::new(
                    format!("{body} force"),
                    colors::BLUE,
                    t.clone(),
                    v,
                )],
            );
            match lim {
                Some((q, tr)) => {
                    p.hlines.push(HLine {
                        label: Some(format!("quasi-static limit {q} N")),
                        y: q,
                        color: colors::ORANGE,
                    });
                    p.hlines.push(HLine {
                        label: Some(format!("transient limit {tr} N")),
                        y: tr,
                        color: colors::VERMILION,
                    });
                }
                None => p.title.push_str(" (no safety limit)"),
            }
            for (k, &(a, b)) in self.stops.iter().enumerate() {
                p.spans.push(Span {
                    label: (k == 0).then(|| "protective stop".to_string()),
                    x0: a,
                    x1: b,
                    color: colors::STOP,
                    band: Band::Full,
                });
            }
            panels.push(p);
        }
        Figure {
            title: format!(
                "{} ({}): contact forces and safety limits: {}",
                self.name,
                self.control.to_uppercase(),
                self.file_name()
            ),
            width: CONTACT_SIZE.0,
            height: CONTACT_SIZE.1,
            cols: 1,
            panels,
        }
    }

    fn task_figure(&self) -> Figure {
        let t = &self.time;
        let mut panels = Vec::new();
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            // The recorded displacement (mm), as Foxglove plots it; a recording without it
            // (from an older patwin) gives the position less its first sample.
            let disp = |field: &str| -> Vec<f64> {
                let recorded = field.replace("position", "displacement");
                if self.task.column(&recorded).is_some() {
                    return self.series(self.task, &recorded, k);
                }
                let v = self.series(self.task, field, k);
                let v0 = v[0];
                v.iter().map(|x| (x - v0) * 1e3).collect()
            };
            panels.push(self.panel(
                format!("tool {axis}: displacement from the initial position"),
                &format!("{axis} (mm)"),
                vec![
                    Line::new(
                        "tool (true)",
                        colors::BLUE,
                        t.clone(),
                        disp("tool_position"),
                    ),
                    Line::new(
                        "commanded tool path",
                        colors::VERMILION,
                        t.clone(),
                        disp("tool_position_command"),
                    ),
                ],
            ));
        }
        Figure {
            title: format!(
                "{} ({}): tool path (/task): {}",
                self.name,
                self.control.to_uppercase(),
                self.file_name()
            ),
            width: TASK_SIZE.0,
            height: TASK_SIZE.1,
            cols: 1,
            panels,
        }
    }
}
