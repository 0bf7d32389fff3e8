//! Whole-arm contact: the link colliders meet the operator's hand and the wall, and every
//! contact acts on its own link. A touch on link 3 (the U link, PVAI's and position's forearm
//! touch) gives the wrist joints 4-6 exactly zero true external torque; the touch point is where
//! the scenario puts it (`operator.link`, `operator.offset_m`); the wall meets a link other than
//! the probe; `/contact` names the link.

mod common;

use std::path::Path;

use common::*;
use nalgebra::{Point3, Vector3};
use patwin::contact::{Environment, OperatorParams, WallParams};
use patwin::robot::RobotDescription;
use patwin::twin::{Twin, TwinParams};

fn desc() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

/// The twin at `posture` without gravity (it holds its posture unpowered until pushed) and its
/// environment.
fn twin_with(
    desc: &RobotDescription,
    posture: &str,
    wall: Option<WallParams>,
    operator: Option<OperatorParams>,
) -> (Twin, Environment) {
    let mut params = TwinParams::from_description(desc);
    params.gravity_z = 0.0;
    let mut twin = Twin::new(desc, params, desc.posture(posture).unwrap()).unwrap();
    let env = Environment::build(&mut twin, desc, wall, operator, Default::default()).unwrap();
    (twin, env)
}

/// PVAI's operator (scenarios/pvai.json: a fingertip riding on the forearm, pressing it from
/// below) with its touch moved to `touch_time_s`.
fn pvai_operator(touch_time_s: f64) -> OperatorParams {
    let mut op = load("pvai").operator.expect("pvai has an operator");
    op.touch.as_mut().unwrap().touch_time_s = touch_time_s;
    op
}

fn step(twin: &mut Twin, env: &mut Environment) {
    env.before_step(twin, Vector3::zeros());
    twin.step();
    env.after_step(twin);
}

#[test]
fn a_touch_on_link_3_gives_joints_4_to_6_no_external_torque() {
    let desc = desc();
    let op = pvai_operator(0.05);
    assert_eq!(op.link, "link_3_u", "pvai presses the forearm");
    let (mut twin, mut env) = twin_with(&desc, "b", None, Some(op));
    let names = env.contact_names().to_vec();
    let (mut touching, mut max_proximal) = (0, 0.0f64);
    for _ in 0..6_000 {
        step(&mut twin, &mut env);
        let mut tau = vec![0.0; desc.dof()];
        env.add_external_joint_torques(&twin, &mut tau);
        let f = env.forces();
        if f.operator_n == 0.0 {
            assert_eq!(tau, vec![0.0; desc.dof()], "torque without contact");
            continue;
        }
        touching += 1;
        let at = f.operator_at.expect("a touch has a contact point");
        assert_eq!(names[at.link as usize], "link_3_u");
        assert_eq!(
            &tau[3..],
            &[0.0, 0.0, 0.0],
            "the wrist felt the touch on link 3"
        );
        max_proximal = max_proximal.max(tau[..3].iter().fold(0.0f64, |a, t| a.max(t.abs())));
    }
    // The fingertip arrives at 0.05 s and presses 8 mm at 2 N/mm: about 16 N, 0.1-0.6 N m on
    // joints 1-3.
    assert!(touching > 4_000, "touched for {touching} steps");
    assert!(
        max_proximal > 0.1,
        "joints 1-3 felt at most {max_proximal} N m"
    );
}

/// The real scenario, shortened: PVAI's run records its touch on link 3 in `/contact` (the
/// operator's link and contact point), and no wall contact.
#[test]
fn pvai_records_the_touch_on_link_3_in_contact() {
    let dir = temp_dir("contact-link");
    let mut s = load("pvai");
    touch_at(&mut s, 1.0);
    s.events_s = vec![[1.0, 2.0]];
    s.duration_s = 2.0;
    let out = dir.join("pvai_link3.mcap");
    let (summary, x) = run(s, "pvai", Some(out.clone()), 0);
    assert_eq!(summary.ending, patwin::sim::Ending::Completed);
    assert!(x.iter().any(|s| s.operator_n > 5.0), "no press");
    let rec = patwin::record::read::read_recording(&out, &["/contact"]).unwrap();
    let c = rec.table("/contact").unwrap();
    let force = c.column("operator_force").unwrap();
    let (link, point) = (&c.text["operator_link"], &c.columns["operator_point"]);
    let mut pressed = 0;
    for i in 0..c.len() {
        if force.values[i] > 0.0 {
            pressed += 1;
            assert_eq!(link.get(i), "link_3_u", "message {i}");
            assert!(point.row(i).iter().all(|x| x.is_finite()));
        } else {
            assert_eq!(link.get(i), "", "message {i}");
            assert!(point.row(i).iter().all(|x| x.is_nan()));
        }
        assert_eq!(c.text["wall_link"].get(i), "");
    }
    assert!(pressed > 5_000, "{pressed} messages with a press");
}

