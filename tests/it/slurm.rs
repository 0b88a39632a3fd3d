//! A campaign on a real Slurm cluster (one node, on this machine): the shipped job-array
//! template runs one task per shard, the merge runs as a job that depends on the array, and the
//! merged rows are those of one process. `deploy/slurm/local-cluster.sh start` installs and starts
//! the cluster if it is not up (it is idempotent; `.ci/run` starts it before the tests).

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use quadviz::campaign;

use crate::common::{quadviz, run_ok, run_within, timing_sensitive, write_campaign, write_paper_lasting};

/// How long `sbatch --wait` may wait for the array and its dependent merge (seconds of work on
/// an idle node): a job stuck in the queue fails the test, saying so, instead of hanging it.
const SBATCH_LIMIT: Duration = Duration::from_secs(300);
const CLUSTER_LIMIT: Duration = Duration::from_secs(900);

fn deploy(file: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy/slurm").join(file)
}

#[test]
fn a_slurm_job_array_and_its_dependent_merge_give_the_rows_of_one_process() {
    let _cpu = timing_sensitive();
    // The first start installs Slurm from Debian's packages: minutes, not hours.
    let started = run_within(Command::new(deploy("local-cluster.sh")).arg("start"), CLUSTER_LIMIT);
    assert!(
        started.status.success(),
        "the local Slurm cluster did not start:\n{}",
        String::from_utf8_lossy(&started.stderr)
    );
    let dir = tempfile::tempdir().unwrap();
    write_paper_lasting(dir.path(), "short.toml", 1.0);
    let campaign_file = write_campaign(
        dir.path(),
        "slurm.toml",
        "base = \"short.toml\"\nruns = 40\nseed = 3\n[[vary]]\nfield = \"channels.*.disturbance.phase\"\nuniform = [0.0, 6.28]\n",
    );
    let sbatch = |args: &[&std::ffi::OsStr]| {
        let output = run_within(
            Command::new("sbatch")
                .args(args)
                .current_dir(dir.path())
                .env("QUADVIZ", env!("CARGO_BIN_EXE_quadviz")),
            SBATCH_LIMIT,
        );
        assert!(
            output.status.success(),
            "sbatch {args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        String::from_utf8_lossy(&output.stdout).trim().to_owned()
    };
    let out = dir.path().join("out");
    let array = sbatch(&[
        "--parsable".as_ref(),
        "--array=0-2".as_ref(),
        deploy("campaign.sbatch").as_os_str(),
        campaign_file.as_os_str(),
        out.as_os_str(),
    ]);
    let merged = dir.path().join("merged.parquet");
    sbatch(&[
        "--wait".as_ref(),
        format!("--dependency=afterok:{array}").as_ref(),
        deploy("merge.sbatch").as_os_str(),
        out.as_os_str(),
        merged.as_os_str(),
    ]);
    // A dependency that failed cancels the merge, and `--wait` still returns 0: look for it.
    assert!(
        merged.is_file(),
        "the merge did not run: {:?}",
        std::fs::read_dir(dir.path()).unwrap().collect::<Vec<_>>()
    );
    for shard in 0..3 {
        assert!(out.join(format!("shard-{shard}.parquet")).is_file());
    }
    let single = dir.path().join("single.parquet");
    run_ok(
        quadviz()
            .args(["campaign", "-q"])
            .arg(&campaign_file)
            .arg("--out")
            .arg(&single),
    );
    let rows = |path: &Path| campaign::read_results(path).unwrap().1;
    assert_eq!(rows(&merged).len(), 40 * 8);
    assert_eq!(rows(&merged), rows(&single));
    assert!(dir.path().join("merged.json").is_file(), "the merge wrote its summary");
}
