//! One 10 kHz control tick for six joints (PASF on velocity, force and angle, DOB, RTOB,
//! law): target <= 1.5 µs per tick, no allocation per tick. And the same tick with the nominal
//! gravity, called directly as the loop did before the controller trait, against through
//! `Box<dyn ArmController>` ([`JointLaws`]) as the loop does now: the trait's cost.

use criterion::{Criterion, criterion_group, criterion_main};
// The joint the control tests use (Table III's joint 2, the paper's PASF).
#[path = "../tests/control_common/mod.rs"]
mod common;

use common::joint_params;
use patwin::control::{Commands, ControlType, JointControl, JointInput, JointTick};
use patwin::robot::{NominalModel, RobotDescription};
use patwin::sim::{ArmController, ArmInput, JointLaws};
use std::hint::black_box;

fn joints() -> Vec<JointControl> {
    let types = [
        ControlType::Pvai,
        ControlType::Pvai,
        ControlType::Pvai,
        ControlType::Position,
        ControlType::Position,
        ControlType::Position,
    ];
    types
        .iter()
        .map(|&control| JointControl::new(&joint_params(control)).unwrap())
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut js = joints();
    let mut n: u64 = 0;
    let mut i_prev = [0.0f64; 6];
    c.bench_function("control tick, 6 joints", |b| {
        b.iter(|| {
            n += 1;
            let t = 12.0 + n as f64 * 1e-4;
            for (k, j) in js.iter_mut().enumerate() {
                let theta = 0.01 * (t * 3.0 + k as f64).sin();
                let x = j.step(&JointInput {
                    t,
                    theta,
                    i_ref_prev: i_prev[k],
                    tau_gravity: 1.0,
                    cmd: Commands {
                        theta_p: theta,
                        ..Default::default()
                    },
                });
                i_prev[k] = black_box(x.current);
            }
        })
    });
}

/// The loop's control stage for six joints with the nominal gravity: called directly, and
/// through the trait object.
fn trait_overhead(c: &mut Criterion) {
    let desc = RobotDescription::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"),
    )
    .unwrap();
    let model = NominalModel::new(&desc).unwrap();
    let q0 = desc.posture("b").unwrap().to_vec();
    let params: Vec<_> = [ControlType::Pvai; 6].map(joint_params).to_vec();
    let commands: Vec<Commands> = q0
        .iter()
        .map(|&q| Commands {
            theta_p: q,
            ..Default::default()
        })
        .collect();
    let controlled = [0, 1, 2];
    let theta_at =
        |n: u64, k: usize| q0[k] + 0.01 * ((12.0 + n as f64 * 1e-4) * 3.0 + k as f64).sin();

    let mut direct = joints();
    let mut tau_g = vec![0.0; 6];
    let (mut theta, mut i_prev, mut n) = (vec![0.0; 6], vec![0.0; 6], 0u64);
    c.bench_function("control stage, 6 joints + gravity, direct", |b| {
        b.iter(|| {
            n += 1;
            for (k, x) in theta.iter_mut().enumerate() {
                *x = theta_at(n, k);
            }
            model.gravity_torques_into(&theta, &mut tau_g);
            for (k, j) in direct.iter_mut().enumerate() {
                let x = j.step(&JointInput {
                    t: 12.0 + n as f64 * 1e-4,
                    theta: theta[k],
                    i_ref_prev: i_prev[k],
                    tau_gravity: tau_g[k],
                    cmd: commands[k],
                });
                i_prev[k] = black_box(x.current);
            }
        })
    });

    let mut laws: Box<dyn ArmController> = Box::new(JointLaws::new(joints(), None));
    let mut ticks = vec![JointTick::measured(0.0, 0.0, ControlType::Pvai); 6];
    let (mut currents, mut n) = (vec![0.0; 6], 0u64);
    c.bench_function(
        "control stage, 6 joints + gravity, dyn ArmController",
        |b| {
            b.iter(|| {
                n += 1;
                for (k, x) in theta.iter_mut().enumerate() {
                    *x = theta_at(n, k);
                }
                i_prev.copy_from_slice(&currents);
                let input = ArmInput {
                    t: 12.0 + n as f64 * 1e-4,
                    tick: n,
                    ts: 1e-4,
                    theta: &theta,
                    i_ref_prev: &i_prev,
                    commands: &commands,
                    controlled: &controlled,
                    model: &model,
                    joints: &params,
                };
                laws.step(&input, &mut currents, &mut ticks);
                black_box(&currents);
            })
        },
    );
}

criterion_group! {
    name = benches;
    // Criterion's plots need fonts that this build's plotters does not carry.
    config = Criterion::default().without_plots();
    targets = bench, trait_overhead
}
criterion_main!(benches);
