"""Outputs that would replace inputs, or special files, or each other: every output path of every
command (``run``, ``serve``, ``batch`` with ``--out``/``--report``/``--save-baseline``/the report's
videos, ``plan --plot``, ``bench video --keep``) is refused before the first match when it is a
FIFO, a device, a directory where a file is meant, in a directory that cannot be written, an input
of the same run (by name, by a symbolic or a hard link) or another output of it: one line naming
the option, exit status 2, and the thing at the path is left as it was.

The cases are generated: each command's outputs (a table) times each hostile kind of path.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from mirosot_sim.cli import main

SCENARIO = """\
name: long
duration_s: 60.0
teams:
  home: {strategy: idle}
  away: {strategy: idle}
"""
#: Serve on loopback ports nobody uses: the check comes before any socket is opened.
SERVE_PORTS = ["--vision", "127.0.0.1:9", "--referee", "127.0.0.1:9"]
PLAN = ["--start", "0,0,0", "--v0", "0", "--target", "0.5,0,0", "--vs", "1"]


class Site:
    """A tmp_path with a scenario (the run's input), a config (plan's input) and the hostile
    paths of every kind, each named with the suffix the option wants."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.scenario = root / "long.yaml"
        self.scenario.write_text(SCENARIO, encoding="utf-8")
        self.config = root / "cfg.yaml"
        self.config.write_text("robot: {size_m: 0.075}\n", encoding="utf-8")
        self.a_file = root / "a_file.txt"
        self.a_file.write_text("keep", encoding="utf-8")

    def inputs(self, command: str) -> Path:
        return self.config if command == "plan" else self.scenario

    def hostile(self, kind: str, command: str, suffix: str) -> Path:
        """A path of ``kind`` (made now) for an output that wants ``suffix``."""
        target = self.root / f"{kind}{suffix}"
        if kind == "fifo":
            os.mkfifo(target)
        elif kind == "device":
            target = Path("/dev/null")
        elif kind == "directory":
            target.mkdir()
        elif kind == "no-parent":
            target = self.root / "no" / "such" / f"x{suffix}"
        elif kind == "unwritable-parent":
            target = Path("/proc") / f"x{suffix}"
        elif kind == "symlink-to-input":
            target.symlink_to(self.inputs(command))
        elif kind == "hardlink-to-input":
            os.link(self.inputs(command), target)
        elif kind == "the-input":
            target = self.inputs(command)
        return target


#: command -> (argv before the outputs, the file outputs with their suffix, the folder outputs)
COMMANDS: dict[str, tuple[Callable[[Site], list[str]], dict[str, str], tuple[str, ...]]] = {
    "run": (
        lambda s: ["run", str(s.scenario)],
        {"--trace": ".csv", "--video": ".mp4"},
        ("--frames",),
    ),
    "serve": (
        lambda s: ["serve", str(s.scenario), *SERVE_PORTS],
        {"--trace": ".csv", "--video": ".mp4"},
        ("--frames",),
    ),
    "batch": (
        lambda s: ["batch", str(s.scenario), "--seeds", "0:1", "--out", str(s.root / "out")],
        {"--report": ".html", "--save-baseline": ".json"},
        ("--out",),
    ),
    "plan": (lambda s: ["plan", *PLAN, "--config", str(s.config)], {"--plot": ".png"}, ()),
    "bench": (
        lambda s: ["bench", "video", "--scenario", str(s.scenario)],
        {"--keep": ".mp4"},
        (),
    ),
}
FILE_KINDS = (
    "fifo",
    "device",
    "directory",
    "no-parent",
    "unwritable-parent",
    "the-input",
    "symlink-to-input",
    "hardlink-to-input",
)
FILE_CASES = [
    (command, option, suffix, kind)
    for command, (_, files, _) in COMMANDS.items()
    for option, suffix in files.items()
    for kind in FILE_KINDS
]
DIR_CASES = [
    (command, option, kind)
    for command, (_, _, folders) in COMMANDS.items()
    for option in folders
    for kind in ("a-file", "unwritable")
]


