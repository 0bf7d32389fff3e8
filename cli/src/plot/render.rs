//! A small figure description (panels of lines, horizontal limit lines and shaded spans) and
//! its rendering to PNG with plotters' bitmap backend.
//!
//! The font is DejaVu Sans, bundled (assets/fonts, Bitstream Vera license) and registered
//! with plotters' `ab_glyph` font backend: rendering needs no system fonts or fontconfig.
//! Lines of many samples are decimated per pixel column with min/max envelopes
//! ([`super::envelope::m4`]), never by dropping samples.

use std::path::Path;
use std::sync::{Arc, Once};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub use super::axis::tick_formatter;
use super::envelope::{m4, y_bounds};

pub use super::axis::FONT;
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType font (checked by the tests): cannot fail.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// How a [`Line`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A polyline (decimated with min/max envelopes).
    Line,
    /// A dashed polyline (for few points: no decimation).
    Dashed,
    /// A circle at each point (for few points: no decimation).
    Circles,
}

/// One data series of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    pub label: Option<String>,
    pub color: RGBColor,
    pub width: u32,
    pub mark: Mark,
    /// Ascending x (shared between lines of one recording).
    pub x: Arc<Vec<f64>>,
    pub y: Vec<f64>,
    /// With a lower bound per x, the line is a band from `lower` to `y`, filled translucent
    /// and outlined (few points: no decimation).
    pub lower: Option<Vec<f64>>,
}

impl Line {
    pub fn new(label: impl Into<String>, color: RGBColor, x: Arc<Vec<f64>>, y: Vec<f64>) -> Line {
        Line {
            label: Some(label.into()),
            color,
            width: 2,
            mark: Mark::Line,
            x,
            y,
            lower: None,
        }
    }

    pub fn width(mut self, w: u32) -> Line {
        self.width = w;
        self
    }

    pub fn mark(mut self, m: Mark) -> Line {
        self.mark = m;
        self
    }
}

/// A horizontal line across the panel (a limit).
#[derive(Debug, Clone)]
pub struct HLine {
    pub label: Option<String>,
    pub y: f64,
    pub color: RGBColor,
}

/// A shaded x interval (e.g. the start-up mode).
#[derive(Debug, Clone)]
pub struct Span {
    pub label: Option<String>,
    pub x0: f64,
    pub x1: f64,
    pub color: RGBColor,
    /// Where it is shaded: the panel's whole height, or a strip along its bottom.
    pub band: Band,
}

/// The height a [`Span`] is shaded over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Band {
    /// The plotting area's whole height, behind the lines.
    Full,
    /// A strip [`STRIP_PX`] high along the bottom of the plotting area, above the lines, the
    /// given number of strips up from the bottom (0: the lowest).
    Strip(u8),
}

/// Height (px) of a [`Band::Strip`].
pub const STRIP_PX: i32 = 10;

/// Fits a panel's y-axis to the data of one x interval (the graded windows) rather than to all
/// of it; what lies outside it and off the axis is clipped, and the caption says so.
#[derive(Debug, Clone, PartialEq)]
pub struct YFit {
    /// The start of the x interval whose data (and limit lines) set the y-axis.
    pub x0: f64,
    /// Its end.
    pub x1: f64,
    /// What the clipped part is, for the caption (e.g. "start-up").
    pub clipped: String,
}

/// One chart.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
    pub hlines: Vec<HLine>,
    pub spans: Vec<Span>,
    /// Logarithmic x axis (x > 0; whole decades are shown).
    pub x_log: bool,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// x ranges the legend must not cover (the aperiodic events: the part worth seeing).
    pub keep_clear: Vec<(f64, f64)>,
    /// Fit the y-axis to the data of this x interval only (unless `y_range` is set).
    pub y_fit: Option<YFit>,
}

/// Where a panel was drawn and how it was scaled: its caption as drawn, its axes' ranges and
/// its plotting area in pixels (for checking a figure's pixels against its data).
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLayout {
    /// The caption as drawn (with a clipping note).
    pub title: String,
    /// The x-axis range (plot coordinates: log10 of x on a logarithmic axis).
    pub x: (f64, f64),
    /// The y-axis range.
    pub y: (f64, f64),
    /// With a [`YFit`]: the range of the data outside its interval that the axis clips
    /// (`None`: nothing is clipped).
    pub clipped: Option<(f64, f64)>,
    /// The plotting area in pixels of the figure: `(left, top, right, bottom)`, right and
    /// bottom exclusive.
    pub area: (i32, i32, i32, i32),
}

