//! Decoding the custom topics into [`Table`]s in one pass: this thread reads the file and
//! copies the wanted messages out in batches; `DECODERS` threads decode them by field name
//! through the schema stored in the file.

use std::collections::HashMap;
use std::path::Path;

use crossbeam_channel::{Receiver, Sender};
use prost_reflect::{
    DescriptorPool, DynamicMessage, FieldDescriptor, Kind, MessageDescriptor, Value,
};

use super::scan::{Event, scan, summary_section};
use super::table::{Column, Recording, Table, TextColumn};
use super::{Malformed, SchemaProblem};
use crate::record::RecordError;
use crate::record::schema::{ROBOT_DESCRIPTION_SCHEMA, decode_ros1_string};
use crate::record::topics;

/// Where a field of the schema goes in the [`Table`].
#[derive(Debug, Clone, Copy)]
enum Target {
    /// A numeric field (double, float, the integer kinds, bool, enum), repeated or not.
    Numbers(usize),
    /// A single string field.
    Text(usize),
    /// A repeated string field (taken from the first message).
    Labels(usize),
}

/// A numeric field being decoded.
struct NumberColumn {
    name: String,
    column: Column,
    /// Width fixed by the first message.
    width_known: bool,
}

/// Decodes one topic's messages into a [`Table`].
struct TableBuilder {
    table: Table,
    desc: MessageDescriptor,
    /// The fields that become columns (bytes, message and map fields do not), looked up once.
    fields: Vec<(FieldDescriptor, Target)>,
    numbers: Vec<NumberColumn>,
    texts: Vec<(String, TextColumn)>,
    labels: Vec<(String, Vec<String>)>,
    /// Expected message count (from the summary), to size the columns once.
    expected: usize,
}

fn is_numeric(kind: &Kind) -> bool {
    !matches!(kind, Kind::String | Kind::Bytes | Kind::Message(_))
}

/// A numeric [`Value`] as `f64` (bools as 0/1, enums by number); `None` for other values.
fn number(value: &Value) -> Option<f64> {
    Some(match *value {
        Value::F64(v) => v,
        Value::F32(v) => f64::from(v),
        Value::I32(v) => f64::from(v),
        Value::I64(v) => v as f64,
        Value::U32(v) => f64::from(v),
        Value::U64(v) => v as f64,
        Value::Bool(v) => f64::from(u8::from(v)),
        Value::EnumNumber(v) => f64::from(v),
        _ => return None,
    })
}

impl TableBuilder {
    fn new(topic: &str, desc: MessageDescriptor, expected: usize) -> TableBuilder {
        let mut fields = Vec::new();
        let mut numbers = Vec::new();
        let mut texts = Vec::new();
        let mut labels = Vec::new();
        for f in desc.fields() {
            let kind = f.kind();
            let name = f.name().to_string();
            let target = if is_numeric(&kind) {
                numbers.push(NumberColumn {
                    name,
                    column: Column::default(),
                    width_known: false,
                });
                Some(Target::Numbers(numbers.len() - 1))
            } else if kind == Kind::String && f.is_list() {
                labels.push((name, Vec::new()));
                Some(Target::Labels(labels.len() - 1))
            } else if kind == Kind::String {
                texts.push((name, TextColumn::default()));
                Some(Target::Text(texts.len() - 1))
            } else {
                None
            };
            if let Some(target) = target {
                fields.push((f, target));
            }
        }
        TableBuilder {
            table: Table {
                topic: topic.to_string(),
                schema_name: desc.full_name().to_string(),
                time_ns: Vec::with_capacity(expected),
                ..Default::default()
            },
            desc,
            fields,
            numbers,
            texts,
            labels,
            expected,
        }
    }

