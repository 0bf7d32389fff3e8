//! The emit stage: the [`Tick`] a sink receives, built from the twin's truth, the controller's
//! signals and the contact forces of one tick, and the `/scene` of a run.

use crate::control::Commands;
use crate::record::tick::{
    CommandSample, CommandValues, ContactRecord, ContactSample, JointsSample, PaSample, Poses,
    SceneEntity, SceneShape, TaskSample, TaskUnitsSample, Tick, TickTopics, Values,
};
use crate::scenario::Setup;
use crate::sim::stages::Stages;
use crate::sim::{Signals, TickHeader, TickSink};

/// Emit: the tick to every sink that wants it (a copy to each but the last, which takes it),
/// built only when one does (the live view wants about one tick in ten, a sweep case none).
pub(super) fn emit(
    setup: &Setup,
    st: &Stages,
    sinks: &mut [Box<dyn TickSink + '_>],
    with_poses: bool,
) -> Result<(), crate::sim::SinkError> {
    let f = &st.forces;
    let header = TickHeader {
        time_ns: tick_time_ns(setup),
        has_poses: with_poses,
        in_contact: f.wall_at.is_some()
            || f.operator_at.is_some()
            || f.wall_n > 0.0
            || f.operator_n > 0.0,
    };
    let wanting: smallvec::SmallVec<[usize; 4]> = (0..sinks.len())
        .filter(|&i| sinks[i].wants(&header))
        .collect();
    let Some((&last, rest)) = wanting.split_last() else {
        return Ok(());
    };
    let tick = make_tick(setup, st, with_poses);
    for &i in rest {
        sinks[i].push(tick.clone())?;
    }
    sinks[last].push(tick)
}

/// The wall and the operator for `/scene`.
pub(super) fn scene(setup: &Setup) -> Vec<SceneEntity> {
    let mut out = Vec::new();
    if let Some(w) = setup.environment.wall() {
        out.push(SceneEntity {
            id: "wall".into(),
            frame_id: "wall".into(),
            pose: w.plate_pose,
            shape: SceneShape::Cube {
                size: crate::contact::Wall::SIZE,
            },
            rgba: [0.85, 0.55, 0.2, 0.8],
        });
    }
    if let Some(op) = setup.environment.operator() {
        let (pose, shape) = match op.pad() {
            Some(pad) => (
                pad,
                SceneShape::Cube {
                    size: [
                        2.0 * crate::contact::operator::PALM_RADIUS,
                        2.0 * crate::contact::operator::PAD_HALF_WIDTH,
                        2.0 * crate::contact::operator::PAD_HALF_WIDTH,
                    ],
                },
            ),
            None => (
                nalgebra::Isometry3::identity(),
                SceneShape::Sphere {
                    diameter: op.marker_diameter(),
                },
            ),
        };
        out.push(SceneEntity {
            id: "operator".into(),
            frame_id: "operator".into(),
            pose,
            shape,
            rgba: [0.95, 0.75, 0.6, 0.9],
        });
    }
    out
}

/// The log time of the tick just stepped (ns of simulated time).
fn tick_time_ns(setup: &Setup) -> u64 {
    (setup.twin.steps() as f64 * setup.scenario.ts_s * 1e9).round() as u64
}

fn make_tick(setup: &Setup, stages: &Stages, with_poses: bool) -> Tick {
    let ticks = &stages.ticks;
    let truth = stages.truth.signals();
    let cmds = setup.commands.last();
    let forces = &stages.forces;
    let st = setup.twin.state();
    let first = ticks[setup.controlled[0]];
    let tool = setup
        .twin
        .frame_pose(setup.description.tool())
        .translation
        .vector;
    let tc = setup.commands.tool_command();
    let displacement =
        |p: [f64; 3], origin: &nalgebra::Point3<f64>| [0, 1, 2].map(|a| (p[a] - origin[a]) * 1e3);
    let (tool, tc) = ([tool.x, tool.y, tool.z], [tc.x, tc.y, tc.z]);
    let estimates: smallvec::SmallVec<[Signals; 8]> = setup
        .controlled
        .iter()
        .map(|&j| Signals::from(&ticks[j]))
        .collect();
    let pa = pa_sample(&estimates);
    let truth = pa_sample(truth);
    let task_units = task_units(setup, stages, &pa, &truth);
    let poses = with_poses.then(|| Poses {
        links: (0..setup.description.links.len())
            .map(|i| setup.twin.link_pose(i))
            .collect(),
        operator: setup
            .environment
            .operator()
            .map(|o| o.pose(setup.twin.world()))
            .unwrap_or_else(nalgebra::Isometry3::identity),
        wall: setup
            .environment
            .wall()
            .map(|w| w.pose(setup.twin.world()))
            .unwrap_or_else(nalgebra::Isometry3::identity),
    });
    Tick {
        time_ns: tick_time_ns(setup),
        joints: JointsSample {
            position: Values::from_slice(&st.position),
            velocity: Values::from_slice(&st.velocity),
            velocity_measured: ticks.iter().map(|x| x.v).collect(),
            torque: Values::from_slice(&st.torque),
            current: Values::from_slice(&st.current),
        },
        pa,
        truth,
        command: CommandSample {
            mode: first.mode.name(),
            values: command_values(cmds),
            rho: first.rho,
        },
        task_units,
        task: TaskSample {
            tool_position: tool,
            tool_position_command: tc,
            tool_displacement: displacement(tool, &stages.tool_origin),
            tool_displacement_command: displacement(tc, &stages.tool_start),
        },
        contact: ContactSample {
            wall_force: forces.wall_n,
            operator_force: forces.operator_n,
            protective_stop: setup.twin.is_stopped(),
            wall_at: forces.wall_at.map(|a| (a.point.coords.into(), a.link)),
            operator_at: forces.operator_at.map(|a| (a.point.coords.into(), a.link)),
            wall_force_vector: forces.wall_force.into(),
            operator_force_vector: forces.operator_force.into(),
            wall_force_sensed: forces.wall_sensed_n,
            operator_force_sensed: forces.operator_sensed_n,
            contacts: setup
                .environment
                .contacts()
                .iter()
                .map(|a| ContactRecord {
                    body: a.body.name(),
                    link: a.name,
                    point: a.contact.point.coords.into(),
                    normal: a.contact.normal.into(),
                    force: a.contact.force.into(),
                    depth: a.contact.depth_m,
                })
                .collect(),
        },
        poses,
        signals: Values::from_slice(&stages.signals),
        topics: TickTopics::ALL,
    }
}

/// `/pa`, `/truth` and `/command` in the scenario's task units (empty in joint units): `/pa`
/// seen at its whole posture θ and at its periodic posture θp (see
/// [`crate::scenario::TaskSpace`]), the other joints at their measured angles; `/truth` through
/// the same two maps, its displacements shifted to the true angles to first order (the true
/// and the encoder's angles differ by quantization and gear deflection, milliradians at most).
fn task_units(setup: &Setup, st: &Stages, pa: &PaSample, truth: &PaSample) -> TaskUnitsSample {
    if st.task_space.axes().is_empty() {
        return TaskUnitsSample::default();
    }
    let measured: Values = st.ticks.iter().map(|x| x.theta).collect();
    let posture = |theta: &[f64]| {
        let mut q = measured.clone();
        for (k, &j) in setup.controlled.iter().enumerate() {
            q[j] = theta[k];
        }
        st.task_space.at(&setup.model, &setup.controlled, &q)
    };
    let (Some(whole), Some(periodic)) = (posture(&pa.position), posture(&pa.position_periodic))
    else {
        return TaskUnitsSample::default();
    };
    let minus = |a: &[f64], b: &[f64]| -> Values { a.iter().zip(b).map(|(x, y)| x - y).collect() };
    let view = |p: &PaSample, position: Values, position_periodic: Values| -> PaSample {
        let velocity: Values = whole.velocity(&p.velocity).collect();
        let velocity_periodic: Values = periodic.velocity(&p.velocity_periodic).collect();
        PaSample {
            position_aperiodic: minus(&position, &position_periodic),
            position,
            position_periodic,
            velocity_aperiodic: minus(&velocity, &velocity_periodic),
            velocity,
            velocity_periodic,
            force: whole.force(&p.force).collect(),
            force_periodic: periodic.force(&p.force_periodic).collect(),
            force_aperiodic: whole.force(&p.force_aperiodic).collect(),
        }
    };
    let pa_view = view(
        pa,
        Values::from_slice(whole.displacement_mm()),
        Values::from_slice(periodic.displacement_mm()),
    );
    // Without a truth observer the truth is empty: nothing to view.
    let truth_view = if truth.position.len() == pa.position.len() {
        let d = minus(&truth.position, &pa.position);
        let dp = minus(&truth.position_periodic, &pa.position_periodic);
        view(
            truth,
            whole.shifted_mm(&d).collect(),
            periodic.shifted_mm(&dp).collect(),
        )
    } else {
        PaSample::default()
    };
    TaskUnitsSample {
        pa: pa_view,
        truth: truth_view,
        command: command_values(setup.commands.task_last()),
    }
}

/// A P/A sample of per-joint signals (the controller's estimates, or the truth).
fn pa_sample(signals: &[Signals]) -> PaSample {
    let get = |f: fn(&Signals) -> f64| -> Values { signals.iter().map(f).collect() };
    PaSample {
        position: get(|x| x.theta),
        position_periodic: get(|x| x.theta_p),
        position_aperiodic: get(|x| x.theta_a),
        velocity: get(|x| x.v),
        velocity_periodic: get(|x| x.v_p),
        velocity_aperiodic: get(|x| x.v_a),
        force: get(|x| x.f),
        force_periodic: get(|x| x.f_p),
        force_aperiodic: get(|x| x.f_a),
    }
}

/// The six command channels, one value per joint (or task axis) of `cmds`.
fn command_values(cmds: &[Commands]) -> CommandValues {
    let cmd = |f: &dyn Fn(&Commands) -> f64| -> Values { cmds.iter().map(f).collect() };
    CommandValues {
        position_periodic: cmd(&|c| c.theta_p),
        position_aperiodic: cmd(&|c| c.theta_a),
        velocity_periodic: cmd(&|c| c.v_p),
        velocity_aperiodic: cmd(&|c| c.v_a),
        force_periodic: cmd(&|c| c.f_p),
        force_aperiodic: cmd(&|c| c.f_a),
    }
}
