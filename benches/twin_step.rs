//! One `Twin::step` of the six-axis arm with its colliders (issue 2, "Speed"): target at most
//! 12 µs per step on the 2-core development machine.
//!
//! The arm holds the posture (b) against gravity with constant currents and moves slowly under a
//! small extra torque, so friction, the multibody solve and the colliders' broad phase all run
//! as they do in a scenario (no controller: that is `benches/control_tick.rs`).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use patwin::robot::{NominalModel, RobotDescription};
use patwin::twin::{Twin, TwinParams};

/// The shipped arm at posture (b) and the currents that hold it against gravity, plus
/// `extra` times each joint's Coulomb friction (alternating in sign).
fn arm(extra: f64) -> (RobotDescription, Vec<f64>, Vec<f64>) {
    let desc = RobotDescription::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"),
    )
    .expect("the shipped URDF loads");
    let q0 = desc.posture("b").expect("posture b").to_vec();
    let model = NominalModel::new(&desc).unwrap();
    let currents: Vec<f64> = model
        .gravity_torques(&q0)
        .iter()
        .zip(&desc.joints)
        .enumerate()
        .map(|(i, (g, j))| {
            let push = if i % 2 == 0 { extra } else { -extra } * j.coulomb_friction;
            (g + push) / (j.motor.gear_ratio * j.motor.torque_constant)
        })
        .collect();
    (desc, q0, currents)
}

fn twin_step(c: &mut Criterion) {
    let (desc, q0, currents) = arm(0.5);
    let n_colliders: usize = {
        let t = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
        t.handles().colliders.iter().map(Vec::len).sum()
    };
    c.bench_function(
        &format!("twin_step (6 joints, {n_colliders} colliders, 1 solver iteration)"),
        |b| {
            let mut twin = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
            let mut k = 0u64;
            b.iter(|| {
                // Start again every 5 s of simulated time so the arm never drifts far.
                k += 1;
                if k.is_multiple_of(50_000) {
                    twin = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
                }
                twin.set_currents(black_box(&currents));
                twin.step();
                black_box(twin.state().position[0])
            })
        },
    );
}

/// The floor rapier (the vendored, patched 0.36.1) sets for this arm: the same six-joint
/// multibody with no colliders, no friction and no joint limits (the mass-matrix rebuild,
/// forward kinematics and solver set-up that every step pays). Not a configuration patwin runs;
/// it says how much of `twin_step` is the twin's own choices (colliders, friction, limits).
fn rapier_floor(c: &mut Criterion) {
    let (mut desc, q0, currents) = arm(0.0);
    // No collision shapes, and limits no posture comes near (the twin keeps a limit's
    // constraint off away from it).
    for link in &mut desc.links {
        link.collisions.clear();
    }
    for j in &mut desc.joints {
        (j.lower, j.upper) = (-1e3, 1e3);
    }
    let bare = || {
        Twin::new(
            &desc,
            TwinParams::from_description(&desc).frictionless(),
            &q0,
        )
        .unwrap()
    };
    c.bench_function(
        "rapier floor (same multibody, no colliders, friction or limits)",
        |b| {
            let mut twin = bare();
            let mut k = 0u64;
            b.iter(|| {
                k += 1;
                if k.is_multiple_of(50_000) {
                    twin = bare();
                }
                twin.set_currents(black_box(&currents));
                twin.step();
                black_box(twin.state().position[0])
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = twin_step, rapier_floor
}
criterion_main!(benches);