    fn push(&mut self, log_time: u64, data: &[u8]) -> Result<(), Malformed> {
        let topic = &self.table.topic;
        // A message decoded into afresh each time: reusing one (clearing its lists in place)
        // measured no faster, the allocations are not what the decoding costs.
        let message = DynamicMessage::decode(self.desc.clone(), data).map_err(|source| {
            Malformed::Message {
                topic: topic.clone(),
                log_time,
                source,
            }
        })?;
        let first = self.table.time_ns.is_empty();
        for (field, target) in &self.fields {
            // Absent fields read as their proto3 default (0, "", an empty list).
            let value = message.get_field(field);
            match *target {
                Target::Numbers(i) => {
                    let n = &mut self.numbers[i];
                    let before = n.column.values.len();
                    let values = &mut n.column.values;
                    let ok = match &*value {
                        Value::List(list) => {
                            values.reserve(list.len());
                            list.iter().all(|v| match v {
                                Value::F64(x) => {
                                    values.push(*x);
                                    true
                                }
                                v => number(v).map(|x| values.push(x)).is_some(),
                            })
                        }
                        v => number(v).map(|x| values.push(x)).is_some(),
                    };
                    if !ok {
                        return Err(Malformed::NotANumber {
                            topic: topic.clone(),
                            field: n.name.clone(),
                            log_time,
                        });
                    }
                    let count = values.len() - before;
                    if !n.width_known {
                        n.column.width = count.max(1);
                        n.width_known = true;
                        if count == 0 {
                            values.push(0.0);
                        }
                        let want = n.column.width * self.expected;
                        values.reserve(want.saturating_sub(values.len()));
                    } else if count == 0 && n.column.width == 1 {
                        values.push(0.0);
                    } else if count != n.column.width {
                        return Err(Malformed::Width {
                            topic: topic.clone(),
                            field: n.name.clone(),
                            count,
                            log_time,
                            before: n.column.width,
                        });
                    }
                }
                Target::Text(i) => {
                    let text = value.as_str().unwrap_or_default();
                    let col = &mut self.texts[i].1;
                    let idx = match col.index.last() {
                        Some(&last) if col.dictionary[last as usize] == text => last,
                        _ => dictionary_index(&mut col.dictionary, text),
                    };
                    col.index.push(idx);
                }
                Target::Labels(i) if first => {
                    if let Value::List(list) = &*value {
                        self.labels[i]
                            .1
                            .extend(list.iter().filter_map(|v| v.as_str().map(str::to_string)));
                    }
                }
                Target::Labels(_) => {}
            }
        }
        self.table.time_ns.push(log_time);
        Ok(())
    }

    fn build(self) -> Table {
        let mut table = self.table;
        table.columns = self
            .numbers
            .into_iter()
            .map(|n| (n.name, n.column))
            .collect();
        table.text = self.texts.into_iter().collect();
        table.labels = self.labels.into_iter().collect();
        table
    }
}

/// Messages of the wanted topics, copied out of the file for a decoding thread.
#[derive(Default)]
struct Batch {
    data: Vec<u8>,
    /// Per message: its table, its log time and where its bytes end in `data`.
    messages: Vec<(usize, u64, usize)>,
}

/// Decoding threads beside the one that reads the file: two, as the machines this runs on
/// have two cores (with one, the reader waits on it; timings in the commit that added them).
const DECODERS: usize = 2;

/// Where the messages of a channel go.
#[derive(Debug, Clone, Copy)]
enum Route {
    /// `/robot_description`.
    Urdf,
    /// Table `index` of decoder `decoder`.
    Table {
        decoder: usize,
        index: usize,
    },
    Skip,
}

/// A batch is handed over once it holds this many bytes.
const BATCH_BYTES: usize = 1 << 20;

/// Work for a decoding thread: a new table (its index: the tables sent to that thread before
/// it), or messages.
enum Job {
    Table(Box<TableBuilder>),
    Batch(Batch),
}

/// A decoding thread of [`read_recording`]: the tables built from `jobs`, in order, or the
/// first error (its message's log time: [`Malformed::log_time`]); emptied batches go back
/// through `spare`.
fn decode_jobs(jobs: Receiver<Job>, spare: Sender<Batch>) -> Result<Vec<TableBuilder>, Malformed> {
    let mut builders: Vec<TableBuilder> = Vec::new();
    for job in jobs {
        match job {
            Job::Table(builder) => builders.push(*builder),
            Job::Batch(mut batch) => {
                let mut start = 0;
                for &(i, log_time, end) in &batch.messages {
                    builders[i].push(log_time, &batch.data[start..end])?;
                    start = end;
                }
                batch.data.clear();
                batch.messages.clear();
                // The reader may have finished and dropped its end already.
                let _ = spare.send(batch);
            }
        }
    }
    Ok(builders)
}

