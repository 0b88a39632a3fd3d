//! Running a campaign's share of runs on a thread pool, streaming rows to Parquet, with progress
//! and a clean stop; and merging shards.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::picture::Picture;
use super::results::{self, ResultsWriter, Row};
use super::spec::Campaign;
use super::stats::{CampaignSummary, StatsBuilder};

/// Which share of the runs this process takes: shard `index` of `count`, a contiguous block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// The run indices of this shard of `total` runs.
    pub fn runs(&self, total: u64) -> std::ops::Range<u64> {
        // In 128 bits: index × total may not fit in 64.
        let at = |i: u64| (u128::from(i) * u128::from(total) / u128::from(self.count)) as u64;
        at(self.index)..at(self.index + 1)
    }
}

#[derive(Debug, Clone)]
pub struct CampaignOptions {
    /// The results file.
    pub out: PathBuf,
    pub shard: Shard,
    /// Worker threads; none for every core.
    pub threads: Option<usize>,
    /// Write the N runs with the least margin of each controller as scenario files.
    pub keep_worst: usize,
    /// Set from outside (a signal) to stop at the next runs; what finished is kept.
    pub stop: Arc<AtomicBool>,
    /// Report progress on stderr.
    pub progress: bool,
    /// Also record the campaign as a picture to this .rrd file.
    pub save: Option<PathBuf>,
}

#[derive(Debug, Clone)]
pub struct CampaignReport {
    pub summary: CampaignSummary,
    /// Runs that finished (simulated or rejected).
    pub runs_done: u64,
    pub wall_time: f64,
    /// Scenario files written for the worst runs.
    pub worst: Vec<PathBuf>,
}

/// Runs per batch handed to the pool: each batch is one row group of the results.
const BATCH: u64 = 256;

/// Run this shard of `campaign`, writing its rows to `options.out`.
pub fn execute(campaign: &Campaign, options: &CampaignOptions) -> anyhow::Result<CampaignReport> {
    let started = Instant::now();
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(threads) = options.threads {
        pool = pool.num_threads(threads);
    }
    let pool = pool.build().context("starting the worker threads")?;
    let runs = options.shard.runs(campaign.total_runs());
    let mut writer = ResultsWriter::create(&options.out, &campaign.columns())
        .with_context(|| format!("cannot write the results to {}", options.out.display()))?;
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
        let results: Vec<_> = pool.install(|| {
            (start..end)
                .into_par_iter()
                .map(|index| {
                    // A stop skips the runs not yet begun; the finished ones are kept.
                    let result = (!options.stop.load(Ordering::SeqCst)).then(|| campaign.simulate(index));
                    progress.tick();
                    result
                })
                .collect()
        });
        let mut batch = Vec::with_capacity(results.len() * 8);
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
            done += 1;
        }
        writer
            .write(&batch)
            .with_context(|| format!("writing the results to {}", options.out.display()))?;
        start = end;
    }
    progress.finish();
    writer
        .close()
        .with_context(|| format!("finishing the results file {}", options.out.display()))?;
    let interrupted = done < runs.end - runs.start;
    let worst = worst.write(campaign, &options.out)?;
    if let (Some(picture), Some(path)) = (&picture, &options.save) {
        picture
            .save(&campaign.name, path)
            .with_context(|| format!("cannot write the recording to {}", path.display()))?;
    }
    Ok(CampaignReport {
        summary: stats.finish(&campaign.name, interrupted),
        runs_done: done,
        wall_time: started.elapsed().as_secs_f64(),
        worst,
    })
}

