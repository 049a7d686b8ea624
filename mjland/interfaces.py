"""The protocols the landing loop calls (paper Fig. 2): a user's object plugs in through them.

One control step of ``mjland.episode.Episode``::

    sensor.measure(scene) -> FlowMeasurement -> controller.step(measurement) -> u
    -> failsafe -> scene.step(u, ventral) -> recorder.log_step(StepRecord) -> end checks

- ``Controller``: ``reset()`` and ``step(measurement) -> u`` (m/s^2 over hover). That is
  all the loop needs. Two read-outs are optional: ``last`` (a ``StepInfo``: what the
  latest step did, logged in the trajectory) and ``report()`` (a ``ControllerReport``:
  the run's events and counters, for the metrics). Without ``last`` the trajectory
  logs ``x_predicted`` and ``prediction_error`` as NaN and ``adapted``/``solved`` as
  False; without ``report()`` the event metrics (``adaptation_events``,
  ``control_events``, ``events_avoided``, ``invalid_steps_skipped``, ``solver_faults``)
  are null: mjland does not guess what an unknown controller counts as an event. Each
  read-out is its own protocol (``StepInfoSource``, ``ReportSource``; both:
  ``ReportingController``): the episode asks which one a controller is, once.
- ``FlowEstimator``: ``reset()`` and ``update(frame, dt_s, gyro, accel) ->
  FlowMeasurement``, called every control step with MuJoCo's IMU, and with the
  camera's grayscale frame at the steps a frame is taken (``None`` between).
  The vision sensor wraps one; the shipped one is ``mjland.estimation.vision.VisionEstimator``.
- ``Sensor``: what the loop measures with (``mjland.sensing.sensors``: synthetic or vision).
- ``Recorder``: what the loop logs to (``mjland.recording.recorder``), one ``StepRecord`` a step.

What they exchange, ``FlowMeasurement`` and ``StepRecord``, is in ``mjland.types``.

``mjland.conformance.check_controller`` / ``check_estimator`` say in one line what an
object lacks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

from mjland.types import FlowMeasurement, LateralCommand, PadObservation, StepRecord


@runtime_checkable
class Controller(Protocol):
    """An outer-loop controller: the flow measurement in, vertical acceleration command out.

    ``step`` gets the sensor's ``FlowMeasurement``: a measurement with ``valid = False``
    carries a held or stale value, which a controller must not take for fresh data.
    """

    def reset(self) -> None:
        """Start a new landing (called before the first step)."""

    def step(self, measurement: FlowMeasurement) -> float:
        """One control step: the command ``u`` (m/s^2, relative to hover, + up)."""
        ...


class StepInfo(NamedTuple):
    """What one controller step did and saw (the optional ``Controller.last``; a tuple: cheap)."""

    adapted: bool  # an adaptation update was applied at this step
    solved: bool  # an optimisation was solved successfully at this step
    fault: bool  # a solve was attempted and failed (fallback input used)
    x_predicted: float  # the controller's one-step prediction of this measurement (1/s); NaN if none
    prediction_error: float  # measured minus predicted (1/s); NaN if none
    tracking_error: float  # x_k - x_ref (1/s); NaN for an invalid measurement
    eps: float  # the control trigger's eps_k; NaN if not evaluated


@dataclass(frozen=True)
class ControllerReport:
    """What a controller says of its run (the optional ``Controller.report()``), for the metrics.

    Step indices count calls of ``step`` since ``reset`` (0 = first). ``adapts`` says
    whether adaptation events exist at all: a scheme without adaptation (ETC, a PID)
    has potential control events only, so ``events_avoided`` counts those alone.
    ``extra`` holds more metrics.json keys (e.g. the schemes' Theorem 1 report).
    """

    adapts: bool
    adaptation_steps: Sequence[int] = ()
    control_steps: Sequence[int] = ()
    skipped_steps: Sequence[int] = ()
    solver_faults: int | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class StepInfoSource(Protocol):
    """The optional read-out ``last``: what the controller's latest step did (None before one)."""

    last: StepInfo | None


@runtime_checkable
class ReportSource(Protocol):
    """The optional read-out ``report()``: the run's events and counters, for the metrics."""

    def report(self) -> ControllerReport:
        """The run's events and counters so far."""
        ...


@runtime_checkable
class ReportingController(Controller, StepInfoSource, ReportSource, Protocol):
    """A controller with both optional read-outs (the paper's schemes are)."""


@runtime_checkable
class FlowEstimator(Protocol):
    """Camera frames and MuJoCo's IMU in, the optic-flow measurement out.

    ``update`` is called once per control step, in time order: ``frame`` is the
    grayscale image (uint8, H x W) taken at this step, or None at a step without one;
    ``dt_s`` the time since the previous call (0 at the first); ``gyro`` the body
    rates (rad/s, body axes) and ``accel`` the specific force (m/s^2, body axes, +g up
    at rest), each None when the sample is missing. Return ``valid = False`` when the
    estimate cannot be trusted (``reason`` says why): the controller skips it.
    """

    def reset(self) -> None:
        """Forget everything (a new landing)."""

    def update(
        self,
        frame: np.ndarray | None,
        dt_s: float,
        gyro: np.ndarray | None,
        accel: np.ndarray | None,
    ) -> FlowMeasurement:
        """The estimate now."""
        ...


@runtime_checkable
class SensedScene(Protocol):
    """What a sensor reads of the world at the current instant: truth, IMU, the state a camera renders.

    ``mjland.sim.scene.Scene`` and ``mjland.bench.fixtures.posed_scene.PosedScene`` offer it.
    """

    @property
    def data(self) -> Any:
        """The ``mujoco.MjData`` a camera renders."""

    @property
    def time_s(self) -> float:
        """Simulation time (s)."""
        ...

    @property
    def height_m(self) -> float:
        """The camera's height above the deck (m)."""
        ...

    @property
    def true_flow(self) -> float:
        """The true divergence ``x = hdot / h`` (1/s)."""
        ...

    @property
    def true_ventral_flow(self) -> tuple[float, float]:
        """The true ventral flows (1/s)."""
        ...

    @property
    def body_rates(self) -> np.ndarray:
        """The gyro (rad/s, body axes)."""
        ...

    @property
    def accelerometer(self) -> np.ndarray:
        """The accelerometer (m/s^2, body axes, +g up at rest)."""
        ...


@runtime_checkable
class Sensor(Protocol):
    """Measures optic flow from the scene; the controller never knows which sensor it has.

    ``last_frame`` is the camera frame of the latest measurement (None without a
    camera, or between frames): the recorder draws it. ``invalid_frames`` counts frames
    that gave no valid estimate (None without a camera).
    """

    last_frame: np.ndarray | None
    invalid_frames: int | None

    def reset(self) -> None:
        """Start a new landing."""

    def measure(self, scene: SensedScene) -> FlowMeasurement:
        """The measurement at the scene's current instant."""
        ...

    def close(self) -> None:
        """Free what the sensor holds (a renderer); idempotent."""


@runtime_checkable
class ReseedableSensor(Sensor, Protocol):
    """A sensor whose random stream can start afresh (the environment reseeds it at every reset)."""

    def reseed(self, seed: int) -> None:
        """Draw from now on as a new sensor built with ``seed`` would."""


@runtime_checkable
class FrameDroppingSensor(Sensor, Protocol):
    """A sensor whose camera may drop frames (``[camera]``'s imperfections); metrics.json counts them."""

    @property
    def dropped_frames(self) -> int | None:
        """Frames the camera dropped so far (None: no camera imperfections on)."""


@runtime_checkable
class PadSensor(Sensor, Protocol):
    """A sensor that measures the landing pad's pose (the vision sensor on a marked deck).

    ``pad_estimator`` is None where it measures none (an unmarked deck, a user's estimator);
    ``pad_observation`` is the latest step's ``PadObservation`` (None before the first).
    """

    pad_estimator: Any
    pad_observation: PadObservation | None


@runtime_checkable
class HeightSensor(Sensor, Protocol):
    """A sensor that estimates the camera's height above the deck (the vision sensor's flow filter).

    ``height_estimate_m`` is None where it has none (a user's estimator, a filter-less flow source).
    """

    @property
    def height_estimate_m(self) -> float | None:
        """The camera's estimated height above the deck (m), or None."""
        ...


@dataclass(frozen=True)
class SceneLayout:
    """What the recording draws of the model (``mjland.sim.scene.Scene.layout`` reads it from the MJCF).

    Rotor centres in body axes (m), the rotor radius (m), the deck box's half extents (m);
    the deck is drawn with its top face at the deck surface height.
    """

    rotor_xy_m: tuple[tuple[float, float], ...]
    rotor_radius_m: float
    deck_half_extents_m: tuple[float, float, float]


@runtime_checkable
class Recorder(Protocol):
    """Writes a run's recording; ``close`` must leave a valid file."""

    def log_step(self, rec: StepRecord) -> None:
        """One control step."""

    def log_event(self, t_s: float, text: str, *, level: str = "INFO") -> None:
        """A line on the event log at ``t_s``."""

    def log_summary(self, metrics: Mapping[str, Any]) -> None:
        """The run's final metrics."""

    def close(self) -> None:
        """Finish the recording (idempotent)."""


@runtime_checkable
class SceneView(SensedScene, Protocol):
    """What the episode (with the settling hover it flies) reads of a scene, beyond what a sensor reads.

    ``mjland.sim.scene.Scene`` is one; the getters are its truth's (``Scene.truth``).
    ``model`` is the MjModel a camera renders.
    """

    model: Any
    inner_loop: Any  # the settling hover sets its gains (mjland.control.preroll)

    def reset(self, h0_m: float, v0_mps: float, t0_s: float = 0.0) -> None:
        """The start: camera height h0 over the deck, hdot = v0, the clock at ``t0_s``."""

    def restart(self, h0_m: float, v0_mps: float) -> None:
        """The landing's start at t = 0 after the settling hover, the vehicle's settled state kept."""

    def step(self, u_mps2: float, ventral_flow: tuple[float, float] | None = None,
             lateral: LateralCommand | None = None) -> None:
        """One control period with command ``u`` (m/s^2 over hover); ``lateral``: guidance's tilts."""

    @property
    def height_rate_mps(self) -> float:
        """hdot: rate of h (m/s, + up)."""
    @property
    def gear_clearance_m(self) -> float:
        """Lowest foot point above the deck surface (m)."""
    @property
    def vehicle_z_m(self) -> float:
        """World z of the camera (m)."""
    @property
    def deck_height_m(self) -> float:
        """World z of the deck surface (m)."""
    @property
    def ground_effect_factor(self) -> float:
        """Mean zeta of the four rotors."""
    @property
    def heave_tracking_error_m(self) -> float:
        """Deck surface height minus its profile's (m)."""
    @property
    def vehicle_position(self) -> np.ndarray:
        """World position of the camera (3,)."""
    @property
    def vehicle_quat(self) -> np.ndarray:
        """Vehicle attitude (w, x, y, z) (4,)."""
    @property
    def deck_position(self) -> np.ndarray:
        """World position of the deck body (3,)."""
    @property
    def deck_quat(self) -> np.ndarray:
        """Deck attitude (w, x, y, z) (4,)."""
    @property
    def vertical_specific_force_mps2(self) -> float:
        """The IMU's specific force along the world's vertical (m/s^2)."""
    @property
    def outcome(self) -> str | None:
        """None while flying; how the run ended."""
    @property
    def fault_reason(self) -> str | None:
        """Why the run ended in a fault."""
    @property
    def touchdown_speed_mps(self) -> float | None:
        """Closing speed at first foot-deck contact (m/s)."""
    @property
    def deck_contact(self) -> dict | None:
        """The deck-relative touchdown figures (None before contact)."""


__all__ = [
    "Controller",
    "ControllerReport",
    "FlowEstimator",
    "FrameDroppingSensor",
    "HeightSensor",
    "PadSensor",
    "Recorder",
    "ReportSource",
    "ReportingController",
    "ReseedableSensor",
    "SceneLayout",
    "SceneView",
    "SensedScene",
    "Sensor",
    "StepInfo",
    "StepInfoSource",
]
