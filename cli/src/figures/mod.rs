//! `patwin figures`: the paper's analysis figures regenerated from patwin's own filters and
//! formulas, each as a PNG and its data as a CSV of the same stem.
//!
//! | stem | paper | what | computed with |
//! |---|---|---|---|
//! | `fig3_pasf_bode` | Fig. 3 | Bode of the first-order PASF, Π = 2π s, ρ = 0.01, 0.1, 1, 10 rad/s | eq. (5) ([`pasf_analytic`]); circles: the discrete filter measured at the harmonics ([`measure_lifted`]) |
//! | `fig4_separation` | Fig. 4 | separation of a periodic signal with pseudo-impulses at 6 and 21 s and white-noise bursts at 11-13 and 26-28 s | the discrete [`Pasf`] at Ts = 0.1 ms |
//! | `fig5_convergence` | Fig. 5 | convergence for ρ = 0.5, 1, 2, 4 rad/s, Π = 0.5 s | the discrete [`Pasf`] at Ts = 0.1 ms; closed form y_k |
//! | `fig7_complementary_sensitivity` | Fig. 7 | T(jω) of the six P/A controls for variations of the environment D, K | [`complementary_sensitivity`] |
//! | `interference_pasf_order` | — | interference \|F(1 - F)\| of the first-order vs higher-order PASF | [`pasf_analytic`], [`interference_at`] |
//!
//! Fig. 4: the paper's Π = 0.2π s is not a whole number of 0.1 ms samples; the nearest
//! whole-sample period, N = round(0.2π / 0.1 ms) = 6283 samples, Π = 0.6283 s, is used (the
//! filter rejects a period that is not a whole number of samples). The paper says its example
//! uses ρ = 1 and ρ = 0.01, and that two separation frequencies can serve the transient and the
//! steady phase "as shown in Fig. 4": here ρ = 1 rad/s for t < 15 s and 0.01 rad/s after, so
//! that the first impulse and burst are separated with ρ = 1 and the second pair with ρ = 0.01.
//! The approximate interference (the paper's green line, eq. 7) is x̂_pa = (1 - F) x̂_p: a second
//! PASF with the same schedule applied to x̂_p, its aperiodic output. Its CSV has every 20th
//! sample (500 Hz), to stay small.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::plot::render::{
    Band, Figure, HLine, Line, Mark, Panel, RenderError, Span, colors, render,
};
use patwin::analysis::bode::{Bode, log_grid, sort_dedup};
use patwin::analysis::interference::interference_at;
use patwin::analysis::pasf_response::{measure_lifted, pasf_analytic};
use patwin::analysis::sensitivity::{SensitivityParams, complementary_sensitivity};
use patwin::control::{ControlError, ControlType, Pasf};

/// Sample time of the time-domain figures (s): the paper's 0.1 ms.
pub const TS: f64 = 1e-4;
/// Fig. 3: period (s) and separation frequencies (rad/s).
pub const FIG3_PERIOD: f64 = 2.0 * PI;
pub const FIG3_RHOS: [f64; 4] = [0.01, 0.1, 1.0, 10.0];
/// Fig. 4: samples per period (the nearest whole number to 0.2π s / 0.1 ms), duration (s),
/// separation frequencies before and after `FIG4_SWITCH` (s).
pub const FIG4_SAMPLES: usize = 6283;
pub const FIG4_DURATION: f64 = 30.0;
pub const FIG4_RHOS: (f64, f64) = (1.0, 0.01);
pub const FIG4_SWITCH: f64 = 15.0;
/// Every how many samples the time-domain CSVs have a row (Fig. 4: 2 ms, Fig. 5: 2.5 ms).
pub const FIG4_CSV_EVERY: usize = 20;
pub const FIG5_CSV_EVERY: usize = 25;
/// Fig. 5: period (s), separation frequencies (rad/s), duration (s).
pub const FIG5_PERIOD: f64 = 0.5;
pub const FIG5_RHOS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
pub const FIG5_DURATION: f64 = 8.0;
/// Fig. 7: environment variations (D in N s/m, K in N/m); the first is the nominal one.
pub const FIG7_ENVIRONMENTS: [(f64, f64); 5] = [
    (10.0, 1000.0),
    (1.0, 1000.0),
    (100.0, 1000.0),
    (10.0, 100.0),
    (10.0, 10000.0),
];
/// Orders compared in the interference figure.
pub const INTERFERENCE_ORDERS: [usize; 4] = [1, 2, 3, 4];

