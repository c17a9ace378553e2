"""Frames of an env's match: the renderer's picture of the truth (robots, ball, the plans being
followed, the heads-up strip) as an (H, W, 3) uint8 array, or shown in a window (``human``, only
where a display exists). Needs the ``render`` extra (pygame-ce), imported on first use.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from mirosot_sim.envs.session import Session

RENDER_MODES = ("rgb_array", "human")


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def render_modes() -> list[str]:
    """The render modes this machine offers: ``human`` only where a display exists."""
    return ["rgb_array", "human"] if has_display() else ["rgb_array"]


def check_render_mode(mode: str | None) -> str | None:
    """``mode`` if it can be honoured here (ValueError otherwise)."""
    if mode is not None and mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be one of {', '.join(RENDER_MODES)}; got {mode!r}")
    if mode == "human" and not has_display():
        raise ValueError(
            "no display: use --video or --replay (render_mode='human' needs DISPLAY or "
            "WAYLAND_DISPLAY; render_mode='rgb_array' draws without one)"
        )
    return mode


class FrameRenderer:
    """Draws the session's current snapshot; in ``human`` mode also shows it in a window."""

    def __init__(
        self, session: Session, mode: str | None, width_px: int, fps: float = 60.0
    ) -> None:
        from mirosot_sim.render import Renderer, RenderOptions

        self.session = session
        self.mode = mode
        self.renderer = Renderer.from_config(session.config, RenderOptions(width_px=width_px))
        self.fps = fps
        self._window: Any = None
        self._clock: Any = None

    def render(self) -> npt.NDArray[np.uint8] | None:
        from mirosot_sim.render.recorder import hud_of

        match = self.session.match
        if match is None:
            raise RuntimeError("call reset() before render()")
        snap = match.snapshot
        surface = self.renderer.draw(snap, overlays=match.overlays(), hud=hud_of(match, snap))
        if self.mode == "human":
            self._show(surface)
            return None
        return self.renderer.rgb(surface)

    def _show(self, surface: Any) -> None:
        pg = self.renderer.pg
        if self._window is None:
            pg.display.init()
            self._window = pg.display.set_mode(surface.get_size())
            pg.display.set_caption("mirosot-sim")
            self._clock = pg.time.Clock()
        pg.event.pump()
        self._window.blit(surface, (0, 0))
        pg.display.flip()
        self._clock.tick(self.fps)  # human mode plays at the frame rate

    def close(self) -> None:
        if self._window is not None:
            self.renderer.pg.display.quit()
            self._window = None
