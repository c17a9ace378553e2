"""Rendering of matches: pygame-ce drawing on an offscreen Surface, frame sinks (an H.264 MP4
through PyAV, numbered PNGs) and the recording observer of ``mirosot-sim run --video``; the
recordings and HTML replays of ``run --replay`` (:mod:`.recording`, :mod:`.replay_page`); the
live window of ``watch`` and ``replay`` (:mod:`.window`, :mod:`.sources`).

Needs the ``render`` extra (``pip install 'mirosot-sim[render]'``); pygame and av are imported
lazily by :mod:`mirosot_sim.render.backend` on first use, so importing this package needs
neither. Only the live window opens a window and needs a display; everything else draws
offscreen (without a display the SDL video driver is set to ``dummy``).

Units: the field frame in metres (origin at the centre spot, x to the right towards the goal at
+x, y up on the screen), drawn at a configurable scale in pixels per metre
(:class:`~mirosot_sim.render.options.RenderOptions`); frame k of a recording shows simulated
time k / fps.
"""

from mirosot_sim.render.options import OVERLAYS, RenderOptions, parse_overlays
from mirosot_sim.render.recorder import Recorder, recorder_from_args
from mirosot_sim.render.renderer import Hud, Renderer, to_rgb
from mirosot_sim.render.sinks import Mp4Sink, PngSink
from mirosot_sim.render.view import FieldView

__all__ = [
    "OVERLAYS",
    "FieldView",
    "Hud",
    "Mp4Sink",
    "PngSink",
    "Recorder",
    "RenderOptions",
    "Renderer",
    "parse_overlays",
    "recorder_from_args",
    "to_rgb",
]
