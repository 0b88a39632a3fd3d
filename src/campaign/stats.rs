//! The campaign's summary, computed from the result rows alone, so that one process and merged
//! shards give the same numbers: per controller, the violation rate with its 95 % Wilson
//! interval, the worst margin and its run, and per channel the median and p95 of the settling
//! time and of the input's total variation.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Serialize, Serializer};

use super::reservoir::{RESERVOIR, Reservoir};
use super::results::Row;
use crate::channel::Channel;
use crate::control::Law;

/// z of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignSummary {
    pub campaign: String,
    /// Runs in the results (all shards, when merged).
    pub runs: u64,
    /// Runs whose sampled scenario was not valid, and where (the field at fault → runs; each
    /// row has the whole reason).
    pub rejected: u64,
    pub rejections: BTreeMap<String, u64>,
    pub controllers: Vec<ControllerStats>,
    /// Whether the campaign was stopped (signal) before its end: the figures cover what ran.
    pub interrupted: bool,
    /// Why these figures do not cover the whole campaign (a stop, shards missing from a merge);
    /// none when they do.
    pub partial: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerStats {
    pub name: String,
    #[serde(serialize_with = "law_name")]
    pub law: Law,
    /// Runs simulated (not rejected).
    pub runs: u64,
    /// Runs in which some channel left its bounds, or the controller stopped on a fault (its
    /// error reached the barrier, it flipped or diverged): the guarantee did not hold.
    pub violations: u64,
    /// Of those, the runs in which the controller stopped on a fault.
    pub faults: u64,
    pub violation_rate: f64,
    /// 95 % Wilson interval of the violation rate.
    pub violation_interval: [f64; 2],
    /// The least margin over every run and channel, channel units, and where.
    pub worst_margin: Option<f64>,
    pub worst_run: Option<u64>,
    #[serde(serialize_with = "maybe_channel_name")]
    pub worst_channel: Option<Channel>,
    pub channels: Vec<ChannelStats>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelStats {
    #[serde(serialize_with = "channel_name")]
    pub channel: Channel,
    /// s; none when more than that share of the runs never settled.
    pub settling_median: Option<f64>,
    pub settling_p95: Option<f64>,
    /// Runs that ended outside the settling band.
    pub never_settled: u64,
    /// Total variation of the input per second, input units per s.
    pub tv_median: f64,
    pub tv_p95: f64,
    /// Beyond this many runs the quantiles above are those of a uniform sample of this many
    /// (the same for every thread and shard count); none when they cover every run.
    pub sampled: Option<u64>,
}

/// One run of one controller, as its rows come in.
#[derive(Clone, Copy)]
struct RunSoFar {
    run: u64,
    violated: bool,
    faulted: bool,
    /// The least margin, and its channel.
    margin: f64,
    channel: Channel,
}

/// What the summary keeps of one controller's rows: counters, the worst run, and the settling
/// times and TVs for their quantiles (16 bytes per run and channel, up to [`RESERVOIR`] runs), so
/// that a campaign's memory is bounded whatever its runs. A run's rows come together (one process writes them so, and a
/// merge sorts by run).
struct Gathered {
    law: Law,
    runs: u64,
    violations: u64,
    faults: u64,
    current: Option<RunSoFar>,
    worst: Option<RunSoFar>,
    /// Per channel, in [`Channel::ALL`] order.
    channels: BTreeMap<Channel, ChannelGathered>,
}

impl Gathered {
    fn new(law: Law) -> Self {
        Self {
            law,
            runs: 0,
            violations: 0,
            faults: 0,
            current: None,
            worst: None,
            channels: BTreeMap::new(),
        }
    }

    /// Count the run in progress.
    fn close_run(&mut self) {
        if let Some(done) = self.current.take() {
            self.runs += 1;
            self.violations += u64::from(done.violated);
            self.faults += u64::from(done.faulted);
            let worse = self
                .worst
                .is_none_or(|w| done.margin.total_cmp(&w.margin).then(done.run.cmp(&w.run)).is_lt());
            if worse {
                self.worst = Some(done);
            }
        }
    }
}

/// One channel's rows: each run's settling time (∞ for never) and TV, sampled beyond
/// [`RESERVOIR`] runs, and the exact count of runs that never settled.
struct ChannelGathered {
    runs: Reservoir<(f64, f64)>,
    never_settled: u64,
}

/// A campaign summary being gathered, row by row.
#[derive(Default)]
pub struct StatsBuilder {
    order: Vec<String>,
    gathered: BTreeMap<String, Gathered>,
    rejections: BTreeMap<String, u64>,
    rejected: u64,
    runs: u64,
    last_run: Option<u64>,
}

impl StatsBuilder {
    /// Take one row; the rows of a run must come together.
    pub fn observe(&mut self, row: &Row) {
        let first_row_of_run = self.last_run != Some(row.run);
        if first_row_of_run {
            self.runs += 1;
            self.last_run = Some(row.run);
        }
        if !self.order.contains(&row.controller) {
            self.order.push(row.controller.clone());
        }
        let g = self
            .gathered
            .entry(row.controller.clone())
            .or_insert_with(|| Gathered::new(row.law));
        let Some(m) = &row.metrics else {
            if let Some(reason) = &row.rejected
                && first_row_of_run
            {
                // "`field`: message with the sampled numbers": grouped by the field.
                let field = reason.split(": ").next().unwrap_or(reason);
                *self.rejections.entry(field.to_owned()).or_insert(0) += 1;
                self.rejected += 1;
            }
            return;
        };
        if g.current.is_some_and(|c| c.run != row.run) {
            g.close_run();
        }
        let current = g.current.get_or_insert(RunSoFar {
            run: row.run,
            violated: false,
            faulted: false,
            margin: f64::INFINITY,
            channel: row.channel,
        });
        current.violated |= !m.constraint_held || m.fault.is_some();
        current.faulted |= m.fault.is_some();
        if m.margin < current.margin {
            (current.margin, current.channel) = (m.margin, row.channel);
        }
        let channel = g.channels.entry(row.channel).or_insert_with(|| ChannelGathered {
            runs: Reservoir::default(),
            never_settled: 0,
        });
        // A run cut short by a fault did not settle, whatever it did before.
        let settled = m.settling_time.filter(|_| m.fault.is_none());
        channel.never_settled += u64::from(settled.is_none());
        channel
            .runs
            .offer(row.run, (settled.unwrap_or(f64::INFINITY), m.chattering));
    }

    /// The summary of every row observed.
    /// `partial` says why the rows are not the whole campaign, if they are not.
    pub fn finish(mut self, campaign: &str, interrupted: bool, partial: Option<String>) -> CampaignSummary {
        for g in self.gathered.values_mut() {
            g.close_run();
        }
        let controllers = self
            .order
            .iter()
            .map(|name| {
                let g = &self.gathered[name];
                let (n, violations) = (g.runs, g.violations);
                let worst = g.worst.map(|w| (w.run, w.margin, w.channel));
                ControllerStats {
                    name: name.clone(),
                    law: g.law,
                    runs: n,
                    violations,
                    faults: g.faults,
                    violation_rate: if n > 0 { violations as f64 / n as f64 } else { 0.0 },
                    violation_interval: wilson(violations, n),
                    worst_margin: worst.as_ref().map(|w| w.1),
                    worst_run: worst.as_ref().map(|w| w.0),
                    worst_channel: worst.map(|w| w.2),
                    channels: g
                        .channels
                        .iter()
                        .map(|(&name, channel)| {
                            let finite = |v: f64| v.is_finite().then_some(v);
                            let settling: Vec<f64> = channel.runs.values().map(|v| v.0).collect();
                            let tv: Vec<f64> = channel.runs.values().map(|v| v.1).collect();
                            ChannelStats {
                                channel: name,
                                settling_median: finite(quantile(&settling, 0.5)),
                                settling_p95: finite(quantile(&settling, 0.95)),
                                never_settled: channel.never_settled,
                                tv_median: quantile(&tv, 0.5),
                                tv_p95: quantile(&tv, 0.95),
                                sampled: (channel.runs.seen() > RESERVOIR as u64).then_some(RESERVOIR as u64),
                            }
                        })
                        .collect(),
                }
            })
            .collect();
        CampaignSummary {
            campaign: campaign.to_owned(),
            runs: self.runs,
            rejected: self.rejected,
            rejections: self.rejections,
            controllers,
            interrupted,
            partial,
        }
    }
}

/// The summary writes a law, and a channel, by its name.
fn law_name<S: Serializer>(law: &Law, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(law.name())
}

fn channel_name<S: Serializer>(channel: &Channel, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(channel.name())
}

fn maybe_channel_name<S: Serializer>(channel: &Option<Channel>, s: S) -> Result<S::Ok, S::Error> {
    channel.map(Channel::name).serialize(s)
}

/// The 95 % Wilson score interval of k successes in n trials ([0, 1] for none).
pub fn wilson(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    // The bounds at 0 and n successes are exactly 0 and 1; rounding would leave a trace.
    let lo = if k == 0.0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if k == n { 1.0 } else { (centre + half).min(1.0) };
    [lo, hi]
}

/// The nearest-rank `p` quantile (NaN for no values).
fn quantile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// `v` with `decimals` decimals for the table, or in exponent form past 10⁶ in magnitude, where
/// fixed decimals would print hundreds of digits (a margin of −1e200 from a run that diverged).
fn fixed_or_exponent(v: f64, decimals: usize) -> String {
    if v.is_finite() && v.abs() >= 1e6 {
        format!("{v:.3e}")
    } else {
        format!("{v:.decimals$}")
    }
}

impl CampaignSummary {
    /// The summary as a text table.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let opt = |v: Option<f64>| v.map_or("never".to_owned(), |v| format!("{v:.3}"));
        if let Some(partial) = &self.partial {
            let _ = writeln!(out, "PARTIAL: {partial}: these figures are not the whole campaign's");
        }
        let _ = writeln!(
            out,
            "campaign {}: {} runs, {} rejected",
            self.campaign, self.runs, self.rejected
        );
        let _ = writeln!(
            out,
            "violations: runs that left a bound or stopped on a fault (barrier reached, flip, divergence)"
        );
        for (reason, count) in &self.rejections {
            let _ = writeln!(out, "  rejected {count}× at {reason} (each row says why)");
        }
        let _ = writeln!(
            out,
            "{:<16} {:>6} {:>10} {:>7} {:>9} {:>17} {:>12} {:>6}",
            "controller", "runs", "violations", "faults", "rate", "95% Wilson", "worst margin", "run"
        );
        for c in &self.controllers {
            let _ = writeln!(
                out,
                "{:<16} {:>6} {:>10} {:>7} {:>8.2}% {:>7.2}%–{:>6.2}% {:>12} {:>6}",
                c.name,
                c.runs,
                c.violations,
                c.faults,
                100.0 * c.violation_rate,
                100.0 * c.violation_interval[0],
                100.0 * c.violation_interval[1],
                c.worst_margin.map_or("-".into(), |m| fixed_or_exponent(m, 5)),
                c.worst_run.map_or("-".into(), |r| r.to_string())
            );
        }
        let _ = writeln!(
            out,
            "{:<16} {:<8} {:>11} {:>11} {:>7} {:>12} {:>12}",
            "controller", "channel", "settle p50", "settle p95", "never", "TV/s p50", "TV/s p95"
        );
        for c in &self.controllers {
            for ch in &c.channels {
                let _ = writeln!(
                    out,
                    "{:<16} {:<8} {:>11} {:>11} {:>7} {:>12} {:>12}",
                    c.name,
                    ch.channel.name(),
                    opt(ch.settling_median),
                    opt(ch.settling_p95),
                    ch.never_settled,
                    fixed_or_exponent(ch.tv_median, 4),
                    fixed_or_exponent(ch.tv_p95, 4)
                );
            }
        }
        if self.interrupted {
            let _ = writeln!(out, "interrupted: the figures cover the runs that finished");
        }
        if let Some(n) = self
            .controllers
            .iter()
            .flat_map(|c| &c.channels)
            .find_map(|c| c.sampled)
        {
            let _ = writeln!(
                out,
                "settling and TV/s quantiles: of a uniform sample of {n} runs (the same on every machine and shard count)"
            );
        }
        out
    }
}

#[cfg(test)]
#[path = "stats_tests.rs"]
mod tests;
