//! Impacts the scenario format expresses (issue 21): the arm launched into a resting body region
//! with its controller off (`operator.touch.moving: "arm"`, `control.off`), graded against
//! ISO/TS 15066's two-body model with the robot's effective mass from the twin's own model; the
//! launch gives the arm's point exactly the velocity asked; with the controller off the drives
//! give the nominal gravity torque and nothing else.

mod common;

use std::path::Path;

use common::*;
use nalgebra::{Point3, Vector3};
use patwin::contact::{Environment, Mover, PowerForceLimiting};
use patwin::record::tick::Tick;
use patwin::robot::{NominalModel, RobotDescription};
use patwin::scenario::{Profile, RealismSpec, Scenario, Setup};
use patwin::sim::{self, Ending, RunOptions};
use patwin::twin::{Twin, TwinParams};

fn desc() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

/// `scenarios/impact_position.json` shortened: the arm (ideal profile, controller off) launched
/// at `speed` into the resting fingertip 1 mm away, meeting it at 1 s.
fn arm_into_hand(speed: f64) -> Scenario {
    let mut s = load("impact_position");
    s.realism = RealismSpec::profile(Profile::Ideal);
    s.control.off = true;
    let t = s.operator.as_mut().unwrap().touch.as_mut().unwrap();
    assert!(t.free_flight);
    t.moving = Mover::Arm;
    t.speed_m_per_s = speed;
    t.standoff_m = 0.001;
    t.touch_time_s = 1.0;
    s.duration_s = 1.1;
    s.events_s = vec![[0.9, 1.1]];
    s
}

#[test]
fn the_arm_launched_into_a_resting_fingertip_peaks_as_iso_s_two_body_model() {
    for v in [0.1, 0.3] {
        let s = arm_into_hand(v);
        let launch = s
            .operator
            .as_ref()
            .unwrap()
            .touch
            .as_ref()
            .unwrap()
            .launch_time_s();
        let setup = Setup::build(s, &scenario_path("impact_position"), None).expect("builds");
        let mut still = 0.0f64;
        let mut obs = |t: &Tick| {
            if (t.time_ns as f64) * 1e-9 < launch - 1e-4 {
                let qd = &t.joints.velocity;
                still = still.max(qd.iter().fold(0.0, |a, x| a.max(x.abs())));
            }
        };
        let summary = sim::run(setup, RunOptions::default().observe(&mut obs));
        assert_eq!(summary.ending, Ending::Completed);
        // The controller off, gravity compensated by the (ideal, exact) nominal model: the arm
        // rests until the launch.
        assert!(still < 1e-3, "the resting arm moved at {still} rad/s");
        let i = summary.impact.expect("the arm met the fingertip");
        assert_eq!(i.link, "link_3_u");
        // Launched at v, it coasts 1 mm against its joints' friction: slower at contact, but
        // not stopped.
        assert!(
            i.speed_m_per_s > 0.5 * v && i.speed_m_per_s <= 1.001 * v,
            "closing at {} m/s for a launch at {v}",
            i.speed_m_per_s
        );
        let mu = i.robot_mass_kg * i.region_mass_kg / (i.robot_mass_kg + i.region_mass_kg);
        let want = i.speed_m_per_s * (mu * i.stiffness_n_per_m).sqrt();
        assert!((i.predicted_peak_n / want - 1.0).abs() < 1e-9);
        assert!(
            (i.peak_n / want - 1.0).abs() < 0.10,
            "v {v}: peak {:.1} N against v sqrt(mu k) = {want:.1} N (m_R {:.2} kg)",
            i.peak_n,
            i.robot_mass_kg
        );
        // A free fingertip: the contact ends, at about half a period of μ on k.
        assert!(i.ended, "still touching");
        let half = std::f64::consts::PI * (mu / i.stiffness_n_per_m).sqrt();
        assert!(
            (i.duration_s / half - 1.0).abs() < 0.15,
            "lasted {} ms against {} ms",
            i.duration_s * 1e3,
            half * 1e3
        );
    }
}

/// The launch is an impulse at the arm's point: right after it the point (on link 3, at pvai's
/// spot) moves at exactly the velocity asked, through the twin's own link bodies.
#[test]
fn a_launch_gives_the_arm_s_point_exactly_the_velocity_asked() {
    let desc = desc();
    let mut params = TwinParams::from_description(&desc);
    params.gravity_z = 0.0;
    let mut twin = Twin::new(&desc, params, desc.posture("b").unwrap()).unwrap();
    let model = NominalModel::new(&desc).unwrap();
    let pfl = PowerForceLimiting::new(
        model,
        patwin::contact::BodyRegion::HandsAndFingers.figures(),
        280.0,
    );
    let link = 3;
    let point = twin.link_pose(link) * Point3::new(0.048, 0.0212, -0.0212);
    for velocity in [
        Vector3::new(-0.06, 0.14, -0.13),
        Vector3::new(0.2, 0.0, 0.0),
        Vector3::new(0.0, 0.0, -0.5),
    ] {
        let qd = pfl
            .launch_velocities(&twin, link, &point, &velocity)
            .expect("three joints move the point");
        twin.set_joint_velocities(&qd).unwrap();
        let body = twin.handles().bodies[link];
        let rb = &twin.world().bodies[body];
        let at = rb.velocity_at_point(patwin::twin::convert::vector(&point.coords));
        let at = patwin::twin::convert::to_na_vector(at);
        assert!(
            (at - velocity).norm() < 1e-9 * velocity.norm().max(1.0),
            "the point moves at {at} for {velocity}"
        );
    }
}

