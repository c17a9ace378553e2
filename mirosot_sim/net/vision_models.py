"""What the frames of ``serve`` show (``--vision-model``), named without importing protobuf.

- ``exact`` (the default): FIRASim's frame with its noise and vanishing off, the exact state of
  the last physics step, every robot and the ball in every frame;
- ``camera``: the config's camera model (noise, latency, dropouts), velocities from the match's
  filtered estimate.
"""

from __future__ import annotations

EXACT = "exact"
CAMERA = "camera"
VISION_MODELS = (EXACT, CAMERA)
