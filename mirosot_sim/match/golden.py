"""The regression oracle: golden match digests for a few shipped scenarios and seeds.

A match's digest (:attr:`~mirosot_sim.match.loop.MatchResult.digest`) hashes every snapshot's
robot and ball state, bit for bit, so a change that leaves play unchanged leaves every digest
unchanged. numpy's trigonometry may differ in the last bit between platforms (CPU, libm,
numpy version), so the digests are recorded per platform (:func:`platform_key`);
:data:`TRAJECTORY` is the check that holds everywhere: a few robot and ball positions early in
a match, within :data:`TRAJECTORY_TOLERANCE_M`. ``tools/golden_digests.py`` checks and records
them (docs/design.md, "Showing a refactor left play unchanged").
"""

from __future__ import annotations

import json
import platform
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
#: Where the recorded figures live: {"digests": {platform key: {case name: digest}},
#: "trajectory": :func:`trajectory`'s rows}.
GOLDEN_FILE = ROOT / "tests" / "match" / "golden_digests.json"
#: How far (m) a trajectory sample may move between platforms.
TRAJECTORY_TOLERANCE_M = 1e-6


@dataclass(frozen=True)
class Case:
    """One golden match: a shipped scenario, a seed and a simulated duration (s)."""

    scenario: str  # file name under scenarios/
    seed: int
    duration_s: float

    @property
    def name(self) -> str:
        return f"{Path(self.scenario).stem}:seed{self.seed}:{self.duration_s:g}s"


#: Matches chosen to cover the default team, the naive teams, a script and the referee's
#: restarts (a goal and its kick-off fall inside the kick-off case).
CASES = (
    Case("kickoff_3v3.yaml", 1, 12.0),
    Case("kickoff_3v3.yaml", 7, 6.0),
    Case("vs_strikers.yaml", 2, 6.0),
    Case("vs_keeper_and_strikers.yaml", 3, 6.0),
    Case("pass_and_shoot.yaml", 1, 6.0),
    Case("defend.yaml", 3, 6.0),
)
#: The trajectory check's match and the simulated times (s) it samples.
TRAJECTORY = (Case("kickoff_3v3.yaml", 1, 1.0), (0.25, 0.5, 1.0))


def platform_key() -> str:
    """What the digests depend on besides the code: CPU, OS, Python and numpy versions."""
    py = ".".join(platform.python_version_tuple()[:2])
    return f"{platform.machine()}-{platform.system()}-py{py}-numpy{np.__version__}"


def digest(case: Case) -> str:
    """The digest of ``case`` played now."""
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario

    scenario = load_scenario(SCENARIOS / case.scenario)
    return Match(scenario, seed=case.seed, duration_s=case.duration_s).run().digest


def digests() -> dict[str, str]:
    """Every case's digest, by case name."""
    return {case.name: digest(case) for case in CASES}


def recorded() -> dict[str, Any]:
    """The recorded figures (``{"digests": {}, "trajectory": []}`` before any)."""
    if not GOLDEN_FILE.exists():
        return {"digests": {}, "trajectory": []}
    data: dict[str, Any] = json.loads(GOLDEN_FILE.read_text())
    return data


def trajectory() -> list[list[float]]:
    """At each of :data:`TRAJECTORY`'s times: every robot's x, y and the ball's x, y (m)."""
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario

    case, times = TRAJECTORY
    scenario = load_scenario(SCENARIOS / case.scenario)
    match = Match(scenario, seed=case.seed, duration_s=case.duration_s)
    out: list[list[float]] = []
    pending = list(times)
    while pending and not match.done:
        snap = match.step().snapshot
        if snap.t_s >= pending[0] - 1e-9:
            pending.pop(0)
            out.append(snap.robot_pose[:, :2].ravel().tolist() + snap.ball_position.tolist())
    return out


def main(argv: list[str] | None = None) -> int:
    """Check this tree's digests and trajectory against the recorded ones (``--write``: record
    this platform's digests and the trajectory instead); prints JSON, exit 1 on a mismatch."""
    import argparse

    parser = argparse.ArgumentParser(prog="golden_digests", description=main.__doc__)
    parser.add_argument("--write", action="store_true", help="record this platform's figures")
    args = parser.parse_args(argv)
    key, now, rows = platform_key(), digests(), trajectory()
    data = recorded()
    if args.write:
        data.setdefault("digests", {})[key] = now
        data["trajectory"] = rows
        GOLDEN_FILE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
        print(json.dumps({"platform": key, "written": str(GOLDEN_FILE), "digests": now}))
        return 0
    known = data.get("digests", {}).get(key)
    changed = sorted(n for n, d in now.items() if known is not None and known.get(n) != d)
    old_rows = data.get("trajectory", [])
    drift = max(
        (
            abs(a - b)
            for old, new in zip(old_rows, rows, strict=True)
            for a, b in zip(old, new, strict=True)
        ),
        default=0.0,
    )
    out = {
        "platform": key,
        "recorded_for_platform": known is not None,
        "changed": changed,
        "trajectory_max_drift_m": drift,
        "unchanged": not changed and drift <= TRAJECTORY_TOLERANCE_M,
    }
    print(json.dumps(out))
    return 0 if out["unchanged"] else 1