/// `control.off`: every drive's torque is the nominal model's gravity torque at the measured
/// posture (the ideal profile: exact current, no lag), whatever the controller computes.
#[test]
fn with_the_controller_off_the_drives_give_the_gravity_torque_only() {
    let desc = desc();
    let model = NominalModel::new(&desc).unwrap();
    let s = arm_into_hand(0.3);
    let setup = Setup::build(s, &scenario_path("impact_position"), None).expect("builds");
    let mut worst = 0.0f64;
    let mut ticks = 0;
    let mut obs = |t: &Tick| {
        // The torque applied during this tick came from the posture sensed at its start, the
        // last tick's position.
        let tau = &t.joints.torque;
        let q = &t.joints.position;
        let g = model.gravity_torques(q);
        for (a, b) in tau.iter().zip(&g) {
            worst = worst.max((a - b).abs());
        }
        ticks += 1;
    };
    let summary = sim::run(setup, RunOptions::default().observe(&mut obs));
    assert_eq!(summary.ending, Ending::Completed);
    assert!(ticks > 10_000);
    // The largest gravity torque is some 10 N m; a controller's would be far off it at the
    // impact (the arm is knocked and launched, and position control would brake it).
    assert!(
        worst < 0.05,
        "a drive's torque was {worst} N m off the gravity torque"
    );
}

#[test]
fn moving_arm_without_a_free_flight_is_refused_naming_the_field() {
    let mut s = load("impact_position");
    let t = s.operator.as_mut().unwrap().touch.as_mut().unwrap();
    t.free_flight = false;
    t.moving = Mover::Arm;
    let err = build_error(s, "impact_position");
    assert!(err.contains("operator.touch.moving"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// Without gravity and friction, an arm launched by the environment (not the scenario) is the
/// same: nothing but the launch moves it, and it goes at the speed asked into the fingertip.
#[test]
fn the_environment_launches_the_arm_at_the_launch_time() {
    let desc = desc();
    let mut op = load("impact_position").operator.unwrap();
    let t = op.touch.as_mut().unwrap();
    t.moving = Mover::Arm;
    t.standoff_m = 0.002;
    t.touch_time_s = 0.05;
    let d = Vector3::from(t.direction).normalize();
    let launch = t.launch_time_s();
    let mut params = TwinParams::from_description(&desc);
    params.gravity_z = 0.0;
    for p in &mut params.joints {
        p.viscous_friction = 0.0;
        p.coulomb_friction = 0.0;
        p.breakaway_friction = 0.0;
    }
    let mut twin = Twin::new(&desc, params, desc.posture("b").unwrap()).unwrap();
    let mut env = Environment::build(&mut twin, &desc, None, Some(op), Default::default()).unwrap();
    let body = twin.handles().bodies[3];
    let local = twin.link_pose(3).inverse() * env.operator().unwrap().contact_point;
    let mut first = None;
    for _ in 0..1_000 {
        let before = twin.time();
        env.before_step(&mut twin, Vector3::zeros());
        twin.set_currents(&[0.0; 6]);
        twin.step();
        env.after_step(&mut twin);
        let point = twin.link_pose(3) * local;
        let rb = &twin.world().bodies[body];
        let v = patwin::twin::convert::to_na_vector(
            rb.velocity_at_point(patwin::twin::convert::vector(&point.coords)),
        );
        if before + 1e-4 < launch - 1e-9 {
            assert!(v.norm() < 1e-12, "moving at {v} before the launch");
        } else if env.forces().operator_n == 0.0 && first.is_none() {
            // In flight: the point moves against the touch direction at 0.2 m/s. A coasting
            // arm's point does not keep a straight line (the links turn, and the centrifugal
            // and Coriolis terms change the joint velocities): some 1 % over the 10 ms flight.
            assert!((v + d * 0.2).norm() < 0.025 * 0.2, "moving at {v}");
        }
        if env.forces().operator_n > 0.0 && first.is_none() {
            first = Some(twin.time());
        }
    }
    let first = first.expect("the arm reached the fingertip");
    assert!(
        (first - 0.05).abs() < 2e-3,
        "first contact at {first} s for 0.05 s"
    );
}
