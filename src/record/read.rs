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

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Read, Seek};
use std::path::{Path, PathBuf};

use crossbeam_channel::{Receiver, Sender};
use mcap::records::op;
use mcap::sans_io::{
    LinearReadEvent, LinearReader, LinearReaderOptions, SummaryReadEvent, SummaryReader,
    SummaryReaderOptions,
};
use prost_reflect::{
    DescriptorPool, DynamicMessage, FieldDescriptor, Kind, MessageDescriptor, Value,
};

use super::RecordError;
use super::schema::{ROBOT_DESCRIPTION_SCHEMA, decode_ros1_string};
use super::topics;

/// One topic of a [`RecordingSummary`].
#[derive(Debug, Clone, PartialEq)]
pub struct TopicSummary {
    pub schema_name: String,
    pub schema_encoding: String,
    pub message_encoding: String,
    pub message_count: u64,
}

/// What is in a recording, from its summary section (or, for a file without one, a scan).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingSummary {
    pub path: PathBuf,
    /// The file has a summary section with statistics and a footer (it was finalized).
    pub finalized: bool,
    pub bytes: u64,
    pub message_count: u64,
    pub chunk_count: u32,
    /// Log time of the first and last message (ns); `None` without messages.
    pub first_log_time_ns: Option<u64>,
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

const MAGIC: &[u8] = mcap::MAGIC;

fn open(path: &Path) -> Result<(File, u64), RecordError> {
    let mut file =
        File::open(path).map_err(|e| RecordError::read(path, format!("cannot open: {e}")))?;
    let size = file
        .metadata()
        .map_err(|e| RecordError::read(path, e.to_string()))?
        .len();
    let mut head = [0u8; 8];
    let n = read_full(&mut file, &mut head).map_err(|e| RecordError::read(path, e.to_string()))?;
    if n < MAGIC.len() || head != MAGIC {
        return Err(RecordError::read(
            path,
            "not an MCAP file (it does not start with the MCAP magic)",
        ));
    }
    file.rewind()
        .map_err(|e| RecordError::read(path, e.to_string()))?;
    Ok((file, size))
}

fn read_full(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// The summary section (`None` if the file has none), and the file size.
fn summary_section(path: &Path) -> Result<(Option<mcap::Summary>, u64), RecordError> {
    let (mut file, size) = open(path)?;
    let mut reader = SummaryReader::new_with_options(
        SummaryReaderOptions::default()
            .with_file_size(size)
            .with_record_length_limit(size as usize),
    );
    let truncated = |e: &dyn std::fmt::Display| {
        RecordError::read(
            path,
            format!(
                "truncated or corrupt MCAP, no valid footer (was the recording finalized?): {e}"
            ),
        )
    };
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| truncated(&e))? {
            SummaryReadEvent::ReadRequest(n) => {
                let k = read_full(&mut file, reader.insert(n)).map_err(|e| truncated(&e))?;
                reader.notify_read(k);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = file.seek(to).map_err(|e| truncated(&e))?;
                reader.notify_seeked(pos);
            }
        }
    }
    Ok((reader.finish(), size))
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
                    .ok_or_else(|| format!("message on unknown channel {channel_id}"))?;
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

/// Records of interest during a linear scan.
enum Event<'a> {
    Schema {
        id: u16,
        name: String,
        encoding: String,
        data: &'a [u8],
    },
    Channel {
        id: u16,
        schema_id: u16,
        topic: String,
        message_encoding: String,
    },
    Message {
        channel_id: u16,
        log_time: u64,
        data: &'a [u8],
    },
    Metadata {
        name: String,
        entries: BTreeMap<String, String>,
    },
    /// A chunk started (only reported when the reader yields chunk records, i.e. never here;
    /// kept so that summaries of unchunked files read the same).
    #[allow(dead_code)]
    Chunk,
}

