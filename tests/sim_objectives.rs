//! The evaluator of Table I's objectives on synthetic signals whose errors are known: the
//! relative RMS errors, the references for commands that hold still, the verdict against the
//! fixed threshold (or one the scenario sets, marked so), the reference floor, short windows,
//! and truth and estimate graded apart, with the errors no estimate sees reported as blind
//! spots, never as room.

use patwin::control::{Commands, ControlType};
use patwin::sim::objectives::{
    EvaluatorSpec, ImpedanceGains, MIN_WINDOW_S, REFERENCE_FLOOR_RAD, ThresholdOverride,
};
use patwin::sim::{Evaluator, Kind, Objective, Part, Signals, Verdict};

const TS: f64 = 1e-3;
const W: f64 = std::f64::consts::PI;

struct Spec {
    control: ControlType,
    imp: ImpedanceGains,
    events: Vec<[f64; 2]>,
    overrides: Vec<ThresholdOverride>,
    end: f64,
    /// The controller's torque-constant error (0: none).
    kt_error: f64,
    /// The gear's compliance 1/k (0: rigid).
    compliance: f64,
}

fn evaluator(s: &Spec) -> Evaluator {
    evaluator_with(s, 0.05)
}

/// [`evaluator`] with the scenario's threshold `threshold` instead of the default 5 %.
fn evaluator_with(s: &Spec, threshold: f64) -> Evaluator {
    let joints = ["j".to_string()];
    Evaluator::new(&EvaluatorSpec {
        control: s.control,
        joints: &joints,
        impedance: &[s.imp],
        theta0: &[0.5],
        preload: &[10.0],
        ts: TS,
        steady_from: 2.0,
        end: s.end,
        events: &s.events,
        arc_radius: None,
        threshold,
        overrides: &s.overrides,
        torque_constant_error: &[s.kt_error],
        gear_compliance: &[s.compliance],
    })
    .unwrap()
}

/// Runs `f(t) -> (command, truth, estimate)` from 0 to `end` and returns the objectives.
fn grade(
    s: &Spec,
    stop_at: f64,
    f: impl Fn(f64) -> (Commands, Signals, Signals),
) -> Vec<Objective> {
    grade_with(s, 0.05, stop_at, f)
}

/// [`grade`] against the scenario's threshold `threshold`.
fn grade_with(
    s: &Spec,
    threshold: f64,
    stop_at: f64,
    f: impl Fn(f64) -> (Commands, Signals, Signals),
) -> Vec<Objective> {
    let mut ev = evaluator_with(s, threshold);
    let n = (s.end / TS).round() as usize;
    for k in 0..=n {
        let t = k as f64 * TS;
        let (c, truth, est) = f(t);
        ev.push(t, &[c], &[truth], &[est], t < stop_at);
    }
    ev.objectives()
}

fn find<'a>(o: &'a [Objective], part: Part, window: &str) -> &'a Objective {
    o.iter()
        .find(|o| o.part == part && o.window == window)
        .unwrap_or_else(|| panic!("no {part:?} {window} objective"))
}

#[test]
fn periodic_position_error_relative_to_the_commanded_motion() {
    let s = Spec {
        control: ControlType::Pvaf,
        imp: (0.0, 0.0, 0.0),
        events: vec![],
        overrides: vec![],
        end: 10.0,
        kt_error: 0.0,
        compliance: 0.0,
    };
    // Truth lags 3 % of the motion, the estimate 1 %: truth fails, the estimate would pass.
    let o = grade(&s, f64::INFINITY, |t| {
        let m = 0.1 * (W * t).sin();
        let c = Commands {
            theta_p: 0.5 + m,
            f_p: 10.0,
            ..Commands::default()
        };
        let truth = Signals {
            theta_p: 0.5 + 0.97 * m,
            f_p: 10.0,
            ..Signals::default()
        };
        let est = Signals {
            theta_p: 0.5 + 0.99 * m,
            f_p: 10.0,
            ..Signals::default()
        };
        (c, truth, est)
    });
    let p = find(&o, Part::Periodic, "steady");
    assert_eq!(p.kind, Kind::Velocity);
    assert!(p.name.ends_with("periodic position"), "{}", p.name);
    let r = p.truth.relative_rms_error.unwrap();
    assert!((r - 0.03).abs() < 1e-3, "truth {r}");
    let r = p.estimate.relative_rms_error.unwrap();
    assert!((r - 0.01).abs() < 1e-3, "estimate {r}");
    assert!((p.truth.reference_rms - 0.1 / 2f64.sqrt()).abs() < 2e-3);
    assert_eq!(p.verdict, Verdict::Pass);
    assert!((p.graded_s - 8.0).abs() < 2.0 * TS);
}

