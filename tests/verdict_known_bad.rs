//! A verdict that can say no, tried on deliberately broken runs: each case is a known-good base
//! (a bundled scenario under the `ideal` profile that passes, [`bases`]) with ONE defect
//! injected, and each must fail for the right reason: the expected [`FailureKind`] is there and
//! its `what` names the objective or condition the defect breaks. The bases themselves are run
//! too and must pass, so that a grader that fails everything fails this file.
//!
//! Every run is shortened to 20 s (`Scenario::shift_events`): start-up to 10 s, two 2 s PASF
//! periods, then the paper's 36-38 s event at 16-18 s. Objectives that fail must fail clearly:
//! their truth-graded relative error is at least twice the 5 % threshold (the measured values
//! are in each case's comment), and the threshold is the scenario's own, never widened.
//!
//! Measured (20 s, ideal): the bases pfav, pfai, impedance, pvai (tuned) and position (the
//! paper's) pass; the nine defects fail as commented. Two src/ bugs this suite found (a
//! fingertip pushing the stopped arm into a divergence, a grasp counted as lift-offs) are fixed
//! and guarded by the two tests at the end.

mod common;

use patwin::scenario::Scenario;
use patwin::sim::{Ending, FailureKind, Objective, Summary, Verdict};
use serde_json::{Value, json};

/// Every run ends here (s), its events moved earlier to fit.
const END_S: f64 = 20.0;

/// The scenarios' threshold (`verdict.threshold`, 5 %).
const THRESHOLD: f64 = 0.05;

/// A defect's objective error must be at least this multiple of the threshold: clearly broken,
/// not marginally.
const CLEARLY: f64 = 2.0;

/// Parses `j` as the bundled scenario `name`, shortens it to [`END_S`] and runs it in-process,
/// without recording.
fn run(name: &str, j: &Value) -> Summary {
    let path = common::scenario_path(name);
    let mut s: Scenario = patwin::scenario::parse(&path, &j.to_string()).expect("scenario parses");
    let shift = s.duration_s - END_S;
    s.shift_events(shift);
    common::run(s, name, None, 0).0
}

/// The objective `name` ("joint_1_s periodic force") in `window` ("steady" or "event").
fn objective<'a>(s: &'a Summary, name: &str, window: &str) -> &'a Objective {
    s.objectives
        .iter()
        .find(|o| o.name.starts_with(name) && o.window == window)
        .unwrap_or_else(|| panic!("no {window} objective {name}:\n{}", s.table()))
}

/// Asserts that the run failed, with a failure of `kind` whose `what` starts with `prefix`.
fn assert_failure(s: &Summary, kind: FailureKind, prefix: &str) {
    assert!(!s.passed(), "the run passed:\n{}", s.table());
    assert!(
        s.failures
            .iter()
            .any(|f| f.kind == kind && f.what.starts_with(prefix)),
        "no {kind:?} failure starting with {prefix:?}; failures: {:#?}\n{}",
        s.failures,
        s.table()
    );
}

/// Asserts that the objective `name` failed in `window`, clearly (truth over [`CLEARLY`] times
/// the unwidened threshold), and that the failures name it by its label.
fn assert_objective_fails(s: &Summary, name: &str, window: &str) {
    let o = objective(s, name, window);
    assert_eq!(o.verdict, Verdict::Fail, "{}:\n{}", o.name, s.table());
    assert_eq!(o.threshold, THRESHOLD, "{}: the threshold moved", o.name);
    let truth = o
        .truth
        .relative_rms_error
        .expect("a graded objective has an error");
    assert!(
        truth > CLEARLY * o.threshold,
        "{}: {:.2} % is not clearly over {:.1} %:\n{}",
        o.name,
        100.0 * truth,
        100.0 * o.threshold,
        s.table()
    );
    assert_failure(s, FailureKind::Objective, &format!("{}: ", o.label()));
}

// ---------------------------------------------------------------------------------------------
// The known-good bases.