@pytest.fixture
def site(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Site:
    monkeypatch.chdir(tmp_path)
    return Site(tmp_path)


def refused(capsys: pytest.CaptureFixture[str], argv: list[str], *parts: str) -> str:
    """``argv`` exits 2 at once with one line on stderr naming every one of ``parts``."""
    t0 = time.monotonic()
    code = main(argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, (argv, err)
    assert len(lines) == 1 and "Traceback" not in err, err
    for part in parts:
        assert part in lines[0], (part, lines[0])
    assert time.monotonic() - t0 < 5.0  # no 60 s match was played
    return lines[0]


def _argv(site: Site, command: str, option: str, path: Path) -> list[str]:
    base = COMMANDS[command][0](site)
    if command == "batch" and option == "--out":
        base = base[:-2]
    return [*base, option, str(path)]


@pytest.mark.parametrize(("command", "option", "suffix", "kind"), FILE_CASES)
def test_a_hostile_file_output_is_refused_before_the_run_and_left_alone(
    site: Site,
    capsys: pytest.CaptureFixture[str],
    command: str,
    option: str,
    suffix: str,
    kind: str,
) -> None:
    path = site.hostile(kind, command, suffix)
    before = site.inputs(command).read_bytes()
    refused(capsys, _argv(site, command, option, path), option)
    assert site.inputs(command).read_bytes() == before
    if kind == "fifo":
        assert path.is_fifo()
    if kind == "directory":
        assert path.is_dir() and not any(path.iterdir())
    assert not (site.root / "out" / "results.jsonl").exists()


@pytest.mark.parametrize(("command", "option", "kind"), DIR_CASES)
def test_a_folder_output_that_is_a_file_or_unwritable_is_refused(
    site: Site, capsys: pytest.CaptureFixture[str], command: str, option: str, kind: str
) -> None:
    path = site.a_file if kind == "a-file" else Path("/proc/frames")
    refused(capsys, _argv(site, command, option, path), option)
    assert site.a_file.read_text() == "keep"


def _pairs() -> list[tuple[str, str, str]]:
    """Two file outputs of one command given one path."""
    out = []
    for command, (_, files, _) in COMMANDS.items():
        options = list(files)
        out += [(command, a, b) for i, a in enumerate(options) for b in options[i + 1 :]]
    return out


@pytest.mark.parametrize(("command", "first", "second"), _pairs())
def test_two_outputs_of_one_run_cannot_be_one_file(
    site: Site, capsys: pytest.CaptureFixture[str], command: str, first: str, second: str
) -> None:
    path = site.root / "same.out"
    argv = [*COMMANDS[command][0](site), first, str(path), second, str(path)]
    line = refused(capsys, argv, second, first)
    assert "one file each" in line
    assert not path.exists()


@pytest.mark.parametrize("name", ["results.jsonl", "summary.json"])
@pytest.mark.parametrize("option", ["--report", "--save-baseline"])
def test_the_report_or_baseline_never_replaces_the_batch_s_own_files(
    site: Site, capsys: pytest.CaptureFixture[str], option: str, name: str
) -> None:
    out = site.root / "out"
    out.mkdir()
    (out / name).write_text("{}\n")
    argv = [*COMMANDS["batch"][0](site), option, str(out / name)]
    refused(capsys, argv, option, "--out")
    assert (out / name).read_text() == "{}\n"


def test_the_saved_baseline_never_replaces_the_baseline_compared_with(
    site: Site, capsys: pytest.CaptureFixture[str]
) -> None:
    base = [*COMMANDS["batch"][0](site), "--duration", "0.1"]
    assert main([*base, "--save-baseline", "b.json"]) == 0  # a real baseline to load
    saved = Path("b.json").read_text()
    capsys.readouterr()
    refused(capsys, [*base, "--baseline", "b.json", "--save-baseline", "b.json"], "--baseline")
    assert Path("b.json").read_text() == saved


def test_a_special_file_is_never_replaced_by_an_atomic_write(tmp_path: Path) -> None:
    from mirosot_sim.atomic import write_text_atomic

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OSError, match="never replaced"):
        write_text_atomic(fifo, "text")
    assert fifo.is_fifo()
