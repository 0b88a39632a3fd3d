//! The live flags through the binary: what a live viewer is sent (the display rates, and the
//! flags that change them), a live-only run whose viewer never reads, the `plots/pacing` stream
//! and the missed-deadline events, a second signal, `--spawn` with no viewer and
//! `--server-memory-limit`. The viewer is Rerun's own gRPC server (`rerun --save FILE`, which
//! writes what it receives, or `rerun --serve-grpc` paused with SIGSTOP).

use std::path::Path;
use std::process::Stdio;
use std::time::Duration;

use crate::common::{
    Recording, assert_rrd_verifies, exit_within, partial_bytes, partial_files, quadviz, read_json, run, run_ok, send,
    timing_sensitive, wait_until, write_paper_lasting,
};
use crate::floor::{Floor, pacing_of};
use crate::live::GrpcServer;

/// Steps at which a stream sampled every `every` steps logs, over `steps` steps.
fn sampled(every: u64, steps: u64) -> Vec<i64> {
    (0..=steps)
        .step_by(every as usize)
        .map(|k| k as i64 * 1_000_000)
        .collect()
}

/// `--connect` into a saving server: what that viewer received, and the run's summary.
fn watched(dir: &Path, name: &str, flags: &[&str]) -> (Recording, serde_json::Value) {
    let received = dir.join(format!("{name}.viewer.rrd"));
    let server = GrpcServer::saving_to(&received);
    let summary = dir.join(format!("{name}.json"));
    run_ok(
        quadviz()
            .arg(write_paper_lasting(dir, "paper.toml", 2.0))
            .args(["--connect", &server.url(), "-q", "--summary"])
            .arg(&summary)
            .args(flags),
    );
    server.finish();
    let summary = read_json(&summary);
    assert_eq!(
        summary["live"]["frames_thinned"], 0,
        "nothing thinned: {}",
        summary["live"]
    );
    (Recording::open(&received), summary)
}

fn times<T>(rows: Vec<(i64, T)>) -> Vec<i64> {
    rows.into_iter().map(|(t, _)| t).collect()
}

#[test]
fn a_live_viewer_gets_the_display_rates_and_the_flags_change_them() {
    let _timing = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let mut floor = Floor::default();
    floor.measure_binary(dir.path(), &write_paper_lasting(dir.path(), "paper.toml", 2.0));
    // Defaults: plots at 200 Hz (every 5th step), poses at 60 Hz (every round(16.7) = 17th).
    let (viewer, summary) = watched(dir.path(), "default", &[]);
    floor.measure_binary(dir.path(), &dir.path().join("paper.toml"));
    floor.assert_no_stall(&pacing_of(&summary));
    assert_eq!(times(viewer.scalars("/plots/roll/sigma")), sampled(5, 2000));
    assert_eq!(times(viewer.scalars("/plots/rotors")), sampled(5, 2000));
    assert_eq!(times(viewer.translations("/world/SMC/body")), sampled(17, 2000));
    // The pacing stream: one row per plot row, lateness and period error in µs.
    let pacing = viewer.scalars("/plots/pacing");
    assert_eq!(times(pacing.clone()), sampled(5, 2000), "with every plot row");
    assert!(
        pacing
            .iter()
            .all(|(_, v)| v.len() == 2 && v.iter().all(|x| x.is_finite() && *x >= 0.0))
    );
    // The flags: 100 Hz and 10 Hz.
    let (viewer, _) = watched(
        dir.path(),
        "flags",
        &["--live-scalar-rate", "100", "--live-pose-rate", "10"],
    );
    assert_eq!(times(viewer.scalars("/plots/altitude/input")), sampled(10, 2000));
    assert_eq!(times(viewer.translations("/world/SMC-BLF/body")), sampled(100, 2000));
}

#[test]
fn a_live_only_run_whose_viewer_never_reads_exits_1() {
    let _timing = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let server = GrpcServer::start();
    // Paused before quadviz connects: it accepts the connection (the kernel does) and reads nothing.
    server.signal(libc::SIGSTOP);
    let summary = dir.path().join("s.json");
    let output = run(quadviz()
        .arg(write_paper_lasting(dir.path(), "paper.toml", 3.0))
        .args(["--connect", &server.url(), "-q", "--summary"])
        .arg(&summary)
        .args(["--live-scalar-rate", "1000", "--live-pose-rate", "1000"]));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("did not take the recording within 5 s"), "{stderr}");
    let summary = read_json(&summary);
    assert_eq!(summary["live"]["delivered"], false, "{}", summary["live"]);
    assert_eq!(
        summary["metrics"]["simulated_time"], 3.0,
        "the run itself went to its end"
    );
}

