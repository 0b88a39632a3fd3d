//! Running a campaign's share of runs on a thread pool, streaming rows to Parquet, with progress
//! and a clean stop.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context as _;
use arrow_array::RecordBatch;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::picture::Picture;
use super::provenance::Provenance;
use super::results;
use super::shard::Shard;
use super::spec::Campaign;
use super::stats::{CampaignSummary, StatsBuilder};
use super::worst::{self, WorstRuns};
use super::writer::ResultsWriter;
use crate::output::Output;

/// The most worker threads a campaign takes. Its runs are CPU-bound, so threads beyond the cores
/// only contend for them: 10000 threads ran 54 times slower than one per core.
pub const MAX_THREADS: usize = 1024;

#[derive(Debug, Clone)]
pub struct CampaignOptions {
    /// The results file, if any.
    pub out: Option<Output>,
    /// Keep the results in memory too, in [`CampaignReport::batches`] (for Python).
    pub collect: bool,
    pub shard: Shard,
    /// Worker threads; none for every core.
    pub threads: Option<usize>,
    /// Write the N runs with the least margin of each controller as scenario files, into
    /// [`worst::folder_for`] the results (checked with [`worst::check_folder`]); needs `out`.
    pub keep_worst: usize,
    /// Set from outside (a signal) to stop at the next runs; what finished is kept.
    pub stop: Arc<AtomicBool>,
    /// Report progress on stderr.
    pub progress: bool,
    /// Also record the campaign as a picture to this .rrd file.
    pub save: Option<Output>,
}

#[derive(Debug, Clone)]
pub struct CampaignReport {
    pub summary: CampaignSummary,
    /// Runs that finished (simulated or rejected).
    pub runs_done: u64,
    pub wall_time: f64,
    /// Scenario files written for the worst runs.
    pub worst: Vec<PathBuf>,
    /// The results, in the results file's schema, when [`CampaignOptions::collect`] asked.
    pub batches: Vec<RecordBatch>,
    /// Where the results file went: `out`, or beside it when a stopped campaign found a
    /// complete result there ([`super::writer::beside`]).
    pub results: Option<PathBuf>,
}

/// Runs per batch handed to the pool.
const BATCH: u64 = 256;

/// Consecutive runs a worker takes at once: as many as the widest SIMD lanes step side by side.
const GROUP: usize = 8;