/// Errors of `patwin figures`.
#[derive(Debug, thiserror::Error)]
pub enum FiguresError {
    #[error("figure {figure}: {source}")]
    Filter {
        figure: &'static str,
        #[source]
        source: ControlError,
    },
    #[error("cannot write {}: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
    #[error("cannot write {}: {source}", path.display())]
    Render {
        path: PathBuf,
        #[source]
        source: RenderError,
    },
}

/// A table of numbers written as CSV (an empty cell for NaN).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    fn new(header: Vec<String>) -> Csv {
        Csv {
            header,
            rows: Vec::new(),
        }
    }

    /// The CSV text: a header line, then one line per row; numbers to about 7 significant
    /// digits, NaN as an empty cell.
    pub fn to_text(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for row in &self.rows {
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    s.push(',');
                }
                if v.is_finite() {
                    // About 7 significant digits (f32's shortest round-trip form): enough for
                    // plotting and checks, and a third of the size of f64's.
                    let _ = write!(s, "{}", *v as f32);
                } else if v.is_infinite() {
                    s.push_str(if *v > 0.0 { "inf" } else { "-inf" });
                }
            }
            s.push('\n');
        }
        s
    }
}

/// One generated figure: its picture and its data.
#[derive(Debug, Clone)]
pub struct Generated {
    pub stem: &'static str,
    pub figure: Figure,
    pub csv: Csv,
}

/// Files written for one figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    pub png: PathBuf,
    pub csv: PathBuf,
}

/// Computes every figure (no files).
pub fn all() -> Result<Vec<Generated>, FiguresError> {
    Ok(vec![fig3()?, fig4()?, fig5()?, fig7(), interference()])
}

/// Computes every figure and writes `<stem>.png` and `<stem>.csv` into `out_dir` (created).
pub fn write_all(out_dir: &Path) -> Result<Vec<Written>, FiguresError> {
    std::fs::create_dir_all(out_dir).map_err(|e| FiguresError::Write {
        path: out_dir.to_path_buf(),
        reason: e.to_string(),
    })?;
    let figures = all()?;
    let write = |g: &Generated| -> Result<Written, FiguresError> {
        let png = out_dir.join(format!("{}.png", g.stem));
        let csv = out_dir.join(format!("{}.csv", g.stem));
        patwin::output::write_atomic(&csv, g.csv.to_text().as_bytes()).map_err(|e| {
            FiguresError::Write {
                path: csv.clone(),
                reason: e.to_string(),
            }
        })?;
        render(&g.figure, &png).map_err(|source| FiguresError::Render {
            path: png.clone(),
            source,
        })?;
        Ok(Written { png, csv })
    };
    // Two threads: rendering dominates and the figures are independent.
    let (a, b) = figures.split_at(figures.len() / 2);
    let (ra, rb) = std::thread::scope(|s| {
        let h = s.spawn(|| a.iter().map(write).collect::<Vec<_>>());
        let rb: Vec<_> = b.iter().map(write).collect();
        (h.join(), rb)
    });
    let ra = ra.map_err(|_| FiguresError::Write {
        path: out_dir.to_path_buf(),
        reason: "a drawing thread panicked".into(),
    })?;
    ra.into_iter().chain(rb).collect()
}

fn filter_err(figure: &'static str) -> impl Fn(ControlError) -> FiguresError {
    move |source| FiguresError::Filter { figure, source }
}

fn fmt_rho(r: f64) -> String {
    format!("{r}")
}

