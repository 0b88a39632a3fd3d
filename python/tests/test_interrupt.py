"""Ctrl-C in Python stops a run or a campaign in Rust: KeyboardInterrupt is raised, and what
finished is kept, as on the CLI. An interpreter started with SIGINT ignored keeps ignoring it,
and so does the run. SIGTERM stops a run cleanly, then ends the process as it would.

Each child starts with the SIGINT disposition the test chooses, never the one pytest was given:
a suite started as a background job of a script has SIGINT ignored, and passes that on."""

import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
from conftest import ROOT


def interrupted(script: str, ready, sigint=signal.SIG_DFL, send=signal.SIGINT) -> subprocess.CompletedProcess:
    """Run `script` in a fresh interpreter whose SIGINT starts as `sigint` (the default, as a
    terminal starts a program), and send it `send` (Ctrl-C's SIGINT) once `ready()` holds."""
    process = subprocess.Popen(
        [sys.executable, "-c", script],
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, sigint),
    )
    deadline = time.monotonic() + 120
    while not ready() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    process.send_signal(send)
    _, stderr = process.communicate(timeout=120)
    return subprocess.CompletedProcess(process.args, process.returncode, "", stderr)


def paced_run(scenario, path, started) -> str:
    """A script that runs `scenario` in real time into the recording `path`, touching `started`
    first: only a stop ends it before its simulated time has passed."""
    return (
        "import pathlib, quadviz\n"
        f"s = quadviz.Scenario.load({str(scenario)!r})\n"
        f"pathlib.Path({str(started)!r}).touch()\n"
        f"quadviz.run(s, save={str(path)!r}, speed=1.0)\n"
    )


def roll_rows(path) -> int:
    """The steps a recording holds."""
    from rerun.experimental import RrdReader

    store = RrdReader(str(path)).stream().collect()
    return store.reader(index="sim_time", contents="/plots/roll/output").to_arrow_table().num_rows


def test_ctrl_c_stops_a_paced_run_and_keeps_its_recording(paper_path, tmp_path):
    path, started = tmp_path / "run.rrd", tmp_path / "started"
    done = interrupted(paced_run(paper_path, path, started), started.exists)
    assert done.returncode != 0 and "KeyboardInterrupt" in done.stderr, done.stderr
    assert 0 < roll_rows(path) < 10_001


def test_a_run_started_with_sigint_ignored_keeps_ignoring_it(paper_path, tmp_path):
    path, started = tmp_path / "run.rrd", tmp_path / "started"
    scenario = tmp_path / "paper.toml"
    scenario.write_text(paper_path.read_text().replace("duration = 10.0", "duration = 2.0"))
    done = interrupted(paced_run(scenario, path, started), started.exists, sigint=signal.SIG_IGN)
    assert done.returncode == 0, done.stderr
    assert roll_rows(path) == 2001, "the run went to its end"


def test_ctrl_c_stops_a_campaign_and_keeps_the_runs_done(root, tmp_path):
    out = tmp_path / "results.parquet"
    started = tmp_path / "started"
    campaign = {
        "base": str(root / "scenarios" / "paper.toml"),
        "runs": 100_000,
        "seed": 1,
        "vary": [{"field": "vehicle.mass", "uniform": [0.6, 0.7]}],
    }
    script = (
        "import pathlib, quadviz\n"
        f"pathlib.Path({str(started)!r}).touch()\n"
        f"quadviz.campaign({campaign!r}, out={str(out)!r}, threads=1, progress=False)\n"
    )
    done = interrupted(script, started.exists)
    assert done.returncode != 0 and "KeyboardInterrupt" in done.stderr, done.stderr
    metadata = pq.read_metadata(out).metadata
    assert b"partial" in b" ".join(metadata.values())
    assert 0 < pq.read_table(out).num_rows < 100_000 * 2 * 4


def test_sigterm_stops_a_run_cleanly_and_ends_the_process_as_sigterm_does(paper_path, tmp_path):
    path, started = tmp_path / "run.rrd", tmp_path / "started"
    done = interrupted(paced_run(paper_path, path, started), started.exists, send=signal.SIGTERM)
    assert done.returncode == -signal.SIGTERM, done.stderr
    assert not list(tmp_path.glob(".*.partial")), "no temporary file left"
    assert 0 < roll_rows(path) < 10_001, "the steps up to the signal, in a whole recording"


def test_ctrl_c_ends_the_wait_for_a_fifo_that_has_no_reader(paper_path, tmp_path):
    fifo, started = tmp_path / "ff", tmp_path / "started"
    os.mkfifo(fifo)
    campaign = {"base": str(paper_path), "runs": 2, "seed": 1, "vary": [{"field": "vehicle.mass", "uniform": [0.6, 0.7]}]}
    for call in (
        f"quadviz.run(quadviz.Scenario.load({str(paper_path)!r}), save={str(fifo)!r})",
        f"quadviz.campaign({campaign!r}, out={str(fifo)!r}, progress=False)",
    ):
        started.unlink(missing_ok=True)
        script = f"import pathlib, quadviz\npathlib.Path({str(started)!r}).touch()\n{call}\n"
        done = interrupted(script, started.exists)
        assert done.returncode != 0 and "KeyboardInterrupt" in done.stderr, (call, done.stderr)


def test_ctrl_c_interrupts_a_long_validation_at_once(tmp_path):
    """A scenario through 100,000 waypoints takes seconds to validate; Ctrl-C during it raises
    KeyboardInterrupt within a small part of that time, measured against the same load
    uninterrupted in the same process."""
    points = ", ".join(f"[{(k % 7) * 0.1:.1f}, {(k % 5) * 0.1:.1f}, {0.8 + (k % 3) * 0.05:.2f}]" for k in range(100_000))
    times = ", ".join(f"{k * 0.5:.1f}" for k in range(100_000))
    text = (ROOT / "scenarios" / "waypoints.toml").read_text()
    start = text.index("reference = { kind = \"waypoints\"")
    end = text.index("\n", start)
    big = tmp_path / "big.toml"
    big.write_text(text[:start] + f'reference = {{ kind = "waypoints", points = [{points}], times = [{times}] }}' + text[end:])
    # Ctrl-C comes from outside the process, 0.2 s into the second load.
    script = f"""
import os, subprocess, time, quadviz
started = time.monotonic()
quadviz.Scenario.load({str(big)!r})
whole = time.monotonic() - started
subprocess.Popen(["sh", "-c", "sleep 0.2; kill -INT " + str(os.getpid())])
asked = time.monotonic() + 0.2
try:
    quadviz.Scenario.load({str(big)!r})
    print("not interrupted", whole)
except KeyboardInterrupt:
    print("interrupted", whole, time.monotonic() - asked)
"""
    done = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    words = done.stdout.split()
    assert words and words[0] == "interrupted", (done.stdout, done.stderr)
    whole, latency = float(words[1]), float(words[2])
    assert whole > 0.5, f"the validation is long enough to interrupt: {whole} s"
    assert latency < whole / 2, f"interrupted {latency} s after Ctrl-C; the whole load takes {whole} s"
