//! What a recording holds, from its summary section, or for a file without one (interrupted
//! before it was finalized), from a scan of its records.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use super::Malformed;
use super::scan::{Event, scan, summary_section};
use crate::record::RecordError;

/// One topic of a [`RecordingSummary`].
#[derive(Debug, Clone, PartialEq)]
pub struct TopicSummary {
    /// Schema name (e.g. `patwin.Pa`).
    pub schema_name: String,
    /// Schema encoding (e.g. `protobuf`).
    pub schema_encoding: String,
    /// Message encoding (e.g. `protobuf`).
    pub message_encoding: String,
    /// Messages on this topic.
    pub message_count: u64,
}

/// What is in a recording, from its summary section (or, for a file without one, a scan).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingSummary {
    /// The file read.
    pub path: PathBuf,
    /// The file has a summary section with statistics and a footer (it was finalized).
    pub finalized: bool,
    /// File size (bytes).
    pub bytes: u64,
    /// Messages, all topics.
    pub message_count: u64,
    /// Chunks in the file.
    pub chunk_count: u32,
    /// Log time of the first and last message (ns); `None` without messages.
    pub first_log_time_ns: Option<u64>,
    /// Log time of the last message (ns).
    pub last_log_time_ns: Option<u64>,
    /// Per topic: schema and message count.
    pub topics: BTreeMap<String, TopicSummary>,
    /// Names of the metadata records (e.g. "scenario", "patwin").
    pub metadata: Vec<String>,
}

impl RecordingSummary {
    /// Message count of `topic` (0 when absent).
    pub fn count(&self, topic: &str) -> u64 {
        self.topics.get(topic).map_or(0, |t| t.message_count)
    }
}

/// Per-topic counts, schemas, time range, metadata names and whether the file was finalized.
///
/// Errors: not an MCAP file; an MCAP file without a valid footer (truncated: the recording was
/// interrupted before it was finalized).
pub fn summarize(path: impl AsRef<Path>) -> Result<RecordingSummary, RecordError> {
    let path = path.as_ref();
    let (summary, size) = summary_section(path)?;
    match summary {
        Some(summary) if summary.stats.is_some() => {
            let stats = summary.stats.as_ref().unwrap();
            let mut topics: BTreeMap<String, TopicSummary> = BTreeMap::new();
            for (id, channel) in &summary.channels {
                let count = stats.channel_message_counts.get(id).copied().unwrap_or(0);
                let entry = topics
                    .entry(channel.topic.clone())
                    .or_insert_with(|| TopicSummary {
                        schema_name: channel
                            .schema
                            .as_ref()
                            .map(|s| s.name.clone())
                            .unwrap_or_default(),
                        schema_encoding: channel
                            .schema
                            .as_ref()
                            .map(|s| s.encoding.clone())
                            .unwrap_or_default(),
                        message_encoding: channel.message_encoding.clone(),
                        message_count: 0,
                    });
                entry.message_count += count;
            }
            let has_messages = stats.message_count > 0;
            Ok(RecordingSummary {
                path: path.to_path_buf(),
                finalized: true,
                bytes: size,
                message_count: stats.message_count,
                chunk_count: stats.chunk_count,
                first_log_time_ns: has_messages.then_some(stats.message_start_time),
                last_log_time_ns: has_messages.then_some(stats.message_end_time),
                topics,
                metadata: summary
                    .metadata_indexes
                    .iter()
                    .map(|m| m.name.clone())
                    .collect(),
            })
        }
        // A complete file without a summary section (or without statistics): count by scanning.
        _ => summarize_by_scan(path, size),
    }
}

fn summarize_by_scan(path: &Path, size: u64) -> Result<RecordingSummary, RecordError> {
    let mut out = RecordingSummary {
        path: path.to_path_buf(),
        finalized: false,
        bytes: size,
        message_count: 0,
        chunk_count: 0,
        first_log_time_ns: None,
        last_log_time_ns: None,
        topics: BTreeMap::new(),
        metadata: Vec::new(),
    };
    let mut schemas: HashMap<u16, (String, String)> = HashMap::new();
    let mut channels: HashMap<u16, String> = HashMap::new();
    scan(path, |event| {
        match event {
            Event::Schema {
                id, name, encoding, ..
            } => {
                schemas.insert(id, (name, encoding));
            }
            Event::Channel {
                id,
                schema_id,
                topic,
                message_encoding,
            } => {
                let (schema_name, schema_encoding) =
                    schemas.get(&schema_id).cloned().unwrap_or_default();
                out.topics.entry(topic.clone()).or_insert(TopicSummary {
                    schema_name,
                    schema_encoding,
                    message_encoding,
                    message_count: 0,
                });
                channels.insert(id, topic);
            }
            Event::Message {
                channel_id,
                log_time,
                ..
            } => {
                out.message_count += 1;
                out.first_log_time_ns =
                    Some(out.first_log_time_ns.map_or(log_time, |t| t.min(log_time)));
                out.last_log_time_ns =
                    Some(out.last_log_time_ns.map_or(log_time, |t| t.max(log_time)));
                let topic = channels
                    .get(&channel_id)
                    .ok_or(Malformed::UnknownChannel(channel_id))?;
                if let Some(t) = out.topics.get_mut(topic) {
                    t.message_count += 1;
                }
            }
            Event::Metadata { name, .. } => out.metadata.push(name),
            Event::Chunk => out.chunk_count += 1,
        }
        Ok(())
    })?;
    Ok(out)
}
