"""The composition root: ``build(config, ...)`` makes every part of one landing, and nothing else does.

``land()``, ``LandingEnv``, the campaigns (through ``land()``) and the benches build their
parts here. Each keyword, when given, is used instead of the part the config would build;
the rest are built from the config, in this order (a landing's random streams are drawn
in it: a new order would change every landing):

1. the controller's registry entry (``mjland.control.registry``; an unknown
   ``run.scheme`` is one line) and, where it needs one, the offline Koopman model;
2. the scene (``mjland.sim.scene.Scene``), reset to ``run.h0_m``, ``run.v0_mps`` (the
   start state's checks);
3. the static conformance checks of a given controller and estimator;
4. the sensor ``sensor.kind`` names, seeded with ``run.seed`` (around ``estimator`` for
   the vision sensor);
5. the controller (the oracle alone gets the truth, ``mjland.sim.truth.OracleView``);
6. the sensor-loss failsafe;
7. the lateral guidance (``[guidance]``): the pad-relative estimate, built only when the
   sensor measures the pad (a marked deck, the vision sensor, ``position_hold`` or
   ``timing`` on), with the position hold over the pad when ``position_hold`` is on;
8. the touchdown's timing (``guidance.timing``, ``mjland.guidance.timing``) on that estimate.

The recorder is never built from the config: the run folder's recording is ``land()``'s
(it needs the folder), so ``Parts.recorder`` is the given one or None. A part that fails
to build closes what was built before it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mjland.config import Config
from mjland.control.failsafe import Failsafe
from mjland.episode import Episode
from mjland.interfaces import Controller, FlowEstimator, HeightSensor, PadSensor, Recorder, Sensor


@dataclass(frozen=True)
class Parts:
    """One landing's built parts; ``episode()`` wires them into the loop."""

    config: Config
    scene: Any  # a mjland.sim.scene.Scene (or a stand-in with its getters)
    sensor: Sensor
    controller: Controller
    failsafe: Failsafe
    estimator: FlowEstimator | None = None  # the vision sensor's (given or shipped); None without one
    recorder: Recorder | None = None  # None: nothing records
    guidance: Any = None  # a mjland.guidance.lateral.LateralGuidance; None: the ventral-flow hold alone
    timing: Any = None  # a mjland.guidance.timing.DeckTiming; None: the controller descends at once

    def episode(self) -> Episode:
        """A ``mjland.episode.Episode`` over these parts."""
        return Episode(self.config, scene=self.scene, sensor=self.sensor, controller=self.controller,
                       failsafe=self.failsafe, recorder=self.recorder, guidance=self.guidance,
                       timing=self.timing)  # fmt: skip

    def close(self) -> None:
        """Free the sensor's and the scene's renderers (each idempotent)."""
        try:
            self.sensor.close()
        finally:
            self.scene.close()


def load_model(config: Config):
    """The offline Koopman model ``config.koopman`` names (``mjland.koopman.edmd.KoopmanModel``)."""
    from mjland.config import resolve_path
    from mjland.koopman.edmd import KoopmanModel

    return KoopmanModel.load(
        resolve_path(config.koopman.model_file),
        observables=config.koopman.observables,
        dt_s=config.scene.control_dt_s,
    )


def make_scene(config: Config, *, textures: bool | None = None):
    """The simulated world ``config`` describes (``textures``: as ``Scene``; None = iff the vision sensor)."""
    from mjland.sim.scene import Scene

    return Scene(config, textures=textures)


def build(
    config: Config | None = None,
    *,
    scene: Any = None,
    sensor: Sensor | None = None,
    controller: Controller | None = None,
    estimator: FlowEstimator | None = None,
    recorder: Recorder | None = None,
    model: Any = None,
    textures: bool | None = None,
) -> Parts:
    """The parts of one landing with ``config`` (module docstring: the order, what each keyword replaces).

    ``model``: the offline Koopman model, when the caller has loaded it already (else it is
    loaded here when the scheme needs it). ``textures``: for the scene built here (None:
    iff the vision sensor). ``estimator`` goes into the vision sensor built here: with
    ``sensor`` given it is refused. Raises on anything that cannot fly.
    """
    from mjland.conformance import check_controller, check_estimator
    from mjland.control.failsafe import make_failsafe
    from mjland.control.registry import controller_entry

    config = config or Config()
    if sensor is not None and estimator is not None:
        raise ValueError("build: an estimator goes into the sensor build() makes; a given sensor has its own")
    entry = None if controller is not None else controller_entry(config.run.scheme)
    if entry is not None and entry.needs_model and model is None:
        model = load_model(config)
    own_scene = scene is None
    if scene is None:
        scene = make_scene(config, textures=textures)
    built_sensor = None
    try:
        scene.reset(config.run.h0_m, config.run.v0_mps)  # the start state's checks
        if estimator is not None:
            check_estimator(estimator, dry_run=False)
        if controller is not None:
            check_controller(controller, dry_run=False)
        if sensor is None:
            from mjland.sensing.sensors import make_sensor

            sensor = built_sensor = make_sensor(config, scene, config.run.seed, estimator=estimator)
        if entry is not None:
            truth = None
            if entry.needs_truth:
                from mjland.sim.truth import OracleView

                truth = OracleView(scene)
            controller = entry.build(config, model=model, truth=truth)
        failsafe = make_failsafe(config, scene)
        guidance = make_guidance(config, sensor)
        timing = make_timing(config, scene, guidance)
        check_height_source(config, sensor)
    except BaseException:
        if built_sensor is not None:
            built_sensor.close()
        if own_scene:
            scene.close()
        raise
    assert controller is not None  # given, or built from its entry
    return Parts(config=config, scene=scene, sensor=sensor, controller=controller, failsafe=failsafe,
                 estimator=estimator if estimator is not None else _estimator_of(sensor),
                 recorder=recorder, guidance=guidance, timing=timing)  # fmt: skip