#[test]
fn a_paused_run_shows_its_lateness_in_plots_pacing_and_its_missed_deadlines_in_events() {
    let _timing = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let summary = dir.path().join("s.json");
    let mut child = quadviz()
        .arg(write_paper_lasting(dir.path(), "paper.toml", 3.0))
        .args(["--realtime", "-q", "--save"])
        .arg(&rrd)
        .arg("--summary")
        .arg(&summary)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Paused for 300 ms once it is recording: every deadline in the pause is missed.
    wait_until("the recording to begin", Duration::from_secs(20), || {
        partial_bytes(dir.path(), "run.rrd") > 100_000
    });
    send("STOP", child.id());
    std::thread::sleep(Duration::from_millis(300));
    send("CONT", child.id());
    assert_eq!(exit_within(&mut child, Duration::from_secs(30)), Some(0));
    let summary = read_json(&summary);
    let missed = summary["pacing"]["missed_deadlines"].as_u64().unwrap();
    assert!(missed > 0, "{}", summary["pacing"]);
    let recording = Recording::open(&rrd);
    let pacing = recording.scalars("/plots/pacing");
    assert_eq!(pacing.len(), 3001, "a row per step");
    let worst_lateness = pacing.iter().map(|(_, v)| v[0]).fold(0.0, f64::max);
    assert!(
        worst_lateness >= 250_000.0,
        "the pause shows as lateness, µs: {worst_lateness}"
    );
    let told: Vec<String> = recording
        .events()
        .into_iter()
        .map(|(_, t)| t)
        .filter(|t| t.contains("real-time deadline(s) missed"))
        .collect();
    assert!(!told.is_empty(), "{:?}", recording.events());
    let counted: u64 = told
        .iter()
        .map(|t| t.split(' ').next().unwrap().parse::<u64>().unwrap())
        .sum();
    assert_eq!(
        counted, missed,
        "the events count every miss the summary counts: {told:?}"
    );
    // A run that is not paced has no pacing stream.
    let fast = dir.path().join("fast.rrd");
    run_ok(
        quadviz()
            .arg(dir.path().join("paper.toml"))
            .arg("--save")
            .arg(&fast)
            .arg("-q"),
    );
    assert!(!Recording::open(&fast).entities().contains(&"/plots/pacing".to_owned()));
}

#[test]
fn a_second_signal_ends_a_run_at_once_keeping_the_recording_or_the_previous_file() {
    let _timing = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    for gap in [0u64, 5, 20] {
        std::fs::write(&rrd, "the previous file").unwrap();
        let mut child = quadviz()
            .arg(write_paper_lasting(dir.path(), "paper.toml", 10.0))
            .args(["--realtime", "-q", "--save"])
            .arg(&rrd)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_until("the recording to grow", Duration::from_secs(20), || {
            partial_bytes(dir.path(), "run.rrd") > 200_000
        });
        send("TERM", child.id());
        std::thread::sleep(Duration::from_millis(gap));
        send("TERM", child.id());
        // Only a hang check: "at once" is what the exit code and the files show, and a loaded
        // machine may take seconds to settle a file.
        let code = exit_within(&mut child, Duration::from_secs(30));
        let stderr = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
        assert_eq!(code, Some(143), "{stderr}");
        assert!(partial_files(dir.path()).is_empty(), "no .partial left: {stderr}");
        if std::fs::read(&rrd).unwrap() == b"the previous file" {
            assert!(
                stderr.contains("untouched"),
                "stderr says the previous file is kept: {stderr}"
            );
        } else {
            // The first signal's stop finished the file before the second came: it is whole.
            assert_rrd_verifies(&rrd);
        }
    }
}

#[test]
fn spawn_without_a_viewer_still_runs_and_says_how_to_record() {
    let dir = tempfile::tempdir().unwrap();
    let summary = dir.path().join("s.json");
    // No `rerun` on PATH and no display: the viewer cannot start.
    let output = run(quadviz()
        .arg(write_paper_lasting(dir.path(), "paper.toml", 0.5))
        .args(["--spawn", "--summary"])
        .arg(&summary)
        .env("PATH", "/nonexistent")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY"));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("--save"), "says how to record: {stderr}");
    assert_eq!(read_json(&summary)["metrics"]["simulated_time"], 0.5);
}

#[test]
fn a_server_memory_limit_is_parsed_and_a_bad_one_refused() {
    let dir = tempfile::tempdir().unwrap();
    let paper = write_paper_lasting(dir.path(), "paper.toml", 0.5);
    let output = run(quadviz().arg(&paper).args(["--serve", "--server-memory-limit", "lots"]));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("expected e.g. 2GB or 25%"), "{stderr}");
    // Without --serve it means nothing, and clap says so.
    let output = run(quadviz().arg(&paper).args(["--server-memory-limit", "2GB"]));
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("--serve"));
}
