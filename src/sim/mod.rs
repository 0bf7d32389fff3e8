//! The tick loop, the one place that wires truth and beliefs:
//! sense -> control -> actuate -> step -> contact -> record.
//!
//! Time stamps: tick k senses at `t_k = k·ts`, computes the currents that act during
//! `(t_k, t_k+1]`, steps the physics, and is recorded at `t_k+1` with the true state and the
//! contact forces of that interval and the controller signals computed at `t_k`.

pub mod objectives;
pub mod summary;
pub mod truth;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::control::{Commands, JointInput, JointTick};
use crate::record::tick::{
    CommandSample, ContactSample, JointsSample, PaSample, Poses, SceneEntity, SceneShape,
    TaskSample, Tick, Values,
};
use crate::record::{Recorder, RecorderConfig};
use crate::scenario::Setup;

pub use objectives::{Evaluator, EvaluatorSpec, Grade, Kind, Objective, Part, Signals, Verdict};
pub use summary::{Ending, JointSaturation, SafetySummary, Summary, TickCost};
pub use truth::{ErrorStats, EstimatorErrors, EstimatorGrader, TruthObserver};

/// A joint whose current sits at its limit for more than this fraction of the ticks gets a
/// warning in the summary: its response is clipped, not controlled.
pub const SATURATION_WARNING: f64 = 0.01;

/// A joint moving faster than its velocity limit times this margin ends the run as diverged.
pub const VELOCITY_MARGIN: f64 = 1.5;

/// How to run.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Where to record; `None` records nothing.
    pub out: Option<PathBuf>,
    /// Set from a signal handler to stop the run (the recording is finalized).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Called about 20 times per simulated second with the simulated time (s).
    pub progress: Option<&'a mut dyn FnMut(f64)>,
    /// Sees every tick (tests).
    pub observer: Option<&'a mut dyn FnMut(&Tick)>,
    /// Measure the cost of physics, control and recording per tick (bench).
    pub measure: bool,
    /// Ticks the recorder channel holds.
    pub channel_capacity: Option<usize>,
}

