//! A live viewer that stops reading never stalls the simulation: the run thins what the viewer
//! is sent, says so, keeps real-time pacing, and the `--save` file keeps every step.
//!
//! The viewer here is Rerun's own gRPC server (`rerun --serve-grpc`), paused with SIGSTOP; and,
//! in-process, a sink that blocks until the test lets it go.

use std::os::unix::process::CommandExt as _;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

use quadviz::record::{Density, LIVE_BATCHER, LiveFeed, Recorder};
use quadviz::scenario::Scenario;
use quadviz::session::{self, Recordings, RunOptions};
use quadviz::sim::{Fault, Frame, Pacing, Simulation};
use rerun::log::LogMsg;
use rerun::sink::{FileSink, LogSink, SinkFlushError};

use crate::common::{
    Recording, assert_rrd_verifies, free_port, quadviz, timing_sensitive, wait_for_listener, write_paper_lasting,
};
use crate::floor::{Floor, pacing_of};

/// Rerun's gRPC server in its own process group, so that a signal reaches both the `rerun`
/// wrapper on PATH and the viewer binary it starts.
pub struct GrpcServer {
    child: Child,
    port: u16,
}

impl GrpcServer {
    pub fn start() -> Self {
        Self::with(&["--serve-grpc"])
    }

    /// A server that writes what it receives to `path` (`rerun --save`), as a viewer would see it.
    pub fn saving_to(path: &Path) -> Self {
        Self::with(&["--save", path.to_str().unwrap()])
    }

    /// Stop it with SIGINT (a saving server then finishes its file) and wait, up to 20 s.
    pub fn finish(mut self) {
        self.signal(libc::SIGINT);
        crate::common::exit_within(&mut self.child, Duration::from_secs(20));
    }

