//! `patwin figures`: the data behind the paper's analysis figures (checked from the CSV text
//! that is written) and the files `write_all` produces.

use std::f64::consts::PI;

use patwin::control::ControlType;
use patwin_cli::figures::{
    self, FIG3_PERIOD, FIG3_RHOS, FIG5_PERIOD, FIG5_RHOS, FIG7_ENVIRONMENTS,
};

/// Parses CSV text into a header and rows (an empty cell is NaN).
fn parse(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            let r: Vec<f64> = l
                .split(',')
                .map(|c| {
                    if c.is_empty() {
                        f64::NAN
                    } else {
                        c.parse().unwrap()
                    }
                })
                .collect();
            assert_eq!(r.len(), header.len(), "{l}");
            r
        })
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn fig3_is_0_db_at_the_harmonics() {
    let (h, rows) = parse(&figures::fig3().unwrap().csv.to_text());
    let w0 = 2.0 * PI / FIG3_PERIOD;
    let k = col(&h, "harmonic_k");
    let harmonics: Vec<&Vec<f64>> = rows.iter().filter(|r| r[k].is_finite()).collect();
    assert!(harmonics.len() >= 9, "harmonics 1..9 in 0.1..10 rad/s");
    for r in harmonics {
        assert!(
            (r[0] - r[k] * w0).abs() <= 1e-6 * r[0],
            "ω = {} is not 2πk/Π",
            r[0]
        );
        for rho in FIG3_RHOS {
            let g = r[col(&h, &format!("gain_db_rho_{rho}"))];
            let p = r[col(&h, &format!("phase_deg_rho_{rho}"))];
            assert!(g.abs() < 1e-4, "ρ = {rho}, k = {}: {g} dB", r[k]);
            assert!(p.abs() < 1e-3, "ρ = {rho}, k = {}: {p}°", r[k]);
            let m = r[col(&h, &format!("measured_gain_db_rho_{rho}"))];
            if r[k] <= 5.0 {
                assert!(
                    m.abs() < 1e-3,
                    "discrete filter, ρ = {rho}, k = {}: {m} dB",
                    r[k]
                );
            }
        }
    }
    // Between the harmonics the gain drops (the notch at π/Π is deep for small ρ).
    let notch = rows
        .iter()
        .min_by(|a, b| (a[0] - 0.5 * w0).abs().total_cmp(&(b[0] - 0.5 * w0).abs()))
        .unwrap();
    assert!(notch[col(&h, "gain_db_rho_0.01")] < -40.0);
}

#[test]
fn fig5_follows_the_closed_form_period_by_period() {
    let (h, rows) = parse(&figures::fig5().unwrap().csv.to_text());
    let (t, k, x) = (col(&h, "t_s"), col(&h, "period_k"), col(&h, "x"));
    let periods = rows.iter().map(|r| r[k]).fold(0.0, f64::max) as u32;
    assert!(periods >= 15);
    for rho in FIG5_RHOS {
        let c = col(&h, &format!("xp_rho_{rho}"));
        let a = rho * FIG5_PERIOD;
        let p = (2.0 - a) / (2.0 + a);
        for r in &rows {
            assert_eq!(
                r[k],
                (r[t] / FIG5_PERIOD + 1e-9).floor(),
                "period index at t = {}",
                r[t]
            );
            let y = 1.0 - (2.0 / (2.0 + a)) * p.powi(r[k] as i32);
            let got = r[c] / r[x];
            assert!(
                (got - y).abs() < 2e-6,
                "ρ = {rho}, k = {}: {got} vs {y}",
                r[k]
            );
        }
    }
}

#[test]
fn fig7_curves_are_finite_and_low_pass() {
    let (h, rows) = parse(&figures::fig7().csv.to_text());
    assert_eq!(
        h.len(),
        1 + 4 * ControlType::PA.len() * FIG7_ENVIRONMENTS.len()
    );
    assert!(
        rows.iter().flatten().all(|v| v.is_finite()),
        "every value finite"
    );
    let (lo, hi) = (rows.first().unwrap(), rows.last().unwrap());
    assert!(lo[0] <= 0.011 && hi[0] >= 9000.0);
    for c in ControlType::PA {
        for (d, kk) in FIG7_ENVIRONMENTS {
            let name = format!("{}_D{d}_K{kk}", c.name());
            let low = lo[col(&h, &format!("{name}_gain_db"))];
            let high = hi[col(&h, &format!("{name}_gain_max_db"))];
            assert!(
                low.abs() < 1.0,
                "{name}: |T| = 1 at low frequency, got {low} dB"
            );
            assert!(
                high < low - 10.0,
                "{name}: not low-pass: {high} dB at 1e4 vs {low} dB"
            );
        }
    }
}

#[test]
fn write_all_writes_png_and_csv_per_figure() {
    let dir = std::env::temp_dir().join(format!("patwin_figures_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let written = figures::write_all(&dir).unwrap();
    let stems: Vec<String> = written
        .iter()
        .map(|w| w.png.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        stems,
        [
            "fig3_pasf_bode",
            "fig4_separation",
            "fig5_convergence",
            "fig7_complementary_sensitivity",
            "interference_pasf_order"
        ]
    );
    for w in &written {
        let b = std::fs::read(&w.png).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", w.png.display());
        assert_eq!(w.csv.file_stem(), w.png.file_stem());
        let text = std::fs::read_to_string(&w.csv).unwrap();
        let (_, rows) = parse(&text);
        assert!(rows.len() > 100, "{}", w.csv.display());
    }
    // Fig. 4's interference is small next to the signal once ρ = 0.01 (eq. 7).
    let (h, rows) = parse(&std::fs::read_to_string(dir.join("fig4_separation.csv")).unwrap());
    let (t, i) = (col(&h, "t_s"), col(&h, "interference"));
    let late: Vec<f64> = rows
        .iter()
        .filter(|r| r[t] > 15.0)
        .map(|r| r[i].abs())
        .collect();
    let rms = (late.iter().map(|v| v * v).sum::<f64>() / late.len() as f64).sqrt();
    assert!(rms < 0.3, "interference rms {rms}");
    let _ = std::fs::remove_dir_all(&dir);
}
