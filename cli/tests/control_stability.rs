//! The stability margin `patwin analyze stability` predicts, against the transfer function it
//! implements and against the twin:
//!
//! - a DOB alone with a pure delay τ is the loop `g e^(−sτ)/s`, stable up to g = π/(2τ);
//! - the twin with a computation delay of 4 ticks and a 2 kHz amplifier under position control
//!   of joint 1 follows its command as smoothly at 0.8 of the predicted DOB cutoff limit as at
//!   0.3 of it, and oscillates (or diverges) at 1.25 of it. (Measured on this loop: predicted
//!   2435 rad/s with Jn = 1; the twin's ripple jumps 50-fold between g = 2500 and 3000.)

mod common;

use patwin::analysis::sensitivity::SensitivityParams;
use patwin::analysis::stability::{margins, max_stable_g};
use patwin::control::ControlType;
use patwin::robot::{NominalModel, RobotDescription};
use patwin::scenario::Setup;
use patwin::sim::{self, Ending, RunOptions};

#[test]
fn a_delayed_dob_is_stable_up_to_pi_over_twice_the_delay() {
    for d in [1usize, 4, 10] {
        let ts = 1e-4;
        // Force control with Kf = 0 in free space: K_c = 0, Ze = 0, so the continuous loop
        // (ts = 0; the hold's half sample is in the delay) is L = g e^(−sτ)/s.
        let tau = (d as f64 + 0.5) * ts;
        let p = SensitivityParams {
            kf: 0.0,
            d: 0.0,
            k: 0.0,
            delay_s: tau,
            ..SensitivityParams::default()
        };
        let expected = std::f64::consts::PI / (2.0 * tau);
        let g = max_stable_g(ControlType::Force, &p, 1.0, 1e6).unwrap();
        assert!(
            (g - expected).abs() < 0.005 * expected,
            "delay {d}: limit {g:.1} rad/s, expected π/(2τ) = {expected:.1}"
        );
        // The phase margin of g e^(−sτ)/s at its crossover ω = g is 90° − gτ.
        let p = SensitivityParams {
            g: 0.5 * expected,
            ..p
        };
        let m = margins(ControlType::Force, &p);
        let pm = 90.0 - (0.5 * expected * tau).to_degrees();
        assert!(
            (m.phase_margin_deg.unwrap() - pm).abs() < 0.2,
            "{m:?} vs {pm}"
        );
        assert!((m.gain_crossover_rad_s.unwrap() - p.g).abs() < 0.002 * p.g);
    }
}

/// Runs position control of joint 1 at posture (b) for 1 s, following a 0.2 rad sine, with
/// DOB cutoff `g` under a 4-tick delay and a 2 kHz amplifier; returns the ending and the
/// ripple of the angle over the last 0.5 s (rad, see below).
fn run_joint_1(g: f64, jn: f64) -> (Ending, f64) {
    let mut json = common::json("position");
    let obj = json.as_object_mut().unwrap();
    obj.remove("operator");
    // A moving joint: friction slides instead of holding a small oscillation still.
    obj.insert(
        "commands".into(),
        serde_json::json!({"position_periodic": {"joint_1_s": [
            {"amplitude": 0.2, "omega_rad_per_s": std::f64::consts::PI}
        ]}}),
    );
    obj.insert("events_s".into(), serde_json::json!([]));
    obj.insert("duration_s".into(), serde_json::json!(1.0));
    obj.insert(
        "realism".into(),
        serde_json::json!({"profile": "ideal", "delay_ticks": 4, "amplifier_bandwidth_hz": 2000}),
    );
    obj.insert(
        "control".into(),
        serde_json::json!({
            "type": "position",
            "joints": ["joint_1_s"],
            "gains": {"jn": [jn], "g": [g], "ki": [400], "kd": [40]},
            "pasf": {"period": 2.0, "rho_startup": 1.0, "rho": 0.01, "t_switch": 10.0}
        }),
    );
    let dir = common::temp_dir(&format!("stability-{}", g.round()));
    let path = common::write_scenario(&dir, "position.json", json);
    let setup = Setup::from_file(&path, None).expect("builds");
    // The ripple: RMS of the angle's second difference over the last 0.5 s. A smooth motion
    // has about A ω² ts² (2e-8 rad here); an oscillation near the crossover, A (ω ts)².
    let (mut th1, mut th2, mut sum, mut n) = (f64::NAN, f64::NAN, 0.0, 0u64);
    let mut obs = |t: &patwin::record::tick::Tick| {
        let th = t.joints.position[0];
        if t.time_ns as f64 * 1e-9 > 0.5 && th2.is_finite() {
            let dd = th - 2.0 * th1 + th2;
            sum += dd * dd;
            n += 1;
        }
        th2 = th1;
        th1 = th;
    };
    let summary = sim::run(setup, RunOptions::default().observe(&mut obs));
    (summary.ending, (sum / n.max(1) as f64).sqrt())
}

