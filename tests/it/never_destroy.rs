//! Nothing the user has is destroyed: no output replaces a device, a FIFO, an input, another
//! output or a file quadviz did not write; a kill or a second signal never costs the previous
//! file or the finished runs; a blocked read still obeys the first signal; runaway inputs are
//! refused before they fill a disk or the memory. Each test pins a case that was reproduced.

use crate::common::BoundedOutput as _;
use std::ffi::CString;
use std::os::unix::ffi::OsStrExt as _;
use std::os::unix::fs::FileTypeExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use quadviz::campaign;

use crate::common::{
    assert_rrd_verifies, exit_within, partial_bytes, partial_files, quadviz, run_ok, scenario, send, wait_until,
    write_paper_lasting,
};

fn c_path(path: &Path) -> CString {
    CString::new(path.as_os_str().as_bytes()).expect("no NUL in a temporary path")
}

/// A character device node in `dir`, made as the test runs (never `/dev/*` itself): (1, 3) is
/// a null device, (1, 5) a zero device, (1, 7) a full one.
fn device(dir: &Path, name: &str, minor: u32) -> PathBuf {
    let path = dir.join(name);
    // SAFETY: a valid C string, and a mode and device number that mknod takes as given.
    let made = unsafe { libc::mknod(c_path(&path).as_ptr(), libc::S_IFCHR | 0o666, libc::makedev(1, minor)) };
    assert_eq!(
        made,
        0,
        "mknod {} (the tests run as root): {}",
        path.display(),
        std::io::Error::last_os_error()
    );
    path
}

fn fifo(dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    // SAFETY: a valid C string and mode.
    assert_eq!(unsafe { libc::mkfifo(c_path(&path).as_ptr(), 0o600) }, 0);
    path
}

fn is_char_device(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

/// A campaign of `runs` short runs of the paper in `dir`, named `name`.toml; its path.
fn campaign_file(dir: &Path, name: &str, runs: u64, seconds: f64) -> PathBuf {
    write_paper_lasting(dir, "base.toml", seconds);
    crate::common::write_campaign(
        dir,
        &format!("{name}.toml"),
        &format!(
            "base = \"base.toml\"\nruns = {runs}\nseed = 3\n\n[[vary]]\nfield = \"vehicle.mass\"\nuniform = [0.6, 0.8]\n"
        ),
    )
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn an_output_never_replaces_a_device_and_writes_into_it_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign_file(dir.path(), "c", 4, 0.05);
    let (null, full) = (device(dir.path(), "null", 3), device(dir.path(), "full", 7));
    let hover = scenario("hover.toml");
    for args in [
        vec![
            "campaign".as_ref(),
            c.as_os_str(),
            "-q".as_ref(),
            "--out".as_ref(),
            null.as_os_str(),
        ],
        vec![hover.as_os_str(), "--save".as_ref(), null.as_os_str()],
        vec![hover.as_os_str(), "--summary".as_ref(), null.as_os_str()],
    ] {
        run_ok(quadviz().args(&args));
        assert!(is_char_device(&null), "{args:?} replaced the null device");
    }
    let output = quadviz()
        .args(["campaign", "-q"])
        .arg(&c)
        .arg("--out")
        .arg(&full)
        .bounded_output();
    assert_eq!(
        output.status.code(),
        Some(1),
        "a full device is a write error: {}",
        stderr(&output)
    );
    assert!(is_char_device(&full), "the full device is still a device");
    // merge --out onto a device: written in place too.
    let shard = dir.path().join("whole.parquet");
    run_ok(quadviz().args(["campaign", "-q"]).arg(&c).arg("--out").arg(&shard));
    run_ok(
        quadviz()
            .args(["campaign", "merge", "-q"])
            .arg(&shard)
            .arg("--out")
            .arg(&null),
    );
    assert!(is_char_device(&null));
    assert!(partial_files(dir.path()).is_empty(), "{:?}", partial_files(dir.path()));
}

#[test]
fn a_symlinked_output_is_written_through_to_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign_file(dir.path(), "c", 4, 0.05);
    let target = dir.path().join("real.parquet");
    let link = dir.path().join("link.parquet");
    std::fs::write(&target, "old").unwrap();
    std::os::unix::fs::symlink(&target, &link).unwrap();
    run_ok(quadviz().args(["campaign", "-q"]).arg(&c).arg("--out").arg(&link));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert_eq!(campaign::read_results(&target).unwrap().1.len(), 4 * 8);
}

