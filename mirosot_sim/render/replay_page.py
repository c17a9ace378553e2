"""The HTML replay of a recording: one self-contained page (no network, no other file) that
draws the match on a canvas at the camera rate, with play/pause, speed, a timeline of the
referee's events to jump to, overlays (planned paths, ball trail, ids, avoidance margins),
keyboard shortcuts and ``#t=SECONDS`` in the address to open it paused at a time.

The page is ``replay.html`` beside this module with the recording's JSON
(:meth:`~mirosot_sim.render.recording.Recording.to_json`) and the drawing colours of
:mod:`~mirosot_sim.render.style` put inline; ``mirosot-sim replay`` reads the recording back out
of it. Canvas scale: ``WIDTH_PX`` pixels across the field with its walls and goal pockets.
"""

from __future__ import annotations

import html
import json
from importlib import resources
from typing import TYPE_CHECKING, Any

from mirosot_sim.render import style
from mirosot_sim.render.captions import BANNER_KINDS, RESTART_KINDS
from mirosot_sim.render.options import DEFAULT_TRAIL_S

if TYPE_CHECKING:
    from mirosot_sim.render.recording import Recording

WIDTH_PX = 960
"""Canvas width (px)."""
HUD_PX = 30
"""Height (px) of the heads-up strip above the field."""


def page_style() -> dict[str, Any]:
    """The colours and sizes the page draws with (the video's, from the style module)."""
    from mirosot_sim.render.recorder import HOLD_S, NOTE_S

    return {
        "hud_px": HUD_PX,
        "background": style.BACKGROUND,
        "wall": style.WALL,
        "field": style.FIELD,
        "line": style.LINE,
        "goal_tint": style.GOAL_TINT,
        "team": style.TEAM,
        "colour_names": style.COLOUR_NAMES,
        "robot_front": style.ROBOT_FRONT,
        "robot_label": style.ROBOT_LABEL,
        "ball": style.BALL,
        "trail": style.TRAIL,
        "path": style.PATH,
        "margin": style.MARGIN,
        "hud_background": style.HUD_BACKGROUND,
        "hud_text": style.HUD_TEXT,
        "hud_note": style.HUD_NOTE,
        "banner_text": style.BANNER_TEXT,
        "trail_s": DEFAULT_TRAIL_S,
        "note_s": NOTE_S,
        "hold_s": HOLD_S,
        "restart_kinds": sorted(RESTART_KINDS),
        "banner_kinds": list(BANNER_KINDS),
    }


def _inline(text: str) -> str:
    """JSON safe inside a ``<script>`` element: every ``<`` escaped (JSON has it only in
    strings, where ``\\u003c`` reads back as ``<``)."""
    return text.replace("<", "\\u003c")


def replay_html(recording: Recording) -> str:
    """The replay page of ``recording``."""
    template = resources.files("mirosot_sim.render").joinpath("replay.html").read_text("utf-8")
    meta = recording.meta
    hx, hy = meta["field"]["extent"]
    height = HUD_PX + round(WIDTH_PX * hy / hx)
    height += height % 2
    score = (meta.get("result") or {}).get("score") or {}
    title = f"{meta['scenario']} (seed {meta['seed']})"
    if score:
        title += f": home {score.get('home', 0)} - {score.get('away', 0)} away"
    return (
        template.replace("__TITLE__", html.escape(title))
        .replace("__WIDTH__", str(WIDTH_PX))
        .replace("__HEIGHT__", str(height))
        .replace("__STYLE__", _inline(json.dumps(page_style(), separators=(",", ":"))))
        .replace("__DATA__", _inline(recording.to_json()))
    )
