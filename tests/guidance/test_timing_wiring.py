"""The touchdown's timing wired into a landing: built from [guidance], applied before the failsafe."""

import pytest

from mjland.compose import build
from mjland.config import Config, ConfigError
from mjland.episode import Episode
from mjland.guidance.timing import APPROACH, DeckTiming


def _marked(**guidance):
    return Config().with_overrides({
        "sensor": {"kind": "vision"}, "platform": {"marking": "aruco"}, "run": {"seed": 3},
        "guidance": guidance,
    })  # fmt: skip


def test_timing_builds_the_deck_relative_estimate_without_the_position_hold():
    parts = build(_marked(timing="quiescent"))
    try:
        assert isinstance(parts.timing, DeckTiming) and parts.timing.state == APPROACH
        assert parts.guidance is not None and not parts.guidance.hold_position  # estimate only: no tilts
        assert parts.sensor.pad_estimator is not None
        p = parts.timing.params
        assert p.hold_height_m == 1.5 and p.max_wait_s == 30.0 and p.x_ref == parts.config.run.x_ref
        assert p.touchdown_height_m == pytest.approx(0.05 + parts.scene.camera_above_feet_m)
        ep = parts.episode()
        assert ep.timing is parts.timing
        # The hold's wait comes on top of the flight's time limit: 40 s + 30 s at 100 Hz.
        assert ep.max_steps == 7000 and ep.trajectory.capacity == 7000
        ep.reset()
        for _ in range(20):
            assert ep.step()
        assert parts.guidance.steps == 20 and parts.guidance.commanded_steps == 0
    finally:
        parts.close()


def test_timing_off_builds_nothing_new():
    parts = build(_marked(position_hold=True))
    try:
        assert parts.timing is None and parts.guidance.hold_position
        assert parts.episode().max_steps == 4000  # run.max_time_s alone
    finally:
        parts.close()
    parts = build(_marked())
    try:
        assert parts.timing is None and parts.guidance is None
    finally:
        parts.close()


def test_a_hold_height_below_the_descent_end_is_refused_naming_the_key():
    cfg = _marked(timing="quiescent", timing_hold_height_m=0.5)
    cfg = cfg.with_overrides({"run": {"terminal_clearance_m": 0.6}})
    with pytest.raises(ConfigError, match="guidance.timing_hold_height_m"):
        build(cfg)


def test_the_episode_refuses_a_timing_without_the_estimate():
    parts = build(_marked())
    try:
        with pytest.raises(ValueError, match="timing needs guidance"):
            Episode(parts.config, scene=parts.scene, sensor=parts.sensor, controller=parts.controller,
                    failsafe=parts.failsafe, timing=DeckTiming())  # fmt: skip
    finally:
        parts.close()