/// Merge shard results into `out`, rows sorted by run, controller and channel as one process
/// writes them; returns the summary of all of them.
pub fn merge(name: &str, shards: &[PathBuf], out: &Path) -> anyhow::Result<CampaignSummary> {
    let mut columns = None;
    let mut rows: Vec<Row> = Vec::new();
    for shard in shards {
        let (names, shard_rows) =
            results::read(shard).with_context(|| format!("reading the results {}", shard.display()))?;
        match &columns {
            None => columns = Some(names),
            Some(first) if *first != names => anyhow::bail!(
                "{} varies {names:?}, the first shard {first:?}: shards of one campaign vary the same fields",
                shard.display()
            ),
            Some(_) => {}
        }
        rows.extend(shard_rows);
    }
    // Each run's rows are contiguous and in order within a shard: sort the runs, keep each
    // run's own order.
    rows.sort_by_key(|row| row.run);
    let mut seen = BTreeMap::new();
    for row in &rows {
        *seen.entry(row.run).or_insert(0) += 1;
    }
    let controllers: std::collections::BTreeSet<&str> = rows.iter().map(|r| r.controller.as_str()).collect();
    let per_run = controllers.len() * 4;
    if let Some((run, n)) = seen.iter().find(|(_, n)| **n != per_run) {
        anyhow::bail!("run {run} has {n} rows, not {per_run}: is a shard (or an earlier merge) given twice?");
    }
    let mut writer = ResultsWriter::create(out, &columns.unwrap_or_default())
        .with_context(|| format!("cannot write the merged results to {}", out.display()))?;
    let mut stats = StatsBuilder::default();
    for chunk in rows.chunks(BATCH as usize * 8) {
        for row in chunk {
            stats.observe(row);
        }
        writer
            .write(chunk)
            .with_context(|| format!("writing {}", out.display()))?;
    }
    writer.close().with_context(|| format!("finishing {}", out.display()))?;
    Ok(stats.finish(name, false))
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

/// The runs with the least margin, per controller.
struct WorstRuns {
    keep: usize,
    /// Per controller: (faulted, margin, run), the worst first: a run that stopped on a fault,
    /// then the least margin.
    worst: BTreeMap<String, Vec<(bool, f64, u64)>>,
    /// Names the files of a shard apart from those of the others.
    suffix: String,
}

impl WorstRuns {
    fn new(keep: usize, shard: Shard) -> Self {
        Self {
            keep,
            worst: BTreeMap::new(),
            suffix: if shard == Shard::WHOLE {
                String::new()
            } else {
                format!(".shard-{}-of-{}", shard.index, shard.count)
            },
        }
    }

    /// One run's rows.
    fn observe(&mut self, rows: &[Row]) {
        if self.keep == 0 {
            return;
        }
        let mut least: BTreeMap<&str, (bool, f64)> = BTreeMap::new();
        for row in rows {
            if let Some(m) = &row.metrics {
                let entry = least.entry(&row.controller).or_insert((false, f64::INFINITY));
                *entry = (entry.0 || m.fault.is_some(), entry.1.min(m.margin));
            }
        }
        for (controller, (faulted, margin)) in least {
            let list = self.worst.entry(controller.to_owned()).or_default();
            list.push((faulted, margin, rows[0].run));
            list.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
            list.truncate(self.keep);
        }
    }

    /// Write each as an ordinary scenario next to `out`: `worst-CONTROLLER-K.toml`.
    fn write(&self, campaign: &Campaign, out: &Path) -> anyhow::Result<Vec<PathBuf>> {
        let dir = out.parent().unwrap_or(Path::new(""));
        let mut written = Vec::new();
        for (controller, list) in &self.worst {
            for (k, (faulted, margin, run)) in list.iter().enumerate() {
                let spec = campaign.run_spec(*run);
                let path = dir.join(format!("worst-{controller}-{}{}.toml", k + 1, self.suffix));
                let what = if *faulted {
                    "stopped on a fault; least margin"
                } else {
                    "least margin"
                };
                let text = format!(
                    "# Run {run} of campaign {} ({}): {controller} {what} {margin}.\n# Every sampled value is written in; run it with `quadviz {} --save worst.rrd`.\n{}",
                    campaign.name,
                    campaign.path.display(),
                    path.display(),
                    campaign.scenario_text(&spec)
                );
                std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
                written.push(path);
            }
        }
        Ok(written)
    }
}