def make_guidance(config: Config, sensor: Sensor):
    """The pad-relative estimate (and position hold) of ``[guidance]``; None unless ``sensor`` sees the pad.

    Built when the position hold or the timing is on; its ``command()`` tilts only with the hold on.
    """
    g = config.guidance
    measures_pad = isinstance(sensor, PadSensor) and sensor.pad_estimator is not None
    if not (measures_pad and g.reads_pad(config.vehicle.lateral_hold)):
        return None
    import math

    from mjland.guidance.lateral import LateralGuidance, LateralGuidanceParams
    from mjland.guidance.position_hold import PositionHoldParams

    hold = PositionHoldParams(
        omega_rad_s=g.omega_rad_s, damping_ratio=g.damping_ratio, trim_time_s=g.trim_time_s,
        tilt_far_rad=math.radians(g.tilt_far_deg), tilt_near_rad=math.radians(g.tilt_near_deg),
        aim_camera=g.aim_camera,
    )
    params = LateralGuidanceParams(hold=hold, position_sigma_max_m=g.position_sigma_max_m,
                                   position_sigma_per_m=g.position_sigma_per_m,
                                   normal_min_side_px=g.normal_min_side_px,
                                   coast_max_s=g.pad_coast_max_s)  # fmt: skip
    return LateralGuidance(params, config.scene.control_dt_s,
                           hold_position=g.holds_position(config.vehicle.lateral_hold))


def make_timing(config: Config, scene: Any, guidance: Any):
    """The touchdown's timing ``guidance.timing`` names, on ``guidance``'s estimate; None for "none".

    Raises ``ConfigError`` when it is on but nothing measures the pad (a given sensor, or a
    user's flow estimator in the vision sensor): it would silently never hold.
    """
    g = config.guidance
    if g.timing == "none":
        return None
    from mjland.config import ConfigError

    if guidance is None:
        raise ConfigError(
            f"guidance.timing: {g.timing!r} needs the pad's pose, and this sensor measures none "
            "(only the shipped vision sensor with its own estimator does)"
        )
    from mjland.guidance.quiescence import QuiescenceLimits
    from mjland.guidance.timing import DeckTiming, TimingParams

    run = config.run
    # The descent ends at the terminal clearance of the feet: the camera is that far above them.
    camera_m = float(getattr(scene, "camera_above_feet_m", 0.0) or 0.0)
    touchdown_m = max(run.terminal_clearance_m + camera_m, 0.01)
    if g.timing_hold_height_m <= touchdown_m:
        raise ConfigError(
            f"guidance.timing_hold_height_m: must be above the descent's end (run.terminal_clearance_m "
            f"plus the camera's {camera_m:.3f} m above the feet: {touchdown_m:.3f} m), "
            f"got {g.timing_hold_height_m!r}"
        )
    params = TimingParams(
        hold_height_m=g.timing_hold_height_m, max_wait_s=g.timing_max_wait_s, x_ref=run.x_ref,
        touchdown_height_m=touchdown_m,
        limits=QuiescenceLimits(margin_sigmas=g.timing_margin_sigmas),
    )  # fmt: skip
    return DeckTiming(params, config.scene.control_dt_s)


def check_height_source(config: Config, sensor: Sensor) -> None:
    """``vehicle.lateral_hold_min_height_m`` > 0 needs a sensor's height estimate: ``ConfigError`` if none.

    Without one it would silently never act (the paper's synthetic sensor, a user's estimator).
    """
    if config.vehicle.lateral_hold_min_height_m <= 0.0:
        return
    if not (isinstance(sensor, HeightSensor) and sensor.height_estimate_m is not None):
        from mjland.config import ConfigError

        raise ConfigError(
            "vehicle.lateral_hold_min_height_m: > 0 needs the sensor's height estimate, and this sensor has "
            "none (the shipped vision sensor with its own flow filter has one); allowed here: 0"
        )


def _estimator_of(sensor: Sensor) -> FlowEstimator | None:
    from mjland.sensing.sensors import VisionSensor

    return sensor.estimator if isinstance(sensor, VisionSensor) else None


__all__ = ["Parts", "build", "check_height_source", "load_model", "make_guidance", "make_scene",
           "make_timing"]
