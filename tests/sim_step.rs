//! The step API ([`patwin::sim::Sim`]): stepping a run tick by tick is the run, a caller's
//! currents are a controller's, and bad input is an error.

mod common;

use patwin::sim::{ArmInput, RunOptions, Sim};

fn setup(seconds: f64) -> patwin::scenario::Setup {
    patwin::scenario::Setup::from_file(&common::scenario_path("pvaf"), Some(seconds)).unwrap()
}

/// A PD with gravity compensation on every joint (no velocity: a spring to the command).
fn spring(input: &ArmInput<'_>, currents: &mut [f64]) {
    let g = input.model.gravity_torques(input.theta);
    for (j, i) in currents.iter_mut().enumerate() {
        let d = &input.joints[j].nominal;
        let e = input.commands[j].theta_p + input.commands[j].theta_a - input.theta[j];
        *i = (g[j] + 50.0 * e) / (d.gear_ratio * d.ktn);
    }
}

/// `Sim::run` + `finish` is `sim::run`: the same summary (its grades, to the bit).
#[test]
fn stepping_to_the_end_is_the_run() {
    let a = patwin::sim::run(setup(0.3), RunOptions::default());
    let mut sim = Sim::new(setup(0.3), RunOptions::default());
    let mut n = 0;
    while sim.step() {
        n += 1;
    }
    assert_eq!(n, 3000);
    assert!(sim.is_done() && !sim.step(), "nothing runs after the end");
    let b = sim.finish();
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.ending, b.ending);
    assert_eq!(
        serde_json::to_value(&a.estimators).unwrap(),
        serde_json::to_value(&b.estimators).unwrap()
    );
    assert_eq!(a.max_wall_force_n.to_bits(), b.max_wall_force_n.to_bits());
}

/// The currents a controller writes, handed in through `step_with`, give the same trajectory
/// to the bit: the loop treats a caller's currents exactly as a controller's.
#[test]
fn a_callers_currents_are_a_controllers() {
    let mut by_controller = Sim::new(setup(0.05), RunOptions::default()).with_controller(spring);
    let mut by_caller = Sim::new(setup(0.05), RunOptions::default());
    let mut currents = vec![0.0; 6];
    while !by_caller.is_done() {
        // The controller's run steps first; its currents go into the caller's run.
        by_controller.step();
        currents.copy_from_slice(by_controller.sensed().currents);
        assert!(by_caller.step_with(&currents).unwrap());
        let (a, b) = (by_controller.truth(), by_caller.truth());
        for (x, y) in a.position.iter().zip(&b.position) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    assert_eq!(by_caller.sensed().tick, 500);
    let err = by_caller.step_with(&[0.0; 5]).unwrap_err();
    assert_eq!(err.to_string(), "5 currents for a 6-joint arm");
}

/// `step_n` stops at the end and says how many ticks ran.
#[test]
fn step_n_stops_at_the_end() {
    let mut sim = Sim::new(setup(0.01), RunOptions::default());
    assert_eq!(sim.step_n(60), 60);
    assert_eq!(sim.step_n(60), 40);
    assert_eq!(sim.step_n(1), 0);
    assert_eq!(sim.finish().steps, 100);
}

/// A controller outside the loop that reads what `Sim` exposes between ticks (the encoder
/// angles of `sensed`, the coming tick's commands of `upcoming_commands`, the nominal model of
/// the setup) and hands its currents to `step_with` runs the same trajectory, to the bit, as
/// the same law inside the loop: the Python bindings' controllers rest on this.
#[test]
fn a_controller_outside_the_loop_sees_what_one_inside_sees() {
    let mut inside = Sim::new(setup(0.05), RunOptions::default()).with_controller(spring);
    let mut outside = Sim::new(setup(0.05), RunOptions::default());
    let mut currents = vec![0.0; 6];
    while !outside.is_done() {
        let commands = outside.upcoming_commands().to_vec();
        let theta = outside.sensed().theta.to_vec();
        let g = outside.setup().model().gravity_torques(&theta);
        for (j, i) in currents.iter_mut().enumerate() {
            let d = &outside.setup().joint_params()[j].nominal;
            let e = commands[j].theta_p + commands[j].theta_a - theta[j];
            *i = (g[j] + 50.0 * e) / (d.gear_ratio * d.ktn);
        }
        // Evaluating them twice changes nothing.
        assert_eq!(outside.upcoming_commands(), &commands[..]);
        assert!(outside.step_with(&currents).unwrap());
        assert!(inside.step());
        for (x, y) in inside
            .truth()
            .position
            .iter()
            .zip(&outside.truth().position)
        {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    let (a, b) = (inside.finish(), outside.finish());
    assert_eq!(a.steps, 500);
    assert_eq!(
        serde_json::to_value(&a.objectives).unwrap(),
        serde_json::to_value(&b.objectives).unwrap()
    );
}

/// `interrupt` ends the run as Ctrl-C does: nothing runs after it, the ending says so.
#[test]
fn interrupt_ends_the_run() {
    let mut sim = Sim::new(setup(0.01), RunOptions::default());
    assert_eq!(sim.step_n(10), 10);
    sim.interrupt();
    assert!(sim.is_done() && !sim.step());
    let summary = sim.finish();
    assert_eq!(summary.steps, 10);
    assert_eq!(summary.ending, patwin::sim::Ending::Interrupted);
}

/// A caller that computes the currents itself declares its own signals (`with_signals`) and
/// hands their values with each tick's currents (`step_with_signals`): they are recorded as
/// `/signals`, tick by tick, with the declared names and units. The wrong number of values is
/// an error that names both counts, and nothing runs.
#[test]
fn a_callers_signals_are_recorded_tick_by_tick() {
    use patwin::record::read_recording;
    use patwin::sim::SignalSpec;
    let out = common::temp_dir("sim-signals").join("caller.mcap");
    let mut sim = Sim::new(setup(0.01), RunOptions::default())
        .with_signals(vec![
            SignalSpec::new("tick", "-"),
            SignalSpec::new("i_1", "A"),
        ])
        .recording(&out);
    assert_eq!(sim.signals().len(), 2);
    let err = sim.step_with_signals(&[0.0; 6], &[1.0]).unwrap_err();
    assert_eq!(err.to_string(), "1 signal values for 2 declared signals");
    assert_eq!(sim.sensed().tick, 0, "nothing ran");
    let mut k = 0.0;
    while !sim.is_done() {
        let i1 = 0.01 * k;
        assert!(
            sim.step_with_signals(&[i1, 0.0, 0.0, 0.0, 0.0, 0.0], &[k, i1])
                .unwrap()
        );
        k += 1.0;
    }
    sim.finish();
    let rec = read_recording(&out, &["/signals", "/joints"]).unwrap();
    let s = rec.table("/signals").unwrap();
    assert_eq!(s.labels["name"], ["tick", "i_1"]);
    assert_eq!(s.labels["unit"], ["-", "A"]);
    assert_eq!(s.len(), 100);
    assert_eq!(s.time_ns, rec.table("/joints").unwrap().time_ns);
    let v = s.column("value").unwrap();
    for i in 0..s.len() {
        assert_eq!(v.row(i), [i as f64, 0.01 * i as f64]);
    }
}
