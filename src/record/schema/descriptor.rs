//! The schemas as stored in a recording: the custom messages filed under one protobuf package
//! with their fields' units as comments, the Foxglove schemas, and `/robot_description`'s ROS 1
//! string.

use foxglove::Encode;
use foxglove::prost_types::{
    FileDescriptorProto, FileDescriptorSet, SourceCodeInfo, source_code_info,
};

use super::messages::FieldDocs;

/// Protobuf package of the custom schemas: the schema names are `patwin.Joints`, `patwin.Pa`, ...
pub const PACKAGE: &str = "patwin";

/// A schema as stored in the MCAP file.
#[derive(Debug, Clone)]
pub struct SchemaDef {
    /// Schema name (e.g. `patwin.Pa`).
    pub name: String,
    /// Schema encoding (`protobuf`, or `ros1msg` for `/robot_description`).
    pub encoding: &'static str,
    /// Encoding of its messages (`protobuf` or `ros1`).
    pub message_encoding: &'static str,
    /// The schema itself (a serialized `FileDescriptorSet`).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::schema::{Joints, Packed};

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
