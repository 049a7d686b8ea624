"""The inertial flow filter (pure): eq. (1) driven by the vehicle's acceleration, log-height updates."""

import math

import numpy as np
import pytest

from mjland.bench.vision import flow_lag_ms
from mjland.estimation.flow import causal_slope
from mjland.estimation.flow_filter import FlowFilter, FlowFilterParams

DT = 0.01
H0 = 4.0


def _x(t):
    """A landing-like flow: Table I's entry (+0.2 to -0.3, tau 0.5 s), then a step in xdot at 4 s."""
    x = -0.3 + 0.5 * math.exp(-t / 0.5)
    if t >= 4.0:
        x += 0.1 * (1.0 - math.exp(-(t - 4.0) / 0.3))
    return x


def _log_h(t):
    """ln h(t) - ln h0, the exact integral of ``_x``."""
    v = -0.3 * t + 0.25 * (1.0 - math.exp(-t / 0.5))
    if t >= 4.0:
        v += 0.1 * ((t - 4.0) - 0.3 * (1.0 - math.exp(-(t - 4.0) / 0.3)))
    return v


def _xdot(t, eps=1e-6):
    return (_x(t + eps) - _x(t - eps)) / (2 * eps)


def _deck_accel(t):
    return 0.2 * math.sin(0.8 * t)


def _vehicle_accel(t):
    """World vertical acceleration: hddot = (xdot + x^2) h relative to the deck, plus the deck's."""
    h = H0 * math.exp(_log_h(t))
    return (_xdot(t) + _x(t) ** 2) * h + _deck_accel(t)


def _fly(params=None, n=800, sigma=2e-4, seed=0, gap=None, accel_bias=0.0):
    """Filter over the profile: predict with the mid-interval acceleration, update with ln(h/h0)."""
    rng = np.random.default_rng(seed)
    f = FlowFilter(params)
    f.add_keyframe(1)
    out = []
    for k in range(n):
        t = k * DT
        if k:
            f.predict(_vehicle_accel(t - 0.5 * DT) + accel_bias, DT)
        if gap is None or not gap[0] <= t < gap[1]:
            f.update(1, _log_h(t) + sigma * rng.standard_normal())
        out.append((t, _x(t), f.x, H0 * math.exp(_log_h(t)), f.height_m, _deck_accel(t),
                    f.deck_acceleration_mps2))
    return np.array(out)


def test_flow_is_quieter_than_the_image_slope_and_current():
    r = _fly(seed=0)
    s = r[:, 0] >= 0.5
    err = r[s, 2] - r[s, 1]
    # The image estimator's causal parabola (40 frames) on the same noisy ln h: measured
    # 0.0042 1/s rms against the filter's 0.0015.
    rng = np.random.default_rng(0)
    t = r[:, 0]
    y = np.array([_log_h(tt) for tt in t]) + 2e-4 * rng.standard_normal(len(t))
    slope = np.array([causal_slope(t[max(0, k - 39) : k + 1], y[max(0, k - 39) : k + 1, None], 2)[0]
                      if k >= 5 else 0.0 for k in range(len(t))])
    assert np.sqrt(np.mean(err**2)) < 0.5 * np.sqrt(np.mean((slope[s] - r[s, 1]) ** 2))
    # Below the paper's 35 dB noise (0.0053 1/s rms at x_ref = -0.3) by a factor 3.
    assert np.sqrt(np.mean(err**2)) < 0.0053 / 3
    # The entry and the step in xdot at 4 s make the lag well defined: measured 5.4 ms
    # (the target, docs/architecture.md, "Performance targets": 20 ms).
    assert abs(flow_lag_ms(r[s, 0], r[s, 1], r[s, 2])) < 10.0


def test_height_and_deck_acceleration_become_observable_when_the_vehicle_accelerates():
    r = _fly()
    late = r[:, 0] >= 2.0  # after the braking entry
    # The prior is 3 m +- a factor 4.5; the braking makes rho = 1/h observable.
    np.testing.assert_allclose(r[late, 4], r[late, 3], rtol=0.05)
    # The deck's +-0.2 m/s^2 sine is tracked to a fraction of its amplitude.
    assert np.sqrt(np.mean((r[late, 6] - r[late, 5]) ** 2)) < 0.08


def test_without_relative_acceleration_the_height_keeps_its_bounded_prior():
    # Hovering over a still deck (x = 0, no acceleration): rho is unobservable; the
    # estimate must stay at its prior, bounded, and x stay zero.
    p = FlowFilterParams()
    f = FlowFilter(p)
    f.add_keyframe(7)
    for _ in range(2000):
        f.predict(0.0, DT)
        f.update(7, 0.0)
    assert f.height_m == pytest.approx(p.h0_guess_m, rel=1e-6)
    assert abs(f.x) < 1e-9


