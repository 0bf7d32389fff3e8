//! The interfaces contract (`docs/interfaces.md`) against the code, so the two cannot drift
//! apart: its topic table names every field of the custom messages with the unit its schema
//! comment gives ([`FieldDocs`]); its command table names every subcommand; its exit codes are
//! the binary's; its summary table names every key of a real run's summary.

mod common;

use std::collections::BTreeMap;

use patwin::record::schema::{Command, Contact, ControllerSignals, FieldDocs, Joints, Pa, Task};

fn contract() -> String {
    std::fs::read_to_string(concat!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/.."),
        "/docs/interfaces.md"
    ))
    .unwrap()
}

/// The rows of the table whose header line is `header`, as trimmed cells (without the outer
/// empty ones).
fn table_rows(text: &str, header: &str) -> Vec<Vec<String>> {
    let start = text
        .find(header)
        .unwrap_or_else(|| panic!("docs/interfaces.md has no table '{header}'"));
    text[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            // A cell may hold an escaped pipe (`\|`).
            let l = l.replace("\\|", "\u{1}");
            let cells: Vec<String> = l
                .split('|')
                .map(|c| c.trim().replace('\u{1}', "|"))
                .collect();
            cells[1..cells.len() - 1].to_vec()
        })
        .collect()
}

/// The backticked words of `cell`.
fn ticked(cell: &str) -> Vec<String> {
    cell.split('`')
        .enumerate()
        .filter(|(k, _)| k % 2 == 1)
        .map(|(_, w)| w.to_string())
        .collect()
}

/// (topic, field) -> unit, from the contract's topic table.
fn topic_units() -> BTreeMap<(String, String), String> {
    let text = contract();
    let start = text
        .find("| topic | schema | fields | unit |")
        .expect("the contract has the topic table");
    let mut out = BTreeMap::new();
    let mut topic = String::new();
    for line in text[start..].lines().skip(2) {
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // ["", topic, schema, fields, unit, ""]
        assert_eq!(cells.len(), 6, "topic row: {line}");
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
        let got = table.get(&key).unwrap_or_else(|| {
            panic!("the contract's topic table has no row for {topic} `{field}`")
        });
        assert_eq!(
            got, unit,
            "{topic} `{field}`: docs/interfaces.md says {got}, schema {unit}"
        );
    }
}

#[test]
fn the_topic_table_gives_every_field_its_schema_unit() {
    let table = topic_units();
    check::<Joints>("/joints", &table);
    check::<Pa>("/pa", &table);
    check::<Command>("/command", &table);
    check::<Task>("/task", &table);
    check::<Contact>("/contact", &table);
    check::<ControllerSignals>("/signals", &table);
}

#[test]
fn the_command_table_names_every_subcommand() {
    use clap::CommandFactory;
    let rows = table_rows(&contract(), "| command | what it does |");
    let documented: Vec<String> = rows.iter().map(|r| r[0].clone()).collect();
    for sub in patwin_cli::cli::Cli::command().get_subcommands() {
        let name = sub.get_name();
        assert!(
            documented
                .iter()
                .any(|c| c.starts_with(&format!("`patwin {name}"))),
            "docs/interfaces.md has no row for `patwin {name}`"
        );
    }
}

#[test]
fn the_exit_codes_are_the_binary_s() {
    use patwin_cli::cli::run::{
        EXIT_ERROR, EXIT_INTERRUPTED, EXIT_PASS, EXIT_SAFETY_STOP, EXIT_VERDICT_FAILED,
    };
    let rows = table_rows(&contract(), "| code | meaning |");
    let codes: Vec<i32> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(
        codes,
        vec![
            EXIT_PASS,
            EXIT_ERROR,
            EXIT_VERDICT_FAILED,
            EXIT_SAFETY_STOP,
            EXIT_INTERRUPTED
        ]
    );
    assert_eq!(patwin_cli::cli::impact::EXIT_WITHIN, EXIT_PASS);
    assert_eq!(patwin_cli::cli::impact::EXIT_ABOVE, EXIT_VERDICT_FAILED);
}

/// Every key of a real run's summary (an operator touch, so that `impact` and
/// `power_force_limiting` are filled) is in the summary table, and every key there is in it.
#[test]
fn the_summary_table_names_every_key_of_a_summary() {
    let mut s = common::load("impact_position");
    s.duration_s = 0.2;
    s.events_s = vec![];
    let (summary, _) = common::run(s, "impact_position", None, 0);
    let json = serde_json::to_value(&summary).unwrap();
    let keys: std::collections::BTreeSet<String> =
        json.as_object().unwrap().keys().cloned().collect();
    let rows = table_rows(&contract(), "| key | what |");
    let documented: std::collections::BTreeSet<String> =
        rows.iter().flat_map(|r| ticked(&r[0])).collect();
    assert_eq!(
        keys, documented,
        "summary keys (left) against docs/interfaces.md's summary table (right)"
    );
}