/// Streams the file once, start to end (chunks decompressed), calling `on` for schemas, channels,
/// messages and metadata. An error from `on` stops the scan and is reported with the path.
fn scan(
    path: &Path,
    mut on: impl FnMut(Event<'_>) -> Result<(), String>,
) -> Result<(), RecordError> {
    let (mut file, size) = open(path)?;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_record_length_limit(size.max(1 << 20) as usize),
    );
    let bad = |e: &dyn std::fmt::Display| {
        RecordError::read(path, format!("truncated or corrupt MCAP: {e}"))
    };
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| bad(&e))? {
            LinearReadEvent::ReadRequest(n) => {
                let k = read_full(&mut file, reader.insert(n)).map_err(|e| bad(&e))?;
                reader.notify_read(k);
            }
            LinearReadEvent::Record { opcode, data } => {
                let event = match opcode {
                    op::MESSAGE => {
                        // channel id u16, sequence u32, log time u64, publish time u64, data.
                        if data.len() < 22 {
                            return Err(bad(&"message record shorter than its header"));
                        }
                        Event::Message {
                            channel_id: u16::from_le_bytes([data[0], data[1]]),
                            log_time: u64::from_le_bytes(data[6..14].try_into().unwrap()),
                            data: &data[22..],
                        }
                    }
                    op::SCHEMA | op::CHANNEL | op::METADATA => {
                        match mcap::parse_record(opcode, data).map_err(|e| bad(&e))? {
                            mcap::records::Record::Schema { header, data } => Event::Schema {
                                id: header.id,
                                name: header.name,
                                encoding: header.encoding,
                                data: match data {
                                    std::borrow::Cow::Borrowed(d) => d,
                                    std::borrow::Cow::Owned(_) => {
                                        return Err(bad(&"unexpected owned schema data"));
                                    }
                                },
                            },
                            mcap::records::Record::Channel(c) => Event::Channel {
                                id: c.id,
                                schema_id: c.schema_id,
                                topic: c.topic,
                                message_encoding: c.message_encoding,
                            },
                            mcap::records::Record::Metadata(m) => Event::Metadata {
                                name: m.name,
                                entries: m.metadata,
                            },
                            _ => continue,
                        }
                    }
                    _ => continue,
                };
                on(event).map_err(|reason| RecordError::read(path, reason))?;
            }
        }
    }
    Ok(())
}

/// A numeric field of a topic: `width` values per message, row-major.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Column {
    /// Values per message (joint count for per-joint arrays, 3 for positions, 1 for scalars).
    pub width: usize,
    /// `values[i * width + j]`: element `j` of message `i`.
    pub values: Vec<f64>,
}

impl Column {
    /// Number of messages.
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }

    /// The values of message `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }

    /// Element `j` (e.g. one joint) of every message.
    pub fn element(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        assert!(
            j < self.width,
            "element {j} of a column of width {}",
            self.width
        );
        self.values.iter().skip(j).step_by(self.width).copied()
    }
}

/// A string field with one value per message (e.g. `/command` `mode`), dictionary-encoded.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TextColumn {
    pub dictionary: Vec<String>,
    /// Per message, an index into `dictionary`.
    pub index: Vec<u32>,
}

impl TextColumn {
    /// The value of message `i`.
    pub fn get(&self, i: usize) -> &str {
        &self.dictionary[self.index[i] as usize]
    }
}

/// One decoded topic: log times and the fields by name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub topic: String,
    pub schema_name: String,
    /// Log time of each message (ns).
    pub time_ns: Vec<u64>,
    /// Numeric fields (double arrays, doubles, bools as 0/1).
    pub columns: BTreeMap<String, Column>,
    /// Single string fields.
    pub text: BTreeMap<String, TextColumn>,
    /// Repeated string fields (`/joints` `name`, `/pa` `joint`), from the first message.
    pub labels: BTreeMap<String, Vec<String>>,
}

impl Table {
    /// Number of messages.
    pub fn len(&self) -> usize {
        self.time_ns.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_ns.is_empty()
    }

    /// Log times in seconds.
    pub fn times_s(&self) -> Vec<f64> {
        self.time_ns.iter().map(|&t| t as f64 * 1e-9).collect()
    }

    /// A numeric field; `None` if the topic has no such field.
    pub fn column(&self, field: &str) -> Option<&Column> {
        self.columns.get(field)
    }

    /// Names of all fields.
    pub fn field_names(&self) -> Vec<&str> {
        self.columns
            .keys()
            .chain(self.text.keys())
            .chain(self.labels.keys())
            .map(String::as_str)
            .collect()
    }
}

/// The decoded custom topics of a recording, with its metadata and URDF.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    pub path: PathBuf,
    /// Metadata records by name (`scenario` -> {`json`}, `patwin` -> {`version`}).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The `/robot_description` text, if present.
    pub robot_description: Option<String>,
    /// Decoded topics by name.
    pub tables: BTreeMap<String, Table>,
}

