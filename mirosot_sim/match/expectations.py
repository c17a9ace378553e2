"""Expectations that make a scenario a regression test, tracked tick by tick and judged at the end.

Each tracker reads the ground-truth snapshot after every camera tick (a few microseconds) and the
match's events; ``results()`` gives ``{name, passed, detail}`` per expectation. Metres, seconds.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mirosot_sim.match.scenario import Expectation
from mirosot_sim.physics.snapshot import Snapshot

#: Defaults of optional arguments (m).
ARRIVE_WITHIN_M = 0.05
#: A wheel slipping faster than this (m/s) skids: ``no_skid``'s default, and the match's
#: skid-time metric.
SKID_SLIP_MPS = 0.05


class ExpectationTracker:
    """Follows every expectation of a scenario through a match."""

    def __init__(
        self, expectations: Sequence[Expectation], robot_ids: Sequence[str], size_m: float
    ):
        self.expectations = tuple(expectations)
        self.robot_ids = tuple(robot_ids)
        self.size_m = size_m
        self._arrive: dict[int, dict[str, Any]] = {}
        self._clearance: dict[int, float] = {}
        self._slip: dict[int, float] = {}
        self._pairs: dict[int, list[tuple[int, int]]] = {}  # robot rows, for min_clearance
        for i, e in enumerate(self.expectations):
            if e.kind == "arrive":
                self._arrive[i] = {"best": math.inf, "t": None, "heading_err": None}
            elif e.kind == "min_clearance":
                self._clearance[i] = math.inf
                ids = e.args.get("robots") or self.robot_ids
                idx = [self.robot_ids.index(r) for r in ids if r in self.robot_ids]
                self._pairs[i] = list(itertools.combinations(idx, 2))
            elif e.kind == "no_skid":
                self._slip[i] = 0.0

    def observe(self, snap: Snapshot) -> None:
        t = snap.t_s
        for i, state in self._arrive.items():
            args = self.expectations[i].args
            if "before_s" in args and t > args["before_s"]:
                continue
            k = snap.index(args["robot"]) if args["robot"] in snap.robot_ids else None
            if k is None:
                continue
            x, y, theta = snap.robot_pose[k].tolist()  # floats: the results go to JSON
            d = math.hypot(x - args["x"], y - args["y"])
            if d < state["best"]:
                state["best"], state["t"] = d, t
                if "heading_rad" in args:
                    err = (theta - args["heading_rad"] + math.pi) % (2 * math.pi) - math.pi
                    state["heading_err"] = abs(err)
        if self._pairs:
            poses = snap.robot_pose.tolist()
        for i, pairs in self._pairs.items():
            if pairs:  # plain floats: a few pairs cost less than numpy's per-call overhead
                d2 = min(
                    (poses[a][0] - poses[b][0]) ** 2 + (poses[a][1] - poses[b][1]) ** 2
                    for a, b in pairs
                )
                self._clearance[i] = min(self._clearance[i], math.sqrt(d2) - self.size_m)
        for i in self._slip:
            if t > self.expectations[i].args.get("before_s", math.inf):
                continue
            rid = self.expectations[i].args.get("robot")
            slip = snap.wheel_slip if rid is None else snap.wheel_slip[snap.index(rid)]
            self._slip[i] = max(self._slip[i], float(np.hypot(slip[..., 0], slip[..., 1]).max()))

    def results(
        self, goals: Sequence[tuple[float, str]], score: dict[str, int]
    ) -> list[dict[str, Any]]:
        """Judge every expectation; ``goals`` are (t, scoring team) in order."""
        out = []
        for i, e in enumerate(self.expectations):
            passed, detail = self._judge(i, e, goals, score)
            out.append({"name": e.name, "passed": passed, "detail": detail})
        return out

    def _judge(
        self, i: int, e: Expectation, goals: Sequence[tuple[float, str]], score: dict[str, int]
    ) -> tuple[bool, str]:
        a = e.args
        if e.kind == "goal":
            lo, hi = a.get("after_s", 0.0), a.get("before_s", math.inf)
            times = [t for t, team in goals if team == a["team"] and lo <= t <= hi]
            need = a.get("count", 1)
            first = f", first at {times[0]:.2f} s" if times else ""
            return len(times) >= need, f"{len(times)} goal(s) by {a['team']} in window{first}"
        if e.kind == "no_goal":
            hi = a.get("before_s", math.inf)
            times = [t for t, team in goals if (a.get("team") in (None, team)) and t <= hi]
            who = a.get("team", "anyone")
            return not times, f"{len(times)} goal(s) by {who}" + (
                f", first at {times[0]:.2f} s" if times else ""
            )
        if e.kind == "score":
            want = {"home": a["home"], "away": a["away"]}
            return score == want, f"score {score['home']}-{score['away']}"
        if e.kind == "arrive":
            s = self._arrive[i]
            within = a.get("within_m", ARRIVE_WITHIN_M)
            ok = bool(s["best"] <= within)
            detail = f"closest {s['best']:.4f} m" + (
                f" at {s['t']:.2f} s" if s["t"] is not None else ""
            )
            if "heading_rad" in a and s["heading_err"] is not None:
                lim = a.get("within_rad", math.radians(10.0))
                ok = ok and bool(s["heading_err"] <= lim)
                detail += f", heading error {math.degrees(s['heading_err']):.1f} deg"
            return ok, detail
        if e.kind == "min_clearance":
            gap = self._clearance[i]
            return bool(gap >= a["min_m"]), f"smallest gap {gap:.4f} m"
        if e.kind == "no_skid":
            worst = self._slip[i]
            lim = a.get("max_slip_mps", SKID_SLIP_MPS)
            return worst <= lim, f"largest wheel slip {worst:.4f} m/s"
        raise AssertionError(e.kind)  # pragma: no cover - the loader only makes known kinds
