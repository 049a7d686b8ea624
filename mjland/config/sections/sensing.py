"""The sensor's sections: ``[sensor]`` and the vision sensor's ``[sensor.vision]``.

How a section declares and checks its keys: ``mjland.config.sections``.
"""

from __future__ import annotations

from dataclasses import dataclass

from mjland.config.checks import NOMINAL, resolve_nominal
from mjland.config.choices import DECK_NORMALS, FLOW_ESTIMATORS, FLOW_METHODS, SENSORS
from mjland.config.keys import Choice, Flag, Int, NominalOr, Real, check_keys, key, section
from mjland.config.limits import IMAGE_MAX_H, IMAGE_MAX_W


@dataclass(frozen=True)
class VisionConfig:
    """The camera sensor: image size, frame rate, estimator (``sensor.kind = "vision"``; docs/vision.md)."""

    width: int = key(160, Int(16, IMAGE_MAX_W), "the camera image's width (px)")
    height: int = key(120, Int(16, IMAGE_MAX_H), "the camera image's height (px)")
    frame_divisor: int = key(1, Int(1, 100), "a frame every this many control steps")
    # "inertial" is current between frames; "image" a smoother (docs/vision.md).
    estimator: str = key(
        "inertial", Choice(FLOW_ESTIMATORS),
        "inertial: the log-height track fused with the accelerometer; image: the track's parabola slope",
    )  # fmt: skip
    method: str = key("lk_keyframe", Choice(FLOW_METHODS), "the image front end's correspondence method")
    keyframe_max_frames: int = key(40, Int(11, 10_000), "the most frames a keyframe is kept")
    # A marking's strong corners set one threshold for the frame above a weak deck's (docs/vision.md).
    feature_tiles: int = key(
        4, Int(1, 16), "the keyframe's corners topped up per tile of an N x N grid (1: none)"
    )
    slope_window: int = key(40, Int(5, 10_000), "frames in the image estimator's slope fit")
    slope_order: int = key(2, Choice((1, 2), "1: a line, 2: a parabola"), "the order of the slope fit")
    deck_normal: str = key(
        "gravity", Choice(DECK_NORMALS),
        "the deck normal: gravity (world down, a deck that only heaves) or homography (a rolling deck)",
    )  # fmt: skip
    # The inertial filter's consistency check (docs/guidance.md): off, it only marks the estimate.
    # On by default since the drag feed-forward: at sea it no longer costs landings and it turns
    # an estimate sliding across the deck into a failsafe climb instead of an impact.
    consistency_gate: bool = key(
        True, Flag(),
        "an inertial-filter estimate the accelerometer contradicts is reported invalid (the failsafe acts)",
    )  # fmt: skip
    # A filter sure of a flow the frames keep contradicting gates them all out and coasts (docs/vision.md).
    flow_release_after: int = key(
        0, Int(0, 1000),
        "after this many frames in a row gated out, the inertial filter forgets its flow estimate; 0: never",
    )  # fmt: skip
    # A camera's timestamps give the estimator its latency: it runs that far behind on the IMU.
    latency_compensation_s: float | str = key(
        NOMINAL, NominalOr(0.0, 0.5),
        "the frame latency the estimator compensates (s); nominal: [camera] latency_s",
    )  # fmt: skip

    def __post_init__(self):
        check_keys(self, "sensor.vision")

    def latency_s(self, camera_latency_s: float) -> float:
        """The latency the estimator compensates, given the camera's own (``[camera] latency_s``)."""
        return resolve_nominal(self.latency_compensation_s, camera_latency_s)

@dataclass(frozen=True)
class SensorConfig:
    """Which optic-flow sensor: the synthetic one's noise, or the camera's ``[sensor.vision]``."""

    kind: str = key(
        "synthetic", Choice(SENSORS), "the flow sensor: synthetic (true flow plus noise) or vision (camera)"
    )
    # -20 dB: noise ten times the signal; 120 dB: a millionth of it (noise-free for all uses).
    snr_db: float = key(35.0, Real(-20.0, 120.0), "the synthetic sensor's signal-to-noise ratio (dB)")
    vision: VisionConfig = section(VisionConfig, "the camera sensor (sensor.kind = 'vision')")

    def __post_init__(self):
        check_keys(self, "sensor")


__all__ = ["SensorConfig", "VisionConfig"]