#[test]
fn the_twin_is_stable_below_the_predicted_limit_and_not_above_it() {
    let desc = RobotDescription::load(
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .join("robot/motoman_yr_upj3.urdf"),
    )
    .unwrap();
    let q0 = desc.posture("b").unwrap().to_vec();
    // The true inertia of joint 1 (links and rotor), so that the nominal model is right.
    let jn = NominalModel::new(&desc).unwrap().mass_matrix_diagonal(&q0)[0];
    let p = SensitivityParams {
        mn: jn,
        ki: 400.0,
        kd: 40.0,
        d: 0.0,
        k: 0.0,
        delay_s: 4e-4,
        ts: 1e-4,
        amplifier_hz: 2000.0,
        g_pd: 1000.0,
        ..SensitivityParams::default()
    };
    let limit = max_stable_g(ControlType::Position, &p, 1.0, 1e5).unwrap();
    assert!(limit > 500.0 && limit < 10_000.0, "limit {limit}");
    // Tracking error of a loop far from its limit: what the PD allows.
    let (ending, reference) = run_joint_1(0.3 * limit, jn);
    assert_eq!(ending, Ending::Completed);
    let (ending, worst) = run_joint_1(0.8 * limit, jn);
    assert_eq!(ending, Ending::Completed, "g = 0.8 x {limit:.0} rad/s");
    assert!(
        worst < 1.2 * reference,
        "g = 0.8 x limit follows its command as well as 0.3 x: {worst:e} against {reference:e} rad"
    );
    let (ending, worst) = run_joint_1(1.25 * limit, jn);
    assert!(
        matches!(ending, Ending::Diverged(_)) || worst > 10.0 * reference,
        "g = 1.25 x {limit:.0} rad/s must oscillate or diverge: {ending:?}, {worst:e} rad \
         (0.3 x: {reference:e})"
    );
}

/// `analyze stability --scenario` analyses the loop the run builds: the controller's nominal
/// inertia and torque constant with the profile's errors (realistic: Jn 10 % and Ktn 2 % over
/// the scenario's gains), not the raw gains.
#[test]
fn the_scenario_s_loop_carries_the_profile_s_model_errors() {
    let path = common::scenario_path("pvaf");
    for profile in ["ideal", "realistic"] {
        let (code, stdout, stderr) = common::patwin_out(&[
            "analyze",
            "stability",
            "--scenario",
            path.to_str().unwrap(),
            "--realism",
            profile,
            "--json",
        ]);
        assert_eq!(code, Some(0), "{stderr}");
        let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let setup = Setup::from_file_as(
            &path,
            Some(0.01),
            Some(if profile == "ideal" {
                patwin::scenario::Profile::Ideal
            } else {
                patwin::scenario::Profile::Realistic
            }),
        )
        .unwrap();
        let nominal = &setup.joint_params()[setup.controlled()[0]].nominal;
        assert_eq!(
            doc["params"]["mn"].as_f64().unwrap(),
            nominal.jn,
            "{profile}"
        );
        assert_eq!(
            doc["params"]["ktn"].as_f64().unwrap(),
            nominal.ktn,
            "{profile}"
        );
        let jn = setup.scenario().control.gains.jn[0];
        if profile == "realistic" {
            assert!((nominal.jn / jn - 1.1).abs() < 1e-12, "{}", nominal.jn);
        } else {
            assert_eq!(nominal.jn, jn);
        }
    }
}

/// Position control of `joint` alone at posture (b) under the realistic profile's flexible
/// gears, delay and amplifier, with Coulomb friction and a nominal model equal to the truth
/// (Jn = the true inertia `jn`, rotor included), following a 0.1 rad sine for 1 s at DOB cutoff
/// `g`. Returns the setup's loop gear and the RMS change of the joint's current per tick over
/// the last 0.25 s, as a share of its current limit.
fn run_flexible(joint: &str, g: f64, jn: f64) -> (Ending, f64) {
    let mut json = common::json("position");
    let obj = json.as_object_mut().unwrap();
    obj.remove("operator");
    obj.insert(
        "commands".into(),
        serde_json::json!({"position_periodic": {joint: [
            {"amplitude": 0.1, "omega_rad_per_s": std::f64::consts::PI}
        ]}}),
    );
    obj.insert("events_s".into(), serde_json::json!([]));
    obj.insert("duration_s".into(), serde_json::json!(1.0));
    obj.insert(
        "realism".into(),
        serde_json::json!({"profile": "realistic", "breakaway_ratio": 1.0, "model_error":
            {"inertia": 0, "torque_constant": 0, "friction": 0, "mass": 0}}),
    );
    obj.insert(
        "control".into(),
        serde_json::json!({
            "type": "position",
            "joints": [joint],
            "gains": {"jn": [jn], "g": [g], "ki": [400], "kd": [40]},
            "pasf": {"period": 2.0, "rho_startup": 1.0, "rho": 0.01, "t_switch": 10.0}
        }),
    );
    let dir = common::temp_dir(&format!("stability-flex-{joint}-{}", g.round()));
    let path = common::write_scenario(&dir, "position.json", json);
    let setup = Setup::from_file(&path, None).expect("builds");
    let j = setup.controlled()[0];
    let limit = setup.description().joints[j].motor.current_limit;
    let (mut prev, mut sum, mut n) = (0.0, 0.0, 0u64);
    let mut obs = |t: &patwin::record::tick::Tick| {
        let i = t.joints.current[j];
        if t.time_ns as f64 * 1e-9 > 0.75 {
            sum += (i - prev) * (i - prev);
            n += 1;
        }
        prev = i;
    };
    let summary = sim::run(setup, RunOptions::default().observe(&mut obs));
    (summary.ending, (sum / n.max(1) as f64).sqrt() / limit)
}

