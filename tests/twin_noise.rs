//! Sensor noise (the realism block's `seed`, `encoder_noise`, `current_noise`) measured from
//! the twin's truth:
//!
//! - the encoder's: the recorded encoder angle (`/pa` `position`) minus the true angle at the
//!   same instant (`/truth` `position`), in counts, has mean 0 and the standard deviation
//!   √(σ² + 1/12) of the noise digitized by a rounding encoder (the 1/12 count² is the
//!   rounding's, what a noiseless run measures); band-limited, its autocorrelation is the
//!   first-order filter's e^(−2π f_c τ);
//! - the current sensor's: the drive's current minus the controller's reference is the
//!   negated noise (an ideal current source), and behind the amplifier's lag it is the noise
//!   through the lag (it enters before it: the loop regulates the sensed current);
//! - one stream per sensor per joint, bit-identical runs for a seed, different for another.
//!
//! Tolerances are 5 standard errors of each estimate for the run's sample count (the
//! standard deviation's 1/√(2N), Bartlett's variance of a first-order process's
//! autocorrelation).

mod common;

use std::path::{Path, PathBuf};

use common::*;
use patwin::scenario::{CurrentNoiseSpec, EncoderNoiseSpec, PerJoint, Profile, RealismSpec, Setup};
use patwin::sim::{RunOptions, Sim};

/// The `position` experiment (joints 1-3) under the ideal profile (rigid gears: the encoder
/// reads the link) with the realism block `edit` made to it, `duration` s long.
fn position_setup(duration: f64, edit: impl FnOnce(&mut RealismSpec)) -> Setup {
    let mut s = load("position");
    s.realism = RealismSpec::profile(Profile::Ideal);
    edit(&mut s.realism);
    Setup::build(s, &scenario_path("position"), Some(duration)).expect("the scenario builds")
}

fn encoder_noise(level: f64, cutoff_hz: Option<f64>) -> impl FnOnce(&mut RealismSpec) {
    move |r| {
        r.encoder_noise = Some(EncoderNoiseSpec {
            level_counts: Some(PerJoint::All(level)),
            cutoff_hz,
        })
    }
}

