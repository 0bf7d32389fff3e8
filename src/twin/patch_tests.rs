//! Behaviour of the vendored rapier patch (vendor/rapier3d-f64/PATCHED.md) that only the raw
//! physics world can show: these tests change the multibody behind the twin's back, which the
//! public API does not allow ([`Twin::world_mut`] is crate-private).

use std::path::Path;

use super::{Twin, TwinParams};
use crate::robot::{NominalModel, RobotDescription};

fn load() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

/// Holds the arm for `steps` steps with the nominal gravity torques of its true posture.
fn hold(twin: &mut Twin, desc: &RobotDescription, model: &NominalModel, steps: usize) {
    for _ in 0..steps {
        let tau = model.gravity_torques(&twin.state().position);
        twin.set_currents(&currents(desc, &tau));
        twin.step();
    }
}

/// Currents I = τ/(Gr·Kt) that make the link torques `tau` (the robot files' motor data).
fn currents(desc: &RobotDescription, tau: &[f64]) -> Vec<f64> {
    desc.joints
        .iter()
        .zip(tau)
        .map(|(j, &t)| t / (j.motor.gear_ratio * j.motor.torque_constant))
        .collect()
}

/// Joint coordinates changed straight in rapier between two steps (without running forward
/// kinematics) take effect in the very next step: rapier's start-of-step kinematics must see
/// the change. Held from then on with the gravity torques of the new posture, the arm stays as
/// still as in `gravity_torques_hold_every_posture` (tests/twin_physics.rs); one step of
/// dynamics at the old posture would kick it by far more (9e-4 rad without the patch's pass).
#[test]
fn coordinates_set_between_steps_take_effect_at_once() {
    let desc = load();
    let model = NominalModel::new(&desc).unwrap();
    let q0 = desc.posture("c").unwrap().to_vec();
    let params = TwinParams::from_description(&desc).frictionless();
    let mut twin = Twin::new(&desc, params, &q0).unwrap();
    hold(&mut twin, &desc, &model, 100);

    let arm = twin.handles().clone();
    let mb = twin
        .world_mut()
        .multibody_joints
        .get_multibody_mut(arm.multibody)
        .unwrap();
    let mut disp = vec![0.0; mb.ndofs()];
    disp[arm.dofs[1]] = 0.4;
    disp[arm.dofs[2]] = -0.4;
    mb.apply_displacements(&disp);
    let mut q1 = twin.state().position.clone();
    q1[1] += 0.4;
    q1[2] -= 0.4;

    twin.set_currents(&currents(&desc, &model.gravity_torques(&q1)));
    twin.step();
    hold(&mut twin, &desc, &model, 2_000);
    let drift = twin
        .state()
        .position
        .iter()
        .zip(&q1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        drift < 1e-6,
        "drift {drift} rad after the coordinates changed"
    );
}
