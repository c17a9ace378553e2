"""The examples of docs/envs.md run as written."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "envs.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_the_documented_code_runs(k: int, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(DOC.parents[1])  # the paths in the doc are from the repository's root
    namespace: dict[str, object] = {}
    exec(compile(BLOCKS[k], f"{DOC}:block{k}", "exec"), namespace)
    assert namespace.get("obs") is not None


def test_there_are_examples() -> None:
    assert len(BLOCKS) == 3 and os.path.exists(DOC)
