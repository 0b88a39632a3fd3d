//! `cargo bench` (or `cargo bench -- sim options filter position record live long campaign paused` for a subset): the figures of
//! quadviz's speed, each a median over several runs where a run is short.
//!
//! 1. sim:    simulation and summary, unrecorded: closed-loop controller-steps per second on
//!    scenarios/paper.toml.
//!    With `options`: the same with lagging, noisy rotors and noisy, delayed sensors on every
//!    channel, against the ideal plant in the same run (interleaved), as a ratio.
//!    With `filter`: a CBF safety filter's cost (docs/safety-filter.md), SMC filtered against
//!    SMC alone, interleaved, on paper.toml (the filter solves its QP at ~1 % of the samples)
//!    and under rotors too weak for it (a QP at every sample): µs per filtered control sample.
//!    With `position`: the position loop's cost (docs/trajectories.md), figure-eight.toml against
//!    the same run without `[position]`, interleaved: ns per controller-step; and the cost of
//!    one minimum-snap sample.
//! 2. record: headless record of paper.toml to .rrd, whole process (`quadviz paper.toml --save F
//!    -q`) to a new file and replacing one: wall time; and bytes per logged number.
//! 3. live:   real-time pacing at 1 kHz for 60 s while recording: missed deadlines and the
//!    step-period error (p50 / p99 / max). `QUADVIZ_BENCH_LIVE_SECONDS` shortens it.
//! 4. long:   1 hour of simulated time recorded (scalars at 100 Hz, poses at 30 Hz), in a child
//!    process: wall time, recording size, peak RSS; and 10 minutes, to show time is linear.
//! 5. campaign: 1000 runs of paper.toml (2 controllers × 10 s at 1 kHz, 2×10⁷ controller-steps):
//!    wall time on every core and on one, the parallel efficiency, the per-core speed against a
//!    plain loop of the same math (benches/support/plain.rs) as a ratio, and peak RSS at 1000 and 10000
//!    runs (child processes).
//! 6. paused: a live viewer (Rerun's gRPC server, `rerun` on PATH) paused with SIGSTOP for 5 s
//!    from 2 s into a 12 s real-time run that also saves: the run's wall time, missed deadlines,
//!    worst step-period error, and the frames the viewer was not sent; at the display rates and at
//!    1 kHz of every stream.

use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[path = "support/filter.rs"]
mod filter;
#[path = "support/plain.rs"]
mod plain;
#[path = "support/position.rs"]
mod position;

use quadviz::campaign::{self, Campaign, CampaignOptions, Shard};
use quadviz::output::Output;
use quadviz::scenario::Scenario;
use quadviz::session::{self, Recordings, RunOptions};
use quadviz::sim::Pacing;
use quadviz::simulate;

fn paper_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml")).expect("paper.toml")
}