#[test]
fn a_threshold_the_scenario_sets_applies_to_its_objectives_only_and_is_marked() {
    let s = Spec {
        control: ControlType::Pvaf,
        imp: (0.0, 0.0, 0.0),
        events: vec![],
        overrides: vec![ThresholdOverride {
            objective: "j periodic".into(),
            window: Some("steady".into()),
            threshold: 0.08,
            why: Some("the author's choice".into()),
        }],
        end: 10.0,
        kt_error: 0.0,
        compliance: 0.0,
    };
    let o = grade(&s, f64::INFINITY, |t| {
        let m = 0.1 * (W * t).sin();
        let c = Commands {
            theta_p: 0.5 + m,
            f_a: 5.0 * (0.3 * t).sin(),
            f_p: 10.0,
            ..Commands::default()
        };
        let x = Signals {
            theta_p: 0.5 + 0.94 * m,
            f_p: 10.0,
            f_a: 0.94 * c.f_a,
            ..Signals::default()
        };
        (c, x, x)
    });
    let p = find(&o, Part::Periodic, "steady");
    assert_eq!((p.threshold, p.verdict), (0.08, Verdict::Pass));
    assert!(p.threshold_set_by_scenario);
    assert_eq!(p.threshold_why.as_deref(), Some("the author's choice"));
    let a = find(&o, Part::Aperiodic, "steady");
    assert_eq!((a.threshold, a.verdict), (0.05, Verdict::Fail));
    assert!(!a.threshold_set_by_scenario);
    assert!((a.truth.relative_rms_error.unwrap() - 0.06).abs() < 1e-3);
}

#[test]
fn a_zero_force_command_is_graded_against_the_force_the_impedance_would_meet() {
    // PIAF: aperiodic force 0 while the arm moves aperiodically by x_a = 0.02 sin(0.4π t); the
    // virtual impedance would resist with Kv x_a + Dv v_a + Jv a_a; the arm meets 2 % of Kv x_a.
    let (jv, dv, kv) = (0.5, 10.0, 1000.0);
    let s = Spec {
        control: ControlType::Piaf,
        imp: (jv, dv, kv),
        events: vec![],
        overrides: vec![],
        end: 12.0,
        kt_error: 0.0,
        compliance: 0.0,
    };
    // Two whole periods in the 10 s window, so that the RMS is the amplitude over √2.
    let wa = 0.4 * W;
    let o = grade(&s, f64::INFINITY, |t| {
        let xa = 0.02 * (wa * t).sin();
        let va = 0.02 * wa * (wa * t).cos();
        let c = Commands {
            theta_p: 0.5,
            ..Commands::default()
        };
        let x = Signals {
            theta_p: 0.5,
            theta_a: xa,
            v_a: va,
            f_a: 0.02 * kv * xa,
            ..Signals::default()
        };
        (c, x, x)
    });
    let a = find(&o, Part::Aperiodic, "steady");
    assert!(a.reference.contains("Hv theta"), "{}", a.reference);
    // |Kv - Jv w² + j Dv w| / Kv = 1.0001: the reference is the stiffness's force within 0.1 %.
    let expected = 0.02 * kv * 0.02 / 2f64.sqrt();
    let h = ((kv - jv * wa * wa).powi(2) + (dv * wa).powi(2)).sqrt();
    let reference = 0.02 * h / 2f64.sqrt();
    assert!(
        (a.truth.reference_rms - reference).abs() < 2e-3 * reference,
        "{} vs {reference}",
        a.truth.reference_rms
    );
    let r = a.truth.relative_rms_error.unwrap();
    assert!((r - expected / reference).abs() < 1e-3, "{r}");
    assert_eq!(a.verdict, Verdict::Pass);
}

#[test]
fn a_window_cut_short_by_a_stop_has_no_verdict_and_nothing_after_the_stop_counts() {
    let s = Spec {
        control: ControlType::Position,
        imp: (0.0, 0.0, 0.0),
        events: vec![[6.0, 8.0]],
        overrides: vec![],
        end: 10.0,
        kt_error: 0.0,
        compliance: 0.0,
    };
    // A large error after the stop at 6.7 s must not count.
    let o = grade(&s, 6.7, |t| {
        let m = 0.1 * (W * t).sin();
        let err = if t >= 6.7 { 0.5 } else { 0.01 * m };
        let c = Commands {
            theta_p: 0.5 + m,
            ..Commands::default()
        };
        let x = Signals {
            theta: 0.5 + m - err,
            ..Signals::default()
        };
        (c, x, x)
    });
    assert!(o.iter().all(|o| o.part == Part::Whole));
    let steady = find(&o, Part::Whole, "steady");
    assert!((steady.truth.relative_rms_error.unwrap() - 0.01).abs() < 1e-3);
    assert_eq!(steady.verdict, Verdict::Pass);
    let event = find(&o, Part::Whole, "event");
    assert!(event.graded_s < MIN_WINDOW_S, "{}", event.graded_s);
    assert_eq!(event.verdict, Verdict::Short);
    assert!(
        event.cut_short && (event.until_s - 6.7).abs() < 2.0 * TS,
        "{}",
        event.until_s
    );
    assert!(
        event.label().contains("6.70 s, cut short"),
        "{}",
        event.label()
    );
}