#[test]
fn outputs_never_overwrite_inputs_or_each_other() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let c = campaign_file(d, "c", 4, 0.05);
    let s = d.join("base.toml");
    let (a0, a1) = (d.join("a0.parquet"), d.join("a1.parquet"));
    for (i, shard) in [&a0, &a1].into_iter().enumerate() {
        run_ok(
            quadviz()
                .args(["campaign", "-q"])
                .arg(&c)
                .args(["--shard", &format!("{i}/2"), "--out"])
                .arg(shard),
        );
    }
    let p = |path: &Path| path.to_str().unwrap().to_owned();
    let cases: Vec<(Vec<String>, &Path)> = vec![
        (vec![p(&s), "--save".into(), p(&s)], &s),
        (vec![p(&s), "--summary".into(), p(&s)], &s),
        (
            vec![
                p(&s),
                "--save".into(),
                p(&d.join("x.rrd")),
                "--summary".into(),
                p(&d.join("x.rrd")),
            ],
            &s,
        ),
        (vec!["campaign".into(), p(&c), "--out".into(), p(&c)], &c),
        (vec!["campaign".into(), p(&c), "--out".into(), p(&s)], &s),
        (vec!["campaign".into(), p(&c), "--save".into(), p(&c)], &c),
        (vec!["campaign".into(), p(&c), "--summary".into(), p(&s)], &s),
        (
            vec![
                "campaign".into(),
                p(&c),
                "--out".into(),
                p(&d.join("r.parquet")),
                "--summary".into(),
                p(&d.join("r.parquet")),
            ],
            &c,
        ),
        (
            vec![
                "campaign".into(),
                "merge".into(),
                p(&a0),
                p(&a1),
                "--out".into(),
                p(&a0),
            ],
            &a0,
        ),
    ];
    for (args, input) in cases {
        let before = std::fs::read(input).unwrap();
        let output = quadviz().args(&args).bounded_output();
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("are the same file"), "{args:?}: {err}");
        assert_eq!(
            std::fs::read(input).unwrap(),
            before,
            "{args:?} changed {}",
            input.display()
        );
    }
    assert!(
        !d.join("r.parquet").exists() && !d.join("x.rrd").exists(),
        "nothing was written"
    );
}

#[test]
fn keep_worst_writes_its_own_folder_and_replaces_only_its_own_earlier_set() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let c = campaign_file(d, "c", 6, 0.05);
    // A file of the user's with a name --keep-worst once wrote over.
    std::fs::write(d.join("worst-SMC-1.toml"), "mine").unwrap();
    let out = d.join("r.parquet");
    let keep = |out: &Path, n: &str| {
        quadviz()
            .args(["campaign", "-q"])
            .arg(&c)
            .arg("--out")
            .arg(out)
            .args(["--keep-worst", n])
            .bounded_output()
    };
    assert!(keep(&out, "4").status.success());
    assert_eq!(std::fs::read_to_string(d.join("worst-SMC-1.toml")).unwrap(), "mine");
    let folder = d.join("r.worst");
    let names = || {
        let mut n: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with('.'))
            .collect();
        n.sort();
        n
    };
    assert_eq!(names().len(), 8, "4 per controller: {:?}", names());
    std::fs::write(folder.join("notes.txt"), "mine too").unwrap();
    assert!(keep(&out, "1").status.success());
    assert_eq!(
        names(),
        ["notes.txt", "worst-SMC-1.toml", "worst-SMC-BLF-1.toml"],
        "no stale 2..4"
    );
    // A folder of that name that quadviz did not make is refused before the campaign runs.
    let other = d.join("o.parquet");
    std::fs::create_dir(d.join("o.worst")).unwrap();
    let output = keep(&other, "1");
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("not made by --keep-worst"),
        "{}",
        stderr(&output)
    );
    assert!(!other.exists(), "refused before it ran");
}

#[test]
fn output_directories_are_checked_before_the_campaign_runs() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign_file(dir.path(), "c", 4, 0.05);
    for flag in ["--summary", "--save", "--out"] {
        let output = quadviz()
            .args(["campaign", "-q"])
            .arg(&c)
            .arg(flag)
            .arg(dir.path().join("missing/x"))
            .bounded_output();
        assert_eq!(output.status.code(), Some(2), "{flag}: {}", stderr(&output));
        assert!(
            stderr(&output).contains("does not exist"),
            "{flag}: {}",
            stderr(&output)
        );
        assert!(!dir.path().join("c.parquet").exists(), "{flag}: refused before running");
    }
}

