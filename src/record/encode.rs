//! A tick as the recording's topic messages: the one encoding of `/joints`, `/pa`, `/truth`,
//! `/command`, `/task`, `/contact`, `/tf`, `/scene` and (when the controller declares some)
//! `/signals`, shared by the MCAP writer
//! ([`super::writer`]) and the live server (`patwin_cli::live`). The messages live in the encoder
//! and are refilled: no allocation per tick once their buffers have grown to the arm's width.

use foxglove::Encode;
use foxglove::messages::{FrameTransforms, SceneUpdate};

use super::schema::{
    self, Command, Contact, ControllerSignals, Joints, Pa, SchemaDef, Task, TfLayout,
    custom_schema, foxglove_schema,
};
use super::tick::{ContactRecord, PaSample, SceneEntity, Tick};

/// How many contacts `/contact` carries per message (`contact_*` fields).
pub const CONTACT_SLOTS: usize = 4;
use super::topics;

// Channel slots, in the order the channels are registered.
/// Slot of `/joints`.
pub const JOINTS: usize = 0;
/// Slot of `/pa`.
pub const PA: usize = 1;
/// Slot of `/command`.
pub const COMMAND: usize = 2;
/// Slot of `/task`.
pub const TASK: usize = 3;
/// Slot of `/contact`.
pub const CONTACT: usize = 4;
/// Slot of `/tf`.
pub const TF: usize = 5;
/// Slot of `/robot_description`.
pub const ROBOT_DESCRIPTION: usize = 6;
/// Slot of `/scene`.
pub const SCENE: usize = 7;
/// Slot of `/truth`.
pub const TRUTH: usize = 8;
/// Slot of `/signals` (registered only when the controller declares signals).
pub const SIGNALS: usize = 9;
/// Number of channel slots.
pub const N_CHANNELS: usize = 10;

/// The run's channels: their slot, topic and schema. `/signals` is among them only when the
/// run's controller declares signals, so that every other recording keeps the same channels
/// (and bytes) as before the topic existed.
pub fn channels(run: &super::RunInfo) -> Vec<(usize, &'static str, SchemaDef)> {
    let mut all = vec![
        (JOINTS, topics::JOINTS, custom_schema::<Joints>()),
        (PA, topics::PA, custom_schema::<Pa>()),
        (COMMAND, topics::COMMAND, custom_schema::<Command>()),
        (TASK, topics::TASK, custom_schema::<Task>()),
        (CONTACT, topics::CONTACT, custom_schema::<Contact>()),
        (TF, topics::TF, foxglove_schema::<FrameTransforms>()),
        (
            ROBOT_DESCRIPTION,
            topics::ROBOT_DESCRIPTION,
            schema::robot_description_schema(),
        ),
        (SCENE, topics::SCENE, foxglove_schema::<SceneUpdate>()),
        (TRUTH, topics::TRUTH, custom_schema::<Pa>()),
    ];
    if !run.signals.is_empty() {
        all.push((
            SIGNALS,
            topics::SIGNALS,
            custom_schema::<ControllerSignals>(),
        ));
    }
    all
}

/// Encodes ticks into topic messages, handing each message's bytes to an output.
pub struct TickEncoder {
    buf: Vec<u8>,
    joints_msg: Joints,
    pa_msg: Pa,
    truth_msg: Pa,
    command_msg: Command,
    contact_msg: Contact,
    /// Names of the links a contact is on.
    contact_links: Vec<String>,
    tf_layout: TfLayout,
    tf_msg: FrameTransforms,
    scene: Vec<SceneEntity>,
    /// `/signals`' message (names and units fixed), when the controller declares signals.
    signals_msg: Option<ControllerSignals>,
}

/// An encoder's failure: the message could not be encoded, or the output refused it.
pub enum EncodeError<E> {
    /// The message could not be encoded (the reason).
    Encode(String),
    /// The output refused the encoded message.
    Output(E),
}

