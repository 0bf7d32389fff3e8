//! Complementary sensitivity from the Table II data against the paper's printed formulas
//! (12), (17), (22), (27), (32), (37), written out here independently; roll-off to 1e4 rad/s.

use nalgebra::Complex;
use patwin::analysis::pasf_response::pasf_analytic;
use patwin::analysis::sensitivity::{
    SensitivityParams, complementary_sensitivity, default_grid, sensitivity_response,
};
use patwin::control::ControlType;

type C = Complex<f64>;

fn paper(c: ControlType, p: &SensitivityParams, w: f64) -> C {
    let s = C::new(0.0, w);
    let one = C::new(1.0, 0.0);
    let f = pasf_analytic(1, p.rho, p.period, w);
    let q = one * p.g / (s + p.g);
    let ze = one * p.d + p.k / s;
    let cv = one * p.kd + p.ki / s;
    let zv = one * p.dv + p.kv / s;
    let hv = s * p.mv + zv;
    let dist = (one - q) * ze / p.mn;
    match c {
        ControlType::Pvaf => {
            -(q * s + ze * p.kf + (cv - ze * p.kf) * f)
                / (s + dist + ze * p.kf + (cv - ze * p.kf) * f)
        }
        ControlType::Pfav => {
            -(q * s + cv + (ze * p.kf - cv) * f) / (s + dist + cv + (ze * p.kf - cv) * f)
        }
        ControlType::Pvai => {
            -(q * hv * s + cv * hv + cv * ze * (one - f))
                / ((s + dist + cv) * hv + cv * ze * (one - f))
        }
        ControlType::Piav => {
            -(q * hv * s + cv * hv + cv * ze * f) / ((s + dist + cv) * hv + cv * ze * f)
        }
        ControlType::Pfai => {
            -(q * s * p.mv + ze + zv * (one - f)) / ((s + dist) * p.mv + ze + zv * (one - f))
        }
        ControlType::Piaf => -(q * s * p.mv + ze + zv * f) / ((s + dist) * p.mv + ze + zv * f),
        _ => unreachable!(),
    }
}

#[test]
fn table_ii_reproduces_the_printed_sensitivity_functions() {
    let p = SensitivityParams::default();
    for c in ControlType::PA {
        for w in default_grid() {
            let (a, b) = (complementary_sensitivity(c, &p, w), paper(c, &p, w));
            assert!(
                (a - b).norm() <= 1e-9 * b.norm().max(1e-12),
                "{c} at {w}: {a} vs {b}"
            );
        }
        let r = sensitivity_response(c, &p, &default_grid());
        assert!(r.points.last().unwrap().omega >= 1e4);
        // Low-pass: well below 0 dB at 1e4 rad/s (roll-off of the DOB's Q).
        assert!(
            r.points.last().unwrap().gain_db < -10.0,
            "{c}: {:?}",
            r.points.last()
        );
        let j = serde_json::to_value(&r).unwrap();
        assert_eq!(j["control"], c.name());
        assert!(j["points"][0]["gain_db"].is_number() && j["points"][0]["phase_deg"].is_number());
    }
}