/// Fig. 3: gain and phase of the first-order PASF (eq. 5) for several ρ, Π = 2π s.
///
/// CSV columns: `omega_rad_s`, `harmonic_k` (k where ω = 2πk/Π exactly, else empty), then per ρ
/// `gain_db_rho_<ρ>`, `phase_deg_rho_<ρ>` (analytic) and `measured_gain_db_rho_<ρ>` (the
/// discrete filter, at the harmonics only).
pub fn fig3() -> Result<Generated, FiguresError> {
    let period = FIG3_PERIOD;
    let w0 = 2.0 * PI / period;
    let (lo, hi) = (0.1, 10.0);
    let mut omegas = log_grid(lo, hi, 1500);
    let harmonics: Vec<f64> = (1..)
        .map(|k| k as f64 * w0)
        .take_while(|&w| w <= hi)
        .collect();
    // Resolve the narrow peaks of small ρ: points at k·ω0 ± a few half-widths.
    for &w in &harmonics {
        for &rho in &FIG3_RHOS {
            let half = (2.0 / period) * (rho * period / 2.0).atan();
            for m in [0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0] {
                for s in [-1.0, 1.0] {
                    omegas.push(w + s * m * half);
                }
            }
        }
    }
    omegas.retain(|&w| (lo..=hi).contains(&w));
    omegas.extend(&harmonics);
    sort_dedup(&mut omegas);
    let harmonic_of = |w: f64| -> f64 {
        let k = (w / w0).round();
        if k >= 1.0 && (w - k * w0).abs() <= 1e-12 * w {
            k
        } else {
            f64::NAN
        }
    };
    let mut header = vec!["omega_rad_s".to_string(), "harmonic_k".to_string()];
    for &r in &FIG3_RHOS {
        header.push(format!("gain_db_rho_{}", fmt_rho(r)));
        header.push(format!("phase_deg_rho_{}", fmt_rho(r)));
        header.push(format!("measured_gain_db_rho_{}", fmt_rho(r)));
    }
    let mut csv = Csv::new(header);
    let x = Arc::new(omegas.clone());
    let mut gains: Vec<Vec<f64>> = vec![Vec::new(); FIG3_RHOS.len()];
    let mut phases: Vec<Vec<f64>> = vec![Vec::new(); FIG3_RHOS.len()];
    let mut measured: Vec<Vec<(f64, f64)>> = vec![Vec::new(); FIG3_RHOS.len()];
    for &w in &omegas {
        let k = harmonic_of(w);
        let mut row = vec![w, k];
        for (i, &rho) in FIG3_RHOS.iter().enumerate() {
            let b = Bode::from_complex(pasf_analytic(1, rho, period, w));
            gains[i].push(b.gain_db);
            phases[i].push(b.phase_deg);
            let m = if k.is_finite() && k <= 5.0 {
                let h = measure_lifted(1, rho, period, w).map_err(filter_err("fig3"))?;
                let g = Bode::from_complex(h).gain_db;
                measured[i].push((w, g));
                g
            } else {
                f64::NAN
            };
            row.extend([b.gain_db, b.phase_deg, m]);
        }
        csv.rows.push(row);
    }
    let mut gain = Panel {
        title: "gain of F(jω), eq. (5)".into(),
        x_label: "ω (rad/s)".into(),
        y_label: "gain (dB)".into(),
        x_log: true,
        x_range: Some((lo, hi)),
        y_range: Some((-50.0, 5.0)),
        ..Default::default()
    };
    let mut phase = Panel {
        title: "phase of F(jω)".into(),
        x_label: "ω (rad/s)".into(),
        y_label: "phase (deg)".into(),
        x_log: true,
        x_range: Some((lo, hi)),
        y_range: Some((-95.0, 95.0)),
        ..Default::default()
    };
    for (i, &rho) in FIG3_RHOS.iter().enumerate() {
        let c = colors::CYCLE[i];
        gain.lines
            .push(Line::new(format!("ρ = {rho} rad/s"), c, x.clone(), gains[i].clone()).width(2));
        phase
            .lines
            .push(Line::new(format!("ρ = {rho} rad/s"), c, x.clone(), phases[i].clone()).width(2));
        let (mx, my): (Vec<f64>, Vec<f64>) = measured[i].iter().copied().unzip();
        let mut l = Line::new("", c, Arc::new(mx), my).mark(Mark::Circles);
        l.label = (i == 0).then(|| "discrete filter, measured".to_string());
        gain.lines.push(l);
    }
    gain.hlines.push(HLine {
        label: None,
        y: 0.0,
        color: colors::GREY,
    });
    Ok(Generated {
        stem: "fig3_pasf_bode",
        figure: Figure {
            title: "Fig. 3: first-order PASF, Π = 2π s: 0 dB and 0° at the harmonics 2πk/Π (k = 1, 2, ...)".into(),
            width: 1400,
            height: 1000,
            cols: 1,
            panels: vec![gain, phase],
        },
        csv,
    })
}