def test_a_measurement_gap_stays_bounded_and_the_filter_recovers():
    # 3 s without frames and a 0.5 m/s^2 accelerometer bias: x drifts, but stays within
    # its bound; when frames return the reference disagrees, its clone restarts, and x
    # is back within 0.01 1/s of the truth a second later.
    p = FlowFilterParams()
    r = _fly(p, n=800, gap=(2.0, 5.0), accel_bias=0.5)
    assert np.all(np.isfinite(r[:, 2])) and np.all(np.abs(r[:, 2]) <= p.x_max)
    assert np.max(np.abs(r[(r[:, 0] >= 2) & (r[:, 0] < 5), 2] - r[(r[:, 0] >= 2) & (r[:, 0] < 5), 1])) > 0.02
    after = r[:, 0] >= 6.0
    assert np.max(np.abs(r[after, 2] - r[after, 1])) < 0.01


def test_an_outlier_is_gated_out():
    f = FlowFilter()
    f.add_keyframe(1)
    for _ in range(1, 200):
        f.predict(0.0, DT)
        f.update(1, 0.0)
    x_before = f.x
    assert not f.update(1, 0.05)  # 0.05 in ln h: a 5 % jump in one frame
    assert f.x == x_before and f.rejected == 1


def test_clones_follow_the_keyframes_alive():
    f = FlowFilter()
    f.add_keyframe(1)
    f.add_keyframe(2)
    assert len(f.state) == 5
    f.keep_keyframes([2])
    assert len(f.state) == 4 and f.cov.shape == (4, 4)
    assert not f.update(1, 0.0)  # a dropped keyframe is not measured
    assert f.update(2, 0.0)


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="log_ratio_noise"):
        FlowFilterParams(log_ratio_noise=0.0)
    with pytest.raises(ValueError, match="h_min_m < h0_guess_m"):
        FlowFilterParams(h0_guess_m=200.0)


def _fly_flags(accel_error=lambda t: 0.0, n=800, seed=0, sigma=2e-4):
    """``_fly``'s profile, recording the consistency flag after each frame."""
    rng = np.random.default_rng(seed)
    f = FlowFilter()
    f.add_keyframe(1)
    flags = []
    for k in range(n):
        t = k * DT
        if k:
            f.predict(_vehicle_accel(t - 0.5 * DT) + accel_error(t), DT)
        f.update(1, _log_h(t) + sigma * rng.standard_normal())
        flags.append((t, f.consistent))
    return np.array(flags), f


@pytest.mark.parametrize("seed", range(5))
def test_a_consistent_estimate_is_never_marked_inconsistent(seed):
    flags, f = _fly_flags(seed=seed)
    assert np.all(flags[:, 1] == 1.0) and f.inconsistency == ""


def test_an_estimate_the_accelerometer_contradicts_is_marked_and_recovers():
    # From 3 s to 6 s the accelerometer reads a 1 Hz, 1.5 m/s^2 oscillation the camera does not
    # see (vibration, a failing sensor): far faster than the deck-acceleration state can follow
    # (9.4 m/s^3 against its 0.3 m/s^3 random walk), so the innovations stay large.
    def error(t):
        return 1.5 * math.sin(2 * math.pi * t) if 3.0 <= t < 6.0 else 0.0

    flags, f = _fly_flags(error)
    during = flags[(flags[:, 0] >= 3.5) & (flags[:, 0] < 6.0), 1]
    assert np.mean(during == 0.0) > 0.5  # marked for most of it
    assert np.all(flags[flags[:, 0] < 3.0, 1] == 1.0)  # not before
    assert flags[-1, 1] == 1.0 and f.inconsistency == ""  # and consistent again once it stops
    assert np.all(flags[flags[:, 0] >= 7.0, 1] == 1.0)


def test_a_one_sided_drift_is_marked():
    # A steady 0.5 m/s^2 bias is absorbed by the deck-acceleration state (not a contradiction);
    # a ramp of it is not: the innovations keep one sign.
    flags, f = _fly_flags(lambda t: 4.0 * max(t - 3.0, 0.0))
    assert np.all(flags[flags[:, 0] < 3.0, 1] == 1.0)
    assert np.any(flags[:, 1] == 0.0)


def test_the_consistency_check_leaves_the_estimate_alone():
    # The flag reads the innovations; the state's arithmetic is the same with any limits.
    r1 = _fly(FlowFilterParams(), n=300, accel_bias=0.5)
    r2 = _fly(FlowFilterParams(consistency_nis_max=0.01, consistency_bias_max=0.01), n=300, accel_bias=0.5)
    assert np.array_equal(r1, r2)



def test_the_release_comes_after_the_anchors_restart():
    assert FlowFilterParams().release_after == 0  # never, by default
    with pytest.raises(ValueError, match="release_after"):
        FlowFilterParams(release_after=3)  # before the anchor's own restart (reclone_after 5)
