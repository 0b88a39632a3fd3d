//! `quadviz campaign`, carried out: the runs of its shard into results, and `campaign merge`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::Context as _;

use super::campaign_plan::{CampaignPlan, MergePlan, default_out};
use super::failure::{Failure, read_input};
use crate::campaign::{self, Campaign, CampaignOptions, CampaignReport, CampaignSummary};
use crate::output::{self, Output};

pub(super) fn run(plan: CampaignPlan, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    let Some(loaded) = read_input(&stop, &plan.campaign, Campaign::load) else {
        return Ok(());
    };
    let campaign = loaded.map_err(|e| Failure::BadInput(e.to_string()))?;
    // Once for the campaign, not once per run: the runs vary the base, whose warnings these are.
    for warning in &campaign.base.warnings {
        eprintln!(
            "warning: {} (base scenario {}): {warning}",
            campaign.name,
            campaign.base_path.display()
        );
    }
    let out = plan
        .out
        .clone()
        .unwrap_or_else(|| default_out(&plan.campaign, plan.shard));
    let report = run_campaign(&campaign, &plan, Some(&out), stop, false)?;
    if !plan.quiet {
        say!("{}", report.summary.table());
        say!(
            "{} runs in {:.2} s wall, results in {}",
            report.runs_done,
            report.wall_time,
            out.display()
        );
        for path in &report.worst {
            say!("worst run: {}", path.display());
        }
    }
    Ok(())
}

/// Run a campaign already loaded as `quadviz campaign` runs it: every output resolved and checked
/// before the first run, the results written to `out` (if any; with `collect`, kept in the
/// report's batches too), the summary file written. Progress shows unless the plan is quiet.
pub fn run_campaign(
    campaign: &Campaign,
    plan: &CampaignPlan,
    out: Option<&Path>,
    stop: Arc<AtomicBool>,
    collect: bool,
) -> Result<CampaignReport, Failure> {
    let out = out
        .map(|path| Output::resolve(path, "the results (--out)"))
        .transpose()?;
    let summary = plan
        .summary
        .as_deref()
        .map(|p| Output::resolve(p, "the summary (--summary)"))
        .transpose()?;
    let save = plan
        .save
        .as_deref()
        .map(|p| Output::resolve(p, "the picture (--save)"))
        .transpose()?;
    let mut outputs: Vec<(&str, &Output)> = out.iter().map(|o| ("the results (--out)", o)).collect();
    outputs.extend(summary.iter().map(|o| ("the summary (--summary)", o)));
    outputs.extend(save.iter().map(|o| ("the picture (--save)", o)));
    let inputs = [
        ("the campaign", campaign.path.as_path()),
        ("its base scenario", campaign.base_path.as_path()),
    ];
    output::check_distinct(&inputs, &outputs)?;
    if plan.keep_worst > 0 {
        let Some(out) = &out else {
            return Err(Failure::BadInput(
                "quadviz: keeping the worst runs needs a results file (--out), beside which they are written".into(),
            ));
        };
        let folder = campaign::worst_folder(out.path());
        campaign::check_worst_folder(&folder)?;
        let inside = |input: &Path| {
            matches!(
                (output::directory_of(input).canonicalize(), folder.canonicalize()),
                (Ok(a), Ok(b)) if a == b
            )
        };
        for (what, input) in inputs {
            if inside(input) {
                return Err(Failure::BadInput(format!(
                    "quadviz: {what} {} is inside {}, where --keep-worst replaces its files: move it",
                    input.display(),
                    folder.display()
                )));
            }
        }
        // The folder's next set would replace or delete them.
        for (what, output) in &outputs {
            if inside(output.path()) {
                return Err(Failure::BadInput(format!(
                    "quadviz: {what} {} is inside {}, where --keep-worst replaces its files: give it another path",
                    output.path().display(),
                    folder.display()
                )));
            }
        }
    }
    let options = CampaignOptions {
        out: out.clone(),
        collect,
        shard: plan.shard,
        threads: plan.threads,
        keep_worst: plan.keep_worst,
        stop,
        progress: !plan.quiet,
        save,
    };
    let report = campaign::execute(campaign, &options).map_err(Failure::Run)?;
    let stop = &options.stop;
    // A stop is said even with --quiet: what the user has now is not the whole campaign.
    if let Some(partial) = &report.summary.partial {
        match (&out, &report.results) {
            (Some(out), Some(results)) if results != out.path() => eprintln!(
                "quadviz: {partial}: {} holds those runs, marked partial; {} is a complete result, kept",
                results.display(),
                out.path().display()
            ),
            (Some(out), _) => eprintln!(
                "quadviz: {partial}: {} holds those runs, marked partial",
                out.path().display()
            ),
            (None, _) => eprintln!("quadviz: {partial}"),
        }
    }
    write_summary(summary.as_ref(), &report.summary, stop)?;
    every_run_rejected(&report.summary, out.as_ref())?;
    Ok(report)
}

/// A campaign that ran to its end with every run rejected measured nothing: a failure (exit 1),
/// though its results and summary are written, since they say why each run was rejected.
fn every_run_rejected(summary: &CampaignSummary, out: Option<&Output>) -> Result<(), Failure> {
    if summary.interrupted || summary.runs == 0 || summary.rejected < summary.runs {
        return Ok(());
    }
    let reasons: Vec<String> = summary
        .rejections
        .iter()
        .map(|(field, runs)| format!("{field} in {runs}"))
        .collect();
    let rows = out.map_or(String::new(), |o| {
        format!("; {} gives each run's reason", o.path().display())
    });
    Err(Failure::Run(anyhow::anyhow!(
        "every one of the {} runs was rejected, none was simulated (the fields at fault: {}){rows}: narrow the ranges that [[vary]] draws from",
        summary.runs,
        reasons.join(", ")
    )))
}

pub(super) fn merge(plan: MergePlan, stop: &AtomicBool) -> Result<(), Failure> {
    let out = Output::resolve(&plan.out, "the merged results (--out)")?;
    let summary = plan
        .summary
        .as_deref()
        .map(|p| Output::resolve(p, "the summary (--summary)"))
        .transpose()?;
    let mut files = Vec::new();
    for path in &plan.shards {
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("reading {}", path.display()))
                .map_err(Failure::Run)?
                .filter_map(|entry| entry.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "parquet") && !is_output(p, &out))
                .collect();
            found.sort();
            files.extend(found);
        } else {
            files.push(path.clone());
        }
    }
    let inputs: Vec<(&str, &Path)> = files.iter().map(|f| ("a shard's results", f.as_path())).collect();
    let mut outputs = vec![("the merged results (--out)", &out)];
    outputs.extend(summary.iter().map(|o| ("the summary (--summary)", o)));
    output::check_distinct(&inputs, &outputs)?;
    let merged = campaign::merge(&files, &out, plan.partial, stop).map_err(Failure::Run)?;
    if !plan.quiet {
        say!("{}", merged.table());
        say!("{} shard file(s) merged into {}", files.len(), out.path().display());
    }
    write_summary(summary.as_ref(), &merged, stop)
}

/// Whether a file found in a shard folder is the merge's own output (an earlier merge's).
fn is_output(path: &Path, out: &Output) -> bool {
    Output::resolve(path, "").is_ok_and(|found| found.same_file(out))
}

fn write_summary(output: Option<&Output>, summary: &CampaignSummary, stop: &AtomicBool) -> Result<(), Failure> {
    match output {
        Some(output) => super::failure::write_summary(output, summary, stop).map_err(Failure::Run),
        None => Ok(()),
    }
}