fn paper() -> Scenario {
    Scenario::parse(&paper_text(), Path::new("paper.toml")).expect("paper.toml is valid")
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn main() {
    let selected: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let wants = |name: &str| selected.is_empty() || selected.iter().any(|s| s == name);
    println!(
        "quadviz benchmarks ({} cores)",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    if wants("sim") {
        simulation_only();
    }
    if wants("options") {
        options_cost();
    }
    if wants("filter") {
        filter::cost();
    }
    if wants("position") {
        position::cost();
    }
    if wants("record") {
        headless_record();
    }
    if wants("live") {
        live_pacing();
    }
    if wants("long") {
        long_runs();
    }
    if wants("campaign") {
        campaign();
    }
    if wants("paused") {
        paused_viewer();
    }
}

fn simulation_only() {
    let scenario = paper();
    let rates: Vec<f64> = (0..15).map(|_| sim_rate(&scenario)).collect();
    let (lo, hi) = (
        rates.iter().copied().fold(f64::MAX, f64::min),
        rates.iter().copied().fold(0.0, f64::max),
    );
    println!(
        "1. sim only, paper.toml: median {:.2} M controller-steps/s over 15 runs (min {:.2}, max {:.2}); target ≥ 3 M",
        median(rates) / 1e6,
        lo / 1e6,
        hi / 1e6
    );
}

/// Controller-steps per second of one unrecorded run of `scenario`.
fn sim_rate(scenario: &Scenario) -> f64 {
    let controller_steps = (scenario.steps * scenario.controllers.len() as u64) as f64;
    let started = Instant::now();
    std::hint::black_box(simulate(scenario));
    controller_steps / started.elapsed().as_secs_f64()
}

/// paper.toml with rotor lag and noise, and noisy, delayed sensors on every channel: options
/// under which neither controller stops early, so that both run every step.
fn paper_with_options() -> Scenario {
    let mut text = paper_text().replacen(
        "dt = 0.001",
        "dt = 0.001
[motors]
time_constant = 0.02
noise = 1.0
",
        1,
    );
    text = text.replace(
        "gains = { c1 = 2.0, kappa",
        "sensor = { noise = 0.001, rate_noise = 0.01, delay = 0.001 }
gains = { c1 = 2.0, kappa",
    );
    let scenario = Scenario::parse(&text, Path::new("options.toml")).expect("valid");
    assert!(scenario.channels.values().all(|c| !c.sensor.is_ideal()) && !scenario.motors.is_ideal());
    scenario
}

fn options_cost() {
    let (ideal, options) = (paper(), paper_with_options());
    let (mut ideal_rates, mut option_rates, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..15 {
        let (a, b) = (sim_rate(&ideal), sim_rate(&options));
        ideal_rates.push(a);
        option_rates.push(b);
        ratios.push(b / a);
    }
    println!(
        "1b. sim with motors (lag, noise) and sensors (noise, delay): median {:.2} M controller-steps/s against {:.2} M ideal, interleaved over 15 pairs; median ratio {:.2}",
        median(option_rates) / 1e6,
        median(ideal_rates) / 1e6,
        median(ratios)
    );
}

fn record(scenario: &Scenario, path: &Path, pacing: Pacing) -> session::RunReport {
    let rec = rerun::RecordingStreamBuilder::new("quadviz")
        .save(path)
        .expect("open the .rrd");
    let recordings = Recordings {
        complete: Some(rec),
        live: None,
    };
    // The run finishes the file (footer included): part of the cost.
    let (report, _no_live_viewer) = session::run(scenario, recordings, &RunOptions::new(pacing)).expect("run");
    report
}

/// As a user runs it: `quadviz scenarios/paper.toml --save <path> -q`, the whole process, to a new
/// path and over an existing file (which is synced before it is replaced), interleaved.
fn headless_record() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("paper.rrd");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    let args = [scenario.as_os_str(), "--save".as_ref(), path.as_os_str(), "-q".as_ref()];
    let (mut new, mut replacing) = (Vec::new(), Vec::new());
    for _ in 0..21 {
        std::fs::remove_file(&path).ok();
        new.push(child_run(&args).1);
        replacing.push(child_run(&args).1);
    }
    // The numbers logged are the run's own count; the file is the same either way.
    let report = record(&paper(), &path, Pacing::AsFastAsPossible);
    let bytes = std::fs::metadata(&path).unwrap().len() as f64;
    println!(
        "2. headless record of paper.toml, whole process (quadviz paper.toml --save F -q): median {:.1} ms to a new file, {:.1} ms replacing one, 21 runs each, interleaved (target ≤ 50 ms); {:.2} bytes per logged number ({} numbers, {:.1} MB; target ≤ 10)",
        median(new) * 1e3,
        median(replacing) * 1e3,
        bytes / report.values_logged as f64,
        report.values_logged,
        bytes / 1e6
    );
}

fn live_pacing() {
    let seconds: f64 = std::env::var("QUADVIZ_BENCH_LIVE_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let text = paper_text().replace("duration = 10.0", &format!("duration = {seconds}"));
    let scenario = Scenario::parse(&text, Path::new("live.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let report = record(&scenario, &dir.path().join("live.rrd"), Pacing::RealTime { speed: 1.0 });
    let p = report.pacing;
    println!(
        "3. live pacing at 1 kHz for {seconds} s, recording: {} missed deadlines in {} steps; step-period error p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs; worst lateness {:.0} µs (targets: 0 missed, p99 ≤ 100 µs)",
        p.missed_deadlines,
        p.steps,
        p.p50_period_error * 1e6,
        p.p99_period_error * 1e6,
        p.max_period_error * 1e6,
        p.max_lateness * 1e6
    );
}

/// A campaign of `runs` runs of the paper, written into `dir`.
fn paper_campaign(dir: &Path, runs: u64) -> PathBuf {
    let path = dir.join(format!("bench-{runs}.toml"));
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
    std::fs::write(
        &path,
        format!("base = {:?}\nruns = {runs}\nseed = 1\n", base.display().to_string()),
    )
    .unwrap();
    path
}

fn campaign() {
    let dir = tempfile::tempdir().unwrap();
    let campaign = Campaign::load(&paper_campaign(dir.path(), 1000)).expect("valid");
    let controller_steps = 2e7;
    let wall = |threads: usize| {
        let options = CampaignOptions {
            out: Some(Output::resolve(&dir.path().join("bench.parquet"), "the results").expect("a temporary folder")),
            collect: false,
            shard: Shard::WHOLE,
            threads: Some(threads),
            keep_worst: 0,
            stop: Default::default(),
            progress: false,
            save: None,
        };
        let started = Instant::now();
        let report = campaign::execute(&campaign, &options).expect("runs");
        assert_eq!(report.runs_done, 1000);
        started.elapsed().as_secs_f64()
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (mut all, mut one, mut reference) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..3 {
        all.push(wall(cores));
        one.push(wall(1));
        // The plain loop, SMC and SMC-BLF in lockstep, 10 000 steps, over as many runs.
        let started = Instant::now();
        let mut checksum = 0.0;
        for _ in 0..1000 {
            checksum += plain::run_pair(10_000);
        }
        std::hint::black_box(checksum);
        reference.push(started.elapsed().as_secs_f64());
    }
    let (all, one, reference) = (median(all), median(one), median(reference));
    println!(
        "5. campaign, 1000 runs of paper.toml: {all:.2} s wall on {cores} threads (target ≤ 4 s), {one:.2} s on 1; parallel efficiency {:.0} % (target ≥ 85 %)",
        100.0 * one / (cores as f64 * all)
    );
    println!(
        "   per core {:.2} M controller-steps/s against {:.2} M for the plain loop of the same math: {:.0} % (target ≥ 60 %)",
        controller_steps / one / 1e6,
        controller_steps / reference / 1e6,
        100.0 * reference / one
    );
    let rss = |runs: u64| {
        let file = paper_campaign(dir.path(), runs);
        let out = dir.path().join(format!("rss-{runs}.parquet"));
        child_run(&[
            "campaign".as_ref(),
            "-q".as_ref(),
            file.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ])
    };
    let ((small, _), (large, large_wall)) = (rss(1000), rss(10_000));
    println!(
        "   peak RSS {:.1} MB at 1000 runs, {:.1} MB at 10 000 ({large_wall:.1} s): {:+.0} % (target within 20 %)",
        small as f64 / 1e6,
        large as f64 / 1e6,
        100.0 * (large as f64 / small as f64 - 1.0)
    );
}

/// Peak RSS (bytes) and wall time (s) of one `quadviz` child process.
#[allow(clippy::zombie_processes)] // reaped by wait4, which std's `wait` cannot replace here
fn child_run(args: &[&std::ffi::OsStr]) -> (u64, f64) {
    let started = Instant::now();
    let child = Command::new(env!("CARGO_BIN_EXE_quadviz"))
        .args(args)
        .spawn()
        .expect("spawn quadviz");
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value for wait4 to fill in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 on our own child's pid, with valid pointers to locals.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4");
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "quadviz failed: status {status}"
    );
    (usage.ru_maxrss as u64 * 1024, started.elapsed().as_secs_f64())
}

fn long_runs() {
    let dir = tempfile::tempdir().unwrap();
    let mut results = Vec::new();
    for seconds in [600.0, 3600.0] {
        let text = paper_text().replace("duration = 10.0", &format!("duration = {seconds}"))
            + "\n[record]\nscalar_rate = 100.0\npose_rate = 30.0\n";
        let scenario: PathBuf = dir.path().join(format!("long{seconds}.toml"));
        std::fs::write(&scenario, text).unwrap();
        let rrd = dir.path().join(format!("long{seconds}.rrd"));
        let (rss, wall) = child_run(&[scenario.as_os_str(), "--save".as_ref(), rrd.as_os_str(), "-q".as_ref()]);
        let size = std::fs::metadata(&rrd).unwrap().len();
        println!(
            "4. long run, {:.0} min simulated (scalars 100 Hz, poses 30 Hz): {:.1} s wall, {:.1} MB recording, peak RSS {:.0} MB (target ≤ 200 MB)",
            seconds / 60.0,
            wall,
            size as f64 / 1e6,
            rss as f64 / 1e6
        );
        results.push((seconds, wall));
        std::fs::remove_file(&rrd).ok();
    }
    let ((s1, w1), (s2, w2)) = (results[0], results[1]);
    println!(
        "   time per simulated hour: {:.1} s at {:.0} min, {:.1} s at {:.0} min (linear if equal)",
        w1 * 3600.0 / s1,
        s1 / 60.0,
        w2 * 3600.0 / s2,
        s2 / 60.0
    );
}

fn paused_viewer() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("paused.toml");
    std::fs::write(&scenario, paper_text().replace("duration = 10.0", "duration = 12.0")).unwrap();
    for (label, rates) in [
        ("display rates", &[][..]),
        (
            "every stream at 1 kHz",
            &["--live-scalar-rate", "1000", "--live-pose-rate", "1000"][..],
        ),
    ] {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let mut server = Command::new("rerun")
            .args(["--serve-grpc", "--port", &port.to_string()])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .process_group(0)
            .spawn()
            .expect("`rerun` on PATH: pip install rerun-sdk==0.36.3");
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        // SAFETY: kill(2) on the process group we started.
        let signal = |sig| unsafe { libc::kill(-(server.id() as libc::pid_t), sig) };
        let summary = dir.path().join("paused.json");
        let started = Instant::now();
        let mut run = Command::new(env!("CARGO_BIN_EXE_quadviz"))
            .arg(&scenario)
            .args([
                "--connect",
                &format!("rerun+http://127.0.0.1:{port}/proxy"),
                "-q",
                "--summary",
            ])
            .arg(&summary)
            .arg("--save")
            .arg(dir.path().join("paused.rrd"))
            .args(rates)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_secs(2));
        signal(libc::SIGSTOP);
        std::thread::sleep(std::time::Duration::from_secs(5));
        signal(libc::SIGCONT);
        assert!(run.wait().unwrap().success(), "quadviz failed");
        let wall = started.elapsed().as_secs_f64();
        signal(libc::SIGKILL);
        let _ = server.wait();
        let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        let (pacing, live) = (&json["pacing"], &json["live"]);
        println!(
            "6. live viewer paused 5 s of a 12 s run, {label}: {wall:.1} s wall; {} missed deadlines in {} steps, worst step-period error {:.0} µs; viewer not sent {} of 12001 frames, took the rest: {} (target: real time kept)",
            pacing["missed_deadlines"],
            pacing["steps"],
            pacing["max_period_error"].as_f64().unwrap() * 1e6,
            live["frames_thinned"],
            live["delivered"]
        );
    }
}
