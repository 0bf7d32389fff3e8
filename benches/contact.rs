//! The compliant contact's cost per 10 kHz tick (issue 21): target at most 1 µs for the contact
//! law over the arm's link shapes against one fingertip.
//!
//! PVAI's fingertip pressing the forearm (scenarios/pvai.json, its touch moved to 0.05 s; the
//! arm without gravity holds its posture). Measured at that state, with nothing stepping:
//! - `contact law`: [`compliant::contacts_of`], the pass that turns the narrow phase's tracked
//!   points into forces (every pair of the fingertip's collider), and the same for one body
//!   paired with every shape of the arm;
//! - `nearest`: [`compliant::nearest_of`], the closest point that power and force limiting
//!   reads;
//! - `environment`: the environment's whole share of a tick (`before_step` and `after_step`:
//!   the contact law, the forces on both bodies, the sensors, power and force limiting and the
//!   monitor), without the engine's step.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use patwin::contact::{Environment, compliant};
use patwin::robot::RobotDescription;
use patwin::twin::{Twin, TwinParams};
use rapier3d_f64::prelude::*;

/// The twin at posture (b) without gravity and PVAI's fingertip pressing the forearm.
fn pressing() -> (Twin, Environment) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let desc = RobotDescription::load(root.join("robot/motoman_yr_upj3.urdf")).unwrap();
    let scenario = patwin::scenario::load(&root.join("scenarios/pvai.json")).unwrap();
    let mut op = scenario.operator.unwrap();
    op.touch.as_mut().unwrap().touch_time_s = 0.05;
    let mut params = TwinParams::from_description(&desc);
    params.gravity_z = 0.0;
    let mut twin = Twin::new(&desc, params, desc.posture("b").unwrap()).unwrap();
    let mut env = Environment::build(&mut twin, &desc, None, Some(op), Default::default()).unwrap();
    for _ in 0..3_000 {
        env.before_step(&mut twin, Vector3::zeros());
        twin.step();
        env.after_step(&mut twin);
    }
    assert!(env.forces().operator_n > 5.0, "the fingertip presses");
    (twin, env)
}

fn bench(c: &mut Criterion) {
    let (mut twin, mut env) = pressing();
    let op = env.operator().unwrap();
    let finger = op.palm_collider().unwrap();
    let (law, mass) = (op.skin(), op.mass_kg());
    let world = twin.world();
    let pairs = world.narrow_phase.contact_pairs_with(finger).count();
    let arm_shapes: usize = twin.handles().colliders.iter().map(Vec::len).sum();
    let mut out = Vec::with_capacity(8);
    c.bench_function(
        &format!(
            "contact law: fingertip on the forearm ({pairs} of {arm_shapes} arm shapes paired)"
        ),
        |b| {
            b.iter(|| {
                out.clear();
                compliant::contacts_of(world, black_box(finger), &law, mass, &mut out);
                black_box(out.len())
            })
        },
    );
    // Every arm shape paired: a second, 0.4 m ball of the hand's groups through the whole arm,
    // one step for the narrow phase to pair it with all of them (no fingertip reaches that
    // many; this is the law's cost per tick for seven pairs against one body).
    let (mut all_twin, all_env) = pressing();
    let ball = {
        let tool = all_twin.link_pose(3).translation.vector;
        let (_, colliders) = all_twin.insert_body(
            RigidBodyBuilder::fixed().translation(patwin::twin::convert::vector(&(tool * 0.5))),
            [ColliderBuilder::ball(0.4)
                .density(0.0)
                .collision_groups(patwin::contact::groups::hand(true))
                .solver_groups(InteractionGroups::none())
                .build()],
        );
        colliders[0]
    };
    all_twin.step();
    let all_world = all_twin.world();
    let all_pairs = all_world.narrow_phase.contact_pairs_with(ball).count();
    let mut all_out = Vec::with_capacity(8);
    compliant::contacts_of(all_world, ball, &law, mass, &mut all_out);
    let touching = all_out.len();
    let points: usize = all_world
        .narrow_phase
        .contact_pairs_with(ball)
        .map(|p| p.manifolds().iter().map(|m| m.points.len()).sum::<usize>())
        .sum();
    let finger_points: usize = world
        .narrow_phase
        .contact_pairs_with(finger)
        .map(|p| p.manifolds().iter().map(|m| m.points.len()).sum::<usize>())
        .sum();
    eprintln!("tracked points: {points} for the ball, {finger_points} for the fingertip");
    c.bench_function(
        &format!(
            "contact law: one body against {touching} of {arm_shapes} arm shapes ({all_pairs} pairs)"
        ),
        |b| {
            b.iter(|| {
                all_out.clear();
                compliant::contacts_of(all_world, black_box(ball), &law, mass, &mut all_out);
                black_box(all_out.len())
            })
        },
    );
    drop(all_env);
    c.bench_function("nearest: fingertip on the forearm", |b| {
        b.iter(|| black_box(compliant::nearest_of(world, black_box(finger))))
    });
    c.bench_function("environment: before_step, pressing", |b| {
        b.iter(|| {
            env.before_step(&mut twin, Vector3::zeros());
            black_box(env.forces().operator_n)
        })
    });
    c.bench_function("environment: after_step, pressing", |b| {
        b.iter(|| {
            env.after_step(&mut twin);
            black_box(env.forces().operator_n)
        })
    });
    c.bench_function("environment: before_step + after_step, pressing", |b| {
        b.iter(|| {
            env.before_step(&mut twin, Vector3::zeros());
            env.after_step(&mut twin);
            black_box(env.forces().operator_n)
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
