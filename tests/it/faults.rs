//! Faults a researcher meets: a disk that cannot take the recording, no viewer where one was
//! promised, a controller that blows up (signals are in `signals.rs`). Each ends in a clear message
//! and a usable result.

use crate::common::BoundedOutput as _;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::{Recording, assert_rrd_verifies, paper_lasting, quadviz, scenario};

/// Run quadviz to completion, returning (exit code, stderr, wall time).
fn run(command: &mut Command) -> (Option<i32>, String, Duration) {
    let started = Instant::now();
    let output = command.stdout(Stdio::null()).bounded_output();
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
        started.elapsed(),
    )
}

fn paper_with(extra: &str, duration: f64) -> String {
    format!("{}\n{extra}", paper_lasting(duration))
}

/// A generous bound, only to prove nothing hangs; the real figures are in the closing notes.
const NO_HANG: Duration = Duration::from_secs(10);

#[test]
fn unwritable_recording_paths_fail_at_once_with_the_path_and_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let directory = dir.path().to_str().unwrap().to_owned();
    for (path, code_, message) in [
        (
            "/dev/full",
            1,
            "cannot write the recording to /dev/full: No space left on device",
        ),
        (
            "/proc/quadviz-test.rrd",
            1,
            "cannot write the recording to /proc/quadviz-test.rrd: No such file or directory",
        ),
        (directory.as_str(), 2, "it is a directory"),
    ] {
        let (code, stderr, wall) = run(quadviz().arg(scenario("paper.toml")).args(["--save", path]));
        assert_eq!(code, Some(code_), "{path}: {stderr}");
        assert!(stderr.contains(message), "{path}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(wall < NO_HANG, "{path}: took {wall:?}");
    }
    assert!(dir.path().is_dir(), "the directory named as output is left alone");
}

#[test]
fn a_disk_filling_up_mid_run_stops_the_run_and_removes_the_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("long.toml");
    std::fs::write(&toml, paper_with("", 300.0)).unwrap();
    let rrd = dir.path().join("run.rrd");
    // RLIMIT_FSIZE makes writes past 2000 blocks fail with EFBIG, as a full disk would
    // (SIGXFSZ, which would kill the process instead, is ignored).
    let script = format!(
        "trap '' XFSZ; ulimit -f 2000; exec {} {} --save {} -q",
        env!("CARGO_BIN_EXE_quadviz"),
        toml.display(),
        rrd.display()
    );
    let (code, stderr, wall) = run(Command::new("bash").args(["-c", &script]));
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("writing the recording failed"), "{stderr}");
    assert!(
        stderr.contains(&format!("{} was not written", rrd.display())),
        "{stderr}"
    );
    assert!(!rrd.exists(), "no half-written output is left");
    assert!(
        crate::common::partial_files(dir.path()).is_empty(),
        "nor its temporary file"
    );
    assert!(wall < NO_HANG, "took {wall:?}");
}

#[test]
fn connecting_where_no_viewer_listens_fails_fast_with_a_hint() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let (code, stderr, wall) = run(quadviz().arg(scenario("hover.toml")).args(["--connect", &url]));
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("no Rerun viewer is listening at {url}")) && stderr.contains("--save"),
        "{stderr}"
    );
    assert!(wall < NO_HANG, "took {wall:?}");
}

