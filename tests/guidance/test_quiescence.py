"""The quiescence rule (pure): commit only when the predicted deck stays within limits over the descent."""

import math

import numpy as np
import pytest
from purity import heavy_imports

from mjland.guidance.deck_motion import DeckMotionPredictor
from mjland.guidance.quiescence import QuiescenceLimits, commit_ok, commit_ok_forecast, inclination_rad
from mjland.sim.at_sea.sea import named_sea_state

T = np.linspace(0.0, 5.0, 51)


def test_pure():
    assert heavy_imports("mjland.guidance.quiescence") == []


def test_a_quiet_deck_commits_and_each_limit_refuses():
    lim = QuiescenceLimits()
    z = np.zeros_like(T)
    assert commit_ok(T, z, z, z, limits=lim).ok
    roll = np.where(T > 3.0, math.radians(5.5), 0.0)
    v = commit_ok(T, roll, z, z, limits=lim)
    assert not v.ok and v.reason.startswith("roll") and v.first_violation_s == pytest.approx(3.1)
    v = commit_ok(T, z, np.full_like(T, math.radians(3.2)), z, limits=lim)
    assert not v.ok and v.reason.startswith("pitch") and v.first_violation_s == 0.0
    v = commit_ok(T, z, z, np.where(T > 1.0, -2.5, 0.0), limits=lim)
    assert not v.ok and v.reason.startswith("heave rate")
    # Inside both axis limits, tilted more than 5 deg along the diagonal: 4.5 and 2.9 deg -> 5.35 deg.
    r, p = np.full_like(T, math.radians(4.5)), np.full_like(T, math.radians(2.9))
    assert math.degrees(inclination_rad(r[0], p[0])) > 5.0
    v = commit_ok(T, r, p, z, limits=lim)
    assert not v.ok and v.reason.startswith("inclination")


def test_the_forecast_margin_and_its_end():
    lim = QuiescenceLimits(margin_sigmas=2.0)
    roll = np.full_like(T, math.radians(4.0))
    z = np.zeros_like(T)
    sig = np.zeros((T.size, 3))
    assert commit_ok(T, roll, z, z, sig, limits=lim).ok
    sig[:, 1] = math.radians(0.6)  # 4 + 2 x 0.6 = 5.2 deg > 5
    assert not commit_ok(T, roll, z, z, sig, limits=lim).ok
    assert not commit_ok(T, z, z, z, limits=lim, window_end_s=6.0).ok  # the forecast stops short
    sig[:, 1] = 0.0
    sig[30:, 1] = np.inf  # past the predictor's horizon
    v = commit_ok(T, z, z, z, sig, limits=lim)
    assert not v.ok and v.first_violation_s == pytest.approx(T[30])


@pytest.mark.slow  # seconds of CPU: the full suite's, not the fast lane's
def test_on_a_predicted_sea_the_commits_are_quiet_in_truth():
    """Sea state 5 (roll RMS 2.5 deg: often past 5 deg): a commit's descent is within limits in truth."""
    prof = named_sea_state(5, 2)
    pred = DeckMotionPredictor()
    lim = QuiescenceLimits(margin_sigmas=2.0)
    descent = 3.0
    commits, refusals, bad = 0, 0, 0
    for t in np.arange(0.0, 300.0, 0.1):
        pred.add(t, prof.position(t) - prof.z0_m, prof.roll(t), prof.pitch(t))
        if t >= 130.0 and round(t * 10) % 5 == 0:
            v = commit_ok_forecast(pred.forecast, t, descent, lim)
            if v.ok:
                commits += 1
                w = np.linspace(t, t + descent, 31)
                true = commit_ok(w, prof.roll(w), prof.pitch(w), prof.velocity(w), limits=QuiescenceLimits())
                bad += not true.ok
            else:
                refusals += 1
    print(f"sea state 5: {commits} commits, {refusals} refusals, {bad} commits broke a limit in truth")
    assert commits > 10 and refusals > 10, (commits, refusals)  # the rule does discriminate here
    # With a 2-sigma margin at most ~2.5 % of commits may break a limit (one-sided normal tail);
    # a 2 % allowance on top for the forecast's non-normal errors.
    assert bad <= 0.045 * commits + 1, (bad, commits)


def test_no_forecast_no_commit():
    assert not commit_ok_forecast(DeckMotionPredictor().forecast, 0.0, 3.0).ok
