"""A match's figures as it is played: the digest of every snapshot, the ticks, the time robots
spent skidding and the pilots' plan counts, and the :class:`MatchResult` they end up in.

The digest hashes each snapshot's robot and ball state bit for bit: two matches with the same
digest played the same (the regression oracle, :mod:`mirosot_sim.match.golden`). Plan wall time
is metered for the metrics only: nothing in the simulation reads it.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import Any

from mirosot_sim.match.expectations import SKID_SLIP_MPS
from mirosot_sim.match.pilot import PilotStats
from mirosot_sim.physics.snapshot import Snapshot


@dataclass
class MatchResult:
    """What a match produced (the JSON of ``mirosot-sim run --json``)."""

    scenario: str
    seed: int
    score: dict[str, int]
    sim_time_s: float
    wall_time_s: float
    events: list[dict[str, Any]]
    expectations: list[dict[str, Any]]
    metrics: dict[str, Any]
    digest: str
    error: str | None = None

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    @property
    def passed(self) -> bool:
        return self.error is None and all(e["passed"] for e in self.expectations)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "seed": self.seed,
            "score": dict(self.score),
            "sim_time_s": round(self.sim_time_s, 6),
            "wall_time_s": round(self.wall_time_s, 4),
            "real_time_factor": round(self.real_time_factor, 2),
            "events": self.events,
            "expectations": self.expectations,
            "metrics": self.metrics,
            "digest": self.digest,
            "error": self.error,
        }


class MatchStats:
    """The figures of one match; ``dt_s``: a camera tick (s)."""

    def __init__(self, dt_s: float) -> None:
        self.dt_s = dt_s
        self.digest = hashlib.blake2b(digest_size=16)
        self.ticks = 0
        self.skid_time_s = 0.0  # robot-seconds with a wheel slipping faster than SKID_SLIP_MPS
        self.pilots = PilotStats()  # the pilots' plans and tracking, which they count

    def observe(self, snap: Snapshot) -> None:
        """One tick's snapshot."""
        d = self.digest
        d.update(snap.robot_pose.tobytes())
        d.update(snap.robot_velocity.tobytes())
        d.update(snap.ball_position.tobytes())
        d.update(snap.ball_velocity.tobytes())
        self.ticks += 1
        skid2 = SKID_SLIP_MPS * SKID_SLIP_MPS
        skidding = sum(  # robots with a wheel slipping faster than SKID_SLIP_MPS
            1
            for ll, lt, rl, rt in snap.wheel_slip.reshape(-1, 4).tolist()
            if ll * ll + lt * lt > skid2 or rl * rl + rt * rt > skid2
        )
        self.skid_time_s += self.dt_s * skidding

    def metrics(self, robot_collisions: int) -> dict[str, Any]:
        """The result's ``metrics`` (``robot_collisions``: the world's count)."""
        stats = self.pilots
        return {
            "planner_calls": stats.plans,
            "avoided_plans": stats.avoided,
            "mean_plan_time_ms": round(1e3 * stats.plan_wall_s / stats.plans, 4)
            if stats.plans
            else 0.0,
            "mean_tracking_error_m": round(stats.tracking_error_sum_m / stats.tracking_samples, 5)
            if stats.tracking_samples
            else 0.0,
            "wheel_skid_time_s": round(self.skid_time_s, 4),
            "robot_collisions": int(robot_collisions),
            "ticks": self.ticks,
        }