fn summary_of(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_controller_that_blows_up_stops_alone_with_time_and_cause() {
    let wild = r#"
[[controllers]]
name = "SMC-flips"
law = "smc"
[controllers.gains.roll]
kappa = 1e6

[[controllers]]
name = "SMC-overflows"
law = "smc"
[controllers.gains.roll]
kappa = 1e300
"#;
    let dir = tempfile::tempdir().unwrap();
    let (toml, rrd, json) = (
        dir.path().join("wild.toml"),
        dir.path().join("wild.rrd"),
        dir.path().join("wild.json"),
    );
    std::fs::write(&toml, paper_with(wild, 3.0)).unwrap();
    let (code, stderr, _) = run(quadviz().arg(&toml).arg("--save").arg(&rrd).arg("--summary").arg(&json));
    assert_eq!(code, Some(0), "a fault is a result, not a failure: {stderr}");
    assert_rrd_verifies(&rrd);
    let summary = summary_of(&json);
    let controllers = summary["metrics"]["controllers"].as_array().unwrap();
    for healthy in &controllers[..2] {
        assert!(healthy["fault"].is_null(), "{healthy}");
        assert_eq!(healthy["end_time"], 3.0, "the others go on to the end");
    }
    let flipped = &controllers[2]["fault"];
    assert!(flipped["cause"].as_str().unwrap().starts_with("flipped"), "{flipped}");
    assert!(flipped["time"].as_f64().unwrap() < 0.1, "{flipped}");
    let overflowed = &controllers[3]["fault"];
    assert!(
        overflowed["cause"].as_str().unwrap().contains("non-finite"),
        "{overflowed}"
    );

    // The healthy controllers' numbers are exactly those of a run without the wild ones.
    let plain_toml = dir.path().join("plain.toml");
    let plain_json = dir.path().join("plain.json");
    std::fs::write(&plain_toml, paper_with("", 3.0)).unwrap();
    run(quadviz()
        .arg(&plain_toml)
        .arg("--save")
        .arg(dir.path().join("plain.rrd"))
        .arg("--summary")
        .arg(&plain_json));
    assert_eq!(
        summary_of(&plain_json)["metrics"]["controllers"].as_array().unwrap()[..2],
        controllers[..2]
    );

    // The recording says so too: an event, and NaN (a gap) after the fault for that series only.
    let recording = Recording::open(&rrd);
    let events: Vec<String> = recording.texts("/events").into_iter().flat_map(|(_, t)| t).collect();
    assert!(
        events.iter().any(|e| e.starts_with("SMC-flips stopped: flipped")),
        "{events:?}"
    );
    assert!(
        events
            .iter()
            .any(|e| e.starts_with("SMC-overflows stopped: non-finite")),
        "{events:?}"
    );
    let roll = recording.scalars("/plots/roll/output");
    let last = &roll.last().unwrap().1;
    assert!(
        last[5].is_finite() && last[6].is_finite(),
        "SMC and SMC-BLF still flying at the end"
    );
    assert!(
        last[7].is_nan() && last[8].is_nan(),
        "the stopped controllers log NaN: {last:?}"
    );
}

#[test]
fn reaching_the_barrier_stops_the_blf_controller_and_the_recording_stays_valid() {
    // Climbing at 1.5 m/s towards a ceiling 10 cm above the reference: the rotors cannot brake
    // hard enough (thrust ≥ 0), so the error reaches the barrier where the BLF law is undefined.
    let text = std::fs::read_to_string(scenario("ceiling_gust.toml")).unwrap().replace(
        "constraint = 0.5 ",
        "initial = { value = 0.3, rate = -1.5 }\nconstraint = 0.5 ",
    );
    let dir = tempfile::tempdir().unwrap();
    let (toml, rrd, json) = (
        dir.path().join("c.toml"),
        dir.path().join("c.rrd"),
        dir.path().join("c.json"),
    );
    std::fs::write(&toml, text).unwrap();
    let (code, stderr, _) = run(quadviz().arg(&toml).arg("--save").arg(&rrd).arg("--summary").arg(&json));
    assert_eq!(code, Some(0), "{stderr}");
    assert_rrd_verifies(&rrd);
    let summary = summary_of(&json);
    let controllers = summary["metrics"]["controllers"].as_array().unwrap();
    assert!(controllers[0]["fault"].is_null(), "SMC has no barrier");
    for blf in &controllers[1..] {
        let cause = blf["fault"]["cause"].as_str().unwrap();
        assert!(
            cause.starts_with("altitude: |η1|") && cause.contains("reached the barrier h_b = 0.1"),
            "{cause}"
        );
        // The step that reached the barrier counts in the summary (regression: it used to be dropped).
        let altitude = &blf["channels"][3];
        assert!(altitude["max_abs_error"].as_f64().unwrap() >= 0.1, "{altitude}");
    }
    let recording = Recording::open(&rrd);
    let altitude = recording.scalars("/plots/altitude/output");
    assert!(
        altitude.iter().all(|(_, v)| v.iter().all(|x| !x.is_infinite())),
        "no infinity is recorded"
    );
    // The recording shows the step that reached the barrier, as the summary counts it: columns
    // y_d, its barrier's two sides and the bounds, then one per controller.
    for (i, blf) in controllers.iter().enumerate().skip(1) {
        let error = |v: &Vec<f64>| (v[5 + i] - v[0]).abs();
        let recorded = altitude
            .iter()
            .map(|(_, v)| error(v))
            .filter(|e| !e.is_nan())
            .fold(0.0, f64::max);
        let counted = blf["channels"][3]["max_abs_error"].as_f64().unwrap();
        assert!(
            recorded >= 0.1 && recorded <= counted,
            "recorded {recorded}, counted {counted}"
        );
    }
}

#[test]
fn results_do_not_depend_on_pacing_or_thread_timing() {
    // Noise from the seed, and two very different schedules: as fast as possible in large
    // blocks, and paced (10 frames per block, the recorder interleaving differently).
    let dir = tempfile::tempdir().unwrap();
    let runs = [["--fast"].as_slice(), ["--speed", "40"].as_slice()].map(|flags| {
        let rrd = dir.path().join(format!("run{}.rrd", flags.len()));
        let (code, stderr, _) = run(quadviz()
            .arg(scenario("ceiling_gust.toml"))
            .arg("--save")
            .arg(&rrd)
            .args(flags));
        assert_eq!(code, Some(0), "{stderr}");
        Recording::open(&rrd)
    });
    let plots: Vec<String> = runs[0]
        .entities()
        .into_iter()
        .filter(|e| e.starts_with("/plots/") && e != "/plots/pacing")
        .collect();
    assert!(plots.len() >= 20, "{plots:?}");
    for entity in &plots {
        let (a, b) = (runs[0].scalars(entity), runs[1].scalars(entity));
        assert_eq!(a.len(), 8_001, "{entity}");
        // Bit for bit, NaN included.
        let bits = |rows: Vec<(i64, Vec<f64>)>| {
            rows.into_iter()
                .map(|(t, v)| (t, v.iter().map(|x| x.to_bits()).collect::<Vec<_>>()))
                .collect::<Vec<_>>()
        };
        assert!(bits(a) == bits(b), "{entity} differs between a fast and a paced run");
    }
}

#[test]
fn a_run_writes_nothing_but_the_paths_named() {
    let [cwd, home, tmp, out] = [(); 4].map(|_| tempfile::tempdir().unwrap());
    let (rrd, json) = (out.path().join("run.rrd"), out.path().join("run.json"));
    let (code, stderr, _) = run(quadviz()
        .arg(scenario("hover.toml"))
        .arg("--save")
        .arg(&rrd)
        .arg("--summary")
        .arg(&json)
        .current_dir(cwd.path())
        .env("HOME", home.path())
        .env("TMPDIR", tmp.path())
        .env("XDG_DATA_HOME", home.path())
        .env("XDG_CACHE_HOME", home.path())
        .env("XDG_CONFIG_HOME", home.path()));
    assert_eq!(code, Some(0), "{stderr}");
    for (name, dir) in [("working directory", &cwd), ("HOME", &home), ("TMPDIR", &tmp)] {
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        assert!(left.is_empty(), "quadviz wrote into its {name}: {left:?}");
    }
    let mut written: Vec<_> = std::fs::read_dir(out.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    written.sort();
    assert_eq!(written, ["run.json", "run.rrd"]);
}

/// The figures of one channel's summary agree with each other: held exactly when no time was
/// spent outside and the margin is not negative, and max|η1| at least max|y| − sup|y_d|.
fn assert_consistent(channel: &serde_json::Value, sup_reference: f64) {
    let number = |key: &str| channel[key].as_f64().unwrap_or_else(|| panic!("{key} in {channel}"));
    let held = channel["constraint_held"].as_bool().unwrap();
    assert_eq!(held, number("time_outside_constraint") == 0.0, "{channel}");
    assert_eq!(held, number("margin") >= 0.0, "{channel}");
    assert!(
        number("max_abs_error") >= number("max_abs_output") - sup_reference - 1e-12,
        "{channel}"
    );
}

#[test]
fn a_controller_that_diverges_at_once_has_a_summary_that_agrees_with_itself() {
    // The roll reference is 0.1 cos t (sup 0.1) and y(0) = 0.25: the initial error is 0.15.
    let dir = tempfile::tempdir().unwrap();
    for rate in ["1e300", "1e6"] {
        let text = paper_lasting(1.0).replace(
            "initial = { value = 0.25, rate = 1.5 }",
            &format!("initial = {{ value = 0.25, rate = {rate} }}"),
        );
        let (toml, json) = (dir.path().join("wild.toml"), dir.path().join("wild.json"));
        std::fs::write(&toml, text).unwrap();
        let output = quadviz()
            .arg(&toml)
            .arg("--save")
            .arg(dir.path().join("wild.rrd"))
            .arg("--summary")
            .arg(&json)
            .bounded_output();
        let (stdout, stderr) = (
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr),
        );
        assert_eq!(output.status.code(), Some(0), "a fault is a result: {stderr}");
        let summary = summary_of(&json);
        for controller in summary["metrics"]["controllers"].as_array().unwrap() {
            let fault = &controller["fault"];
            let time = fault["time"]
                .as_f64()
                .unwrap_or_else(|| panic!("rate {rate}: {controller}"));
            assert!(time <= 0.01, "rate {rate}: {fault}");
            // The state at the fault is finite: it counts, and the figures cover it.
            assert_eq!(fault["figures_to"], fault["time"], "rate {rate}: {fault}");
            let roll = &controller["channels"][0];
            assert!(
                roll["max_abs_error"].as_f64().unwrap() >= 0.15 - 1e-12,
                "rate {rate}: the initial error is 0.15: {roll}"
            );
            for (i, channel) in controller["channels"].as_array().unwrap().iter().enumerate() {
                assert_consistent(channel, [0.1, 0.1, 0.2, 1.2][i]);
            }
            let name = controller["name"].as_str().unwrap();
            let line = format!("{name:<16} STOPPED at t = {time:.3} s: ");
            let stopped = stdout.lines().find(|l| l.starts_with(&line));
            assert!(
                stopped.is_some_and(|l| l.ends_with(&format!("its figures above cover only t = 0 to {time:.3} s"))),
                "rate {rate}: {stdout}"
            );
        }
        // No figure in the table is hundreds of digits wide.
        assert!(stdout.lines().all(|l| l.chars().count() < 200), "rate {rate}: {stdout}");
    }
}
