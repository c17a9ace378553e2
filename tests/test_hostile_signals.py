"""Stop signals and unreachable services: ``serve`` and a Ray batch exit 128 + the signal (130
SIGINT, 143 SIGTERM, 129 SIGHUP) with their results written; ``--ray-address`` with nothing
listening is exit 2 at once naming the address; a match whose Ray worker died is played again
(once in the batch, as the local backend does, then by ``--resume``).

Every command runs in a subprocess on loopback; every wait is bounded. The tests that start a
Ray cluster are marked ``slow``.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import pytest

from mirosot_sim.batch import run_batch
from mirosot_sim.batch.jobs import Job
from mirosot_sim.batch.results import OK, Record, failed_record

ROOT = Path(__file__).resolve().parents[1]
LONG = """\
name: long
duration_s: 60.0
teams:
  home: {strategy: default}
  away: {strategy: default}
"""
STOPS = [("SIGINT", 130), ("SIGTERM", 143), ("SIGHUP", 129)]


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def cli(tmp: Path, *args: str) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(
        [sys.executable, "-m", "mirosot_sim.cli", *args],
        cwd=tmp,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_stop_signals,
    )


def _default_stop_signals() -> None:
    """In the child: the stop signals as a terminal gives them (a test runner in the background
    has SIGINT ignored, which the command would rightly keep ignoring)."""
    for name, _ in STOPS:
        signal.signal(getattr(signal, name), signal.SIG_DFL)


@pytest.fixture
def long_scenario(tmp_path: Path) -> Path:
    path = tmp_path / "long.yaml"
    path.write_text(LONG, encoding="utf-8")
    return path


@pytest.mark.parametrize(("name", "status"), STOPS)
def test_serve_stopped_by_a_signal_prints_the_result_and_exits_128_plus_it(
    tmp_path: Path, long_scenario: Path, name: str, status: int
) -> None:
    vision = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    vision.bind(("127.0.0.1", 0))
    vision.settimeout(30.0)
    ports = [str(vision.getsockname()[1]), str(free_udp_port())]
    commands, placement = free_udp_port(), free_udp_port()
    proc = cli(
        tmp_path, "serve", str(long_scenario), "--vision", f"127.0.0.1:{ports[0]}",
        "--referee", f"127.0.0.1:{ports[1]}", "--commands", str(commands),
        "--placement", str(placement),
    )  # fmt: skip
    try:
        vision.recv(4096)  # the first frame: the match is being served
        proc.send_signal(getattr(signal, name))
        out, err = proc.communicate(timeout=15)
    finally:
        vision.close()
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == status, err
    assert "Traceback" not in err
    assert f"interrupted ({name})" in err
    assert "long (seed" in out  # the result so far was printed


def test_ray_address_with_nothing_listening_is_exit_2_at_once_naming_it(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    (tmp_path / "s.yaml").write_text(LONG, encoding="utf-8")
    port = free_udp_port()  # nothing listens on TCP there either
    for address in (f"127.0.0.1:{port}", f"ray://127.0.0.1:{port}", "127.0.0.1:notaport"):
        t0 = time.monotonic()
        proc = cli(tmp_path, "batch", "s.yaml", "--seeds", "0:1", "--backend", "ray",
                   "--ray-address", address)  # fmt: skip
        err = proc.communicate(timeout=30)[1]
        assert proc.returncode == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "--ray-address" in lines[0] and address in lines[0], err
        assert time.monotonic() - t0 < 15.0
        assert not (tmp_path / "batch-out" / "results.jsonl").exists()


# --- a worker lost: tried again, then left for --resume -------------------------------------------
class FakeRay:
    """Just enough of Ray for :class:`RayExecutor`: every task's worker dies ``crashes[key]``
    times (raising as Ray's ``ray.get`` does), then the task returns an ok record."""

    class WorkerCrashedError(Exception):
        pass

    def __init__(self, crashes: dict[tuple[str, int], int]) -> None:
        self.crashes = dict(crashes)
        self.submitted: list[tuple[str, int]] = []

    def is_initialized(self) -> bool:
        return True

    def remote(self, **_: Any) -> Any:
        ray = self

        class Task:
            def remote(self, job: Job) -> Job:
                ray.submitted.append(job.key)
                return job

        return lambda function: Task()

    def wait(self, refs: list[Job], num_returns: int, timeout: float) -> Any:
        return refs[:num_returns], refs[num_returns:]

    def get(self, job: Job) -> Record:
        if self.crashes.get(job.key, 0) > 0:
            self.crashes[job.key] -= 1
            raise self.WorkerCrashedError("The worker died unexpectedly while executing this task.")
        return {**failed_record(job, ""), "status": OK, "error": None}

    def cancel(self, ref: Any, force: bool) -> None:
        pass


def _jobs(n: int) -> list[Job]:
    from mirosot_sim.batch.jobs import make_jobs, scenario_entries

    path = ROOT / "scenarios" / "defend.yaml"
    return make_jobs(scenario_entries([str(path)], (), 0.1), range(n), (), 0.1)


def test_a_task_whose_ray_worker_died_is_played_again_once_then_recorded_lost(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from mirosot_sim.batch.ray_backend import RayExecutor

    jobs = _jobs(3)
    fake = FakeRay({jobs[0].key: 1, jobs[1].key: 2})
    monkeypatch.setitem(sys.modules, "ray", fake)
    records = {(r["scenario"], r["seed"]): r for r in RayExecutor().run(jobs)}
    assert records[jobs[0].key]["status"] == OK  # died once: played again, fine
    assert records[jobs[1].key]["lost"] is True  # died twice: failed, marked lost
    assert "WorkerCrashedError" in records[jobs[1].key]["error"]
    assert "lost" not in records[jobs[2].key]
    assert fake.submitted.count(jobs[1].key) == 2 and fake.submitted.count(jobs[2].key) == 1


class Scripted:
    """An executor that records the jobs it gets and answers each with ``answer(job)``."""

    name = "scripted"

    def __init__(self, lost: Sequence[int] = ()) -> None:
        self.lost = set(lost)
        self.played: list[int] = []

    def describe(self) -> str:
        return "scripted"

    def run(self, jobs: Sequence[Job]) -> Iterator[Record]:
        for job in jobs:
            self.played.append(job.seed)
            if job.seed in self.lost:
                yield failed_record(job, "ray: WorkerCrashedError: killed", lost=True)
            else:
                yield failed_record(job, "the match itself failed")  # deterministic: kept


def test_resume_plays_again_the_matches_whose_worker_was_lost(tmp_path: Path) -> None:
    scenario = str(ROOT / "scenarios" / "defend.yaml")
    kwargs: dict[str, Any] = {"out_dir": tmp_path, "duration_s": 0.1, "progress": False}
    first = Scripted(lost=[1, 3])
    run_batch([scenario], range(4), executor=first, **kwargs)
    notes: list[str] = []
    again = Scripted()
    report = run_batch([scenario], range(4), executor=again, resume=True, notes=notes.append,
                       **kwargs)  # fmt: skip
    assert again.played == [1, 3]  # the lost ones; the failed ones are kept
    assert report.kept == 2 and report.played == 2
    assert any("lost their worker" in n for n in notes)
    rows = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert sorted(r["seed"] for r in rows) == [0, 1, 2, 3]  # one row each, no lost one left
    assert not any(r.get("lost") for r in rows)


# --- a Ray batch stopped: its summary is written, its status is the signal's ---------------------
def _stop_ray_batch(tmp: Path, scenario: Path, name: str) -> tuple[int, str, Path]:
    out = tmp / f"out-{name}"
    shutil.rmtree(out, ignore_errors=True)
    proc = cli(tmp, "batch", str(scenario), "--seeds", "0:40", "--backend", "ray", "--jobs", "2",
               "--out", str(out))  # fmt: skip
    results = out / "results.jsonl"
    deadline = time.monotonic() + 120
    try:  # two tasks in flight once the first result is in
        while not (results.exists() and results.read_text().count("\n") >= 1):
            assert time.monotonic() < deadline and proc.poll() is None, "no result in 120 s"
            time.sleep(0.1)
        proc.send_signal(getattr(signal, name))
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, err, out


@pytest.mark.slow
@pytest.mark.parametrize(("name", "status"), STOPS)
def test_a_ray_batch_stopped_by_a_signal_writes_its_summary_and_exits_128_plus_it(
    tmp_path: Path, long_scenario: Path, name: str, status: int
) -> None:
    pytest.importorskip("ray")
    long_scenario.write_text(LONG.replace("60.0", "20.0"), encoding="utf-8")
    for _ in range(3 if name == "SIGINT" else 1):  # Ctrl-C: every time, whatever Ray does
        code, err, out = _stop_ray_batch(tmp_path, long_scenario, name)
        assert code == status, err
        summary = json.loads((out / "summary.json").read_text())
        assert summary["batch"]["interrupted"] is True
        lines = (out / "results.jsonl").read_text().splitlines()
        assert summary["batch"]["matches"] == len(lines) >= 1
        assert all(json.loads(line)["status"] == OK for line in lines)


# --- a Ray worker killed from outside -----------------------------------------------------------
KILLER = """
import os
import signal
from pathlib import Path

from mirosot_sim.strategy.commands import WheelSpeeds


class Killer:
    '''Kills its own worker process (as SIGKILL from outside would) at its first decide, unless
    the file ``spare`` names exists; ``once``: makes that file first, so only one match dies.'''

    def __init__(self, team, params, rng):
        self.spare = Path(params["spare"])
        self.once = bool(params.get("once", False))

    def decide(self, view):
        if not self.spare.exists():
            if self.once:
                self.spare.touch()
            os.kill(os.getpid(), signal.SIGKILL)
        return {r.id: WheelSpeeds(0.5, 0.4) for r in view.own}
"""


@pytest.mark.slow
def test_a_match_whose_ray_worker_was_killed_is_played_again_and_resume_replays_a_lost_one(
    tmp_path: Path,
) -> None:
    pytest.importorskip("ray")
    (tmp_path / "killer.py").write_text(KILLER, encoding="utf-8")
    spare = tmp_path / "spare"

    def scenario(once: bool) -> Path:
        path = tmp_path / f"kill-{once}.yaml"
        params = f"{{spare: '{spare}', once: {str(once).lower()}}}"
        home = f"{{strategy: 'killer:Killer', params: {params}}}"
        path.write_text(
            f"name: kill\nduration_s: 0.5\nteams:\n  home: {home}\n  away: {{strategy: idle}}\n"
        )
        return path

    def batch(path: Path, *more: str) -> tuple[int, list[dict[str, Any]]]:
        proc = cli(tmp_path, "batch", str(path), "--seeds", "0:2", "--out", "out", *more)
        proc.communicate(timeout=180)
        rows = [
            json.loads(x) for x in (tmp_path / "out" / "results.jsonl").read_text().splitlines()
        ]
        return proc.returncode, rows

    # killed once: played again in the batch, as the local backend does; the same result
    code, rows = batch(scenario(once=True), "--backend", "ray", "--jobs", "2")
    assert code == 0 and all(r["status"] == OK for r in rows) and len(rows) == 2
    local_code, local_rows = batch(scenario(once=True), "--jobs", "1")  # spare exists: no kill
    assert local_code == 0
    assert {r["seed"]: r["digest"] for r in rows} == {r["seed"]: r["digest"] for r in local_rows}
    # killed every time: recorded lost, then --resume plays it again
    spare.unlink()
    code, rows = batch(scenario(once=False), "--backend", "ray", "--jobs", "2")
    assert code == 1 and all(r["status"] == "failed" and r["lost"] for r in rows)
    spare.touch()
    code, rows = batch(scenario(once=False), "--backend", "ray", "--jobs", "2", "--resume")
    assert code == 0 and sorted(r["seed"] for r in rows) == [0, 1]
    assert all(r["status"] == OK for r in rows)
