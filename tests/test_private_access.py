"""No module outside the match core reaches into the private state of a ``Match``, a ``Pilot``,
the physics ``World`` or a strike: every such name (an attribute the class sets on ``self`` or a
method it defines, with one leading underscore) read on anything but ``self`` or ``cls`` in
another package is a failure. Other packages use the public methods (``Match.place``,
``Match.hold``, ``Match.add_event``, stage observers, ...)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "mirosot_sim"
#: The classes whose private state is theirs alone, with their module and the packages that may
#: read it (their own and the match core).
OWNERS = {
    "Match": ("match/loop.py", {"match"}),
    "Pilot": ("match/pilot.py", {"match"}),
    "World": ("physics/world.py", {"physics", "match"}),
    "Striker": ("strategy/actions.py", {"strategy", "match"}),
    "Strike": ("strike/phases.py", {"strike"}),
    "RunIn": ("strike/phases.py", {"strike"}),
    "Meeting": ("strike/meeting.py", {"strike"}),
}


def _private(node: ast.AST) -> bool:
    return (
        isinstance(node, ast.Attribute)
        and node.attr.startswith("_")
        and not (node.attr.startswith("__") and node.attr.endswith("__"))
    )


def _on_self(node: ast.Attribute) -> bool:
    return isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")


def private_names() -> dict[str, set[str]]:
    """Each private name of the owners, with the packages that may read it."""
    names: dict[str, set[str]] = {}
    for cls, (module, allowed) in OWNERS.items():
        tree = ast.parse((PACKAGE / module).read_text())
        found = [n for n in ast.walk(tree) if isinstance(n, ast.ClassDef) and n.name == cls]
        assert found, f"{cls} is no longer in {module}: update OWNERS"
        for node in ast.walk(found[0]):
            name = None
            if _private(node) and _on_self(node):  # type: ignore[arg-type]
                name = node.attr  # type: ignore[attr-defined]
            elif isinstance(node, ast.FunctionDef) and node.name.startswith("_"):
                name = None if node.name.endswith("__") else node.name
            if name is not None:
                names.setdefault(name, set()).update(allowed)
    return names


def reaches(source: str, names: dict[str, set[str]], package: str) -> list[tuple[int, str]]:
    """(line, name) of each private name of the owners read in ``source`` not on self/cls."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if _private(node) and not _on_self(node):  # type: ignore[arg-type]
            attr = node.attr  # type: ignore[attr-defined]
            if attr in names and package not in names[attr]:
                out.append((node.lineno, attr))  # type: ignore[attr-defined]
    return out


def test_no_package_reads_the_private_state_of_the_match_core() -> None:
    names = private_names()
    assert {"_overrides", "_held", "_advance"} <= set(names)  # the scan sees the classes
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        package = rel.split("/")[0] if "/" in rel else ""
        found += [
            f"{rel}:{line}: .{name}" for line, name in reaches(path.read_text(), names, package)
        ]
    assert not found, "private state read from another package:\n" + "\n".join(found)


@pytest.mark.parametrize(
    ("source", "hits"),
    [
        ("match._overrides['home1'] = x", [(1, "_overrides")]),
        ("session.match.world._advance(1)", [(1, "_advance")]),
        ("self._overrides = {}", []),
        ("match.place({}, None)", []),
    ],
)
def test_the_scan_finds_a_reach_into_private_state(
    source: str, hits: list[tuple[int, str]]
) -> None:
    assert reaches(source, private_names(), "net") == hits