/// Runs `setup` recorded to `dir/name.mcap`; per controlled joint, the recorded encoder angle
/// minus the true angle at every tick, in counts of that joint's encoder.
fn sensed_minus_true(setup: Setup, dir: &Path, name: &str) -> Vec<Vec<f64>> {
    let resolution: Vec<f64> = (setup.controlled().iter())
        .map(|&j| setup.twin().encoders()[j].resolution)
        .collect();
    let ticks = (setup.duration_s() / setup.scenario().ts_s).round() as usize;
    let out = dir.join(format!("{name}.mcap"));
    let mut sim = Sim::new(setup, RunOptions::recording(&out));
    sim.run();
    drop(sim.finish());
    let rec = patwin::record::read::read_recording(&out, &["/pa", "/truth"]).unwrap();
    let sensed = rec.table("/pa").unwrap().column("position").unwrap();
    let truth = rec.table("/truth").unwrap().column("position").unwrap();
    assert_eq!(sensed.rows(), ticks, "every tick recorded");
    assert_eq!(truth.rows(), ticks);
    (0..resolution.len())
        .map(|j| {
            sensed
                .element(j)
                .zip(truth.element(j))
                .map(|(s, t)| (s - t) / resolution[j])
                .collect()
        })
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn std(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

/// The sample autocorrelation coefficient at `lag`.
fn autocorrelation(x: &[f64], lag: usize) -> f64 {
    let m = mean(x);
    let c = |k: usize| {
        x.iter()
            .zip(&x[k..])
            .map(|(a, b)| (a - m) * (b - m))
            .sum::<f64>()
            / x.len() as f64
    };
    c(lag) / c(0)
}

/// Asserts mean 0 and standard deviation `expected` (counts) of each joint's `d`, within 5
/// standard errors for its sample count, and returns the standard deviations.
fn assert_white(d: &[Vec<f64>], expected: f64, what: &str) -> Vec<f64> {
    d.iter()
        .enumerate()
        .map(|(j, x)| {
            let n = x.len() as f64;
            let (m, s) = (mean(x), std(x));
            assert!(
                m.abs() < 5.0 * expected / n.sqrt(),
                "{what}, joint {j}: mean {m} counts (σ {expected}, {n} samples)"
            );
            let tol = 5.0 / (2.0 * n).sqrt();
            assert!(
                (s / expected - 1.0).abs() < tol,
                "{what}, joint {j}: standard deviation {s} counts, expected {expected} within {:.2} %",
                tol * 100.0
            );
            // White: no correlation from one sample to the next.
            let r1 = autocorrelation(x, 1);
            assert!(r1.abs() < 5.0 / n.sqrt(), "{what}, joint {j}: lag-1 {r1}");
            s
        })
        .collect()
}

fn dir(tag: &str) -> PathBuf {
    temp_dir(&format!("noise-{tag}"))
}

#[test]
fn the_encoder_noise_read_from_the_recording_has_mean_zero_and_the_configured_deviation() {
    let dir = dir("white");
    // Without noise the difference is the rounding's alone: uniform over a count, 1/√12.
    let none = sensed_minus_true(position_setup(2.0, |_| ()), &dir, "none");
    assert_white(&none, (1.0f64 / 12.0).sqrt(), "noiseless");
    // σ = 0.5 count (the realistic level), rounded: √(σ² + 1/12) = 0.577 counts, 15 % above
    // the noise alone and 2x the rounding alone (a dithered quantizer: at σ ≥ 0.5 count the
    // rounding error is independent of the noise to within e^(−2π²σ²) = 0.7 %).
    for sigma in [0.5, 3.0] {
        let d = sensed_minus_true(
            position_setup(2.0, encoder_noise(sigma, None)),
            &dir,
            &format!("white-{sigma}"),
        );
        let s = assert_white(&d, (sigma * sigma + 1.0 / 12.0).sqrt(), "white");
        println!("σ = {sigma} counts: measured {s:?} counts, 20000 samples per joint");
    }
}

#[test]
fn band_limited_encoder_noise_has_the_first_order_filters_autocorrelation() {
    let dir = dir("band");
    let (sigma, fc, ts) = (5.0, 100.0, 1e-4);
    let d = sensed_minus_true(
        position_setup(2.0, encoder_noise(sigma, Some(fc))),
        &dir,
        "band",
    );
    let a = (-std::f64::consts::TAU * fc * ts).exp();
    // The rounding adds its white 1/12 count² to the variance (0.3 % at σ = 5 counts).
    let var = sigma * sigma + 1.0 / 12.0;
    let share = sigma * sigma / var;
    for (j, x) in d.iter().enumerate() {
        let n = x.len() as f64;
        // The standard deviation of a first-order process: its variance's relative standard
        // error is √(2 (1 + a²)/(N (1 − a²))).
        let s = std(x);
        let tol = 5.0 * 0.5 * (2.0 * (1.0 + a * a) / (n * (1.0 - a * a))).sqrt();
        assert!(
            (s / var.sqrt() - 1.0).abs() < tol,
            "joint {j}: standard deviation {s} counts, expected {} within {:.1} %",
            var.sqrt(),
            tol * 100.0
        );
        let m = mean(x);
        // The mean's standard error: σ √((1 + a)/(N (1 − a))).
        assert!(m.abs() < 5.0 * sigma * ((1.0 + a) / (n * (1.0 - a))).sqrt());
        // Lags 1, one time constant 1/(2π f_c) = 1.59 ms (16 ticks) and three.
        for lag in [1usize, 16, 48] {
            let expected = share * a.powi(lag as i32);
            let k = lag as f64;
            let a2k = a.powf(2.0 * k);
            let bartlett = ((1.0 + a * a) * (1.0 - a2k) / (1.0 - a * a) - 2.0 * k * a2k) / n;
            let r = autocorrelation(x, lag);
            assert!(
                (r - expected).abs() < 5.0 * bartlett.sqrt(),
                "joint {j}, lag {lag}: autocorrelation {r}, expected {expected} ± {}",
                5.0 * bartlett.sqrt()
            );
        }
        // The cutoff the lag-1 coefficient gives back, −ln(ρ₁/share)/(2π ts).
        let fc_est = -(autocorrelation(x, 1) / share).ln() / (std::f64::consts::TAU * ts);
        println!("joint {j}: σ {s:.4} counts, cutoff from lag 1 {fc_est:.1} Hz (set {fc} Hz)");
    }
}

/// A run of `position` stepped by its own controller under the block `realism`: per tick of
/// `ticks` after the first 0.1 s (the start's transient saturates joint 1 for a tick), the
/// controller's current reference and the drive's current of joint 1.
fn currents(realism: RealismSpec, ticks: usize) -> (Vec<f64>, Vec<f64>) {
    let mut s = load("position");
    s.realism = realism;
    let setup = Setup::build(s, &scenario_path("position"), Some(2.2)).unwrap();
    let mut sim = Sim::new(setup, RunOptions::default());
    let (mut reference, mut drive) = (Vec::new(), Vec::new());
    assert_eq!(sim.step_n(1000), 1000);
    for _ in 0..ticks {
        assert!(sim.step());
        reference.push(sim.sensed().currents[0]);
        drive.push(sim.truth().current[0]);
    }
    (reference, drive)
}

fn current_noise(level_a: f64, cutoff_hz: Option<f64>) -> Option<CurrentNoiseSpec> {
    Some(CurrentNoiseSpec {
        level_a: Some(PerJoint::All(level_a)),
        cutoff_hz,
    })
}

#[test]
fn the_current_sensor_noise_reaches_the_motor_through_the_current_loop() {
    let sigma = 0.01; // A, 0.8 % of joint 1's 1.2 A
    let ticks = 20_000;
    // An ideal current source regulates the sensed current I + n to the reference exactly:
    // I = i_ref − n.
    let (reference, drive) = currents(
        RealismSpec {
            current_noise: current_noise(sigma, None),
            ..RealismSpec::profile(Profile::Ideal)
        },
        ticks,
    );
    // Joint 1's limit is 1.2 A: nothing near it.
    assert!(reference.iter().all(|i| i.abs() < 1.0), "no saturation");
    let n: Vec<f64> = reference.iter().zip(&drive).map(|(r, i)| r - i).collect();
    let s = assert_white(std::slice::from_ref(&n), sigma, "current, ideal source")[0];
    println!("ideal source: σ {s:.6} A (set {sigma} A)");

    // Behind the realistic 2 kHz amplifier (one tick of delay): I is the lag's mean over a
    // step of its response to i_ref[k−1] − n[k]. For white n the deviation's variance is
    // σ²·((1 − m)² + m²(1 − d)/(1 + d)), d = e^(−ωa ts), m = (1 − d)/(ωa ts): 0.37 σ² at
    // 2 kHz (a standard deviation of 0.605 σ). The noiseless current comes from the same
    // references through the same lag.
    let (reference, drive) = currents(
        RealismSpec {
            current_noise: current_noise(sigma, None),
            ..RealismSpec::profile(Profile::Realistic)
        },
        ticks,
    );
    let mut lag = patwin::twin::AmplifierLag::new(2000.0, 1e-4);
    let mut prev = 0.0;
    let deviation: Vec<f64> = reference
        .iter()
        .zip(&drive)
        .map(|(&r, &i)| {
            let clean = lag.step(prev);
            prev = r;
            i - clean
        })
        .collect();
    let wa_ts = std::f64::consts::TAU * 2000.0 * 1e-4;
    let d = (-wa_ts).exp();
    let m = (1.0 - d) / wa_ts;
    let gain = ((1.0 - m).powi(2) + m * m * (1.0 - d) / (1.0 + d)).sqrt();
    let expected = sigma * gain;
    let x = &deviation;
    let got = std(x);
    // Filtered, so correlated: the tolerance of a first-order process of pole d (wider).
    let tol = 5.0 * 0.5 * (2.0 * (1.0 + d * d) / (ticks as f64 * (1.0 - d * d))).sqrt();
    assert!(
        (got / expected - 1.0).abs() < tol,
        "behind the lag: σ {got} A, expected {expected} A (gain {gain:.3}) within {:.1} %",
        tol * 100.0
    );
    assert!(mean(x).abs() < 5.0 * sigma / (ticks as f64).sqrt());
    // Added after the lag instead, the deviation would be σ itself (1.65x).
    assert!(got < 0.8 * sigma, "{got}");
    println!("2 kHz amplifier: σ {got:.6} A, predicted {expected:.6} A");
}

#[test]
fn a_seed_gives_bit_identical_runs_and_another_seed_a_different_one() {
    let dir = dir("seed");
    let noisy = |seed: u64| {
        move |r: &mut RealismSpec| {
            *r = RealismSpec {
                seed: Some(seed),
                ..RealismSpec::profile(Profile::Realistic)
            }
        }
    };
    let run = |seed: u64, name: &str| {
        let out = dir.join(format!("{name}.mcap"));
        let mut sim = Sim::new(
            position_setup(0.3, noisy(seed)),
            RunOptions::recording(&out),
        );
        sim.run();
        let mut summary = sim.finish();
        summary.wall_seconds = 0.0;
        summary.realtime_factor = 0.0;
        summary.recording.as_mut().unwrap().path = Default::default();
        (
            std::fs::read(&out).unwrap(),
            serde_json::to_string(&summary).unwrap(),
        )
    };
    let a = run(7, "a");
    let b = run(7, "b");
    assert!(a.0 == b.0, "the same seed: the recordings differ");
    assert_eq!(a.1, b.1);
    let c = run(8, "c");
    assert!(a.0 != c.0, "another seed: the same recording");
    // A seed alone draws nothing: the ideal profile with a seed is the ideal profile.
    let quiet = |seed: Option<u64>| {
        let mut sim = Sim::new(
            position_setup(0.3, move |r| r.seed = seed),
            RunOptions::default(),
        );
        sim.run();
        let mut s = sim.finish();
        s.wall_seconds = 0.0;
        s.realtime_factor = 0.0;
        serde_json::to_string(&s).unwrap()
    };
    assert_eq!(quiet(None), quiet(Some(99)));
}

#[test]
fn each_joints_noise_is_its_own_stream() {
    use patwin::robot::RobotDescription;
    use patwin::twin::{NoiseParams, Twin, TwinParams};
    let desc = RobotDescription::load(repo_root().join("robot/motoman_yr_upj3.urdf")).unwrap();
    let q0 = desc.posture("b").unwrap().to_vec();
    // At rest (no gravity, no current): what joint 3's encoder reads over 200 ticks.
    let joint_3 = |noisy: &[usize]| {
        let mut p = TwinParams::from_description(&desc);
        p.gravity_z = 0.0;
        p.noise_seed = 3;
        let noise = Some(NoiseParams {
            level: 2.0,
            cutoff_hz: None,
        });
        for &j in noisy {
            p.joints[j].encoder_noise = noise;
        }
        let mut twin = Twin::new(&desc, p, &q0).unwrap();
        let mut read = Vec::new();
        for _ in 0..200 {
            twin.set_currents(&[0.0; 6]);
            twin.step();
            read.push(twin.measured_positions()[2]);
        }
        read
    };
    let alone = joint_3(&[2]);
    assert_eq!(alone, joint_3(&[0, 1, 2, 3, 4, 5]));
    assert_eq!(alone, joint_3(&[2, 5]));
    // And it is noise: not the rounded rest angle every tick.
    assert!(alone.windows(2).any(|w| w[0] != w[1]));
}

#[test]
fn the_realistic_profile_has_the_documented_levels_and_the_ideal_none() {
    let real = Setup::from_file(&scenario_path("pvaf"), Some(0.01)).unwrap();
    for (p, d) in real
        .twin()
        .params()
        .joints
        .iter()
        .zip(&real.description().joints)
    {
        let e = p.encoder_noise.expect("realistic encoders are noisy");
        assert_eq!((e.level, e.cutoff_hz), (0.5, None));
        let c = p
            .current_noise
            .expect("realistic current sensors are noisy");
        // 0.2 % of the drive's full scale, its current limit (joint 1: 2.4 mA of 1.2 A).
        assert!((c.level - 0.002 * d.motor.current_limit).abs() < 1e-15);
        assert_eq!(c.cutoff_hz, None);
    }
    assert_eq!(real.twin().params().noise_seed, 0);
    let ideal =
        Setup::from_file_as(&scenario_path("pvaf"), Some(0.01), Some(Profile::Ideal)).unwrap();
    assert!(
        ideal
            .twin()
            .params()
            .joints
            .iter()
            .all(|j| j.encoder_noise.is_none() && j.current_noise.is_none())
    );
}
