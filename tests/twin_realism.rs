//! Each non-ideality of the `realistic` twin against its own physics (issue "Realism"):
//!
//! - computation delay: exactly d ticks between a current step and the first acceleration;
//! - amplifier: a first-order step response of the given bandwidth (63.2 % at one time
//!   constant, the exact impulse per step);
//! - static friction: the joint holds up to the breakaway torque, slides above it, and once
//!   sliding meets only the Coulomb level;
//! - flexible gear: the free two-inertia mode at √(k (1/J_m + 1/J_l)) within 1 %, the pair's
//!   momentum conserved (the link meets what the rotor feels), the encoder on the rotor;
//! - truncating encoder: counts floored from the zeroing angle, in both directions.

use std::path::Path;

use patwin::robot::{NominalModel, RobotDescription};
use patwin::twin::{
    Actuator, ActuatorParams, AmplifierLag, Encoder, FlexParams, Motor, Quantization, Twin,
    TwinParams,
};

fn load() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

/// A twin without gravity at posture (b): joint 1 free of friction unless a test sets it,
/// the other joints held by dry friction far above anything the tests apply (so they stick and
/// joint 1 sees its own diagonal inertia).
fn twin_with(desc: &RobotDescription, edit: impl FnOnce(&mut TwinParams)) -> (Twin, Vec<f64>) {
    let q0 = desc.posture("b").unwrap().to_vec();
    let mut p = TwinParams::from_description(desc).frictionless();
    p.gravity_z = 0.0;
    for j in &mut p.joints[1..] {
        j.coulomb_friction = 1e3;
        j.breakaway_friction = 1e3;
    }
    edit(&mut p);
    (Twin::new(desc, p, &q0).unwrap(), q0)
}

/// The current that gives link torque `tau` (N m) at joint 1.
fn current_1(desc: &RobotDescription, tau: f64) -> f64 {
    let m = &desc.joints[0].motor;
    tau / (m.gear_ratio * m.torque_constant)
}

/// Joint 1's link inertia at `q`, without and with the rotor (kg m²), from the nominal model.
fn inertia_1(desc: &RobotDescription, q: &[f64]) -> (f64, f64) {
    let model = NominalModel::new(desc).unwrap();
    let d = model.mass_matrix_diagonal(q)[0];
    (d - model.armature(0), d)
}

#[test]
fn the_delay_is_exactly_d_ticks_from_a_current_step_to_the_first_acceleration() {
    let desc = load();
    for d in [0usize, 1, 3] {
        let (mut twin, _) = twin_with(&desc, |p| {
            p.actuator = ActuatorParams {
                delay_ticks: d,
                amplifier_bandwidth_hz: None,
            }
        });
        let n = twin.dof();
        let step_at = 5;
        let mut first_motion = None;
        for k in 0..20 {
            let mut i = vec![0.0; n];
            if k >= step_at {
                i[0] = current_1(&desc, 10.0);
            }
            twin.set_currents(&i);
            twin.step();
            // Step k integrates the interval (t_k, t_k+1]: motion after it means the current of
            // that interval was non-zero.
            if first_motion.is_none() && twin.state().velocity[0] != 0.0 {
                first_motion = Some(k);
            }
        }
        assert_eq!(
            first_motion,
            Some(step_at + d),
            "delay {d}: the first acceleration must come {d} ticks after the step"
        );
    }
}