/// The loop `analyze stability --scenario` builds for `joint` of the flexible position run
/// (its gear from the twin's flexible joint), with Jn = the truth; `rigid` drops the gear.
fn flexible_loop(joint: &str, jn: f64, rigid: bool) -> f64 {
    let mut json = common::json("position");
    let obj = json.as_object_mut().unwrap();
    obj.remove("operator");
    obj.insert("events_s".into(), serde_json::json!([]));
    obj.insert(
        "control".into(),
        serde_json::json!({
            "type": "position",
            "joints": [joint],
            "gains": {"jn": [jn], "g": [1000], "ki": [400], "kd": [40]},
            "pasf": {"period": 2.0, "rho_startup": 1.0, "rho": 0.01, "t_switch": 10.0}
        }),
    );
    obj.insert(
        "realism".into(),
        serde_json::json!({"profile": "realistic", "breakaway_ratio": 1.0, "model_error":
            {"inertia": 0, "torque_constant": 0, "friction": 0, "mass": 0}}),
    );
    let dir = common::temp_dir(&format!("stability-flex-loop-{joint}"));
    let path = common::write_scenario(&dir, "position.json", json);
    let mut args = vec![
        "analyze",
        "stability",
        "--scenario",
        path.to_str().unwrap(),
        "--json",
    ];
    if rigid {
        args.push("--rigid-gears");
    }
    let (code, stdout, stderr) = common::patwin_out(&args);
    assert_eq!(code, Some(0), "{stderr}");
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["params"]["gear"].is_object(), !rigid, "{stdout}");
    doc["max_stable_g_rad_s"].as_f64().unwrap()
}

/// The flexible gears in the loop, against a sweep of g on the twin. Stable here means no
/// sustained oscillation: the current changes by less than 2 % of its limit per tick (RMS over
/// the last 0.25 s of the run). Measured: the stable runs stay below 0.4 %, the oscillating
/// ones above 10 % (joint 3 at 2835 rad/s: 0.02 %, at 3500: 19 %; joint 2 at 8000: 0.33 %, at
/// 9500: 15 %).
///
/// With the gear the predicted limit is a lower bound within a factor 2 of the twin's, not
/// ±20 %: joint 3 (U, rotor 35 % of the inertia, mode 1078 rad/s) is predicted 1896 rad/s and
/// the twin is stable up to 2800-3500 (1.5-1.85x); joint 2 (L, mode 315 rad/s) 5482 against
/// 8000-9500 (1.45-1.75x). The rigid analysis is far off for joint 3 (no limit below the
/// Nyquist frequency: it misses the rotor's gain Mn/J_m = 2.9 above the mode, which is what
/// makes the twin oscillate at 2700 rad/s) and closer for joint 2 (9848). What the two-inertia
/// model still lacks against the twin is not identified (not the filters' Tustin
/// discretization: evaluated at z = e^(jω ts) the limits move by 0.3 %).
#[test]
fn the_flexible_gears_bound_the_dob_cutoff_as_the_twin_shows() {
    let desc = RobotDescription::load(
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .join("robot/motoman_yr_upj3.urdf"),
    )
    .unwrap();
    let q0 = desc.posture("b").unwrap().to_vec();
    let m = NominalModel::new(&desc).unwrap().mass_matrix_diagonal(&q0);
    for (joint, jn) in [("joint_3_u", m[2]), ("joint_2_l", m[1])] {
        let limit = flexible_loop(joint, jn, false);
        let rigid = flexible_loop(joint, jn, true);
        assert!(
            limit > 500.0 && limit < 0.7 * rigid,
            "{joint}: the gear lowers the limit: {limit:.0} against rigid {rigid:.0} rad/s"
        );
        let (ending, ripple) = run_flexible(joint, 0.8 * limit, jn);
        assert_eq!(ending, Ending::Completed, "{joint} at 0.8 x {limit:.0}");
        assert!(
            ripple < 0.02,
            "{joint}: g = 0.8 x {limit:.0} rad/s is stable on the twin: {ripple:.2e} of the limit"
        );
        let (ending, ripple) = run_flexible(joint, 2.0 * limit, jn);
        assert!(
            matches!(ending, Ending::Diverged(_)) || ripple > 0.02,
            "{joint}: g = 2 x {limit:.0} rad/s oscillates on the twin: {ending:?}, \
             {ripple:.2e} of the limit"
        );
        if joint == "joint_3_u" {
            assert!(
                rigid > 2.0 * limit,
                "the rigid analysis calls 2 x {limit:.0} stable ({rigid:.0})"
            );
        }
    }
}
