"""A recording played to the recorder, without simulating: ``mirosot-sim replay FILE --video``.

:class:`RecordedMatch` shows a :class:`~mirosot_sim.render.recording.Recording` at one tick as
the few things of a match that the :class:`~mirosot_sim.render.recorder.Recorder` reads (config,
snapshot, events so far, the referee's score, half and ends, the plans); :func:`record` feeds it
every tick, so a recording renders to the same kind of video as the match it was made from
(frames at the recorder's rate, the cards held, the restarts in words), less the control
polygons and velocities a recording does not keep.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

from mirosot_sim.config.schema import FieldConfig
from mirosot_sim.match.events import Event
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.render.recording import Recording

EVENT_EXTRA_KEYS = ("t", "kind", "team", "tick", "text")


def _event(d: dict[str, Any]) -> Event:
    detail = {k: v for k, v in d.items() if k not in EVENT_EXTRA_KEYS}
    return Event(float(d["t"]), d["kind"], d.get("team"), detail)


@dataclass
class _Clock:
    half_start_s: float


@dataclass
class _Referee:
    score: dict[str, int]
    half: int
    home_side: int
    clock: _Clock


class RecordedMatch:
    """The recording at tick ``k`` (``seek``) as the recorder reads a match."""

    def __init__(self, recording: Recording) -> None:
        self.recording = recording
        meta = recording.meta
        geometry = meta["field"]
        self.config = SimpleNamespace(
            field=FieldConfig(**meta["field_config"]),
            robot=SimpleNamespace(size_m=float(geometry["robot_size"])),
            ball=SimpleNamespace(diameter_m=2.0 * float(geometry["ball_radius"])),
            physics=SimpleNamespace(camera_rate_hz=recording.rate_hz),
        )
        self.scenario = SimpleNamespace(
            name=meta["scenario"],
            teams={t: SimpleNamespace(colour=c) for t, c in meta["colours"].items()},
        )
        self.duration_s = float(meta.get("duration_s", recording.ticks / recording.rate_hz))
        self._all = [(int(e["tick"]), _event(e)) for e in recording.events]
        self.k = 0
        self.events: list[Event] = []
        self.snapshot: Snapshot = recording.snapshot(0)
        self.referee = _Referee({}, 1, -1, _Clock(0.0))
        self.seek(0)

    def seek(self, k: int) -> Snapshot:
        self.k = k
        self.events = [e for tick, e in self._all if tick <= k]
        hud = self.recording.hud(k, 0.0)
        start = self.recording.t_s(k) - (hud.half_t_s or 0.0)
        self.referee = _Referee(dict(hud.score), hud.half, hud.home_side, _Clock(start))
        self.snapshot = self.recording.snapshot(k)
        return self.snapshot

    def overlays(self) -> list[PathOverlay]:
        return self.recording.overlays(self.k)


def record(recording: Recording, recorder: Any) -> None:
    """Every tick of ``recording`` through ``recorder`` (an observer), then its end."""
    match = RecordedMatch(recording)
    try:
        recorder.on_start(match)
        for k in range(1, recording.ticks):
            recorder.on_tick(match, match.seek(k))
    finally:
        recorder.close()
