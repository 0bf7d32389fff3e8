//! The toolkit shared by the figures drawn by hand (the sweep's heatmaps): the bundled font's
//! text styles and widths, number and tick formatting, nice steps, and the colour scale with
//! its colour map (viridis).

use plotters::prelude::*;

/// Font family name the bundled font is registered under (by `render`).
pub const FONT: &str = "sans-serif";

pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FONT, size).into_font().color(&BLACK)
}

pub(crate) fn text_width(text: &str, size: u32) -> i32 {
    (FONT, size)
        .into_font()
        .box_size(text)
        .map_or(text.len() as i32 * size as i32 / 2, |(w, _)| w as i32)
}

/// The crate's tick formatter: the labels of a continuous axis's ticks (the line panels' axes,
/// the heatmaps' colour bar). The heatmaps' own axes are categorical, one label per value (see
/// `compact`).
/// A tick label formatter for an axis spanning `span`: values within 1e-9 of the span of zero
/// are 0 (no "-5.6e-17" from a tick computed as a sum), others have the digits the span needs.
pub fn tick_formatter(span: f64) -> impl Fn(&f64) -> String {
    move |v: &f64| {
        let v = if v.abs() <= 1e-9 * span.abs() {
            0.0
        } else {
            *v
        };
        let a = v.abs();
        if a != 0.0 && !(1e-3..1e5).contains(&a) {
            format!("{v:.1e}")
        } else {
            let s = format!("{v:.4}");
            let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
            if s == "-0" { "0".into() } else { s }
        }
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

/// A colour scale (linear or logarithmic) from `lo` to `hi`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scale {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) log: bool,
}

impl Scale {
    pub(crate) fn new(values: &[f64], limits: &[f64]) -> Scale {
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
    pub(crate) fn t(&self, v: f64) -> f64 {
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

    pub(crate) fn contains(&self, v: f64) -> bool {
        v >= self.lo * (1.0 - 1e-9) && v <= self.hi * (1.0 + 1e-9)
    }

    /// Tick values inside the scale.
    pub(crate) fn ticks(&self) -> Vec<f64> {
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
pub(crate) fn nice_step(raw: f64) -> f64 {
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
pub(crate) fn viridis(t: f64) -> RGBColor {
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

pub(crate) fn luminance(c: RGBColor) -> f64 {
    (0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64) / 255.0
}