/// Runs a built scenario to its end (or to a protective stop's end, a divergence, an
/// interrupt or an error). Never panics on bad numbers: a divergence is an ending.
pub fn run(mut setup: Setup, mut opts: RunOptions) -> Summary {
    let started = Instant::now();
    let s = setup.scenario.clone();
    let ts = s.ts_s;
    let n = setup.twin.dof();
    let m = setup.controlled.len();
    let steps_total = (setup.duration_s / ts).round() as u64;
    let names: Vec<String> = setup
        .description
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let controlled_names: Vec<String> =
        setup.controlled.iter().map(|&j| names[j].clone()).collect();
    let link_names: Vec<String> = setup
        .description
        .links
        .iter()
        .map(|l| l.name.clone())
        .collect();
    let vel_limits: Vec<f64> = setup
        .description
        .joints
        .iter()
        .map(|j| j.velocity_limit)
        .collect();

    let pasf = &s.control.pasf;
    let steady_from = if s.control.control_type.is_pa() {
        pasf.t_switch + 2.0 * pasf.period
    } else {
        2.0 * pasf.period
    };
    let imp: Vec<(f64, f64, f64)> = (0..m)
        .map(|k| {
            let g = &s.control.gains;
            let at = |v: &Vec<f64>| v.get(k).copied().unwrap_or(0.0);
            (at(&g.jv), at(&g.dv), at(&g.kv))
        })
        .collect();
    let theta0: Vec<f64> = setup.controlled.iter().map(|&j| setup.q0[j]).collect();
    let preload = setup.commands.preload().to_vec();
    let bounds: Vec<objectives::Bound> = s
        .verdict
        .bounds
        .iter()
        .map(|b| objectives::Bound {
            objective: b.objective.clone(),
            window: b.window.clone(),
            relative: b.relative,
            why: b.why.clone(),
        })
        .collect();
    let mut evaluator = Evaluator::new(&EvaluatorSpec {
        control: s.control.control_type,
        joints: &controlled_names,
        impedance: &imp,
        theta0: &theta0,
        preload: &preload,
        ts,
        steady_from,
        end: setup.duration_s,
        events: &s.events_s,
        arc_radius: setup.commands.arc_radius(),
        threshold: s.verdict.threshold,
        bounds: &bounds,
        torque_constant_error: &setup
            .controlled
            .iter()
            .map(|&j| setup.realism.torque_constant_error[j])
            .collect::<Vec<_>>(),
        gear_compliance: &setup
            .controlled
            .iter()
            .map(|&j| {
                setup.twin.params().joints[j]
                    .flex
                    .map_or(0.0, |f| 1.0 / f.stiffness)
            })
            .collect::<Vec<_>>(),
    })
    .ok();
    let mut truth = TruthObserver::new(pasf, ts, m).ok();
    let mut estimates = vec![Signals::default(); m];
    let mut estimator_grader = EstimatorGrader::new(m, steady_from, &s.events_s);
    let mut tau_ext = vec![0.0; n];
    let current_limits: Vec<f64> = setup
        .twin
        .params()
        .joints
        .iter()
        .map(|p| p.motor.current_limit)
        .collect();
    let mut saturated_ticks = vec![0u64; n];

    let mut recorder = None;
    let mut ending = Ending::Completed;
    if let Some(path) = &opts.out {
        let cfg = RecorderConfig {
            path: path.clone(),
            urdf_text: setup.description.urdf_text.clone(),
            scenario_json: serde_json::to_string_pretty(&s).unwrap_or_default(),
            joint_names: names.clone(),
            controlled_joints: controlled_names.clone(),
            link_names: link_names.clone(),
            base_frame: link_names[0].clone(),
            scene: scene(&setup),
            contact_links: setup.environment.contact_names().to_vec(),
            channel_capacity: opts.channel_capacity.unwrap_or(4096),
        };
        match Recorder::start(cfg) {
            Ok(r) => recorder = Some(r),
            Err(e) => ending = Ending::Failed(e.to_string()),
        }
    }

    let tf_every = ((1.0 / s.record.tf_rate_hz) / ts).round().max(1.0) as u64;
    let progress_every = ((0.05 / ts).round() as u64).max(1);
    let mut tau_g = vec![0.0; n];
    let mut currents = vec![0.0; n];
    let mut ticks: Vec<JointTick> = Vec::with_capacity(n);
    let mut cmds_all = vec![Commands::default(); n];
    let (mut max_wall, mut max_op) = (0.0f64, 0.0f64);
    let mut costs: Vec<[f32; 3]> = Vec::new();
    let mut steps = 0u64;
    let record_ticks = recorder.is_some() || opts.observer.is_some();
    let tool_start = setup.commands.tool_command();

    if ending == Ending::Completed {
        for k in 0..steps_total {
            let t0 = Instant::now();
            let t = setup.twin.time();
            // Sense and control.
            let theta = setup.twin.measured_positions();
            setup.model.gravity_torques_into(theta, &mut tau_g);
            if let Err(e) = setup.commands.eval(t) {
                ending = Ending::Failed(e.to_string());
                break;
            }
            let cmds = setup.commands.last();
            for j in 0..n {
                cmds_all[j] = Commands {
                    theta_p: setup.q0[j],
                    ..Commands::default()
                };
            }
            for (kk, &j) in setup.controlled.iter().enumerate() {
                cmds_all[j] = cmds[kk];
            }
            ticks.clear();
            for j in 0..n {
                // The controller knows its own last output, never the drive's current.
                let input = JointInput {
                    t,
                    theta: theta[j],
                    i_ref_prev: currents[j],
                    tau_gravity: tau_g[j],
                    cmd: cmds_all[j],
                };
                let out = setup.controllers[j].step(&input);
                currents[j] = out.current;
                ticks.push(out);
            }
            // Truth at the sensing instant, beside the estimates: the true state now and the
            // external torques of the step that led here (what the RTOB saw).
            tau_ext.iter_mut().for_each(|x| *x = 0.0);
            setup
                .environment
                .add_external_joint_torques(&setup.twin, &mut tau_ext);
            let st = setup.twin.state();
            if let Some(tr) = &mut truth {
                let c = &setup.controlled;
                let signals = tr.observe(
                    t,
                    c.iter().map(|&j| st.position[j]),
                    c.iter().map(|&j| st.velocity[j]),
                    c.iter().map(|&j| -tau_ext[j]),
                );
                for (e, &j) in estimates.iter_mut().zip(c) {
                    *e = Signals::from(&ticks[j]);
                }
                let running = !setup.twin.is_stopped();
                if let Some(ev) = &mut evaluator {
                    ev.push(t, cmds, signals, &estimates, running);
                }
                estimator_grader.push(t, signals, &estimates, running);
            }
            let t1 = Instant::now();
            // Actuate and step.
            setup.twin.set_currents(&currents);
            for (j, count) in saturated_ticks.iter_mut().enumerate() {
                let i = setup.twin.state().current[j];
                if !setup.twin.is_stopped() && i.abs() >= current_limits[j] {
                    *count += 1;
                }
            }
            let tool_shift = setup.commands.tool_command() - tool_start;
            setup.environment.before_step(&mut setup.twin, tool_shift);
            setup.twin.step();
            let trip = setup.environment.after_step(&mut setup.twin);
            let forces = setup.environment.forces();
            max_wall = max_wall.max(forces.wall_n);
            max_op = max_op.max(forces.operator_n);
            steps = k + 1;
            let t2 = Instant::now();
            if trip.is_some() {
                ending = Ending::ProtectiveStop;
            }
            // Divergence.
            let st = setup.twin.state();
            if !setup.twin.is_finite() {
                ending = Ending::Diverged(format!(
                    "non-finite joint state at t = {:.4} s",
                    setup.twin.time()
                ));
            } else if let Some(j) =
                (0..n).find(|&j| st.velocity[j].abs() > VELOCITY_MARGIN * vel_limits[j])
            {
                ending = Ending::Diverged(format!(
                    "{} at {:.2} rad/s exceeds {}x its velocity limit {:.2} rad/s at t = {:.4} s",
                    names[j],
                    st.velocity[j],
                    VELOCITY_MARGIN,
                    vel_limits[j],
                    setup.twin.time()
                ));
            }
            // Recording.
            if record_ticks {
                let tick = make_tick(
                    &setup,
                    &ticks,
                    truth.as_ref().map(|t| t.signals()).unwrap_or(&[]),
                    cmds,
                    &forces,
                    k % tf_every == 0 || matches!(ending, Ending::Diverged(_)),
                );
                if let Some(obs) = &mut opts.observer {
                    obs(&tick);
                }
                if let Some(rec) = &mut recorder {
                    if let Err(e) = rec.push(tick) {
                        ending = Ending::Failed(e.to_string());
                    }
                }
            }
            if opts.measure {
                let t3 = Instant::now();
                costs.push([
                    (t2 - t1).as_secs_f32() * 1e6,
                    (t1 - t0).as_secs_f32() * 1e6,
                    (t3 - t2).as_secs_f32() * 1e6,
                ]);
            }
            if matches!(ending, Ending::Diverged(_) | Ending::Failed(_)) {
                break;
            }
            if (k + 1) % progress_every == 0 {
                if let Some(p) = &mut opts.progress {
                    p(setup.twin.time());
                }
                if opts
                    .interrupt
                    .as_ref()
                    .is_some_and(|f| f.load(Ordering::SeqCst))
                {
                    ending = Ending::Interrupted;
                    break;
                }
            }
        }
    }
    let recording = recorder.map(|r| match r.finish() {
        Ok(st) => Some(summary::RecordingSummary {
            path: st.path.display().to_string(),
            messages: st.messages,
            bytes: st.bytes,
            waits: st.waits,
        }),
        Err(e) => {
            if !matches!(ending, Ending::Failed(_)) {
                ending = Ending::Failed(e.to_string());
            }
            None
        }
    });
    let wall_seconds = started.elapsed().as_secs_f64();
    let sim_seconds = steps as f64 * ts;
    let trip = setup.environment.trip().cloned();
    if trip.is_some() && ending == Ending::Completed {
        ending = Ending::ProtectiveStop;
    }
    let safety = SafetySummary {
        operator: s.safety.operator,
        wall: s.safety.wall,
        note: safety_note(&setup),
    };
    let saturation: Vec<JointSaturation> = names
        .iter()
        .zip(&saturated_ticks)
        .map(|(name, &ticks)| JointSaturation {
            joint: name.clone(),
            ticks,
            fraction: if steps > 0 {
                ticks as f64 / steps as f64
            } else {
                0.0
            },
        })
        .collect();
    let mut warnings: Vec<String> = s.warnings();
    warnings.extend(
        saturation
            .iter()
            .filter(|x| x.fraction > SATURATION_WARNING)
            .map(|x| {
                format!(
                    "{} at its current limit {:.1} % of the time: its response is clipped",
                    x.joint,
                    100.0 * x.fraction
                )
            }),
    );
    let objectives = evaluator
        .as_ref()
        .map(|e| e.objectives())
        .unwrap_or_default();
    let objectives_note = match &evaluator {
        None => Some("the objectives could not be set up (invalid impedance gains)".into()),
        Some(e) if objectives.is_empty() => e.empty_reason(sim_seconds),
        Some(_) => None,
    };
    if let Some(note) = &objectives_note {
        warnings.push(format!("no objectives: {note}"));
    }
    Summary {
        scenario: s.name.clone(),
        control: s.control.control_type.to_string(),
        sim_seconds,
        steps,
        wall_seconds,
        realtime_factor: if wall_seconds > 0.0 {
            sim_seconds / wall_seconds
        } else {
            0.0
        },
        max_wall_force_n: max_wall,
        max_operator_force_n: max_op,
        protective_stops: trip.is_some() as u32,
        protective_stop: trip,
        safety,
        ending,
        objectives,
        objectives_note,
        estimators: estimator_grader.errors(&controlled_names),
        saturation,
        warnings,
        recording: recording.flatten(),
        tick_us: opts.measure.then(|| median_costs(&mut costs)),
    }
}

