"""The inertial flow's consistency gate: an estimate the accelerometer contradicts is reported invalid."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from mjland.config import Config
from mjland.estimation.flow.params import KeyframeObservation
from mjland.estimation.intrinsics import Intrinsics
from mjland.estimation.modes import ChainTrack, InertialFlow, flow_source
from mjland.estimation.vision import VisionEstimator
from mjland.types import FlowMeasurement
from tests.estimation.test_flow_filter import DT, _log_h, _vehicle_accel

FRAME = FlowMeasurement(0.0, valid=True)
_CHAIN_OBSERVATIONS = ChainTrack.observations  # the shipped one, before any test patches it


def _fly(track_error=lambda t: 0.0, gate=True, n=800, seed=0, sigma=2e-4):
    """The flow filter's synthetic descent through ``InertialFlow.fuse`` on a chained track."""
    rng = np.random.default_rng(seed)
    flow = InertialFlow(consistency_gate=gate)
    front = SimpleNamespace(chain_observation=None)
    out = []
    for k in range(n):
        t = k * DT
        if k:
            flow.predict(_vehicle_accel(t - 0.5 * DT), DT)
        y = _log_h(t) + track_error(t) + sigma * rng.standard_normal()
        front.chain_observation = KeyframeObservation(1, k, 0.0 if k == 0 else y)
        m = flow.fuse(FRAME, front)
        out.append((t, m.valid, m.reason))
    return out


def _camera_sees_a_heave_the_accelerometer_does_not(t):
    # From 3 s to 6 s the track's ln h oscillates by 3 % at 1 Hz: 1.2 m/s^2 at 1 m that no
    # accelerometer reading explains (a wrong track, a reflection, a moving texture).
    return 0.03 * math.sin(2 * math.pi * (t - 3.0)) if 3.0 <= t < 6.0 else 0.0


def test_a_contradicted_estimate_is_marked_invalid_within_twenty_frames():
    out = _fly(_camera_sees_a_heave_the_accelerometer_does_not)
    before = [v for t, v, _ in out if 0.1 <= t < 3.0]
    assert all(before)
    first = next(t for t, v, _ in out if t >= 3.0 and not v)
    assert first - 3.0 <= 20 * DT
    during = [v for t, v, _ in out if 3.5 <= t < 6.0]
    assert np.mean(np.logical_not(during)) > 0.9
    # Most of them for the contradiction (the rest are frames the filter's gate rejected).
    reasons = [r for t, v, r in out if 3.5 <= t < 6.0 and not v]
    assert np.mean([r.startswith("flow filter inconsistent (camera and accelerometer disagree)")
                    for r in reasons]) > 0.5
    # Valid again once the track agrees with the accelerometer.
    assert all(v for t, v, _ in out if t >= 7.0)


def test_with_the_gate_off_the_contradiction_is_only_marked():
    out = _fly(_camera_sees_a_heave_the_accelerometer_does_not, gate=False)
    assert not any(r.startswith("flow filter inconsistent") for _, _, r in out)
    assert np.mean([v for t, v, _ in out if 3.5 <= t < 6.0]) > 0.5


def _turbulent_descent(seed, n=1200, accel_rms=1.0, tau_s=0.3, accel_noise=0.05, sigma=1e-3):
    """A descent at x = -0.3 from 4 m, shaken by a turbulent acceleration both sensors see.

    A velocity loop holds hdot = -0.3 h against an Ornstein-Uhlenbeck acceleration (``accel_rms``,
    ``tau_s``: gusts); the accelerometer adds white noise (``accel_noise`` m/s^2 per sample) and
    the track its own (``sigma`` in ln h per frame, the filter's own figure): turbulent, but
    the camera and the accelerometer agree.
    """
    rng = np.random.default_rng(seed)
    flow = InertialFlow(consistency_gate=True)
    front = SimpleNamespace(chain_observation=None)
    h0, h, v, g = 4.0, 4.0, -1.2, 0.0
    sub = 10
    out = []
    for k in range(n):
        if k:
            acc = 0.0
            for _ in range(sub):  # 1 ms steps: the truth, finer than the filter's
                dt = DT / sub
                g += -g / tau_s * dt + accel_rms * math.sqrt(2 * dt / tau_s) * rng.standard_normal()
                a = 2.0 * (-0.3 * h - v) + g
                v += a * dt
                h += v * dt
                acc += a / sub
            flow.predict(acc + accel_noise * rng.standard_normal(), DT)
        y = math.log(h / h0) + sigma * rng.standard_normal()
        front.chain_observation = KeyframeObservation(1, k, 0.0 if k == 0 else y)
        m = flow.fuse(FRAME, front)
        out.append((k * DT, m.valid, m.divergence, v / h, h))
        if h < 0.3:
            break
    return np.array(out)


@pytest.mark.parametrize("seed", range(5))
def test_a_turbulent_but_consistent_estimate_is_not_marked(seed):
    r = _turbulent_descent(seed)
    settled = r[:, 0] >= 0.5
    assert np.all(r[settled, 1] == 1.0)
    # And it is a good estimate: the gate has nothing to say about it.
    assert np.sqrt(np.mean((r[settled, 2] - r[settled, 3]) ** 2)) < 0.05


def test_the_gate_is_on_in_the_default_configuration_and_follows_the_name():
    assert not InertialFlow().consistency_gate  # the numerics' own default: no policy
    assert flow_source("inertial", consistency_gate=True).consistency_gate
    intr = Intrinsics.from_fovy(60.0, 160, 120)
    assert VisionEstimator.named(intr, np.eye(3), consistency_gate=True).flow.consistency_gate
    assert Config().sensor.vision.consistency_gate


def _land_on_a_corrupted_track(monkeypatch, gate):
    """The default vision landing (seed 1000) whose chained track, from its 300th frame, sees a
    1 Hz, 2 % heave that is not there; the failsafe's metrics.
    """
    from dataclasses import replace

    from mjland.config import Config
    from mjland.landing import land

    original = _CHAIN_OBSERVATIONS
    frames = {"n": 0}

    def corrupted(self, front):
        obs, alive = original(self, front)
        frames["n"] += 1
        t = (frames["n"] - 300) * DT
        if t > 0:
            obs = [replace(o, log_ratio=o.log_ratio + 0.02 * math.sin(2 * math.pi * t)) if o.age else o
                   for o in obs]
        return obs, alive

    monkeypatch.setattr(ChainTrack, "observations", corrupted)
    cfg = Config().with_overrides({"sensor": {"kind": "vision", "vision": {"consistency_gate": gate}},
                                   "run": {"seed": 1000}})
    return land(cfg, out_dir=None, record=False)


@pytest.mark.slow
def test_a_landing_on_a_contradicted_track_engages_the_failsafe(monkeypatch):
    on = _land_on_a_corrupted_track(monkeypatch, True)
    assert on.metrics["failsafe_engagements"] >= 1
    # Without the gate the vehicle flies on the contradicted estimate: nothing engages.
    off = _land_on_a_corrupted_track(monkeypatch, False)
    assert off.metrics["failsafe_engagements"] == 0
    assert on.metrics["invalid_frames"] > off.metrics["invalid_frames"]