#[test]
fn a_torque_constant_error_fails_a_force_objective_and_is_reported_as_blind() {
    // PFAV's periodic force: a preload of 10 N m plus 5 N m periodic. The RTOB reads 2 % high,
    // so an estimate that holds the command exactly leaves the truth 2 % of the whole force
    // (15 N m at the peak) below it: truth error ≈ 0.02·RMS(f) against a reference of RMS(5 sin),
    // 5.9 %: a fail at the fixed 5 %, however invisible to the controller.
    let delta = 0.02;
    let s = Spec {
        control: ControlType::Pfav,
        imp: (0.0, 0.0, 0.0),
        events: vec![],
        overrides: vec![],
        end: 10.0,
        kt_error: delta,
        compliance: 0.0,
    };
    let o = grade(&s, f64::INFINITY, |t| {
        let f = 10.0 + 5.0 * (W * t).sin();
        let c = Commands {
            f_p: f,
            ..Commands::default()
        };
        let est = Signals {
            f_p: f,
            ..Signals::default()
        };
        let truth = Signals {
            f_p: f / (1.0 + delta),
            ..Signals::default()
        };
        (c, truth, est)
    });
    let p = find(&o, Part::Periodic, "steady");
    let f_rms = (100.0f64 + 12.5).sqrt();
    let reference = 12.5f64.sqrt();
    let blind = delta * f_rms / reference;
    let truth = p.truth.relative_rms_error.unwrap();
    assert!(
        (truth - blind / (1.0 + delta)).abs() < 0.01 * blind,
        "{truth} against {blind}"
    );
    assert_eq!(p.threshold, 0.05);
    assert_eq!(p.verdict, Verdict::Fail);
    // The estimate saw nothing; the gap is the truth's whole error, and the blind spot says
    // why and how much.
    assert!(p.estimate.relative_rms_error.unwrap() < 1e-12);
    assert!((p.blind_gap().unwrap() - truth).abs() < 1e-12);
    assert_eq!(p.blind.len(), 1);
    assert!(
        p.blind[0].cause.contains("torque constant"),
        "{}",
        p.blind[0].cause
    );
    // RMS(f) is taken over the truth's f, which is 1/(1 + δ) of the estimate's.
    assert!(
        (p.blind[0].relative - blind / (1.0 + delta)).abs() < 1e-3 * blind,
        "{} against {blind}",
        p.blind[0].relative
    );
}

#[test]
fn a_flexible_gear_fails_an_impedance_objective_and_is_reported_as_blind() {
    // Conventional impedance Kv = 1000 N m/rad, a 2 N m force at 0.4 rad/s (quasi-static: the
    // prescribed motion is about f/Kv). The link also yields f/k through a 12.5 kN m/rad gear,
    // which the rotor's encoder does not see: 8 % of the motion, beyond the fixed 5 %.
    let (jv, dv, kv) = (0.1, 50.0, 1000.0);
    let c = 1.0 / 12_500.0;
    let s = Spec {
        control: ControlType::Impedance,
        imp: (jv, dv, kv),
        events: vec![],
        overrides: vec![],
        end: 12.0,
        kt_error: 0.0,
        compliance: c,
    };
    let mut h = patwin::control::filter::ImpedanceFilter::new(jv, dv, kv, TS).unwrap();
    let mut rows = Vec::new();
    let n = (s.end / TS).round() as usize;
    for k in 0..=n {
        let t = k as f64 * TS;
        let f = 2.0 * (0.4 * W * t).sin();
        let y = h.step(f).position;
        rows.push((t, f, y));
    }
    let run = |s: &Spec| {
        let mut ev = evaluator(s);
        for &(t, f, y) in &rows {
            let cmd = Commands {
                theta_p: 0.5,
                ..Commands::default()
            };
            let est = Signals {
                theta: 0.5 - y,
                f,
                ..Signals::default()
            };
            let truth = Signals {
                theta: 0.5 - y - c * f,
                f,
                ..Signals::default()
            };
            ev.push(t, &[cmd], &[truth], &[est], true);
        }
        ev.objectives()
    };
    let o = run(&s);
    let w = find(&o, Part::Whole, "steady");
    let truth = w.truth.relative_rms_error.unwrap();
    assert!(
        (truth - c * kv).abs() < 0.1 * c * kv,
        "truth {truth}, expected about {}",
        c * kv
    );
    assert_eq!(w.threshold, 0.05);
    assert_eq!(w.verdict, Verdict::Fail);
    assert!(w.estimate.relative_rms_error.unwrap() < 0.01);
    let b = &w.blind[0];
    assert!(
        b.cause.contains("rotor") && b.cause.contains("gear"),
        "{}",
        b.cause
    );
    assert!(
        (b.relative - truth).abs() < 0.1 * truth,
        "{} vs {truth}",
        b.relative
    );
    // A rigid gear: the same truth, no blind spot, the same fail.
    let rigid = run(&Spec {
        compliance: 0.0,
        ..s
    });
    let w = find(&rigid, Part::Whole, "steady");
    assert!(w.blind.is_empty());
    assert_eq!((w.threshold, w.verdict), (0.05, Verdict::Fail));
}

