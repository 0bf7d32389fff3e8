//! `patwin sweep collect DIR`: the shards' results (`DIR/shard-I-of-N/`) merged into one table
//! in case order (`DIR/results.csv`, `DIR/results.jsonl`, `DIR/sweep.json`).

use std::path::{Path, PathBuf};

use super::journal::read_journal;
use super::row::Row;
use super::runner::{JOURNAL, MANIFEST, Manifest, write_results};

/// What a collect merged.
#[derive(Debug, Clone)]
pub struct Collected {
    pub shards: usize,
    pub rows: Vec<Row>,
    pub manifest: Manifest,
}

/// Merges the shards of `dir`. Errors: no shards, shards of different sweeps or shard
/// counts, a shard missing, or cases missing (named, up to ten).
pub fn collect(dir: &Path) -> anyhow::Result<Collected> {
    let mut shards: Vec<(PathBuf, Manifest)> = Vec::new();
    let entries = std::fs::read_dir(dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot read the directory: {e}", dir.display()))?;
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() && name.starts_with("shard-") && path.join(MANIFEST).exists() {
            let m = Manifest::read(&path)?;
            shards.push((path, m));
        }
    }
    shards.sort_by_key(|(_, m)| m.shard.map(|s| s.index));
    let Some((_, first)) = shards.first() else {
        anyhow::bail!(
            "{}: no shard directories (shard-I-of-N/) with a {MANIFEST}: run \
             `patwin sweep SWEEP.json --out {} --shard I/N` first",
            dir.display(),
            dir.display()
        );
    };
    let first = first.clone();
    let count = first.shard.map_or(1, |s| s.count);
    for (path, m) in &shards {
        if m.fingerprint != first.fingerprint {
            anyhow::bail!(
                "{}: a shard of another sweep than {} (fingerprints {} and {})",
                path.display(),
                shards[0].0.display(),
                m.fingerprint,
                first.fingerprint
            );
        }
        if m.shard.map(|s| s.count) != Some(count) {
            anyhow::bail!(
                "{}: a shard of {} shards, the others are of {count}",
                path.display(),
                m.shard.map_or(1, |s| s.count)
            );
        }
    }
    let mut rows: Vec<Row> = Vec::new();
    for (path, _) in &shards {
        rows.extend(read_journal(&path.join(JOURNAL), |r| r.case < first.cases)?);
    }
    rows.sort_by_key(|r| r.case);
    rows.dedup_by_key(|r| r.case);
    let missing: Vec<usize> = (0..first.cases)
        .filter(|i| rows.binary_search_by_key(i, |r| r.case).is_err())
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        let lacking: Vec<String> = (0..count)
            .filter(|s| {
                !shards
                    .iter()
                    .any(|(_, m)| m.shard.map(|x| x.index) == Some(*s))
            })
            .map(|s| format!("shard-{s}-of-{count}"))
            .collect();
        anyhow::bail!(
            "{}: {} of {} cases have no row (case {}{}){}: run the shards that lack them \
             (a rerun resumes), then collect again",
            dir.display(),
            missing.len(),
            first.cases,
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" },
            if lacking.is_empty() {
                String::new()
            } else {
                format!("; no directory for {}", lacking.join(", "))
            }
        );
    }
    let manifest = Manifest {
        shard: None,
        ..first
    };
    patwin::output::write_atomic(
        &dir.join(MANIFEST),
        serde_json::to_string_pretty(&manifest)?.as_bytes(),
    )?;
    write_results(dir, &rows, &manifest.axes)?;
    Ok(Collected {
        shards: shards.len(),
        rows,
        manifest,
    })
}
