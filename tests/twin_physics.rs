//! Physics of the twin (issue 2), checked against numbers that come from physics and from the
//! separately written nominal model (`src/robot/model.rs`), never from the twin's own code:
//!
//! - gravity: the nominal model's RNEA gravity torques, applied as motor currents, hold the
//!   rapier arm still at five postures (drift < 1e-6 rad over 1 s);
//! - friction: no motion below the Coulomb level Fc; above it the closed-form solution of
//!   J·q̈ = τ - Fc - b·q̇; a free viscous decay exp(-t·b/J);
//! - motor: τ = Gr·Kt·I, saturation at the current limit, zero for a non-finite command;
//! - armature and coupling: q̈ after a torque step equals the nominal M(q)⁻¹τ (armature
//!   included) at five postures;
//! - joint limits hold against the peak motor torque;
//! - two runs of the same input are bit-identical;
//! - encoder quantization 2π/(counts·Gr);
//! - what one solver iteration costs against four (numbers also in `src/twin/mod.rs`).

use std::path::Path;

use nalgebra::DVector;
use patwin::robot::{NominalModel, RobotDescription};
use patwin::twin::{Twin, TwinParams};

const POSTURES: [&str; 5] = ["zero", "a", "b", "c", "w"];

fn load() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

fn posture(desc: &RobotDescription, name: &str) -> Vec<f64> {
    desc.posture(name).expect("named posture").to_vec()
}

/// Currents I = τ/(Gr·Kt) that make the link torques `tau`, from the robot files' motor data
/// (the twin's parameters are the description's unless a test changes them).
fn currents(desc: &RobotDescription, tau: &[f64]) -> Vec<f64> {
    desc.joints
        .iter()
        .zip(tau)
        .map(|(j, &t)| t / (j.motor.gear_ratio * j.motor.torque_constant))
        .collect()
}

