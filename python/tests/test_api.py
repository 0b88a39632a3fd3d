"""The Python API as a Python user meets it: typed summaries, wide and long series, sink objects
for the viewer, an importable Controller protocol, the file's names on an Observation, and
errors that name the argument at fault."""

import importlib.metadata
import tomllib

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pytest

import quadviz
from conftest import ROOT, columns


@pytest.fixture(scope="module")
def short():
    return quadviz.Scenario.load(ROOT / "scenarios" / "paper.toml").with_values({"duration": 0.5})


@pytest.fixture(scope="module")
def result(short):
    return quadviz.run(short)


def test_the_summary_is_typed_built_once_and_still_a_dict(result):
    summary = result.summary
    assert summary is result.summary, "built once"
    assert isinstance(summary, quadviz.RunSummary)
    blf = summary.controllers["SMC-BLF"]
    assert blf.law == "smc-blf" and blf.fault is None
    roll = blf.channels.roll
    assert roll is blf.channels["roll"] and roll.unit == "rad"
    as_dict = summary.to_dict()
    assert as_dict["controllers"][1]["channels"][0]["max_abs_error"] == roll.max_abs_error
    assert [c.channel for c in blf.channels] == ["roll", "pitch", "yaw", "altitude"]
    with pytest.raises(KeyError, match="no controller 'PID'.*SMC, SMC-BLF"):
        summary.controllers["PID"]
    with pytest.raises(KeyError, match="not a channel"):
        blf.channels["heave"]


def test_the_campaign_summary_is_typed(tmp_path):
    base = tmp_path / "base.toml"
    base.write_text((ROOT / "scenarios" / "paper.toml").read_text().replace("duration = 10.0", "duration = 0.2"))
    spec = {"base": str(base), "runs": 3, "seed": 1, "vary": [{"field": "vehicle.mass", "uniform": [0.6, 0.7]}]}
    summary = quadviz.campaign(spec, progress=False).summary
    assert isinstance(summary, quadviz.CampaignSummary)
    smc = summary.controllers["SMC"]
    assert smc.runs == 3 and len(smc.violation_interval) == 2
    assert smc.channels.altitude.channel == "altitude"
    assert summary.to_dict()["controllers"][0]["runs"] == 3


def test_the_long_series_holds_the_wide_ones_values(result, short):
    wide = columns(result.series())
    long = result.series("long")
    assert long.column_names == ["controller", "channel", "signal", "t", "value"]
    for name in ("controller", "channel", "signal"):
        assert pa.types.is_dictionary(long.schema.field(name).type), name
    assert long.num_rows == (len(wide) - 1) * (short.steps + 1)
    picked = long.filter(
        pc.and_(
            pc.equal(long["controller"].cast(pa.string()), "SMC-BLF"),
            pc.and_(
                pc.equal(long["channel"].cast(pa.string()), "roll"),
                pc.equal(long["signal"].cast(pa.string()), "eta1"),
            ),
        )
    )
    np.testing.assert_array_equal(picked["value"].to_numpy(), wide["SMC-BLF/roll/eta1"])
    np.testing.assert_array_equal(picked["t"].to_numpy(), wide["t"])
    with pytest.raises(ValueError, match='layout="tall".*"wide" or "long"'):
        result.series("tall")


def test_a_controller_is_checked_against_the_protocol(short):
    class Hover:
        name, level = "hover", "wrench"

        def command(self, obs):
            return [obs.mass * obs.gravity, 0.0, 0.0, 0.0]

    class Nameless:
        level = "wrench"

        def command(self, obs):
            return [0.0] * 4

    assert isinstance(Hover(), quadviz.Controller)
    assert not isinstance(Nameless(), quadviz.Controller)
    with pytest.raises(TypeError, match=r"controllers\[1\] \(Nameless\) is not a quadviz.Controller: it lacks name"):
        quadviz.run(short, [Hover(), Nameless()])
    assert quadviz.run(short, [Hover()]).summary.controllers["hover"].fault is None


def test_an_observation_has_the_files_names_and_the_short_ones(short):
    seen = []

    class Look:
        name, level = "look", "wrench"

        def command(self, obs):
            if not seen:
                seen.append(
                    [
                        (obs.time, obs.t),
                        (obs.gravity, obs.g),
                        (obs.arm_length, obs.arm),
                        (obs.rotor_inertia, obs.jr),
                        (obs.thrust_coefficient, obs.b),
                        (obs.drag_coefficient, obs.d),
                    ]
                )
            return [obs.mass * obs.gravity, 0.0, 0.0, 0.0]

    quadviz.run(short, [Look()])
    pairs = seen[0]
    assert all(long == alias for long, alias in pairs), pairs
    assert pairs[1][0] == 9.81 and pairs[2][0] == 0.23


def test_arguments_at_fault_are_named_without_a_command_line(short):
    cases = [
        (dict(viewer=quadviz.Connect("not a url")), ValueError, "viewer=Connect"),
        (dict(viewer=5), TypeError, "viewer=5"),
        (dict(viewer="window"), ValueError, "viewer='window'"),
        (dict(viewer=quadviz.Serve(web_port=70000)), ValueError, "Serve.web_port"),
        (dict(speed=-1.0), ValueError, "speed = -1"),
        (dict(speed="fast"), TypeError, "speed"),
        (dict(save=3), TypeError, "save="),
        (dict(controllers="hover"), TypeError, "controllers="),
    ]
    for kwargs, kind, named in cases:
        with pytest.raises(kind) as error:
            quadviz.run(short, **kwargs)
        message = str(error.value)
        assert named in message, (kwargs, message)
        assert "--" not in message and "Usage" not in message, (kwargs, message)
    with pytest.raises(TypeError, match="scenario must be a quadviz.Scenario"):
        quadviz.run("scenarios/paper.toml")


def test_the_version_is_the_crates():
    cargo = tomllib.loads((ROOT / "python" / "Cargo.toml").read_text())["package"]["version"]
    assert quadviz.__version__ == cargo == importlib.metadata.version("quadviz")


def test_the_laws_and_levels_are_the_registrys():
    import typing

    assert typing.get_args(quadviz.Level) == tuple(quadviz.LEVELS)
    assert quadviz.LEVELS == ["wrench", "rotor_speeds", "thrust_rates", "thrust_attitude"]
    assert "smc-blf-rate" in quadviz.LAWS and "pid" in quadviz.LAWS and len(quadviz.LAWS) == 6
    tree = tomllib.loads((ROOT / "scenarios" / "paper.toml").read_text())
    tree["duration"] = 0.01
    for law in quadviz.LAWS:
        tree["controllers"][0]["law"] = law
        summary = quadviz.run(quadviz.Scenario.from_dict(tree)).summary
        assert summary.controllers["SMC"].law == law
