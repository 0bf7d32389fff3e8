//! Message types of the recording: the custom per-tick topics (protobuf, derived with
//! `foxglove::Encode`), the `/robot_description` string and the conversions to the Foxglove
//! schemas used for `/tf` and `/scene`.
//!
//! Field names are the contract (docs/interfaces.md, "Recording (MCAP)"). Field numbers follow the
//! declaration order (that is how the derive assigns them); the schema stored in every file says
//! which number is which, and [`super::read`] decodes by name through that schema, so a reader
//! never depends on the order below.

use std::collections::BTreeMap;

use foxglove::Encode;
use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, FrameTransforms, Pose, Quaternion,
    SceneEntity as FgEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, Timestamp, Vector3,
    scene_entity_deletion,
};
use foxglove::prost_types::{
    FileDescriptorProto, FileDescriptorSet, SourceCodeInfo, source_code_info,
};
use nalgebra::Isometry3;

use super::tick::{SceneEntity, SceneShape};

/// Protobuf package of the custom schemas: the schema names are `patwin.Joints`, `patwin.Pa`, ...
pub const PACKAGE: &str = "patwin";

/// A repeated double field written packed (one tag and length, then the values), as proto3
/// packs repeated scalars by default; the derive writes each value with its own tag. Readers
/// accept both; packed is 8 bytes a value instead of 9 and decodes in one pass.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Packed(pub Vec<f64>);

impl std::ops::Deref for Packed {
    type Target = Vec<f64>;
    fn deref(&self) -> &Vec<f64> {
        &self.0
    }
}

impl std::ops::DerefMut for Packed {
    fn deref_mut(&mut self) -> &mut Vec<f64> {
        &mut self.0
    }
}

impl foxglove::protobuf::ProtobufField for Packed {
    fn field_type() -> foxglove::prost_types::field_descriptor_proto::Type {
        foxglove::prost_types::field_descriptor_proto::Type::Double
    }

    fn wire_type() -> u32 {
        2 // length-delimited
    }

    fn repeating() -> bool {
        true
    }

    fn write_tagged(&self, field_number: u32, buf: &mut impl bytes::BufMut) {
        // proto3: an empty repeated field is not written.
        if self.0.is_empty() {
            return;
        }
        put_varint(u64::from((field_number << 3) | Self::wire_type()), buf);
        self.write(buf);
    }

    fn write(&self, buf: &mut impl bytes::BufMut) {
        put_varint(8 * self.0.len() as u64, buf);
        for v in &self.0 {
            buf.put_f64_le(*v);
        }
    }

    fn encoded_len(&self) -> usize {
        let n = 8 * self.0.len();
        foxglove::protobuf::encoded_len_varint(n as u64) + n
    }

    fn encoded_len_tagged(&self, field_number: u32) -> usize {
        if self.0.is_empty() {
            return 0;
        }
        let tag = u64::from((field_number << 3) | Self::wire_type());
        foxglove::protobuf::encoded_len_varint(tag) + self.encoded_len()
    }
}

/// Protobuf's base-128 varint.
fn put_varint(mut v: u64, buf: &mut impl bytes::BufMut) {
    while v >= 0x80 {
        buf.put_u8((v as u8) | 0x80);
        v >>= 7;
    }
    buf.put_u8(v as u8);
}

/// Units and meaning of each field of a custom message, in declaration order: written into the
/// schema as the fields' comments (`SourceCodeInfo`), so a reader of the file sees them, and
/// quoted by the README's topic table. Each text starts with the unit (`-` for none).
pub trait FieldDocs {
    const FIELDS: &'static [(&'static str, &'static str)];
}