/// Asserts that a base passes: every graded objective within the threshold, no failing
/// condition.
fn assert_passes(name: &str, s: &Summary) {
    assert!(
        s.passed(),
        "{name} (ideal, {END_S} s) should pass: {:#?}\n{}",
        s.failures,
        s.table()
    );
    assert!(
        s.objectives.iter().any(|o| o.verdict == Verdict::Pass),
        "{name}: nothing graded:\n{}",
        s.table()
    );
}

#[test]
fn base_pfav_passes() {
    assert_passes(
        "tuned/pfav",
        &run("tuned/pfav", &common::json_ideal("tuned/pfav")),
    );
}

#[test]
fn base_pfai_passes() {
    assert_passes(
        "tuned/pfai",
        &run("tuned/pfai", &common::json_ideal("tuned/pfai")),
    );
}

#[test]
fn base_impedance_passes() {
    let s = run("tuned/impedance", &common::json_ideal("tuned/impedance"));
    assert_passes("tuned/impedance", &s);
}

#[test]
fn base_pvai_passes() {
    assert_passes(
        "tuned/pvai",
        &run("tuned/pvai", &common::json_ideal("tuned/pvai")),
    );
}

#[test]
fn base_position_passes_with_its_expected_stop() {
    let s = run("position", &common::json_ideal("position"));
    assert_eq!(s.ending, Ending::ProtectiveStop, "{}", s.table());
    assert_passes("position", &s);
}

// ---------------------------------------------------------------------------------------------
// The defects, one per case.

/// 0. Position's expected stop, tripped at the wrong time: the same ISO hand touching at 5 s
///    instead of in the scenario's event (16-18.8 s here) stops the arm at about 5.7 s, a stop
///    the scenario does not mean, which fails it (and leaves 1.7 s of steady window graded).
#[test]
fn an_expected_stop_outside_the_event_fails() {
    let mut j = common::json_ideal("position");
    // shift_events moves the touch 20 s earlier with the events: 25 s becomes 5 s.
    j["operator"]["touch"]["touch_time_s"] = json!(25.0);
    let s = run("position", &j);
    let trip = s
        .protective_stop
        .as_ref()
        .expect("the ISO hand trips the stop");
    assert!(trip.time_s < 7.0, "{}", trip.time_s);
    assert_failure(&s, FailureKind::ProtectiveStop, "protective stop at ");
    assert!(
        s.failures
            .iter()
            .any(|f| f.what.contains("outside the scenario's events")),
        "{:#?}",
        s.failures
    );
}

/// 1. PFAV, Ktn = 1.2 Kt: the RTOB reads the motor's torque 20 % high, so the force loop holds
///    the wall at 1/1.2 of the command, 17 % of the ~175 N total force: 44 % of the 66 N
///    periodic reference (measured 43.6 % steady, 42.1 % event).
#[test]
fn a_torque_constant_20_percent_off_fails_the_force() {
    let mut j = common::json_ideal("tuned/pfav");
    j["realism"]["model_error"] = json!({ "torque_constant": 0.2 });
    let s = run("tuned/pfav", &j);
    assert_objective_fails(&s, "joint_1_s periodic force", "steady");
    assert_objective_fails(&s, "joint_1_s periodic force", "event");
}

/// 2. PFAI, Jn = 1.3 J: the RTOB reads dJ θ'' (dJ = 0.44 kg m²) as reaction and the aperiodic
///    impedance's force loop feeds it back as positive acceleration, leaving 0.06 of Jv's
///    0.5 kg m² as realized virtual inertia: against the wall it oscillates into the current
///    limit (measured 30.6 % aperiodic impedance, 59.5 % periodic force, joint 1 saturated 31 %).
#[test]
fn a_nominal_inertia_30_percent_over_fails_the_impedance() {
    let mut j = common::json_ideal("tuned/pfai");
    j["realism"]["model_error"] = json!({ "inertia": 0.3 });
    let s = run("tuned/pfai", &j);
    assert_objective_fails(&s, "joint_1_s aperiodic impedance", "steady");
    assert_objective_fails(&s, "joint_1_s aperiodic impedance", "event");
}

