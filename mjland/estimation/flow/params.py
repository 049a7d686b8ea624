"""The keyframe front end's tuning (``FlowParams``) and its per-keyframe output (``KeyframeObservation``)."""

from __future__ import annotations

from dataclasses import dataclass

from mjland.config import VisionConfig


@dataclass(frozen=True)
class KeyframeObservation:
    """One keyframe's measurement in the newest frame: ``log_ratio = ln(h / h_key)``.

    ``age`` 0 marks the keyframe's own frame (a new keyframe: ``log_ratio`` 0), the
    instant a filter that references it must remember (``keyframe`` is its serial).
    """

    keyframe: int
    age: int
    log_ratio: float
    inliers: int = 0


@dataclass(frozen=True)
class FlowParams:
    """Tuning of the estimator; the defaults are the measured best (docs/vision.md).

    The four that a config sets (``sensor.vision.keyframe_max_frames``, ``feature_tiles``,
    ``slope_window``, ``slope_order``) take their defaults from ``VisionConfig``: defined once.
    """

    keyframe_max_frames: int = VisionConfig.keyframe_max_frames
    feature_tiles: int = VisionConfig.feature_tiles  # LK only: corners topped up per tile (matchers.py)
    handover_frames: int = 10
    keyframe_max_scale: float = 1.15
    keyframe_min_alive: float = 0.5
    slope_window: int = VisionConfig.slope_window
    slope_order: int = VisionConfig.slope_order
    min_inliers: int = 12
    min_inlier_fraction: float = 0.5
    max_residual_px: float = 1.0
    huber_px: float = 0.3
    ransac_px: float = 1.5
    fit_rotation: bool | None = None  # None: fit a residual rotation only without a gyro
    reanchor_after_failures: int = 3
    prewarp: bool = True  # track from the keyframe warped by the predicted motion (LK only)
    lk_pyramid_levels: int = 3
    black_level: float = 10.0
    overexposed_level: float = 250.0
    overexposed_fraction: float = 0.5
    min_contrast: float = 4.0
    # Fit the plane's normal too, one per keyframe (``normal_observations``; deck_normal.py).
    estimate_normal: bool = False

    def __post_init__(self):
        if self.keyframe_max_frames < 1:
            raise ValueError("FlowParams.keyframe_max_frames: must be >= 1")
        if not 0 <= self.handover_frames < self.keyframe_max_frames or (
            self.keyframe_max_frames == 1 and self.handover_frames
        ):
            raise ValueError("FlowParams.handover_frames: must be in [0, keyframe_max_frames)")
        if self.slope_order not in (1, 2):
            raise ValueError("FlowParams.slope_order: 1 (line) or 2 (parabola)")
        if self.slope_window < (2 if self.slope_order == 1 else 5):
            raise ValueError("FlowParams.slope_window: >= 2 for a line, >= 5 for a parabola")
        if not self.keyframe_max_scale > 1.0:
            raise ValueError("FlowParams.keyframe_max_scale: must be > 1")
        if self.feature_tiles < 1:
            raise ValueError("FlowParams.feature_tiles: must be >= 1")
        if self.min_inliers < 4:
            raise ValueError("FlowParams.min_inliers: must be >= 4")

