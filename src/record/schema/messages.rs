//! The custom per-tick messages (`/joints`, `/pa` and `/truth`, `/command`, `/task`,
//! `/contact`), derived with `foxglove::Encode`, and each field's unit and meaning.

use foxglove::Encode;

use super::wire::Packed;

/// Units and meaning of each field of a custom message, in declaration order: written into the
/// schema as the fields' comments (`SourceCodeInfo`), so a reader of the file sees them, and
/// quoted by the README's topic table. Each text starts with the unit (`-` for none).
pub trait FieldDocs {
    /// `(field name, "unit; meaning")` for each field, in declaration order.
    const FIELDS: &'static [(&'static str, &'static str)];
}

/// `/joints`: per joint of the arm, URDF joint order.
#[derive(Debug, Clone, Default, PartialEq, Encode)]
pub struct Joints {
    /// Joint names, URDF joint order.
    pub name: Vec<String>,
    /// True joint angles (rad).
    pub position: Packed,
    /// True joint velocities (rad/s).
    pub velocity: Packed,
    /// The velocities the controllers measured (pseudo-derivative of the encoder) (rad/s).
    pub velocity_measured: Packed,
    /// Motor torque at the link, Gr Kt I (N m).
    pub torque: Packed,
    /// Applied (saturated) motor current (A).
    pub current: Packed,
}

impl FieldDocs for Joints {
    const FIELDS: &'static [(&'static str, &'static str)] = &[
        ("name", "-; joint names, URDF joint order"),
        ("position", "rad; true joint angles"),
        ("velocity", "rad/s; true joint velocities"),
        (
            "velocity_measured",
            "rad/s; the velocities the controllers measured (pseudo-derivative of the encoder)",
        ),
        ("torque", "N m; motor torque at the link, Gr Kt I"),
        ("current", "A; applied (saturated) motor current"),
    ];
}

/// `/pa` (and `/truth`): periodic/aperiodic split per controlled joint, in joint space and in
/// the scenario's task units.
#[derive(Debug, Clone, Default, PartialEq, Encode)]
pub struct Pa {
    /// The controlled joints' names.
    pub joint: Vec<String>,
    /// Joint angle (/pa: encoder; /truth: true) (rad).
    pub position: Packed,
    /// Periodic part (PASF) (rad).
    pub position_periodic: Packed,
    /// Aperiodic part (PASF) (rad).
    pub position_aperiodic: Packed,
    /// Joint velocity (/pa: measured; /truth: true) (rad/s).
    pub velocity: Packed,
    /// Periodic part (rad/s).
    pub velocity_periodic: Packed,
    /// Aperiodic part (rad/s).
    pub velocity_aperiodic: Packed,
    /// Reaction torque (/pa: RTOB estimate; /truth: the engine's contact forces through J^T) (N m).
    pub force: Packed,
    /// Periodic part (N m).
    pub force_periodic: Packed,
    /// Aperiodic part (N m).
    pub force_aperiodic: Packed,
    /// The scenario's task axes: [arc] or [x, y, z]; empty when it commands in joint units.
    pub task_axis: Vec<String>,
    /// Displacement from the initial posture along each task axis (mm).
    pub task_position: Packed,
    /// Periodic part (mm).
    pub task_position_periodic: Packed,
    /// Aperiodic part (mm).
    pub task_position_aperiodic: Packed,
    /// Velocity along each task axis (mm/s).
    pub task_velocity: Packed,
    /// Periodic part (mm/s).
    pub task_velocity_periodic: Packed,
    /// Aperiodic part (mm/s).
    pub task_velocity_aperiodic: Packed,
    /// Force along each task axis (N).
    pub task_force: Packed,
    /// Periodic part (N).
    pub task_force_periodic: Packed,
    /// Aperiodic part (N).
    pub task_force_aperiodic: Packed,
}

impl FieldDocs for Pa {
    const FIELDS: &'static [(&'static str, &'static str)] = &[
        ("joint", "-; the controlled joints' names"),
        ("position", "rad; joint angle (/pa: encoder; /truth: true)"),
        ("position_periodic", "rad; periodic part (PASF)"),
        ("position_aperiodic", "rad; aperiodic part (PASF)"),
        (
            "velocity",
            "rad/s; joint velocity (/pa: measured; /truth: true)",
        ),
        ("velocity_periodic", "rad/s; periodic part"),
        ("velocity_aperiodic", "rad/s; aperiodic part"),
        (
            "force",
            "N m; reaction torque (/pa: RTOB estimate; /truth: the engine's contact forces through J^T)",
        ),
        ("force_periodic", "N m; periodic part"),
        ("force_aperiodic", "N m; aperiodic part"),
        (
            "task_axis",
            "-; the scenario's task axes: [arc] or [x, y, z]; empty when it commands in joint units",
        ),
        (
            "task_position",
            "mm; displacement from the initial posture along each task axis",
        ),
        ("task_position_periodic", "mm; periodic part"),
        ("task_position_aperiodic", "mm; aperiodic part"),
        ("task_velocity", "mm/s; velocity along each task axis"),
        ("task_velocity_periodic", "mm/s; periodic part"),
        ("task_velocity_aperiodic", "mm/s; aperiodic part"),
        ("task_force", "N; force along each task axis"),
        ("task_force_periodic", "N; periodic part"),
        ("task_force_aperiodic", "N; aperiodic part"),
    ];
}