fn safety_note(setup: &Setup) -> String {
    let s = &setup.scenario.safety;
    let mut parts = Vec::new();
    match (s.operator, setup.environment.operator().is_some()) {
        (Some(l), true) => parts.push(format!(
            "operator limit {} N / {} N for {} s",
            l.transient_n, l.quasi_static_n, l.quasi_static_s
        )),
        (None, true) => {
            parts.push("operator limit OFF (this scenario switches it off)".to_string())
        }
        (_, false) => parts.push("no operator".to_string()),
    }
    match (s.wall, setup.environment.wall().is_some()) {
        (Some(l), true) => parts.push(format!("wall limit {} N", l.transient_n)),
        (None, true) => parts.push("wall limit off (a workpiece, not a person)".to_string()),
        (_, false) => {}
    }
    parts.join("; ")
}

fn median_costs(costs: &mut [[f32; 3]]) -> TickCost {
    let median = |v: &mut Vec<f32>| -> f64 {
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2] as f64
    };
    let mut cols: [Vec<f32>; 4] = Default::default();
    for c in costs.iter() {
        cols[0].push(c[0]);
        cols[1].push(c[1]);
        cols[2].push(c[2]);
        cols[3].push(c[0] + c[1] + c[2]);
    }
    let [mut a, mut b, mut c, mut d] = cols;
    TickCost {
        physics: median(&mut a),
        control: median(&mut b),
        recording: median(&mut c),
        total: median(&mut d),
    }
}