#[test]
fn a_kill_during_save_leaves_the_previous_recording_whole() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("old.rrd");
    let short = write_paper_lasting(dir.path(), "short.toml", 0.5);
    run_ok(quadviz().arg(&short).arg("--save").arg(&rrd));
    let before = std::fs::read(&rrd).unwrap();
    let mut child = quadviz()
        .arg(scenario("paper.toml"))
        .args(["--realtime", "--save"])
        .arg(&rrd)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_until("the new recording to grow", Duration::from_secs(10), || {
        partial_bytes(dir.path(), "old.rrd") > 100_000
    });
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(
        std::fs::read(&rrd).unwrap(),
        before,
        "the previous recording is untouched"
    );
    assert_rrd_verifies(&rrd);
}

/// Two SIGTERMs back to back, as `timeout -k`, Slurm or Kubernetes may send them.
#[test]
fn two_signals_back_to_back_never_lose_finished_runs_silently() {
    let _serial = crate::common::timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let c = campaign_file(dir.path(), "c", 100_000, 0.05);
    let out = dir.path().join("pr.parquet");
    std::fs::write(&out, "an older, unrelated file").unwrap();
    // From the first row group on disk to deep into the campaign.
    for (k, bytes) in [5_000u64, 5_000, 20_000, 50_000, 100_000].into_iter().enumerate() {
        let mut child = quadviz()
            .args(["campaign", "-q"])
            .arg(&c)
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_until("the results to grow", Duration::from_secs(60), || {
            partial_bytes(dir.path(), "pr.parquet") >= bytes
        });
        send("TERM", child.id());
        if k > 0 {
            std::thread::sleep(Duration::from_millis(k as u64 * 3));
        }
        send("TERM", child.id());
        // A hang check: a campaign that ignored the signals would run for minutes.
        let code = exit_within(&mut child, Duration::from_secs(30));
        let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
        assert_eq!(code, Some(143), "{err}");
        assert!(partial_files(dir.path()).is_empty(), "no .partial left: {err}");
        match campaign::ResultsReader::open(&out) {
            Ok(reader) => {
                let provenance = reader.provenance.clone().expect("written by this quadviz");
                let rows = campaign::read_results(&out).unwrap().1;
                assert_eq!(rows.len() as u64, provenance.runs_done * 8, "{err}");
                assert!(provenance.runs_done > 0);
                if provenance.runs_done < 100_000 {
                    assert!(provenance.partial.is_some(), "a partial file says so");
                }
                assert!(err.contains("pr.parquet"), "stderr says what was kept: {err}");
            }
            Err(_) => {
                assert_eq!(std::fs::read_to_string(&out).unwrap(), "an older, unrelated file");
                assert!(
                    err.contains("untouched"),
                    "stderr says the previous file is kept: {err}"
                );
            }
        }
        std::fs::write(&out, "an older, unrelated file").unwrap();
    }
}

#[test]
fn the_first_signal_ends_a_blocked_read_of_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = fifo(dir.path(), "scenario.toml");
    let base_pipe = fifo(dir.path(), "base.toml");
    let c = dir.path().join("c.toml");
    std::fs::write(&c, "base = \"base.toml\"\nruns = 1\n").unwrap();
    let x = dir.path().join("x.rrd");
    let commands: Vec<Command> = vec![
        {
            let mut q = quadviz();
            q.arg("check").arg(&pipe);
            q
        },
        {
            let mut q = quadviz();
            q.arg(&pipe).arg("--save").arg(&x);
            q
        },
        {
            let mut q = quadviz();
            q.args(["campaign", "-q"]).arg(&c);
            q
        },
        {
            // Standard input that never ends: a pipe nobody writes to.
            let mut q = quadviz();
            q.arg("/dev/stdin").arg("--save").arg(&x).stdin(Stdio::piped());
            q
        },
    ];
    let _ = base_pipe;
    for mut command in commands {
        let mut child = command.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        // The sign that it is blocked reading: it is still running after a while.
        std::thread::sleep(Duration::from_millis(300));
        assert!(
            child.try_wait().unwrap().is_none(),
            "{command:?} is waiting for its input"
        );
        send("TERM", child.id());
        // A hang check: a read that ignored the signal would wait forever.
        let code = exit_within(&mut child, Duration::from_secs(30));
        assert_eq!(code, Some(143), "{command:?}");
        assert!(!x.exists(), "nothing was written");
    }
}

