//! `patwin plot` draws what the verdict grades, checked on the pixels of the binary's PNG of a
//! short real PFAI run (periodic force, aperiodic impedance, joint 1 along the tool's arc):
//! the event and the graded windows are shaded where the verdict grades, the twin's truth is
//! drawn, the aperiodic impedance panel draws the angle the impedance prescribes (its RMS
//! error against the truth is the verdict's own number), and the aperiodic panels are scaled
//! to the graded window, not to the start-up's transient.
//!
//! Where a panel lands on the figure comes from `render::layout` (the same drawing code, into
//! memory); which data it draws from `recording::figures`.

mod common;

use std::path::{Path, PathBuf};

use patwin_cli::plot::recording::figures;
use patwin_cli::plot::render::{Figure, Line, PanelLayout, STRIP_PX, colors, layout};
use plotters::style::RGBColor;
use serde_json::Value;

use common::png::Png;

/// The PASF's switch (s): the start-up under force control (two periods of ρ = 1 rad/s
/// instead of five) ends here, the steady window begins two periods (4 s) later.
const T_SWITCH: f64 = 4.0;
/// The operator's push (s): the paper's 36-40 s, moved and shortened.
const EVENT: (f64, f64) = (8.5, 10.0);
const STEADY_FROM: f64 = T_SWITCH + 4.0;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("patwin_plotfig_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `scenarios/pfai.json` with its start-up shortened to 4 s and the operator's push moved to
/// 8.5-10 s, the end of the run: 10 s instead of 40.
fn short_pfai(dir: &Path) -> PathBuf {
    let root = common::repo_root();
    let text = std::fs::read_to_string(root.join("scenarios/pfai.json")).unwrap();
    let mut s: Value = serde_json::from_str(&text).unwrap();
    s["name"] = "pfai_short".into();
    s["robot"] = root
        .join("robot/motoman_yr_upj3.urdf")
        .to_string_lossy()
        .into_owned()
        .into();
    s["duration_s"] = EVENT.1.into();
    s["control"]["pasf"]["t_switch"] = T_SWITCH.into();
    s["events_s"] = serde_json::json!([[EVENT.0, EVENT.1]]);
    s["operator"]["grasp"]["start_s"] = EVENT.0.into();
    let path = dir.join("pfai_short.json");
    std::fs::write(&path, serde_json::to_string_pretty(&s).unwrap()).unwrap();
    path
}

fn line<'f>(fig: &'f Figure, panel: usize, label_start: &str) -> &'f Line {
    fig.panels[panel]
        .lines
        .iter()
        .find(|l| {
            l.label
                .as_deref()
                .is_some_and(|s| s.starts_with(label_start))
        })
        .unwrap_or_else(|| {
            panic!(
                "panel '{}' has no line '{label_start}…'",
                fig.panels[panel].title
            )
        })
}

/// The pixel rows (top, bottom) a line's samples take in each pixel column of a panel.
fn rows_per_column(l: &PanelLayout, line: &Line, x: (f64, f64)) -> Vec<Option<(i32, i32)>> {
    let (left, _, right, _) = l.area;
    let mut out = vec![None; (right - left) as usize];
    for (&t, &y) in line.x.iter().zip(&line.y) {
        if t < x.0 || t > x.1 || !y.is_finite() {
            continue;
        }
        let (c, r) = l.pixel(t, y);
        if let Some(slot) = out.get_mut((c - left) as usize) {
            *slot = Some(slot.map_or((r, r), |(a, b): (i32, i32)| (a.min(r), b.max(r))));
        }
    }
    out
}

