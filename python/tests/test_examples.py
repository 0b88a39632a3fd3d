"""The examples/ scripts run and say what their docstrings promise."""

import subprocess
import sys


def test_python_pd_beside_smc_blf(root, tmp_path):
    path = tmp_path / "run.rrd"
    done = subprocess.run(
        [sys.executable, str(root / "examples" / "python_pd.py"), "--save", str(path)],
        check=True,
        capture_output=True,
        text=True,
    )
    assert path.stat().st_size > 0
    assert "SMC-BLF  holds its constraint on 4 of 4 channels" in done.stdout
    assert "PD       holds its constraint on" in done.stdout


def test_campaign_analysed_with_polars(root):
    done = subprocess.run(
        [sys.executable, str(root / "examples" / "campaign_polars.py"), "--runs", "4"],
        check=True,
        capture_output=True,
        text=True,
    )
    assert "share held" in done.stdout and "SMC-BLF" in done.stdout
    assert "4 runs in" in done.stdout
