"""The position hold (pure): over the pad centre in a steady wind, its trim learned, its limits kept."""

import math

import numpy as np
import pytest
from purity import heavy_imports

from mjland.guidance.position_hold import PositionHold, PositionHoldParams, tilt_limit_rad

G = 9.81
DT = 0.01
TAU = 0.1  # the inner loop's attitude response, as a first-order lag (s)


def fly(hold, wind_acc, t_end=40.0, height=lambda t: 3.0, start=(2.0, -1.0), noise=0.0, gust=0.0, seed=0):
    """A point mass tilted by a lagged inner loop, pushed by ``wind_acc`` (+ white gusts); returns traces."""
    rng = np.random.default_rng(seed)
    pos = np.array(start, float)
    vel = np.zeros(2)
    tilt = np.zeros(2)  # roll, pitch actually flown
    out = []
    for k in range(int(t_end / DT)):
        t = k * DT
        meas = pos + noise * rng.standard_normal(2)
        cmd = hold.command(meas, vel, height(t), DT)
        tilt += (np.asarray(cmd) - tilt) * (DT / TAU)
        acc = np.array([G * math.tan(tilt[1]), -G * math.tan(tilt[0])]) + wind_acc
        acc += gust * rng.standard_normal(2)
        vel += acc * DT
        pos += vel * DT
        out.append((t, *pos, *cmd, height(t)))
    return np.array(out)


def test_pure():
    assert heavy_imports("mjland.guidance.position_hold") == []


def test_holds_the_pad_centre_in_a_steady_wind_and_learns_its_trim():
    # A 5 m/s wind on this vehicle: 2.5 m/s^2 of drag, a 14.3 deg trim (docs/at_sea.md, section 2).
    wind = np.array([-2.5 * math.cos(0.6), -2.5 * math.sin(0.6)])
    hold = PositionHold()
    r = fly(hold, wind)
    last = r[r[:, 0] > 30.0]
    # The integral removes the steady offset: the residual is the trim's exponential tail
    # (time constant trim_time_s = 4 s: e^-7 of the 2.2 m start after 28 s).
    assert np.max(np.hypot(last[:, 1], last[:, 2])) < 0.02
    roll, pitch = hold.trim_rad
    want_pitch, want_roll = math.atan(-wind[0] / G), math.atan(wind[1] / G)
    assert pitch == pytest.approx(want_pitch, abs=math.radians(0.1))
    assert roll == pytest.approx(want_roll, abs=math.radians(0.1))


def test_the_correction_limit_tightens_near_the_deck_around_the_trim():
    p = PositionHoldParams()
    assert tilt_limit_rad(10.0, p) == p.tilt_far_rad and tilt_limit_rad(0.1, p) == p.tilt_near_rad
    hs = np.linspace(0.0, 5.0, 51)
    lims = [tilt_limit_rad(h, p) for h in hs]
    assert np.all(np.diff(lims) >= 0.0)
    hold = PositionHold(p)
    hold.reset(trim_rad=(math.radians(-8.0), math.radians(10.0)))
    trim = hold.trim_rad
    roll, pitch = hold.command((5.0, 5.0), (1.0, -1.0), 0.3, DT)  # far off: the correction saturates
    g_t = G * np.tan([pitch, -roll])  # as acceleration
    g_trim0 = G * np.tan([trim[1], -trim[0]])
    g_trim1 = G * np.tan([hold.trim_rad[1], -hold.trim_rad[0]])
    assert np.hypot(*(g_t - g_trim1)) == pytest.approx(G * math.tan(p.tilt_near_rad), rel=1e-9)
    # The trim moved by at most one step of its bounded rate: ki x trim_error_max_m x dt.
    assert 0.0 < np.hypot(*(g_trim1 - g_trim0)) <= p.gains[2] * p.trim_error_max_m * DT * (1 + 1e-9)


def test_without_a_position_it_hands_over_and_keeps_its_trim():
    hold = PositionHold()
    fly(hold, np.array([1.0, 0.5]), t_end=20.0)
    trim = hold.trim_rad
    assert hold.command(None, None, 2.0, DT) is None
    assert hold.trim_rad == trim


def fly_velocity_hold(wind, gust, t_end=60.0, h=3.0, seed=1, k=0.1, ki=0.1):
    """The inner loop's velocity hold (k per 1/s of ventral flow, ki per its integral) in ``fly``'s world."""
    rng = np.random.default_rng(seed)
    pos, vel, tilt, integ = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
    offs = []
    for n in range(int(t_end / DT)):
        rng.standard_normal(2)  # (the position noise draw, unused: the same gusts as ``fly``)
        f = vel / h
        integ += f * DT
        cmd = np.clip(-k * f - ki * integ, -math.radians(30), math.radians(30))  # (x, y) tilt
        cmd = np.array([-cmd[1], cmd[0]])  # roll opposes y velocity, pitch opposes x
        tilt += (cmd - tilt) * (DT / TAU)
        acc = np.array([G * math.tan(tilt[1]), -G * math.tan(tilt[0])]) + wind + gust * rng.standard_normal(2)
        vel += acc * DT
        pos += vel * DT
        offs.append((n * DT, np.hypot(*pos)))
    return np.array(offs)


def test_position_beats_the_velocity_only_hold_in_gusts():
    """The inner loop's default velocity hold (k = 0.1 per 1/s of ventral flow, ki = 0.1) drifts."""
    wind = np.array([-2.5, 0.0])
    gust = 8.0  # white gust acceleration, m/s^2 per sample (about 0.8 m/s^2 / sqrt(Hz))
    r = fly(PositionHold(), wind, t_end=60.0, start=(0.0, 0.0), gust=gust, noise=0.03, seed=1)
    off_pos = np.hypot(r[r[:, 0] > 20, 1], r[r[:, 0] > 20, 2])
    v = fly_velocity_hold(wind, gust)
    offs = v[v[:, 0] > 20, 1]
    print(f"offset p50 position hold {np.median(off_pos):.3f} m, velocity hold {np.median(offs):.3f} m")
    assert np.median(off_pos) < 0.2 * np.median(offs)


def test_aiming_the_camera_holds_upwind_where_the_trimmed_camera_looks_at_the_pad():
    """A 14 deg trim at 3 m: it settles h tan(trim) upwind, its look point on the pad; at 0 m over it."""
    wind = np.array([-2.5, 1.0])
    hold = PositionHold(PositionHoldParams(aim_camera=True))
    r = fly(hold, wind, t_end=60.0)
    last = r[r[:, 0] > 50.0]
    roll, pitch = hold.trim_rad
    trim_acc = np.array([G * math.tan(pitch), -G * math.tan(roll)])
    np.testing.assert_allclose(trim_acc, -wind, atol=0.01)  # the trim still learns the wind
    # Upwind by h a/g = 3 * (2.5, -1.0) / g: (0.76, -0.31) m; the trimmed camera looks at the pad.
    np.testing.assert_allclose(last[:, 1:3].mean(axis=0), 3.0 * trim_acc / G, atol=0.02)
    look = last[:, 1:3] - 3.0 * np.array([G * np.tan(last[:, 4]), -G * np.tan(last[:, 3])]).T / G
    assert np.max(np.hypot(look[:, 0], look[:, 1])) < 0.02
    # Descending to the deck after the trim is learned, the set-point closes on the pad centre.
    low = fly(PositionHold(PositionHoldParams(aim_camera=True)), wind, t_end=70.0,
              height=lambda t: min(3.0, max(3.0 - 0.1 * (t - 30.0), 0.0)))  # fmt: skip
    assert np.hypot(*low[-1, 1:3]) < 0.03
