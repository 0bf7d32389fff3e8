//! The heatmap figure: one panel per metric over two axes, cells coloured on a colour bar,
//! the pass/fail boundary along the cell edges, and a legend.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::results::{Agg, AxisInfo, Force, Grid, Kind, Metric, Study, limits_text, missing_note};
use super::{BOUNDARY, BOUNDARY_WIDTH, HeatmapLayout, NO_VALUE};
use crate::plot::axis::{Scale, compact, font, luminance, text_width, tick_formatter, viridis};
use crate::plot::render::{self, FONT};
use crate::sweep::{CaseEnding, Row};

/// One metric's heatmap, ready to draw.
struct Heat {
    pub(super) metric: Metric,
    /// `nx * ny` cells, row by row from the bottom.
    pub(super) cells: Vec<Agg>,
    pub(super) scale: Scale,
    pub(super) limits: Vec<f64>,
    /// Most cases in one cell.
    pub(super) per_cell: usize,
    pub(super) missing: (usize, String),
    pub(super) stops: usize,
    pub(super) graded: bool,
}

impl Heat {
    pub(super) fn new(study: &Study, grid: Grid, metric: &Metric, nx: usize, ny: usize) -> Heat {
        let (ax, ay) = study.grid_axes(grid);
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

/// The ticks' and the frames' grey.
const TICK_GREY: RGBColor = RGBColor(90, 90, 90);

const TICK: u32 = 13;
const TITLE: u32 = 17;
const DESC: u32 = 14;
pub(super) const HEADER: i32 = 44;

/// Geometry shared by the panels of a heatmap figure (pixels, relative to a panel).
struct Geometry {
    pub(super) nx: usize,
    pub(super) ny: usize,
    pub(super) panel_w: i32,
    pub(super) panel_h: i32,
    /// Plot area: left, top, width, height.
    pub(super) left: i32,
    pub(super) top: i32,
    pub(super) pw: i32,
    pub(super) ph: i32,
    /// Every k-th x tick label is written; rotated when they do not fit across.
    pub(super) x_every: usize,
    pub(super) x_rotated: bool,
    pub(super) x_tick_h: i32,
    pub(super) y_every: usize,
    pub(super) bar_label_w: i32,
}

fn geometry(study: &Study, grid: Grid, heats: &[Heat]) -> Geometry {
    let (ax, ay) = study.grid_axes(grid);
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
        .flat_map(|h| {
            let label = tick_formatter(h.scale.hi - h.scale.lo);
            h.scale.ticks().into_iter().map(move |v| label(&v))
        })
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

pub(super) fn draw_heatmaps(
    study: &Study,
    grid: Grid,
    file: &Path,
) -> anyhow::Result<((u32, u32), Vec<HeatmapLayout>)> {
    render::register_font();
    let (ax, ay) = study.grid_axes(grid);
    let (nx, ny) = (ax.values.len(), ay.values.len());
    let heats: Vec<Heat> = study
        .metrics
        .iter()
        .map(|m| Heat::new(study, grid, m, nx, ny))
        .collect();
    let g = geometry(study, grid, &heats);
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
            let layout = draw_heat(&root, study, grid, h, &g, origin).map_err(|e| err(&e))?;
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
    grid: Grid,
    heat: &Heat,
    g: &Geometry,
    (ox, oy): (i32, i32),
) -> DrawResult<HeatmapLayout> {
    let (ax, ay) = study.grid_axes(grid);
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

    let panel = Panel {
        root,
        study,
        heat,
        g,
        layout: &layout,
        axes: (ax, ay),
        origin: (ox, oy),
        frame: (left, top, right, bottom),
    };
    // In this order: later parts draw over earlier ones.
    panel.title()?;
    panel.cells()?;
    panel.grid_and_boundary()?;
    panel.ticks()?;
    let x_desc_y = panel.axis_titles()?;
    panel.colour_bar()?;
    panel.legend(x_desc_y)?;
    Ok(layout)
}

/// One heatmap panel being drawn: where it is and what it shows.
struct Panel<'p, 'b, 's> {
    root: &'p Area<'b>,
    study: &'p Study<'s>,
    heat: &'p Heat,
    g: &'p Geometry,
    layout: &'p HeatmapLayout,
    /// The swept axes along x and y.
    axes: (&'p AxisInfo, &'p AxisInfo),
    /// The panel's top-left corner (px).
    origin: (i32, i32),
    /// The cells' frame: left, top, right, bottom (px).
    frame: (i32, i32, i32, i32),
}

impl Panel<'_, '_, '_> {
    /// The title (the metric) and what the cells show.
    fn title(&self) -> DrawResult<()> {
        let Panel {
            root,
            study,
            heat,
            g,
            ..
        } = *self;
        let (ox, oy) = self.origin;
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
        Ok(())
    }

    /// The cells, with their values written when every value fits in its cell.
    fn cells(&self) -> DrawResult<()> {
        let Panel {
            root,
            heat,
            g,
            layout,
            ..
        } = *self;
        let (nx, ny) = (g.nx, g.ny);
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
        Ok(())
    }

    /// The thin grid between cells, the pass/fail boundary along the cell edges, the frame.
    fn grid_and_boundary(&self) -> DrawResult<()> {
        let Panel {
            root,
            heat,
            g,
            layout,
            ..
        } = *self;
        let (left, top, right, bottom) = self.frame;
        let (nx, ny) = (g.nx, g.ny);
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
        root.draw(&Rectangle::new([(left, top), (right, bottom)], TICK_GREY))?;
        Ok(())
    }

    /// Tick labels: the swept values, at the cell centres.
    fn ticks(&self) -> DrawResult<()> {
        let Panel {
            root, g, layout, ..
        } = *self;
        let (left, _, _, bottom) = self.frame;
        let (nx, ny) = (g.nx, g.ny);
        let (ax, ay) = self.axes;
        let tick_color = TICK_GREY;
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
        Ok(())
    }

    /// The axis titles; the top of the x axis's title (px), below which the legend goes.
    fn axis_titles(&self) -> DrawResult<i32> {
        let Panel { root, g, .. } = *self;
        let (ox, _) = self.origin;
        let (left, top, right, bottom) = self.frame;
        let (ax, ay) = self.axes;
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
        Ok(x_desc_y)
    }

    /// The colour bar, its ticks and the limits.
    fn colour_bar(&self) -> DrawResult<()> {
        let Panel { root, heat, g, .. } = *self;
        let (_, top, right, bottom) = self.frame;
        let tick_color = TICK_GREY;
        let bx0 = right + 22;
        let bx1 = bx0 + 18;
        for py in top..bottom {
            let t = (bottom - py) as f64 / (bottom - top).max(1) as f64;
            root.draw(&Rectangle::new(
                [(bx0, py), (bx1, py + 1)],
                viridis(t).filled(),
            ))?;
        }
        root.draw(&Rectangle::new([(bx0, top), (bx1, bottom)], TICK_GREY))?;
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
        let tick_label = tick_formatter(heat.scale.hi - heat.scale.lo);
        for v in heat.scale.ticks() {
            let y = bar_y(v);
            root.draw(&PathElement::new(vec![(bx1, y), (bx1 + 4, y)], tick_color))?;
            if limit_ys.iter().any(|ly| (ly - y).abs() < 14) {
                continue;
            }
            root.draw(&Text::new(
                tick_label(&v),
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
        Ok(())
    }

    /// The legend below the x axis's title at `x_desc_y` (px).
    fn legend(&self, x_desc_y: i32) -> DrawResult<()> {
        let Panel { root, heat, g, .. } = *self;
        let (ox, _) = self.origin;
        let (left, _, _, _) = self.frame;
        let panel_w = g.panel_w;
        let half = BOUNDARY_WIDTH / 2;
        let items = legend_items(heat);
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
        Ok(())
    }
}

/// The legend's entries of a heatmap: the boundary (or why there is none), cells without a
/// value, protective stops.
fn legend_items(heat: &Heat) -> Vec<(LegendMark, String)> {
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
    items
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