#[test]
fn the_amplifier_is_a_first_order_lag_of_its_bandwidth() {
    let ts = 1e-4;
    let f = 2000.0;
    let w = std::f64::consts::TAU * f;
    let mut lag = AmplifierLag::new(f, ts);
    // The mean current of each step is the exact integral of 1 − e^(−ωt) over the step, and the
    // current at the step's end is 1 − e^(−ωt).
    let mut charge = 0.0;
    for k in 0..40 {
        let mean = lag.step(1.0);
        charge += mean * ts;
        let t = (k + 1) as f64 * ts;
        let exact_end = 1.0 - (-w * t).exp();
        let exact_charge = t - (1.0 - (-w * t).exp()) / w;
        assert!((lag.current() - exact_end).abs() < 1e-12, "end of step {k}");
        assert!(
            (charge - exact_charge).abs() < 1e-15,
            "charge after step {k}"
        );
    }
    // One time constant: 63.2 %.
    let tau = 1.0 / w;
    let mut lag = AmplifierLag::new(f, tau / 100.0);
    for _ in 0..100 {
        lag.step(1.0);
    }
    assert!((lag.current() - (1.0 - (-1.0f64).exp())).abs() < 1e-9);
    // Through the actuator: the saturation comes after the lag.
    let motor = Motor {
        gear_ratio: 100.0,
        torque_constant: 0.1,
        current_limit: 0.5,
    };
    let mut a = Actuator::new(
        motor,
        &ActuatorParams {
            delay_ticks: 0,
            amplifier_bandwidth_hz: Some(f),
        },
        ts,
    );
    let first = a.step(0.8);
    assert!(
        first > 0.0 && first < 0.5,
        "the lag's first step is below the limit: {first}"
    );
    let later: Vec<f64> = (0..50).map(|_| a.step(0.8)).collect();
    assert_eq!(
        *later.last().unwrap(),
        0.5,
        "then it saturates at the limit"
    );
}

#[test]
fn breakaway_before_sliding_then_coulomb() {
    let desc = load();
    let (fc, fs, vs) = (1.5, 1.95, 0.02);
    let (mut twin, q0) = twin_with(&desc, |p| {
        p.joints[0].coulomb_friction = fc;
        p.joints[0].breakaway_friction = fs;
        p.joints[0].stribeck_velocity = vs;
    });
    let n = twin.dof();
    let (_, j1) = inertia_1(&desc, &q0);
    // A slow ramp, 5 N m/s: the joint holds still to within one step's ramp of Fs.
    let rate = 5.0;
    let ts = twin.params().ts;
    let mut breakaway = None;
    let mut k = 0u64;
    while breakaway.is_none() && k < 100_000 {
        let tau = rate * k as f64 * ts;
        let mut i = vec![0.0; n];
        i[0] = current_1(&desc, tau);
        twin.set_currents(&i);
        twin.step();
        if twin.state().velocity[0].abs() > 1e-9 {
            breakaway = Some(tau);
        }
        k += 1;
    }
    let tau_b = breakaway.expect("the joint breaks away");
    assert!(
        (tau_b - fs).abs() < 0.01 * fs,
        "breaks away at {tau_b:.4} N m, expected the breakaway torque {fs} (Coulomb {fc})"
    );
    // Push on just above Fs until the joint slides at 5 vs, then hold a torque between Fc and
    // Fs: it keeps sliding and speeding up, because sliding friction has dropped to Fc (the same
    // torque could not have started it).
    let mut steps = 0;
    while twin.state().velocity[0] < 5.0 * vs {
        let mut i = vec![0.0; n];
        i[0] = current_1(&desc, 1.02 * fs);
        twin.set_currents(&i);
        twin.step();
        steps += 1;
        assert!(steps < 100_000, "the joint slides");
    }
    let tau = 0.5 * (fc + fs);
    let mut v = Vec::new();
    for _ in 0..20_000 {
        let mut i = vec![0.0; n];
        i[0] = current_1(&desc, tau);
        twin.set_currents(&i);
        twin.step();
        v.push(twin.state().velocity[0]);
    }
    // Fast against vs after 2 s: measure the friction from J·a = τ − F over the last second.
    let v_end = *v.last().unwrap();
    assert!(v_end > 20.0 * vs, "still sliding: {v_end} rad/s");
    let a = (v[19_999] - v[9_999]) / (10_000.0 * ts);
    let friction = tau - j1 * a;
    assert!(
        (friction - fc).abs() < 0.02 * fc,
        "sliding friction {friction:.4} N m, expected Coulomb {fc}"
    );
}

