//! Reading recordings back: a summary from the file's summary section ([`summarize`]), and the
//! custom per-tick topics decoded into columns ([`read_recording`], [`read_series`]) for tests
//! and for `patwin plot`.
//!
//! Decoding is by field name through the protobuf schema stored in the file (a
//! `FileDescriptorSet`, read with `prost-reflect`), streaming the file once: memory is what the
//! columns need (8 bytes per number), and a minute of a six-joint run (hundreds of MB, tens of
//! millions of numbers) loads in seconds.
//!
//! Every failure is an `Err` naming the file (not an MCAP file, truncated, not finalized, no such
//! topic or field, malformed message), never a panic.
//!
//! - [`summary`]: what a file holds, from its summary section ([`summarize`]);
//! - [`table`]: decoded topics as columns ([`Recording`], [`Table`], [`Column`]);
//! - [`decode`]: the one pass that decodes them ([`read_recording`], [`read_series`]);
//! - `scan`: the file itself (magic, summary section, a linear scan of its records).

pub mod decode;
mod scan;
pub mod summary;
pub mod table;

pub use decode::{read_recording, read_series};
pub use summary::{RecordingSummary, TopicSummary, summarize};
pub use table::{Column, Recording, Table, TextColumn};

/// What is wrong inside a recording (the file is named by the [`super::RecordError::Read`] it
/// becomes).
#[derive(Debug, thiserror::Error)]
pub(crate) enum Malformed {
    /// A message names a channel no channel record declared.
    #[error("message on unknown channel {0}")]
    UnknownChannel(u16),
    /// A wanted topic's channel names no schema.
    #[error("{0} has no schema")]
    NoSchema(String),
    /// A wanted topic is not protobuf.
    #[error(
        "{topic} is encoded as {message_encoding} (schema {schema_name}, {schema_encoding}), \
         not protobuf: not a patwin recording?"
    )]
    NotProtobuf {
        topic: String,
        message_encoding: String,
        schema_name: String,
        schema_encoding: String,
    },
    /// A schema is not a `FileDescriptorSet` defining its message.
    #[error("{topic}: {reason}")]
    Schema {
        topic: String,
        reason: SchemaProblem,
    },
    /// A wanted topic on two channels.
    #[error("{0} is recorded on more than one channel")]
    TwoChannels(String),
    /// A message that does not decode with its schema.
    #[error("{topic}: malformed message at t = {log_time} ns: {source}")]
    Message {
        topic: String,
        log_time: u64,
        #[source]
        source: prost_reflect::prost::DecodeError,
    },
    /// A numeric field with a value that is not a number.
    #[error("{topic}: field {field} has a value that is not a number at t = {log_time} ns")]
    NotANumber {
        topic: String,
        field: String,
        log_time: u64,
    },
    /// A field whose number of values changed from one message to the next.
    #[error("{topic}: field {field} has {count} values at t = {log_time} ns, {before} before")]
    Width {
        topic: String,
        field: String,
        count: usize,
        log_time: u64,
        before: usize,
    },
    /// A decoding thread stopped (its own error is reported instead).
    #[error("decoder stopped")]
    DecoderStopped,
}

impl Malformed {
    /// The log time (ns) of the message a decoding error is about; 0 for the others (they are
    /// found by the scan, before any message of their topic is decoded).
    pub(crate) fn log_time(&self) -> u64 {
        match self {
            Self::Message { log_time, .. }
            | Self::NotANumber { log_time, .. }
            | Self::Width { log_time, .. } => *log_time,
            _ => 0,
        }
    }
}

/// Why a stored schema cannot decode its topic.
#[derive(Debug, thiserror::Error)]
pub(crate) enum SchemaProblem {
    #[error("schema {name} is not a valid protobuf descriptor set: {source}")]
    Invalid {
        name: String,
        #[source]
        source: prost_reflect::DescriptorError,
    },
    #[error("schema does not define message {0}")]
    NoMessage(String),
}
