//! The line figure: each metric against one axis, one line per combination of the other grid
//! axes' values, with the limit.

use std::path::Path;
use std::sync::Arc;

use plotters::prelude::*;

use super::heat::HEADER;
use super::results::{Agg, AxisInfo, Force, Kind, Metric, Study, limits_text, missing_note};
use crate::plot::axis::compact;
use crate::plot::render::{self, Figure, HLine, Line, Mark, Panel, colors};
use crate::sweep::Row;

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

/// Draws the line figure of `study` against its axis `x` into `file`; its size (px).
pub(super) fn draw_lines(study: &Study, x: usize, file: &Path) -> anyhow::Result<(u32, u32)> {
    let xa = XAxis::of(&study.axes[x]);
    let groups = Groups::of(study);
    let panels: Vec<Panel> = study
        .metrics
        .iter()
        .map(|m| metric_panel(study, x, &xa, &groups, m))
        .collect();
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

/// The x axis of a line figure.
struct XAxis {
    /// Each value's position: the numbers, or the values' indices.
    xs: Vec<f64>,
    x_log: bool,
    x_range: Option<(f64, f64)>,
    x_label: String,
}

impl XAxis {
    fn of(ax: &AxisInfo) -> XAxis {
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
        XAxis {
            xs,
            x_log,
            x_range,
            x_label,
        }
    }
}

/// The lines of a panel: one per combination of the other grid axes' values (in case order),
/// or one of the worst when there would be more than [`MAX_LINES`].
struct Groups {
    /// The grid axes the lines differ in.
    group_axes: Vec<usize>,
    /// Each line's values of `group_axes` (indices).
    groups: Vec<Vec<usize>>,
    /// One line of the worst over everything.
    merged: bool,
    /// The axes a point's cases differ in (the random ones, or all others when merged).
    random: Vec<String>,
}

impl Groups {
    fn of(study: &Study) -> Groups {
        // Lines: combinations of the other grid axes' values, in case order.
        let group_axes: Vec<usize> = study
            .others()
            .into_iter()
            .filter(|&i| !study.axes[i].random)
            .collect();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let key = |r: &Row| -> Vec<usize> {
            group_axes.iter().map(|&i| study.axes[i].index(r)).collect()
        };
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

        Groups {
            group_axes,
            groups,
            merged,
            random,
        }
    }

    /// The line `r` belongs to.
    fn key(&self, study: &Study, r: &Row) -> Vec<usize> {
        self.group_axes
            .iter()
            .map(|&i| study.axes[i].index(r))
            .collect()
    }
}

/// The panel of metric `m`: a line (and its cases' circles) per group, the limits, the notes.
fn metric_panel(study: &Study, x: usize, xa: &XAxis, gr: &Groups, m: &Metric) -> Panel {
    let ax = &study.axes[x];
    let nx = ax.values.len();
    let XAxis {
        xs,
        x_log,
        x_range,
        x_label,
    } = xa;
    let (x_log, x_range) = (*x_log, *x_range);
    let (groups, merged, group_axes, random) = (&gr.groups, gr.merged, &gr.group_axes, &gr.random);
    let key = |r: &Row| gr.key(study, r);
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
    panel
}
