"""What the live window shows: a match being played (:class:`LiveSource`, ``watch``) or a
recording played back (:class:`RecordedSource`, ``replay``), behind one interface
(:class:`~mirosot_sim.render.window.Source`).

A live source plays the match with ``Match.step`` (the same match ``run`` plays: same seed, same
result); its placements go on the match's timeline as script commands, so the printed
``script:`` lines reproduce them. Field frame, SI units; the script lines say degrees.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

from mirosot_sim.config.schema import FieldConfig
from mirosot_sim.field import Field
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.match.script import Place, PlaceRobot, ScriptCommand
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.render.options import RenderOptions
from mirosot_sim.render.recorder import NOTE_S, colour_names, hud_of
from mirosot_sim.render.recording import Recording
from mirosot_sim.render.renderer import Hud, Renderer, team_colours
from mirosot_sim.render.window import Source
from mirosot_sim.teams import BALL_ID

PROFILE_SAMPLES = 40
"""Points of a plan's speed profile in the robot's panel."""


def _short(command: Any) -> str:
    """A command in one short line: its kind and its fields (numbers to the centimetre)."""
    if not dataclasses.is_dataclass(command):
        return type(command).__name__
    parts = []
    for f in dataclasses.fields(command):
        value = getattr(command, f.name)
        parts.append(f"{f.name}={value:.2f}" if isinstance(value, float) else f"{f.name}={value}")
    return f"{type(command).__name__}({', '.join(parts)})"


def script_line(target: str, x: float, y: float, theta: float, t_s: float) -> str:
    """The scenario ``script:`` entry that places the ball or a robot at ``t_s``."""
    if target == BALL_ID:
        return f"  - {{t: {t_s:.4f}, ball: true, command: place, x: {x:.4f}, y: {y:.4f}}}"
    return (
        f"  - {{t: {t_s:.4f}, robot: {target}, command: place, x: {x:.4f}, y: {y:.4f}, "
        f"heading_deg: {math.degrees(theta):.2f}}}"
    )


class LiveSource(Source):
    """A match played tick by tick; ``make(seed)`` builds it (observers included)."""

    can_place = True

    def __init__(self, make: Callable[[int | None], Any], seed: int | None = None) -> None:
        self.make = make
        self.match = make(seed)
        self.rate_hz = float(self.match.config.physics.camera_rate_hz)
        self.robot_ids = tuple(self.match.robot_ids)
        self.failure: Exception | None = None

    def renderer(self, options: RenderOptions) -> Renderer:
        colours = team_colours(colour_names(self.match))
        return Renderer.from_config(self.match.config, options, colours)

    @property
    def t_s(self) -> float:
        return float(self.match.snapshot.t_s)

    @property
    def done(self) -> bool:
        return bool(self.match.done)

    def snapshot(self) -> Snapshot:
        snap: Snapshot = self.match.snapshot
        return snap

    def step(self) -> list[dict[str, Any]]:
        from mirosot_sim.strategy.faults import StrategyError

        try:
            out = self.match.step()
        except StrategyError as exc:
            self.failure = exc
            return []
        return [e.to_dict() for e in out.events]

    def overlays(self) -> list[PathOverlay]:
        return list(self.match.overlays())

    def hud(self) -> Hud:
        return hud_of(self.match, self.match.snapshot)

    def restart(self, seed: int | None) -> None:
        """Again with the same seed (None) or the next one (-1)."""
        old = self.match
        nxt = old.seed if seed is None else old.seed + 1 if seed == -1 else seed
        self.match = self.make(nxt)

    def robot_info(self, robot_id: str) -> tuple[list[str], list[float]]:
        pilot = self.match.pilots[robot_id]
        lines = [f"{robot_id}  (tick {pilot.tick})", f"command: {_short(pilot.command)}"]
        if robot_id in self.match.scripted:
            lines.append("  (from the scenario's script)")
        plan = pilot.plan
        profile: list[float] = []
        if plan is None:
            lines.append("plan: none")
        else:
            duration = float(plan.duration)
            tau = self.t_s - pilot.plan_t0
            lines.append(
                f"plan: {type(plan).__name__}, {duration:.2f} s, {tau:.2f} s in, "
                f"{len(plan.points)} points"
            )
            for i in range(PROFILE_SAMPLES):
                ref = plan.sample_point(duration * i / (PROFILE_SAMPLES - 1))
                profile.append(abs(float(ref.v)))
            lines.append(f"speed profile: up to {max(profile):.2f} m/s")
        lines.append(
            f"pilot: last v {pilot.last_v:.2f} m/s, omega {pilot.last_omega:.2f} rad/s, "
            f"waypoint {pilot.waypoint}"
        )
        return lines, profile

    def place(self, target: str, x: float, y: float, theta: float) -> str | None:
        """Put the placement on the timeline for the next tick, as a script command would."""
        match = self.match
        t = float(match.world.time_s)
        action: Any = Place(x, y) if target == BALL_ID else PlaceRobot(x, y, theta)
        match.timeline.add(ScriptCommand(t, target, action))
        detail: dict[str, Any] = {"source": "watch"}
        if target == BALL_ID:
            detail[BALL_ID] = [x, y]
        else:
            detail["robots"] = {target: [x, y, theta]}
        match.events.append(Event(t, EventKind.REPLACEMENT, None, detail))
        return script_line(target, x, y, theta, t)


class RecordedSource(Source):
    """A recording played back tick by tick (``mirosot-sim replay``)."""

    def __init__(self, recording: Recording) -> None:
        self.recording = recording
        self.rate_hz = recording.rate_hz
        self.robot_ids = recording.robot_ids
        self.k = 0

    def renderer(self, options: RenderOptions) -> Renderer:
        meta = self.recording.meta
        geometry = meta["field"]
        field_config = FieldConfig(**meta["field_config"])
        return Renderer(
            Field(field_config),
            float(geometry["robot_size"]),
            float(geometry["ball_radius"]),
            options,
            team_colours(meta["colours"]),
        )

    @property
    def t_s(self) -> float:
        return self.recording.t_s(self.k)

    @property
    def done(self) -> bool:
        return self.k >= self.recording.ticks - 1

    def snapshot(self) -> Snapshot:
        return self.recording.snapshot(self.k)

    def step(self) -> list[dict[str, Any]]:
        if self.done:
            return []
        self.k += 1
        return [e for e in self.recording.events if e["tick"] == self.k]

    def overlays(self) -> list[PathOverlay]:
        return self.recording.overlays(self.k)

    def hud(self) -> Hud:
        return self.recording.hud(self.k, NOTE_S)

    def restart(self, seed: int | None) -> None:
        self.k = 0

    def robot_info(self, robot_id: str) -> tuple[list[str], list[float]]:
        plans = [o for o in self.overlays() if o.robot_id == robot_id]
        lines = [robot_id, "recorded: the path, no command or pilot state"]
        if plans:
            lines.append(f"plan: {len(plans[0].path)} points")
        return lines, []
