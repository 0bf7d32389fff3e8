//! What one 10 kHz tick hands to the recorder: plain data, copied out of the loop.
//!
//! The per-joint arrays are [`Values`]: inline up to eight joints, so building a tick allocates
//! nothing on the simulation thread and the recorder thread frees nothing (a per-tick `Vec`
//! per field cost about 20 allocations per tick, freed on the other thread).

use nalgebra::Isometry3;

/// Per-joint values of one tick: inline (no heap) for arms of up to eight joints.
pub type Values = smallvec::SmallVec<[f64; 8]>;

/// Per-joint signals of the whole arm (URDF joint order), topic `/joints`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointsSample {
    /// True joint angles (rad).
    pub position: Values,
    /// True joint velocities (rad/s).
    pub velocity: Values,
    /// Velocities the controller measured (pseudo-derivative of the encoder angle, rad/s).
    pub velocity_measured: Values,
    /// Motor torque at the link Gr·Kt·I (N m).
    pub torque: Values,
    /// Applied (saturated) current (A).
    pub current: Values,
}

/// P/A signals per controlled joint, topic `/pa` (joint space).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PaSample {
    /// Joint angle from the encoder (rad).
    pub position: Values,
    /// Its periodic part (PASF) (rad).
    pub position_periodic: Values,
    /// Its aperiodic part (PASF) (rad).
    pub position_aperiodic: Values,
    /// Measured joint velocity (rad/s).
    pub velocity: Values,
    /// Its periodic part (rad/s).
    pub velocity_periodic: Values,
    /// Its aperiodic part (rad/s).
    pub velocity_aperiodic: Values,
    /// Reaction torque estimated by the RTOB (N m).
    pub force: Values,
    /// Its periodic part (N m).
    pub force_periodic: Values,
    /// Its aperiodic part (N m).
    pub force_aperiodic: Values,
}

impl PaSample {
    /// Each field's name and width.
    pub fn widths(&self) -> [(&'static str, usize); 9] {
        [
            ("position", self.position.len()),
            ("position_periodic", self.position_periodic.len()),
            ("position_aperiodic", self.position_aperiodic.len()),
            ("velocity", self.velocity.len()),
            ("velocity_periodic", self.velocity_periodic.len()),
            ("velocity_aperiodic", self.velocity_aperiodic.len()),
            ("force", self.force.len()),
            ("force_periodic", self.force_periodic.len()),
            ("force_aperiodic", self.force_aperiodic.len()),
        ]
    }
}

/// The six command channels, one value per controlled joint (rad, rad/s, N m) or per task
/// axis (mm, mm/s, N: the `task_*` fields of `/command`); 0 where a command does not apply.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CommandValues {
    /// Position (the periodic one absolute in joint units, from the initial posture in task
    /// units).
    pub position_periodic: Values,
    /// Aperiodic position command.
    pub position_aperiodic: Values,
    /// Its rate.
    pub velocity_periodic: Values,
    /// Aperiodic velocity command.
    pub velocity_aperiodic: Values,
    /// Force (the periodic one with the wall's preload).
    pub force_periodic: Values,
    /// Aperiodic force command.
    pub force_aperiodic: Values,
}

impl CommandValues {
    /// Each channel's name and width.
    pub fn widths(&self) -> [(&'static str, usize); 6] {
        [
            ("position_periodic", self.position_periodic.len()),
            ("position_aperiodic", self.position_aperiodic.len()),
            ("velocity_periodic", self.velocity_periodic.len()),
            ("velocity_aperiodic", self.velocity_aperiodic.len()),
            ("force_periodic", self.force_periodic.len()),
            ("force_aperiodic", self.force_aperiodic.len()),
        ]
    }
}

/// Commands per controlled joint, topic `/command` (joint space).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CommandSample {
    /// "position" etc. during start-up, then the P/A type ("pvaf", ...).
    pub mode: &'static str,
    /// The commands, joint space.
    pub values: CommandValues,
    /// Separation frequency in use (rad/s).
    pub rho: f64,
}

/// The P/A signals and commands in the scenario's task units (mm, mm/s, N; see
/// [`crate::scenario::TaskSpace`]): the `task_*` fields of `/pa`, `/truth` and `/command`.
/// Empty in a scenario that states its commands in joint units.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TaskUnitsSample {
    /// `/pa` in task units (positions mm, velocities mm/s, forces N).
    pub pa: PaSample,
    /// `/truth` in task units (the true P/A signals seen at the true postures).
    pub truth: PaSample,
    /// `/command` in task units.
    pub command: CommandValues,
}

/// Tool position, topic `/task`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TaskSample {
    /// True tool0 position (m, world).
    pub tool_position: [f64; 3],
    /// Commanded tool0 position (m), where the scenario commands a tool path (else the true one).
    pub tool_position_command: [f64; 3],
    /// True tool0 displacement from its position at the start of the run (mm, world axes).
    pub tool_displacement: [f64; 3],
    /// Commanded tool0 displacement from the commanded position at the start (mm, world axes).
    pub tool_displacement_command: [f64; 3],
}

