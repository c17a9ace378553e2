"""Stand-in for the vision batches (``CameraBatch``, ``EstimatorBatch``, docs/design.md "Many
matches in one process"): the names and signatures the match batch codes against, each call a
loop over the single cameras and estimators. The vision owner's batched implementation
replaces this file.

``active`` (one bool a slot, ``None``: all) leaves an inactive slot untouched (no random draw).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np

from mirosot_sim.config.schema import VisionConfig
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.vision.camera import Camera, Detections
from mirosot_sim.vision.estimate import Estimate
from mirosot_sim.vision.estimator import Estimator


class CameraBatch:
    """Stand-in: ``size`` cameras, each observing its slot's snapshot in turn."""

    def __init__(self, config: VisionConfig, size: int) -> None:
        self.config = config
        self.size = size
        self.cameras: list[Camera] = []  # filled by renew, slot by slot

    def renew(self, b: int, rng: np.random.Generator) -> Camera:
        """A fresh camera in slot ``b`` drawing from ``rng`` (``Camera(config, rng)`` new)."""
        camera = Camera(self.config, rng)
        if b < len(self.cameras):
            self.cameras[b] = camera
        else:
            self.cameras.append(camera)
        return camera

    def observe(
        self, snapshots: Sequence[Snapshot | None], active: Sequence[bool] | None = None
    ) -> list[Detections | None]:
        """Each active slot's ``Camera.observe`` of its snapshot; ``None`` if inactive."""
        if active is None:  # every slot: each has its snapshot
            return list(map(Camera.observe, self.cameras, cast("list[Snapshot]", snapshots)))
        return [
            camera.observe(snap) if on and snap is not None else None
            for camera, snap, on in zip(self.cameras, snapshots, active, strict=True)
        ]


class EstimatorBatch:
    """Stand-in: ``size`` estimators of ``robot_ids``' rows, each updated in turn."""

    def __init__(
        self, config: VisionConfig, dt_s: float, robot_ids: Sequence[str], size: int
    ) -> None:
        self.config = config
        self.dt_s = dt_s
        self.robot_ids = tuple(robot_ids)
        self.size = size
        self.estimators: list[Estimator] = []  # filled by renew, slot by slot

    def renew(self, b: int) -> Estimator:
        """A fresh estimator in slot ``b`` (``Estimator(config, dt_s, robot_ids=...)`` new)."""
        estimator = Estimator(self.config, self.dt_s, robot_ids=self.robot_ids)
        if b < len(self.estimators):
            self.estimators[b] = estimator
        else:
            self.estimators.append(estimator)
        return estimator

    def update(
        self, detections: Sequence[Detections | None], active: Sequence[bool] | None = None
    ) -> list[Estimate | None]:
        """Each active slot's ``Estimator.update`` with its detections; ``None`` if inactive."""
        if active is None:  # every slot: each has its detections
            return list(
                map(Estimator.update, self.estimators, cast("list[Detections]", detections))
            )
        return [
            estimator.update(det) if on and det is not None else None
            for estimator, det, on in zip(self.estimators, detections, active, strict=True)
        ]
