//! Merging a campaign's shards into one results file and summary, the same as one process would
//! have made, streamed shard by shard (memory does not grow with the runs). A set that is not the
//! whole campaign (a shard missing, or stopped early) is refused, unless asked for with
//! `allow_partial`, and then marked partial in the file, the summary and the table.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use anyhow::{Context as _, bail};

use super::provenance::Provenance;
use super::reader::ResultsReader;
use super::stats::{CampaignSummary, StatsBuilder};
use super::writer::ResultsWriter;
use crate::output::Output;

/// Merge the results files `shards` into `out`; returns the summary of their rows.
/// A FIFO at `out` is written once it has a reader, or not at all once `stop` is set.
pub fn merge(
    shards: &[PathBuf],
    out: &Output,
    allow_partial: bool,
    stop: &AtomicBool,
) -> anyhow::Result<CampaignSummary> {
    let mut files = Vec::with_capacity(shards.len());
    for path in shards {
        let reader = ResultsReader::open(path).with_context(|| format!("reading the results {}", path.display()))?;
        let Some(provenance) = reader.provenance.clone() else {
            bail!(
                "{}: it says neither its campaign nor its shard (it was not written by this quadviz's `campaign`), so it cannot be merged",
                path.display()
            );
        };
        files.push((path, provenance, reader));
    }
    let Some((first_path, first, first_reader)) = files.first() else {
        bail!("no results files to merge");
    };
    let (first_path, first, columns) = ((*first_path).clone(), first.clone(), first_reader.columns.clone());
    for (path, p, reader) in &files {
        if p.identity != first.identity || p.total_runs != first.total_runs || p.shard[1] != first.shard[1] {
            bail!(
                "{} is shard {} of {} of campaign {} ({}), but {} is shard {} of {} of campaign {} ({}): only the shards of one run of one campaign merge",
                path.display(),
                p.shard[0],
                p.shard[1],
                p.campaign,
                &p.identity[..12],
                first_path.display(),
                first.shard[0],
                first.shard[1],
                first.campaign,
                &first.identity[..12]
            );
        }
        if reader.columns != columns {
            bail!(
                "{} varies {}, {} varies {}: shards of one campaign vary the same fields",
                path.display(),
                reader.columns.join(", "),
                first_path.display(),
                columns.join(", ")
            );
        }
    }
    files.sort_by_key(|(_, p, _)| p.shard[0]);
    for pair in files.windows(2) {
        if pair[0].1.shard[0] == pair[1].1.shard[0] {
            bail!(
                "shard {} of {} is given twice: {} and {}",
                pair[0].1.shard[0],
                first.shard[1],
                pair[0].0.display(),
                pair[1].0.display()
            );
        }
    }
    let count = first.shard[1];
    let missing: Vec<String> = (0..count)
        .filter(|i| !files.iter().any(|(_, p, _)| p.shard[0] == *i))
        .map(|i| i.to_string())
        .collect();
    let mut gaps = Vec::new();
    if !missing.is_empty() {
        let noun = if missing.len() == 1 { "shard" } else { "shards" };
        gaps.push(format!("{noun} {} of {count} missing", missing.join(", ")));
    }
    for (path, p, _) in &files {
        if let Some(why) = &p.partial {
            gaps.push(format!("shard {} of {count} ({}) {why}", p.shard[0], path.display()));
        }
    }
    let partial = (!gaps.is_empty()).then(|| gaps.join("; "));
    if let Some(partial) = &partial
        && !allow_partial
    {
        bail!(
            "not the whole campaign {}: {partial} ({} of {count} shard files given); nothing was written. \
             Give every shard, or merge what there is with --partial, which marks the result as partial",
            first.campaign,
            files.len()
        );
    }
    let provenance = Provenance {
        shard: [0, 1],
        runs: [0, first.total_runs],
        partial: partial.clone(),
        ..first.clone()
    };
    let mut writer = ResultsWriter::create(out, &columns, provenance, stop)
        .with_context(|| format!("cannot write the merged results to {}", out.path().display()))?;
    let mut stats = StatsBuilder::default();
    let mut runs = RunCheck::default();
    for (path, p, mut reader) in files {
        let before = runs.runs;
        while let Some(rows) = reader
            .next_rows()
            .with_context(|| format!("reading {}", path.display()))?
        {
            let new_runs = runs
                .check(&rows, p.runs)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            for row in &rows {
                stats.observe(row);
            }
            writer
                .write(&rows, new_runs)
                .with_context(|| format!("writing {}", out.path().display()))?;
        }
        if runs.runs - before != p.runs_done {
            bail!(
                "{}: holds {} runs, but says it holds {}: the file is damaged",
                path.display(),
                runs.runs - before,
                p.runs_done
            );
        }
    }
    runs.finish().map_err(|e| anyhow::anyhow!("{e}"))?;
    writer
        .close(partial.clone())
        .with_context(|| format!("finishing {}", out.path().display()))?;
    Ok(stats.finish(&first.campaign, false, partial))
}

/// Checks, as the rows stream by, that the runs come in order, each once, each with the same
/// number of rows (one per controller and channel).
#[derive(Default)]
struct RunCheck {
    current: Option<(u64, usize)>,
    per_run: Option<usize>,
    runs: u64,
}

impl RunCheck {
    /// The runs that begin in `rows`, which must lie in `range` = [first, end).
    fn check(&mut self, rows: &[super::Row], [first, end]: [u64; 2]) -> Result<u64, String> {
        let mut new_runs = 0;
        for row in rows {
            if !(first..end).contains(&row.run) {
                return Err(format!("run {} is not among its shard's runs {first}..{end}", row.run));
            }
            match &mut self.current {
                Some((run, n)) if *run == row.run => *n += 1,
                Some((run, _)) if *run > row.run => {
                    return Err(format!("run {} comes after run {run}: is a run given twice?", row.run));
                }
                _ => {
                    self.close()?;
                    self.current = Some((row.run, 1));
                    self.runs += 1;
                    new_runs += 1;
                }
            }
        }
        Ok(new_runs)
    }

    fn close(&mut self) -> Result<(), String> {
        if let Some((run, n)) = self.current.take() {
            let per_run = *self.per_run.get_or_insert(n);
            if n != per_run {
                return Err(format!("run {run} has {n} rows, not {per_run}: the file is damaged"));
            }
        }
        Ok(())
    }

    fn finish(mut self) -> Result<(), String> {
        self.close()
    }
}
