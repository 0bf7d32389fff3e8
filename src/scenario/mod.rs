//! Scenarios: the JSON files that say what to run, their validation, and building the twin,
//! the controllers, the environment and the commands from them.

pub mod commands;
pub mod realism;
pub mod setup;
pub mod spec;
pub mod task_space;
pub mod wave;

use std::path::{Path, PathBuf};

pub use commands::{CommandError, CommandGenerator};
pub use realism::{CurrentNoiseSpec, EncoderNoiseSpec, PerJoint, Profile, Realism, RealismSpec};
pub use setup::Setup;
pub use spec::{ContactBody, ObjectiveThreshold, Scenario, VerdictSpec};
pub use task_space::{TaskMap, TaskSpace};

/// A problem with a scenario: one line naming the file and the field.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {field}: {reason}", file.display())]
pub struct ScenarioError {
    /// The scenario file.
    pub file: PathBuf,
    /// Dotted path of the field (`control.gains.kf`), or `json` for malformed JSON.
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

impl ScenarioError {
    /// An error about `field` of `file`.
    pub fn new(file: &Path, field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            field: field.into(),
            reason: one_line(&reason.into()),
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Reads and parses a scenario file (no building).
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ScenarioError::new(path, "file", format!("cannot read: {e}")))?;
    parse(path, &text)
}

/// Parses scenario text; `path` names the file in errors.
pub fn parse(path: &Path, text: &str) -> Result<Scenario, ScenarioError> {
    parse_json(path, text)
}

/// Parses a JSON file's text into `T`; the error names `path` and the field (`json` for a
/// syntax error, with its line and column).
pub fn parse_json<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
) -> Result<T, ScenarioError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        // A syntax error is about the text, not the field the parser was in.
        let field = if inner.is_syntax() || inner.is_eof() {
            "json".to_string()
        } else if field == "." || field.is_empty() {
            "(top level)".to_string()
        } else {
            field
        };
        ScenarioError::new(path, field, inner.to_string())
    })?;
    de.end()
        .map_err(|e| ScenarioError::new(path, "json", e.to_string()))?;
    Ok(value)
}