/// Run this shard of `campaign`, writing its rows to `options.out`.
pub fn execute(campaign: &Campaign, options: &CampaignOptions) -> anyhow::Result<CampaignReport> {
    // Each run is made from the campaign's scenario document, which can hold only the file's
    // own controllers: one added in code would have rows but never fly.
    if let Some(added) = campaign.base.controllers.iter().find(|c| c.design.law().is_none()) {
        anyhow::bail!(
            "controller \"{}\" was added in code: a campaign flies the controllers its scenario file gives",
            added.name
        );
    }
    anyhow::ensure!(
        options.keep_worst == 0 || options.out.is_some(),
        "keeping the worst runs needs a results file, beside which they are written"
    );
    let started = Instant::now();
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = options.threads {
        pool = pool.num_threads(threads);
    }
    let pool = pool.build().context("starting the worker threads")?;
    let runs = options.shard.runs(campaign.total_runs());
    let out = options
        .out
        .as_ref()
        .map_or_else(String::new, |o| o.path().display().to_string());
    let provenance = Provenance::new(campaign, [options.shard.index, options.shard.count], runs.clone());
    let columns = campaign.columns();
    let schema = results::schema(&columns);
    let mut writer = options
        .out
        .as_ref()
        .map(|output| ResultsWriter::create(output, &columns, provenance, &options.stop))
        .transpose()
        .with_context(|| format!("cannot write the results to {out}"))?;
    let mut batches = Vec::new();
    let mut stats = StatsBuilder::default();
    let mut worst = WorstRuns::new(options.keep_worst, options.shard);
    let mut picture = options
        .save
        .as_ref()
        .map(|_| Picture::new(&campaign.base, campaign.columns()));
    let progress = Progress::new(options.progress, &campaign.name, runs.end - runs.start);
    let mut done = 0;
    let mut start = runs.start;
    while start < runs.end && !options.stop.load(Ordering::SeqCst) {
        let end = (start + BATCH).min(runs.end);
        let groups: Vec<_> = (start..end)
            .step_by(GROUP)
            .map(|from| from..(from + GROUP as u64).min(end))
            .collect();
        let results: Vec<Vec<_>> = pool.install(|| {
            groups
                .into_par_iter()
                .map(|group| {
                    // A stop skips the runs not yet begun; the finished ones are kept.
                    if options.stop.load(Ordering::SeqCst) {
                        return Vec::new();
                    }
                    let results = campaign.simulate_many(group);
                    results.iter().for_each(|_| progress.tick());
                    results
                })
                .collect()
        });
        let mut batch = Vec::with_capacity(results.len() * 8);
        let mut finished = 0;
        for result in results.iter().flatten() {
            let rows = results::rows(campaign, result);
            for row in &rows {
                stats.observe(row);
            }
            worst.observe(&rows);
            if let Some(picture) = &mut picture {
                picture.observe(&rows);
            }
            batch.extend(rows);
            finished += 1;
        }
        let batch = results::batch(&schema, &columns, &batch)?;
        if let Some(writer) = &mut writer {
            writer
                .write_batch(&batch, finished)
                .with_context(|| format!("writing the results to {out}"))?;
        }
        if options.collect {
            batches.push(batch);
        }
        done += finished;
        start = end;
    }
    progress.finish();
    let expected = runs.end - runs.start;
    let partial = (done < expected).then(|| format!("stopped after {done} of {expected} runs"));
    let results = match writer {
        Some(writer) => Some(
            writer
                .close(partial.clone())
                .with_context(|| format!("finishing the results file {out}"))?,
        ),
        None => None,
    };
    let worst = match &options.out {
        Some(output) => worst.write(campaign, &worst::folder_for(output.path()), &options.stop)?,
        None => Vec::new(),
    };
    if let (Some(picture), Some(output)) = (&picture, &options.save) {
        picture
            .save(&campaign.name, output, &options.stop)
            .with_context(|| format!("cannot write the recording to {}", output.path().display()))?;
    }
    Ok(CampaignReport {
        summary: stats.finish(&campaign.name, partial.is_some(), partial),
        runs_done: done,
        wall_time: started.elapsed().as_secs_f64(),
        worst,
        batches,
        results,
    })
}

/// Progress on stderr: a bar on a terminal, otherwise a plain line every few seconds.
struct Progress {
    bar: Option<ProgressBar>,
    plain: Option<PlainProgress>,
}

struct PlainProgress {
    name: String,
    total: u64,
    done: std::sync::atomic::AtomicU64,
    started: Instant,
    last: std::sync::Mutex<Instant>,
}

/// How often plain progress lines come.
const PLAIN_PERIOD: Duration = Duration::from_secs(5);

impl Progress {
    fn new(enabled: bool, name: &str, total: u64) -> Self {
        if !enabled {
            return Self { bar: None, plain: None };
        }
        if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} runs, {per_sec}, ETA {eta}") {
                bar.set_style(style);
            }
            bar.set_message(name.to_owned());
            return Self {
                bar: Some(bar),
                plain: None,
            };
        }
        Self {
            bar: None,
            plain: Some(PlainProgress {
                name: name.to_owned(),
                total,
                done: Default::default(),
                started: Instant::now(),
                last: std::sync::Mutex::new(Instant::now()),
            }),
        }
    }

    fn tick(&self) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
        }
        if let Some(p) = &self.plain {
            let done = p.done.fetch_add(1, Ordering::Relaxed) + 1;
            let Ok(mut last) = p.last.lock() else { return };
            if last.elapsed() >= PLAIN_PERIOD {
                *last = Instant::now();
                let rate = done as f64 / p.started.elapsed().as_secs_f64();
                eprintln!(
                    "{}: {done}/{} runs, {rate:.0} runs/s, ETA {:.0} s",
                    p.name,
                    p.total,
                    (p.total - done) as f64 / rate
                );
            }
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }
}