/// One contact between the environment and the arm in `/contact`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactRecord {
    /// "wall" or "operator".
    pub body: &'static str,
    /// The link it is on (an index into [`super::RecorderConfig::contact_links`]).
    pub link: u16,
    /// Where the force acts (m, world).
    pub point: [f64; 3],
    /// The contact normal, from the environment's body into the arm (unit, world).
    pub normal: [f64; 3],
    /// The force on the arm (N, world): normal and friction.
    pub force: [f64; 3],
    /// The penetration depth (m).
    pub depth: f64,
}

/// Contact forces from the physics engine, topic `/contact`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactSample {
    /// Normal contact force between the wall and the arm (N, >= 0).
    pub wall_force: f64,
    /// Force between the operator's hand and the arm (N, >= 0).
    pub operator_force: f64,
    /// True once the safety monitor has stopped the arm.
    pub protective_stop: bool,
    /// Where the wall met the arm: the normal-force-weighted centre of its contact points (m, world)
    /// and the link that carried most of it (an index into
    /// [`super::RecorderConfig::contact_links`]); `None` without contact.
    pub wall_at: Option<([f64; 3], u16)>,
    /// Where the operator met the arm (the grasped point for a grasp), likewise.
    pub operator_at: Option<([f64; 3], u16)>,
    /// The net force vectors on the arm (N, world).
    pub wall_force_vector: [f64; 3],
    /// The operator's net force on the arm (N, world).
    pub operator_force_vector: [f64; 3],
    /// `wall_force` and `operator_force` as the safety monitor's sensor reads them (N).
    pub wall_force_sensed: f64,
    /// `operator_force` as the safety monitor's sensor reads it (N).
    pub operator_force_sensed: f64,
    /// Every contact, per body and link.
    pub contacts: Vec<ContactRecord>,
}

/// One tick, stamped with simulation time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tick {
    /// Simulation time (ns from the start of the run).
    pub time_ns: u64,
    /// Joint states, topic `/joints`.
    pub joints: JointsSample,
    /// The controllers' P/A signals, topic `/pa`.
    pub pa: PaSample,
    /// The estimates' truth, topic `/truth`: the same fields from the twin (true angle, true
    /// velocity, true external reaction torque from the engine's contact forces through Jᵀ),
    /// separated by a PASF outside the loop, sampled at the instant the controller sensed.
    pub truth: PaSample,
    /// Commands, topic `/command`.
    pub command: CommandSample,
    /// `/pa`, `/truth` and `/command` in the scenario's task units.
    pub task_units: TaskUnitsSample,
    /// Tool position, topic `/task`.
    pub task: TaskSample,
    /// Contact forces and safety state, topic `/contact`.
    pub contact: ContactSample,
    /// World poses of the URDF links (base first) and of the operator's hand, for `/tf`;
    /// `None` on ticks between `/tf` samples.
    pub poses: Option<Poses>,
    /// The values of the controller's named signals (`/signals`), in the order it declared
    /// them ([`super::RunInfo::signals`]); empty when it declares none.
    pub signals: Values,
    /// Which of its topics a recording writes (all of them but on the ticks a recording rate
    /// skips; see [`TickTopics`]).
    pub topics: TickTopics,
}

/// Which topics of a tick are written. A recording at a rate below the tick rate
/// (`record.rate_hz`) writes the per-tick topics every n ticks, `/contact` also on every tick
/// in contact, and `/tf` whenever the tick carries poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickTopics {
    /// `/joints`, `/pa`, `/truth`, `/command`, `/task`, `/signals` (and `/contact`).
    pub every_tick: bool,
    /// `/contact`.
    pub contact: bool,
}

impl TickTopics {
    /// Every topic.
    pub const ALL: TickTopics = TickTopics {
        every_tick: true,
        contact: true,
    };
}

impl Default for TickTopics {
    fn default() -> Self {
        Self::ALL
    }
}

/// Link poses for `/tf`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Poses {
    /// One world pose per URDF link, `links[0]` the base.
    pub links: Vec<Isometry3<f64>>,
    /// The operator hand's world pose (frame "operator").
    pub operator: Isometry3<f64>,
    /// The wall plate's world pose (frame "wall").
    pub wall: Isometry3<f64>,
}

/// A primitive drawn in `/scene`.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneEntity {
    /// Entity id (e.g. "wall", "operator").
    pub id: String,
    /// Frame the pose is in (a `/tf` frame: "world", "operator", "wall").
    pub frame_id: String,
    /// Pose in `frame_id`.
    pub pose: Isometry3<f64>,
    /// The primitive drawn.
    pub shape: SceneShape,
    /// RGBA colour in 0..1.
    pub rgba: [f64; 4],
}

/// Shapes of [`SceneEntity`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneShape {
    /// Full edge lengths (m).
    Cube {
        /// Edge lengths along x, y, z (m).
        size: [f64; 3],
    },
    /// Diameter (m).
    Sphere {
        /// Diameter (m).
        diameter: f64,
    },
}
