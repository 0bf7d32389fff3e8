//! The decoder against hand-built schemas and messages, and its errors in one-line messages.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::PathBuf;

use super::*;
use crate::record::schema::{Command, Pa, Packed, custom_schema};
use crate::record::topics;
use foxglove::Encode;
use prost_reflect::prost::Message;
use prost_reflect::prost_types::field_descriptor_proto::{Label, Type};
use prost_reflect::prost_types::{
    DescriptorProto, EnumDescriptorProto, EnumValueDescriptorProto, FieldDescriptorProto,
    FileDescriptorProto, FileDescriptorSet,
};

const SCALARS: [(&str, Type); 13] = [
    ("d", Type::Double),
    ("f", Type::Float),
    ("i32", Type::Int32),
    ("i64", Type::Int64),
    ("u32", Type::Uint32),
    ("u64", Type::Uint64),
    ("s32", Type::Sint32),
    ("s64", Type::Sint64),
    ("fx32", Type::Fixed32),
    ("fx64", Type::Fixed64),
    ("sfx32", Type::Sfixed32),
    ("sfx64", Type::Sfixed64),
    ("b", Type::Bool),
];

/// `t.All`: a field of every scalar kind, an enum, strings, repeated numbers, and bytes and
/// message fields (which become no column).
fn every_kind_schema() -> Vec<u8> {
    let field = |name: &str, number: usize, ty: Type, repeated: bool| FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number as i32),
        label: Some(if repeated {
            Label::Repeated
        } else {
            Label::Optional
        } as i32),
        r#type: Some(ty as i32),
        ..Default::default()
    };
    let mut fields: Vec<_> = SCALARS
        .iter()
        .enumerate()
        .map(|(i, &(name, ty))| field(name, i + 1, ty, false))
        .collect();
    fields.extend([
        FieldDescriptorProto {
            type_name: Some(".t.Mode".into()),
            ..field("e", 14, Type::Enum, false)
        },
        field("text", 15, Type::String, false),
        field("labels", 16, Type::String, true),
        field("values", 17, Type::Double, true),
        field("ints", 18, Type::Sint32, true),
        field("blob", 19, Type::Bytes, false),
        FieldDescriptorProto {
            type_name: Some(".t.All".into()),
            ..field("child", 20, Type::Message, false)
        },
    ]);
    let value = |name: &str, number| EnumValueDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        ..Default::default()
    };
    let file = FileDescriptorProto {
        name: Some("t/all.proto".into()),
        package: Some("t".into()),
        syntax: Some("proto3".into()),
        message_type: vec![DescriptorProto {
            name: Some("All".into()),
            field: fields,
            ..Default::default()
        }],
        enum_type: vec![EnumDescriptorProto {
            name: Some("Mode".into()),
            value: vec![value("MODE_A", 0), value("MODE_B", 7)],
            ..Default::default()
        }],
        ..Default::default()
    };
    FileDescriptorSet { file: vec![file] }.encode_to_vec()
}

fn builder(schema: &[u8], name: &str) -> TableBuilder {
    TableBuilder::new("/t", message_descriptor(schema, name).unwrap(), 0)
}

#[test]
fn every_field_kind_becomes_a_column_and_absent_fields_their_default() {
    let schema = every_kind_schema();
    let desc = message_descriptor(&schema, "t.All").unwrap();
    let mut full = DynamicMessage::new(desc.clone());
    let scalars = [
        Value::F64(1.5),
        Value::F32(0.25),
        Value::I32(-3),
        Value::I64(-(1 << 40)),
        Value::U32(u32::MAX),
        Value::U64(1 << 40),
        Value::I32(-5),
        Value::I64(-6),
        Value::U32(7),
        Value::U64(8),
        Value::I32(-9),
        Value::I64(-10),
        Value::Bool(true),
    ];
    for ((name, _), v) in SCALARS.iter().zip(scalars) {
        full.set_field_by_name(name, v);
    }
    full.set_field_by_name("e", Value::EnumNumber(7));
    full.set_field_by_name("text", Value::String("alpha".into()));
    let strings = |s: &[&str]| Value::List(s.iter().map(|&s| Value::String(s.into())).collect());
    full.set_field_by_name("labels", strings(&["a", "b"]));
    let doubles = Value::List([1.0, 2.0, 3.0].map(Value::F64).to_vec());
    full.set_field_by_name("values", doubles);
    full.set_field_by_name("ints", Value::List(vec![Value::I32(-1), Value::I32(2)]));
    full.set_field_by_name("blob", Value::Bytes(vec![1, 2, 3].into()));
    let mut child = DynamicMessage::new(desc.clone());
    child.set_field_by_name("d", Value::F64(9.0));
    full.set_field_by_name("child", Value::Message(child));
    // Every scalar and the text absent; other labels (only the first message's are kept).
    let mut sparse = DynamicMessage::new(desc);
    let doubles = Value::List([4.0, 5.0, 6.0].map(Value::F64).to_vec());
    sparse.set_field_by_name("values", doubles);
    sparse.set_field_by_name("ints", Value::List(vec![Value::I32(3), Value::I32(-4)]));
    sparse.set_field_by_name("labels", strings(&["x"]));

    let mut b = builder(&schema, "t.All");
    b.push(10, &full.encode_to_vec()).unwrap();
    b.push(20, &sparse.encode_to_vec()).unwrap();
    b.push(30, &full.encode_to_vec()).unwrap();
    let table = b.build();
    assert_eq!(table.schema_name, "t.All");
    assert_eq!(table.time_ns, [10, 20, 30]);
    let expect = [
        1.5,
        0.25,
        -3.0,
        -(2f64.powi(40)),
        f64::from(u32::MAX),
        2f64.powi(40),
        -5.0,
        -6.0,
        7.0,
        8.0,
        -9.0,
        -10.0,
        1.0,
    ];
    for ((name, _), want) in SCALARS.iter().zip(expect) {
        let col = &table.columns[*name];
        assert_eq!(
            (col.width, &col.values[..]),
            (1, &[want, 0.0, want][..]),
            "{name}"
        );
    }
    assert_eq!(table.columns["e"].values, [7.0, 0.0, 7.0]);
    assert_eq!(table.columns["values"].width, 3);
    assert_eq!(table.columns["values"].row(1), [4.0, 5.0, 6.0]);
    assert_eq!(
        table.columns["ints"].values,
        [-1.0, 2.0, 3.0, -4.0, -1.0, 2.0]
    );
    let text = &table.text["text"];
    assert_eq!(
        (text.get(0), text.get(1), text.get(2)),
        ("alpha", "", "alpha")
    );
    assert_eq!(text.dictionary, ["alpha", ""]);
    assert_eq!(table.labels["labels"], ["a", "b"]);
    assert!(table.column("blob").is_none() && table.column("child").is_none());
    assert!(!table.field_names().contains(&"blob"));
}