/// `/joints`: per joint of the arm, URDF joint order.
#[derive(Debug, Clone, Default, PartialEq, Encode)]
pub struct Joints {
    pub name: Vec<String>,
    pub position: Packed,
    pub velocity: Packed,
    pub velocity_measured: Packed,
    pub torque: Packed,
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
    pub joint: Vec<String>,
    pub position: Packed,
    pub position_periodic: Packed,
    pub position_aperiodic: Packed,
    pub velocity: Packed,
    pub velocity_periodic: Packed,
    pub velocity_aperiodic: Packed,
    pub force: Packed,
    pub force_periodic: Packed,
    pub force_aperiodic: Packed,
    pub task_axis: Vec<String>,
    pub task_position: Packed,
    pub task_position_periodic: Packed,
    pub task_position_aperiodic: Packed,
    pub task_velocity: Packed,
    pub task_velocity_periodic: Packed,
    pub task_velocity_aperiodic: Packed,
    pub task_force: Packed,
    pub task_force_periodic: Packed,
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
    pub mode: &'static str,
    pub position_periodic: Packed,
    pub position_aperiodic: Packed,
    pub velocity_periodic: Packed,
    pub velocity_aperiodic: Packed,
    pub force_periodic: Packed,
    pub force_aperiodic: Packed,
    pub rho: f64,
    pub joint: Vec<String>,
    pub task_axis: Vec<String>,
    pub task_position_periodic: Packed,
    pub task_position_aperiodic: Packed,
    pub task_velocity_periodic: Packed,
    pub task_velocity_aperiodic: Packed,
    pub task_force_periodic: Packed,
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
    pub tool_position: [f64; 3],
    pub tool_position_command: [f64; 3],
    pub frame_id: &'static str,
    pub tool_displacement: [f64; 3],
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
    pub wall_force: f64,
    pub operator_force: f64,
    pub protective_stop: bool,
    pub wall_point: [f64; 3],
    pub wall_link: String,
    pub operator_point: [f64; 3],
    pub operator_link: String,
    pub wall_force_vector: [f64; 3],
    pub operator_force_vector: [f64; 3],
    pub wall_force_sensed: f64,
    pub operator_force_sensed: f64,
    pub contact_body: Vec<String>,
    pub contact_link: Vec<String>,
    pub contact_point: Packed,
    pub contact_normal: Packed,
    pub contact_force: Packed,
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

/// A schema as stored in the MCAP file.
#[derive(Debug, Clone)]
pub struct SchemaDef {
    pub name: String,
    pub encoding: &'static str,
    pub message_encoding: &'static str,
    pub data: Vec<u8>,
}

/// The schema of a derived message type, placed in the `patwin` protobuf package.
///
/// The derive names the package after the struct (`pa.Pa`); we take its message descriptor
/// and file it under one package so that the schema names read `patwin.Pa`, `patwin.Joints`, ...
// (`ProtobufField` stays unimported here: in scope, it would make the derive's own
// `self.encoded_len()` calls ambiguous.)
///
/// Each field carries its [`FieldDocs`] text as its comment (`SourceCodeInfo`), unit first.
pub fn custom_schema<T: foxglove::protobuf::ProtobufField + Encode + FieldDocs>() -> SchemaDef {
    let message = <T as foxglove::protobuf::ProtobufField>::message_descriptor()
        .expect("derived messages have a descriptor");
    let short = message.name.clone().expect("derived messages are named");
    let location = |path: Vec<i32>, comment: &str| source_code_info::Location {
        path,
        span: vec![0, 0, 0],
        trailing_comments: Some(format!(" {comment}")),
        ..Default::default()
    };
    // Paths: 4 = FileDescriptorProto.message_type, 2 = DescriptorProto.field.
    let mut locations = Vec::new();
    for (i, field) in message.field.iter().enumerate() {
        let name = field.name();
        let doc = T::FIELDS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, d)| *d)
            .unwrap_or_else(|| panic!("{short}.{name} has no FieldDocs entry"));
        locations.push(location(vec![4, 0, 2, i as i32], doc));
    }
    let file = FileDescriptorProto {
        name: Some(format!("{PACKAGE}/{short}.proto")),
        package: Some(PACKAGE.to_string()),
        syntax: Some("proto3".to_string()),
        message_type: vec![message],
        source_code_info: Some(SourceCodeInfo {
            location: locations,
        }),
        ..Default::default()
    };
    let set = FileDescriptorSet { file: vec![file] };
    SchemaDef {
        name: format!("{PACKAGE}.{short}"),
        encoding: "protobuf",
        message_encoding: "protobuf",
        data: foxglove::protobuf::prost_file_descriptor_set_to_vec(&set),
    }
}