/// Message `name` (e.g. `patwin.Pa`) of a schema, a serialized `FileDescriptorSet`.
fn message_descriptor(
    descriptor_set: &[u8],
    name: &str,
) -> Result<MessageDescriptor, SchemaProblem> {
    let pool = DescriptorPool::decode(descriptor_set).map_err(|source| SchemaProblem::Invalid {
        name: name.to_string(),
        source,
    })?;
    pool.get_message_by_name(name)
        .ok_or_else(|| SchemaProblem::NoMessage(name.to_string()))
}

fn dictionary_index(dictionary: &mut Vec<String>, text: &str) -> u32 {
    match dictionary.iter().position(|d| d == text) {
        Some(p) => p as u32,
        None => {
            dictionary.push(text.to_string());
            (dictionary.len() - 1) as u32
        }
    }
}

/// Decodes the custom topics `topics_wanted` (all of `/joints`, `/pa`, `/command`, `/task`,
/// `/contact` when empty) in one pass over the file.
///
/// Errors: not an MCAP file, truncated or corrupt, a wanted topic missing (a foreign MCAP) or
/// not protobuf, a message that does not match its schema.
pub fn read_recording(
    path: impl AsRef<Path>,
    topics_wanted: &[&str],
) -> Result<Recording, RecordError> {
    let path = path.as_ref();
    let wanted: Vec<&str> = if topics_wanted.is_empty() {
        topics::EVERY_TICK.to_vec()
    } else {
        topics_wanted.to_vec()
    };
    // Message counts from the summary section, if any, to size the columns up front (only a
    // hint: a file without a readable one is scanned all the same, and its faults reported).
    let mut expected: HashMap<String, u64> = HashMap::new();
    let mut size_hint = 0;
    if let Ok((Some(summary), size)) = summary_section(path)
        && let Some(stats) = &summary.stats
    {
        for (id, channel) in &summary.channels {
            let count = stats.channel_message_counts.get(id).copied().unwrap_or(0);
            *expected.entry(channel.topic.clone()).or_default() += count;
        }
        size_hint = size;
    }
    let mut recording = Recording {
        path: path.to_path_buf(),
        ..Default::default()
    };
    let mut schemas: HashMap<u16, (String, String, Vec<u8>)> = HashMap::new();
    // The wanted topics found; table `i` is decoded by decoder `i % DECODERS`.
    let mut tables: Vec<String> = Vec::new();
    let mut channels: HashMap<u16, Route> = HashMap::new();
    // Decoding takes most of the time: it runs on other threads, each fed batches of its
    // tables' messages copied out of the decompressed chunks while this one reads the file.
    let (spare_tx, spare) = crossbeam_channel::unbounded::<Batch>();
    let mut jobs = Vec::new();
    let mut decoders = Vec::new();
    for _ in 0..DECODERS {
        let (tx, rx) = crossbeam_channel::bounded::<Job>(4);
        let spare_tx = spare_tx.clone();
        let decoder = std::thread::Builder::new()
            .name("patwin-decode".into())
            .spawn(move || decode_jobs(rx, spare_tx))
            .map_err(|e| RecordError::read(path, format!("cannot start a decoder: {e}")))?;
        jobs.push(tx);
        decoders.push(decoder);
    }
    let mut batches: Vec<Batch> = (0..DECODERS).map(|_| Batch::default()).collect();
    // A send fails only when a decoder stopped on an error, which is reported instead.
    let stopped = |_| Malformed::DecoderStopped;

    let scanned = scan(path, |event| {
        match event {
            Event::Schema {
                id,
                name,
                encoding,
                data,
            } => {
                schemas
                    .entry(id)
                    .or_insert_with(|| (name, encoding, data.to_vec()));
            }
            Event::Channel {
                id,
                schema_id,
                topic,
                message_encoding,
            } => {
                if channels.contains_key(&id) {
                    return Ok(()); // repeated in the summary section
                }
                let route = if topic == topics::ROBOT_DESCRIPTION {
                    let is_ros1_string = message_encoding == "ros1"
                        && schemas
                            .get(&schema_id)
                            .is_some_and(|s| s.0 == ROBOT_DESCRIPTION_SCHEMA);
                    if is_ros1_string {
                        Route::Urdf
                    } else {
                        Route::Skip
                    }
                } else if wanted.contains(&topic.as_str()) {
                    let (schema_name, schema_encoding, data) = schemas
                        .get(&schema_id)
                        .ok_or_else(|| Malformed::NoSchema(topic.clone()))?;
                    if message_encoding != "protobuf" || schema_encoding != "protobuf" {
                        return Err(Malformed::NotProtobuf {
                            topic,
                            message_encoding,
                            schema_name: schema_name.clone(),
                            schema_encoding: schema_encoding.clone(),
                        });
                    }
                    let desc = message_descriptor(data, schema_name).map_err(|reason| {
                        Malformed::Schema {
                            topic: topic.clone(),
                            reason,
                        }
                    })?;
                    if tables.contains(&topic) {
                        return Err(Malformed::TwoChannels(topic));
                    }
                    let expected = expected.get(&topic).copied().unwrap_or(0);
                    // A corrupt count must not reserve absurd memory: cap at what the file
                    // size allows (every message takes more than 8 bytes).
                    let expected = expected.min(size_hint / 8) as usize;
                    let builder = Box::new(TableBuilder::new(&topic, desc, expected));
                    let (decoder, index) = (tables.len() % DECODERS, tables.len() / DECODERS);
                    jobs[decoder].send(Job::Table(builder)).map_err(stopped)?;
                    tables.push(topic);
                    Route::Table { decoder, index }
                } else {
                    Route::Skip
                };
                channels.insert(id, route);
            }
            Event::Message {
                channel_id,
                log_time,
                data,
            } => match channels.get(&channel_id) {
                Some(Route::Urdf) => {
                    recording.robot_description = decode_ros1_string(data);
                }
                Some(&Route::Table { decoder, index }) => {
                    let batch = &mut batches[decoder];
                    batch.data.extend_from_slice(data);
                    batch.messages.push((index, log_time, batch.data.len()));
                    if batch.data.len() >= BATCH_BYTES {
                        let next = spare.try_recv().unwrap_or_default();
                        let full = std::mem::replace(batch, next);
                        jobs[decoder].send(Job::Batch(full)).map_err(stopped)?;
                    }
                }
                Some(Route::Skip) => {}
                None => return Err(Malformed::UnknownChannel(channel_id)),
            },
            Event::Metadata { name, entries } => {
                recording.metadata.insert(name, entries);
            }
            Event::Chunk => {}
        }
        Ok(())
    });
    for (jobs, batch) in jobs.into_iter().zip(batches) {
        if scanned.is_ok() {
            // The last messages (if the decoder stopped, its error is the one reported).
            let _ = jobs.send(Job::Batch(batch));
        }
    }
    let mut builders = Vec::new();
    let mut first_error: Option<Malformed> = None;
    for decoder in decoders {
        match decoder
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        {
            Ok(b) => builders.extend(b),
            Err(e) => {
                if first_error
                    .as_ref()
                    .is_none_or(|f| e.log_time() < f.log_time())
                {
                    first_error = Some(e);
                }
            }
        }
    }
    // A decoding error comes first (the earliest if several decoders stopped): its message lies
    // before where the scan stopped.
    if let Some(reason) = first_error {
        return Err(RecordError::read(path, reason.to_string()));
    }
    scanned?;

    for topic in &wanted {
        if !tables.iter().any(|t| t == topic) {
            return Err(RecordError::read(
                path,
                format!("no topic {topic} in this file (not a patwin recording?)"),
            ));
        }
    }
    recording.tables = builders
        .into_iter()
        .map(|b| (b.table.topic.clone(), b.build()))
        .collect();
    Ok(recording)
}

/// One field of one topic as `(log time ns, values)` per message, e.g.
/// `read_series(path, "/pa", "force_periodic")`. Convenient; for many fields use
/// [`read_recording`], which reads the file once.
pub fn read_series(
    path: impl AsRef<Path>,
    topic: &str,
    field: &str,
) -> Result<Vec<(u64, Vec<f64>)>, RecordError> {
    let path = path.as_ref();
    let recording = read_recording(path, &[topic])?;
    let table = &recording.tables[topic];
    let column = table.column(field).ok_or_else(|| {
        RecordError::read(
            path,
            format!(
                "{topic} has no numeric field {field} (fields: {})",
                table.field_names().join(", ")
            ),
        )
    })?;
    Ok(table
        .time_ns
        .iter()
        .enumerate()
        .map(|(i, &t)| (t, column.row(i).to_vec()))
        .collect())
}

#[cfg(test)]
mod tests;
