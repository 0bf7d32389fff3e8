//! The paper's nine experiments, every Table I objective graded from the twin's truth (true
//! angle, true external torque from the engine's contacts through Jᵀ, a PASF outside the loop):
//! both objectives of each P/A control and the one of each conventional control pass their
//! threshold, in the steady window and in the aperiodic event, and each graded part carries
//! real motion or force, so that nothing passes because there is nothing to grade.
//!
//! The runs are shortened to 20 s: the paper's events at 36-38 s happen at 16-18 s, still
//! three PASF periods after the switch at 10 s (`Scenario::shift_events`). Every experiment runs
//! twice: under its own `realism` block (the `realistic` profile: delay, amplifier lag, static
//! friction, flexible gears, truncating encoders, model errors) and under `ideal`.
//!
//! The threshold is 5 % relative RMS error. Where physics allows no less, the scenario carries a
//! bound (`verdict.bounds`) and this file derives it in [`derived_bounds`]: a scenario whose
//! bounds differ from the derivations here fails, so a bound cannot be loosened in a scenario
//! without its derivation.

mod common;

use common::*;
use patwin::scenario::Profile;
use patwin::sim::{Ending, Kind, Objective, Summary, Verdict};

/// Runs a bundled experiment shortened to 20 s, without recording, under its own realism
/// block or under `profile`.
fn graded(name: &str, profile: Option<Profile>) -> Summary {
    let mut s = load(name);
    let shift = s.duration_s - 20.0;
    s.shift_events(shift);
    if let Some(p) = profile {
        s.realism = patwin::scenario::RealismSpec::profile(p);
    }
    let (summary, _) = run(s, name, None, 0);
    summary
}

/// The bounds other than the 5 % threshold, with their derivations: (experiment, objective
/// name prefix, bound). None today: PVAF's PASF interference, which needed 9.1 % with Kf = 5,
/// is 3.0 % with Kf = 15 ([`pvaf_interference_is_derived_and_below_the_threshold`]).
fn derived_bounds() -> Vec<(&'static str, &'static str, f64)> {
    Vec::new()
}

/// Rounds a derived bound up to three decimals after a 5 % allowance for what the quasi-static
/// derivations leave out (the loops' own transients within a period).
fn declared(derived: f64) -> f64 {
    (1.05 * derived * 1000.0).ceil() / 1000.0
}

/// PVAF, aperiodic force over the steady window: the first-order PASF's interference through
/// the stiff periodic position loop.
///
/// The loops (Kf·Kj = 1540 s⁻² and Ki = 6400 s⁻²) are much faster than Π = 2 s, so every period
/// k of the lifted PASF (`p_k = λ(θ_k + θ_{k-1}) + (1 - 2λ)p_{k-1}`, λ = ρΠ/(2 + ρΠ)) is an
/// equilibrium of the two laws, `Ki(0 - p_k) + Kf(c_k - Kj(θ_k - p_k)) = 0`, with the wall's
/// joint stiffness Kj = K r². In the event period (c_1 = c, the -100 N relief) the periodic
/// loop holds back `e1/c = λKi / (Kf Kj (1 - λ) + λKi)` of it; in the period after it (c = 0)
/// the ghost has doubled: with `a = (Kf Kj - Ki)/(Kf Kj)`, `θ2 = aλ(2 - 2λ)θ1/(1 - aλ)`,
/// `p2 = λθ2 + λ(2 - 2λ)θ1`, `e2 = -Kj(θ2 - p2)`. The run ends inside that period, the event's
/// interior and the graded part after it last 1.5 s each and the rest of the window carries
/// nothing, so the relative RMS error over the window is `sqrt(e1² + e2²)/|c|`. At K = 2.3 kN/m
/// (r = 0.366 m) and Kf = 5: e1/c = 0.040, steady 0.0864 (measured 0.0863), which needed a
/// bound of 9.1 %; Kf = 15 (the scenario now) gives e1/c = 0.014 and steady 0.030. An error in
/// the derivation's inputs (ρ, Π, Ki, Kf, K) moves this number.
fn pvaf_interference() -> f64 {
    let s = load("pvaf");
    let setup = patwin::scenario::Setup::build(s.clone(), &scenario_path("pvaf"), None).unwrap();
    let r = setup.environment.wall().expect("pvaf has a wall").radius;
    let p = &s.control.pasf;
    let g = &s.control.gains;
    let (ki, kf) = (g.ki[0], g.kf[0]);
    let wall = s.wall.as_ref().unwrap();
    let kj = wall.stiffness_n_per_m * r * r;
    let lambda = p.rho * p.period / (2.0 + p.rho * p.period);
    let c = 1.0;
    let d = kf * kj * (1.0 - lambda) + lambda * ki;
    let (th1, e1) = (kf * c / d, lambda * ki / d);
    let a = (kf * kj - ki) / (kf * kj);
    let th2 = a * lambda * (2.0 - 2.0 * lambda) * th1 / (1.0 - a * lambda);
    let p2 = lambda * th2 + lambda * (2.0 - 2.0 * lambda) * th1;
    let e2 = -kj * (th2 - p2);
    (e1 * e1 + e2 * e2).sqrt() / c
}