    fn with(args: &[&str]) -> Self {
        let port = free_port();
        // Default SIGINT: `finish` stops a saving server with it.
        let child = crate::common::default_sigint(&mut Command::new("rerun"))
            .args(args)
            .args(["--port", &port.to_string()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .process_group(0)
            .spawn()
            .expect(
                "the `rerun` CLI must be on PATH for this test: pip install rerun-sdk==0.36.3 (the test command does)",
            );
        wait_for_listener(port, Duration::from_secs(20));
        Self { child, port }
    }

    pub fn url(&self) -> String {
        format!("rerun+http://127.0.0.1:{}/proxy", self.port)
    }

    pub fn signal(&self, signal: libc::c_int) {
        // SAFETY: kill(2) on the process group we started; no memory is involved.
        let status = unsafe { libc::kill(-(self.child.id() as libc::pid_t), signal) };
        assert_eq!(status, 0, "signal {signal} to the gRPC server");
    }
}

impl Drop for GrpcServer {
    fn drop(&mut self) {
        // No assertion here: the server may be gone already, and a panic in a drop during a
        // failing test would abort the whole test binary.
        // SAFETY: kill(2) on the process group we started.
        unsafe {
            libc::kill(-(self.child.id() as libc::pid_t), libc::SIGCONT);
            libc::kill(-(self.child.id() as libc::pid_t), libc::SIGKILL);
        }
        let _ = self.child.wait();
    }
}

/// Run quadviz against a viewer paused from about 1 s into the run, resumed `resume_after` later
/// (or never); returns the summary and stderr, once the pacing was checked against the floor.
fn run_with_paused_viewer(dir: &Path, save: bool, resume_after: Option<Duration>) -> (serde_json::Value, String) {
    let _timing = timing_sensitive();
    let paper = write_paper_lasting(dir, "paper.toml", 8.0);
    let mut floor = Floor::default();
    floor.measure_binary(dir, &paper);
    let server = GrpcServer::start();
    let summary = dir.join("summary.json");
    let mut command = quadviz();
    command
        .arg(&paper)
        .args(["--connect", &server.url(), "--summary"])
        .arg(&summary)
        // Every stream at 1 kHz, as in the run that stalled for two minutes before there was thinning.
        .args(["--live-scalar-rate", "1000", "--live-pose-rate", "1000", "-q"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if save {
        command.arg("--save").arg(dir.join("run.rrd"));
    }
    let mut child = command.spawn().unwrap();
    let stderr = child.stderr.take().unwrap();
    let stderr = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap_or_default());
    std::thread::sleep(Duration::from_secs(1));
    server.signal(libc::SIGSTOP);
    if let Some(pause) = resume_after {
        std::thread::sleep(pause);
        server.signal(libc::SIGCONT);
    }
    // The 8 s run, then at most 5 s for the viewer to take the rest: a run still going at 60 s
    // waits for the viewer, which it must never do.
    let code = crate::common::exit_within(&mut child, Duration::from_secs(60));
    let stderr = stderr.join().unwrap();
    assert_eq!(code, Some(0), "quadviz failed:\n{stderr}");
    drop(server);
    floor.measure_binary(dir, &paper);
    let json = crate::common::read_json(&summary);
    floor.assert_no_stall(&pacing_of(&json));
    (json, stderr)
}

#[test]
fn a_viewer_paused_with_sigstop_is_thinned_not_waited_for_and_the_file_keeps_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let (summary, stderr) = run_with_paused_viewer(dir.path(), true, None);
    let live = &summary["live"];
    assert!(live["frames_thinned"].as_u64().unwrap() > 0, "{live}");
    assert_eq!(live["delivered"], false, "the viewer never resumed: {live}");
    let failure = live["failure"].as_str().unwrap();
    assert!(failure.contains("did not take the recording within 5 s"), "{live}");
    assert!(stderr.contains("the viewer is falling behind"), "{stderr}");
    assert!(
        stderr.contains(&format!("{failure}; ")) && stderr.contains("run.rrd has every step"),
        "{stderr}"
    );
    // The file: complete, with every step.
    let rrd = dir.path().join("run.rrd");
    assert_rrd_verifies(&rrd);
    let rows = Recording::open(&rrd).scalars("/plots/roll/output");
    assert_eq!(rows.len(), 8001, "every step of the 8 s run");
    assert!(rows.iter().enumerate().all(|(k, (t, _))| *t == k as i64 * 1_000_000));
}

#[test]
fn a_viewer_that_resumes_gets_the_rest_and_the_run_kept_real_time() {
    let dir = tempfile::tempdir().unwrap();
    let (summary, stderr) = run_with_paused_viewer(dir.path(), false, Some(Duration::from_secs(3)));
    let live = &summary["live"];
    let (sent, thinned) = (
        live["frames_sent"].as_u64().unwrap(),
        live["frames_thinned"].as_u64().unwrap(),
    );
    assert!(thinned > 0 && sent + thinned == 8001, "{live}");
    assert!(sent > thinned, "after the pause the viewer was fed again: {live}");
    assert_eq!(live["delivered"], true, "{live}");
    assert!(stderr.contains("the viewer is falling behind"), "{stderr}");
}

/// A sink that blocks while its gate is closed, then writes to a file: a viewer that stops
/// reading, in-process.
struct GatedSink {
    gate: Gate,
    file: FileSink,
}

impl GatedSink {
    fn wait_open(&self) {
        let (open, changed) = &*self.gate;
        let mut guard = open.lock().unwrap();
        while !*guard {
            guard = changed.wait(guard).unwrap();
        }
    }
}

impl LogSink for GatedSink {
    fn send(&self, msg: LogMsg) {
        self.wait_open();
        self.file.send(msg);
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        self.wait_open();
        LogSink::flush_blocking(&self.file, timeout)
    }
}

type Gate = Arc<(Mutex<bool>, Condvar)>;

/// A live stream as quadviz opens one (its batcher), into a [`GatedSink`] writing `path`; and
/// the gate, open.
fn gated_live_stream(path: &Path) -> (rerun::RecordingStream, Gate) {
    gated_stream(path, LIVE_BATCHER)
}

/// [`gated_live_stream`] with the batcher `batcher`.
fn gated_stream(path: &Path, batcher: rerun::log::ChunkBatcherConfig) -> (rerun::RecordingStream, Gate) {
    let gate: Gate = Arc::new((Mutex::new(true), Condvar::new()));
    let rec = rerun::RecordingStreamBuilder::new("quadviz")
        .batcher_config(batcher)
        .buffered()
        .unwrap();
    rec.set_sink(Box::new(GatedSink {
        gate: gate.clone(),
        file: FileSink::new(path).unwrap(),
    }));
    (rec, gate)
}

/// The paper's scenario lasting `seconds`, in `dir`, with every live stream at 1 kHz.
fn paper_live_at_1khz(dir: &Path, seconds: f64) -> Scenario {
    let mut scenario = Scenario::load(&write_paper_lasting(dir, "paper.toml", seconds)).unwrap();
    scenario.record.live_scalar_rate = 1000.0;
    scenario.record.live_pose_rate = 1000.0;
    scenario
}

fn set_gate(gate: &(Mutex<bool>, Condvar), open: bool) {
    *gate.0.lock().unwrap() = open;
    gate.1.notify_all();
}

#[test]
fn the_viewer_is_told_in_its_events_log_what_it_was_not_sent() {
    let _timing = timing_sensitive();
    let dir = tempfile::tempdir().unwrap();
    let scenario = paper_live_at_1khz(dir.path(), 5.0);
    let mut floor = Floor::default();
    floor.measure_in_process(dir.path(), &scenario);
    let (live_path, file_path) = (dir.path().join("live.rrd"), dir.path().join("file.rrd"));
    let (live, gate) = gated_live_stream(&live_path);
    let file = rerun::RecordingStreamBuilder::new("quadviz").save(&file_path).unwrap();
    // The viewer stops reading at once, and reads again 3 s into the 5 s run.
    set_gate(&gate, false);
    let opener = {
        let gate = gate.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs(3));
            set_gate(&gate, true);
        })
    };
    let notices = Arc::new(Mutex::new(Vec::<String>::new()));
    let mut options = RunOptions::new(Pacing::RealTime { speed: 1.0 });
    options.notify = {
        let notices = notices.clone();
        Arc::new(move |text| notices.lock().unwrap().push(text.to_owned()))
    };
    let recordings = Recordings {
        complete: Some(file),
        live: Some(live),
    };
    let (report, live) = session::run(&scenario, recordings, &options).unwrap();
    opener.join().unwrap();
    drop(live.expect("the viewer took everything: its stream comes back"));
    let live_report = report.live.expect("a live report");
    assert!(
        live_report.frames_thinned > 0 && live_report.delivered,
        "{live_report:?}"
    );
    floor.measure_in_process(dir.path(), &scenario);
    floor.assert_no_stall(&report.pacing);
    assert_eq!(notices.lock().unwrap().len(), 1, "one notice at the first gap");
    let events: Vec<String> = Recording::open(&live_path)
        .events()
        .into_iter()
        .map(|(_, t)| t)
        .collect();
    let told = events.iter().filter(|t| t.contains("the viewer fell behind")).count();
    assert!(told >= 1, "the live recording's events: {events:?}");
    let live_rows = Recording::open(&live_path).scalars("/plots/roll/output").len() as u64;
    assert_eq!(
        live_rows, live_report.frames_sent,
        "the viewer logged every frame it was sent"
    );
    assert_eq!(Recording::open(&file_path).scalars("/plots/roll/output").len(), 5001);
}