/// 3. PFAV, Kf / 20 = 0.1: the force loop's wall mode sqrt(Kf K r²) drops from 20 to 4.5 rad/s
///    (lightly damped), next to the pattern's π rad/s: the force follows late and amplified
///    (measured 50.9 % periodic force).
#[test]
fn a_force_gain_20_times_too_low_fails_the_force() {
    let mut j = common::json_ideal("tuned/pfav");
    let kf = j["control"]["gains"]["kf"][0].as_f64().unwrap();
    j["control"]["gains"]["kf"] = json!([kf / 20.0]);
    let s = run("tuned/pfav", &j);
    assert_objective_fails(&s, "joint_1_s periodic force", "steady");
}

/// 4. Impedance, the twin's friction 3x what the RTOB subtracts: the excess (2b θ' + 2Fc
///    sgn θ', joint 2: 5.7 N m s/rad and 4.8 N m; joint 3: 1.8 and 0.6) reads as hand force, so
///    the arm yields with Dv + 2b and dry friction instead of Hv's Dv: a realized impedance the
///    controller cannot see (estimate 3.2 %, 0.6 %) and the truth can (measured 46.8 % joint 2,
///    26.6 % joint 3).
#[test]
fn friction_the_controller_does_not_compensate_fails_the_impedance() {
    let mut j = common::json_ideal("tuned/impedance");
    j["twin"] = json!({ "friction_scale": 3.0 });
    let s = run("tuned/impedance", &j);
    assert_objective_fails(&s, "joint_2_l whole impedance", "steady");
    assert_objective_fails(&s, "joint_3_u whole impedance", "steady");
}

/// 5. PVAI, ISO/TS 15066's 75 N/mm hand instead of a 2 N/mm holding one: the 8 mm touch is
///    600 N, past the 280 N transient limit, and the monitor stops the arm (measured at
///    16.37 s); the objectives that pass before the stop cannot make it pass.
#[test]
fn an_iso_hand_on_pvai_is_an_unexpected_protective_stop() {
    let mut j = common::json_ideal("tuned/pvai");
    j["operator"]["stiffness_n_per_m"] = json!(75_000.0);
    let s = run("tuned/pvai", &j);
    let trip = s.protective_stop.as_ref().expect("a protective stop");
    assert_eq!(trip.body, "operator", "{}", s.table());
    assert!(trip.time_s >= 16.0, "stopped before the touch: {trip:?}");
    assert_failure(&s, FailureKind::ProtectiveStop, "protective stop at ");
    assert!(
        s.failures
            .iter()
            .any(|f| f.kind == FailureKind::ProtectiveStop && f.what.contains("operator")),
        "{:#?}",
        s.failures
    );
    assert!(
        s.objectives.iter().any(|o| o.verdict == Verdict::Pass),
        "the periodic positions pass until the stop:\n{}",
        s.table()
    );
    assert!(s.unexpected_stop());
}

/// 6. Position, a 1 µm circle instead of 50 mm: the joints move ~3-10 µrad RMS, below the
///    1 mrad floor, so every objective is not graded (a pass there would say nothing); the
///    stop is expected and nothing else fails (measured 0.003, 0.003, 0.010 mrad).
#[test]
fn a_near_zero_reference_is_not_graded() {
    let mut j = common::json_ideal("position");
    let c = &mut j["commands"]["position_periodic"];
    c["x"][0]["offset"] = json!(-1e-3);
    c["x"][0]["amplitude"] = json!(1e-3);
    c["y"][0]["amplitude"] = json!(1e-3);
    let s = run("position", &j);
    for joint in ["joint_1_s", "joint_2_l", "joint_3_u"] {
        let o = objective(&s, &format!("{joint} whole position"), "steady");
        assert_eq!(o.verdict, Verdict::NotGraded, "{}:\n{}", o.name, s.table());
        assert!(o.truth.reference_rms < o.reference_floor, "{}", o.name);
        assert_failure(
            &s,
            FailureKind::NotGraded,
            &format!("{}: not graded", o.label()),
        );
    }
    assert!(
        s.failures.iter().all(|f| f.kind == FailureKind::NotGraded),
        "only the floor fails it: {:#?}",
        s.failures
    );
}