#[test]
fn runaway_inputs_are_refused_before_they_run() {
    let dir = tempfile::tempdir().unwrap();
    // An endless input: a zero device.
    let zero = device(dir.path(), "zero", 5);
    let output = quadviz().arg("check").arg(&zero).bounded_output();
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(stderr(&output).contains("16 MiB"), "{}", stderr(&output));
    // A step so small that the recording would fill a disk.
    let tiny = dir.path().join("tiny.toml");
    let text = crate::common::paper_lasting(1.0).replace("dt = 0.001", "dt = 1e-9");
    std::fs::write(&tiny, text).unwrap();
    let rrd = dir.path().join("tiny.rrd");
    let output = quadviz().arg(&tiny).arg("--save").arg(&rrd).bounded_output();
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(stderr(&output).contains("--allow-large"), "{}", stderr(&output));
    assert!(!rrd.exists() && partial_files(dir.path()).is_empty());
    let checked = run_ok(quadviz().arg("check").arg(&tiny));
    assert!(
        String::from_utf8_lossy(&checked.stdout).contains("GB"),
        "check says the size"
    );
}

#[test]
fn partial_cluster_environments_are_errors_never_a_full_run_in_every_task() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign_file(dir.path(), "c", 4, 0.05);
    for (vars, missing) in [
        (&[("SLURM_ARRAY_TASK_ID", "1")][..], "SLURM_ARRAY_TASK_COUNT"),
        (&[("SLURM_ARRAY_TASK_COUNT", "3")][..], "SLURM_ARRAY_TASK_ID"),
    ] {
        let output = quadviz()
            .args(["campaign", "-q"])
            .arg(&c)
            .envs(vars.iter().copied())
            .bounded_output();
        assert_eq!(output.status.code(), Some(2), "{vars:?}: {}", stderr(&output));
        assert!(stderr(&output).contains(missing), "{vars:?}: {}", stderr(&output));
        assert!(!dir.path().join("c.parquet").exists());
    }
    let output = quadviz()
        .args(["campaign", "-q", "--shards", "3"])
        .arg(&c)
        .env_remove("JOB_COMPLETION_INDEX")
        .bounded_output();
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(stderr(&output).contains("JOB_COMPLETION_INDEX"), "{}", stderr(&output));
}

#[test]
fn a_closed_pipe_says_the_reader_closed_it() {
    let mut child = quadviz()
        .arg(scenario("paper.toml"))
        .arg("--stdout")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut head = [0u8; 1000];
    std::io::Read::read_exact(child.stdout.as_mut().unwrap(), &mut head).unwrap();
    drop(child.stdout.take());
    let code = exit_within(&mut child, Duration::from_secs(20));
    let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("the reader closed the pipe"), "{err}");
    assert!(!err.contains("disk full"), "{err}");
}

#[test]
fn each_cause_is_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let c = campaign_file(dir.path(), "c", 4, 0.05);
    for args in [
        vec![dir.path().join("missing.toml").into_os_string()],
        vec!["campaign".into(), dir.path().join("missing.toml").into_os_string()],
        vec![
            "campaign".into(),
            "merge".into(),
            dir.path().join("missing.parquet").into_os_string(),
            "--out".into(),
            dir.path().join("m.parquet").into_os_string(),
        ],
        vec![
            "campaign".into(),
            c.into_os_string(),
            "--out".into(),
            "/proc/version".into(),
        ],
    ] {
        let output = quadviz().args(&args).bounded_output();
        let err = stderr(&output);
        assert!(!output.status.success(), "{args:?}");
        for cause in [
            "No such file or directory",
            "Permission denied",
            "Read-only file system",
        ] {
            assert!(err.matches(cause).count() <= 1, "{args:?}: {err}");
        }
    }
}

#[test]
fn a_reader_that_stops_reading_the_table_costs_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("s.json");
    // As `quadviz s.toml --summary s.json | head -1`, with a reader gone before the table.
    let mut child = quadviz()
        .arg(scenario("hover.toml"))
        .arg("--summary")
        .arg(&summary)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let code = exit_within(&mut child, Duration::from_secs(30));
    let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(summary.is_file(), "the summary is written");
}
