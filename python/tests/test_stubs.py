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


def public_callables():
    """Every public function, class and method a user reaches from ``quadviz`` and its typed
    summaries, with its name."""
    import quadviz
    import quadviz.summary

    for module in (quadviz, quadviz.summary):
        for name in module.__all__:
            thing = getattr(module, name)
            # Type aliases (``Level``, ``Viewer``) are documented where they are defined.
            if not (inspect.isclass(thing) or inspect.isroutine(thing)):
                continue
            yield f"{module.__name__}.{name}", thing
            if inspect.isclass(thing):
                for member, value in vars(thing).items():
                    if member.startswith("_") or isinstance(value, property) or not callable(getattr(thing, member)):
                        continue
                    yield f"{module.__name__}.{name}.{member}", getattr(thing, member)


def parameters_of(thing) -> list[str]:
    try:
        signature = inspect.signature(thing)
    except (TypeError, ValueError):
        return []
    return [p for p in signature.parameters if p not in ("self", "cls", "$self", "type")]


def test_every_public_function_and_class_has_numpydoc_sections():
    """A docstring on each; a Parameters section on each function or method that takes any, a
    Returns section on each that returns something, and an Attributes section on each class
    with fields (numpydoc's layout, as numpy and pandas write it)."""
    missing = []
    for name, thing in public_callables():
        doc = inspect.getdoc(thing) or ""
        if not doc:
            missing.append(f"{name}: no docstring")
            continue
        if inspect.isclass(thing):
            fields = [f for f in getattr(thing, "__dataclass_fields__", {}) if not f.startswith("_")]
            if fields and "Attributes\n----------" not in doc:
                missing.append(f"{name}: no Attributes section")
            continue
        if parameters_of(thing) and "Parameters\n----------" not in doc:
            missing.append(f"{name}: no Parameters section")
        try:
            returns = inspect.signature(thing).return_annotation
        except (TypeError, ValueError):
            returns = None
        if returns not in (None, "None", inspect.Signature.empty) and "Returns\n-------" not in doc:
            missing.append(f"{name}: no Returns section")
    assert missing == []
