//! The README's topic table names every field of the custom messages with the unit its schema
//! comment gives ([`FieldDocs`]), so the two cannot drift apart.

use std::collections::BTreeMap;

use patwin::record::schema::{Command, Contact, FieldDocs, Joints, Pa, Task};

/// (topic, field) -> unit, from the README's table rows.
fn readme_units() -> BTreeMap<(String, String), String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = text
        .find("| topic | schema | fields | unit |")
        .expect("README has the topic table");
    let mut out = BTreeMap::new();
    let mut topic = String::new();
    for line in text[start..].lines().skip(2) {
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // ["", topic, schema, fields, unit, ""]
        assert_eq!(cells.len(), 6, "README topic row: {line}");
        if !cells[1].is_empty() {
            topic = cells[1].trim_matches('`').to_string();
        }
        // Field names are the backticked words of the fields cell outside parentheses.
        let mut depth = 0;
        let mut outside = String::new();
        for ch in cells[3].chars() {
            match ch {
                '(' => depth += 1,
                ')' => depth -= 1,
                _ if depth == 0 => outside.push(ch),
                _ => {}
            }
        }
        for (k, name) in outside.split('`').enumerate() {
            if k % 2 == 1 {
                out.insert((topic.clone(), name.to_string()), cells[4].to_string());
            }
        }
    }
    out
}

fn check<T: FieldDocs>(topic: &str, table: &BTreeMap<(String, String), String>) {
    for (field, doc) in T::FIELDS {
        let unit = doc.split(';').next().unwrap().trim();
        let key = (topic.to_string(), field.to_string());
        let got = table
            .get(&key)
            .unwrap_or_else(|| panic!("README's topic table has no row for {topic} `{field}`"));
        assert_eq!(
            got, unit,
            "{topic} `{field}`: README says {got}, schema {unit}"
        );
    }
}

#[test]
fn the_readme_table_gives_every_field_its_schema_unit() {
    let table = readme_units();
    check::<Joints>("/joints", &table);
    check::<Pa>("/pa", &table);
    check::<Command>("/command", &table);
    check::<Task>("/task", &table);
    check::<Contact>("/contact", &table);
}