/// 7. PFAV against an 8 kN/m wall instead of 1.5: the 50 mm aperiodic push asks for
///    120 + 100 + 400 N at 0.366 m, ~230 N m, past joint 1's 136 N m: the push is clipped at
///    the current limit (measured 61.7 % of the event window, 52.8 % aperiodic position).
#[test]
fn a_stiff_wall_saturates_the_motor() {
    let mut j = common::json_ideal("tuned/pfav");
    j["wall"]["stiffness_n_per_m"] = json!(8000.0);
    let s = run("tuned/pfav", &j);
    assert_failure(
        &s,
        FailureKind::Saturation,
        "joint_1_s at its current limit",
    );
    assert!(
        s.failures
            .iter()
            .any(|f| f.kind == FailureKind::Saturation && f.what.contains("event window")),
        "{:#?}",
        s.failures
    );
    assert_objective_fails(&s, "joint_1_s aperiodic position", "event");
}

/// 8. PFAV, a PASF period of 2.04 s against the command's 2 s: the pattern arrives 0.04 s
///    early every PASF period, the periodic estimate drifts against it (the controller's own
///    periodic error grows every period after the switch) and the stiff aperiodic position
///    loop holds back what no longer repeats (measured 31.4 % periodic force).
#[test]
fn a_2_percent_period_mismatch_fails_the_force() {
    let mut j = common::json_ideal("tuned/pfav");
    j["control"]["pasf"]["period"] = json!(2.04);
    let s = run("tuned/pfav", &j);
    assert_objective_fails(&s, "joint_1_s periodic force", "steady");
    assert_objective_fails(&s, "joint_1_s periodic force", "event");
}

/// 9. PFAV, ρ = ρ_startup = 1 rad/s: ρΠ = 2 is the start-up's deadbeat PASF (λ = 1/2), which
///    learns the 2 s push as periodic within a period: after the event the arm goes on pressing
///    the wall ~90 N harder than the force pattern (measured 97.1 % periodic force, 12.5 %
///    aperiodic position).
#[test]
fn a_pasf_that_does_not_separate_fails_both_parts() {
    let mut j = common::json_ideal("tuned/pfav");
    j["control"]["pasf"]["rho"] = json!(1.0);
    j["control"]["pasf"]["rho_startup"] = json!(1.0);
    let s = run("tuned/pfav", &j);
    assert_objective_fails(&s, "joint_1_s periodic force", "steady");
    assert_objective_fails(&s, "joint_1_s aperiodic position", "steady");
}

// ---------------------------------------------------------------------------------------------
// Bugs this suite found in src/, fixed: what must hold.

/// After the ISO hand's stop (case 5) the fingertip, riding on link_3_u (follow_tool_path),
/// kept its 600 N spring preload against the braked arm and followed it as it gave way past
/// the brake: joint 2 passed 1.5x its velocity limit 0.56 s after the stop (16.93 s), the run
/// ended Diverged and `patwin run` exited 1 instead of 3. A stopped touch now holds still.
#[test]
fn after_the_iso_hand_stop_the_braked_arm_does_not_diverge() {
    let mut j = common::json_ideal("tuned/pvai");
    j["operator"]["stiffness_n_per_m"] = json!(75_000.0);
    let s = run("tuned/pvai", &j);
    assert_eq!(s.ending, Ending::ProtectiveStop, "{}", s.table());
    assert!(
        s.failures.iter().all(|f| f.kind != FailureKind::Diverged),
        "{:#?}",
        s.failures
    );
}

/// A grasp holds the arm: its spring force passing through the 1 mN contact threshold is no
/// lift-off. With case 4's friction the held hand's force hovers near 0 N before the grasp
/// moves (from 0.04 s), and the grader counts 7 "re-contacts" with a peak of 0.0 N (worst
/// 0.2 N) as a Recontact failure. Only a touch's contact is tracked now.
#[test]
fn a_held_grasp_never_lifts_off() {
    let mut j = common::json_ideal("tuned/impedance");
    j["twin"] = json!({ "friction_scale": 3.0 });
    let s = run("tuned/impedance", &j);
    assert!(
        s.operator_contact.recontacts.is_empty(),
        "{:?}\n{}",
        s.operator_contact,
        s.table()
    );
}