/// Runs `steps` steps holding the arm with the nominal gravity torques at the current true
/// posture plus `extra` (N m) on top.
fn hold_with(
    twin: &mut Twin,
    desc: &RobotDescription,
    model: &NominalModel,
    extra: &[f64],
    steps: usize,
) {
    let mut tau = vec![0.0; desc.dof()];
    for _ in 0..steps {
        model.gravity_torques_into(&twin.state().position, &mut tau);
        for (t, e) in tau.iter_mut().zip(extra) {
            *t += e;
        }
        twin.set_currents(&currents(desc, &tau));
        twin.step();
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// Gravity

#[test]
fn gravity_torques_hold_every_posture() {
    let desc = load();
    let model = NominalModel::new(&desc).unwrap();
    for name in POSTURES {
        let q0 = posture(&desc, name);
        let params = TwinParams::from_description(&desc).frictionless();
        let mut twin = Twin::new(&desc, params, &q0).unwrap();
        // The holding currents must be within the limits, or the test would prove nothing.
        for (j, t) in desc.joints.iter().zip(model.gravity_torques(&q0)) {
            assert!(
                t.abs() < 0.9 * j.motor.peak_torque(),
                "{name}: {} needs {t} N m",
                j.name
            );
        }
        let zero = vec![0.0; desc.dof()];
        hold_with(&mut twin, &desc, &model, &zero, 10_000);
        let drift = max_abs_diff(&twin.state().position, &q0);
        eprintln!("gravity hold {name}: drift {drift:.3e} rad after 1 s");
        assert!(drift < 1e-6, "posture {name}: drift {drift} rad over 1 s");
        assert!(
            twin.state().velocity.iter().all(|v| v.abs() < 1e-5),
            "{name}: {:?}",
            twin.state().velocity
        );
    }
    // Control: without the holding torques the arm falls measurably in the same time, so the
    // 1e-6 bound is a real check (gravity at the posture (b) loads joint 2 with tens of N m).
    let q0 = posture(&desc, "b");
    let mut twin = Twin::new(
        &desc,
        TwinParams::from_description(&desc).frictionless(),
        &q0,
    )
    .unwrap();
    for _ in 0..1000 {
        twin.step();
    }
    assert!(max_abs_diff(&twin.state().position, &q0) > 1e-2);
}

// ---------------------------------------------------------------------------------------------
// Friction (joint 1 at the posture "zero": its axis is vertical, gravity does not load it, and
// the nominal mass matrix has no coupling in its row, so J = M₁₁ exactly; the other joints are
// held by gravity-compensating currents and their own dry friction)

/// Joint 1's inertia J = M₁₁(q) of the nominal model (armature included).
fn joint1_inertia(model: &NominalModel, q: &[f64]) -> f64 {
    let m = model.mass_matrix(q);
    for c in 1..q.len() {
        assert!(
            m[(0, c)].abs() < 1e-12,
            "joint 1 must be decoupled at this posture"
        );
    }
    m[(0, 0)]
}

#[test]
fn coulomb_friction_holds_below_and_slides_above() {
    let desc = load();
    let model = NominalModel::new(&desc).unwrap();
    let q0 = posture(&desc, "zero");
    let fc = desc.joints[0].coulomb_friction;
    let b = desc.joints[0].viscous_friction;
    let j = joint1_inertia(&model, &q0);
    let ts = TwinParams::from_description(&desc).ts;

    // Below Fc: 0.9·Fc either way, 0.5 s, no motion.
    for sign in [1.0, -1.0] {
        let mut twin = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
        let mut extra = vec![0.0; 6];
        extra[0] = sign * 0.9 * fc;
        hold_with(&mut twin, &desc, &model, &extra, 5_000);
        let dq = (twin.state().position[0] - q0[0]).abs();
        eprintln!("coulomb: 0.9 Fc x {sign}: |dq1| = {dq:.3e} rad after 0.5 s");
        assert!(dq < 1e-6, "joint 1 moved {dq} rad under 0.9 Fc");
    }

    // Control: the same torque without Coulomb friction moves it by ½(τ/J)t² ≈ 0.13 rad.
    let mut params = TwinParams::from_description(&desc);
    params.joints[0].coulomb_friction = 0.0;
    let mut twin = Twin::new(&desc, params, &q0).unwrap();
    hold_with(
        &mut twin,
        &desc,
        &model,
        &[0.9 * fc, 0.0, 0.0, 0.0, 0.0, 0.0],
        5_000,
    );
    assert!((twin.state().position[0] - q0[0]).abs() > 0.05);

    // Above Fc: τ = 3·Fc. J·q̈ = τ - Fc - b·q̇ from rest gives
    // q̇(t) = (τ-Fc)/b·(1 - exp(-b·t/J)), q(t) = (τ-Fc)/b·(t - J/b·(1 - exp(-b·t/J))).
    for sign in [1.0, -1.0] {
        let tau = 3.0 * fc;
        let mut twin = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
        let mut extra = vec![0.0; 6];
        extra[0] = sign * tau;
        // The initial acceleration over the first 10 steps (viscous friction still negligible).
        hold_with(&mut twin, &desc, &model, &extra, 10);
        let a0 = twin.state().velocity[0] / (10.0 * ts);
        let a_expect = sign * (tau - fc) / j;
        eprintln!("coulomb: 3 Fc x {sign}: initial q̈1 = {a0:.6} rad/s², (τ-Fc)/J = {a_expect:.6}");
        assert!(
            (a0 - a_expect).abs() < 0.01 * a_expect.abs(),
            "q̈ {a0} vs {a_expect}"
        );
        hold_with(&mut twin, &desc, &model, &extra, 2_000 - 10);
        let t = 2_000.0 * ts;
        let e = 1.0 - (-b * t / j).exp();
        let v_expect = sign * (tau - fc) / b * e;
        let q_expect = sign * (tau - fc) / b * (t - j / b * e);
        let (q, v) = (twin.state().position[0] - q0[0], twin.state().velocity[0]);
        eprintln!(
            "coulomb: 3 Fc x {sign}: at 0.2 s q̇1 = {v:.6} (expect {v_expect:.6}), q1 = {q:.6} (expect {q_expect:.6})"
        );
        assert!(
            (v - v_expect).abs() < 0.01 * v_expect.abs(),
            "q̇ {v} vs {v_expect}"
        );
        assert!(
            (q - q_expect).abs() < 0.01 * q_expect.abs(),
            "q {q} vs {q_expect}"
        );
    }
}

#[test]
fn viscous_friction_decays_exponentially() {
    let desc = load();
    let model = NominalModel::new(&desc).unwrap();
    let q0 = posture(&desc, "zero");
    let j = joint1_inertia(&model, &q0);
    let b = desc.joints[0].viscous_friction;
    let mut params = TwinParams::from_description(&desc);
    params.joints[0].coulomb_friction = 0.0;
    let ts = params.ts;
    let mut twin = Twin::new(&desc, params, &q0).unwrap();
    // Spin up with 3 N m for 0.2 s (q̇ ≈ 0.4 rad/s), then let it coast.
    hold_with(
        &mut twin,
        &desc,
        &model,
        &[3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        2_000,
    );
    let v0 = twin.state().velocity[0];
    assert!(v0 > 0.3, "spun up to {v0} rad/s");
    let zero = vec![0.0; 6];
    let mut last = 0;
    for n in [3_000, 6_000] {
        hold_with(&mut twin, &desc, &model, &zero, n - last);
        last = n;
        let t = n as f64 * ts;
        let ratio = twin.state().velocity[0] / v0;
        let expect = (-t * b / j).exp();
        eprintln!("viscous: q̇1(t)/q̇1(0) at t = {t} s: {ratio:.6}, exp(-t b/J) = {expect:.6}");
        assert!(
            (ratio - expect).abs() < 0.02 * expect,
            "decay {ratio} vs {expect} at {t} s"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Motor

#[test]
fn motor_torque_saturation_and_bad_commands() {
    let desc = load();
    let q0 = posture(&desc, "zero");
    let mut twin = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
    let limits: Vec<f64> = desc.joints.iter().map(|j| j.motor.current_limit).collect();
    let gk: Vec<f64> = desc
        .joints
        .iter()
        .map(|j| j.motor.gear_ratio * j.motor.torque_constant)
        .collect();

    // Within the limit: τ = Gr·Kt·I.
    let cmd: Vec<f64> = limits
        .iter()
        .enumerate()
        .map(|(i, l)| l * (0.3 + 0.1 * i as f64) * if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    twin.set_currents(&cmd);
    for i in 0..6 {
        assert_eq!(twin.state().current[i], cmd[i]);
        let expect = gk[i] * cmd[i];
        assert!(
            (twin.state().torque[i] - expect).abs() <= 1e-12 * expect.abs(),
            "joint {i}"
        );
    }
    // Joint 1: Gr·Kt = 192 · 0.59 N m/A (robot/README.md): 1 A gives 113.28 N m at the link.
    twin.set_currents(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!((twin.state().torque[0] - 113.28).abs() < 1e-9);

    // 10x the limit either way: exactly the limit.
    for sign in [1.0, -1.0] {
        let cmd: Vec<f64> = limits.iter().map(|l| sign * 10.0 * l).collect();
        twin.set_currents(&cmd);
        for (i, limit) in limits.iter().enumerate() {
            assert_eq!(twin.state().current[i], sign * limit, "joint {i}");
            let peak = sign * desc.joints[i].motor.peak_torque();
            assert!((twin.state().torque[i] - peak).abs() <= 1e-12 * peak.abs());
        }
    }
    // Non-finite commands: zero.
    twin.set_currents(&[
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        0.1,
        f64::INFINITY,
    ]);
    assert_eq!(twin.state().current, vec![0.0, 0.0, 0.0, 0.0, 0.1, 0.0]);
    assert_eq!(&twin.state().torque[..4], &[0.0; 4]);
    assert_eq!(twin.state().torque[5], 0.0);

    // The torque reaches the link: one step from rest, gravity and friction off, joint 1
    // decoupled at "zero": q̇₁ = ts·τ/M₁₁.
    let model = NominalModel::new(&desc).unwrap();
    let mut params = TwinParams::from_description(&desc).frictionless();
    params.gravity_z = 0.0;
    let ts = params.ts;
    let mut twin = Twin::new(&desc, params, &q0).unwrap();
    twin.set_currents(&[0.5, 0.0, 0.0, 0.0, 0.0, 0.0]);
    twin.step();
    let expect = ts * gk[0] * 0.5 / joint1_inertia(&model, &q0);
    let v = twin.state().velocity[0];
    assert!((v - expect).abs() < 1e-6 * expect, "q̇1 {v} vs {expect}");
}

// ---------------------------------------------------------------------------------------------
// Armature and coupling

/// Joint accelerations from rest over `steps` steps of a constant torque `tau`, gravity and
/// friction off.
fn measured_acceleration(
    desc: &RobotDescription,
    q0: &[f64],
    tau: &[f64],
    steps: usize,
    iterations: usize,
) -> Vec<f64> {
    let mut params = TwinParams::from_description(desc).frictionless();
    params.gravity_z = 0.0;
    params.solver_iterations = iterations;
    let ts = params.ts;
    let mut twin = Twin::new(desc, params, q0).unwrap();
    for _ in 0..steps {
        twin.set_currents(&currents(desc, tau));
        twin.step();
    }
    twin.state()
        .velocity
        .iter()
        .map(|v| v / (steps as f64 * ts))
        .collect()
}

#[test]
fn torque_step_accelerations_match_nominal_inverse_mass_matrix() {
    let desc = load();
    let model = NominalModel::new(&desc).unwrap();
    // Torques: one joint at a time (the off-diagonal terms show in the other joints'
    // accelerations), and all together. 20 % of each joint's peak torque.
    let peak: Vec<f64> = desc.joints.iter().map(|j| j.motor.peak_torque()).collect();
    let mut torques: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            (0..6)
                .map(|i| if i == k { 0.2 * peak[i] } else { 0.0 })
                .collect()
        })
        .collect();
    torques.push(
        (0..6)
            .map(|i| 0.2 * peak[i] * if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect(),
    );
    let mut worst = 0.0_f64;
    for name in POSTURES {
        let q0 = posture(&desc, name);
        let m_inv = model
            .mass_matrix(&q0)
            .try_inverse()
            .expect("M is invertible");
        for tau in &torques {
            let expect = &m_inv * DVector::from_column_slice(tau);
            let got = DVector::from_vec(measured_acceleration(&desc, &q0, tau, 3, 1));
            // Every component, relative to the largest one (coupling terms included).
            let scale = expect.amax();
            let err = (&got - &expect).amax() / scale;
            worst = worst.max(err);
            assert!(
                err < 0.02,
                "{name}, τ = {tau:?}: q̈ {got:?} vs M⁻¹τ {expect:?} ({err:.3e})"
            );
            // Coupling terms above 5 % of the main one, each within 3 %.
            for i in 0..6 {
                if expect[i].abs() > 0.05 * scale {
                    assert!(
                        (got[i] - expect[i]).abs() < 0.03 * expect[i].abs(),
                        "{name} joint {i}: {} vs {}",
                        got[i],
                        expect[i]
                    );
                }
            }
        }
    }
    eprintln!("armature/coupling: worst |q̈ - M⁻¹τ|∞/|M⁻¹τ|∞ = {worst:.3e}");
    // Control: the same test against M without armature would fail by far on joint 1
    // (armature 1.29 of 1.30 kg m²).
    let q0 = posture(&desc, "zero");
    let mut no_arm = model.mass_matrix(&q0);
    for (i, j) in desc.joints.iter().enumerate() {
        no_arm[(i, i)] -= j.motor.armature();
    }
    let tau = &torques[0];
    let wrong = no_arm.try_inverse().unwrap() * DVector::from_column_slice(tau);
    let got = measured_acceleration(&desc, &q0, tau, 3, 1);
    assert!((got[0] - wrong[0]).abs() > 0.5 * wrong[0].abs());
}

// ---------------------------------------------------------------------------------------------
// Joint limits

/// Pushes `joint` with 10x its current limit (saturated: the peak torque) in direction `sign`
/// for 1 s from the posture `start` with that joint moved to `gap` rad before its limit (or left
/// where it is if `gap` is None), gravity and friction as described. Returns the largest
/// excursion past the limit (rad), the final distance past it, and the largest joint speed.
fn push_on_limit(
    desc: &RobotDescription,
    start: &str,
    joint: usize,
    sign: f64,
    gap: Option<f64>,
    iterations: usize,
) -> (f64, f64, f64) {
    let mut q0 = posture(desc, start);
    let limit = if sign > 0.0 {
        desc.joints[joint].upper
    } else {
        desc.joints[joint].lower
    };
    if let Some(gap) = gap {
        q0[joint] = limit - sign * gap;
    }
    let mut params = TwinParams::from_description(desc);
    params.solver_iterations = iterations;
    // The other joints are braked (dry friction at their peak torque, as in a protective stop),
    // so that the limit meets joint `joint` alone and not also whatever the unpowered arm
    // does under gravity.
    for (i, p) in params.joints.iter_mut().enumerate() {
        if i != joint {
            p.coulomb_friction = p.motor.torque(p.motor.current_limit);
        }
    }
    let mut twin = Twin::new(desc, params, &q0).unwrap();
    let mut cmd = vec![0.0; 6];
    cmd[joint] = sign * 10.0 * desc.joints[joint].motor.current_limit;
    let mut worst = f64::NEG_INFINITY;
    let mut v_max = 0.0_f64;
    for _ in 0..10_000 {
        twin.set_currents(&cmd);
        twin.step();
        worst = worst.max(sign * (twin.state().position[joint] - limit));
        v_max = v_max.max(twin.state().velocity[joint].abs());
    }
    (worst, sign * (twin.state().position[joint] - limit), v_max)
}

#[test]
fn joint_limits_hold_against_peak_torque() {
    let desc = load();
    let ts = TwinParams::from_description(&desc).ts;
    // Joint 2 at its peak torque (85 N m, with gravity) into its upper limit from 0.1 rad
    // before it: it arrives at about 4 rad/s (twice its velocity limit) and must stay within
    // 1 mrad, and then rest on the limit.
    let (past, end, v) = push_on_limit(&desc, "b", 1, 1.0, Some(0.1), 1);
    eprintln!(
        "limit: joint 2 (gap 0.1 rad) upper: worst {past:.3e} rad past at {v:.2} rad/s, rests {end:.3e} past"
    );
    assert!(past < 1e-3, "joint 2 went {past} rad past its upper limit");
    assert!(end.abs() < 1e-6, "joint 2 rests {end} rad from its limit");
    // From far away the impact is at 14-21 rad/s, six to eight times the velocity limits: one
    // solver iteration then lets a joint travel at most about one step past the limit (v·ts;
    // see `solver_iterations`), and it comes back to rest on the limit.
    for (start, joint, sign) in [
        ("b", 1, 1.0),
        ("zero", 1, -1.0),
        ("zero", 0, 1.0),
        ("b", 2, -1.0),
    ] {
        let (past, end, v) = push_on_limit(&desc, start, joint, sign, None, 1);
        eprintln!(
            "limit: joint {} from {start} ({}): worst {past:.3e} rad past at {v:.2} rad/s, rests {end:.3e} past",
            joint + 1,
            if sign > 0.0 { "upper" } else { "lower" }
        );
        assert!(v > 10.0, "the impact is fast");
        assert!(
            past < v * ts,
            "joint {} went {past} rad past its limit at {v} rad/s",
            joint + 1
        );
        assert!(
            end.abs() < 1e-5,
            "joint {} rests {end} rad from its limit",
            joint + 1
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Determinism and encoders

/// A run of `steps` steps of a fixed, rich current input (every joint, both signs, through
/// friction and gravity) from the posture (c); the state after every step.
fn scripted_run(desc: &RobotDescription, steps: usize) -> (Twin, Vec<Vec<f64>>) {
    let q0 = posture(desc, "c");
    let mut twin = Twin::new(desc, TwinParams::from_description(desc), &q0).unwrap();
    let model = NominalModel::new(desc).unwrap();
    let mut tau = vec![0.0; 6];
    let mut measured = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * 1e-4;
        model.gravity_torques_into(&twin.state().position, &mut tau);
        for (i, x) in tau.iter_mut().enumerate() {
            let peak = desc.joints[i].motor.peak_torque();
            *x += 0.3 * peak * (std::f64::consts::TAU * (3.0 + i as f64) * t).sin();
        }
        twin.set_currents(&currents(desc, &tau));
        twin.step();
        measured.push(twin.measured_positions().to_vec());
    }
    (twin, measured)
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn two_runs_are_bit_identical() {
    let desc = load();
    let (a, ma) = scripted_run(&desc, 2_000);
    let (b, mb) = scripted_run(&desc, 2_000);
    let (sa, sb) = (a.state(), b.state());
    assert_eq!(bits(&sa.position), bits(&sb.position));
    assert_eq!(bits(&sa.velocity), bits(&sb.velocity));
    assert_eq!(bits(&sa.current), bits(&sb.current));
    assert_eq!(bits(&sa.torque), bits(&sb.torque));
    for k in 0..ma.len() {
        assert_eq!(bits(&ma[k]), bits(&mb[k]), "encoders differ at step {k}");
    }
    for i in 0..=6 {
        let (pa, pb) = (a.link_pose(i), b.link_pose(i));
        assert_eq!(
            bits(pa.translation.vector.as_slice()),
            bits(pb.translation.vector.as_slice())
        );
        assert_eq!(
            bits(pa.rotation.coords.as_slice()),
            bits(pb.rotation.coords.as_slice())
        );
    }
    // The input really moved the arm.
    assert!(max_abs_diff(&sa.position, &posture(&desc, "c")) > 1e-3);
}

#[test]
fn encoder_quantization_step_is_2pi_over_counts_times_gear() {
    let desc = load();
    // From the robot files (robot/motors.json, <transmission>): 2^17 counts on every motor,
    // gear ratios 192, 120, 80, 80, 80, 50.
    let gears = [192.0, 120.0, 80.0, 80.0, 80.0, 50.0];
    let q0 = posture(&desc, "c");
    let twin = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
    let mut steps = Vec::new();
    for (i, j) in desc.joints.iter().enumerate() {
        assert_eq!(j.motor.encoder_counts, 131_072);
        assert_eq!(j.motor.gear_ratio, gears[i]);
        let expect = std::f64::consts::TAU / (131_072.0 * gears[i]);
        let got = twin.encoders()[i].resolution;
        assert!(
            (got - expect).abs() <= 1e-15 * expect,
            "joint {}: {got} vs {expect}",
            i + 1
        );
        steps.push(expect);
    }
    // Joint 1: 2π/(131072·192) = 0.2497 µrad.
    assert!((steps[0] - 2.4967e-7).abs() < 1e-10);
    // During a motion every reading is a whole number of steps, within half a step of the truth,
    // and the readings move by whole steps.
    let (twin, measured) = scripted_run(&desc, 2_000);
    let last = measured.last().unwrap();
    assert_eq!(bits(last), bits(twin.measured_positions()));
    let q = &twin.state().position;
    for i in 0..6 {
        let n = last[i] / steps[i];
        assert!((n - n.round()).abs() < 1e-6, "joint {}: {n} counts", i + 1);
        assert!(
            (last[i] - q[i]).abs() <= 0.5 * steps[i] * (1.0 + 1e-9),
            "joint {}",
            i + 1
        );
        let mut distinct = measured
            .iter()
            .map(|m| (m[i] / steps[i]).round() as i64)
            .collect::<Vec<_>>();
        distinct.dedup();
        assert!(distinct.len() > 10, "joint {} encoder barely moved", i + 1);
    }
    for m in &measured {
        for i in 0..6 {
            let n = m[i] / steps[i];
            assert!((n - n.round()).abs() < 1e-6);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Solver iterations

/// Free motion from a torque step: gravity held by the nominal torques, plus `frac` of each
/// joint's peak torque (alternating signs), for 0.1 s from the posture (b); the trajectory.
fn torque_step_run(
    desc: &RobotDescription,
    iterations: usize,
    friction: bool,
    frac: f64,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let model = NominalModel::new(desc).unwrap();
    let mut params = TwinParams::from_description(desc);
    if !friction {
        params = params.frictionless();
    }
    params.solver_iterations = iterations;
    let mut twin = Twin::new(desc, params, &posture(desc, "b")).unwrap();
    let extra: Vec<f64> = (0..6)
        .map(|i| frac * desc.joints[i].motor.peak_torque() * if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let mut out = Vec::new();
    for _ in 0..1_000 {
        hold_with(&mut twin, desc, &model, &extra, 1);
        out.push((twin.state().position.clone(), twin.state().velocity.clone()));
    }
    out
}

/// Largest angle and velocity difference between two trajectories.
fn trajectory_gap(a: &[(Vec<f64>, Vec<f64>)], b: &[(Vec<f64>, Vec<f64>)]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(dq, dv), (x, y)| {
        (
            dq.max(max_abs_diff(&x.0, &y.0)),
            dv.max(max_abs_diff(&x.1, &y.1)),
        )
    })
}

/// What one solver iteration costs against four. Rapier's `num_solver_iterations` are substeps
/// of its solver, so one iteration integrates at ts and four at ts/4: a first-order error.
/// Measured (posture (b), 0.1 s, holding gravity):
/// - frictionless torque step of 5 % of the peak torques (the wrist reaches 14 rad/s, 0.7 rad):
///   1 vs 4 iterations differ by at most 5.3e-4 rad and 9.3e-4 rad/s (4 vs 16: 1.3e-4 rad);
/// - with friction, 20 % of the peak torques (0.24 rad): 6.1e-5 rad, 3.2e-3 rad/s;
/// - joint 2 driven into its upper limit at 14 rad/s, the other joints braked: 1.09e-3 rad past
///   it with one iteration, 8e-8 rad with four; both rest on the limit within 1e-7 rad.
#[test]
fn solver_iterations_one_against_four() {
    let desc = load();
    let mut report = Vec::new();
    for (friction, frac) in [(false, 0.05), (true, 0.2)] {
        let one = torque_step_run(&desc, 1, friction, frac);
        let four = torque_step_run(&desc, 4, friction, frac);
        let sixteen = torque_step_run(&desc, 16, friction, frac);
        let (dq, dv) = trajectory_gap(&one, &four);
        let (dq16, _) = trajectory_gap(&four, &sixteen);
        let moved = one
            .iter()
            .map(|x| max_abs_diff(&x.0, &posture(&desc, "b")))
            .fold(0.0, f64::max);
        eprintln!(
            "solver: friction {friction}, {frac} peak: 1 vs 4 iterations {dq:.2e} rad, {dv:.2e} rad/s; 4 vs 16 {dq16:.2e} rad; motion {moved:.3} rad"
        );
        report.push((dq, dv, dq16, moved));
    }
    // Frictionless: one iteration is off by < 1e-3 rad over a 0.7 rad motion, and the error is
    // first order in the substep (4 vs 16 about a quarter of 1 vs 4).
    let (dq, dv, dq16, moved) = report[0];
    assert!(moved > 0.5);
    assert!(dq > 1e-5 && dq < 1e-3, "1 vs 4: {dq} rad");
    assert!(dv < 2e-3, "1 vs 4: {dv} rad/s");
    assert!(
        dq16 < 0.4 * dq,
        "not converging: 4 vs 16 {dq16}, 1 vs 4 {dq}"
    );
    // With friction: < 1e-4 rad and < 5e-3 rad/s.
    let (dq, dv, _, moved) = report[1];
    assert!(moved > 0.1);
    assert!(dq < 1e-4, "1 vs 4 with friction: {dq} rad");
    assert!(dv < 5e-3, "1 vs 4 with friction: {dv} rad/s");
    // On a joint limit hit at 14 rad/s: one iteration about one step of travel past it, four
    // iterations a hundred times less.
    let (past1, end1, v) = push_on_limit(&desc, "b", 1, 1.0, None, 1);
    let (past4, end4, _) = push_on_limit(&desc, "b", 1, 1.0, None, 4);
    eprintln!(
        "solver: joint 2 into its upper limit at {v:.1} rad/s: past by {past1:.2e} (1 iteration), {past4:.2e} (4); rests {end1:.1e}, {end4:.1e} past"
    );
    assert!(past1 < 1.5e-3 && past1 > 1e-4, "1 iteration: {past1}");
    assert!(past4 < 1e-5, "4 iterations: {past4}");
    assert!(end1.abs() < 1e-6 && end4.abs() < 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Colliders

/// The arm never collides with itself (its links overlap at every joint by design), so no two
/// link colliders ever form a contact pair; a body of the world placed on a link does.
#[test]
fn links_meet_the_world_but_not_each_other() {
    use rapier3d_f64::prelude::{ColliderBuilder, RigidBodyBuilder};
    let desc = load();
    let mut twin = Twin::new(
        &desc,
        TwinParams::from_description(&desc),
        &posture(&desc, "c"),
    )
    .unwrap();
    twin.step();
    let links: Vec<_> = twin.handles().colliders.iter().flatten().copied().collect();
    assert!(links.len() >= 6, "the shipped URDF has collision shapes");
    assert_eq!(twin.world().narrow_phase.contact_pairs().count(), 0);

    // A fixed ball of 5 cm radius at the origin of link 3 (the U link).
    let at = twin.link_pose(3).translation.vector;
    let (_, ball) = twin.insert_body(
        RigidBodyBuilder::fixed().translation([at.x, at.y, at.z].into()),
        [ColliderBuilder::ball(0.05).build()],
    );
    let ball = ball[0];
    twin.step();
    let pairs: Vec<_> = twin.world().narrow_phase.contact_pairs().collect();
    assert!(!pairs.is_empty(), "the ball overlaps the arm");
    for p in &pairs {
        assert!(
            p.collider1 == ball || p.collider2 == ball,
            "a pair between two links"
        );
        assert!(links.contains(&p.collider1) || links.contains(&p.collider2));
    }
    assert!(
        pairs.iter().any(|p| p.has_any_active_contact()),
        "the ball touches a link"
    );
}
