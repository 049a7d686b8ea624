"""The position hold wired into a landing: built only for a marked deck, flies on the images and IMU alone."""

import math

import numpy as np
import pytest

from mjland.compose import build
from mjland.config import Config
from mjland.guidance.lateral import LateralGuidanceParams
from mjland.sim.scene import Scene
from mjland.sim.vehicle import InnerLoop
from mjland.types import LateralCommand

#: The scene's getters a vehicle has: its IMU (everything else of ``Scene.truth`` is truth).
IMU = ("body_rates", "accelerometer")


def _marked(hold=True, **run):
    return Config().with_overrides({
        "sensor": {"kind": "vision"}, "platform": {"marking": "aruco"},
        "guidance": {"position_hold": hold}, "run": {"seed": 3, **run},
    })  # fmt: skip


def test_built_only_for_a_marked_deck_with_the_vision_sensor_and_the_hold_on():
    cases = [
        (_marked(), True),
        (_marked(hold=False), False),
        (Config().with_overrides({"sensor": {"kind": "vision"}}), False),  # the unmarked deck
        (Config().with_overrides({"platform": {"marking": "aruco"}}), False),  # the synthetic sensor
    ]
    for cfg, built in cases:
        parts = build(cfg)
        try:
            assert (parts.guidance is not None) is built
            assert (getattr(parts.sensor, "pad_estimator", None) is not None) is built
        finally:
            parts.close()


def _fly(cfg, steps, guard=None):
    parts = build(cfg)
    try:
        ep = parts.episode()
        ep.reset()
        if guard is not None:
            guard(parts)
        n = 0
        while n < steps and ep.step():
            n += 1
        traj = {k: np.asarray(v) for k, v in ep.trajectory.as_dict().items() if k != "controller_time_s"}
        traj["vehicle_position"] = parts.scene.vehicle_position.copy()  # (the test's own read, after)
        return traj, parts.guidance
    finally:
        parts.close()


@pytest.mark.slow  # seconds of CPU: the full suite's, not the fast lane's
def test_it_flies_the_same_with_the_truth_getters_raising(monkeypatch):
    """Sensing the pad and guiding on it read no truth: the same flight with every truth getter raising."""
    cfg = _marked(max_time_s=3.0)
    ref, g_ref = _fly(cfg, 150)
    assert g_ref.commanded_steps > 50  # the hold flew: the check below checks something
    inside = [False]
    for name, value in list(vars(Scene).items()):
        if isinstance(value, property) and name not in IMU:
            def guarded(self, _get=value.fget, _name=name):
                if inside[0]:
                    raise AssertionError(f"read the truth: Scene.{_name}")
                return _get(self)
            monkeypatch.setattr(Scene, name, property(guarded))

    def guard(parts):
        g = parts.guidance
        for obj, meth in ((parts.sensor, "measure"), (g, "observe"), (g, "command")):
            orig = getattr(obj, meth)

            def wrapped(*a, _orig=orig):
                inside[0] = True
                try:
                    return _orig(*a)
                finally:
                    inside[0] = False
            setattr(obj, meth, wrapped)

    got, g = _fly(cfg, 150, guard)
    assert g.commanded_steps == g_ref.commanded_steps
    assert np.array_equal(g.last.position_m, g_ref.last.position_m)
    for k, v in ref.items():
        assert np.array_equal(v, got[k], equal_nan=True), k


def test_position_hold_off_flies_the_velocity_hold_as_on_an_unmarked_deck():
    """With the hold off no guidance is built, and the marked deck's landing differs from the hold's."""
    on, g_on = _fly(_marked(max_time_s=3.0), 150)
    off, g_off = _fly(_marked(hold=False, max_time_s=3.0), 150)
    assert g_off is None and g_on.commanded_steps > 0
    assert not np.array_equal(on["vehicle_position"], off["vehicle_position"])


def _loop(ki=0.1):
    from mjland.config import VehicleConfig
    from mjland.sim.vehicle import VehicleParams

    p = VehicleParams(mass_kg=1.3, gravity_mps2=9.81, inertia_kgm2=(0.01, 0.01, 0.02),
                      rotor_xy_m=((0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1)),
                      yaw_torque_per_n=(0.01, -0.01, 0.01, -0.01), thrust_max_n=13.0)  # fmt: skip
    return InnerLoop(p, VehicleConfig(lateral_hold_ki=ki))


def test_inner_loop_flies_the_lateral_command_instead_of_the_flow_hold():
    level, q, w = (1.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    a, b = _loop(), _loop()
    cmd = LateralCommand(math.radians(5.0), math.radians(-3.0), math.radians(2.0), math.radians(-1.0))
    ta = a.command(0.0, level, w, (0.3, -0.2), cmd)
    tb = b.command(0.0, level, w, None, cmd)
    assert ta == tb  # the ventral flow is not used with a lateral command
    c = _loop()
    assert c.command(0.0, q, w, (0.3, -0.2)) != ta  # ... and the flow hold's tilt is another
    assert a.hold_tilt(cmd) == pytest.approx((math.radians(5.0), math.radians(-3.0)))
    # The flow hold resumes from the command's trim (bumpless): its trim is the command's.
    assert a.trim_rad == pytest.approx((math.radians(2.0), math.radians(-1.0)))
    assert a.tilt_command(None) == pytest.approx((math.radians(2.0), math.radians(-1.0)))


def test_inner_loop_clips_the_lateral_command_and_levels_with_the_hold_off():
    from mjland.config import VehicleConfig

    a = _loop()
    lim = math.radians(a.config.max_tilt_deg)
    assert a.hold_tilt(LateralCommand(1.0, -1.0)) == pytest.approx((lim, -lim))
    off = _loop()
    off.config = VehicleConfig(lateral_hold=False)
    assert off.hold_tilt(LateralCommand(0.1, 0.1)) == (0.0, 0.0)


def test_the_old_path_is_unchanged_without_a_lateral_command():
    a, b = _loop(), _loop()
    for k in range(20):
        flow = (0.1 * math.sin(k), -0.05 * k)
        assert a.command(0.5, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), flow) == b.command(
            0.5, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), flow, None)


def test_the_coast_limit_is_the_configs():
    cfg = Config().with_overrides({"sensor": {"kind": "vision"}, "platform": {"marking": "aruco"},
                                   "guidance": {"position_hold": True, "pad_coast_max_s": 0.7}})  # fmt: skip
    parts = build(cfg)
    try:
        assert parts.guidance.params.coast_max_s == 0.7
    finally:
        parts.close()
    assert Config().guidance.pad_coast_max_s == LateralGuidanceParams().coast_max_s  # one default