/// Deterministic standard normal numbers (xorshift64* and Box-Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((v >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * PI * b).cos()
    }
}

/// The Fig. 4 input: (x, true periodic part) at sample n.
fn fig4_signal(period: f64, n: usize, noise: &mut Noise) -> (f64, f64) {
    let t = n as f64 * TS;
    let w0 = 2.0 * PI / period;
    let xp = (w0 * t).sin() + 0.4 * (3.0 * w0 * t + 0.5).sin();
    // Pseudo-impulses: 10 ms pulses of height 4 at 6 s and 21 s.
    let impulse = if (6.0..6.01).contains(&t) || (21.0..21.01).contains(&t) {
        4.0
    } else {
        0.0
    };
    let burst = if (11.0..13.0).contains(&t) || (26.0..28.0).contains(&t) {
        0.5 * noise.normal()
    } else {
        0.0
    };
    (xp + impulse + burst, xp)
}

/// Fig. 4: a separation example (see the module docs).
///
/// CSV columns (every 20th sample): `t_s`, `x`, `x_periodic_true`, `x_aperiodic_true`,
/// `x_periodic_est`, `x_aperiodic_est`, `interference`, `rho_rad_s`.
pub fn fig4() -> Result<Generated, FiguresError> {
    let period = FIG4_SAMPLES as f64 * TS;
    let e = filter_err("fig4");
    let mut f = Pasf::new(period, FIG4_RHOS.0, TS).map_err(&e)?;
    let mut g = Pasf::new(period, FIG4_RHOS.0, TS).map_err(&e)?;
    let n = (FIG4_DURATION / TS).round() as usize;
    let switch = (FIG4_SWITCH / TS).round() as usize;
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
    let mut cols: [Vec<f64>; 6] = Default::default();
    let mut csv = Csv::new(
        [
            "t_s",
            "x",
            "x_periodic_true",
            "x_aperiodic_true",
            "x_periodic_est",
            "x_aperiodic_est",
            "interference",
            "rho_rad_s",
        ]
        .map(String::from)
        .to_vec(),
    );
    let mut t = Vec::with_capacity(n);
    for i in 0..n {
        if i == switch {
            f.set_rho(FIG4_RHOS.1).map_err(&e)?;
            g.set_rho(FIG4_RHOS.1).map_err(&e)?;
        }
        let (x, xp) = fig4_signal(period, i, &mut noise);
        let (p, a) = f.step(x);
        let (_, pa) = g.step(p);
        let ti = i as f64 * TS;
        t.push(ti);
        for (c, v) in cols.iter_mut().zip([x, xp, x - xp, p, a, pa]) {
            c.push(v);
        }
        if i % FIG4_CSV_EVERY == 0 {
            csv.rows.push(vec![ti, x, xp, x - xp, p, a, pa, f.rho()]);
        }
    }
    let t = Arc::new(t);
    let span = || Span {
        label: Some(format!(
            "ρ = {} rad/s (then {} rad/s)",
            FIG4_RHOS.0, FIG4_RHOS.1
        )),
        x0: 0.0,
        x1: FIG4_SWITCH,
        color: colors::STARTUP,
        band: Band::Full,
    };
    let panel = |title: &str, y: &str, lines: Vec<Line>| Panel {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: y.into(),
        lines,
        spans: vec![span()],
        x_range: Some((0.0, FIG4_DURATION)),
        ..Default::default()
    };
    let [x, xp, xa, p, a, pa] = cols;
    let panels = vec![
        panel(
            "original signal x = periodic + pseudo-impulses (6, 21 s) + white noise (11-13, 26-28 s)",
            "x",
            vec![Line::new("x", colors::BLACK, t.clone(), x).width(1)],
        ),
        panel(
            "estimated periodic signal",
            "x̂_p",
            vec![
                Line::new("x̂_p (PASF)", colors::BLUE, t.clone(), p).width(1),
                Line::new("true periodic part", colors::GREY, t.clone(), xp).width(1),
            ],
        ),
        panel(
            "estimated aperiodic signal",
            "x̂_a",
            vec![
                Line::new("x̂_a (PASF)", colors::VERMILION, t.clone(), a).width(1),
                Line::new("true aperiodic part", colors::GREY, t.clone(), xa).width(1),
            ],
        ),
        panel(
            "approximate interference x̂_pa = (1 - F) x̂_p, eq. (7)",
            "x̂_pa",
            vec![Line::new("interference", colors::GREEN, t.clone(), pa).width(1)],
        ),
    ];
    Ok(Generated {
        stem: "fig4_separation",
        figure: Figure {
            title: format!(
                "Fig. 4: separation by the first-order PASF, Π = 0.2π s taken as {FIG4_SAMPLES} samples of 0.1 ms = {period:.4} s (nearest whole-sample period); ρ = 1 rad/s until 15 s (shaded), then 0.01 rad/s"
            ),
            width: 1600,
            height: 1300,
            cols: 1,
            panels,
        },
        csv,
    })
}

