//! Field paths into a scenario's JSON: `control.gains.kf[0]`, `wall.stiffness_n_per_m`,
//! `events_s[0][1]`. A path is keys separated by dots, each key followed by any number of
//! list indices.

use serde_json::Value;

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
    pub fn parse(text: &str) -> Result<FieldPath, String> {
        let mut segments = Vec::new();
        if text.trim().is_empty() {
            return Err("the path is empty".into());
        }
        for part in text.split('.') {
            let (key, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!(
                    "`{part}` in `{text}`: a key is letters, digits and _ (then [index]es)"
                ));
            }
            segments.push(Segment::Key(key.to_string()));
            while !rest.is_empty() {
                let close = rest
                    .find(']')
                    .filter(|_| rest.starts_with('['))
                    .ok_or_else(|| format!("`{part}` in `{text}`: an index is written [0]"))?;
                let index: usize = rest[1..close]
                    .parse()
                    .map_err(|_| format!("`{part}` in `{text}`: an index is a whole number"))?;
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
    pub fn set(&self, root: &mut Value, value: Value) -> Result<(), String> {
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
                    let obj = at.as_object_mut().ok_or_else(|| {
                        format!(
                            "{} is not an object: it has no field `{k}`",
                            parent(&walked)
                        )
                    })?;
                    if !obj.contains_key(k) {
                        if !last && !next_is_key {
                            return Err(format!(
                                "{walked} is absent from the scenario: an index needs its list"
                            ));
                        }
                        obj.insert(k.clone(), Value::Object(Default::default()));
                    }
                    obj.get_mut(k).expect("inserted above")
                }
                Segment::Index(i) => {
                    let list = at
                        .as_array_mut()
                        .ok_or_else(|| format!("{walked} is not a list: it has no [{i}]"))?;
                    let len = list.len();
                    walked.push_str(&format!("[{i}]"));
                    list.get_mut(*i).ok_or_else(|| {
                        format!(
                            "{walked} is past the end of the scenario's list ({len} value{})",
                            if len == 1 { "" } else { "s" }
                        )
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
        assert!(
            err.contains("past the end") && err.contains("1 value"),
            "{err}"
        );
        let err = FieldPath::parse("control.gains.kv[0]")
            .unwrap()
            .set(&mut v, json!(1.0))
            .unwrap_err();
        assert!(err.contains("absent"), "{err}");
        let err = FieldPath::parse("realism.profile.x")
            .unwrap()
            .set(&mut v, json!(1.0))
            .unwrap_err();
        assert!(err.contains("realism.profile is not an object"), "{err}");
        FieldPath::parse("control.gains.kf")
            .unwrap()
            .set(&mut v, Value::Null)
            .unwrap();
        assert!(v["control"]["gains"].get("kf").is_none(), "null removes");
    }
}
