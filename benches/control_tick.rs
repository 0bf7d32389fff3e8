//! One 10 kHz control tick for six joints (PASF on velocity, force and angle, DOB, RTOB,
//! law): target <= 1.5 µs per tick, no allocation per tick.

use criterion::{Criterion, criterion_group, criterion_main};
// The joint the control tests use (Table III's joint 2, the paper's PASF).
#[path = "../tests/control_common/mod.rs"]
mod common;

use common::joint_params;
use patwin::control::{Commands, ControlType, JointControl, JointInput};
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

criterion_group! {
    name = benches;
    // Criterion's plots need fonts that this build's plotters does not carry.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
