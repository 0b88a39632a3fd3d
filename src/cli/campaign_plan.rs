//! `quadviz campaign` resolved: which campaign, which shard (from the flags or a cluster's
//! environment), and where the results go.

use std::path::{Path, PathBuf};

use super::args::{CampaignArgs, CampaignCommand};
use crate::campaign::Shard;

/// A campaign run, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignPlan {
    pub campaign: PathBuf,
    /// The results file, if not the default next to the campaign.
    pub out: Option<PathBuf>,
    pub summary: Option<PathBuf>,
    pub keep_worst: usize,
    /// Record the campaign's picture to this .rrd file.
    pub save: Option<PathBuf>,
    pub shard: Shard,
    pub threads: Option<usize>,
    pub quiet: bool,
}

/// A merge of shard results.
#[derive(Debug, Clone, PartialEq)]
pub struct MergePlan {
    pub shards: Vec<PathBuf>,
    pub out: PathBuf,
    pub summary: Option<PathBuf>,
    /// Merge an incomplete set, marked as partial.
    pub partial: bool,
    pub quiet: bool,
}

/// What `quadviz campaign` was asked to do.
#[derive(Debug, Clone, PartialEq)]
pub enum CampaignTask {
    Run(CampaignPlan),
    Merge(MergePlan),
}

impl CampaignArgs {
    /// `env` reads the environment (the shard of a cluster job).
    pub(super) fn plan(self, env: impl Fn(&str) -> Option<String>) -> Result<CampaignTask, String> {
        if let Some(CampaignCommand::Merge {
            shards,
            out,
            summary,
            partial,
            quiet,
        }) = self.merge
        {
            return Ok(CampaignTask::Merge(MergePlan {
                shards,
                out,
                summary,
                partial,
                quiet,
            }));
        }
        Ok(CampaignTask::Run(CampaignPlan {
            // clap requires the campaign whenever there is no `merge`.
            campaign: self.campaign.unwrap_or_default(),
            out: self.out,
            summary: self.summary,
            keep_worst: self.keep_worst,
            save: self.save,
            shard: shard(self.shard, self.shards, env)?,
            threads: self.threads.map(|t| t as usize),
            quiet: self.quiet,
        }))
    }
}

/// The shard: `--shard I/N`; else a Slurm array task (SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN
/// of SLURM_ARRAY_TASK_COUNT); else a Kubernetes Indexed Job (JOB_COMPLETION_INDEX of
/// `--shards N`); else the whole campaign.
pub fn shard(
    explicit: Option<(u64, u64)>,
    shards: Option<u64>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Shard, String> {
    let number = |name: &str| -> Result<Option<u64>, String> {
        env(name)
            .map(|v| {
                v.trim()
                    .parse::<u64>()
                    .map_err(|_| format!("{name}='{v}' is not a whole number"))
            })
            .transpose()
    };
    let (index, count) = if let Some(pair) = explicit {
        pair
    } else if let Some((id, count)) = both("SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", &number)? {
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        let offset = id
            .checked_sub(min)
            .ok_or("SLURM_ARRAY_TASK_ID is below SLURM_ARRAY_TASK_MIN")?;
        if offset % step != 0 {
            return Err(format!(
                "SLURM_ARRAY_TASK_ID={id} is not SLURM_ARRAY_TASK_MIN={min} plus a multiple of SLURM_ARRAY_TASK_STEP={step}"
            ));
        }
        (offset / step, count)
    } else if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let count = shards.ok_or(
            "JOB_COMPLETION_INDEX is set but not the shard count: give --shards N (Kubernetes does not pass it)",
        )?;
        (index, count)
    } else if let Some(count) = shards {
        return Err(format!(
            "--shards {count} is given but JOB_COMPLETION_INDEX is not set: --shards is for a Kubernetes \
             Indexed Job; elsewhere give --shard I/{count}"
        ));
    } else {
        return Ok(Shard::WHOLE);
    };
    if count == 0 || index >= count {
        return Err(format!("shard {index} of {count}: the index must be in 0..{count}"));
    }
    Ok(Shard { index, count })
}

