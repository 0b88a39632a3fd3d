//! `quadviz campaign merge` takes only a whole campaign: every shard once, of one campaign, each
//! complete. Anything less is refused, naming what is missing, unless asked for with
//! `--partial`, and then the file, the JSON and the table say "partial".

use crate::common::BoundedOutput as _;
use std::path::{Path, PathBuf};
use std::process::Output;

use quadviz::campaign;

use crate::common::{quadviz, run_ok, write_paper_lasting};

/// A 40-run campaign named `name` in `dir`, sharded three ways; the shard files.
fn three_shards(dir: &Path, name: &str, seed: u64) -> Vec<PathBuf> {
    write_paper_lasting(dir, "base.toml", 0.05);
    let file = crate::common::write_campaign(
        dir,
        &format!("{name}.toml"),
        &format!(
            "base = \"base.toml\"\nruns = 40\nseed = {seed}\n\n[[vary]]\nfield = \"vehicle.mass\"\nuniform = [0.6, 0.8]\n"
        ),
    );
    (0..3)
        .map(|i| {
            run_ok(
                quadviz()
                    .args(["campaign", "-q"])
                    .arg(&file)
                    .args(["--shard", &format!("{i}/3")]),
            );
            dir.join(format!("{name}.shard-{i}-of-3.parquet"))
        })
        .collect()
}

fn merge(shards: &[&Path], out: &Path, extra: &[&str]) -> Output {
    quadviz()
        .args(["campaign", "merge"])
        .args(shards)
        .arg("--out")
        .arg(out)
        .args(extra)
        .bounded_output()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn a_merge_of_one_shard_of_three_is_refused_naming_the_missing_shards() {
    let dir = tempfile::tempdir().unwrap();
    let shards = three_shards(dir.path(), "c", 1);
    let only = dir.path().join("only");
    std::fs::create_dir(&only).unwrap();
    std::fs::copy(&shards[0], only.join("c.shard-0-of-3.parquet")).unwrap();
    let out = dir.path().join("merged.parquet");
    let summary = dir.path().join("merged.json");
    let output = merge(&[&only], &out, &["--summary", summary.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    let err = stderr(&output);
    assert!(
        err.contains("shards 1, 2 of 3 missing") && err.contains("--partial"),
        "{err}"
    );
    assert!(!out.exists() && !summary.exists(), "nothing written");
    assert!(crate::common::partial_files(dir.path()).is_empty());
}

#[test]
fn a_partial_merge_says_so_in_the_file_the_json_and_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let shards = three_shards(dir.path(), "c", 1);
    let out = dir.path().join("merged.parquet");
    let summary = dir.path().join("merged.json");
    let output = merge(
        &[&shards[0], &shards[2]],
        &out,
        &["--partial", "--summary", summary.to_str().unwrap()],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let table = String::from_utf8_lossy(&output.stdout);
    assert!(table.contains("PARTIAL: shard 1 of 3 missing"), "{table}");
    let json = crate::common::read_json(&summary);
    assert_eq!(json["partial"], "shard 1 of 3 missing");
    let reader = campaign::ResultsReader::open(&out).unwrap();
    let provenance = reader.provenance.unwrap();
    assert_eq!(provenance.partial.as_deref(), Some("shard 1 of 3 missing"));
    let rows = campaign::read_results(&out).unwrap().1;
    let shard_rows = |p: &Path| campaign::read_results(p).unwrap().1.len();
    assert_eq!(rows.len(), shard_rows(&shards[0]) + shard_rows(&shards[2]));
    assert_eq!(provenance.runs_done * 8, rows.len() as u64);
    // A partial file merged again stays partial.
    let again = dir.path().join("again.parquet");
    let output = merge(&[&out], &again, &[]);
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    assert!(stderr(&output).contains("shard 1 of 3 missing"), "{}", stderr(&output));
}

#[test]
fn every_shard_merges_into_the_rows_of_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let shards = three_shards(dir.path(), "c", 1);
    let whole = dir.path().join("whole.parquet");
    run_ok(
        quadviz()
            .args(["campaign", "-q"])
            .arg(dir.path().join("c.toml"))
            .arg("--out")
            .arg(&whole),
    );
    let out = dir.path().join("merged.parquet");
    // In any order, and as a folder.
    let output = merge(&[&shards[2], &shards[0], &shards[1]], &out, &[]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        campaign::read_results(&out).unwrap(),
        campaign::read_results(&whole).unwrap()
    );
    let provenance = campaign::ResultsReader::open(&out).unwrap().provenance.unwrap();
    assert_eq!(
        (provenance.shard, provenance.runs_done, provenance.partial),
        ([0, 1], 40, None)
    );
}

#[test]
fn duplicate_and_foreign_shards_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let shards = three_shards(dir.path(), "c", 1);
    let out = dir.path().join("merged.parquet");
    let output = merge(&[&shards[0], &shards[0], &shards[1], &shards[2]], &out, &[]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("shard 0 of 3 is given twice"),
        "{}",
        stderr(&output)
    );
    // The same campaign with another seed is another campaign.
    let other = tempfile::tempdir().unwrap();
    let foreign = three_shards(other.path(), "c", 2);
    let output = merge(&[&shards[0], &foreign[1], &shards[2]], &out, &[]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("only the shards of one run of one campaign merge"),
        "{}",
        stderr(&output)
    );
    // A whole merged file beside its own shards.
    run_ok(
        quadviz()
            .args(["campaign", "merge", "-q"])
            .args(&shards)
            .arg("--out")
            .arg(&out),
    );
    let again = dir.path().join("again.parquet");
    let output = merge(&[&out, &shards[0]], &again, &[]);
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    assert!(!again.exists());
}
