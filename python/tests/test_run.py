import json
import subprocess

import numpy as np
import pyarrow as pa
import pytest

import quadviz
from conftest import columns

CHANNELS = ["roll", "pitch", "yaw", "altitude"]


@pytest.fixture(scope="module")
def paper_result():
    from conftest import ROOT

    return quadviz.run(quadviz.Scenario.load(ROOT / "scenarios" / "paper.toml"))


def test_summary_equals_cli(root, paper_path, paper_result, tmp_path):
    cli = root / "target" / "release" / "quadviz"
    assert cli.is_file(), f"{cli} is missing: build it with `cargo build --release` at {root}"
    out = tmp_path / "summary.json"
    subprocess.run(
        [str(cli), str(paper_path), "--summary", str(out), "-q"],
        check=True,
        cwd=root,
        capture_output=True,
    )
    expected = json.loads(out.read_text())["metrics"]
    assert paper_result.summary.to_dict() == expected
    assert list(paper_result.summary.controllers) == ["SMC", "SMC-BLF"]


def test_series_shape(paper_result):
    series = columns(paper_result.series())
    assert paper_result.samples == 10_001
    assert set(series) >= {"t", "SMC-BLF/roll/y", "SMC-BLF/altitude/sigma", "SMC/yaw/input"}
    for key, column in series.items():
        assert column.dtype == np.float64, key
        assert column.shape == (10_001,), key
    assert series["t"][0] == 0.0
    assert series["t"][-1] == pytest.approx(10.0)
    assert len(series) == 1 + 2 * 4 * 7
    assert paper_result.series().num_rows == 10_001


def test_series_agree_with_summary(paper_result):
    series = columns(paper_result.series())
    summary = paper_result.summary
    for name, controller in summary.controllers.items():
        for channel, figures in controller.channels.items():
            prefix = f"{name}/{channel}"
            y, y_d, eta1 = (series[f"{prefix}/{k}"] for k in ("y", "y_d", "eta1"))
            assert np.all(np.isfinite(eta1))
            assert np.array_equal(eta1, y - y_d)
            assert np.max(np.abs(eta1)) == figures.max_abs_error
            assert np.max(np.abs(y)) == figures.max_abs_output
            lower, upper = series[f"{prefix}/lower"], series[f"{prefix}/upper"]
            held = bool(np.all((y >= lower) & (y <= upper)))
            assert held == figures.constraint_held


def test_paper_constraints_differ(paper_result):
    # The paper's point: SMC leaves the corridor, SMC-BLF does not. Guards the check above
    # against passing only because both are the same.
    held = {n: [ch.constraint_held for ch in c.channels] for n, c in paper_result.summary.controllers.items()}
    assert held == {"SMC": [False] * 4, "SMC-BLF": [True] * 4}


def test_series_is_handed_over_not_copied(paper_result):
    # Arrow's C data interface: each Table reads the run's own column memory, so two of them
    # share their buffers' addresses.
    first, second = paper_result.series(), paper_result.series()
    for name in ("t", "SMC-BLF/roll/eta1"):
        a, b = (table.column(name).chunk(0).buffers()[1].address for table in (first, second))
        assert a == b, name
    assert first.schema.field("t").type == pa.float64()