impl PanelLayout {
    /// The pixel (column, row) of the figure at the plot coordinates `(x, y)`, as plotters
    /// maps them.
    pub fn pixel(&self, x: f64, y: f64) -> (i32, i32) {
        let (l, t, r, b) = self.area;
        let map = |v: f64, (v0, v1): (f64, f64), (p0, p1): (i32, i32)| {
            let k = (v - v0) / (v1 - v0);
            let n = (p1 - p0) as f64;
            if n >= 0.0 {
                p0 + (n * k + 1e-3).floor() as i32
            } else {
                p0 + (n * k - 1e-3).ceil() as i32
            }
        };
        (map(x, self.x, (l, r - 1)), map(y, self.y, (b - 1, t)))
    }
}

/// A figure: a title and panels on a grid of `cols` columns, filled row by row.
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub width: u32,
    pub height: u32,
    pub cols: usize,
    pub panels: Vec<Panel>,
}

/// A figure that could not be drawn or written; one line, without the file (the caller names
/// it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The drawing backend failed (plotters' error, as text: its type borrows the backend).
    #[error("drawing failed: {reason}")]
    Drawing { reason: String },
}

/// Renders `fig` to the PNG file `path`: drawn into a temporary file beside it and renamed
/// into place, so that `path` is never half-written.
pub fn render(fig: &Figure, path: &Path) -> Result<(), RenderError> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return draw(fig, path).map(|_| ()); // a device or a pipe: in place
    }
    let temp = patwin::output::temp_path(path);
    let result = draw(fig, &temp).and_then(|_| {
        std::fs::rename(&temp, path).map_err(|e| RenderError::Drawing {
            reason: format!("cannot move it into place: {e}"),
        })
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// How `fig`'s panels are laid out and scaled when drawn (drawn into memory, exactly as
/// [`render`] draws the file).
pub fn layout(fig: &Figure) -> Result<Vec<PanelLayout>, RenderError> {
    let mut buf = vec![0u8; fig.width as usize * fig.height as usize * 3];
    let backend = BitMapBackend::with_buffer(&mut buf, (fig.width, fig.height));
    draw_on(fig, backend)
}

fn draw(fig: &Figure, path: &Path) -> Result<Vec<PanelLayout>, RenderError> {
    draw_on(fig, BitMapBackend::new(path, (fig.width, fig.height)))
}

fn draw_on(fig: &Figure, backend: BitMapBackend<'_>) -> Result<Vec<PanelLayout>, RenderError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| RenderError::Drawing {
        reason: e.to_string(),
    };
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (head, body) = root.split_vertically(44);
    head.draw(&Text::new(
        fig.title.clone(),
        (16, 12),
        (FONT, 22).into_font().color(&BLACK),
    ))
    .map_err(|e| err(&e))?;
    let cols = fig.cols.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let areas = body.split_evenly((rows, cols));
    let mut layouts = Vec::new();
    for (area, panel) in areas.iter().zip(&fig.panels) {
        layouts.push(draw_panel(area, panel).map_err(|e| err(&e))?);
    }
    root.present().map_err(|e| err(&e))?;
    Ok(layouts)
}

type AreaResult<T = ()> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

fn to_x(log: bool, v: f64) -> f64 {
    if log { v.log10() } else { v }
}

fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    panel: &Panel,
) -> AreaResult<PanelLayout> {
    let log = panel.x_log;
    // x range (plot coordinates).
    let (mut x0, mut x1) = match panel.x_range {
        Some((a, b)) => (to_x(log, a), to_x(log, b)),
        None => {
            let mut r: Option<(f64, f64)> = None;
            for l in &panel.lines {
                let xs =
                    l.x.iter()
                        .copied()
                        .filter(|v| v.is_finite() && (!log || *v > 0.0));
                for v in xs {
                    let v = to_x(log, v);
                    r = Some(r.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
                }
            }
            r.unwrap_or((0.0, 1.0))
        }
    };
    if log {
        x0 = x0.floor();
        x1 = x1.ceil();
    }
    if !(x1 > x0) {
        x1 = x0 + 1.0;
    }
    // Decimate each line to the panel's pixel width (at least the plot width: exact envelopes).
    let columns = area.dim_in_pixel().0 as usize;
    let data: Vec<Vec<(f64, f64)>> = panel
        .lines
        .iter()
        .map(|l| {
            if log {
                let pts: Vec<(f64, f64)> =
                    l.x.iter()
                        .zip(&l.y)
                        .filter(|(x, y)| **x > 0.0 && y.is_finite())
                        .map(|(x, y)| (x.log10(), *y))
                        .collect();
                pts
            } else if l.mark == Mark::Line {
                m4(&l.x, &l.y, x0, x1, columns)
            } else {
                l.x.iter()
                    .zip(&l.y)
                    .filter(|(x, y)| x.is_finite() && y.is_finite() && **x >= x0 && **x <= x1)
                    .map(|(x, y)| (*x, *y))
                    .collect()
            }
        })
        .collect();
    // Lower bounds of bands, in plot coordinates.
    let lower: Vec<Option<Vec<(f64, f64)>>> = panel
        .lines
        .iter()
        .map(|l| {
            l.lower.as_ref().map(|lo| {
                l.x.iter()
                    .zip(lo)
                    .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log || **x > 0.0))
                    .map(|(x, y)| (to_x(log, *x), *y))
                    .collect()
            })
        })
        .collect();
    // With a fit, only the points inside its x interval set the axis.
    let fit = panel
        .y_fit
        .as_ref()
        .filter(|_| panel.y_range.is_none())
        .map(|f| (to_x(log, f.x0), to_x(log, f.x1)));
    let inside = |d: &Vec<(f64, f64)>, keep: bool| -> Vec<(f64, f64)> {
        d.iter()
            .copied()
            .filter(|p| fit.is_none_or(|(a, b)| (p.0 >= a && p.0 <= b) == keep))
            .collect()
    };
    let (y0, y1) = match panel.y_range {
        Some(r) => r,
        None => {
            let mut r: Option<(f64, f64)> = None;
            for d in data.iter().chain(lower.iter().flatten()) {
                if let Some((a, b)) = y_bounds(&inside(d, true)) {
                    r = Some(r.map_or((a, b), |(c, e)| (c.min(a), e.max(b))));
                }
            }
            for h in &panel.hlines {
                r = Some(r.map_or((h.y, h.y), |(c, e)| (c.min(h.y), e.max(h.y))));
            }
            let (a, b) = r.unwrap_or((-1.0, 1.0));
            let pad = if b - a > 1e-12 * a.abs().max(b.abs()).max(1e-300) {
                0.06 * (b - a)
            } else if a == 0.0 {
                1.0
            } else {
                0.1 * a.abs()
            };
            (a - pad, b + pad)
        }
    };

    // What the fit leaves off the axis: the range of the data outside its interval, when it
    // reaches past the axis.
    let clipped = fit.and_then(|_| {
        let mut r: Option<(f64, f64)> = None;
        for d in data.iter().chain(lower.iter().flatten()) {
            if let Some((a, b)) = y_bounds(&inside(d, false)) {
                r = Some(r.map_or((a, b), |(c, e)| (c.min(a), e.max(b))));
            }
        }
        r.filter(|&(a, b)| a < y0 || b > y1)
    });
    let title = match (clipped, &panel.y_fit) {
        (Some((a, b)), Some(f)) => {
            let g = |v: f64| super::axis::compact(v, 3);
            format!(
                "{}; {} clipped ({} to {})",
                panel.title,
                f.clipped,
                g(a),
                g(b)
            )
        }
        _ => panel.title.clone(),
    };
    let clear_x: Vec<(f64, f64)> = panel
        .keep_clear
        .iter()
        .map(|&(a, b)| (to_x(log, a), to_x(log, b)))
        .collect();
    let mut chart = ChartBuilder::on(area)
        .caption(title.clone(), (FONT, 17))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)?;

    let fmt_log = |v: &f64| {
        let p = 10f64.powf(*v);
        if (v.round() - v).abs() > 1e-6 {
            String::new()
        } else if (-2.0..=3.0).contains(v) {
            format!("{p}")
        } else {
            format!("1e{}", v.round() as i64)
        }
    };
    let (fmt_x, fmt_y) = (tick_formatter(x1 - x0), tick_formatter(y1 - y0));
    let decades = (x1 - x0).round().max(1.0) as usize;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(panel.x_label.clone())
        .y_desc(panel.y_label.clone())
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .y_label_formatter(&fmt_y)
        .y_labels(7)
        .max_light_lines(1);
    if log {
        mesh.x_labels(decades + 1)
            .x_label_formatter(&fmt_log)
            .max_light_lines(0);
    } else {
        mesh.x_labels(9)
            .x_label_formatter(&fmt_x)
            .max_light_lines(1);
    }
    mesh.draw()?;
    if log {
        // Minor grid at 2..9 of each decade.
        let minor = (x0 as i64..x1 as i64)
            .flat_map(|d| (2..10).map(move |m| d as f64 + (m as f64).log10()))
            .filter(|&v| v < x1);
        let style = RGBColor(235, 235, 235);
        chart.draw_series(minor.map(|v| PathElement::new(vec![(v, y0), (v, y1)], style)))?;
    }

    let (px, py) = chart.plotting_area().get_pixel_range();
    let area_px = (px.start, py.start, px.end, py.end);
    // A strip's height in y units.
    let strip = (y1 - y0) * STRIP_PX as f64 / (py.end - py.start).max(1) as f64;
    let span_series = |chart: &mut ChartContext<'_, _, _>, s: &Span, band: Band| -> AreaResult {
        if s.band != band {
            return Ok(());
        }
        let (a, b) = (to_x(log, s.x0).max(x0), to_x(log, s.x1).min(x1));
        if b <= a {
            return Ok(());
        }
        let (lo, hi) = match band {
            Band::Full => (y0, y1),
            Band::Strip(k) => (y0 + k as f64 * strip, y0 + (k as f64 + 1.0) * strip),
        };
        let color = s.color;
        let series = chart.draw_series(std::iter::once(Rectangle::new(
            [(a, lo), (b, hi)],
            color.filled(),
        )))?;
        if let Some(label) = &s.label {
            series.label(label.clone()).legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 20, y + 6)], color.filled())
            });
        }
        Ok(())
    };
    for s in &panel.spans {
        span_series(&mut chart, s, Band::Full)?;
    }
    for h in &panel.hlines {
        let style = ShapeStyle::from(&h.color).stroke_width(2);
        let series = chart.draw_series(DashedLineSeries::new(
            vec![(x0, h.y), (x1, h.y)],
            10,
            6,
            style,
        ))?;
        if let Some(label) = &h.label {
            series
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    let mut labelled = !panel.spans.iter().all(|s| s.label.is_none())
        || !panel.hlines.iter().all(|h| h.label.is_none());
    let bounds = (x0, x1, y0, y1);
    for (l, lo) in panel.lines.iter().zip(&lower) {
        let (Some(lo), true) = (lo, l.lower.is_some()) else {
            continue;
        };
        let hi: Vec<(f64, f64)> =
            l.x.iter()
                .zip(&l.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log || **x > 0.0))
                .map(|(x, y)| (to_x(log, *x), *y))
                .collect();
        let clamp = |p: &(f64, f64)| (p.0.clamp(x0, x1), p.1.clamp(y0, y1));
        let outline: Vec<(f64, f64)> = hi.iter().chain(lo.iter().rev()).map(clamp).collect();
        chart.draw_series(std::iter::once(Polygon::new(
            outline,
            l.color.mix(0.22).filled(),
        )))?;
        for piece in clip_polyline(lo, bounds) {
            chart.draw_series(LineSeries::new(
                piece,
                ShapeStyle::from(&l.color).stroke_width(1),
            ))?;
        }
    }
    for (l, d) in panel.lines.iter().zip(&data) {
        let style = ShapeStyle::from(&l.color).stroke_width(l.width);
        // The series that carries the legend entry draws nothing itself.
        let series = match l.mark {
            Mark::Line | Mark::Dashed => {
                for piece in clip_polyline(d, bounds) {
                    if l.mark == Mark::Line && l.width > 1 {
                        // Thick polylines get mitre joins without a limit in plotters: a sharp
                        // spike (a notch, a noise sample) would shoot far out of the panel.
                        // Separate segments have no joins.
                        chart.draw_series(
                            piece
                                .windows(2)
                                .filter(|w| w[0] != w[1])
                                .map(|w| PathElement::new(vec![w[0], w[1]], style)),
                        )?;
                    } else if l.mark == Mark::Line {
                        chart.draw_series(LineSeries::new(piece, style))?;
                    } else {
                        chart.draw_series(DashedLineSeries::new(piece, 8, 5, style))?;
                    }
                }
                chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            }
            Mark::Circles => chart.draw_series(
                d.iter()
                    .filter(|p| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1)
                    .map(|&p| Circle::new(p, 4, ShapeStyle::from(&l.color).stroke_width(2))),
            )?,
        };
        if let Some(label) = &l.label {
            labelled = true;
            let color = l.color;
            let series = series.label(label.clone());
            if l.mark == Mark::Circles {
                series.legend(move |(x, y)| {
                    Circle::new((x + 10, y), 4, ShapeStyle::from(&color).stroke_width(2))
                });
            } else {
                series.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
    }
    // The strips go over the lines, so that a window is seen wherever the data runs.
    for s in &panel.spans {
        if let Band::Strip(k) = s.band {
            span_series(&mut chart, s, Band::Strip(k))?;
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(legend_corner(&data, &clear_x, (x0, x1, y0, y1)))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FONT, 13))
            .draw()?;
    }
    Ok(PanelLayout {
        title,
        x: (x0, x1),
        y: (y0, y1),
        clipped,
        area: area_px,
    })
}

/// The corner for the legend that hides the least: never over a `keep_clear` range (the event
/// windows) when a corner is clear of them, and among those the one whose box (the outer 35 %
/// of the width, 30 % of the height) holds the fewest data points; ties go to the upper right.
pub fn legend_corner(
    data: &[Vec<(f64, f64)>],
    spans: &[(f64, f64)],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> SeriesLabelPosition {
    let (w, h) = (0.35 * (x1 - x0), 0.30 * (y1 - y0));
    let corners = [
        (SeriesLabelPosition::UpperRight, x1 - w, x1, y1 - h, y1),
        (SeriesLabelPosition::UpperLeft, x0, x0 + w, y1 - h, y1),
        (SeriesLabelPosition::LowerRight, x1 - w, x1, y0, y0 + h),
        (SeriesLabelPosition::LowerLeft, x0, x0 + w, y0, y0 + h),
    ];
    let cost = |&(_, a, b, c, d): &(SeriesLabelPosition, f64, f64, f64, f64)| -> u64 {
        // A box over a span hides it even where no line runs.
        let over_span = spans.iter().any(|&(s0, s1)| s0 < b && s1 > a);
        let points: u64 = data
            .iter()
            .flatten()
            .filter(|(x, y)| *x >= a && *x <= b && *y >= c && *y <= d)
            .map(|(x, _)| {
                if spans.iter().any(|&(s0, s1)| *x >= s0 && *x <= s1) {
                    50
                } else {
                    1
                }
            })
            .sum();
        points + if over_span { 1_000_000 } else { 0 }
    };
    let mut best = &corners[0];
    for c in &corners[1..] {
        if cost(c) < cost(best) {
            best = c;
        }
    }
    best.0.clone()
}

/// Clips a polyline to the rectangle `(x0, x1, y0, y1)` (Liang-Barsky per segment): the pieces
/// inside, so that nothing is drawn outside a panel's plotting area.
pub fn clip_polyline(
    points: &[(f64, f64)],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    if points.len() == 1 && inside(points[0]) {
        return vec![points.to_vec()];
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                    break;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if current.last() != Some(&pa) {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            current.push(pa);
        }
        current.push(pb);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// Colours used by the figures (colour-blind safe, Okabe-Ito).
pub mod colors {
    use plotters::style::RGBColor;
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    pub const SKY: RGBColor = RGBColor(86, 180, 233);
    pub const GREEN: RGBColor = RGBColor(0, 158, 115);
    pub const YELLOW: RGBColor = RGBColor(240, 228, 66);
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    pub const VERMILION: RGBColor = RGBColor(213, 94, 0);
    pub const PURPLE: RGBColor = RGBColor(204, 121, 167);
    pub const GREY: RGBColor = RGBColor(120, 120, 120);
    /// Background of the start-up span.
    pub const STARTUP: RGBColor = RGBColor(228, 228, 228);
    /// Background of a protective stop.
    pub const STOP: RGBColor = RGBColor(255, 214, 214);
    /// Background of a scenario's aperiodic event (`events_s`).
    pub const EVENT: RGBColor = RGBColor(255, 240, 190);
    /// Strip of the steady graded window.
    pub const GRADED_STEADY: RGBColor = RGBColor(0, 158, 115);
    /// Strip of an event's graded window.
    pub const GRADED_EVENT: RGBColor = RGBColor(204, 121, 167);
    /// A sequence for several curves of one kind.
    pub const CYCLE: [RGBColor; 6] = [BLUE, VERMILION, GREEN, PURPLE, ORANGE, SKY];
}
