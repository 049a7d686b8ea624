"""The relative filter (pure) on synthetic flights: known motion + noise, compared with the truth."""

import math
from dataclasses import replace

import numpy as np
import pytest
from purity import heavy_imports

from mjland.guidance.relative_filter import RelativeFilter, chi2_quantile, deck_rotation
from mjland.sim.at_sea.sea import named_sea_state

DT = 0.01
G = 9.81
FRAME_EVERY = 5  # pad poses at 20 Hz
ACCEL_SIGMA = 0.05  # per-sample specific-force error at 100 Hz (m/s^2)
BIAS = np.array([0.05, -0.03, 0.08])
POS_SIGMA_PER_M = 0.01  # pad position error per metre of height (docs/deck_marking.md: ~3 cm at 3 m)
NORMAL_SIGMA = 0.01  # rad per component (0.6 deg: the pad's normal at 3 m, p50 0.4 deg)


def vehicle(t):
    """Camera position, velocity, acceleration (world, from the pad centre at rest): a slow weave at 3 m."""
    a = np.array([1.5, 1.0, 0.4])
    w = np.array([0.3, 0.2, 0.25])
    ph = np.array([0.0, 1.0, 2.0])
    pos = a * np.sin(w * t + ph) + np.array([0.0, 0.0, 3.0])
    return pos, a * w * np.cos(w * t + ph), -a * w * w * np.sin(w * t + ph)


def fly(t_end=60.0, gap=None, outlier_at=None, seed=0, code=4, parts=(True, True)):
    prof = named_sea_state(code, seed)
    rng = np.random.default_rng(seed)
    f = RelativeFilter(dt_s=DT)
    rows = []
    outlier = None
    for k in range(int(t_end / DT)):
        t = k * DT
        pos, vel, acc = vehicle(t)
        heave = prof.position(t) - prof.z0_m
        roll, pitch = prof.roll(t), prof.pitch(t)
        if k:
            sf = acc + np.array([0.0, 0.0, G]) + BIAS + ACCEL_SIGMA * rng.standard_normal(3)
            f.predict(sf)
        in_gap = gap is not None and gap[0] <= t < gap[1]
        if k % FRAME_EVERY == 0 and not in_gap:
            rot = deck_rotation(roll, pitch)
            rel = pos - np.array([0.0, 0.0, heave])
            pad = rot.T @ rel
            z_pad = pad + POS_SIGMA_PER_M * pad[2] * rng.standard_normal(3)
            n = rot[:, 2] + np.r_[NORMAL_SIGMA * rng.standard_normal(2), 0.0]
            if outlier_at is not None and outlier is None and t >= outlier_at:
                z_pad = z_pad + np.array([0.4, -0.3, 0.2])  # a wrong marker fit
                ungated = RelativeFilter(replace(f.params, gate=False), dt_s=DT)
                ungated.state, ungated.cov = f.state.copy(), f.cov.copy()
                ungated.update(z_pad, n)
                before = f.state.copy()
                outlier = (f.update(z_pad, n), f.last_nis, f.state - before, ungated.state - before)
            else:
                f.update(z_pad if parts[0] else None, n if parts[1] else None)
        truth_rel = pos - np.array([0.0, 0.0, heave])
        truth_vel = vel - np.array([0.0, 0.0, prof.velocity(t)])
        rows.append((t, *(f.position_m - truth_rel), *(f.velocity_mps - truth_vel),
                     *(np.array(f.deck)[[0, 2, 4]] - np.array([heave, roll, pitch])),
                     *f.position_sigma_m, *f.sigma([9, 11, 13]), np.trace(f.cov[:3, :3])))
    return np.array(rows), f, outlier


def test_pure():
    assert heavy_imports("mjland.guidance.relative_filter") == []


def test_chi2_quantile():
    # Tabulated 0.999 quantiles: 13.82 (2 dof), 16.27 (3), 20.52 (5).
    assert chi2_quantile(0.999, 2) == pytest.approx(13.8155, rel=1e-4)
    assert chi2_quantile(0.999, 3) == pytest.approx(16.27, rel=0.02)
    assert chi2_quantile(0.999, 5) == pytest.approx(20.52, rel=0.02)


