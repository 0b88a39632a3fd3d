//! Ctrl-C and SIGTERM stop a run cleanly: the `.rrd` keeps every step up to the signal and its
//! footer, the summary covers what ran, and the exit code is 128 + the signal number.
//!
//! Each signal is sent at a sign from the process, not after a fixed sleep: when the recording's
//! first bytes appear (the process is up and recording), or once it has grown by a given amount
//! (the run is streaming steps; at 1 kHz the paper run writes about 1 MB per simulated second).

use std::process::Stdio;
use std::time::Duration;

use crate::common::{
    Recording, assert_rrd_verifies, exit_within, ignored_sigint, partial_bytes, quadviz, read_json, scenario, send,
    timing_sensitive,
};

/// When to send the signal: once the recording holds at least this many bytes.
#[derive(Debug, Clone, Copy)]
struct Once(u64);

/// The recording has begun: its first bytes are on disk.
const RECORDING: Once = Once(1);

/// Wait until the recording `name` in `dir` (written to a temporary file until it is whole)
/// holds `at_least` bytes; panics after 8 s.
fn wait_for(dir: &std::path::Path, name: &str, Once(at_least): Once) {
    crate::common::wait_until(
        &format!("{name} to reach {at_least} bytes"),
        Duration::from_secs(8),
        || partial_bytes(dir, name) >= at_least,
    );
}

/// How long the process may take to exit after the signal before the test calls it a hang. It
/// stops at the next step and finishes a file of a few MB, well under a second even on a loaded
/// machine; that it stopped at the signal, not at the run's end, is asserted from the summary's
/// simulated time, so this limit only has to be far beyond any machine's noise.
const STOP_LIMIT: Duration = Duration::from_secs(30);

fn interrupt_at(signal: &str, when: Once) -> (i32, Recording, serde_json::Value) {
    // A real-time run: not beside the CPU-heavy tests, whose load would slow its stop.
    let _timing = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let summary = dir.path().join("summary.json");
    // Real-time pacing makes the 10 s paper run last 10 s of wall time.
    let mut child = quadviz()
        .arg(scenario("paper.toml"))
        .args(["--realtime", "--save"])
        .arg(&rrd)
        .arg("--summary")
        .arg(&summary)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for(dir.path(), "run.rrd", when);
    send(signal, child.id());
    // "The run stops at the next step": then it writes the rest of the file, a few MB at most.
    let code = exit_within(&mut child, STOP_LIMIT);
    assert_rrd_verifies(&rrd);
    let json = read_json(&summary);
    (code.expect("exited, not killed"), Recording::open(&rrd), json)
}

fn assert_holds_every_step_up_to_the_stop(recording: &Recording, summary: &serde_json::Value) {
    let stopped_at = summary["metrics"]["simulated_time"].as_f64().unwrap();
    assert!(summary["metrics"]["interrupted"].as_bool().unwrap());
    assert!(
        stopped_at > 0.0 && stopped_at < 9.0,
        "stopped at {stopped_at} s of simulated time, mid-run"
    );
    let rows = recording.scalars("/plots/roll/output");
    let expected = (stopped_at * 1000.0).round() as usize + 1;
    assert_eq!(rows.len(), expected, "every step from 0 to {stopped_at} s");
    for (k, (time, _)) in rows.iter().enumerate() {
        assert_eq!(*time, k as i64 * 1_000_000, "no gap in the steps");
    }
}

#[test]
fn sigint_leaves_a_valid_recording_of_what_ran_and_exits_130() {
    let (code, recording, summary) = interrupt_at("INT", Once(1_000_000));
    assert_eq!(code, 130);
    assert_holds_every_step_up_to_the_stop(&recording, &summary);
}

#[test]
fn sigterm_leaves_a_valid_recording_of_what_ran_and_exits_143() {
    let (code, recording, summary) = interrupt_at("TERM", Once(300_000));
    assert_eq!(code, 143);
    assert_holds_every_step_up_to_the_stop(&recording, &summary);
}

#[test]
fn a_signal_at_any_moment_leaves_a_valid_recording_of_what_ran() {
    // From the moment the recording begins (the handlers are installed before anything else) to
    // mid-run.
    for (when, signal, code) in [
        (RECORDING, "INT", 130),
        (RECORDING, "TERM", 143),
        (Once(50_000), "INT", 130),
        (Once(400_000), "TERM", 143),
    ] {
        let (exit, recording, summary) = interrupt_at(signal, when);
        assert_eq!(exit, code, "SIG{signal} at {when:?}");
        let stopped_at = summary["metrics"]["simulated_time"].as_f64().unwrap();
        let rows = recording.scalars("/plots/roll/output");
        assert_eq!(
            rows.len(),
            (stopped_at * 1000.0).round() as usize + 1,
            "every step up to {stopped_at} s"
        );
    }
}

#[test]
fn a_run_started_with_sigint_ignored_keeps_ignoring_it_and_stops_on_sigterm() {
    // As a background job of a script starts it: Ctrl-C at the terminal is not for it.
    let _timing = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let summary = dir.path().join("summary.json");
    let mut child = ignored_sigint(
        quadviz()
            .arg(scenario("paper.toml"))
            .args(["--realtime", "--save"])
            .arg(&rrd)
            .arg("--summary")
            .arg(&summary),
    )
    .stdout(Stdio::null())
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    wait_for(dir.path(), "run.rrd", Once(300_000));
    send("INT", child.id());
    // Still running and recording: the recording grows well past where it was at the SIGINT.
    let at_sigint = partial_bytes(dir.path(), "run.rrd");
    wait_for(dir.path(), "run.rrd", Once(at_sigint + 1_000_000));
    assert!(child.try_wait().unwrap().is_none(), "SIGINT was ignored");
    send("TERM", child.id());
    assert_eq!(exit_within(&mut child, STOP_LIMIT), Some(143));
    assert_rrd_verifies(&rrd);
    let summary = read_json(&summary);
    assert_holds_every_step_up_to_the_stop(&Recording::open(&rrd), &summary);
}