/// The wall and the operator for `/scene`.
fn scene(setup: &Setup) -> Vec<SceneEntity> {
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

fn make_tick(
    setup: &Setup,
    ticks: &[JointTick],
    truth: &[Signals],
    cmds: &[Commands],
    forces: &crate::contact::ContactForces,
    with_poses: bool,
) -> Tick {
    let st = setup.twin.state();
    let sel = |f: &dyn Fn(&JointTick) -> f64| -> Values {
        setup.controlled.iter().map(|&j| f(&ticks[j])).collect()
    };
    let cmd = |f: &dyn Fn(&Commands) -> f64| -> Values { cmds.iter().map(f).collect() };
    let first = ticks[setup.controlled[0]];
    let tool = setup
        .twin
        .frame_pose(setup.description.tool())
        .translation
        .vector;
    let tc = setup.commands.tool_command();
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
        time_ns: (setup.twin.steps() as f64 * setup.scenario.ts_s * 1e9).round() as u64,
        joints: JointsSample {
            position: Values::from_slice(&st.position),
            velocity: Values::from_slice(&st.velocity),
            velocity_measured: ticks.iter().map(|x| x.v).collect(),
            torque: Values::from_slice(&st.torque),
            current: Values::from_slice(&st.current),
        },
        pa: PaSample {
            position: sel(&|x| x.theta),
            position_periodic: sel(&|x| x.theta_p),
            position_aperiodic: sel(&|x| x.theta_a),
            velocity: sel(&|x| x.v),
            velocity_periodic: sel(&|x| x.v_p),
            velocity_aperiodic: sel(&|x| x.v_a),
            force: sel(&|x| x.f),
            force_periodic: sel(&|x| x.f_p),
            force_aperiodic: sel(&|x| x.f_a),
        },
        truth: PaSample {
            position: truth.iter().map(|x| x.theta).collect(),
            position_periodic: truth.iter().map(|x| x.theta_p).collect(),
            position_aperiodic: truth.iter().map(|x| x.theta_a).collect(),
            velocity: truth.iter().map(|x| x.v).collect(),
            velocity_periodic: truth.iter().map(|x| x.v_p).collect(),
            velocity_aperiodic: truth.iter().map(|x| x.v_a).collect(),
            force: truth.iter().map(|x| x.f).collect(),
            force_periodic: truth.iter().map(|x| x.f_p).collect(),
            force_aperiodic: truth.iter().map(|x| x.f_a).collect(),
        },
        command: CommandSample {
            mode: first.mode.name(),
            position_periodic: cmd(&|c| c.theta_p),
            position_aperiodic: cmd(&|c| c.theta_a),
            velocity_periodic: cmd(&|c| c.v_p),
            velocity_aperiodic: cmd(&|c| c.v_a),
            force_periodic: cmd(&|c| c.f_p),
            force_aperiodic: cmd(&|c| c.f_a),
            rho: first.rho,
        },
        task: TaskSample {
            tool_position: [tool.x, tool.y, tool.z],
            tool_position_command: [tc.x, tc.y, tc.z],
        },
        contact: ContactSample {
            wall_force: forces.wall_n,
            operator_force: forces.operator_n,
            protective_stop: setup.twin.is_stopped(),
            wall_at: forces.wall_at.map(|a| (a.point.coords.into(), a.link)),
            operator_at: forces.operator_at.map(|a| (a.point.coords.into(), a.link)),
        },
        poses,
    }
}