/// The closed form of Fig. 5: the fraction of a periodic signal switched on at k = 0 that the
/// first-order PASF has separated in period k, `y_k = 1 - (2/(2 + ρΠ)) p^k`,
/// `p = (2 - ρΠ)/(2 + ρΠ)`.
pub fn convergence_closed_form(rho: f64, period: f64, k: u32) -> f64 {
    let a = rho * period;
    let p = (2.0 - a) / (2.0 + a);
    1.0 - 2.0 / (2.0 + a) * p.powi(k as i32)
}

/// Fig. 5: convergence of the first-order PASF for several ρ, Π = 0.5 s. The input
/// x = 1 + 0.5 sin(2πt/Π) (never zero) is switched on at t = 0; in period k every sample of
/// x̂_p is y_k·x.
///
/// CSV columns (every 25th sample): `t_s`, `period_k`, `x`, then `xp_rho_<ρ>` per ρ.
pub fn fig5() -> Result<Generated, FiguresError> {
    let period = FIG5_PERIOD;
    let e = filter_err("fig5");
    let n_per = (period / TS).round() as usize;
    let n = (FIG5_DURATION / TS).round() as usize;
    let mut filters: Vec<Pasf> = FIG5_RHOS
        .iter()
        .map(|&r| Pasf::new(period, r, TS))
        .collect::<Result<_, _>>()
        .map_err(&e)?;
    let mut header = vec!["t_s".to_string(), "period_k".to_string(), "x".to_string()];
    header.extend(FIG5_RHOS.iter().map(|r| format!("xp_rho_{}", fmt_rho(*r))));
    let mut csv = Csv::new(header);
    let mut t = Vec::with_capacity(n);
    let mut x = Vec::with_capacity(n);
    let mut xp: Vec<Vec<f64>> = vec![Vec::with_capacity(n); FIG5_RHOS.len()];
    // Separated fraction per period, sampled a quarter period in (where x = 1.5).
    let mut ratio: Vec<Vec<(f64, f64)>> = vec![Vec::new(); FIG5_RHOS.len()];
    for i in 0..n {
        let ti = i as f64 * TS;
        let xi = 1.0 + 0.5 * (2.0 * PI * ti / period).sin();
        t.push(ti);
        x.push(xi);
        let mut row = vec![ti, (i / n_per) as f64, xi];
        for (k, f) in filters.iter_mut().enumerate() {
            let (p, _) = f.step(xi);
            xp[k].push(p);
            row.push(p);
            if i % n_per == n_per / 4 {
                ratio[k].push(((i / n_per) as f64 * period, p / xi));
            }
        }
        if i % FIG5_CSV_EVERY == 0 {
            csv.rows.push(row);
        }
    }
    let t = Arc::new(t);
    let mut signals = Panel {
        title: "periodic input x switched on at t = 0 and the estimated periodic signal x̂_p".into(),
        x_label: "time (s)".into(),
        y_label: "x, x̂_p".into(),
        x_range: Some((0.0, FIG5_DURATION)),
        ..Default::default()
    };
    signals
        .lines
        .push(Line::new("input x", colors::GREY, t.clone(), x).width(1));
    let mut conv = Panel {
        title: "separated fraction x̂_p / x per period: discrete filter (circles), y_k closed form (line), 1 - exp(-ρt) (dashed)".into(),
        x_label: "time (s)".into(),
        y_label: "fraction separated".into(),
        x_range: Some((0.0, FIG5_DURATION)),
        y_range: Some((0.0, 1.05)),
        ..Default::default()
    };
    let fine: Vec<f64> = (0..=800)
        .map(|i| i as f64 * FIG5_DURATION / 800.0)
        .collect();
    let fine = Arc::new(fine);
    for (k, &rho) in FIG5_RHOS.iter().enumerate() {
        let c = colors::CYCLE[k];
        signals
            .lines
            .push(Line::new(format!("x̂_p, ρ = {rho} rad/s"), c, t.clone(), xp[k].clone()).width(1));
        let (mx, my): (Vec<f64>, Vec<f64>) = ratio[k].iter().copied().unzip();
        let kmax = (FIG5_DURATION / period) as u32;
        let kx: Vec<f64> = (0..=kmax).map(|j| j as f64 * period).collect();
        let ky: Vec<f64> = (0..=kmax)
            .map(|j| convergence_closed_form(rho, period, j))
            .collect();
        conv.lines
            .push(Line::new(format!("ρ = {rho} rad/s"), c, Arc::new(kx), ky));
        let mut m = Line::new("", c, Arc::new(mx), my).mark(Mark::Circles);
        m.label = None;
        conv.lines.push(m);
        let mut d = Line::new(
            "",
            c,
            fine.clone(),
            fine.iter().map(|t| 1.0 - (-rho * t).exp()).collect(),
        )
        .mark(Mark::Dashed)
        .width(1);
        d.label = None;
        conv.lines.push(d);
    }
    Ok(Generated {
        stem: "fig5_convergence",
        figure: Figure {
            title:
                "Fig. 5: convergence of the first-order PASF, Π = 0.5 s (ρΠ = 2 at ρ = 4: deadbeat)"
                    .into(),
            width: 1600,
            height: 1100,
            cols: 1,
            panels: vec![signals, conv],
        },
        csv,
    })
}