/// `/command`: commands per controlled joint (joint space) and per task axis (task units).
#[derive(Debug, Clone, Default, PartialEq, Encode)]
pub struct Command {
    /// The control in use: the start-up control (e.g. position), then the scenario's.
    pub mode: &'static str,
    /// Periodic position command (absolute angle) (rad).
    pub position_periodic: Packed,
    /// Aperiodic position command (rad).
    pub position_aperiodic: Packed,
    /// Periodic velocity command (rad/s).
    pub velocity_periodic: Packed,
    /// Aperiodic velocity command (rad/s).
    pub velocity_aperiodic: Packed,
    /// Periodic force command (with the wall's preload) (N m).
    pub force_periodic: Packed,
    /// Aperiodic force command (N m).
    pub force_aperiodic: Packed,
    /// Separation frequency of the PASF in use (rad/s).
    pub rho: f64,
    /// The controlled joints' names.
    pub joint: Vec<String>,
    /// The scenario's task axes: [arc] or [x, y, z]; empty when it commands in joint units.
    pub task_axis: Vec<String>,
    /// Periodic displacement command from the initial posture (mm).
    pub task_position_periodic: Packed,
    /// Aperiodic displacement command (mm).
    pub task_position_aperiodic: Packed,
    /// Periodic velocity command (mm/s).
    pub task_velocity_periodic: Packed,
    /// Aperiodic velocity command (mm/s).
    pub task_velocity_aperiodic: Packed,
    /// Periodic force command (with the wall's preload) (N).
    pub task_force_periodic: Packed,
    /// Aperiodic force command (N).
    pub task_force_aperiodic: Packed,
}

impl FieldDocs for Command {
    const FIELDS: &'static [(&'static str, &'static str)] = &[
        (
            "mode",
            "-; the control in use: the start-up control (e.g. position), then the scenario's",
        ),
        (
            "position_periodic",
            "rad; periodic position command (absolute angle)",
        ),
        ("position_aperiodic", "rad; aperiodic position command"),
        ("velocity_periodic", "rad/s; periodic velocity command"),
        ("velocity_aperiodic", "rad/s; aperiodic velocity command"),
        (
            "force_periodic",
            "N m; periodic force command (with the wall's preload)",
        ),
        ("force_aperiodic", "N m; aperiodic force command"),
        ("rho", "rad/s; separation frequency of the PASF in use"),
        ("joint", "-; the controlled joints' names"),
        (
            "task_axis",
            "-; the scenario's task axes: [arc] or [x, y, z]; empty when it commands in joint units",
        ),
        (
            "task_position_periodic",
            "mm; periodic displacement command from the initial posture",
        ),
        (
            "task_position_aperiodic",
            "mm; aperiodic displacement command",
        ),
        ("task_velocity_periodic", "mm/s; periodic velocity command"),
        (
            "task_velocity_aperiodic",
            "mm/s; aperiodic velocity command",
        ),
        (
            "task_force_periodic",
            "N; periodic force command (with the wall's preload)",
        ),
        ("task_force_aperiodic", "N; aperiodic force command"),
    ];
}

/// `/task`: the tool position.
#[derive(Debug, Clone, Default, PartialEq, Encode)]
pub struct Task {
    /// True tool0 position (x, y, z) in frame_id (m).
    pub tool_position: [f64; 3],
    /// Commanded tool0 position (the forward kinematics of the commanded angles) (m).
    pub tool_position_command: [f64; 3],
    /// The frame of the positions (world).
    pub frame_id: &'static str,
    /// True tool0 displacement from its position at the start (mm).
    pub tool_displacement: [f64; 3],
    /// Commanded displacement from the commanded position at the start (mm).
    pub tool_displacement_command: [f64; 3],
}

impl FieldDocs for Task {
    const FIELDS: &'static [(&'static str, &'static str)] = &[
        (
            "tool_position",
            "m; true tool0 position (x, y, z) in frame_id",
        ),
        (
            "tool_position_command",
            "m; commanded tool0 position (the forward kinematics of the commanded angles)",
        ),
        ("frame_id", "-; the frame of the positions (world)"),
        (
            "tool_displacement",
            "mm; true tool0 displacement from its position at the start",
        ),
        (
            "tool_displacement_command",
            "mm; commanded displacement from the commanded position at the start",
        ),
    ];
}