/// The schema of a Foxglove well-known message (`foxglove.FrameTransforms`, ...).
pub fn foxglove_schema<T: Encode>() -> SchemaDef {
    let schema = T::get_schema().expect("foxglove messages have a schema");
    SchemaDef {
        name: schema.name,
        encoding: "protobuf",
        message_encoding: "protobuf",
        data: schema.data.into_owned(),
    }
}

/// Name of the `/robot_description` schema. Foxglove's 3D panel loads a URDF from the topic
/// named `/robot_description` whatever its schema, and offers any topic whose schema is
/// `std_msgs/String` (or `std_msgs/msg/String`) as the source of a custom URDF layer; it reads
/// the message's `data` field. A ROS 1 `std_msgs/String` satisfies both.
pub const ROBOT_DESCRIPTION_SCHEMA: &str = "std_msgs/String";

/// The `/robot_description` schema: the ROS 1 message definition of `std_msgs/String`.
pub fn robot_description_schema() -> SchemaDef {
    SchemaDef {
        name: ROBOT_DESCRIPTION_SCHEMA.to_string(),
        encoding: "ros1msg",
        message_encoding: "ros1",
        data: b"string data".to_vec(),
    }
}

/// ROS 1 serialization of a `std_msgs/String`: u32 little-endian length, then the bytes.
pub fn encode_ros1_string(text: &str, out: &mut Vec<u8>) {
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
}

/// Inverse of [`encode_ros1_string`].
pub fn decode_ros1_string(data: &[u8]) -> Option<String> {
    let len = u32::from_le_bytes(data.get(..4)?.try_into().ok()?) as usize;
    let bytes = data.get(4..4usize.checked_add(len)?)?;
    String::from_utf8(bytes.to_vec()).ok()
}

/// A Foxglove timestamp from simulation nanoseconds.
pub fn timestamp(time_ns: u64) -> Timestamp {
    let sec = (time_ns / 1_000_000_000).min(u32::MAX as u64) as u32;
    Timestamp::new(sec, (time_ns % 1_000_000_000) as u32)
}