#[test]
fn a_reference_below_its_floor_is_not_graded_however_small_the_error() {
    // PVAF's periodic position with a 0.5 mrad RMS motion, tracked to 1 %: nothing the twin
    // can show at that size, so not graded (which fails the experiment), not a pass.
    let s = Spec {
        control: ControlType::Pvaf,
        imp: (0.0, 0.0, 0.0),
        events: vec![],
        overrides: vec![],
        end: 10.0,
        kt_error: 0.0,
        compliance: 0.0,
    };
    let amplitude = 0.5e-3 * 2f64.sqrt();
    let o = grade(&s, f64::INFINITY, |t| {
        let m = amplitude * (W * t).sin();
        let c = Commands {
            theta_p: 0.5 + m,
            f_a: 5.0 * (0.3 * t).sin(),
            ..Commands::default()
        };
        let x = Signals {
            theta_p: 0.5 + 0.99 * m,
            f_a: c.f_a,
            ..Signals::default()
        };
        (c, x, x)
    });
    let p = find(&o, Part::Periodic, "steady");
    assert!(
        (p.truth.reference_rms - 0.5e-3).abs() < 1e-5,
        "{}",
        p.truth.reference_rms
    );
    assert!(p.truth.relative_rms_error.unwrap() < 0.011);
    assert_eq!(p.reference_floor, REFERENCE_FLOOR_RAD);
    assert_eq!(p.verdict, Verdict::NotGraded);
    // The aperiodic force (3.5 N m RMS) is above its floor and passes.
    assert_eq!(find(&o, Part::Aperiodic, "steady").verdict, Verdict::Pass);
}

#[test]
fn a_force_reference_below_its_floor_is_not_graded() {
    // PFAV's periodic force with 0.5 N m RMS of command on a 10 N m preload, held to 1 %: below
    // the 1 N m floor, not graded however small the error.
    let s = Spec {
        control: ControlType::Pfav,
        imp: (0.0, 0.0, 0.0),
        events: vec![],
        overrides: vec![],
        end: 10.0,
        kt_error: 0.0,
        compliance: 0.0,
    };
    let amplitude = 0.5 * 2f64.sqrt();
    let o = grade(&s, f64::INFINITY, |t| {
        let f = 10.0 + amplitude * (W * t).sin();
        let c = Commands {
            f_p: f,
            theta_a: 0.5,
            ..Commands::default()
        };
        let x = Signals {
            f_p: 10.0 + 0.99 * amplitude * (W * t).sin(),
            theta_a: 0.5,
            ..Signals::default()
        };
        (c, x, x)
    });
    let p = find(&o, Part::Periodic, "steady");
    assert!(
        (p.truth.reference_rms - 0.5).abs() < 1e-2,
        "{}",
        p.truth.reference_rms
    );
    assert_eq!(
        p.reference_floor,
        patwin::sim::objectives::REFERENCE_FLOOR_N_M
    );
    assert_eq!(p.verdict, Verdict::NotGraded);
}

#[test]
fn a_scenario_threshold_other_than_5_percent_is_marked_as_set_by_the_scenario() {
    let s = Spec {
        control: ControlType::Position,
        imp: (0.0, 0.0, 0.0),
        events: vec![],
        overrides: vec![],
        end: 6.0,
        kt_error: 0.0,
        compliance: 0.0,
    };
    // The truth tracks 80 % of the motion: a 20 % error, within the scenario's 50 %.
    let o = grade_with(&s, 0.5, f64::INFINITY, |t| {
        let m = 0.1 * (W * t).sin();
        let c = Commands {
            theta_p: 0.5 + m,
            ..Commands::default()
        };
        let x = Signals {
            theta: 0.5 + 0.8 * m,
            ..Signals::default()
        };
        (c, x, x)
    });
    let o = &o[0];
    assert_eq!((o.threshold, o.verdict), (0.5, Verdict::Pass));
    assert!(
        o.threshold_set_by_scenario,
        "a 50 % limit is the scenario's, and says so"
    );
}
