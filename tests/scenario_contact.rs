//! Contact-force limits on real scenarios (shortened where the assertion allows).

mod common;

use common::*;
use patwin::contact::ForceLimit;
use patwin::control::Pasf;
use patwin::sim::Ending;

/// Distance of the tool from joint 1's axis in posture (w) (m): the arc radius of the
/// joint-1 wall experiments.
fn arc_radius(name: &str) -> f64 {
    let setup =
        patwin::scenario::Setup::build(load(name), &scenario_path(name), Some(0.01)).unwrap();
    setup.commands().arc_radius().expect("arc commands")
}

#[test]
fn force_control_holds_its_command_and_the_wall_force_agrees() {
    let mut s = load("force");
    shift_events(&mut s, 28.0); // touch at 8 s, run 12 s
    let r = arc_radius("force");
    let (summary, x) = run(s, "force", None, 0);
    assert_eq!(summary.ending, Ending::Completed, "{:?}", summary.ending);
    // Settled, no operator yet: 4 s .. 7 s (the hand sets off at 7 s and arrives at about 8 s).
    let (from, until) = (4.0, 7.0);
    assert!(
        x.iter()
            .filter(|s| s.t <= until)
            .all(|s| s.operator_n == 0.0),
        "the hand came early"
    );
    let cmd = rms(&x, from, until, |s| s.f_p_cmd + s.f_a_cmd);
    let err = rms(&x, from, until, |s| s.f - (s.f_p_cmd + s.f_a_cmd));
    assert!(
        err < 0.05 * cmd,
        "force estimate vs command: rms error {err:.3} N m of {cmd:.3} N m"
    );
    // Ground truth: the wall's contact force from the engine, in joint space at the arc radius.
    let wall_err = rms(&x, from, until, |s| s.wall_n * r - s.f);
    assert!(
        wall_err < 0.05 * cmd,
        "wall force vs estimate: rms {wall_err:.3} N m of {cmd:.3} N m"
    );
    // During the operator's push the observer sees wall plus operator: the wall force changes
    // while the estimate stays on its command.
    let push: Vec<&Sample> = x
        .iter()
        .filter(|s| s.t > 8.5 && s.t < 11.9 && s.operator_n > 1.0)
        .collect();
    assert!(
        push.len() > 1000,
        "the operator pushed for {} ticks",
        push.len()
    );
    let mean = |v: &[&Sample], f: &dyn Fn(&Sample) -> f64| {
        v.iter().map(|s| f(s)).sum::<f64>() / v.len() as f64
    };
    let shift = mean(&push, &|s| s.wall_n * r - (s.f_p_cmd + s.f_a_cmd));
    let op = mean(&push, &|s| s.operator_n * r);
    assert!(
        shift > 0.5 * op,
        "wall torque rose by {shift:.2} N m while the operator pushed with {op:.2} N m"
    );
}

#[test]
fn pvaf_tracks_the_aperiodic_force_while_keeping_the_periodic_position() {
    let mut s = load("pvaf");
    shift_events(&mut s, 20.0); // relief at 16-18 s, run 20 s
    // The ideal arm: on the realistic one the flexible gear alone lets the link sit 1.5-2 mm off
    // the rotor under the wall's 100-130 N m (k = 25 kN m/rad at 0.37 m), which the objectives
    // of tests/scenario_objectives.rs grade under both profiles.
    s.realism = patwin::scenario::RealismSpec::profile(patwin::scenario::Profile::Ideal);
    let r = arc_radius("pvaf");
    let (summary, x) = run(s, "pvaf", None, 0);
    assert_eq!(summary.ending, Ending::Completed, "{:?}", summary.ending);
    // The aperiodic force estimate is within 10% of -100 N during 16.5-18 s.
    for p in x.iter().filter(|s| s.t >= 16.5 && s.t <= 18.0) {
        assert!(
            (p.f_a / r + 100.0).abs() < 10.0,
            "t = {:.4}: aperiodic force {:.1} N",
            p.t,
            p.f_a / r
        );
    }
    // The periodic part of the TRUE position (separated here by the paper's PASF with the same
    // schedule) stays within 1 mm of its command along the tool's arc.
    let mut pasf = Pasf::new(2.0, 1.0, 1e-4).unwrap();
    let theta0 = x[0].theta_true;
    for p in &x {
        if p.t >= 10.0 {
            pasf.set_rho(0.01).unwrap();
        }
        let (periodic, _) = pasf.step(p.theta_true - theta0);
        if p.t >= 16.5 && p.t <= 18.0 {
            let err_mm = (periodic + theta0 - p.theta_p_cmd) * r * 1000.0;
            assert!(
                err_mm.abs() < 1.0,
                "t = {:.4}: periodic position error {err_mm:.3} mm",
                p.t
            );
        }
    }
}