/// The derivation meets the ideal twin (within 10 %), and it is below the 5 % threshold, so
/// PVAF declares no bound.
#[test]
fn pvaf_interference_is_derived_and_below_the_threshold() {
    let derived = pvaf_interference();
    assert!(declared(derived) < 0.05, "derived {derived}");
    let summary = graded("pvaf", Some(Profile::Ideal));
    let steady = summary
        .objectives
        .iter()
        .find(|o| o.name == "joint_1_s aperiodic force" && o.window == "steady")
        .expect("the steady aperiodic force objective");
    let measured = steady.truth.relative_rms_error.unwrap();
    assert!(
        (measured - derived).abs() < 0.1 * derived,
        "measured {measured:.4} against the derivation {derived:.4}"
    );
}

/// Smallest RMS reference (the commanded or prescribed motion or force of a part) that counts
/// as something to grade: 1 mrad (0.4 mm at the 0.37 m lever of joint 1 in posture (w), about
/// 400 encoder counts of joint 1) and 1 N m (2.7 N at that lever).
const MIN_REFERENCE_RAD: f64 = 1e-3;
const MIN_REFERENCE_N_M: f64 = 1.0;

fn check(name: &str, ending: Ending) {
    check_profile(name, ending.clone(), None);
    check_profile(name, ending, Some(Profile::Ideal));
}

fn check_profile(name: &str, ending: Ending, profile: Option<Profile>) {
    let summary = graded(name, profile);
    let name = &format!(
        "{name} ({})",
        profile.map_or("realistic".into(), |p| p.to_string())
    );
    assert_eq!(summary.ending, ending, "{name}: {:?}", summary.ending);
    assert!(
        !summary.objectives.is_empty(),
        "{name}: no objectives ({:?})",
        summary.objectives_note
    );
    // The scenario's bounds are the derived ones.
    let scenario = load(name.split(' ').next().unwrap());
    let mut declared: Vec<(String, f64)> = scenario
        .verdict
        .bounds
        .iter()
        .map(|b| (b.objective.clone(), b.relative))
        .collect();
    let mut derived: Vec<(String, f64)> = derived_bounds()
        .into_iter()
        .filter(|(e, _, _)| name.starts_with(&format!("{e} ")))
        .map(|(_, o, b)| (o.to_string(), b))
        .collect();
    declared.sort_by(|a, b| a.0.cmp(&b.0));
    derived.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(
        declared, derived,
        "{name}: verdict.bounds against the derivations"
    );

    let mut failures = Vec::new();
    for o in &summary.objectives {
        check_objective(o, &mut failures);
    }
    assert!(
        failures.is_empty(),
        "{name}:\n{}\n{}",
        failures.join("\n"),
        summary.table()
    );
}

fn check_objective(o: &Objective, failures: &mut Vec<String>) {
    let min = if o.kind == Kind::Force {
        MIN_REFERENCE_N_M
    } else {
        MIN_REFERENCE_RAD
    };
    let rel = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{:.2}%", 100.0 * r));
    if o.graded_s < patwin::sim::objectives::MIN_WINDOW_S {
        return;
    }
    if o.truth.reference_rms < min {
        failures.push(format!(
            "{}: nothing to grade: reference {:.3e} {} < {min:.0e}",
            o.name, o.truth.reference_rms, o.units
        ));
    }
    if o.verdict != Verdict::Pass {
        failures.push(format!(
            "{}: {:?}: truth {} (estimate {}) against {:.1}%",
            o.name,
            o.verdict,
            rel(o.truth.relative_rms_error),
            rel(o.estimate.relative_rms_error),
            100.0 * o.threshold
        ));
    }
}

#[test]
fn position_meets_its_objective_until_the_protective_stop() {
    check("position", Ending::ProtectiveStop);
}

#[test]
fn force_meets_its_objective() {
    check("force", Ending::Completed);
}

#[test]
fn impedance_meets_its_objective() {
    check("impedance", Ending::Completed);
}

#[test]
fn pvaf_meets_both_objectives() {
    check("pvaf", Ending::Completed);
}

#[test]
fn pfav_meets_both_objectives() {
    check("pfav", Ending::Completed);
}

#[test]
fn pvai_meets_both_objectives() {
    check("pvai", Ending::Completed);
}

#[test]
fn piav_meets_both_objectives() {
    check("piav", Ending::Completed);
}

#[test]
fn pfai_meets_both_objectives() {
    check("pfai", Ending::Completed);
}

#[test]
fn piaf_meets_both_objectives() {
    check("piaf", Ending::Completed);
}