/// Replaces the contents of `dst` with `src`, keeping its allocation.
fn refill(dst: &mut Vec<f64>, src: &[f64]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// Refills a `patwin.Pa` message (`/pa` or `/truth`) from a tick's sample and its task view.
fn refill_pa(msg: &mut Pa, p: &PaSample, task: &PaSample) {
    refill(&mut msg.task_position, &task.position);
    refill(&mut msg.task_position_periodic, &task.position_periodic);
    refill(&mut msg.task_position_aperiodic, &task.position_aperiodic);
    refill(&mut msg.task_velocity, &task.velocity);
    refill(&mut msg.task_velocity_periodic, &task.velocity_periodic);
    refill(&mut msg.task_velocity_aperiodic, &task.velocity_aperiodic);
    refill(&mut msg.task_force, &task.force);
    refill(&mut msg.task_force_periodic, &task.force_periodic);
    refill(&mut msg.task_force_aperiodic, &task.force_aperiodic);
    refill(&mut msg.position, &p.position);
    refill(&mut msg.position_periodic, &p.position_periodic);
    refill(&mut msg.position_aperiodic, &p.position_aperiodic);
    refill(&mut msg.velocity, &p.velocity);
    refill(&mut msg.velocity_periodic, &p.velocity_periodic);
    refill(&mut msg.velocity_aperiodic, &p.velocity_aperiodic);
    refill(&mut msg.force, &p.force);
    refill(&mut msg.force_periodic, &p.force_periodic);
    refill(&mut msg.force_aperiodic, &p.force_aperiodic);
}

impl TickEncoder {
    /// An encoder for the run's channels, names and `/tf` layout.
    pub fn new(cfg: &super::RunInfo) -> TickEncoder {
        let tf_layout = TfLayout::new(
            &cfg.urdf_text,
            &cfg.link_names,
            &cfg.base_frame,
            cfg.has_operator,
            cfg.has_wall,
        );
        let tf_msg = tf_layout.template();
        TickEncoder {
            buf: Vec::with_capacity(4096),
            joints_msg: Joints {
                name: cfg.joint_names.clone(),
                ..Joints::default()
            },
            pa_msg: Pa {
                joint: cfg.controlled_joints.clone(),
                task_axis: cfg.task_axes.clone(),
                ..Pa::default()
            },
            truth_msg: Pa {
                joint: cfg.controlled_joints.clone(),
                task_axis: cfg.task_axes.clone(),
                ..Pa::default()
            },
            command_msg: Command {
                joint: cfg.controlled_joints.clone(),
                task_axis: cfg.task_axes.clone(),
                ..Command::default()
            },
            contact_msg: Contact::default(),
            contact_links: cfg.contact_links.clone(),
            tf_layout,
            tf_msg,
            scene: Vec::new(),
            signals_msg: (!cfg.signals.is_empty()).then(|| ControllerSignals {
                name: cfg.signals.iter().map(|s| s.name.clone()).collect(),
                unit: cfg.signals.iter().map(|s| s.unit.clone()).collect(),
                ..ControllerSignals::default()
            }),
        }
    }

    /// `/robot_description`'s message: the URDF as a ROS 1 `std_msgs/String`.
    pub fn robot_description(urdf_text: &str) -> Vec<u8> {
        let mut urdf = Vec::with_capacity(urdf_text.len() + 4);
        schema::encode_ros1_string(urdf_text, &mut urdf);
        urdf
    }

    fn write_msg<T: Encode, E>(
        &mut self,
        slot: usize,
        time_ns: u64,
        msg: &T,
        out: &mut impl FnMut(usize, u64, &[u8]) -> Result<(), E>,
    ) -> Result<(), EncodeError<E>> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let result = match msg.encode(&mut buf) {
            Ok(()) => out(slot, time_ns, &buf).map_err(EncodeError::Output),
            Err(e) => Err(EncodeError::Encode(e.to_string())),
        };
        self.buf = buf;
        result
    }

    /// Writes the tick's topics ([`Tick::topics`]): the every-tick topics (and `/signals` when
    /// the controller declares signals), `/contact` also on a contact-only tick, and `/tf` when
    /// the tick carries poses.
    pub fn write_tick<E>(
        &mut self,
        tick: &Tick,
        out: &mut impl FnMut(usize, u64, &[u8]) -> Result<(), E>,
    ) -> Result<(), EncodeError<E>> {
        let t = tick.time_ns;
        if tick.topics.every_tick {
            self.write_every_tick(tick, out)?;
        }
        if tick.topics.every_tick || tick.topics.contact {
            self.write_contact(tick, out)?;
        }
        if tick.topics.every_tick
            && let Some(mut signals) = self.signals_msg.take()
        {
            refill(&mut signals.value, &tick.signals);
            let result = self.write_msg(SIGNALS, t, &signals, out);
            self.signals_msg = Some(signals);
            result?;
        }
        if let Some(poses) = &tick.poses {
            let mut tf = std::mem::take(&mut self.tf_msg);
            self.tf_layout.update(&mut tf, t, poses);
            let result = self.write_msg(TF, t, &tf, out);
            self.tf_msg = tf;
            result?;
        }
        Ok(())
    }

    /// `/joints`, `/pa`, `/truth`, `/command` and `/task`.
    fn write_every_tick<E>(
        &mut self,
        tick: &Tick,
        out: &mut impl FnMut(usize, u64, &[u8]) -> Result<(), E>,
    ) -> Result<(), EncodeError<E>> {
        let t = tick.time_ns;
        // The messages live in the sink and are refilled: no allocation per tick once their
        // buffers have grown to the arm's width.
        let mut joints = std::mem::take(&mut self.joints_msg);
        let j = &tick.joints;
        refill(&mut joints.position, &j.position);
        refill(&mut joints.velocity, &j.velocity);
        refill(&mut joints.velocity_measured, &j.velocity_measured);
        refill(&mut joints.torque, &j.torque);
        refill(&mut joints.current, &j.current);
        let result = self.write_msg(JOINTS, t, &joints, out);
        self.joints_msg = joints;
        result?;

        let mut pa = std::mem::take(&mut self.pa_msg);
        refill_pa(&mut pa, &tick.pa, &tick.task_units.pa);
        let result = self.write_msg(PA, t, &pa, out);
        self.pa_msg = pa;
        result?;

        let mut truth = std::mem::take(&mut self.truth_msg);
        refill_pa(&mut truth, &tick.truth, &tick.task_units.truth);
        let result = self.write_msg(TRUTH, t, &truth, out);
        self.truth_msg = truth;
        result?;

        let mut command = std::mem::take(&mut self.command_msg);
        command.mode = tick.command.mode;
        command.rho = tick.command.rho;
        let c = &tick.command.values;
        refill(&mut command.position_periodic, &c.position_periodic);
        refill(&mut command.position_aperiodic, &c.position_aperiodic);
        refill(&mut command.velocity_periodic, &c.velocity_periodic);
        refill(&mut command.velocity_aperiodic, &c.velocity_aperiodic);
        refill(&mut command.force_periodic, &c.force_periodic);
        refill(&mut command.force_aperiodic, &c.force_aperiodic);
        let c = &tick.task_units.command;
        refill(&mut command.task_position_periodic, &c.position_periodic);
        refill(&mut command.task_position_aperiodic, &c.position_aperiodic);
        refill(&mut command.task_velocity_periodic, &c.velocity_periodic);
        refill(&mut command.task_velocity_aperiodic, &c.velocity_aperiodic);
        refill(&mut command.task_force_periodic, &c.force_periodic);
        refill(&mut command.task_force_aperiodic, &c.force_aperiodic);
        let result = self.write_msg(COMMAND, t, &command, out);
        self.command_msg = command;
        result?;

        let msg = Task {
            tool_position: tick.task.tool_position,
            tool_position_command: tick.task.tool_position_command,
            frame_id: "world",
            tool_displacement: tick.task.tool_displacement,
            tool_displacement_command: tick.task.tool_displacement_command,
        };
        self.write_msg(TASK, t, &msg, out)?;

        Ok(())
    }

    /// `/contact`.
    fn write_contact<E>(
        &mut self,
        tick: &Tick,
        out: &mut impl FnMut(usize, u64, &[u8]) -> Result<(), E>,
    ) -> Result<(), EncodeError<E>> {
        let t = tick.time_ns;
        let mut contact = std::mem::take(&mut self.contact_msg);
        let c = &tick.contact;
        contact.wall_force = c.wall_force;
        contact.operator_force = c.operator_force;
        contact.protective_stop = c.protective_stop;
        let names = &self.contact_links;
        let place = |at: Option<([f64; 3], u16)>, point: &mut [f64; 3], link: &mut String| {
            link.clear();
            match at {
                Some((p, l)) => {
                    *point = p;
                    link.push_str(names.get(l as usize).map_or("", String::as_str));
                }
                None => *point = [f64::NAN; 3],
            }
        };
        place(c.wall_at, &mut contact.wall_point, &mut contact.wall_link);
        place(
            c.operator_at,
            &mut contact.operator_point,
            &mut contact.operator_link,
        );
        contact.wall_force_vector = c.wall_force_vector;
        contact.operator_force_vector = c.operator_force_vector;
        contact.wall_force_sensed = c.wall_force_sensed;
        contact.operator_force_sensed = c.operator_force_sensed;
        // A fixed number of slots, so that every message has the same columns (NaN and empty
        // names where there is no contact); a run with more contacts at once records the
        // first CONTACT_SLOTS (the wall's, then the operator's, in link order).
        let slot = |k: usize| c.contacts.get(k);
        for field in [&mut contact.contact_body, &mut contact.contact_link] {
            field.resize(CONTACT_SLOTS, String::new());
        }
        for k in 0..CONTACT_SLOTS {
            let (body, link) = match slot(k) {
                Some(r) => (
                    r.body,
                    names.get(r.link as usize).map_or("", String::as_str),
                ),
                None => ("", ""),
            };
            contact.contact_body[k].clear();
            contact.contact_body[k].push_str(body);
            contact.contact_link[k].clear();
            contact.contact_link[k].push_str(link);
        }
        for (field, get) in [
            (
                &mut contact.contact_point,
                (|r: &ContactRecord| r.point) as fn(&ContactRecord) -> [f64; 3],
            ),
            (&mut contact.contact_normal, |r: &ContactRecord| r.normal),
            (&mut contact.contact_force, |r: &ContactRecord| r.force),
        ] {
            field.clear();
            for k in 0..CONTACT_SLOTS {
                field.extend_from_slice(&slot(k).map_or([f64::NAN; 3], get));
            }
        }
        contact.contact_depth.clear();
        contact
            .contact_depth
            .extend((0..CONTACT_SLOTS).map(|k| slot(k).map_or(f64::NAN, |r| r.depth)));
        let result = self.write_msg(CONTACT, t, &contact, out);
        self.contact_msg = contact;
        result
    }

    /// Writes a `/scene` update (entities, and deletions of the ids that disappeared).
    pub fn write_scene<E>(
        &mut self,
        time_ns: u64,
        entities: Vec<SceneEntity>,
        out: &mut impl FnMut(usize, u64, &[u8]) -> Result<(), E>,
    ) -> Result<(), EncodeError<E>> {
        let update = schema::scene_update(time_ns, &entities, &self.scene);
        self.scene = entities;
        self.write_msg(SCENE, time_ns, &update, out)
    }
}
