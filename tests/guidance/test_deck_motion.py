"""The deck-motion predictor (pure): against the sea model's motion and the best linear predictor."""

import math

import numpy as np
import pytest
from purity import heavy_imports

from mjland.guidance.deck_motion import DeckMotionParams, DeckMotionPredictor
from mjland.sim.at_sea.sea import named_sea_state

RATE_HZ = 10.0  # estimates fed at 10 Hz
NOISE = (0.01, math.radians(0.2), math.radians(0.2))  # white error of the fed estimates (m, rad, rad)


def _axes(prof, t):
    return np.array([prof.position(t) - prof.z0_m, prof.roll(t), prof.pitch(t)])


def fly(code, seed, noise=NOISE, horizons=(1.0, 2.0), t_end=260.0, every_s=2.0):
    """RMS error of the predictions at ``horizons``, per axis, as a fraction of the realisation's RMS."""
    prof = named_sea_state(code, seed)
    rng = np.random.default_rng(seed + 1000)
    pred = DeckMotionPredictor()
    ts = np.arange(0.0, t_end, 1.0 / RATE_HZ)
    truth = _axes(prof, ts)
    errs = {h: [] for h in horizons}
    start = DeckMotionParams().window_s + 10.0
    step = int(round(every_s * RATE_HZ))
    for k, t in enumerate(ts):
        y = truth[:, k] + np.asarray(noise) * rng.standard_normal(3)
        pred.add(t, *y)
        if t >= start and k % step == 0:
            for h in horizons:
                f = pred.predict(h)
                errs[h].append(np.array([f.heave_m, f.roll_rad, f.pitch_rad]) - _axes(prof, t + h))
    rms = np.array(prof.rms)
    return {h: np.sqrt(np.mean(np.square(e), axis=0)) / rms for h, e in errs.items()}


def wiener_fraction(c, omegas, noise, horizon_s, step_s=0.2, order=30):
    """Best linear predictor's RMS error (fraction of RMS) from ``order`` noisy samples ``step_s`` apart.

    The exact autocovariance of the realisation, R(tau) = sum |c|^2 / 2 cos(w tau), plus white
    noise of ``noise`` per sample (the interpolated 10 Hz samples: variance halved on the grid's
    average); the Yule-Walker (Wiener) solution: no predictor of that memory does better on average.
    """
    hsteps = int(round(horizon_s / step_s))
    lags = np.arange(order + hsteps + 1) * step_s
    r = (np.abs(c) ** 2 / 2) @ np.cos(np.outer(omegas, lags))
    rm = np.array([[r[abs(i - j)] for j in range(order)] for i in range(order)]) + noise**2 * np.eye(order)
    rh = r[hsteps : hsteps + order]
    a = np.linalg.solve(rm, rh)
    return math.sqrt(max(r[0] - a @ rh, 0.0) / r[0])


def test_pure():
    assert heavy_imports("mjland.guidance.deck_motion") == []


def test_noise_free_motion_is_predicted_almost_exactly():
    # Without noise the 64-sinusoid motion is nearly deterministic: the exact Yule-Walker AR(30)
    # predicts it to 0.3 % at 1 s; the fitted model, from 120 s of history, measured below 1.1 %.
    e = fly(4, 0, noise=(0.0, 0.0, 0.0), horizons=(1.0,), t_end=200.0)[1.0]
    assert np.all(e < 0.03), e


@pytest.mark.slow  # seconds of CPU: the full suite's, not the fast lane's
@pytest.mark.parametrize("code", [3, 4, 5])
def test_noisy_prediction_is_near_the_best_linear_predictor(code):
    prof = named_sea_state(code, 3)
    e = fly(code, 3)
    for h in (1.0, 2.0):
        for a, c in enumerate((prof.heave_c, prof.roll_c, prof.pitch_c)):
            best = wiener_fraction(c, prof.omegas_rad_s, NOISE[a] / math.sqrt(2), h)
            # 40 predictions per axis: the RMS of 40 correlated errors is within ~25 % of its mean.
            assert e[h][a] < 1.3 * best + 0.02, (h, a, e[h][a], best)
    # And at 1 s better than no prediction at all (the mean: error 1.0 of the RMS) by far.
    assert np.all(e[1.0] < 0.6), e


@pytest.mark.slow  # seconds of CPU: the full suite's, not the fast lane's
def test_sigma_matches_the_measured_error():
    prof = named_sea_state(4, 5)
    rng = np.random.default_rng(5)
    pred = DeckMotionPredictor()
    ts = np.arange(0.0, 240.0, 0.1)
    truth = _axes(prof, ts)
    errs, sigmas = [], []
    for k, t in enumerate(ts):
        pred.add(t, *(truth[:, k] + np.asarray(NOISE) * rng.standard_normal(3)))
        if t >= 130.0 and k % 20 == 0:
            f = pred.predict(1.0)
            errs.append(np.array([f.heave_m, f.roll_rad, f.pitch_rad]) - _axes(prof, t + 1.0))
            sigmas.append(f.sigma)
    ratio = np.sqrt(np.mean(np.square(errs), axis=0)) / np.mean(sigmas, axis=0)
    # The in-sample error by horizon is the fit's own estimate: within a factor 1.6 either way.
    assert np.all((ratio > 1 / 1.6) & (ratio < 1.6)), ratio


def test_not_ready_without_enough_history_or_with_a_gap():
    p = DeckMotionPredictor()
    assert p.predict(1.0) is None
    for t in np.arange(0.0, 20.0, 0.1):
        p.add(t, 0.1 * math.sin(t), 0.0, 0.0)
    assert not p.ready  # 20 s < min_history_s
    for t in np.arange(25.0, 80.0, 0.1):  # a 5 s hole
        p.add(t, 0.1 * math.sin(t), 0.0, 0.0)
    assert not p.ready
    with pytest.raises(ValueError):
        p.add(10.0, 0.0, 0.0, 0.0)


def test_params_refuse_a_history_too_short_for_the_order_and_the_horizon():
    # 20 s on a 0.2 s grid is 101 points; order 30 and a 12 s horizon leave 11 equations for 31 unknowns.
    with pytest.raises(ValueError, match="min_history_s too short"):
        DeckMotionParams(min_history_s=20.0, horizon_s=12.0)
    DeckMotionParams(order=20, min_history_s=30.0, horizon_s=9.0)  # the timing layer's: 86 equations
