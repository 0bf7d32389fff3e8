//! Field paths into a scenario's JSON: `control.gains.kf[0]`, `wall.stiffness_n_per_m`,
//! `events_s[0][1]`. A path is keys separated by dots, each key followed by any number of
//! list indices.

use serde_json::Value;

/// What is wrong with a field path, or with setting it in a scenario.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    /// No text at all.
    #[error("the path is empty")]
    Empty,
    /// A key with characters other than letters, digits and `_`.
    #[error("`{part}` in `{text}`: a key is letters, digits and _ (then [index]es)")]
    BadKey { part: String, text: String },
    /// An index not written `[0]`.
    #[error("`{part}` in `{text}`: an index is written [0]")]
    BadBracket { part: String, text: String },
    /// An index that is not a whole number.
    #[error("`{part}` in `{text}`: an index is a whole number")]
    BadIndex { part: String, text: String },
    /// A key below a value that is not an object.
    #[error("{parent} is not an object: it has no field `{key}`")]
    NotAnObject { parent: String, key: String },
    /// An index into a list the scenario does not have.
    #[error("{at} is absent from the scenario: an index needs its list")]
    NoList { at: String },
    /// An index into a value that is not a list.
    #[error("{at} is not a list: it has no [{index}]")]
    NotAList { at: String, index: usize },
    /// An index past the end of the scenario's list.
    #[error("{at} is past the end of the scenario's list ({len} value{})", if *len == 1 { "" } else { "s" })]
    PastTheEnd { at: String, len: usize },
}

/// One step of a [`FieldPath`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    Key(String),
    Index(usize),
}

/// A parsed field path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldPath {
    text: String,
    segments: Vec<Segment>,
}

impl std::fmt::Display for FieldPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl FieldPath {
    /// Parses `text`; the error says what is wrong with it.
    pub fn parse(text: &str) -> Result<FieldPath, PathError> {
        let mut segments = Vec::new();
        if text.trim().is_empty() {
            return Err(PathError::Empty);
        }
        let at = |part: &str| (part.to_string(), text.to_string());
        for part in text.split('.') {
            let (key, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                let (part, text) = at(part);
                return Err(PathError::BadKey { part, text });
            }
            segments.push(Segment::Key(key.to_string()));
            while !rest.is_empty() {
                let close = rest
                    .find(']')
                    .filter(|_| rest.starts_with('['))
                    .ok_or_else(|| {
                        let (part, text) = at(part);
                        PathError::BadBracket { part, text }
                    })?;
                let index: usize = rest[1..close].parse().map_err(|_| {
                    let (part, text) = at(part);
                    PathError::BadIndex { part, text }
                })?;
                segments.push(Segment::Index(index));
                rest = &rest[close + 1..];
            }
        }
        Ok(FieldPath {
            text: text.to_string(),
            segments,
        })
    }

