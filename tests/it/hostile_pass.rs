//! What a hostile pass over campaigns found, through the binary: outputs that collide with the
//! files `--keep-worst` writes, and a campaign that measured nothing yet exited 0.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{BoundedOutput as _, quadviz, write_campaign, write_paper_lasting};

/// A campaign of `runs` runs of the paper lasting 0.05 s, varying `field` uniformly over `range`.
fn campaign(dir: &Path, runs: u64, field: &str, range: [f64; 2]) -> PathBuf {
    write_paper_lasting(dir, "base.toml", 0.05);
    write_campaign(
        dir,
        "c.toml",
        &format!(
            "base = \"base.toml\"\nruns = {runs}\nseed = 3\n\n[[vary]]\nfield = \"{field}\"\nuniform = [{:?}, {:?}]\n",
            range[0], range[1]
        ),
    )
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn no_output_may_stand_where_keep_worst_writes_its_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let c = campaign(d, 4, "vehicle.mass", [0.6, 0.8]);
    let out = d.join("c.parquet");
    let keep = |extra: &[&std::ffi::OsStr]| {
        quadviz()
            .args(["campaign", "-q"])
            .arg(&c)
            .arg("--out")
            .arg(&out)
            .args(["--keep-worst", "1"])
            .args(extra)
            .bounded_output()
    };
    assert!(keep(&[]).status.success());
    let kept = d.join("c.worst/worst-SMC-1.toml");
    let before = std::fs::read(&kept).unwrap();
    for flag in ["--summary", "--save"] {
        let output = keep(&[flag.as_ref(), kept.as_os_str()]);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{flag}: {err}");
        assert!(
            err.contains("is inside") && err.contains("c.worst") && err.contains(flag),
            "{flag}: {err}"
        );
        assert_eq!(std::fs::read(&kept).unwrap(), before, "{flag} left the kept run alone");
        // Nor a new file in that folder, which the next set would not know to keep.
        let beside = d.join("c.worst/mine.json");
        let output = keep(&[flag.as_ref(), beside.as_os_str()]);
        assert_eq!(output.status.code(), Some(2), "{flag}: {}", stderr(&output));
        assert!(!beside.exists());
    }
}

#[test]
fn a_campaign_whose_every_run_is_rejected_fails_saying_why() {
    let dir = tempfile::tempdir().unwrap();
    // Every roll starts beyond its 0.35 rad bound: each sampled scenario is valid on its own
    // terms, and rejected.
    let c = campaign(dir.path(), 5, "channels.roll.initial.value", [0.36, 0.5]);
    let out = dir.path().join("r.parquet");
    let output = quadviz()
        .args(["campaign", "-q"])
        .arg(&c)
        .arg("--out")
        .arg(&out)
        .bounded_output();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(
        err.contains("every one of the 5 runs was rejected") && err.contains("channels.roll"),
        "{err}"
    );
    assert!(out.is_file(), "the results say why each run was rejected");
    // One run simulated is a result.
    let c = campaign(dir.path(), 5, "channels.roll.initial.value", [0.2, 0.5]);
    let output = quadviz().args(["campaign", "-q"]).arg(&c).bounded_output();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
}

#[test]
fn a_stopped_rerun_never_replaces_a_complete_result() {
    let _cpu = crate::common::timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("prev.parquet");
    let rerun = |runs: u64| {
        let c = campaign(d, runs, "vehicle.mass", [0.6, 0.8]);
        let mut command = quadviz();
        command.args(["campaign", "-q"]).arg(&c).arg("--out").arg(&out);
        command
    };
    assert!(rerun(20).bounded_output().status.success());
    let complete = std::fs::read(&out).unwrap();
    let beside = d.join("prev.partial.parquet");
    // One signal, then two at once (the second settles the file).
    for signals in [1, 2] {
        let mut child = rerun(100_000)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        crate::common::wait_until("the rerun's first results", std::time::Duration::from_secs(60), || {
            crate::common::partial_bytes(d, "prev.parquet") > 5_000
        });
        for _ in 0..signals {
            crate::common::send("TERM", child.id());
        }
        let code = crate::common::exit_within(&mut child, std::time::Duration::from_secs(30));
        let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
        assert_eq!(code, Some(143), "{err}");
        assert_eq!(
            std::fs::read(&out).unwrap(),
            complete,
            "{signals} signal(s): the complete result is kept: {err}"
        );
        let reader = quadviz::campaign::ResultsReader::open(&beside).unwrap_or_else(|e| panic!("{e}: {err}"));
        let provenance = reader.provenance.clone().unwrap();
        assert!(
            provenance.partial.is_some() && provenance.runs_done > 0,
            "{provenance:?}"
        );
        let rows = quadviz::campaign::read_results(&beside).unwrap().1;
        assert_eq!(
            rows.len() as u64,
            provenance.runs_done * 8,
            "the runs computed are kept"
        );
        assert!(err.contains("prev.partial.parquet"), "stderr says where: {err}");
        std::fs::remove_file(&beside).unwrap();
    }
}

#[test]
fn a_whole_number_field_is_not_varied_and_the_message_quotes_no_value_the_file_lacks() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign(dir.path(), 2, "seed", [1.0, 5.0]);
    let output = quadviz().args(["campaign", "-q"]).arg(&c).bounded_output();
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert!(
        err.contains("it takes a whole number") && !err.contains("`1.0`"),
        "{err}"
    );
}

#[test]
fn one_signal_ends_the_wait_for_a_fifo_that_has_no_reader() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scenario = write_paper_lasting(d, "short.toml", 0.2);
    let c = campaign(d, 2, "vehicle.mass", [0.6, 0.8]);
    let fifo = d.join("ff");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let cases: [(&str, Vec<std::ffi::OsString>); 3] = [
        (
            "--save",
            vec![scenario.clone().into(), "--save".into(), fifo.clone().into()],
        ),
        (
            "--summary",
            vec![scenario.into(), "--summary".into(), fifo.clone().into()],
        ),
        (
            "campaign --out",
            vec!["campaign".into(), c.into(), "--out".into(), fifo.clone().into()],
        ),
    ];
    for (what, args) in cases {
        let mut child = quadviz()
            .args(&args)
            .arg("-q")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Long enough to be waiting for a reader (the runs last 0.2 s of simulated time).
        std::thread::sleep(std::time::Duration::from_secs(2));
        assert!(child.try_wait().unwrap().is_none(), "{what}: waits for a reader");
        crate::common::send("TERM", child.id());
        let code = crate::common::exit_within(&mut child, std::time::Duration::from_secs(30));
        let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
        assert_eq!(code, Some(143), "{what}: {err}");
        assert!(
            err.contains("stopped while waiting for a reader of the FIFO"),
            "{what}: {err}"
        );
    }
}