/// The same operator push against PVAI and against position control, on the joint the push
/// loads alone: joint 1 in posture (w), where the tool lies on the wrist's R and T axes and a
/// push along the tool's arc meets neither the wrist nor joints 2 and 3 (in posture (b) such
/// a push twists the held wrist past its 4.8 N m, and both controls yield there). Both draw
/// the periodic arc 50[1 - cos(πt)] mm with Table III's joint-1 gains; the hand walks along
/// with the commanded path and pushes 5 mm at 16 s.
fn joint1_push(name: &str) -> (f64, Ending) {
    use patwin::scenario::spec::{CommandSpec, Units};
    use patwin::scenario::wave::Wave;
    let mut s = load(name);
    s.posture = "w".into();
    s.control.joints.truncate(1);
    let g = &mut s.control.gains;
    for v in [
        &mut g.jn, &mut g.g, &mut g.ki, &mut g.kd, &mut g.kf, &mut g.jv, &mut g.dv, &mut g.kv,
    ] {
        v.truncate(1);
    }
    // The twin's joint-1 inertia in (w) (pvai.json's reason for not using Table III's 7.3).
    g.jn = vec![1.4];
    let wave = Wave {
        offset: 50.0,
        amplitude: -50.0,
        omega_rad_per_s: std::f64::consts::PI,
        phase_rad: std::f64::consts::FRAC_PI_2,
        from_s: 0.0,
        until_s: None,
        period_s: None,
    };
    s.commands = CommandSpec {
        units: Units::Task,
        ..Default::default()
    };
    s.commands
        .position_periodic
        .insert("arc".into(), vec![wave]);
    // At the tool (the bundled pvai and position press the forearm): their earlier palm
    // touch, walking along with the tool path.
    let op = s.operator.as_mut().unwrap();
    op.link = "tool0".into();
    op.offset_m = [0.0; 3];
    let touch = op.touch.as_mut().unwrap();
    touch.finger_radius_m = None;
    touch.standoff_m = if name == "pvai" { 0.02 } else { 0.03 };
    touch.hold_s = if name == "pvai" { 0.5 } else { 1.5 };
    touch.direction = [0.0, 1.0, 0.0];
    touch.depth_m = 0.005;
    touch.touch_time_s = 16.0;
    s.events_s = vec![[16.0, 18.0]];
    s.duration_s = 18.5;
    let (summary, _) = run(s, name, None, 0);
    (summary.max_operator_force_n, summary.ending)
}

#[test]
fn pvai_yields_to_the_operator_where_position_control_presses_past_140_n() {
    let (pvai, end) = joint1_push("pvai");
    assert_eq!(end, Ending::Completed, "pvai: {end:?}");
    assert!(
        pvai > 10.0 && pvai < 140.0,
        "pvai operator force {pvai:.1} N"
    );
    let (pos, _) = joint1_push("position");
    assert!(
        pos > 140.0,
        "position control presses the hand with only {pos:.1} N"
    );
}

#[test]
fn a_lowered_limit_trips_the_protective_stop_and_it_is_recorded() {
    let dir = temp_dir("trip");
    let mut s = load("pvai");
    touch_at(&mut s, 2.0);
    s.duration_s = 4.0;
    // The fingertip presses the forearm with about 16 N (8 mm at 2 N/mm): above 8 N for 0.2 s.
    s.safety.operator = patwin::contact::OperatorLimit::Limit(ForceLimit {
        transient_n: 30.0,
        quasi_static_n: 8.0,
        quasi_static_s: 0.2,
    });
    let out = dir.join("trip.mcap");
    let (summary, x) = run(s, "pvai", Some(out.clone()), 0);
    assert_eq!(summary.ending, Ending::ProtectiveStop);
    assert_eq!(summary.protective_stops, 1);
    let trip = summary.protective_stop.as_ref().unwrap();
    assert_eq!(trip.body, "operator");
    // The fingertip rides on the forearm and reaches it about the scripted 2 s; the contact is
    // quasi-static 0.2 s later, and the press passes 8 N about 4 mm in (the 2 N/mm holding
    // spring in series with the hand's 75 N/mm: 1.95 N/mm), 0.4 s at 0.01 m/s: the stop
    // comes at the first sensed force above 8 N once both hold.
    assert!(trip.time_s > 2.2 && trip.time_s < 2.5, "{trip:?}");
    assert!(trip.force_n > 8.0 && trip.force_n < 8.1, "{trip:?}");
    // After the stop the currents are zero.
    assert!(x.last().unwrap().stop);
    // Recorded in /contact.
    let rec = patwin::record::read::read_recording(&out, &["/contact"]).unwrap();
    let c = rec.table("/contact").unwrap();
    let stops = c.column("protective_stop").unwrap();
    assert_eq!(stops.row(0)[0], 0.0);
    assert_eq!(stops.row(stops.rows() - 1)[0], 1.0);
}

/// The environment's probe at tool0 must not change the tool link's inertia (rapier
/// re-diagonalises a body's inertia when a collider is added away from its origin; see
/// `twin::build::mass_properties`).
#[test]
fn the_probe_leaves_the_tool_links_inertia_alone() {
    use patwin::robot::RobotDescription;
    use patwin::twin::{Twin, TwinParams};
    let desc = RobotDescription::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"),
    )
    .unwrap();
    let q0 = desc.posture("w").unwrap().to_vec();
    let link = desc.tool().link;
    // The mass properties are recomputed when the world steps: compare after a step.
    let inertia = |with_env: bool| {
        let mut twin = Twin::new(&desc, TwinParams::from_description(&desc), &q0).unwrap();
        let _env = with_env.then(|| {
            patwin::contact::Environment::build(&mut twin, &desc, None, None, Default::default())
                .unwrap()
        });
        twin.step();
        let body = twin.handles().bodies[link];
        let mp = twin.world().bodies[body].mass_properties().local_mprops;
        (mp.principal_inertia(), mp.principal_inertia_local_frame)
    };
    let (before, frame_before) = inertia(false);
    let (after, frame_after) = inertia(true);
    let diff =
        (after - before).abs().max_element() + (frame_after.dot(frame_before).abs() - 1.0).abs();
    assert!(
        diff < 1e-12,
        "tool link inertia changed by {diff:e}: {before:?} -> {after:?}"
    );
}