/// Points per period 2π/Π of the PASF's comb at which Fig. 7 samples T(jω) inside each bin.
pub const FIG7_POINTS_PER_COMB: f64 = 8.0;

/// T(jω) of Fig. 7 on one bin of the log grid: the value at the bin's start and the smallest
/// and largest gain inside the bin, sampled at least [`FIG7_POINTS_PER_COMB`] times per period
/// of the PASF's comb (F repeats every 2π/Π rad/s, so T ripples that fast: a plain log grid
/// would alias the ripple).
fn fig7_bin(c: ControlType, p: &SensitivityParams, w0: f64, w1: f64) -> (Bode, f64, f64) {
    let at = Bode::from_complex(complementary_sensitivity(c, p, w0));
    let comb = 2.0 * PI / p.period;
    let n = (((w1 - w0) / comb) * FIG7_POINTS_PER_COMB).ceil().max(4.0) as usize;
    let (mut lo, mut hi) = (at.gain_db, at.gain_db);
    for i in 1..n {
        let w = w0 + (w1 - w0) * i as f64 / n as f64;
        let g = Bode::from_complex(complementary_sensitivity(c, p, w)).gain_db;
        lo = lo.min(g);
        hi = hi.max(g);
    }
    (at, lo, hi)
}

/// Fig. 7: T(jω) of the six P/A controls with the caption's parameters and variations of the
/// environment's D and K ([`FIG7_ENVIRONMENTS`]). T ripples with the PASF's comb (period
/// 2π/Π = 1 rad/s here): each curve is drawn as the band between the smallest and largest gain
/// in each of 600 log-spaced bins (see [`fig7_bin`]), the phase at the bins' starts, in
/// [0°, 360°) (T ≈ -1 at low frequency: 180°).
///
/// CSV columns: `omega_rad_s` (a bin's start; the bin ends at the next row's), then per control
/// and environment `<control>_D<D>_K<K>_gain_db` (at ω), `..._gain_min_db`, `..._gain_max_db`
/// (over the bin), `..._phase_deg` (at ω).
pub fn fig7() -> Generated {
    let edges = log_grid(1e-2, 1e4, 601);
    let omegas: Vec<f64> = edges[..edges.len() - 1].to_vec();
    let x = Arc::new(omegas.clone());
    let mut header = vec!["omega_rad_s".to_string()];
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let mut gain_panels = Vec::new();
    let mut phase_panels = Vec::new();
    // The 30 curves are independent: compute them on the available cores.
    let jobs: Vec<(ControlType, f64, f64)> = ControlType::PA
        .iter()
        .flat_map(|&c| FIG7_ENVIRONMENTS.iter().map(move |&(d, k)| (c, d, k)))
        .collect();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 8);
    let curve = |&(c, d, k): &(ControlType, f64, f64)| -> [Vec<f64>; 4] {
        let p = SensitivityParams {
            d,
            k,
            ..SensitivityParams::default()
        };
        let mut out: [Vec<f64>; 4] = Default::default();
        for w in edges.windows(2) {
            let (b, lo, hi) = fig7_bin(c, &p, w[0], w[1]);
            let phase = if b.phase_deg < 0.0 {
                b.phase_deg + 360.0
            } else {
                b.phase_deg
            };
            for (o, v) in out.iter_mut().zip([b.gain_db, lo, hi, phase]) {
                o.push(v);
            }
        }
        out
    };
    let curves: Vec<[Vec<f64>; 4]> = std::thread::scope(|s| {
        let chunk = jobs.len().div_ceil(threads);
        let handles: Vec<_> = jobs
            .chunks(chunk)
            .map(|part| s.spawn(move || part.iter().map(curve).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("fig7 worker"))
            .collect()
    });
    let mut curves = curves.into_iter();
    for (ci, &c) in ControlType::PA.iter().enumerate() {
        let letter = (b'a' + ci as u8) as char;
        let mut gp = Panel {
            title: format!("({letter}) {}: gain of T(jω)", c.name().to_uppercase()),
            x_label: "ω (rad/s)".into(),
            y_label: "gain (dB)".into(),
            x_log: true,
            ..Default::default()
        };
        let mut pp = Panel {
            title: format!("({letter}) {}: phase of T(jω)", c.name().to_uppercase()),
            x_label: "ω (rad/s)".into(),
            y_label: "phase (deg)".into(),
            x_log: true,
            ..Default::default()
        };
        for (ei, &(d, k)) in FIG7_ENVIRONMENTS.iter().enumerate() {
            let [g, lo, hi, ph] = curves.next().expect("one curve per job");
            for q in ["gain_db", "gain_min_db", "gain_max_db", "phase_deg"] {
                header.push(format!("{}_D{d}_K{k}_{q}", c.name()));
            }
            let label = format!("D = {d}, K = {k}");
            let color = colors::CYCLE[ei];
            // One legend per row of panels is enough.
            let legend = ci == 0 || ci == 3;
            let mut band = Line::new(label.clone(), color, x.clone(), hi.clone()).width(1);
            band.lower = Some(lo.clone());
            if !legend {
                band.label = None;
            }
            gp.lines.push(band);
            let mut pl = Line::new(label, color, x.clone(), ph.clone()).width(1);
            pl.label = None;
            pp.lines.push(pl);
            columns.extend([g, lo, hi, ph]);
        }
        gain_panels.push(gp);
        phase_panels.push(pp);
    }
    let mut csv = Csv::new(header);
    for (i, &w) in omegas.iter().enumerate() {
        let mut row = vec![w];
        row.extend(columns.iter().map(|c| c[i]));
        csv.rows.push(row);
    }
    // Rows: gains (a)-(c), phases (a)-(c), gains (d)-(f), phases (d)-(f).
    let mut panels = Vec::new();
    let mut g = gain_panels.into_iter();
    let mut p = phase_panels.into_iter();
    for _ in 0..2 {
        panels.extend(g.by_ref().take(3));
        panels.extend(p.by_ref().take(3));
    }
    let s = SensitivityParams::default();
    Generated {
        stem: "fig7_complementary_sensitivity",
        figure: Figure {
            title: format!(
                "Fig. 7: T(jω) of the six P/A controls; Mn = {}, Ki = {}, Kd = {}, Kf = {}, Mv = {}, Dv = {}, Kv = {}, ρ = {} rad/s, Π = 2π s, DOB g = {} rad/s; band: gain min..max per bin (PASF comb ripple)",
                s.mn, s.ki, s.kd, s.kf, s.mv, s.dv, s.kv, s.rho, s.g
            ),
            width: 2000,
            height: 1700,
            cols: 3,
            panels,
        },
        csv,
    }
}

