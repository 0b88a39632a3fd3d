//! `--serve`: the run watched in a real browser (Debian's Chromium, headless, WebGL in software),
//! and served until Ctrl-C or SIGTERM, which end it cleanly.

use crate::common::BoundedOutput as _;
use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

use crate::common::{free_port, quadviz, scenario, timing_sensitive, write_paper_lasting};

/// The controllers' colours in `paper.toml` (SMC, SMC-BLF).
const CONTROLLER_COLOURS: &str = "230,75,53;55,126,220";

/// A serving quadviz, killed if a failed assertion leaves it running (it would serve forever).
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

/// quadviz serving `scenario` on free ports; its stderr, line by line.
fn serve(scenario: &Path) -> (Server, Receiver<String>) {
    let (web, grpc) = (free_port(), free_port());
    let mut child = quadviz()
        .arg(scenario)
        .args(["--serve", "--bind", "127.0.0.1", "-q"])
        .args(["--web-port", &web.to_string(), "--grpc-port", &grpc.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = BufReader::new(child.stderr.take().unwrap());
    let (lines, received) = channel();
    std::thread::spawn(move || {
        for line in stderr.lines().map_while(Result::ok) {
            eprintln!("quadviz: {line}");
            if lines.send(line).is_err() {
                break;
            }
        }
    });
    (Server(child), received)
}

/// The first line containing `text`, within `limit`; and every line seen until then.
fn wait_for_line(lines: &Receiver<String>, text: &str, limit: Duration) -> (String, Vec<String>) {
    let deadline = Instant::now() + limit;
    let mut seen = Vec::new();
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok(line) if line.contains(text) => return (line, seen),
            Ok(line) => seen.push(line),
            Err(_) => panic!("no line with {text:?} within {limit:?}; stderr so far: {seen:#?}"),
        }
    }
}

/// How long a served run may take to end after a signal before the test calls it a hang: one that
/// ignored the signal would serve forever, and a clean stop takes well under a second.
const STOP_LIMIT: Duration = Duration::from_secs(30);

/// Send `signal` and wait, at most [`STOP_LIMIT`], for the exit code.
fn stop(mut server: Server, signal: libc::c_int) -> i32 {
    // SAFETY: kill(2) on our own child; no memory is involved.
    assert_eq!(unsafe { libc::kill(server.0.id() as libc::pid_t, signal) }, 0);
    let started = Instant::now();
    loop {
        if let Some(status) = server.0.try_wait().unwrap() {
            return status.code().expect("exited, not killed");
        }
        assert!(
            started.elapsed() < STOP_LIMIT,
            "still serving {STOP_LIMIT:?} after signal {signal}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_served_run_shows_in_a_real_browser_and_ctrl_c_ends_it() {
    let _timing = timing_sensitive();
    // The first time it installs Chromium and playwright-core: minutes.
    let setup = crate::common::run_within(
        &mut Command::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser/setup.sh")),
        Duration::from_secs(900),
    );
    assert!(
        setup.status.success(),
        "tests/browser/setup.sh: Chromium and playwright-core are needed"
    );
    let (child, lines) = serve(&scenario("paper.toml"));
    let (open, _) = wait_for_line(&lines, "serving the web viewer: open ", Duration::from_secs(20));
    let url = open.rsplit(' ').next().unwrap().to_owned();
    assert!(
        url.starts_with("http://localhost:") && url.contains("?url=rerun%2Bhttp://localhost:"),
        "{url}"
    );
    let (ssh, _) = wait_for_line(&lines, "through SSH: ssh -N -L ", Duration::from_secs(1));
    assert!(ssh.contains("then open http://localhost:"), "{ssh}");
    // Real time: the 10 s run takes 10 s. Then the server holds all of it, so the page is taken
    // once the run has ended (a software-rendered page still receiving data may never finish a
    // screenshot).
    wait_for_line(
        &lines,
        "the run has ended; still serving it at",
        Duration::from_secs(40),
    );
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("serve.png");
    let mut browser = Command::new("node");
    browser
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser/viewer-screenshot.mjs"))
        .args([url.as_str(), shot.to_str().unwrap(), "--colors", CONTROLLER_COLOURS])
        .args(["--min-pixels", "1000", "--timeout", "300"]);
    // The script gives up after its own 300 s; this is the deadline if it hangs anyway.
    let browser = crate::common::run_within(&mut browser, Duration::from_secs(360));
    let result: serde_json::Value = serde_json::from_slice(&browser.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&browser.stdout)));
    // Refresh docs/watching.md's picture with QUADVIZ_SERVE_SCREENSHOT=assets/serve.png.
    if let Some(keep) = std::env::var_os("QUADVIZ_SERVE_SCREENSHOT") {
        std::fs::copy(&shot, keep).unwrap();
    }
    assert!(
        browser.status.success() && result["ok"] == true,
        "the viewer never showed the run: {result}\n{}",
        String::from_utf8_lossy(&browser.stderr)
    );
    for colour in CONTROLLER_COLOURS.split(';') {
        let pixels = result["pixels"][colour].as_u64().unwrap();
        assert!(
            pixels >= 1000,
            "{pixels} pixels of controller colour {colour}: {result}"
        );
    }
    assert_eq!(stop(child, libc::SIGINT), 130, "Ctrl-C ends serving");
}

#[test]
fn signals_end_serving_cleanly_during_and_after_the_run() {
    for (signal, code) in [(libc::SIGINT, 130), (libc::SIGTERM, 143)] {
        let (child, lines) = serve(&scenario("paper.toml"));
        wait_for_line(&lines, "serving the web viewer: open ", Duration::from_secs(20));
        std::thread::sleep(Duration::from_secs(1));
        assert_eq!(stop(child, signal), code, "signal {signal} mid-run");
    }
    let dir = tempfile::tempdir().unwrap();
    let short = write_paper_lasting(dir.path(), "short.toml", 1.0);
    let (child, lines) = serve(&short);
    wait_for_line(
        &lines,
        "the run has ended; still serving it at",
        Duration::from_secs(20),
    );
    assert_eq!(stop(child, libc::SIGTERM), 143, "SIGTERM while serving");
}

#[test]
fn a_taken_port_is_a_clear_error() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let output = quadviz()
        .arg(scenario("hover.toml"))
        .args(["--serve", "--bind", "127.0.0.1", "--grpc-port", &port])
        .bounded_output();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "cannot serve the recording on 127.0.0.1:{port}: choose another port with --grpc-port"
        )),
        "{stderr}"
    );
}
