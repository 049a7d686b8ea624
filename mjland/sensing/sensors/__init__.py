"""Optic-flow sensors behind one interface (``mjland.interfaces.Sensor``): ``measure(scene)``, ``reset()``.

Modules: ``synthetic`` (the paper's sensor and the SNR's arithmetic), ``vision`` (the camera's);
``make_sensor`` here builds the one ``sensor.kind`` names.

``SyntheticSensor``: the paper's sensor, true flow plus white Gaussian noise at an
SNR, ``sigma = rms(x_ref) / 10^(SNR/20)`` (docs/architecture.md, "The world"), seeded.
``VisionSensor``: renders camera ``down`` and runs a flow estimator
(``mjland.interfaces.FlowEstimator``; by default the vision estimator: gyro
derotation, attitude, the inertial flow filter) on the frames and MuJoCo's IMU; on a
bad frame it returns the estimator's best value with ``valid=False`` and counts the
frame. With ``[camera]`` imperfections on (``mjland.config.CameraConfig``) the frames
pass through ``mjland.sensing.camera_effects`` between the render and the estimator: a
dropped frame reaches the estimator as a missing one (``update(None, ...)``, counted in
``dropped_frames``), and ``latency_s`` delays the frame stream (a frame rendered at step k
reaches the estimator at step k + ceil(latency / control period)). The controller never
knows which one it has. Given the pad's layout (a marked deck: ``platform.marking``, with
the position hold or the touchdown's timing on), the vision sensor also measures the pad's
pose in every frame the estimator gets (``mjland.estimation.pad``) and publishes
``pad_observation`` each step: the pose and the specific force rotated to world axes by the
estimator's attitude.
"""

from __future__ import annotations

import numpy as np

from mjland.config import Config
from mjland.interfaces import FlowEstimator
from mjland.sensing.sensors.synthetic import INJECTED_LOSS, SyntheticSensor, noise_sigma, snr_db
from mjland.sensing.sensors.vision import DECK_GEOM, CameraScene, VisionSensor


def make_sensor(config: Config, scene: CameraScene, seed: int, *, estimator: FlowEstimator | None = None):
    """The sensor ``config.sensor.kind`` names, seeded with ``seed`` (synthetic noise).

    ``estimator``: a user's flow estimator for the camera (``sensor.kind = "vision"`` only).
    """
    s = config.sensor
    if estimator is not None and s.kind != "vision":
        from mjland.config import ConfigError

        raise ConfigError(
            f"sensor.kind: a flow estimator works on camera frames: use 'vision', got {s.kind!r}"
        )
    if s.kind == "synthetic":
        return SyntheticSensor(s.snr_db, abs(config.run.x_ref), np.random.default_rng(seed),
                               loss=config.sensor_loss)  # fmt: skip
    if s.kind == "vision":
        pad = None
        g = config.guidance
        if g.reads_pad(config.vehicle.lateral_hold):  # (nothing else reads it)
            from mjland.sim.deck_marking import marking_layout

            pad = marking_layout(config.platform.marking)
        return VisionSensor(
            scene, s, config.scene.control_dt_s, estimator=estimator, camera=config.camera, seed=seed,
            loss=config.sensor_loss, pad=pad, pad_frame_divisor=g.pad_frame_divisor,
            pad_min_side_px=g.pad_min_side_px,
        )
    raise ValueError(f"sensor.kind: got {s.kind!r}; allowed: 'vision', 'synthetic'")


__all__ = ["DECK_GEOM", "INJECTED_LOSS", "CameraScene", "SyntheticSensor", "VisionSensor", "make_sensor",
           "noise_sigma", "snr_db"]