#[test]
fn a_flexible_gear_oscillates_at_the_two_inertia_frequency_and_the_encoder_reads_the_rotor() {
    let desc = load();
    let k = 25_000.0;
    let (mut twin, q0) = twin_with(&desc, |p| {
        p.joints[0].flex = Some(FlexParams {
            stiffness: k,
            damping: 0.0,
        })
    });
    let n = twin.dof();
    let (jl, _) = inertia_1(&desc, &q0);
    let jm = twin.params().joints[0].armature;
    let expected = (k * (1.0 / jm + 1.0 / jl)).sqrt();
    // A short torque pulse on the rotor, then free motion: the deflection θ_m − θ_l rings at
    // the free pair's frequency.
    let ts = twin.params().ts;
    let mut crossings = Vec::new();
    let mut prev = 0.0;
    let mut p0 = 0.0;
    for step in 0..20_000 {
        let mut i = vec![0.0; n];
        if step < 3 {
            i[0] = current_1(&desc, 50.0);
        }
        twin.set_currents(&i);
        twin.step();
        let st = twin.state();
        // Free of torque after the pulse, the pair keeps its angular momentum: the link meets
        // exactly what the rotor feels (no drag to ground).
        let rotor_v = twin.flexible_joints()[0].unwrap().velocity;
        let momentum = jm * rotor_v + jl * st.velocity[0];
        if step == 3 {
            p0 = momentum;
        } else if step > 3 {
            assert!(
                (momentum - p0).abs() < 1e-6 * p0.abs(),
                "step {step}: momentum {momentum} against {p0} after the pulse"
            );
        }
        let x = st.rotor_position[0] - st.position[0];
        if step > 10 && prev < 0.0 && x >= 0.0 {
            // Linear interpolation of the upward zero crossing.
            crossings.push((step as f64 + prev / (prev - x)) * ts);
        }
        prev = x;
        // The encoder reads the rotor, not the link.
        let enc = twin.encoders()[0];
        assert!((twin.measured_positions()[0] - st.rotor_position[0]).abs() <= enc.resolution);
    }
    assert!(crossings.len() > 20, "{} crossings", crossings.len());
    let period = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
    let measured = std::f64::consts::TAU / period;
    assert!(
        (measured - expected).abs() < 0.01 * expected,
        "ω = {measured:.2} rad/s, expected √(k (1/J_m + 1/J_l)) = {expected:.2} (J_m {jm}, J_l {jl:.4})"
    );
    // The rotor carries the armature: the rigid armature is not also on the link.
    let st = twin.state();
    assert!((st.rotor_position[0] - st.position[0]).abs() > 0.0);
}

#[test]
fn a_truncating_encoder_floors_from_its_zero_in_both_directions() {
    let e = Encoder::new(1000, 1.0).with_quantization(Quantization::Truncate, 0.3);
    let r = e.resolution;
    assert_eq!(e.measure(0.3), 0.3);
    assert_eq!(e.measure(0.3 + 0.99 * r), 0.3, "not yet a count");
    assert!((e.measure(0.3 + 1.01 * r) - (0.3 + r)).abs() < 1e-15);
    assert!(
        (e.measure(0.3 - 0.01 * r) - (0.3 - r)).abs() < 1e-15,
        "below zero: the count below"
    );
    // The mean error over a sweep is half a count, against the angle; a rounding encoder's is 0.
    let nearest = Encoder::new(1000, 1.0);
    let (mut mt, mut mn) = (0.0, 0.0);
    let m = 10_000;
    for i in 0..m {
        let x = 0.3 + 7.0 * r * i as f64 / m as f64;
        mt += e.measure(x) - x;
        mn += nearest.measure(x) - x;
    }
    assert!((mt / m as f64 + 0.5 * r).abs() < 0.01 * r);
    assert!((mn / m as f64).abs() < 0.01 * r);
}
