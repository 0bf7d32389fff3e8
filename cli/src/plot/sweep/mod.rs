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

use plotters::prelude::RGBColor;

use crate::sweep::{Manifest, journal};
use results::{Plane, Study};

mod heat;
mod lines;
mod results;

/// Numbers written in a figure, in a few significant digits.
pub use crate::plot::axis::compact;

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
    let (size, heatmaps) = match study.plane {
        Plane::Heat(grid) => heat::draw_heatmaps(&study, grid, &file)?,
        Plane::Line { x } => (lines::draw_lines(&study, x, &file)?, Vec::new()),
    };
    Ok(SweepFigure {
        file,
        size,
        x: study.axes[study.plane.x()].path.clone(),
        y: study.plane.y().map(|y| study.axes[y].path.clone()),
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
