//! The PASF: response at harmonics and notches, the convergence law, deadbeat at ρΠ = 2,
//! the separation example of Fig. 4, and the interference of eq. (7).

#[path = "control_common/mod.rs"]
mod common;

use common::{C64, measure};
use patwin::analysis::interference::{compare, interference_at};
use patwin::analysis::pasf_response::{
    PasfAnalysis, measure_discrete, measure_lifted, pasf_analytic, pasf_response,
};
use patwin::control::{Pasf, PasfHigh, Separator};
use std::f64::consts::PI;

const TS: f64 = 1e-4;

/// eq. (5) on the imaginary axis, written out independently of the library.
fn f_eq5(rho: f64, period: f64, w: f64) -> C64 {
    C64::new(1.0, 0.0) / C64::new(1.0, 2.0 / (rho * period) * (w * period / 2.0).tan())
}

#[test]
fn harmonics_pass_at_0_db_0_deg_and_odd_multiples_are_notched() {
    let (period, rho) = (0.5, 1.0);
    let w0 = 2.0 * PI / period;
    for k in 0..=5 {
        let mut f = Pasf::new(period, rho, TS).unwrap();
        let g = measure(|x| f.step(x).0, k as f64 * w0, TS, 40.0 * period);
        assert!((g - 1.0).norm() < 1e-6, "harmonic {k}: {g}");
    }
    for k in [1, 3, 5, 7] {
        let mut f = Pasf::new(period, rho, TS).unwrap();
        let g = measure(|x| f.step(x).0, k as f64 * PI / period, TS, 40.0 * period);
        assert!(g.norm() < 1e-6, "notch {k}π/Π: {g}");
    }
    // Between them the response is eq. (5).
    for w in [0.3, 2.0, 7.7, 20.0, 33.3] {
        let mut f = Pasf::new(period, rho, TS).unwrap();
        let g = measure(|x| f.step(x).0, w, TS, 40.0 * period);
        assert!(
            (g - f_eq5(rho, period, w)).norm() < 1e-6,
            "ω = {w}: {g} vs {}",
            f_eq5(rho, period, w)
        );
    }
}

#[test]
fn paper_schedule_rho_0_01_at_period_2_harmonics_and_notch() {
    // The discrete filter at Π = 2 s, ts = 0.1 ms, ρ = 0.01 (the analysis' measuring code).
    for k in 0..=2 {
        let g = measure_discrete(1, 0.01, 2.0, TS, k as f64 * PI).unwrap();
        assert!((g - 1.0).norm() < 1e-5, "k = {k}: {g}");
    }
    let g = measure_discrete(1, 0.01, 2.0, TS, PI / 2.0).unwrap();
    assert!(g.norm() < 1e-5, "notch: {g}");
    // The lifted measurement agrees with eq. (5) off the harmonics.
    for w in [0.005, 0.02, 1.0, 4.0] {
        let g = measure_lifted(1, 0.01, 2.0, w).unwrap();
        assert!((g - f_eq5(0.01, 2.0, w)).norm() < 1e-9, "{w}");
    }
}

#[test]
fn convergence_follows_the_lifted_pole() {
    // Fig. 5: Π = 0.5 s; a periodic signal switched on at k = 0 is separated as
    // y_k = 1 - (2/(2 + ρΠ)) p^k of its size, p = (2 - ρΠ)/(2 + ρΠ).
    let period = 0.5;
    let n = (period / TS).round() as usize;
    let shape = |j: usize| {
        1.0 + (2.0 * PI * j as f64 / n as f64).sin() + 0.3 * (6.0 * PI * j as f64 / n as f64).cos()
    };
    for rho in [0.1, 1.0, 4.0] {
        let rp = rho * period;
        let p = (2.0 - rp) / (2.0 + rp);
        let mut f = Pasf::new(period, rho, TS).unwrap();
        for k in 0..12 {
            let frac = 1.0 - 2.0 / (2.0 + rp) * p.powi(k);
            for j in 0..n {
                let x = shape(j);
                let (y, a) = f.step(x);
                assert!(
                    (y - frac * x).abs() < 1e-12,
                    "ρ = {rho}, k = {k}: {y} vs {}",
                    frac * x
                );
                assert!((y + a - x).abs() < 1e-15);
            }
        }
    }
    // "Time constant 1/ρ" holds only for ρΠ << 2: Π = 0.5, ρ = 1 gives 71 % after 1/ρ = 2 periods.
    let y2 = 1.0 - (2.0 / 2.5) * 0.6f64.powi(2);
    assert!((y2 - 0.712).abs() < 1e-9);
}

