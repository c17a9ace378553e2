"""Lazy imports of the ``render`` extra (pygame-ce, PyAV) with a one-line message when missing.

Nothing else in the package imports pygame or av. Before pygame is imported the SDL video driver
is set to ``dummy`` when there is no display (so no window can ever open and no display is
needed) and pygame's start-up banner is silenced (``--json`` output stays one JSON object).
"""

from __future__ import annotations

import os
from types import ModuleType

from mirosot_sim.errors import InputError

INSTALL_HINT = "pip install 'mirosot-sim[render]'"


def missing_extra(package: str, key: str = "--video") -> InputError:
    """The one-line error for a missing package of the render extra."""
    return InputError(
        f"recording needs the render extra ({package} missing): {INSTALL_HINT}",
        source="<command line>",
        key=key,
    )


def has_display() -> bool:
    """Whether a window can open here (an X or Wayland display is named)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def pygame(key: str = "--video") -> ModuleType:
    """The ``pygame`` module (pygame-ce), its font module initialised, headless."""
    if not has_display():
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame as pg
    except ModuleNotFoundError as exc:
        raise missing_extra(exc.name or "pygame-ce", key) from None
    if not pg.font.get_init():
        pg.font.init()
    return pg


def av(key: str = "--video") -> ModuleType:
    """The ``av`` module (PyAV)."""
    try:
        import av as pyav
    except ModuleNotFoundError as exc:
        raise missing_extra(exc.name or "av", key) from None
    return pyav