fn vector3(v: &nalgebra::Vector3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(iso: &Isometry3<f64>) -> Quaternion {
    let q = iso.rotation.quaternion();
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn pose(iso: &Isometry3<f64>) -> Pose {
    Pose {
        position: Some(vector3(&iso.translation.vector)),
        orientation: Some(quaternion(iso)),
    }
}

fn color(rgba: &[f64; 4]) -> Color {
    Color {
        r: rgba[0],
        g: rgba[1],
        b: rgba[2],
        a: rgba[3],
    }
}

/// Where each `/tf` transform comes from: the frame pair and how its pose is computed from the
/// world poses of a tick.
#[derive(Debug, Clone, PartialEq)]
pub enum TfSource {
    /// world -> link `i` (pose `links[i]`).
    WorldToLink(usize),
    /// link `parent` -> link `child` (pose `links[parent]⁻¹ · links[child]`).
    LinkToLink { parent: usize, child: usize },
    /// Identity (the base frame when it is not itself a URDF link).
    Identity,
    /// world -> "operator".
    Operator,
    /// world -> "wall".
    Wall,
}

/// The `/tf` layout of a recording: one transform per entry, frames named after the URDF links.
#[derive(Debug, Clone)]
pub struct TfLayout {
    pub entries: Vec<(String, String, TfSource)>,
}

impl TfLayout {
    /// Builds the tree Foxglove needs to draw the URDF: world -> base frame, then every link
    /// from its URDF parent link (so that the tree agrees with the one the URDF layer builds from
    /// the joints), and world -> "operator", world -> "wall" for the bodies the scenario has.
    ///
    /// The parent of a link is read from the URDF's `<joint>` elements; when the URDF cannot be
    /// parsed or a link's parent is not among `link_names`, the previous link of the list is used
    /// (a serial chain). Poses stay right in every case, since each transform is computed from
    /// the world poses of both frames.
    pub fn new(
        urdf_text: &str,
        link_names: &[String],
        base_frame: &str,
        operator: bool,
        wall: bool,
    ) -> TfLayout {
        let parents = urdf_parents(urdf_text);
        let index: BTreeMap<&str, usize> = link_names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        let mut entries = Vec::new();
        if link_names.is_empty() {
            entries.push(("world".into(), base_frame.into(), TfSource::Identity));
        } else {
            entries.push(("world".into(), base_frame.into(), TfSource::WorldToLink(0)));
            if link_names[0] != base_frame {
                entries.push((base_frame.into(), link_names[0].clone(), TfSource::Identity));
            }
        }
        for (child, name) in link_names.iter().enumerate().skip(1) {
            let parent = parents
                .get(name.as_str())
                .and_then(|p| index.get(p.as_str()).copied())
                .filter(|&p| p != child)
                .unwrap_or(child - 1);
            entries.push((
                link_names[parent].clone(),
                name.clone(),
                TfSource::LinkToLink { parent, child },
            ));
        }
        if operator {
            entries.push(("world".into(), "operator".into(), TfSource::Operator));
        }
        if wall {
            entries.push(("world".into(), "wall".into(), TfSource::Wall));
        }
        TfLayout { entries }
    }

    /// A `FrameTransforms` message with every frame pair and identity poses, to be updated in
    /// place by [`TfLayout::update`] (no allocation per tick).
    pub fn template(&self) -> FrameTransforms {
        FrameTransforms {
            transforms: self
                .entries
                .iter()
                .map(|(parent, child, _)| FrameTransform {
                    timestamp: Some(timestamp(0)),
                    parent_frame_id: parent.clone(),
                    child_frame_id: child.clone(),
                    translation: Some(Vector3::default()),
                    rotation: Some(Quaternion {
                        w: 1.0,
                        ..Default::default()
                    }),
                })
                .collect(),
        }
    }

    /// Writes the poses of one tick into `msg` (made by [`TfLayout::template`]).
    pub fn update(&self, msg: &mut FrameTransforms, time_ns: u64, poses: &super::tick::Poses) {
        let stamp = timestamp(time_ns);
        for ((_, _, source), tf) in self.entries.iter().zip(msg.transforms.iter_mut()) {
            let iso = match source {
                TfSource::WorldToLink(i) => poses.links[*i],
                TfSource::LinkToLink { parent, child } => {
                    poses.links[*parent].inv_mul(&poses.links[*child])
                }
                TfSource::Identity => Isometry3::identity(),
                TfSource::Operator => poses.operator,
                TfSource::Wall => poses.wall,
            };
            tf.timestamp = Some(stamp);
            tf.translation = Some(vector3(&iso.translation.vector));
            tf.rotation = Some(quaternion(&iso));
        }
    }
}

/// child link -> parent link, from the URDF's joints (empty when the text does not parse).
fn urdf_parents(urdf_text: &str) -> BTreeMap<String, String> {
    let mut parents = BTreeMap::new();
    let Ok(doc) = roxmltree::Document::parse(urdf_text) else {
        return parents;
    };
    for joint in doc.descendants().filter(|n| n.has_tag_name("joint")) {
        let link_of = |tag: &str| {
            joint
                .children()
                .find(|c| c.has_tag_name(tag))
                .and_then(|c| c.attribute("link"))
                .map(str::to_string)
        };
        if let (Some(parent), Some(child)) = (link_of("parent"), link_of("child")) {
            parents.insert(child, parent);
        }
    }
    parents
}

/// A `/scene` update: every entity (replacing those with the same id) and a deletion for each
/// id of `previous` that is gone.
pub fn scene_update(
    time_ns: u64,
    entities: &[SceneEntity],
    previous: &[SceneEntity],
) -> SceneUpdate {
    let stamp = timestamp(time_ns);
    let deletions = previous
        .iter()
        .filter(|old| !entities.iter().any(|e| e.id == old.id))
        .map(|old| SceneEntityDeletion {
            timestamp: Some(stamp),
            r#type: scene_entity_deletion::Type::MatchingId as i32,
            id: old.id.clone(),
        })
        .collect();
    let entities = entities
        .iter()
        .map(|e| {
            let mut entity = FgEntity {
                timestamp: Some(stamp),
                frame_id: e.frame_id.clone(),
                id: e.id.clone(),
                // Follow the entity's frame ("operator", "wall") as /tf moves it.
                frame_locked: true,
                ..Default::default()
            };
            match e.shape {
                SceneShape::Cube { size } => entity.cubes.push(CubePrimitive {
                    pose: Some(pose(&e.pose)),
                    size: Some(Vector3 {
                        x: size[0],
                        y: size[1],
                        z: size[2],
                    }),
                    color: Some(color(&e.rgba)),
                }),
                SceneShape::Sphere { diameter } => entity.spheres.push(SpherePrimitive {
                    pose: Some(pose(&e.pose)),
                    size: Some(Vector3 {
                        x: diameter,
                        y: diameter,
                        z: diameter,
                    }),
                    color: Some(color(&e.rgba)),
                }),
            }
            entity
        })
        .collect();
    SceneUpdate {
        deletions,
        entities,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parents_follow_the_urdf() {
        let urdf = r#"<robot name="r">
            <link name="base_link"/><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="revolute"><parent link="base_link"/><child link="a"/></joint>
            <joint name="j2" type="revolute"><parent link="a"/><child link="b"/></joint>
            <joint name="j3" type="fixed"><parent link="a"/><child link="c"/></joint>
        </robot>"#;
        let names: Vec<String> = ["base_link", "a", "b", "c"].map(String::from).to_vec();
        let layout = TfLayout::new(urdf, &names, "base_link", true, true);
        let pairs: Vec<(&str, &str)> = layout
            .entries
            .iter()
            .map(|(p, c, _)| (p.as_str(), c.as_str()))
            .collect();
        assert_eq!(
            pairs,
            [
                ("world", "base_link"),
                ("base_link", "a"),
                ("a", "b"),
                ("a", "c"),
                ("world", "operator"),
                ("world", "wall")
            ]
        );
        // Without an operator and a wall, their frames are not in the tree.
        let bare = TfLayout::new(urdf, &names, "base_link", false, false);
        assert!(
            bare.entries
                .iter()
                .all(|(_, c, _)| c != "operator" && c != "wall")
        );
        assert_eq!(bare.entries.len(), 4);
    }

    /// Repeated doubles are written packed, an empty one not at all, and the message reads back
    /// through the schema stored beside it (prost-reflect, as `patwin plot` reads it).
    #[test]
    fn packed_doubles_round_trip_through_the_stored_schema() {
        use prost_reflect::{DescriptorPool, DynamicMessage, Value};
        let msg = Joints {
            name: vec!["a".into(), "b".into()],
            position: Packed(vec![1.5, -2.25]),
            velocity: Packed(vec![]),
            torque: Packed(vec![f64::MAX, 0.0]),
            ..Joints::default()
        };
        let mut buf = Vec::new();
        msg.encode(&mut buf).unwrap();
        assert_eq!(buf.len(), msg.encoded_len().unwrap());
        // name: 2 x (tag, len, 1 byte); position: tag, len 16, 16 bytes; torque likewise.
        assert_eq!(buf.len(), 2 * 3 + 2 * (2 + 16));
        let schema = custom_schema::<Joints>();
        let pool = DescriptorPool::decode(&schema.data[..]).unwrap();
        let desc = pool.get_message_by_name("patwin.Joints").unwrap();
        let back = DynamicMessage::decode(desc, &buf[..]).unwrap();
        let doubles = |field: &str| -> Vec<f64> {
            match &*back.get_field_by_name(field).unwrap() {
                Value::List(l) => l.iter().map(|v| v.as_f64().unwrap()).collect(),
                other => panic!("{field}: {other:?}"),
            }
        };
        assert_eq!(doubles("position"), [1.5, -2.25]);
        assert_eq!(doubles("velocity"), Vec::<f64>::new());
        assert_eq!(doubles("torque"), [f64::MAX, 0.0]);
    }

    #[test]
    fn ros1_string_round_trips() {
        let mut buf = Vec::new();
        encode_ros1_string("<robot/>", &mut buf);
        assert_eq!(decode_ros1_string(&buf).as_deref(), Some("<robot/>"));
        assert_eq!(decode_ros1_string(&buf[..5]), None);
    }
}
