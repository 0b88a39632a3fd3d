import socket
import urllib.request

import numpy as np
import pyarrow.compute as pc
import pytest

import quadviz
from conftest import columns


class PD:
    """A PD on each channel's error, through the paper's f and g (the wrench level)."""

    name = "PD"
    level = "wrench"

    def command(self, obs):
        x, r = obs.state, obs.reference
        e = np.array([x[0], x[2], x[4], x[6]]) - r[:, 0]
        de = np.array([x[1], x[3], x[5], x[7]]) - r[:, 1]
        a = r[:, 2] - 60.0 * e - 15.0 * de
        u1 = obs.mass * (obs.g - a[3]) / (np.cos(x[0]) * np.cos(x[2]))
        return [u1, obs.ix * a[0] / obs.arm, obs.iy * a[1] / obs.arm, obs.iz * a[2]]


def read(path, entity):
    from rerun.experimental import RrdReader

    store = RrdReader(str(path)).stream().collect()
    table = store.reader(index="sim_time", contents=entity).to_arrow_table()
    table = table.filter(pc.is_valid(table[f"{entity}:Scalars:scalars"]))
    t = pc.cast(table["sim_time"], "int64").to_numpy() / 1e9
    values = pc.list_flatten(table[f"{entity}:Scalars:scalars"]).to_numpy().reshape(len(t), -1)
    names = table[f"{entity}:SeriesLines:names"][0].as_py()
    return t, values, names


def test_python_controller_flies_in_the_recording(paper_path, tmp_path):
    path = tmp_path / "run.rrd"
    result = quadviz.run(quadviz.Scenario.load(paper_path), controllers=[PD()], save=path)
    t, values, names = read(path, "/plots/roll/output")
    assert "PD" in names and "SMC-BLF" in names
    series = columns(result.series())
    assert len(t) == result.samples
    np.testing.assert_array_equal(values[:, names.index("PD")], series["PD/roll/y"])
    np.testing.assert_array_equal(values[:, names.index("SMC-BLF")], series["SMC-BLF/roll/y"])
    assert list(result.summary.controllers) == ["SMC", "SMC-BLF", "PD"]


def test_save_never_replaces_the_scenario(paper_path):
    before = paper_path.read_bytes()
    with pytest.raises(ValueError, match="scenario"):
        quadviz.run(quadviz.Scenario.load(paper_path), save=paper_path)
    assert paper_path.read_bytes() == before


def test_a_failed_save_leaves_the_old_file(paper_path, tmp_path):
    path = tmp_path / "run.rrd"
    path.write_bytes(b"an older recording")

    class Broken:
        name, level = "broken", "wrench"

        def command(self, obs):
            raise ZeroDivisionError("on purpose")

    with pytest.raises(quadviz.ControllerError):
        quadviz.run(quadviz.Scenario.load(paper_path), controllers=[Broken()], save=path)
    assert path.read_bytes() == b"an older recording"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_served_viewer_serves_until_closed(paper_path):
    short = quadviz.Scenario.load(paper_path).with_values({"duration": 0.5})
    ports = (free_port(), free_port())
    result = quadviz.run(short, viewer=quadviz.Serve(*ports), speed=0)
    try:
        assert result.viewer_url is not None and str(ports[0]) in result.viewer_url
        with urllib.request.urlopen(f"http://127.0.0.1:{ports[0]}/", timeout=10) as page:
            assert page.status == 200
            assert b"<html" in page.read(4096).lower()
    finally:
        result.close()
    with pytest.raises(OSError):
        urllib.request.urlopen(f"http://127.0.0.1:{ports[0]}/", timeout=2)


def test_bad_viewer_says_what_is_valid(paper_path):
    with pytest.raises(ValueError, match="spawn.*serve"):
        quadviz.run(quadviz.Scenario.load(paper_path), viewer="window")
