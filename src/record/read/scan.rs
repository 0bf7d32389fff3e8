//! The MCAP file itself: its magic, its summary section and one linear scan of its records
//! (chunks decompressed), reported as [`Event`]s.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek};
use std::path::Path;

use mcap::records::op;
use mcap::sans_io::{
    LinearReadEvent, LinearReader, LinearReaderOptions, SummaryReadEvent, SummaryReader,
    SummaryReaderOptions,
};

use super::Malformed;
use crate::record::RecordError;

const MAGIC: &[u8] = mcap::MAGIC;

/// Opens `path` and checks the MCAP magic: the file (at its start) and its size.
pub(super) fn open(path: &Path) -> Result<(File, u64), RecordError> {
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

/// Reads until `buf` is full or the file ends; the bytes read.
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
pub(super) fn summary_section(path: &Path) -> Result<(Option<mcap::Summary>, u64), RecordError> {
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

/// Records of interest during a linear scan.
pub(super) enum Event<'a> {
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
pub(super) fn scan(
    path: &Path,
    mut on: impl FnMut(Event<'_>) -> Result<(), Malformed>,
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
                on(event).map_err(|reason| RecordError::read(path, reason.to_string()))?;
            }
        }
    }
    Ok(())
}
