//! The paper's nine experiments as Table III gives them, every Table I objective graded from the
//! twin's truth (true angle, true external torque from the engine's contacts through Jᵀ, a PASF
//! outside the loop) against the fixed 5 % limit, with stops, saturation and re-contacts
//! counted. Several fail, and the verdict must say which and why: each experiment's outcome
//! under both profiles is pinned here to the README's table (experiment, failing objectives,
//! failing conditions), so that a change that makes a failure pass (a loosened grader, a tuned
//! scenario) or a pass fail shows up, and the README must be redone with it.
//!
//! The runs are shortened to 20 s: the paper's events at 36-38 s happen at 16-18 s, still
//! three PASF periods after the switch at 10 s (`Scenario::shift_events`). At 20 s the
//! outcomes are those of the 40 s runs, except PFAV under `realistic`, whose periodic force
//! (5.35 % at 40 s) is still within 5 % at 20 s.
//!
//! PVAF's failure is the paper's own limitation, derived here from the transfer functions:
//! the first-order PASF's interference through the stiff periodic position loop
//! ([`pvaf_interference`]).

mod common;

use std::collections::BTreeSet;

use common::*;
use patwin::scenario::Profile;
use patwin::sim::{FailureKind, Summary, Verdict};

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

/// PVAF, aperiodic force over the steady window: the first-order PASF's interference through
/// the stiff periodic position loop.
///
/// The loops (Kf·Kj = 1000-4600 s⁻² and Ki = 6400 s⁻²) are much faster than Π = 2 s, so every period
/// k of the lifted PASF (`p_k = λ(θ_k + θ_{k-1}) + (1 - 2λ)p_{k-1}`, λ = ρΠ/(2 + ρΠ)) is an
/// equilibrium of the two laws, `Ki(0 - p_k) + Kf(c_k - Kj(θ_k - p_k)) = 0`, with the wall's
/// joint stiffness Kj = K r². In the event period (c_1 = c, the -100 N relief) the periodic
/// loop holds back `e1/c = λKi / (Kf Kj (1 - λ) + λKi)` of it; in the period after it (c = 0)
/// the ghost has doubled: with `a = (Kf Kj - Ki)/(Kf Kj)`, `θ2 = aλ(2 - 2λ)θ1/(1 - aλ)`,
/// `p2 = λθ2 + λ(2 - 2λ)θ1`, `e2 = -Kj(θ2 - p2)`. The run ends inside that period, the event's
/// interior and the graded part after it last 1.5 s each and the rest of the window carries
/// nothing, so the relative RMS error over the window is `sqrt(e1² + e2²)/|c|`. Table III's
/// Kf = 5 on the paper scenario's 1.5 kN/m wall (r = 0.366 m): e1/c = 0.060, steady 0.128
/// (measured 0.0600 and 0.127 on the ideal twin); the tuned Kf = 15 on 2.3 kN/m: e1/c = 0.014.
/// An error in the derivation's inputs (ρ, Π, Ki, Kf, K) moves this number.
fn pvaf_interference(name: &str) -> (f64, f64) {
    let s = load(name);
    let setup = patwin::scenario::Setup::build(s.clone(), &scenario_path(name), None).unwrap();
    let r = setup.environment().wall().expect("pvaf has a wall").radius;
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
    (e1 / c, (e1 * e1 + e2 * e2).sqrt() / c)
}

/// PVAF's event window (the -100 N relief, ideal twin): the interference the periodic loop
/// holds back, e1/c = λKi/(Kf Kj (1 - λ) + λKi), is 6.0 % with Table III's Kf = 5 on the
/// 1.5 kN/m wall: the paper's gains fail the fixed 5 % by the PASF's own limitation, and the
/// twin measures what the transfer functions say (within 10 %). The tuned variant's Kf = 15 on
/// 2.3 kN/m brings it to 1.4 %.
#[test]
fn pvaf_fails_its_event_by_the_pasf_interference_the_transfer_functions_predict() {
    let (e1, _) = pvaf_interference("pvaf");
    assert!(e1 > 0.05, "derived {e1}");
    let summary = graded("pvaf", Some(Profile::Ideal));
    let event = summary
        .objectives
        .iter()
        .find(|o| o.name.starts_with("joint_1_s aperiodic force") && o.window == "event")
        .expect("the event's aperiodic force objective");
    let measured = event.truth.relative_rms_error.unwrap();
    assert!(
        (measured - e1).abs() < 0.1 * e1,
        "measured {measured:.4} against the derivation {e1:.4}"
    );
    assert_eq!(event.verdict, Verdict::Fail);
    let (tuned, _) = pvaf_interference("tuned/pvaf");
    assert!(tuned < 0.02, "tuned {tuned}");
}

/// What an experiment's verdict must be: the objectives that fail (name prefixes, both
/// windows), and the conditions that fail it.
struct Expected {
    objectives: &'static [&'static str],
    conditions: &'static [FailureKind],
}

const PASS: Expected = Expected {
    objectives: &[],
    conditions: &[],
};

