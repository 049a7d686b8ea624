"""The optic-flow measurement every sensor returns (pure: no mujoco)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class FlowMeasurement:
    """One optic-flow measurement.

    ``divergence`` is the paper's output ``x = hdot / h`` (1/s, negative in descent).
    ``ventral_x`` / ``ventral_y`` are lateral velocity over height (1/s) in the
    camera frame (image +u / +v directions). ``valid`` is False when the estimate
    could not be trusted (``reason`` says why); sensors then return the last good
    value with ``valid=False``. ``points``/``vectors`` (N x 2, pixels) are optional,
    for drawing the tracked flow on the image.
    """

    divergence: float
    ventral_x: float = 0.0
    ventral_y: float = 0.0
    valid: bool = True
    reason: str = ""
    inliers: int = 0
    residual: float = 0.0
    points: np.ndarray | None = field(default=None, repr=False, compare=False)
    vectors: np.ndarray | None = field(default=None, repr=False, compare=False)