    /// The value at this path, if there is one.
    pub fn get<'v>(&self, root: &'v Value) -> Option<&'v Value> {
        let mut at = root;
        for s in &self.segments {
            at = match s {
                Segment::Key(k) => at.get(k)?,
                Segment::Index(i) => at.get(i)?,
            };
        }
        Some(at)
    }

    fn get_mut<'v>(&self, root: &'v mut Value) -> Option<&'v mut Value> {
        let mut at = root;
        for s in &self.segments {
            at = match s {
                Segment::Key(k) => at.get_mut(k)?,
                Segment::Index(i) => at.get_mut(i)?,
            };
        }
        Some(at)
    }

    /// Sets the value at this path in `root`, creating the objects on the way that are
    /// absent (`realism.model_error` in a scenario that names only a profile). Lists are never
    /// created or extended: an index must be within the list the scenario has. `null` removes
    /// an object's field (the scenario's default applies).
    pub fn set(&self, root: &mut Value, value: Value) -> Result<(), PathError> {
        if value.is_null()
            && let Some((Segment::Key(k), init)) = self.segments.split_last()
        {
            let parent = FieldPath {
                text: String::new(),
                segments: init.to_vec(),
            };
            if let Some(obj) = parent.get_mut(root).and_then(Value::as_object_mut) {
                obj.remove(k);
            }
            return Ok(());
        }
        let mut at = root;
        let mut walked = String::new();
        for (n, s) in self.segments.iter().enumerate() {
            let last = n + 1 == self.segments.len();
            let next_is_key = matches!(self.segments.get(n + 1), Some(Segment::Key(_)) | None);
            at = match s {
                Segment::Key(k) => {
                    if !walked.is_empty() {
                        walked.push('.');
                    }
                    walked.push_str(k);
                    let obj = at.as_object_mut().ok_or_else(|| PathError::NotAnObject {
                        parent: parent(&walked),
                        key: k.clone(),
                    })?;
                    if !obj.contains_key(k) {
                        if !last && !next_is_key {
                            return Err(PathError::NoList { at: walked });
                        }
                        obj.insert(k.clone(), Value::Object(Default::default()));
                    }
                    obj.get_mut(k).expect("inserted above")
                }
                Segment::Index(i) => {
                    let list = at.as_array_mut().ok_or_else(|| PathError::NotAList {
                        at: walked.clone(),
                        index: *i,
                    })?;
                    let len = list.len();
                    walked.push_str(&format!("[{i}]"));
                    list.get_mut(*i).ok_or_else(|| PathError::PastTheEnd {
                        at: walked.clone(),
                        len,
                    })?
                }
            };
        }
        *at = value;
        Ok(())
    }
}

fn parent(walked: &str) -> String {
    match walked.rfind('.') {
        Some(i) => walked[..i].to_string(),
        None => "the scenario".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn parses_keys_and_indices() {
        let p = FieldPath::parse("events_s[0][1]").unwrap();
        assert_eq!(
            p.segments,
            vec![
                Segment::Key("events_s".into()),
                Segment::Index(0),
                Segment::Index(1)
            ]
        );
        for bad in ["", "a..b", "a[", "a[x]", "a[0", "a]0[", "a-b"] {
            assert!(FieldPath::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn sets_creating_objects_but_not_lists() {
        let mut v = json!({"control": {"gains": {"kf": [5.0]}}, "realism": {"profile": "ideal"}});
        FieldPath::parse("control.gains.kf[0]")
            .unwrap()
            .set(&mut v, json!(15.0))
            .unwrap();
        FieldPath::parse("realism.model_error.inertia")
            .unwrap()
            .set(&mut v, json!(0.5))
            .unwrap();
        assert_eq!(v["control"]["gains"]["kf"][0], json!(15.0));
        assert_eq!(v["realism"]["model_error"]["inertia"], json!(0.5));
        let err = FieldPath::parse("control.gains.kf[1]")
            .unwrap()
            .set(&mut v, json!(1.0))
            .unwrap_err();
        assert_eq!(
            err,
            PathError::PastTheEnd {
                at: "control.gains.kf[1]".into(),
                len: 1
            }
        );
        assert_eq!(
            err.to_string(),
            "control.gains.kf[1] is past the end of the scenario's list (1 value)"
        );
        let err = FieldPath::parse("control.gains.kv[0]")
            .unwrap()
            .set(&mut v, json!(1.0))
            .unwrap_err();
        assert_eq!(
            err,
            PathError::NoList {
                at: "control.gains.kv".into()
            }
        );
        let err = FieldPath::parse("realism.profile.x")
            .unwrap()
            .set(&mut v, json!(1.0))
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            "realism.profile is not an object: it has no field `x`"
        );
        FieldPath::parse("control.gains.kf")
            .unwrap()
            .set(&mut v, Value::Null)
            .unwrap();
        assert!(v["control"]["gains"].get("kf").is_none(), "null removes");
    }
}
