//! Decoded topics as columns: a [`Recording`] holds one [`Table`] per topic, numbers as
//! [`Column`]s (8 bytes per value), strings dictionary-encoded as [`TextColumn`]s.

use std::collections::BTreeMap;
use std::path::PathBuf;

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
    /// The distinct values.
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
    /// Topic name (e.g. `/pa`).
    pub topic: String,
    /// Schema name (e.g. `patwin.Pa`).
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

    /// Whether the topic has no messages.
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

    /// The messages at the log times `times_ns` (ascending), e.g. a `/contact` recorded at
    /// the tick rate through a contact, on the grid of the per-tick topics of a recording at a
    /// lower rate (`record.rate_hz`); `None` if one of the times has no message.
    pub fn at_times(&self, times_ns: &[u64]) -> Option<Table> {
        let mut rows = Vec::with_capacity(times_ns.len());
        let mut i = 0;
        for &t in times_ns {
            while i < self.time_ns.len() && self.time_ns[i] < t {
                i += 1;
            }
            if self.time_ns.get(i) != Some(&t) {
                return None;
            }
            rows.push(i);
        }
        let columns = self
            .columns
            .iter()
            .map(|(name, c)| {
                let values = rows
                    .iter()
                    .flat_map(|&r| c.row(r).iter().copied())
                    .collect();
                let column = Column {
                    width: c.width,
                    values,
                };
                (name.clone(), column)
            })
            .collect();
        let text = self
            .text
            .iter()
            .map(|(name, c)| {
                let index = rows.iter().map(|&r| c.index[r]).collect();
                let column = TextColumn {
                    dictionary: c.dictionary.clone(),
                    index,
                };
                (name.clone(), column)
            })
            .collect();
        Some(Table {
            topic: self.topic.clone(),
            schema_name: self.schema_name.clone(),
            time_ns: times_ns.to_vec(),
            columns,
            text,
            labels: self.labels.clone(),
        })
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
    /// The file read.
    pub path: PathBuf,
    /// Metadata records by name (`scenario` -> {`json`}, `patwin` -> {`version`}).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The `/robot_description` text, if present.
    pub robot_description: Option<String>,
    /// Decoded topics by name.
    pub tables: BTreeMap<String, Table>,
}

impl Recording {
    /// A decoded topic by name; `None` if the recording has none.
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
