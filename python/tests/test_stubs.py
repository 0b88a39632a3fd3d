"""The type stubs say what the extension has: every public name, and each function's and
method's parameters, as the extension itself gives them (its text signatures)."""

import ast
import inspect
from pathlib import Path

import quadviz._core as core

STUB = Path(core.__file__).with_name("_core.pyi")


def stubs():
    tree = ast.parse(STUB.read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            found[node.name] = [a.arg for a in node.args.args]
        elif isinstance(node, ast.ClassDef):
            found[node.name] = {
                item.name: [a.arg for a in item.args.args]
                for item in node.body
                if isinstance(item, ast.FunctionDef)
            }
        elif isinstance(node, ast.AnnAssign):
            found[node.target.id] = None
    return found


def test_every_public_name_has_a_stub():
    public = {name for name in dir(core) if not name.startswith("_")}
    assert public - set(stubs()) == set()


def test_parameters_match_the_extension():
    found = stubs()
    for name, stub in found.items():
        thing = getattr(core, name, None)
        if thing is None or stub is None:
            continue
        if isinstance(stub, list):
            assert list(inspect.signature(thing).parameters) == stub, name
            continue
        for method, parameters in stub.items():
            member = thing if method == "__init__" else getattr(thing, method, None)
            if member is None or not getattr(member, "__text_signature__", None):
                continue
            real = [p for p in inspect.signature(member).parameters if p not in ("self", "$self", "cls", "type")]
            assert real == [p for p in parameters if p != "self"], f"{name}.{method}"
