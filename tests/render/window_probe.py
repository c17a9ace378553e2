"""Drives the live window under a display (run as a script by test_window.py): key presses and
a drag posted as pygame events, then what came of them, as one JSON object on stdout."""

from __future__ import annotations

import json
import sys

from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.render.options import RenderOptions
from mirosot_sim.render.renderer import team_colours
from mirosot_sim.render.sources import LiveSource
from mirosot_sim.render.window import Window


def main(scenario_path: str, shot: str, ticks: int) -> None:
    scenario = load_scenario(scenario_path)
    source = LiveSource(lambda seed: Match(scenario, seed=seed, duration_s=5.0))
    window = Window(source, RenderOptions(overlays=frozenset({"hud"})), paused=True)
    pg = window.pg
    out: dict[str, object] = {"driver": pg.display.get_driver()}

    def press(key: int, mod: int = 0) -> None:
        pg.event.post(pg.event.Event(pg.KEYDOWN, key=key, mod=mod, unicode=""))
        window.handle_events()
        window.advance()

    ticks_of = lambda: source.match.result().metrics["ticks"]  # noqa: E731
    out["start"] = ticks_of()
    for _ in range(ticks):
        press(pg.K_RIGHT)
    out["after_right"] = ticks_of()
    press(pg.K_RIGHT, pg.KMOD_SHIFT)
    out["after_shift_right"] = ticks_of()
    for _ in range(5):  # paused: the loop plays nothing
        window.advance()
    out["after_waiting_paused"] = ticks_of()
    window.draw()
    window.save_png(shot)
    snap = source.snapshot()
    view = window.renderer.view
    out["robots"] = [
        [rid, *view.to_px((float(x), float(y))).tolist(), theta]
        for rid, (x, y, theta) in zip(snap.robot_ids, snap.robot_pose.tolist(), strict=True)
    ]
    out["colours"] = team_colours()
    # drag the ball while paused, then one tick: it is where it was dropped
    bx, by = (float(v) for v in snap.ball_position)
    start = view.to_px((bx, by)).tolist()
    drop = view.to_px((bx - 0.2, by + 0.1)).tolist()
    for kind, pos in (
        (pg.MOUSEBUTTONDOWN, start),
        (pg.MOUSEMOTION, drop),
        (pg.MOUSEBUTTONUP, drop),
    ):
        extra = {"button": 1} if kind != pg.MOUSEMOTION else {"buttons": (1, 0, 0), "rel": (0, 0)}
        pg.event.post(pg.event.Event(kind, pos=tuple(round(p) for p in pos), **extra))
    window.handle_events()
    out["script_lines"] = window.script_lines
    press(pg.K_RIGHT)
    out["ball_after_drop"] = source.snapshot().ball_position.tolist()
    out["drop"] = list(view.to_field(*[round(p) for p in drop]))
    window.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