/// `operator.offset_m` is a point in the frame of `operator.link`: the fingertip's contact on
/// the forearm is there, and moving the offset 2 mm along the forearm moves the contact 2 mm
/// along it.
#[test]
fn the_offset_puts_the_contact_point_on_the_link_where_it_says() {
    let desc = desc();
    let at = |x: f64| {
        let mut op = pvai_operator(0.05);
        op.offset_m[0] = x;
        let offset = Point3::from(Vector3::from(op.offset_m));
        let (mut twin, mut env) = twin_with(&desc, "b", None, Some(op));
        for _ in 0..3_000 {
            step(&mut twin, &mut env);
        }
        let point = env.forces().operator_at.expect("pressing").point;
        // In the link's frame (the pushed arm has moved).
        (twin.link_pose(3).inverse() * point, offset)
    };
    let (a, offset_a) = at(0.047);
    let (b, offset_b) = at(0.049);
    for (p, o) in [(a, offset_a), (b, offset_b)] {
        assert!((p - o).norm() < 1e-4, "contact at {p} for offset {o}");
    }
    let shift = b - a;
    assert!(
        (shift - Vector3::new(0.002, 0.0, 0.0)).norm() < 1e-4,
        "moved by {shift}"
    );
}

/// The wall meets the link colliders before the wrist: PVAF's wall (posture (w), unloaded) and
/// the arm leaning forward on joint 2 until the U link's housing runs into the plate's edge. The
/// wall's contact is then on link_3_u and, the probe having left the plate, the wrist feels none
/// of it.
#[test]
fn the_wall_meets_a_link_collider_other_than_the_probe() {
    let desc = desc();
    let mut wall = load("pvaf").wall.expect("pvaf has a wall");
    wall.preload_n = 0.0;
    let (mut twin, mut env) = twin_with(&desc, "w", Some(wall), None);
    let names = env.contact_names().to_vec();
    let j2 = &desc.joints[1];
    let mut currents = vec![0.0; desc.dof()];
    currents[1] = 10.0 / (j2.motor.gear_ratio * j2.motor.torque_constant);
    let mut hit = None;
    for k in 0..5_000 {
        twin.set_currents(&currents);
        step(&mut twin, &mut env);
        let f = env.forces();
        if let Some(at) = f.wall_at
            && names[at.link as usize] != "tool0"
        {
            hit = Some((k, names[at.link as usize].clone(), f.wall_n));
            let mut tau = vec![0.0; desc.dof()];
            env.add_external_joint_torques(&twin, &mut tau);
            assert_eq!(&tau[3..], &[0.0, 0.0, 0.0]);
            assert!(tau[..3].iter().any(|t| t.abs() > 0.0), "{tau:?}");
            break;
        }
    }
    let (k, link, force) = hit.expect("the arm never met the wall with a link");
    eprintln!("the wall met {link} at step {k} with {force:.1} N");
    assert_eq!(link, "link_3_u");
    assert!(force > 0.0);
}