@pytest.mark.slow  # seconds of CPU: the full suite's, not the fast lane's
@pytest.mark.parametrize("code", [3, 5])
def test_converges_and_tracks_the_deck_better_than_one_measurement(code):
    r, f, _ = fly(code=code)
    s = r[:, 0] >= 20.0
    err = r[s]
    rms = np.sqrt(np.mean(err[:, 1:10] ** 2, axis=0))
    print(f"sea state {code}: position rms {np.round(rms[:3] * 100, 2)} cm, "
          f"velocity {np.round(rms[3:6], 3)} m/s, heave {rms[6] * 100:.2f} cm, "
          f"roll {math.degrees(rms[7]):.3f} deg, pitch {math.degrees(rms[8]):.3f} deg")
    # A filter is worth its name only if it beats one raw measurement: 3 cm (1 cm per m at 3 m)
    # for the position relative to the pad, 0.01 rad for roll and pitch.
    assert np.all(rms[:3] < POS_SIGMA_PER_M * 3.0)
    assert np.all(rms[7:9] < NORMAL_SIGMA)
    # The heave itself is seen only as the camera's height minus the IMU's vertical path: its
    # wave-band motion is observable, its slow level only through the zero-mean prior (about
    # sigma / sqrt(independent periods): 0.6 m / sqrt(10) in 40 s). So: most of its variance.
    heave_rms = named_sea_state(code, 0).rms[0]
    assert rms[6] < 0.5 * heave_rms
    # And it knows its own error: errors normalised by its sigmas have an rms below 2 (40 s of
    # correlated errors, an EKF's linearisation); the position's, set by the measurements, above
    # 0.3 too (the deck's sigmas are the prior's where a calm sea moves less than it assumes).
    z = err[:, [1, 2, 3, 7, 8, 9]] / err[:, [10, 11, 12, 13, 14, 15]]
    zr = np.sqrt(np.mean(z**2, axis=0))
    assert np.all(zr < 2.0) and np.all(zr[:3] > 0.3), zr
    assert f.rejected <= 2  # 0.1 % gate on ~800 updates: about one false rejection expected


def test_rejects_an_outlier():
    _, f, (accepted, nis, moved, moved_ungated) = fly(t_end=30.0, outlier_at=20.0)
    assert not accepted and nis > chi2_quantile(0.999, 5) and f.rejected >= 1
    assert np.all(moved == 0.0)
    # Without the gate the same measurement would have pulled the position by centimetres.
    assert np.linalg.norm(moved_ungated[:3]) > 0.05


def test_uncertainty_grows_boundedly_without_measurements_and_recovers():
    r, f, _ = fly(t_end=45.0, gap=(30.0, 35.0))
    gap = r[(r[:, 0] >= 30.0) & (r[:, 0] < 35.0)]
    assert np.all(np.diff(gap[:, 16]) > 0.0)  # the position's covariance grows all through the gap
    # Bounded: the deck's sigmas never pass its stationary spread (the oscillator prior) ...
    p = f.params
    prior = np.array([p.heave_sigma_m, p.roll_sigma_rad, p.pitch_sigma_rad])
    assert np.all(gap[:, 13:16] <= 1.02 * prior)
    # ... and the position's horizontal sigma grows no faster than integrated accelerometer noise,
    # bias walk and the bias's own sigma at the gap's start allow: 5 s -> well under 1 m.
    assert np.all(gap[-1, 10:12] < 0.5)
    # The truth stays within 4 sigma in the gap, and the filter is back within 3 cm after it.
    assert np.all(np.abs(gap[:, 1:4]) < 4.0 * gap[:, 10:13] + 0.01)
    back = r[r[:, 0] >= 38.0]
    assert np.all(np.sqrt(np.mean(back[:, 1:4] ** 2, axis=0)) < 0.03)


def test_either_part_of_a_pose_alone_is_used():
    # Normals alone: the deck's roll and pitch, still better than one measurement.
    r, f, _ = fly(t_end=40.0, parts=(False, True))
    e = np.sqrt(np.mean(r[r[:, 0] >= 20.0, 8:10] ** 2, axis=0))
    assert np.all(e < NORMAL_SIGMA) and f.accepted > 0
    # Positions alone: a deck tilt and a sideways offset look alike from 3 m up (roll error
    # x height), so the horizontal error is the measurement's plus that; roll and pitch come
    # only from how the pad-axis position turns, bounded by the prior's spread.
    r, f, _ = fly(t_end=40.0, parts=(True, False))
    e = np.sqrt(np.mean(r[r[:, 0] >= 20.0, 1:10] ** 2, axis=0))
    assert e[0] < POS_SIGMA_PER_M * 3.0 + 3.0 * e[8] and e[1] < POS_SIGMA_PER_M * 3.0 + 3.0 * e[7]
    assert e[2] < POS_SIGMA_PER_M * 3.0
    assert e[7] < f.params.roll_sigma_rad and e[8] < f.params.pitch_sigma_rad
    assert not RelativeFilter().update(None, None)