#[test]
fn a_fault_in_a_stretch_the_viewer_was_not_sent_still_reaches_its_events() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = paper_live_at_1khz(dir.path(), 8.0);
    let path = dir.path().join("live.rrd");
    // A viewer that does not read, and a stream that lets nothing wait inside Rerun: the viewer's
    // thread blocks at its first send (at the latest 50 ms in), and from then on nothing leaves
    // the queue. (With quadviz's own batcher it would first fill a MiB, racing this thread for
    // the queue's slots: a race a busy machine once lost.)
    let batcher = rerun::log::ChunkBatcherConfig {
        max_bytes_in_flight: 1,
        ..LIVE_BATCHER
    };
    let (rec, gate) = gated_stream(&path, batcher);
    let recorder = Recorder::new(rec, &scenario, Density::Live, quadviz::record::DEFAULT_FLUSH_ROWS).unwrap();
    let mut feed = LiveFeed::spawn(recorder).unwrap();
    set_gate(&gate, false);
    let mut simulation = Simulation::new(&scenario);
    let mut next_block = || {
        let mut block: Vec<Frame> = Vec::with_capacity(10);
        while block.len() < 10 && !simulation.is_done() {
            block.push(simulation.frame().clone());
            simulation.advance();
        }
        assert!(!block.is_empty(), "the run ended before the viewer's queue filled");
        block
    };
    // Offered far faster than the viewer's thread takes them: soon one is not sent.
    while feed.report().frames_thinned == 0 {
        feed.offer(&next_block());
    }
    // Once the viewer's thread has blocked, and one more block found the queue full, every
    // block is thinned: the one with SMC's fault in it too (asserted).
    std::thread::sleep(Duration::from_millis(200));
    loop {
        let before = feed.report().frames_thinned;
        feed.offer(&next_block());
        if feed.report().frames_thinned > before {
            break;
        }
    }
    let mut block = next_block();
    block[5].faults.push((0, Fault::Diverged));
    let before = feed.report().frames_thinned;
    feed.offer(&block);
    assert!(
        feed.report().frames_thinned > before,
        "the faulted block was sent: {:?}",
        feed.report()
    );
    set_gate(&gate, true);
    let (rec, report) = feed.finish(Duration::from_secs(5));
    drop(rec.expect("the viewer took the rest"));
    assert!(report.delivered, "{report:?}");
    let events: Vec<String> = Recording::open(&path).events().into_iter().map(|(_, t)| t).collect();
    assert!(events.iter().any(|t| t.starts_with("SMC stopped:")), "{events:?}");
}
