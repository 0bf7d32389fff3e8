//! The sweep's journal, `results.jsonl`: one row per finished case, a JSON line each. The one
//! reader of it, for the runner (which repairs it), `sweep collect` and `sweep plot` (which
//! only read it).
//!
//! A case may have several records (a case that ran again after its row was torn, shards that
//! overlap): the first record of a case wins, in the file's order.

use std::collections::HashSet;
use std::path::Path;

use super::row::Row;
/// The journal's file name in a results directory.
pub const JOURNAL: &str = "results.jsonl";

/// The rows of a journal's text that `keep` accepts, one per case (the first record of a case
/// wins), in the file's order, and the number of lines dropped: those that do not parse (torn
/// by a kill), that `keep` refuses, or that repeat a case.
pub fn parse(text: &str, keep: impl Fn(&Row) -> bool) -> (Vec<Row>, usize) {
    let mut rows: Vec<Row> = Vec::new();
    let mut seen: HashSet<usize> = HashSet::new();
    let mut dropped = 0;
    for line in text.lines() {
        match serde_json::from_str::<Row>(line) {
            Ok(r) if keep(&r) && seen.insert(r.case) => rows.push(r),
            _ => dropped += 1,
        }
    }
    (rows, dropped)
}

/// The rows of the journal `path` that `keep` accepts, one per case (see [`parse`]); none
/// when there is no journal yet. A line that is dropped gets the journal rewritten without it.
pub fn read_journal(path: &Path, keep: impl Fn(&Row) -> bool) -> anyhow::Result<Vec<Row>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => anyhow::bail!("{}: cannot read: {e}", path.display()),
    };
    let (rows, dropped) = parse(&text, keep);
    if dropped > 0 || (!text.is_empty() && !text.ends_with('\n')) {
        write_journal(path, &rows)?;
    }
    Ok(rows)
}

/// Writes `rows` as the journal `path` (through a temporary file and a rename).
pub fn write_journal(path: &Path, rows: &[Row]) -> anyhow::Result<()> {
    let text: String = rows.iter().map(|r| r.to_json_line() + "\n").collect();
    patwin::output::write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// The rows of `dir/results.jsonl`, one per case (see [`parse`]), in case order, read only
/// (the journal of a running sweep is left alone). Errors: no journal (naming the shards to
/// merge when `dir` has some), or no row.
pub fn read_results(dir: &Path) -> anyhow::Result<Vec<Row>> {
    let path = dir.join(JOURNAL);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let shards = std::fs::read_dir(dir)
                .into_iter()
                .flatten()
                .flatten()
                .any(|e| {
                    e.file_name().to_string_lossy().starts_with("shard-") && e.path().is_dir()
                });
            if shards {
                anyhow::bail!(
                    "{}: no {JOURNAL}: merge the shards first (`patwin sweep collect {}`)",
                    dir.display(),
                    dir.display()
                );
            }
            anyhow::bail!("{}: cannot read: {e}", path.display());
        }
        Err(e) => anyhow::bail!("{}: cannot read: {e}", path.display()),
    };
    let (mut rows, _) = parse(&text, |_| true);
    if rows.is_empty() {
        anyhow::bail!("{}: no rows: the sweep has not run a case", path.display());
    }
    rows.sort_by_key(|r| r.case);
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(case: usize, reason: &str) -> String {
        Row::invalid(case, Default::default(), reason.into()).to_json_line()
    }

    #[test]
    fn the_first_record_of_a_case_wins_and_torn_lines_are_dropped() {
        let text = [
            line(2, "first of 2"),
            line(0, "first of 0"),
            "{\"case\": 1, \"par".to_string(),
            line(2, "second of 2"),
            line(0, "second of 0"),
            line(1, "only 1"),
        ]
        .join("\n");
        let (rows, dropped) = parse(&text, |_| true);
        let got: Vec<(usize, &str)> = rows
            .iter()
            .map(|r| (r.case, r.reason.as_deref().unwrap_or("")))
            .collect();
        assert_eq!(
            got,
            [(2, "first of 2"), (0, "first of 0"), (1, "only 1")],
            "file order, the first record of each case"
        );
        assert_eq!(dropped, 3);
        // A refused record does not hide a later one of the same case.
        let (rows, _) = parse(&text, |r| r.reason.as_deref() != Some("first of 2"));
        let two = rows.iter().find(|r| r.case == 2).unwrap();
        assert_eq!(two.reason.as_deref(), Some("second of 2"));
    }
}