#[test]
fn a_non_finite_offset_is_refused_naming_the_field() {
    let mut s = load("pvai");
    s.operator.as_mut().unwrap().offset_m[1] = f64::NAN;
    let err = build_error(s, "pvai");
    assert!(err.contains("operator.offset_m"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// Nothing of the environment starts inside the arm: the earlier PVAI touch (a palm at the
/// tool, pushing along [0.523, 0.6, -0.606]) rested 2.7 mm inside the U link, which only the
/// probe-only contact of before let pass.
#[test]
fn a_hand_resting_inside_a_link_is_refused_naming_it() {
    let mut s = load("pvai");
    let op = s.operator.as_mut().unwrap();
    op.link = "tool0".into();
    op.offset_m = [0.0; 3];
    let t = op.touch.as_mut().unwrap();
    t.direction = [0.523, 0.6, -0.606];
    t.finger_radius_m = None;
    t.standoff_m = 0.02;
    let err = build_error(s, "pvai");
    assert!(
        err.contains("operator") && err.contains("inside link_3_u") && err.contains("2.7 mm"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// The arm, controller off and without gravity, coasting at `v` into a resting free fingertip
/// at PVAI's spot on the forearm: the peak is ISO/TS 15066's v √(μ k) with the robot's
/// effective mass m_R = 1/(uᵀ J M⁻¹ Jᵀ u) from the twin's own model, within 10 %.
#[test]
fn the_arm_moving_into_a_resting_hand_peaks_as_iso_s_two_body_model() {
    let desc = desc();
    for v in [0.1, 0.3] {
        let mut op = pvai_operator(1e6);
        let t = op.touch.as_mut().unwrap();
        t.free_flight = true;
        t.standoff_m = 0.002;
        t.follow_tool_path = false;
        let d = Vector3::from(t.direction).normalize();
        // Frictionless joints: the arm coasts at the speed it is given.
        let mut params = TwinParams::from_description(&desc);
        params.gravity_z = 0.0;
        for p in &mut params.joints {
            p.viscous_friction = 0.0;
            p.coulomb_friction = 0.0;
            p.breakaway_friction = 0.0;
        }
        let mut twin = Twin::new(&desc, params, desc.posture("b").unwrap()).unwrap();
        let mut env =
            Environment::build(&mut twin, &desc, None, Some(op), Default::default()).unwrap();
        let spot = env.operator().unwrap().contact_point;
        // Joints 1-3 turn so that the spot moves at v against the touch direction (towards the
        // resting fingertip); the wrist is still.
        let mut j = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let (axis, origin) = twin.joint_axis(k);
            j.set_column(k, &axis.cross(&(spot - origin)));
        }
        let qd = j.try_inverse().unwrap() * (-d * v);
        let mut velocities = vec![0.0; 6];
        velocities[..3].copy_from_slice(qd.as_slice());
        twin.set_joint_velocities(&velocities).unwrap();
        let (mut peak, mut first) = (0.0f64, None);
        for _ in 0..2000 {
            twin.set_currents(&[0.0; 6]);
            step(&mut twin, &mut env);
            peak = peak.max(env.forces().operator_n);
            if first.is_none() && env.forces().operator_n > 0.0 {
                first = env.power_force_limiting().and_then(|p| p.impact().cloned());
            }
        }
        let impact = first.expect("the arm reached the fingertip");
        // The twin's m_R along the contact normal (the touch direction), independently of the
        // monitor: the same formula at the contact point the monitor saw.
        let m_r = impact.robot_mass_kg;
        let mu = m_r * 0.6 / (m_r + 0.6);
        let want = impact.speed_m_per_s * (mu * 75_000.0f64).sqrt();
        assert!(
            (impact.speed_m_per_s / v - 1.0).abs() < 0.05,
            "closing at {} for {v}",
            impact.speed_m_per_s
        );
        assert!(m_r > 0.6 && m_r < 100.0, "m_R {m_r} kg");
        assert!(
            (peak / want - 1.0).abs() < 0.10,
            "v {v}: peak {peak:.1} N against v sqrt(mu k) = {want:.1} N (m_R {m_r:.2} kg)"
        );
    }
}

/// A preloaded wall starts at rest in equilibrium on the probe: its face is built pressed in by
/// preload / k_surface, the first step already has the contact (a shape query, the narrow
/// phase not having run) and the plate's centre of mass (which the engine sets only at the first
/// step: the contact's moment was taken about a stale point), so the plate does not take the
/// preload as a step. On the 1000 N/mm
/// face the 0.2 kg plate would otherwise overshoot to about twice it (PFAI's wall peaked at
/// 215 N at start-up, against 169 N over its run). The arm is held still (its joints' friction
/// far above anything here) so that only the wall moves.
#[test]
fn a_preloaded_wall_starts_in_equilibrium_on_the_probe() {
    let desc = desc();
    for name in ["pfai", "pvaf", "force"] {
        let wall = load(name).wall.expect("a wall experiment");
        let preload = wall.preload_n;
        let mut params = TwinParams::from_description(&desc);
        params.gravity_z = 0.0;
        for p in &mut params.joints {
            p.coulomb_friction = 1e6;
            p.breakaway_friction = 1e6;
        }
        let mut twin = Twin::new(&desc, params, desc.posture("w").unwrap()).unwrap();
        let mut env =
            Environment::build(&mut twin, &desc, Some(wall), None, Default::default()).unwrap();
        let mut worst = 0.0f64;
        for k in 0..2_000 {
            step(&mut twin, &mut env);
            let f = env.forces().wall_n;
            assert!(f > 0.0, "{name}: no wall force at step {k}");
            worst = worst.max((f - preload).abs());
        }
        assert!(
            worst < 1e-3 * preload,
            "{name}: the wall force left its {preload} N preload by {worst:.3} N"
        );
    }
}