impl Recording {
    pub fn table(&self, topic: &str) -> Option<&Table> {
        self.tables.get(topic)
    }

    /// The resolved scenario JSON (metadata `scenario`, key `json`).
    pub fn scenario_json(&self) -> Option<&str> {
        self.metadata
            .get("scenario")?
            .get("json")
            .map(String::as_str)
    }
}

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

    fn push(&mut self, log_time: u64, data: &[u8]) -> Result<(), String> {
        let topic = &self.table.topic;
        // A message decoded into afresh each time: reusing one (clearing its lists in place)
        // measured no faster, the allocations are not what the decoding costs.
        let message = DynamicMessage::decode(self.desc.clone(), data)
            .map_err(|e| format!("{topic}: malformed message at t = {log_time} ns: {e}"))?;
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
                        return Err(format!(
                            "{topic}: field {} has a value that is not a number at t = \
                             {log_time} ns",
                            n.name
                        ));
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
                        return Err(format!(
                            "{topic}: field {} has {count} values at t = {log_time} ns, {} before",
                            n.name, n.column.width
                        ));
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
/// first error and the log time of its message; emptied batches go back through `spare`.
fn decode_jobs(
    jobs: Receiver<Job>,
    spare: Sender<Batch>,
) -> Result<Vec<TableBuilder>, (u64, String)> {
    let mut builders: Vec<TableBuilder> = Vec::new();
    for job in jobs {
        match job {
            Job::Table(builder) => builders.push(*builder),
            Job::Batch(mut batch) => {
                let mut start = 0;
                for &(i, log_time, end) in &batch.messages {
                    builders[i]
                        .push(log_time, &batch.data[start..end])
                        .map_err(|e| (log_time, e))?;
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
fn message_descriptor(descriptor_set: &[u8], name: &str) -> Result<MessageDescriptor, String> {
    let pool = DescriptorPool::decode(descriptor_set)
        .map_err(|e| format!("schema {name} is not a valid protobuf descriptor set: {e}"))?;
    pool.get_message_by_name(name)
        .ok_or_else(|| format!("schema does not define message {name}"))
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
    // Message counts from the summary section, if any, to size the columns up front.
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
    let stopped = |_| String::from("decoder stopped");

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
                        .ok_or_else(|| format!("{topic} has no schema"))?;
                    if message_encoding != "protobuf" || schema_encoding != "protobuf" {
                        return Err(format!(
                            "{topic} is encoded as {message_encoding} (schema {schema_name}, \
                             {schema_encoding}), not protobuf: not a patwin recording?"
                        ));
                    }
                    let desc = message_descriptor(data, schema_name)
                        .map_err(|e| format!("{topic}: {e}"))?;
                    if tables.contains(&topic) {
                        return Err(format!("{topic} is recorded on more than one channel"));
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
                None => return Err(format!("message on unknown channel {channel_id}")),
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
    let mut first_error: Option<(u64, String)> = None;
    for decoder in decoders {
        match decoder
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        {
            Ok(b) => builders.extend(b),
            Err(e) => {
                if first_error.as_ref().is_none_or(|f| e.0 < f.0) {
                    first_error = Some(e);
                }
            }
        }
    }
    // A decoding error comes first (the earliest if several decoders stopped): its message lies
    // before where the scan stopped.
    if let Some((_, reason)) = first_error {
        return Err(RecordError::read(path, reason));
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
mod tests {
    use super::*;
    use crate::record::schema::{Command, Pa, Packed, custom_schema};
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
        let strings =
            |s: &[&str]| Value::List(s.iter().map(|&s| Value::String(s.into())).collect());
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
        let err = b.push(2, &buf).unwrap_err();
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
        let err = message_descriptor(b"\x0a\x20\x01\x02", "patwin.Pa").unwrap_err();
        assert!(err.contains("not a valid protobuf descriptor set"), "{err}");
        let err = message_descriptor(&custom_schema::<Pa>().data, "patwin.Nope").unwrap_err();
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
            let err = b.push(1, bytes).unwrap_err();
            assert!(
                err.starts_with("/t: malformed message at t = 1 ns"),
                "{err}"
            );
        }
    }

    /// An MCAP file with one protobuf channel `/pa` of schema `patwin.Pa`.
    fn write_mcap(name: &str, schema: &[u8], message: &[u8]) -> PathBuf {
        let path =
            std::env::temp_dir().join(format!("patwin-read-{}-{name}.mcap", std::process::id()));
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
}