#[test]
fn a_derived_message_decodes_by_name() {
    let names: Vec<String> = message_descriptor(&custom_schema::<Pa>().data, "patwin.Pa")
        .unwrap()
        .fields()
        .map(|f| f.name().to_string())
        .collect();
    assert_eq!(names[..3], ["joint", "position", "position_periodic"]);

    let schema = custom_schema::<Command>();
    let mut b = builder(&schema.data, &schema.name);
    let mut buf = Vec::new();
    let msg = Command {
        mode: "pvaf",
        position_periodic: Packed(vec![1.5, -2.0]),
        rho: 3.25,
        ..Default::default()
    };
    msg.encode(&mut buf).unwrap();
    b.push(1, &buf).unwrap();
    buf.clear();
    Command::default().encode(&mut buf).unwrap();
    let err = b.push(2, &buf).unwrap_err().to_string();
    assert!(
        err.contains("/t") && err.contains("position_periodic has 0 values"),
        "{err}"
    );
    let table = b.build();
    assert_eq!(table.text["mode"].get(0), "pvaf");
    assert_eq!(table.columns["position_periodic"].row(0), [1.5, -2.0]);
    assert_eq!(table.columns["rho"].values, [3.25]);
    // An empty array in the first message: one 0 per message, as for an absent scalar.
    assert_eq!(table.columns["force_aperiodic"].width, 1);
    assert_eq!(table.columns["force_aperiodic"].values, [0.0]);
}

#[test]
fn bad_schemas_and_messages_are_errors_not_panics() {
    let err = message_descriptor(b"\x0a\x20\x01\x02", "patwin.Pa")
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a valid protobuf descriptor set"), "{err}");
    let err = message_descriptor(&custom_schema::<Pa>().data, "patwin.Nope")
        .unwrap_err()
        .to_string();
    assert!(err.contains("does not define message patwin.Nope"), "{err}");

    let schema = every_kind_schema();
    let mut b = builder(&schema, "t.All");
    // Garbage; a length past the end; an end-group tag; a double sent as a varint.
    for bytes in [
        &[0xffu8; 12][..],
        &[0x8a, 0x01, 0x20, 1, 2],
        &[0x0b],
        &[0x08, 0x01],
    ] {
        let err = b.push(1, bytes).unwrap_err().to_string();
        assert!(
            err.starts_with("/t: malformed message at t = 1 ns"),
            "{err}"
        );
    }
}

/// An MCAP file with one protobuf channel `/pa` of schema `patwin.Pa`.
fn write_mcap(name: &str, schema: &[u8], message: &[u8]) -> PathBuf {
    let path = std::env::temp_dir().join(format!("patwin-read-{}-{name}.mcap", std::process::id()));
    let file = std::io::BufWriter::new(File::create(&path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let schema = w.add_schema("patwin.Pa", "protobuf", schema).unwrap();
    let channel = w
        .add_channel(schema, topics::PA, "protobuf", &BTreeMap::new())
        .unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: channel,
        sequence: 0,
        log_time: 5,
        publish_time: 5,
    };
    w.write_to_known_channel(&header, message).unwrap();
    w.finish().unwrap();
    path
}

#[test]
fn a_file_with_a_bad_schema_or_message_is_an_error_naming_it() {
    let pa = custom_schema::<Pa>().data;
    for (name, schema, message, want) in [
        (
            "schema",
            &b"not a descriptor"[..],
            &[][..],
            "descriptor set",
        ),
        ("message", &pa, &[0x12, 0x09, 0, 0][..], "malformed message"),
    ] {
        let path = write_mcap(name, schema, message);
        let err = read_recording(&path, &[topics::PA])
            .unwrap_err()
            .to_string();
        std::fs::remove_file(&path).unwrap();
        let file = path.file_name().unwrap().to_str().unwrap();
        assert!(err.contains(file) && err.contains(want), "{err}");
    }
    let mut buf = Vec::new();
    let msg = Pa {
        joint: vec!["j1".into()],
        force: Packed(vec![2.5]),
        ..Default::default()
    };
    msg.encode(&mut buf).unwrap();
    let path = write_mcap("good", &pa, &buf);
    let series = read_series(&path, topics::PA, "force");
    let table = read_recording(&path, &[topics::PA]).unwrap().tables[topics::PA].clone();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(series.unwrap(), [(5, vec![2.5])]);
    assert_eq!(table.labels["joint"], ["j1"]);
    assert_eq!(table.columns["position"].values, [0.0]);
}