#[test]
fn deadbeat_at_rho_pi_2() {
    // ρΠ = 2 (the paper's start-up: Π = 2 s, ρ = 1): y = (x[n] + x[n-N]) / 2.
    let (period, rho) = (2.0, 1.0);
    let n = 20000;
    let mut f = Pasf::new(period, rho, TS).unwrap();
    let xs: Vec<f64> = (0..3 * n)
        .map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5)
        .collect();
    for (i, &x) in xs.iter().enumerate() {
        let (y, _) = f.step(x);
        let prev = if i >= n { xs[i - n] } else { 0.0 };
        assert!((y - 0.5 * (x + prev)).abs() < 1e-15);
    }
}

#[test]
fn rho_change_is_continuous_for_a_converged_periodic_signal() {
    let mut f = Pasf::new(2.0, 1.0, TS).unwrap();
    let x = |i: usize| (2.0 * PI * i as f64 * TS / 2.0).sin();
    for i in 0..60000 {
        f.step(x(i));
    }
    f.set_rho(0.01).unwrap();
    for i in 60000..80000 {
        let (y, _) = f.step(x(i));
        assert!((y - x(i)).abs() < 1e-12);
    }
    assert_eq!(Pasf::new(0.3, 1.0, TS).unwrap().samples_per_period(), 3000);
}

#[test]
fn fig4_separation_example() {
    // The paper's Π = 0.2π s is 6283.19 samples of 0.1 ms: not whole, rejected. We use the
    // nearest whole-sample period, N = 6283 (Π = 0.6283 s), for both the signal and the filter.
    assert!(Pasf::new(0.2 * PI, 1.0, TS).is_err());
    let n = (0.2 * PI / TS).round() as usize;
    let period = n as f64 * TS;
    let xp = |t: f64| (2.0 * PI * t / period).sin() + 0.5 * (4.0 * PI * t / period + 1.0).cos();
    let mut seed: u64 = 12345;
    let mut noise = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let impulse = 5.0;
    // ρ = 1 while converging (t < 5 s), then ρ = 0.01 (the paper's two-phase choice).
    let mut f = Pasf::new(period, 1.0, TS).unwrap();
    let (mut worst_event, mut worst_after) = (0.0f64, 0.0f64);
    for i in 0..(32.0 / TS) as usize {
        let t = i as f64 * TS;
        if (t - 5.0).abs() < TS / 2.0 {
            f.set_rho(0.01).unwrap();
        }
        let in_impulse = (6.0..6.01).contains(&t) || (21.0..21.01).contains(&t);
        let in_noise = (11.0..13.0).contains(&t) || (26.0..28.0).contains(&t);
        let xa = if in_impulse {
            impulse
        } else if in_noise {
            noise()
        } else {
            0.0
        };
        let (yp, ya) = f.step(xp(t) + xa);
        if t > 5.0 && (in_impulse || in_noise) {
            // The events land in the aperiodic part: only ρΠ/(2+ρΠ) = 0.31 % of them (plus
            // the start-up residual) leaks into the periodic estimate.
            worst_event = worst_event.max((ya - xa).abs());
        }
        if t > 5.0 && !in_impulse && !in_noise {
            // Between and after the events the periodic estimate is the true periodic signal.
            worst_after = worst_after.max((yp - xp(t)).abs());
        }
    }
    // Budget (absolute, periodic amplitude 1.5, impulse 5): the start-up residual
    // 0.52^8 · 1.5 ≈ 0.008 (p = 0.52 at ρ = 1, 8 periods), the ghost of each impulse
    // 5 · ρΠ/(2+ρΠ) = 0.016, the ghosts of the noise bursts (≈ 3 samples per phase of size
    // <= 1 each, 0.003 each) — decaying only as 0.9937 per period at ρ = 0.01: ≈ 0.045.
    // With ρ = 1 the leak would be ρΠ/(2+ρΠ) = 24 % of the event, 1.2.
    eprintln!("Fig. 4: event leak {worst_event:.4}, periodic estimate error {worst_after:.4}");
    assert!(worst_event < 0.06, "event leak {worst_event}");
    assert!(worst_after < 0.06, "periodic estimate error {worst_after}");
}