#[test]
fn the_figures_show_what_the_verdict_grades() {
    let dir = temp_dir("verdict");
    let scenario = short_pfai(&dir);
    let (rec, summary, out) = (
        dir.join("pfai_short.mcap"),
        dir.join("summary.json"),
        dir.join("figs"),
    );
    let arg = |p: &Path| p.to_string_lossy().into_owned();
    let (code, stderr) = common::patwin(&[
        "run",
        &arg(&scenario),
        "--out",
        &arg(&rec),
        "--summary",
        &arg(&summary),
        "--quiet",
    ]);
    assert!(matches!(code, Some(0 | 2)), "{code:?}: {stderr}");
    let (code, stderr) = common::patwin(&["plot", &arg(&rec), "--out", &arg(&out)]);
    assert_eq!(code, Some(0), "{stderr}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();

    let figs = figures(&rec).expect("figures of the recording");
    let (name, fig) = &figs[0];
    assert_eq!(name, "pfai_short_joint_1_s.png");
    let lay = layout(fig).unwrap();
    let png = Png::read(&out.join(name));
    assert_eq!((png.width, png.height), (fig.width, fig.height));
    let titles: Vec<&str> = fig.panels.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(titles[4], "aperiodic position (impedance)", "{titles:?}");

    // 1. Shading. The event (light yellow, the panel's whole height) and, as strips along the
    // bottom, the steady window (green: from 8 s, without 0.5 s after the event's start) and
    // the event's window (purple: from 9 s). The legend of the first panel names them.
    for (k, l) in lay.iter().enumerate() {
        let (_, top, _, bottom) = l.area;
        let column = |t: f64| l.pixel(t, l.y.0).0;
        let count = |t: f64, c: RGBColor, rows: std::ops::Range<i32>| {
            rows.filter(|&r| png.at((column(t), r)) == rgb(c)).count()
        };
        let body = top + 2..bottom - 2 * STRIP_PX - 2;
        let rows = body.len();
        assert!(
            count(9.5, colors::EVENT, body.clone()) > rows / 2,
            "panel {k}: the event is shaded"
        );
        assert!(
            count(6.5, colors::EVENT, body.clone()) < 20,
            "panel {k}: nothing shaded before the event"
        );
        let strip =
            |t: f64, level: i32| png.at((column(t), bottom - 1 - STRIP_PX / 2 - level * STRIP_PX));
        let (steady, event) = (rgb(colors::GRADED_STEADY), rgb(colors::GRADED_EVENT));
        assert_eq!(strip(8.25, 0), steady, "panel {k}: graded steady at 8.25 s");
        assert_eq!(strip(9.5, 0), steady, "panel {k}: graded steady at 9.5 s");
        assert_eq!(
            strip(9.5, 1),
            event,
            "panel {k}: graded event window at 9.5 s"
        );
        assert_ne!(strip(8.75, 0), steady, "panel {k}: settling after the edge");
        assert_ne!(strip(8.75, 1), event, "panel {k}: the event's first 0.5 s");
        assert_ne!(strip(7.5, 0), steady, "panel {k}: before the steady window");
    }
    // The legend's swatches: the colours outside the columns where they shade.
    let (left, top, right, bottom) = lay[0].area;
    let outside = |c: RGBColor, from: f64| {
        let x0 = lay[0].pixel(from, 0.0).0;
        (left..x0.min(right))
            .flat_map(|x| (top..bottom).map(move |y| (x, y)))
            .filter(|&p| png.at(p) == rgb(c))
            .count()
    };
    for (c, from, what) in [
        (colors::EVENT, EVENT.0, "event"),
        (colors::GRADED_STEADY, STEADY_FROM, "steady window"),
        (colors::GRADED_EVENT, EVENT.0, "event window"),
    ] {
        let n = outside(c, from);
        assert!(
            (150..400).contains(&n),
            "legend swatch of the {what}: {n} px"
        );
    }

    // 2. The truth is drawn, and it is /truth: the panel's truth line is the recording's
    // truth, and where truth and estimate part by more than 4 px the truth's colour lies on
    // the truth's rows (the estimate's would be 3 px or more off them).
    let recording = patwin::record::read_recording(&rec, &[patwin::record::topics::TRUTH]).unwrap();
    let truth_table = recording.table(patwin::record::topics::TRUTH).unwrap();
    for (panel, field) in [
        (1, "task_force"),
        (4, "task_position_aperiodic"),
        (5, "task_force_aperiodic"),
    ] {
        let recorded: Vec<f64> = truth_table.column(field).unwrap().element(0).collect();
        assert_eq!(
            line(fig, panel, "truth").y,
            recorded,
            "panel {panel}: {field}"
        );
    }
    let mut checked = 0;
    for (panel, l) in lay.iter().enumerate() {
        let span = EVENT; // the legends keep off it
        let truth = rows_per_column(l, line(fig, panel, "truth"), span);
        let estimate = rows_per_column(l, line(fig, panel, "estimate"), span);
        let (mut apart, mut hits) = (0, 0);
        for (c, (t, e)) in truth.iter().zip(&estimate).enumerate() {
            let (Some(t), Some(e)) = (t, e) else { continue };
            if t.0 - e.1 <= 4 && e.0 - t.1 <= 4 {
                continue; // they overlap on the figure
            }
            apart += 1;
            let x = l.area.0 + c as i32;
            let on = (t.0 - 2..=t.1 + 2).any(|y| png.at((x, y)) == rgb(colors::BLUE));
            hits += on as usize;
        }
        eprintln!("panel {panel}: truth drawn in {hits} of {apart} columns");
        assert!(
            hits * 10 >= apart * 9,
            "panel {panel}: truth drawn in {hits} of {apart} columns"
        );
        checked += apart;
    }
    assert!(
        checked >= 20,
        "truth and estimate part in {checked} columns only"
    );

    // 3. The aperiodic impedance panel draws the prescribed angle the verdict grades: its RMS
    // error against the truth over the event's graded window is the summary's.
    let objective = summary["objectives"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| {
            o["name"]
                .as_str()
                .is_some_and(|n| n.starts_with("joint_1_s aperiodic impedance (event"))
        })
        .expect("the aperiodic impedance's event objective");
    let (from, until) = (
        objective["from_s"].as_f64().unwrap(),
        objective["until_s"].as_f64().unwrap(),
    );
    let want_mm = objective["task"]["rms_error"].as_f64().unwrap();
    let ts = 1e-4;
    let rms = |a: &Line, b: &Line| {
        let (mut sum, mut n) = (0.0, 0);
        for ((&t, &x), &y) in a.x.iter().zip(&a.y).zip(&b.y) {
            // A recorded tick's time is the end of its step: graded at t - ts.
            if (from..=until).contains(&(t - ts)) {
                sum += (x - y) * (x - y);
                n += 1;
            }
        }
        assert!(n >= 9_000, "{n} ticks in the window");
        (sum / n as f64).sqrt()
    };
    let (prescribed, truth) = (line(fig, 4, "prescribed"), line(fig, 4, "truth"));
    let got_mm = rms(prescribed, truth);
    assert!(
        (got_mm - want_mm).abs() <= 1e-6 * want_mm,
        "the plotted prescribed angle's RMS error {got_mm} mm, the verdict's {want_mm} mm"
    );
    eprintln!("prescribed - truth RMS: plotted {got_mm} mm, verdict {want_mm} mm");
    // The equilibrium command (0 for the aperiodic position) would be a different error.
    let zero = Line::new(
        "zero",
        colors::BLACK,
        truth.x.clone(),
        vec![0.0; truth.y.len()],
    );
    let equilibrium_mm = rms(&zero, truth);
    eprintln!("equilibrium command - truth RMS: {equilibrium_mm} mm");
    assert!(
        (equilibrium_mm - want_mm).abs() > 0.5 * want_mm,
        "the check tells the prescribed angle ({want_mm} mm) from the equilibrium command \
         ({equilibrium_mm} mm)"
    );
    // On the pixels: where the prescribed angle is more than 6 px off the zero line, the
    // command's colour is on the prescribed angle's rows, not on zero.
    let l = &lay[4];
    let zero_row = l.pixel(0.0, 0.0).1;
    let mut off = 0;
    let (mut on_prescribed, mut on_zero) = (0, 0);
    for (c, r) in rows_per_column(l, prescribed, (from, until))
        .iter()
        .enumerate()
    {
        let Some(r) = r else { continue };
        if r.0 - zero_row <= 6 && zero_row - r.1 <= 6 {
            continue;
        }
        off += 1;
        let x = l.area.0 + c as i32;
        let v = rgb(colors::VERMILION);
        on_prescribed += (r.0 - 2..=r.1 + 2).any(|y| png.at((x, y)) == v) as usize;
        on_zero += (zero_row - 1..=zero_row + 1).any(|y| png.at((x, y)) == v) as usize;
    }
    eprintln!("prescribed on its rows in {on_prescribed} of {off} columns, on zero in {on_zero}");
    assert!(
        off >= 50,
        "the prescribed angle leaves zero in {off} columns only"
    );
    assert!(
        on_prescribed * 10 >= off * 9,
        "prescribed drawn in {on_prescribed} of {off} columns"
    );
    assert!(
        on_zero * 10 <= off,
        "the command at zero in {on_zero} of {off} columns"
    );

    // 4. The aperiodic panels are scaled to the graded window (from 8 s): the start-up's
    // transient is clipped (and the caption says so), and the data from 8 s on fills the
    // panel's height (scaled to all the data, it would fill less than 1/1.3 of it).
    for panel in [4, 5] {
        let l = &lay[panel];
        let lines = &fig.panels[panel].lines;
        let range = |t0: f64, t1: f64| {
            lines
                .iter()
                .flat_map(|ln| ln.x.iter().zip(&ln.y))
                .filter(|(t, y)| **t >= t0 && **t <= t1 && y.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, &y)| {
                    (a.min(y), b.max(y))
                })
        };
        let graded = range(STEADY_FROM, EVENT.1);
        let all = range(0.0, EVENT.1);
        assert!(
            all.1 - all.0 > 1.3 * (graded.1 - graded.0),
            "panel {panel}: the start-up's transient ({all:?}) dwarfs the graded data \
             ({graded:?}), or this check would not tell"
        );
        assert!(
            l.y.0 <= graded.0 && l.y.1 >= graded.1 && l.y.1 - l.y.0 <= 1.15 * (graded.1 - graded.0),
            "panel {panel}: y {:?} fits the graded data {graded:?}",
            l.y
        );
        let clipped = l.clipped.expect("the start-up is clipped");
        assert!(clipped.0 < l.y.0 || clipped.1 > l.y.1, "{clipped:?}");
        assert!(l.title.contains("t < 8 s clipped"), "{}", l.title);
        // On the pixels: the truth's colour from 8 s on spans most of the plot's height.
        let (_, top, _, bottom) = l.area;
        let (x0, x1) = (l.pixel(STEADY_FROM, 0.0).0, l.pixel(EVENT.1, 0.0).0);
        let rows: Vec<i32> = (top..bottom)
            .filter(|&y| (x0..x1).any(|x| png.at((x, y)) == rgb(colors::BLUE)))
            .collect();
        let spread = rows.last().unwrap() - rows[0];
        eprintln!(
            "panel {panel}: y {:?}, graded data {graded:?}, all {all:?}, clipped {clipped:?}, \
             spread {spread} of {} px",
            l.y,
            bottom - top
        );
        assert!(
            spread as f64 > 0.8 * (bottom - top) as f64,
            "panel {panel}: the graded data spans {spread} of {} px",
            bottom - top
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn rgb(c: RGBColor) -> [u8; 3] {
    [c.0, c.1, c.2]
}