/// `/contact`: ground-truth contact forces, where they act, and the safety monitor's state.
/// `*_point` is the centre of the contact (m, world; NaN without contact), `*_link` the URDF
/// link that carried most of it (`tool0` for the probe; empty without contact).
#[derive(Debug, Clone, Default, PartialEq, Encode)]
pub struct Contact {
    /// Normal contact force between the wall and the arm (physics engine, >= 0) (N).
    pub wall_force: f64,
    /// Force between the operator's hand and the arm (physics engine, >= 0) (N).
    pub operator_force: f64,
    /// True once the safety monitor has stopped the arm.
    pub protective_stop: bool,
    /// Centre of the wall's contact, world (NaN without contact) (m).
    pub wall_point: [f64; 3],
    /// URDF link that carried most of the wall's force.
    pub wall_link: String,
    /// Centre of the operator's contact, world (NaN without contact) (m).
    pub operator_point: [f64; 3],
    /// URDF link that carried most of the operator's force.
    pub operator_link: String,
    /// The wall's net force on the arm, world (x, y, z) (N).
    pub wall_force_vector: [f64; 3],
    /// The operator's net force on the arm, world (x, y, z) (N).
    pub operator_force_vector: [f64; 3],
    /// Wall_force through the safety monitor's 500 Hz force sensor (N).
    pub wall_force_sensed: f64,
    /// Operator_force through the safety monitor's 500 Hz force sensor (N).
    pub operator_force_sensed: f64,
    /// Per contact slot (4): the environment's body (wall, operator; empty: none).
    pub contact_body: Vec<String>,
    /// Per contact: the URDF link it is on.
    pub contact_link: Vec<String>,
    /// Per contact: where its force acts, world (x, y, z per contact) (m).
    pub contact_point: Packed,
    /// Per contact: unit normal from the body into the arm, world (x, y, z per contact).
    pub contact_normal: Packed,
    /// Per contact: its force on the arm, normal and friction, world (x, y, z per contact) (N).
    pub contact_force: Packed,
    /// Per contact: penetration depth (m).
    pub contact_depth: Packed,
}

impl FieldDocs for Contact {
    const FIELDS: &'static [(&'static str, &'static str)] = &[
        (
            "wall_force",
            "N; normal contact force between the wall and the arm (physics engine, >= 0)",
        ),
        (
            "operator_force",
            "N; force between the operator's hand and the arm (physics engine, >= 0)",
        ),
        (
            "protective_stop",
            "-; true once the safety monitor has stopped the arm",
        ),
        (
            "wall_point",
            "m; centre of the wall's contact, world (NaN without contact)",
        ),
        (
            "wall_link",
            "-; URDF link that carried most of the wall's force",
        ),
        (
            "operator_point",
            "m; centre of the operator's contact, world (NaN without contact)",
        ),
        (
            "operator_link",
            "-; URDF link that carried most of the operator's force",
        ),
        (
            "wall_force_vector",
            "N; the wall's net force on the arm, world (x, y, z)",
        ),
        (
            "operator_force_vector",
            "N; the operator's net force on the arm, world (x, y, z)",
        ),
        (
            "wall_force_sensed",
            "N; wall_force through the safety monitor's 500 Hz force sensor",
        ),
        (
            "operator_force_sensed",
            "N; operator_force through the safety monitor's 500 Hz force sensor",
        ),
        (
            "contact_body",
            "-; per contact slot (4): the environment's body (wall, operator; empty: none)",
        ),
        ("contact_link", "-; per contact: the URDF link it is on"),
        (
            "contact_point",
            "m; per contact: where its force acts, world (x, y, z per contact)",
        ),
        (
            "contact_normal",
            "-; per contact: unit normal from the body into the arm, world (x, y, z per contact)",
        ),
        (
            "contact_force",
            "N; per contact: its force on the arm, normal and friction, world (x, y, z per contact)",
        ),
        ("contact_depth", "m; per contact: penetration depth"),
    ];
}

/// `/signals`: the named signals a user's controller declared (its estimates, its P/A parts),
/// one value per name every tick. Only a run whose controller declares signals has the topic.
#[derive(Debug, Clone, Default, PartialEq, Encode)]
pub struct ControllerSignals {
    /// The signals' names, as the controller declared them.
    pub name: Vec<String>,
    /// Each signal's unit, as the controller declared it.
    pub unit: Vec<String>,
    /// Each signal's value at this tick, in its unit.
    pub value: Packed,
}

impl FieldDocs for ControllerSignals {
    const FIELDS: &'static [(&'static str, &'static str)] = &[
        (
            "name",
            "-; the signals' names, as the controller declared them",
        ),
        (
            "unit",
            "-; each signal's unit, as the controller declared it",
        ),
        (
            "value",
            "as unit; each signal's value at this tick, in its unit",
        ),
    ];
}
