//! `--keep-worst N`: the N runs with the least margin of each controller, written as ordinary
//! scenarios into a folder of their own beside the results (`RESULTS.worst/`). The folder holds a
//! list of what quadviz wrote there; a new set replaces only that, and a folder without it (or a
//! file of that name) is someone else's and is refused before the campaign runs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use anyhow::Context as _;

use super::results::Row;
use super::shard::Shard;
use super::spec::Campaign;
use crate::output::{Output, OutputError, directory_of};

/// The list of files the folder's last set wrote, one name a line.
const LIST: &str = ".quadviz-worst";

/// Where a results file's worst runs go: `RESULTS.worst/` beside it.
pub fn folder_for(results: &Path) -> PathBuf {
    let name = results
        .file_stem()
        .map_or("campaign".into(), |s| s.to_string_lossy().into_owned());
    results.with_file_name(format!("{name}.worst"))
}

/// Check, before the campaign runs, that `folder` is absent or one quadviz made.
pub fn check_folder(folder: &Path) -> Result<(), OutputError> {
    let refuse = |reason: &str| OutputError::Unusable {
        what: "the worst runs (--keep-worst)".into(),
        path: folder.display().to_string(),
        reason: reason.to_owned(),
    };
    match std::fs::symlink_metadata(folder) {
        Err(_) => {
            if directory_of(folder).is_dir() {
                Ok(())
            } else {
                Err(refuse("its directory does not exist"))
            }
        }
        Ok(meta) if !meta.is_dir() => Err(refuse(
            "it exists and is not a folder; move it, or choose another --out",
        )),
        Ok(_) if !folder.join(LIST).is_file() => Err(refuse(
            "the folder exists and was not made by --keep-worst (it has no .quadviz-worst list); move it, or choose another --out",
        )),
        Ok(_) => Ok(()),
    }
}

/// The runs with the least margin, per controller.
pub struct WorstRuns {
    keep: usize,
    /// Per controller: (faulted, margin, run), the worst first: a run that stopped on a fault,
    /// then the least margin.
    worst: BTreeMap<String, Vec<(bool, f64, u64)>>,
    /// Names the files of a shard apart from those of the others.
    suffix: String,
}

impl WorstRuns {
    pub fn new(keep: usize, shard: Shard) -> Self {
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
    pub fn observe(&mut self, rows: &[Row]) {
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

    /// Write each as an ordinary scenario, `worst-CONTROLLER-K.toml`, into `folder` (checked by
    /// [`check_folder`]), in place of the set quadviz wrote there before.
    pub fn write(&self, campaign: &Campaign, folder: &Path, stop: &AtomicBool) -> anyhow::Result<Vec<PathBuf>> {
        if self.keep == 0 {
            return Ok(Vec::new());
        }
        std::fs::create_dir_all(folder).with_context(|| format!("creating {}", folder.display()))?;
        let list = folder.join(LIST);
        let previous = std::fs::read_to_string(&list).unwrap_or_default();
        let mut written = Vec::new();
        let mut names = Vec::new();
        for (controller, list) in &self.worst {
            for (k, (faulted, margin, run)) in list.iter().enumerate() {
                let spec = campaign.run_spec(*run);
                let name = format!("worst-{controller}-{}{}.toml", k + 1, self.suffix);
                let path = folder.join(&name);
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
                Output::resolve(&path, "a worst run")?
                    .write(text.as_bytes(), stop)
                    .with_context(|| format!("writing {}", path.display()))?;
                written.push(path);
                names.push(name);
            }
        }
        // The earlier set's files that this one did not overwrite (it kept more runs).
        // Only names of the form it writes, inside the folder, whatever the list says.
        let of_ours = |n: &&str| n.starts_with("worst-") && n.ends_with(".toml") && !n.contains('/');
        for name in previous
            .lines()
            .filter(of_ours)
            .filter(|n| !names.iter().any(|m| m == n))
        {
            let _ = std::fs::remove_file(folder.join(name));
        }
        Output::resolve(&list, "the list of worst runs")?
            .write((names.join("\n") + "\n").as_bytes(), stop)
            .with_context(|| format!("writing {}", list.display()))?;
        Ok(written)
    }
}
