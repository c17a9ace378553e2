"""docs/configuration.md documents every key of the default config, with its default, and no other.

So that the page cannot rot: a key added to ``configs/default.yaml`` without a row, a row left
behind by a removed key, or a default changed in one place only fails here.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from mirosot_sim.config import DEFAULT_CONFIG_PATH

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "configuration.md"
#: A table row: | `section.key` (or `key` at the top) | unit | default | range | what it does |
ROW = re.compile(r"^\| `(\w+(?:\.\w+)?)` \| [^|]* \| ([^|]*) \|", re.M)


def default_keys() -> dict[str, Any]:
    data = yaml.safe_load(DEFAULT_CONFIG_PATH.read_text(encoding="utf-8"))
    out: dict[str, Any] = {}
    for s, section in data.items():
        if isinstance(section, dict):
            out.update({f"{s}.{k}": v for k, v in section.items()})
        else:  # a key at the top: the league and the team size
            out[s] = section
    return out


def documented() -> dict[str, str]:
    rows = ROW.findall(DOC.read_text(encoding="utf-8"))
    out = {key: default.strip() for key, default in rows}
    assert len(out) == len(rows), "a key has two rows"
    return out


def test_every_default_key_has_a_row_and_every_row_a_key() -> None:
    keys, rows = default_keys(), documented()
    assert len(keys) == 80  # 2 at the top, 15 field, 9 robot, 5 motor, 8 ball, 5 physics,
    # 5 vision, 3 control, 8 planner, 19 rules, 1 strategy (a new key needs a row, and this count)
    assert sorted(set(keys) - set(rows)) == []
    assert sorted(set(rows) - set(keys)) == []


@pytest.mark.parametrize("key", sorted(default_keys()))
def test_the_documented_default_is_the_default(key: str) -> None:
    value, shown = default_keys()[key], documented()[key]
    if isinstance(value, bool):
        assert shown == str(value).lower()
    elif isinstance(value, int | float):
        assert float(shown) == pytest.approx(value, rel=1e-12)
    else:
        assert shown == str(value)


def test_the_default_config_points_to_the_pages_that_explain_it() -> None:
    text = DEFAULT_CONFIG_PATH.read_text(encoding="utf-8")
    assert "docs/configuration.md" in text
    assert "docs/field-and-rules.md" in text
    assert "../shared" not in text
    for page in ("configuration.md", "field-and-rules.md", "planner.md", "design.md"):
        assert "../shared" not in (ROOT / "docs" / page).read_text(encoding="utf-8")


def test_the_documents_links_lead_somewhere() -> None:
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    checked = 0
    for page in pages:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            if "://" in target:
                continue
            assert (page.parent / target).exists(), f"{page.name} links to missing {target}"
            checked += 1
    assert checked >= 15  # README's and the docs' links to each other
