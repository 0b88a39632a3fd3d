import subprocess

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import quadviz


def spec(root):
    # Short runs of the paper's scenario, with a grid and a random field: 2 × 3 cells × 2 runs.
    return {
        "base": str(root / "scenarios" / "paper.toml"),
        "runs": 2,
        "seed": 7,
        "vary": [
            {"field": "vehicle.mass", "grid": [0.65, 0.8]},
            {"field": "channels.*.disturbance.phase", "uniform": [0.0, 6.283185307179586]},
            {"field": "duration", "grid": [0.5, 1.0, 1.5]},
        ],
    }


def write_toml(path, spec):
    lines = [f'base = "{spec["base"]}"', f"runs = {spec['runs']}", f"seed = {spec['seed']}"]
    for vary in spec["vary"]:
        (kind, values), = ((k, v) for k, v in vary.items() if k != "field")
        lines += ["", "[[vary]]", f'field = "{vary["field"]}"', f"{kind} = {values!r}"]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def campaign_file(tmp_path_factory):
    from conftest import ROOT

    path = tmp_path_factory.mktemp("campaign") / "short.toml"
    write_toml(path, spec(ROOT))
    return path


def test_results_equal_the_cli_parquet(root, campaign_file, tmp_path):
    cli = root / "target" / "release" / "quadviz"
    out = tmp_path / "cli.parquet"
    subprocess.run([str(cli), "campaign", str(campaign_file), "--out", str(out), "-q"], check=True, capture_output=True)
    expected = pq.read_table(out)
    result = quadviz.campaign(campaign_file, progress=False)
    assert isinstance(result.results, pa.Table)
    # One row per run, controller and channel.
    assert result.results.num_rows == expected.num_rows == 12 * 2 * 4
    assert result.results.schema.equals(expected.schema, check_metadata=False)
    assert result.results.equals(expected)
    assert result.runs_done == 12


def test_threads_and_dict_give_the_same_table(root, campaign_file):
    # The rows depend on (campaign seed, run index) only: one thread or every core, a file or
    # the same campaign as a dict.
    one = quadviz.campaign(campaign_file, threads=1, progress=False)
    every = quadviz.campaign(spec(root), progress=False)
    assert one.results.equals(every.results)
    assert one.summary.controllers == every.summary.controllers


def test_summary_equals_cli(root, campaign_file, tmp_path):
    import json

    cli = root / "target" / "release" / "quadviz"
    summary = tmp_path / "summary.json"
    subprocess.run(
        [str(cli), "campaign", str(campaign_file), "--out", str(tmp_path / "r.parquet"), "--summary", str(summary), "-q"],
        check=True,
        capture_output=True,
    )
    assert quadviz.campaign(campaign_file, progress=False).summary.to_dict() == json.loads(summary.read_text())


def test_out_writes_the_cli_file(campaign_file, tmp_path):
    out = tmp_path / "python.parquet"
    result = quadviz.campaign(campaign_file, out=out, progress=False)
    assert pq.read_table(out).equals(result.results)


def test_shard_gives_its_share(campaign_file):
    whole = quadviz.campaign(campaign_file, progress=False).results
    shards = [quadviz.campaign(campaign_file, shard=(k, 3), progress=False).results for k in range(3)]
    assert pa.concat_tables(shards).equals(whole)


def test_bad_campaign_is_located(tmp_path, root):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'base = "{root / "scenarios" / "paper.toml"}"\nruns = 2\n\n[[vary]]\nfield = "vehicle.mas"\ngrid = [1.0]\n')
    with pytest.raises(quadviz.ScenarioError, match=r"bad\.toml.*vehicle\.mas"):
        quadviz.campaign(bad, progress=False)


def test_results_may_not_replace_the_campaign(campaign_file):
    before = campaign_file.read_text()
    with pytest.raises(ValueError, match="campaign"):
        quadviz.campaign(campaign_file, out=campaign_file, progress=False)
    assert campaign_file.read_text() == before
