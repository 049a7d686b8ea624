"""A filter sure of a wrong flow, in a landing: released, it follows the frames again."""

import pytest

from mjland.compose import build
from mjland.config import Config, VisionConfig

# A calm marked deck on the grain texture (draw 34 of docs/sweeps/at_sea_ladder_vision.toml, TTAC):
# from 4.5 m the filter gated out the frames and coasted on a flow 0.5-1.9 1/s off, until a crash.
# That was the front end with one corner threshold for the frame (sensor.vision.feature_tiles = 1,
# the only one before 028833c): the pad's corners alone, a short lever for the scale. The filter's
# release and the gate are tested on that front end; the default's own landing is the last test.
DRAW = {"sensor": {"kind": "vision"}, "run": {"seed": 914489, "scheme": "ttac"},
        "platform": {"marking": "aruco", "seed": 732414, "texture": "grain", "texture_seed": 9620},
        "wind": {"direction_deg": 13.2506174947068}}  # fmt: skip


def _fly(release_after, gate=False, tiles=1):
    """The draw with the release after ``release_after`` frames (0: never); the gate off unless asked:
    the release is the subject, and the gate's invalid frames are not the gated-out ones counted.
    """
    vision = {"flow_release_after": release_after, "consistency_gate": gate, "feature_tiles": tiles}
    cfg = Config().with_overrides({**DRAW, "sensor": {"kind": "vision", "vision": vision}})
    parts = build(cfg)
    try:
        ep = parts.episode()
        ep.reset()
        gated = 0
        while ep.step():
            gated += ep.measurement is not None and ep.measurement.reason == "measurement gated out"
        return ep.metrics(wall_time_s=0.0).to_dict(), gated
    finally:
        parts.close()


@pytest.mark.slow
def test_released_the_flow_follows_the_frames_and_the_landing_is_soft():
    carried, gated_carried = _fly(0)
    released, gated_released = _fly(10)
    assert gated_carried > 200  # the failure: the frames gated out, the estimate coasting
    assert released["outcome"] == "touchdown" and released["soft"], released["outcome"]
    assert gated_released < gated_carried / 2


@pytest.mark.slow
def test_with_the_default_gate_the_same_draw_ends_sensor_lost_not_in_a_crash():
    """The consistency gate (on by default) reports the coasting estimate invalid: the failsafe
    climbs, and the run ends "sensor lost" with no impact (measured: 85 frames gated out).
    """
    gated, _ = _fly(0, gate=True)
    assert gated["outcome"] == "fault" and gated["fault_reason"] == "sensor lost", gated["outcome"]
    assert gated["touchdown_speed_mps"] is None and gated["failsafe_engagements"] >= 1


@pytest.mark.slow
def test_with_the_default_front_end_the_draw_lands_soft_and_nothing_is_gated_out():
    """The keyframe's corners topped up per tile (the default) find the grain deck beside the pad:
    the estimate the filter coasted on never forms, and the landing, gate on, is soft.
    """
    default, gated = _fly(0, gate=True, tiles=VisionConfig.feature_tiles)
    assert default["outcome"] == "touchdown" and default["soft"], default["outcome"]
    assert gated == 0 and default["failsafe_engagements"] == 0
