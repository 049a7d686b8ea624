"""The lateral guidance (pure): a pose makes the position known, coasting loses it, the hold points home."""

import math

import numpy as np
import pytest
from purity import heavy_imports

from mjland.guidance.lateral import LateralGuidance, LateralGuidanceParams
from mjland.types import PadObservation

G = 9.81
HOVER = np.array([0.0, 0.0, G])


def test_pure():
    assert heavy_imports("mjland.guidance.lateral") == []


def _pose(pos, side_px=40.0):
    return PadObservation(HOVER, None, np.asarray(pos, float), np.array([0.0, 0.0, 1.0]), side_px)


def test_unknown_until_a_pose_then_known_then_lost_when_coasting():
    g = LateralGuidance(LateralGuidanceParams(coast_max_s=math.inf))  # lost by its sigma alone
    for _ in range(50):  # IMU only: the prior's 10 m sigma, never known
        rel = g.observe(PadObservation(HOVER))
        assert not rel.valid and g.command() is None
    for _ in range(20):
        rel = g.observe(_pose((1.0, -0.5, 3.0)))
    assert rel.valid and rel.pad_seen
    assert np.allclose(rel.position_m, (1.0, -0.5, 3.0), atol=0.05)
    sigma_seen = rel.sigma_m
    steps = 0
    while rel.valid:
        rel = g.observe(PadObservation(HOVER))
        steps += 1
        assert steps < 100_000
    assert rel.sigma_m > g.params.position_sigma_max_m > sigma_seen
    assert g.command() is None


def test_with_no_pose_for_coast_max_s_the_position_is_unknown_whatever_its_sigma():
    dt = 0.01
    g = LateralGuidance(LateralGuidanceParams(coast_max_s=0.5), dt)
    for _ in range(20):
        rel = g.observe(_pose((0.5, 0.2, 2.0)))
    assert rel.valid
    coasted = 0
    while rel.valid:
        rel = g.observe(PadObservation(HOVER))
        coasted += 1
    assert coasted == 51  # 0.5 s of coasting is still known; the step past it is not
    assert rel.sigma_m < g.params.position_sigma_max_m  # the sigma alone would still call it known
    assert g.command() is None
    rel = g.observe(_pose((0.5, 0.2, 2.0)))  # a pose again: known again
    assert rel.valid and g.command() is not None


def test_missing_imu_sample_coasts_without_acceleration():
    g = LateralGuidance()
    for _ in range(20):
        g.observe(_pose((0.5, 0.5, 2.0)))
    v0 = g.last.velocity_mps.copy()
    for _ in range(10):
        rel = g.observe(None)
    assert np.allclose(rel.velocity_mps[:2], v0[:2], atol=1e-9)


@pytest.mark.parametrize("offset", [(1.0, 0.0), (0.0, 1.0), (-0.7, 0.4)])
def test_command_tilts_towards_the_pad_centre(offset):
    g = LateralGuidance()
    for _ in range(30):
        g.observe(_pose((offset[0], offset[1], 3.0)))
    cmd = g.command()
    assert cmd is not None
    # pitch accelerates towards +x, roll towards -y (the inner loop's signs).
    ax, ay = G * math.tan(cmd.pitch_rad), -G * math.tan(cmd.roll_rad)
    assert ax * offset[0] + ay * offset[1] < 0.0
    assert (cmd.trim_roll_rad, cmd.trim_pitch_rad) == pytest.approx(g.hold.trim_rad)


def test_small_marker_gives_position_but_not_the_normal():
    tilted = np.array([math.sin(0.1), 0.0, math.cos(0.1)])
    small, large = LateralGuidance(), LateralGuidance()
    for _ in range(50):
        small.observe(PadObservation(HOVER, None, np.array([0.0, 0.0, 3.0]), tilted, 12.0))
        large.observe(PadObservation(HOVER, None, np.array([0.0, 0.0, 3.0]), tilted, 40.0))
    assert abs(small.last.pitch_rad) < 0.01  # the prior's zero: the normal was not fused
    assert abs(large.last.pitch_rad) > 0.05
    assert small.last.valid and large.last.valid


def test_params_refuse_nonsense():
    with pytest.raises(ValueError, match="position_sigma_max_m"):
        LateralGuidanceParams(position_sigma_max_m=0.0)
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="coast_max_s"):
            LateralGuidanceParams(coast_max_s=bad)
