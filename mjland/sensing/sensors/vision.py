"""The camera sensor: renders camera ``down``, runs a flow estimator on the frames and the IMU.

The whole story (camera effects, latency, the pad's pose): ``mjland.sensing.sensors``.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, Protocol, runtime_checkable

import numpy as np

from mjland.config import CameraConfig, SensorConfig, SensorLossConfig
from mjland.estimation.attitude import AttitudeParams
from mjland.estimation.flow import FlowParams
from mjland.estimation.flow_filter import FlowFilterParams
from mjland.estimation.modes import InertialFlow
from mjland.estimation.vision import VisionEstimator
from mjland.interfaces import FlowEstimator, SensedScene
from mjland.sensing.sensor_loss import LossWindow
from mjland.sim.deck_marking import PadLayout
from mjland.types import FlowMeasurement, PadObservation

#: The scene's deck box (models/platform.xml): the camera skips drawing the ground it hides.
DECK_GEOM = "deck"


@runtime_checkable
class CameraScene(Protocol):
    """What the vision sensor needs of a scene to build its camera: the model, and whether it has textures."""

    model: Any  # mujoco.MjModel
    textured: bool  # the model's image textures are loaded (without them the deck is blank)


class VisionSensor:
    """Camera ``down`` + a ``FlowEstimator``: IMU every control step, a frame every ``frame_divisor``.

    Reads only what a vehicle has: the rendered frame (``scene.data`` goes to the
    renderer, nothing else of it is read), MuJoCo's gyro (``scene.body_rates``) and
    accelerometer (``scene.accelerometer``); the attitude comes from these.
    ``estimator``: a user's ``FlowEstimator`` (default: a ``VisionEstimator`` built from
    ``config``); its frames are ``config.vision.width`` x ``.height``, with the intrinsics
    of ``self.camera.intrinsics``.
    """

    def __init__(
        self,
        scene: CameraScene,
        config: SensorConfig,
        control_dt_s: float,
        params: FlowParams | None = None,
        *,
        estimator: FlowEstimator | None = None,
        camera: CameraConfig | None = None,
        seed: int = 0,
        loss: SensorLossConfig | None = None,
        pad: PadLayout | None = None,
        pad_frame_divisor: int = 1,
        pad_min_side_px: float = 18.0,
    ):
        """``pad``: the pad's layout (its drawing), measured against every ``pad_frame_divisor`` frames.

        Markers of fewer than ``pad_min_side_px`` pixels are not used; ``pad`` None: no pad measured.
        """
        from mjland.sensing.camera import Camera
        from mjland.sensing.camera_effects import CameraEffects, CameraEffectsParams

        if not scene.textured:
            raise ValueError(
                "VisionSensor: the Scene was built without textures (Scene(config, textures=False), "
                "or a config whose sensor.kind is not 'vision'): the camera would see a blank deck"
            )
        self.config = config
        v = self.vision = config.vision  # the camera's image size, rate and estimator
        self.control_dt_s = float(control_dt_s)
        self.camera = Camera(scene.model, v.width, v.height, occluder=DECK_GEOM)
        p = params or FlowParams(
            keyframe_max_frames=v.keyframe_max_frames,
            feature_tiles=v.feature_tiles,
            slope_window=v.slope_window,
            slope_order=v.slope_order,
        )
        gravity = float(-scene.model.opt.gravity[2])  # a model constant, not the state
        latency = (camera or CameraConfig()).latency_s  # the camera's nominal delay, as its timestamps give
        release = FlowFilterParams(release_after=v.flow_release_after) if v.flow_release_after else None
        self.estimator: FlowEstimator = estimator or VisionEstimator.named(
            self.camera.intrinsics,
            self.camera.camera_from_body,
            estimator=v.estimator,
            method=v.method,
            flow_params=p,
            attitude_params=AttitudeParams(gravity_mps2=gravity),
            deck_normal=v.deck_normal,
            consistency_gate=v.consistency_gate,
            filter_params=release,
            latency_steps=math.ceil(v.latency_s(latency) / self.control_dt_s - 1e-9),
        )
        self.loss = LossWindow(loss or SensorLossConfig())  # an injected loss: black frames
        # The pad's pose needs the estimator's attitude to reach world axes: the shipped estimator's.
        self.pad_estimator = None
        if pad is not None and isinstance(self.estimator, VisionEstimator):
            from mjland.estimation.pad import PadPoseEstimator, PadPoseParams

            pad_params = PadPoseParams(min_side_px=float(pad_min_side_px))
            self.pad_estimator = PadPoseEstimator(pad, self.camera.intrinsics, pad_params)
            self._marker_side_m = {m.marker_id: m.size_m for m in pad.markers}
        self.pad_frame_divisor = int(pad_frame_divisor)
        # The camera's imperfections (None: off, the frames go to the estimator as rendered).
        self.camera_config = camera or CameraConfig()
        self.effects: CameraEffects | None = None
        self.latency_steps = 0
        if self.camera_config.enabled:
            # Its own stream, apart from anything else drawn from the run's seed.
            stream = int(np.random.SeedSequence([int(seed), 0xCA3E7A]).generate_state(1)[0])
            self.effects = CameraEffects(CameraEffectsParams.of(self.camera_config), stream)
            self.latency_steps = math.ceil(self.camera_config.latency_s / self.control_dt_s - 1e-9)
        self.reset()

    def reset(self) -> None:
        """Forget the estimator's keyframes, filter and attitude, and the counters."""
        self.estimator.reset()
        self._step = 0
        self.invalid_frames = 0
        self.frame_count = 0
        self.last_frame: np.ndarray | None = None
        self.last_reason = ""
        self._last = FlowMeasurement(0.0, valid=False, reason="no frame yet")
        self.pad_observation: PadObservation | None = None
        self.pad_frames = 0  # frames in which the pad's pose was measured
        self._frames_to_pad = 0  # frames the estimator gets before the next pad measurement
        self._pipeline: deque = deque()  # (step due at the estimator, frame) of frames in flight
        self.loss.reset()
        if self.effects is not None:
            self.effects.reset()

    @property
    def dropped_frames(self) -> int | None:
        """Frames the camera lost (``camera.drop_probability``); None with the camera's effects off."""
        return None if self.effects is None else self.effects.dropped

    def _next_step(self, scene: SensedScene) -> tuple[int, float, Any, Any]:
        """This step's index, its time step and the IMU's readings (None when they cannot be read)."""
        k = self._step
        self._step += 1
        gyro: np.ndarray | None
        accel: np.ndarray | None
        try:
            gyro, accel = scene.body_rates, scene.accelerometer
        except Exception:  # (a broken IMU read must not stop the loop)
            gyro = accel = None
        self._accel = accel
        return k, (self.control_dt_s if k > 0 else 0.0), gyro, accel

    @property
    def height_estimate_m(self) -> float | None:
        """The flow filter's estimate of the camera's height above the deck (m); None without the filter."""
        est = self.estimator
        flow = est.flow if isinstance(est, VisionEstimator) else None
        return flow.filter.height_m if isinstance(flow, InertialFlow) else None

    def measure(self, scene: SensedScene) -> FlowMeasurement:
        """Render every ``frame_divisor`` steps, then the estimator's update; never raises on a bad frame."""
        if self.pad_estimator is None:
            return self._measure(scene)
        self._pad_frame = None
        m = self._measure(scene)
        self.pad_observation = self._observe_pad()
        return m

    def _observe_pad(self) -> PadObservation:
        """This step's pad observation: the IMU's specific force and the frame's pad pose, in world axes."""
        est = self.estimator
        assert isinstance(est, VisionEstimator) and self.pad_estimator is not None
        world_from_body = est.attitude.rotation()
        accel = self._accel
        f_world = None if accel is None else world_from_body @ np.asarray(accel, dtype=float)
        frame = self._pad_frame
        if frame is None:
            return PadObservation(f_world)
        self._frames_to_pad -= 1
        if self._frames_to_pad > 0:
            return PadObservation(f_world)
        self._frames_to_pad = self.pad_frame_divisor
        try:
            pose = self.pad_estimator.estimate(frame)
        except Exception:  # (a failed fit is a frame without the pad, not the run's end)
            pose = None
        if pose is None:
            return PadObservation(f_world)
        self.pad_frames += 1
        world_from_camera = world_from_body @ est.camera_from_body.T
        t = np.asarray(pose.translation_m, dtype=float)
        side_m = max(self._marker_side_m[i] for i in pose.marker_ids)
        side_px = float(self.camera.intrinsics.matrix[0, 0] * side_m / max(float(t[2]), 1e-6))
        return PadObservation(f_world, np.asarray(pose.position_m, dtype=float), -(world_from_camera @ t),
                              -(world_from_camera @ pose.normal_camera), side_px)  # fmt: skip

    def _measure(self, scene: SensedScene) -> FlowMeasurement:
        if self.effects is not None:
            return self._measure_imperfect(scene)
        k, dt, gyro, accel = self._next_step(scene)
        if k % self.vision.frame_divisor != 0:
            self._last = self.estimator.update(None, dt, gyro, accel)
            return self._last
        self.frame_count += 1
        try:
            frame = self._render(scene)
        except Exception as exc:  # (any render failure is an invalid frame, not the run's end)
            h = self.estimator.update(None, dt, gyro, accel)
            return self._count_invalid(h, f"render failed: {type(exc).__name__}: {exc}")
        return self._estimate(frame, dt, gyro, accel)

    def _measure_imperfect(self, scene: SensedScene) -> FlowMeasurement:
        """``measure`` with the camera's effects: render, degrade, drop, delay, then the estimator."""
        assert self.effects is not None
        k, dt, gyro, accel = self._next_step(scene)
        failed = ""
        if k % self.vision.frame_divisor == 0:
            self.frame_count += 1
            try:
                rendered = self._render(scene)
            except Exception as exc:  # (any render failure is an invalid frame, not the run's end)
                failed = f"render failed: {type(exc).__name__}: {exc}"
            else:
                motion = self._image_motion(scene) if self.camera_config.blur_exposure_s > 0 else None
                out = self.effects.apply(rendered, k * self.control_dt_s, motion)
                if out is not None:
                    self._pipeline.append((k + self.latency_steps, out))
        frame = None
        if self._pipeline and self._pipeline[0][0] <= k:
            frame = self._pipeline.popleft()[1]
        if frame is None:
            h = self.estimator.update(None, dt, gyro, accel)
            if failed:
                return self._count_invalid(h, failed)
            self._last = h
            return h
        return self._estimate(frame, dt, gyro, accel)

    def _render(self, scene: SensedScene) -> np.ndarray:
        """The camera's frame; black while an injected loss is on (``[sensor_loss]``)."""
        frame = self.camera.render_gray(scene.data)
        if self.loss.on(scene):
            return np.zeros_like(frame)
        return frame

    def _estimate(self, frame, dt: float, gyro: Any, accel: Any) -> FlowMeasurement:
        """The estimator's update on a frame that reached it; an invalid result is counted."""
        self.last_frame = frame
        self._pad_frame = frame
        m = self.estimator.update(frame, dt, gyro, accel)
        self._last = m
        if not m.valid:
            self.invalid_frames += 1
            self.last_reason = m.reason
        return m

    def _image_motion(self, scene: SensedScene):
        """The image's motion during the exposure, for the blur: the world's truth, as the camera's physics.

        The blur is part of the simulated camera, not of what the estimator knows: it is
        read from the scene only when ``camera.blur_exposure_s`` > 0.
        """
        from mjland.sensing.camera_effects import image_velocity_at_centre

        rate = self.camera.gyro_in_camera(scene.body_rates)
        k = self.camera.intrinsics
        return image_velocity_at_centre(scene.true_ventral_flow, scene.true_flow, rate, k)

    def _count_invalid(self, h: FlowMeasurement, reason: str) -> FlowMeasurement:
        self.invalid_frames += 1
        self.last_reason = reason
        self._last = FlowMeasurement(
            h.divergence, h.ventral_x, h.ventral_y, valid=False, reason=reason
        )
        return self._last

    @property
    def flow_points(self) -> np.ndarray | None:
        """Pixel positions of the last frame's inlier tracks (N x 2), for drawing."""
        return self._last.points

    @property
    def flow_vectors(self) -> np.ndarray | None:
        """Their displacements from the keyframe (N x 2, pixels)."""
        return self._last.vectors

    def close(self) -> None:
        """Free the camera's GL context."""
        self.camera.close()

    def __enter__(self) -> VisionSensor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


__all__ = ["DECK_GEOM", "CameraScene", "VisionSensor"]
