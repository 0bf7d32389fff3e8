//! Message types of the recording: the custom per-tick topics (protobuf, derived with
//! `foxglove::Encode`), the `/robot_description` string and the conversions to the Foxglove
//! schemas used for `/tf` and `/scene`.
//!
//! Field names are the contract (docs/interfaces.md, "Recording (MCAP)"). Field numbers follow the
//! declaration order (that is how the derive assigns them); the schema stored in every file says
//! which number is which, and [`super::read`] decodes by name through that schema, so a reader
//! never depends on the order below.
//!
//! - [`wire`]: the packed protobuf encoding of repeated doubles ([`Packed`]);
//! - [`messages`]: the custom messages and their fields' units ([`FieldDocs`]);
//! - [`descriptor`]: the schemas as stored in a file ([`SchemaDef`], [`custom_schema`]) and the
//!   `/robot_description` string;
//! - [`foxglove`]: the robot's poses and shapes as Foxglove `/tf` and `/scene` messages.

pub mod descriptor;
pub mod foxglove;
pub mod messages;
pub mod wire;

pub use descriptor::{
    PACKAGE, ROBOT_DESCRIPTION_SCHEMA, SchemaDef, custom_schema, decode_ros1_string,
    encode_ros1_string, foxglove_schema, robot_description_schema,
};
pub use foxglove::{TfLayout, TfSource, scene_update, timestamp};
pub use messages::{Command, Contact, ControllerSignals, FieldDocs, Joints, Pa, Task};
pub use wire::Packed;
