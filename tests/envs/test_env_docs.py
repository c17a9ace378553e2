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
    code = compile(BLOCKS[k], f"{DOC}:block{k}", "exec")
    if "stable_baselines3" in BLOCKS[k]:  # the sb3 extra
        pytest.importorskip("stable_baselines3")
        torch = pytest.importorskip("torch")
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # on a shared machine more threads only compete
        try:
            exec(code, namespace)
        finally:
            torch.set_num_threads(threads)
    else:
        exec(code, namespace)
    assert namespace.get("obs") is not None


def test_there_are_examples() -> None:
    assert len(BLOCKS) >= 4 and os.path.exists(DOC)
