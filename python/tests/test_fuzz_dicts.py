"""The scenario and campaign dicts fuzzed, as `core/tests/scenario_fuzz.rs` and
`tests/it/campaign_fuzz.rs` fuzz the files: the paper's scenario and a small campaign, each
with one part replaced by what a dict can hold and TOML cannot (depth, cycles, foreign types,
integers past 64 bits), or a key removed or added. Whatever the dict, the call returns or raises
a ValueError or TypeError whose message names the key it is about; it never crashes, recurses
without end, or raises anything else (a Rust panic surfaces as a BaseException)."""

import random
import tomllib

import pytest

import quadviz
from conftest import ROOT

CASES = 1000


def deep(levels: int, make):
    value = 1.0
    for _ in range(levels):
        value = make(value)
    return value


def hostile(rng: random.Random, whole):
    """A value a dict may hold: foreign types, huge integers, non-finite floats, nesting past
    any limit, or the whole dict itself (a cycle)."""
    looped: list = [1.0]
    looped.append(looped)
    choices = [
        None,
        b"bytes",
        {1, 2},
        object(),
        1 + 2j,
        10**400,
        -(10**400),
        2**64,
        -(2**63) - 1,
        float("nan"),
        float("inf"),
        True,
        "",
        "text",
        [],
        {},
        (1.0, 2.0),
        [None],
        {"x": None},
        {1: 2.0},
        deep(rng.randint(20, 200), lambda v: {"x": v}),
        deep(rng.randint(20, 200), lambda v: [v]),
        looped,
        whole,
    ]
    return rng.choice(choices)


def paths(node, at=()):
    """Every (path, value) in a tree of dicts and lists, the root excepted."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
    for key, value in items:
        yield at + (key,), value
        yield from paths(value, at + (key,))


def mutated(rng: random.Random, original: dict):
    """`original` with one change, and the path it touched."""
    tree = copy_tree(original)
    path = rng.choice(list(paths(tree)))[0]
    parent = tree
    for key in path[:-1]:
        parent = parent[key]
    last = path[-1]
    kind = rng.choice(["replace", "replace", "remove", "add"])
    if kind == "replace":
        parent[last] = hostile(rng, tree)
    elif kind == "remove" and isinstance(parent, dict):
        del parent[last]
    elif isinstance(parent, dict):
        added = rng.choice(["zzz_unknown", 7, (1, 2)])
        parent[added] = hostile(rng, tree)
        path = path[:-1] + (added,)
    else:
        parent.append(hostile(rng, tree))
    return tree, path


def copy_tree(node):
    if isinstance(node, dict):
        return {k: copy_tree(v) for k, v in node.items()}
    if isinstance(node, list):
        return [copy_tree(v) for v in node]
    return node


def named_in(message: str, path) -> bool:
    """Whether the message names the path: its last key that is a string, or its root."""
    keys = [str(k) for k in path if isinstance(k, str)] or [str(path[0])]
    return any(key in message for key in keys)


def check(call, path):
    try:
        call()
    except (ValueError, TypeError) as error:
        message = str(error)
        assert message, f"{path}: an empty message"
        assert named_in(message, path), f"{path}: the message names no key on the path: {message}"


@pytest.fixture(scope="module")
def paper() -> dict:
    return tomllib.loads((ROOT / "scenarios" / "paper.toml").read_text())


@pytest.mark.parametrize("seed", range(CASES))
def test_a_fuzzed_scenario_dict_is_a_scenario_or_an_error_that_names_its_key(paper, seed):
    rng = random.Random(seed)
    tree, path = mutated(rng, paper)
    check(lambda: quadviz.Scenario.from_dict(tree, "fuzzed.toml"), path)


@pytest.mark.parametrize("seed", range(CASES // 3))
def test_a_fuzzed_campaign_dict_runs_or_is_an_error_that_names_its_key(tmp_path_factory, seed):
    base = tmp_path_factory.getbasetemp() / "fuzz-base.toml"
    if not base.exists():
        text = (ROOT / "scenarios" / "paper.toml").read_text()
        base.write_text(text.replace("duration = 10.0", "duration = 0.01"))
    campaign = {
        "base": str(base),
        "runs": 2,
        "seed": 1,
        "vary": [
            {"field": "vehicle.mass", "uniform": [0.6, 0.7]},
            {"field": "channels.*.disturbance.phase", "grid": {"from": 0.0, "to": 1.0, "count": 2}},
        ],
    }
    rng = random.Random(seed)
    tree, path = mutated(rng, campaign)
    out = tmp_path_factory.mktemp("fuzz") / "r.parquet"
    check(lambda: quadviz.campaign(tree, out=str(out), threads=1, progress=False), path)