/// Both of a pair of variables, or neither; one without the other is an error, never a silent
/// run of the whole campaign in every task.
fn both(
    first: &str,
    second: &str,
    number: &impl Fn(&str) -> Result<Option<u64>, String>,
) -> Result<Option<(u64, u64)>, String> {
    match (number(first)?, number(second)?) {
        (Some(a), Some(b)) => Ok(Some((a, b))),
        (None, None) => Ok(None),
        (Some(_), None) => Err(format!(
            "{first} is set but not {second}: this looks like a cluster job with part of its environment; \
             set both, or give --shard I/N"
        )),
        (None, Some(_)) => Err(format!(
            "{second} is set but not {first}: this looks like a cluster job with part of its environment; \
             set both, or give --shard I/N"
        )),
    }
}

/// Where a shard's results go by default: NAME.parquet, or NAME.shard-I-of-N.parquet.
pub(super) fn default_out(campaign: &Path, shard: Shard) -> PathBuf {
    let stem = campaign
        .file_stem()
        .map_or("campaign".into(), |s| s.to_string_lossy().into_owned());
    let name = if shard == Shard::WHOLE {
        format!("{stem}.parquet")
    } else {
        format!("{stem}.shard-{}-of-{}.parquet", shard.index, shard.count)
    };
    campaign.with_file_name(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| vars.iter().find(|(k, _)| *k == name).map(|(_, v)| (*v).to_owned())
    }

    #[test]
    fn the_shard_comes_from_the_flag_slurm_or_kubernetes() {
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
        ];
        assert_eq!(shard(None, None, env(&slurm)), Ok(Shard { index: 2, count: 4 }));
        assert_eq!(
            shard(Some((1, 3)), None, env(&slurm)),
            Ok(Shard { index: 1, count: 3 }),
            "the flag wins"
        );
        let k8s = [("JOB_COMPLETION_INDEX", "2")];
        assert_eq!(shard(None, Some(3), env(&k8s)), Ok(Shard { index: 2, count: 3 }));
        assert!(shard(None, None, env(&k8s)).unwrap_err().contains("--shards N"));
        assert!(shard(None, Some(2), env(&k8s)).unwrap_err().contains("0..2"));
        assert_eq!(shard(None, None, env(&[])), Ok(Shard::WHOLE));
        assert!(shard(None, None, env(&[("JOB_COMPLETION_INDEX", "x")])).is_err());
    }

    #[test]
    fn part_of_a_cluster_environment_is_an_error_not_the_whole_campaign() {
        let id_only = [("SLURM_ARRAY_TASK_ID", "1")];
        assert!(
            shard(None, None, env(&id_only))
                .unwrap_err()
                .contains("SLURM_ARRAY_TASK_COUNT")
        );
        let count_only = [("SLURM_ARRAY_TASK_COUNT", "4")];
        assert!(
            shard(None, None, env(&count_only))
                .unwrap_err()
                .contains("SLURM_ARRAY_TASK_ID")
        );
        assert!(
            shard(None, Some(4), env(&[]))
                .unwrap_err()
                .contains("JOB_COMPLETION_INDEX")
        );
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "2"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ];
        assert_eq!(shard(None, None, env(&stepped)), Ok(Shard { index: 2, count: 3 }));
    }

    #[test]
    fn shards_cover_every_run_once() {
        for count in 1..=7 {
            let mut covered = Vec::new();
            for index in 0..count {
                covered.extend(Shard { index, count }.runs(1000));
            }
            assert_eq!(covered, (0..1000).collect::<Vec<_>>());
        }
    }

    #[test]
    fn results_go_next_to_the_campaign_by_default() {
        let c = Path::new("campaigns/paper-robustness.toml");
        assert_eq!(
            default_out(c, Shard::WHOLE),
            Path::new("campaigns/paper-robustness.parquet")
        );
        assert_eq!(
            default_out(c, Shard { index: 1, count: 3 }),
            Path::new("campaigns/paper-robustness.shard-1-of-3.parquet")
        );
    }
}