/// The interference |F(1 - F)| of eq. (7) for the first-order and the Butterworth PASF of
/// orders 2-4: against ω at Π = 2π s, ρ = 1 rad/s (Fig. 3's setting), and against the
/// normalised lifted frequency w = (2/(ρΠ)) tan(ωΠ/2), where it depends on the order only.
///
/// CSV columns: `omega_rad_s`, `order<m>_db` (at Π = 2π s, ρ = 1), `w_normalised`,
/// `w_order<m>_db` — two grids of equal length side by side.
pub fn interference() -> Generated {
    let (period, rho) = (FIG3_PERIOD, 1.0);
    let omegas = log_grid(0.1, 10.0, 2000);
    let ws = log_grid(1e-3, 1e3, 2000);
    let db = |v: f64| 20.0 * v.max(1e-15).log10();
    let one = nalgebra::Complex::new(1.0, 0.0);
    let mut csv = Csv::new({
        let mut h = vec!["omega_rad_s".to_string()];
        h.extend(INTERFERENCE_ORDERS.iter().map(|m| format!("order{m}_db")));
        h.push("w_normalised".into());
        h.extend(INTERFERENCE_ORDERS.iter().map(|m| format!("w_order{m}_db")));
        h
    });
    let mut by_omega: Vec<Vec<f64>> = vec![Vec::new(); INTERFERENCE_ORDERS.len()];
    let mut by_w: Vec<Vec<f64>> = vec![Vec::new(); INTERFERENCE_ORDERS.len()];
    for (i, (&w, &wn)) in omegas.iter().zip(&ws).enumerate() {
        let mut row = vec![w];
        for (k, &m) in INTERFERENCE_ORDERS.iter().enumerate() {
            let f = pasf_analytic(m, rho, period, w);
            let v = db((f * (one - f)).norm());
            by_omega[k].push(v);
            row.push(v);
        }
        row.push(wn);
        for (k, &m) in INTERFERENCE_ORDERS.iter().enumerate() {
            let v = db(interference_at(m, wn));
            by_w[k].push(v);
            row.push(v);
        }
        debug_assert_eq!(csv.header.len(), row.len(), "row {i}");
        csv.rows.push(row);
    }
    let (xo, xw) = (Arc::new(omegas), Arc::new(ws));
    let mut a = Panel {
        title: "|F(1 - F)| against ω, Π = 2π s, ρ = 1 rad/s".into(),
        x_label: "ω (rad/s)".into(),
        y_label: "interference (dB)".into(),
        x_log: true,
        x_range: Some((0.1, 10.0)),
        y_range: Some((-60.0, 8.0)),
        ..Default::default()
    };
    let mut b = Panel {
        title: "|F(1 - F)| against the normalised lifted frequency w = (2/(ρΠ)) tan(ωΠ/2)".into(),
        x_label: "w (w = 1 at the separation frequency)".into(),
        y_label: "interference (dB)".into(),
        x_log: true,
        x_range: Some((1e-3, 1e3)),
        y_range: Some((-125.0, 8.0)),
        ..Default::default()
    };
    for (k, &m) in INTERFERENCE_ORDERS.iter().enumerate() {
        let label = if m == 1 {
            "first order, eq. (4)".to_string()
        } else {
            format!("order {m} (Butterworth)")
        };
        let c = colors::CYCLE[k];
        a.lines
            .push(Line::new(label.clone(), c, xo.clone(), by_omega[k].clone()));
        b.lines
            .push(Line::new(label, c, xw.clone(), by_w[k].clone()));
    }
    for p in [&mut a, &mut b] {
        p.hlines.push(HLine {
            label: Some("-6 dB: peak of the first order (0.5)".into()),
            y: db(0.5),
            color: colors::GREY,
        });
    }
    Generated {
        stem: "interference_pasf_order",
        figure: Figure {
            title: "Interference of the estimated P/A signals, eq. (7): first-order vs higher-order PASF (lower away from ρ, higher peak near it)".into(),
            width: 1400,
            height: 1100,
            cols: 1,
            panels: vec![a, b],
        },
        csv,
    }
}