fn check(name: &str, profile: Profile, expected: Expected) -> Summary {
    let summary = graded(name, Some(profile));
    let tag = format!("{name} ({profile})");
    let failing: BTreeSet<String> = summary
        .objectives
        .iter()
        .filter(|o| o.verdict == Verdict::Fail)
        .map(|o| o.name.split(" (event").next().unwrap().to_string())
        .collect();
    let want: BTreeSet<String> = expected.objectives.iter().map(|s| s.to_string()).collect();
    let conditions: BTreeSet<String> = summary
        .failures
        .iter()
        .filter(|f| !matches!(f.kind, FailureKind::Objective))
        .map(|f| format!("{:?}", f.kind))
        .collect();
    let want_conditions: BTreeSet<String> = expected
        .conditions
        .iter()
        .map(|k| format!("{k:?}"))
        .collect();
    assert_eq!(
        (&failing, &conditions),
        (&want, &want_conditions),
        "{tag}: failing objectives and conditions\n{}",
        summary.table()
    );
    assert_eq!(
        summary.passed(),
        expected.objectives.is_empty() && expected.conditions.is_empty()
    );
    // Every objective graded has something to grade, or says it has not.
    for o in &summary.objectives {
        if matches!(o.verdict, Verdict::Pass | Verdict::Fail) {
            assert!(
                o.truth.reference_rms >= o.reference_floor,
                "{tag}: {}",
                o.name
            );
        }
    }
    summary
}

#[test]
fn position_tracks_until_its_expected_protective_stop() {
    for p in [Profile::Ideal, Profile::Realistic] {
        let s = check("position", p, PASS);
        assert!(
            s.protective_stop.is_some(),
            "{p}: the stop is what position shows"
        );
    }
}

#[test]
fn force_fails_by_a_release_bounce_and_realistic_by_its_torque_constant() {
    // The release bounce: as the hand withdraws at 0.11 m/s, force control drives the tool
    // after it and touches it again a few ms later (the compliant hand lets the contact open
    // and close instead of sticking at zero).
    check(
        "force",
        Profile::Ideal,
        Expected {
            objectives: &[],
            conditions: &[FailureKind::Recontact],
        },
    );
    check(
        "force",
        Profile::Realistic,
        Expected {
            objectives: &["joint_1_s whole force"],
            conditions: &[FailureKind::Recontact],
        },
    );
}

#[test]
fn impedance_fails_on_joint_3_with_table_iii_gains() {
    // The admittance loop tracks the prescribed motion through a PD whose DOB-limited stiffness
    // Jn·Ki·g/ω is far below Kv: e/θ_imp ≈ ω(Kv - Jn·Ki)/(g·Jn·Ki) at the operator's π rad/s.
    let s = load("impedance");
    let g = &s.control.gains;
    let (jn, ki, kv, gc) = (g.jn[1], g.ki[1], g.kv[1], g.g[1]);
    let w = std::f64::consts::PI;
    let derived = w * (kv - jn * ki) / (gc * jn * ki);
    assert!((derived - 0.317).abs() < 0.002, "{derived}");
    for p in [Profile::Ideal, Profile::Realistic] {
        let summary = check(
            "impedance",
            p,
            Expected {
                objectives: &["joint_3_u whole impedance"],
                conditions: &[],
            },
        );
        let o = summary
            .objectives
            .iter()
            .find(|o| o.name == "joint_3_u whole impedance")
            .unwrap();
        let measured = o.truth.relative_rms_error.unwrap();
        assert!(
            (measured - derived).abs() < 0.1 * derived,
            "{p}: measured {measured:.4} against the derivation {derived:.4}"
        );
    }
}

#[test]
fn pvaf_fails_its_aperiodic_force_and_lifts_off_the_wall() {
    check(
        "pvaf",
        Profile::Ideal,
        Expected {
            objectives: &["joint_1_s aperiodic force"],
            conditions: &[FailureKind::Recontact],
        },
    );
    check(
        "pvaf",
        Profile::Realistic,
        Expected {
            objectives: &["joint_1_s aperiodic force"],
            conditions: &[],
        },
    );
}

#[test]
fn pfav_passes_both_profiles_at_20_s() {
    check("pfav", Profile::Ideal, PASS);
    check("pfav", Profile::Realistic, PASS);
}

#[test]
fn pvai_diverges_with_table_iii_nominal_inertia() {
    check(
        "pvai",
        Profile::Ideal,
        Expected {
            objectives: &[],
            conditions: &[FailureKind::Diverged, FailureKind::Saturation],
        },
    );
    check(
        "pvai",
        Profile::Realistic,
        Expected {
            objectives: &[],
            conditions: &[FailureKind::Diverged],
        },
    );
}

#[test]
fn piav_fails_on_joint_3_with_table_iii_gains() {
    for p in [Profile::Ideal, Profile::Realistic] {
        check(
            "piav",
            p,
            Expected {
                objectives: &[
                    "joint_3_u aperiodic position",
                    "joint_3_u periodic impedance",
                ],
                conditions: &[],
            },
        );
    }
}

#[test]
fn pfai_passes_ideal_and_fails_realistic() {
    check("pfai", Profile::Ideal, PASS);
    check(
        "pfai",
        Profile::Realistic,
        Expected {
            objectives: &["joint_1_s aperiodic impedance", "joint_1_s periodic force"],
            conditions: &[],
        },
    );
}

#[test]
fn piaf_passes_ideal_and_fails_realistic() {
    check("piaf", Profile::Ideal, PASS);
    check(
        "piaf",
        Profile::Realistic,
        Expected {
            objectives: &["joint_1_s aperiodic force", "joint_1_s periodic impedance"],
            conditions: &[],
        },
    );
}

/// Every shipped scenario, the paper's and the tuned, is graded against the default 5 %: no
/// global threshold of its own, no per-objective one, so that nothing passes by a limit.
#[test]
fn every_shipped_scenario_uses_the_default_limit() {
    for dir in ["", "tuned/"] {
        for name in patwin::verify::EXPERIMENTS {
            let s = load(&format!("{dir}{name}"));
            assert_eq!(s.verdict.threshold, 0.05, "{dir}{name}");
            assert!(s.verdict.objectives.is_empty(), "{dir}{name}");
        }
    }
}