#[test]
fn interference_of_eq7_as_predicted_and_the_two_elements_are_equal() {
    // Cascade: x -> PASF -> x̂_p -> PASF -> (x̂_pp, x̂_pa); x -> PASF -> x̂_a -> PASF -> (x̂_ap, x̂_aa).
    let (period, rho): (f64, f64) = (0.5, 1.0);
    // At the separation point w = 1: ω = (2/Π) atan(ρΠ/2); |(1-F)F| = 0.5 for order 1.
    let w_sep = 2.0 / period * (rho * period / 2.0).atan();
    for w in [w_sep, 0.3, 3.0, w_sep + 2.0 * PI / period] {
        let (mut f1, mut f2, mut f3) = (
            Pasf::new(period, rho, TS).unwrap(),
            Pasf::new(period, rho, TS).unwrap(),
            Pasf::new(period, rho, TS).unwrap(),
        );
        let mut ap = 0.0;
        let pa = measure(
            |x| {
                let (p, a) = f1.step(x);
                ap = f3.step(a).0;
                f2.step(p).1
            },
            w,
            TS,
            40.0 * period,
        );
        let f = f_eq5(rho, period, w);
        let want = (C64::new(1.0, 0.0) - f) * f;
        assert!((pa - want).norm() < 1e-6, "ω = {w}: {pa} vs {want}");
        if (w - w_sep).abs() < 1e-12 {
            assert!((pa.norm() - 0.5).abs() < 1e-6);
        }
        let mut g1 = Pasf::new(period, rho, TS).unwrap();
        let mut g3 = Pasf::new(period, rho, TS).unwrap();
        let apm = measure(|x| g3.step(g1.step(x).1).0, w, TS, 40.0 * period);
        assert!((apm - pa).norm() < 1e-6, "x̂_ap = x̂_pa");
        let _ = ap;
    }
}

#[test]
fn higher_order_pasf_response_and_interference() {
    // Order 2 measured at the harmonics, notch and elsewhere against its analytic response.
    let (period, rho): (f64, f64) = (0.5, 1.0);
    for w in [
        0.0,
        2.0 * PI / period,
        4.0 * PI / period,
        PI / period,
        0.7,
        5.0,
    ] {
        let mut f = PasfHigh::new(2, period, rho, TS).unwrap();
        let g = measure(|x| f.step(x).0, w, TS, 60.0 * period);
        assert!(
            (g - pasf_analytic(2, rho, period, w)).norm() < 1e-6,
            "ω = {w}: {g}"
        );
    }
    // The cascade interference of order 2 equals (1-F2)F2; above ρ (w = 10) it is 20 dB
    // smaller than order 1's; at the peak and in band mean square it is larger (the
    // Butterworth F is not power-complementary): the measured report.
    let w10 = 2.0 / period * (10.0 * rho * period / 2.0).atan();
    let cascade = |order| {
        let (mut a, mut b) = (
            Separator::new(order, period, rho, TS).unwrap(),
            Separator::new(order, period, rho, TS).unwrap(),
        );
        measure(|x| b.step(a.step(x).0).1, w10, TS, 80.0 * period).norm()
    };
    let (i1, i2) = (cascade(1), cascade(2));
    assert!((i1 - 10.0 / 101.0).abs() < 1e-6, "{i1}");
    assert!((i2 - interference_at(2, 10.0)).abs() < 1e-6, "{i2}");
    assert!(
        20.0 * (i2 / i1).log10() < -19.0,
        "order 2 cuts the interference above ρ by ~20 dB"
    );
    let cmp = compare(&[1, 2, 3], 0.01, 2.0).unwrap();
    assert!((cmp[0].equal_rho.peak - 0.5).abs() < 1e-6);
    assert!((cmp[1].equal_rho.peak - 0.9231).abs() < 1e-3);
    assert!((cmp[1].mean_square_db_equal_rho - 0.34).abs() < 0.05);
    assert!((cmp[1].mean_square_db_equal_convergence - 0.24).abs() < 0.05);
    assert!((cmp[1].equal_convergence.rho - 0.00978).abs() < 1e-4);
    assert!(cmp[2].mean_square_db_equal_rho > 1.5);
    // First-order mean square: for ρΠ << 2 it is (ρΠ/π)∫ w²/(1+w²)² dw = ρΠ/4.
    assert!((cmp[0].equal_rho.mean_square / (0.01 * 2.0 / 4.0) - 1.0).abs() < 0.03);
}

#[test]
fn analysis_measured_equals_analytic() {
    let mut a = PasfAnalysis::new(2.0 * PI, 1.0);
    a.points = 15;
    let r = pasf_response(&a).unwrap();
    assert!(r.points.len() >= 15 + 6);
    for p in &r.points {
        assert!(p.error < 1e-5, "{p:?}");
    }
    for k in 0..=5 {
        let w = k as f64;
        let p = r
            .points
            .iter()
            .find(|p| (p.omega - w).abs() < 1e-9)
            .expect("harmonic present");
        assert!(p.measured.gain_db.abs() < 1e-4 && p.measured.phase_deg.abs() < 1e-3);
        assert_eq!(p.method, "discrete");
    }
    let notch = r
        .points
        .iter()
        .find(|p| (p.omega - 0.5).abs() < 1e-9)
        .unwrap();
    assert!(notch.analytic.gain_db <= -250.0 && notch.measured.gain_db < -100.0);
    let j = serde_json::to_value(&r).unwrap();
    for key in ["period", "rho", "order", "ts", "points"] {
        assert!(j.get(key).is_some(), "{key}");
    }
    assert!(
        j["points"][0]["analytic"]["gain_db"].is_number()
            && j["points"][0]["measured"]["phase_deg"].is_number()
    );
}
