//! [`FieldError`]: a problem with one field of an input file (a scenario, a sweep, its
//! realism block), named by the field's path in the file.

/// A problem with one field of an input: the field's path in the file (e.g.
/// `realism.delay_ticks`, `control.gains.kf[0]`) and what is wrong with its value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct FieldError {
    /// The field's path in the file, JSON keys joined by `.`, array indices in brackets.
    pub path: String,
    /// What is wrong with it, in words with the value.
    pub reason: String,
}

impl FieldError {
    /// A problem `reason` with the field at `path`.
    pub fn new(path: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            reason: reason.into(),
        }
    }
}
